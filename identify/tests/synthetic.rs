//! Valve and friction fits on synthetic data with noise, from known parameters.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{rel, Noise};
use identify::friction::{self, FrictionData, FrictionOptions, FrictionParams};
use identify::valve::{self, Path, ValveData, ValveOptions};
use servo_physics::actuator::valve::s;

const K_1: f64 = 2.25687e-5;
const K_0: f64 = 5e-9;

/// A valve test bench: current −15…15 mA in 1 mA steps × drop 10…100 bar on the main path,
/// 100 leakage samples over 5…100 bar. Flow noise: 0.1 l/min on the main path (0.25 % of a
/// 40 l/min meter), 0.02 l/min on the leakage path (a low-range meter).
fn valve_data(seed: u64) -> ValveData {
    let mut noise = Noise::new(seed);
    let mut d = ValveData::default();
    for ii in -15..=15 {
        for pp in 1..=10 {
            let (i, dp) = (ii as f64 * 1e-3, pp as f64 * 10e5);
            d.i.push(i);
            d.dp.push(dp);
            d.q.push((K_1 * i.abs() + K_0) * s(dp, 1e4) + 0.1 / 6e4 * noise.gauss());
            d.path.push(Path::Main);
        }
    }
    for k in 0..100 {
        let dp = 5e5 + k as f64 * 0.95e5;
        d.i.push(0.0);
        d.dp.push(dp);
        d.q.push(K_0 * s(dp, 1e4) + 0.02 / 6e4 * noise.gauss());
        d.path.push(Path::Leakage);
    }
    d
}

#[test]
fn valve_fit_recovers_k1_and_k0_from_noisy_bench_data() {
    let opts = ValveOptions::default();
    let fit = valve::identify(&valve_data(1), &opts).unwrap();
    eprintln!("K_1 {:.5e} ± {:.2e} ({:.3} %), K_0 {:.4e} ± {:.2e} ({:.2} %), cond {:.2}, residual {:.3e} m3/s",
        fit.k_1.value, fit.k_1.std_err, 100.0 * rel(fit.k_1.value, K_1), fit.k_0.value, fit.k_0.std_err, 100.0 * rel(fit.k_0.value, K_0), fit.condition, fit.residual_rms);
    assert!(rel(fit.k_1.value, K_1) < 0.01);
    assert!(rel(fit.k_0.value, K_0) < 0.05);
    assert!(
        (fit.k_1.value - K_1).abs() < 4.0 * fit.k_1.std_err,
        "K_1 outside 4 standard errors"
    );
    assert!(
        (fit.k_0.value - K_0).abs() < 4.0 * fit.k_0.std_err,
        "K_0 outside 4 standard errors"
    );
    // The residual is the noise: between the two noise levels.
    assert!(fit.residual_rms > 0.02 / 6e4 && fit.residual_rms < 0.1 / 6e4);
    // Q_N expresses K_1 with the stated rating.
    assert!(rel(fit.q_n / (opts.i_n * opts.dp_n.sqrt()), fit.k_1.value) < 1e-12);
    // Fig. 4(a): the fitted main-path function passes through the data's conductances.
    let (mut worst, mut count) = (0.0_f64, 0);
    for &(i, k, path) in &fit.points {
        if path == Path::Main && i >= 5e-3 {
            worst = worst.max(rel(k, fit.orifice_function(i).0));
            count += 1;
        }
    }
    assert!(count > 100 && worst < 0.05, "{count} points, worst {worst}");
}

#[test]
fn valve_standard_errors_shrink_with_more_data() {
    let one = valve::identify(&valve_data(2), &ValveOptions::default()).unwrap();
    let mut four = valve_data(3);
    for seed in 4..7 {
        let more = valve_data(seed);
        four.i.extend(more.i);
        four.q.extend(more.q);
        four.dp.extend(more.dp);
        four.path.extend(more.path);
    }
    let fit = valve::identify(&four, &ValveOptions::default()).unwrap();
    let ratio = fit.k_1.std_err / one.k_1.std_err;
    assert!(
        (ratio - 0.5).abs() < 0.1,
        "four times the data: standard error ratio {ratio}"
    );
}

/// Friction samples: velocities ±0.2 m/s, dense near zero (v = 0.2·u·|u|), force noise 2 N
/// (a load cell of ±2 kN at 0.1 %), velocity noise 0.1 mm/s.
fn friction_data(
    truth: &FrictionParams,
    opts: &FrictionOptions,
    n: usize,
    seed: u64,
    v_max: f64,
) -> FrictionData {
    let mut noise = Noise::new(seed);
    let mut d = FrictionData::default();
    let dphi = servo_physics::mechanism::beam::Beam::new(
        &servo_physics::BeamParams::default(),
        servo_physics::ActuatorParams::default().stroke,
    )
    .kinematics(friction::DEFAULT_X_P)
    .dphi;
    for k in 0..n {
        let u = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
        let v = v_max * u * u.abs();
        d.v.push(v + 1e-4 * noise.gauss());
        d.f.push(friction::model(truth, opts, v, dphi) + 2.0 * noise.gauss());
    }
    d
}

#[test]
fn friction_fit_recovers_the_stribeck_curve_from_noisy_data() {
    let opts = FrictionOptions::default();
    let truth = FrictionParams {
        f_c: 50.0,
        f_s: 80.0,
        v_s: 0.01,
        sigma: 300.0,
    };
    let fit = friction::identify(&friction_data(&truth, &opts, 600, 11, 0.2), &opts).unwrap();
    let got = [
        (fit.f_c, truth.f_c, 0.03),
        (fit.f_s, truth.f_s, 0.03),
        (fit.v_s, truth.v_s, 0.05),
        (fit.sigma, truth.sigma, 0.03),
    ];
    eprintln!(
        "start {:?}; {} iterations, cond {:.2}, residual {:.3} N",
        fit.start, fit.iterations, fit.condition, fit.residual_rms
    );
    for (e, t, tol) in got {
        eprintln!(
            "{:.5e} ± {:.2e} vs {t:.5e} ({:.3} %)",
            e.value,
            e.std_err,
            100.0 * rel(e.value, t)
        );
        assert!(rel(e.value, t) < tol);
        assert!(
            (e.value - t).abs() < 4.0 * e.std_err,
            "outside 4 standard errors"
        );
    }
    // The residual is the force noise (2 N), give or take.
    assert!(
        fit.residual_rms > 1.5 && fit.residual_rms < 3.0,
        "{}",
        fit.residual_rms
    );
}

#[test]
fn friction_fit_refuses_data_without_the_stribeck_region() {
    // Only |v| ≥ 0.1 m/s = 10·v_s: F_s and v_s leave no trace in the data.
    let opts = FrictionOptions::default();
    let truth = FrictionParams {
        f_c: 50.0,
        f_s: 80.0,
        v_s: 0.01,
        sigma: 300.0,
    };
    let mut d = friction_data(&truth, &opts, 200, 12, 0.3);
    let keep: Vec<usize> = (0..d.v.len()).filter(|&k| d.v[k].abs() >= 0.1).collect();
    d.v = keep.iter().map(|&k| d.v[k]).collect();
    d.f = keep.iter().map(|&k| d.f[k]).collect();
    let e = friction::identify(&d, &opts).unwrap_err().to_string();
    assert!(
        e.contains("ill-conditioned friction") && e.contains("condition number"),
        "{e}"
    );
}
