//! stewart.md, "What it must achieve" (1) and (2), each asserted from a closed-loop run of
//! StewartPlatform.fmu and StewartController.fmu through the master (scenarios/stewart_*.toml),
//! with structured names. The measured figures are printed
//! (`cargo test --release -p cosim --test stewart -- --nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::f64::consts::PI;

use cosim::analysis::{peak_abs, settling_time, value_at};
use cosim::RunResult;

/// `name[1]` … `name[6]` of the recording.
fn legs<'a>(r: &'a RunResult, name: &str) -> Vec<&'a [f64]> {
    (1..=6)
        .map(|k| r.recording.require(&format!("{name}[{k}]")).unwrap())
        .collect()
}

/// The largest |x_k| over the legs at each sample.
fn largest(series: &[&[f64]]) -> Vec<f64> {
    (0..series[0].len())
        .map(|i| series.iter().map(|s| s[i].abs()).fold(0.0, f64::max))
        .collect()
}

fn run(name: &str) -> RunResult {
    common::fmu("StewartPlatform.fmu");
    common::fmu("StewartController.fmu");
    common::run_scenario(name)
}

/// (1) Rigid limit, 2 mm below home, hold at home: the largest leg error settles to 2 % in
/// 5.83/omega (0.186 s) within ±15 %.
#[test]
fn rigid_limit_settling_time() {
    let r = run("stewart_rigid.toml");
    let t = r.recording.time();
    let e = largest(&legs(&r, "e"));
    let omega = 10.0 * PI;
    // 2 mm of heave shortens each inclined leg by 2 mm times its vertical component.
    assert!(
        e[0] > 1.5e-3 && e[0] < 2e-3,
        "largest initial leg error {} m",
        e[0]
    );
    let ts = settling_time(t, &e, 0.02).expect("the leg errors do not settle into the 2 % band");
    let target = 5.83 / omega;
    println!(
        "stewart rigid: largest e(0) = {:.4} mm; 2 % settling time = {ts:.4} s = {:.3}/omega ({:+.1} % from {target:.4} s; spec reference model 0.174 s)",
        e[0] * 1e3,
        ts * omega,
        (ts / target - 1.0) * 100.0
    );
    assert!(
        (ts / target - 1.0).abs() <= 0.15,
        "settling time {ts} s not within ±15 % of {target} s"
    );
    // And it holds home.
    let z = r.recording.require("z").unwrap();
    assert!(
        z.last().unwrap().abs() < 1e-6,
        "z(1 s) = {} m",
        z.last().unwrap()
    );
}

/// (2) Combined motion (x = +0.05 m, z = +0.10 m, pitch = +5° on a quintic): peak leg error
/// < 0.25 mm, every |e(0.8 s)| < 0.02 mm, every |i_v| < 10 mA, chamber pressures within
/// 5–100 bar.
#[test]
fn combined_motion_tracking() {
    let r = run("stewart_combined.toml");
    let t = r.recording.time();
    let e = legs(&r, "e");
    let peak_e = peak_abs(&largest(&e));
    let e_end = e
        .iter()
        .map(|s| value_at(t, s, 0.8).unwrap().abs())
        .fold(0.0, f64::max);
    let peak_i = peak_abs(&largest(&legs(&r, "i_v")));
    let pressures: Vec<f64> = legs(&r, "p_1")
        .into_iter()
        .chain(legs(&r, "p_2"))
        .flatten()
        .copied()
        .collect();
    let (lo, hi) = pressures
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    println!(
        "stewart combined: peak leg error {:.4} mm, largest |e(0.8 s)| {:.5} mm, peak |i_v| {:.3} mA, chambers {:.2}..{:.2} bar \
         (spec reference model: 0.102 mm, 0.0067 mm, 4.67 mA, 10.7-74.7 bar)",
        peak_e * 1e3,
        e_end * 1e3,
        peak_i * 1e3,
        lo * 1e-5,
        hi * 1e-5
    );
    // The platform went where the reference went.
    let last = |name: &str| *r.recording.require(name).unwrap().last().unwrap();
    assert!(
        (last("x") - 0.05).abs() < 1e-5 && (last("z") - 0.10).abs() < 1e-5,
        "x, z = {}, {}",
        last("x"),
        last("z")
    );
    assert!(
        (last("pitch") - 5f64.to_radians()).abs() < 1e-5,
        "pitch = {}",
        last("pitch")
    );
    assert!(last("y").abs() < 1e-5 && last("roll").abs() < 1e-5 && last("yaw").abs() < 1e-5);
    assert!(
        peak_e < 0.25e-3,
        "peak leg error {peak_e} m, must be < 0.25 mm"
    );
    assert!(e_end < 0.02e-3, "|e(0.8 s)| = {e_end} m, must be < 0.02 mm");
    assert!(peak_i < 10e-3, "peak |i_v| = {peak_i} A, must be < 10 mA");
    assert!(
        lo >= 5e5 && hi <= 100e5,
        "chamber pressures {lo}..{hi} Pa, must stay within 5–100 bar"
    );
    assert!(r
        .recording
        .require("saturated")
        .unwrap()
        .iter()
        .all(|&s| s == 0.0));
}

/// The showcase runs its two periods without saturating, following the reference.
#[test]
fn showcase_follows_the_heave_and_roll_sines() {
    let r = run("stewart_showcase.toml");
    let t = r.recording.time();
    assert!((t.last().unwrap() - 4.1).abs() < 1e-12);
    let err = |c: &str, k: usize| {
        let (x, x_ref) = (
            r.recording.require(c).unwrap(),
            r.recording.require(&format!("pose_ref[{k}]")).unwrap(),
        );
        x.iter()
            .zip(x_ref)
            .skip(500)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (z_err, roll_err) = (err("z", 3), err("roll", 4));
    println!(
        "stewart showcase: after 0.5 s, |z − z_ref| ≤ {:.3} mm, |roll − roll_ref| ≤ {:.4} deg",
        z_err * 1e3,
        roll_err.to_degrees()
    );
    assert!(z_err < 0.5e-3 && roll_err < 0.05f64.to_radians());
    assert!(r
        .recording
        .require("saturated")
        .unwrap()
        .iter()
        .all(|&s| s == 0.0));
}
