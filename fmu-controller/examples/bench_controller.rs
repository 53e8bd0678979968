//! Cost of one controller cycle (figures, not a test).
//!
//! `cargo run --release -p joint-space-controller --example bench_controller [-- --cycles 2000000]`
//!
//! Through `Instance<JointSpaceController>` (the FMI layer minus the C boundary), default
//! parameters (quintic reference in joint space, corrected flow velocity): one cycle is what a
//! master does each communication step — fmi2SetReal(x_p, v_p), fmi2GetReal(i_v) (the
//! direct-feedthrough evaluation of the law) and fmi2DoStep (the error integral). The feedback
//! follows the reference with a small error, as in closed loop. Aim: well under 1 µs per cycle.

// A measurement program: any failure should stop it loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use joint_space_controller::variables::V;
use joint_space_controller::JointSpaceController;
use std::time::Instant;

const H: f64 = 1e-3;

fn controller() -> Instance<JointSpaceController> {
    let mut c = Instance::<JointSpaceController>::new(Logger::new(
        None,
        std::ptr::null_mut(),
        "bench",
        false,
    ));
    assert_eq!(c.setup_experiment(None, 0.0, None), fmi2Status::OK);
    assert_eq!(c.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(
        c.set_real(&[V::X_P as u32, V::V_P as u32], &[0.10, 0.0]),
        fmi2Status::OK
    );
    assert_eq!(c.exit_initialization_mode(), fmi2Status::OK);
    c
}

/// The measured piston: the quintic reference (0.10 → 0.20 m over 0.5 s from t = 0.1 s),
/// periodically repeated, lagging by 0.2 mm.
fn feedback(t: f64) -> (f64, f64) {
    let tau = ((t % 1.0) - 0.1) / 0.5;
    let s = tau.clamp(0.0, 1.0);
    let shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let dshape = if (0.0..=1.0).contains(&tau) {
        30.0 * s * s * (1.0 - s) * (1.0 - s) / 0.5
    } else {
        0.0
    };
    (0.10 + 0.10 * shape - 2e-4, 0.10 * dshape)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cycles: usize = args
        .iter()
        .position(|a| a == "--cycles")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let rounds = 7;
    let inputs = [V::X_P as u32, V::V_P as u32];
    let out = [V::I_V as u32];
    // Precomputed feedback so that only the FMU calls are timed.
    let period = 1000;
    let fb: Vec<[f64; 2]> = (0..period)
        .map(|k| feedback(k as f64 * H))
        .map(|(x, v)| [x, v])
        .collect();

    let mut full = Vec::new();
    let mut set_get = Vec::new();
    let mut step_only = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..rounds {
        // set inputs + get i_v + doStep.
        let mut c = controller();
        let mut y = [0.0];
        let mut ok = true;
        let t0 = Instant::now();
        for k in 0..cycles {
            let t = k as f64 * H;
            ok &= c.set_real(&inputs, &fb[k % period]) == fmi2Status::OK;
            ok &= c.get_real(&out, &mut y) == fmi2Status::OK;
            ok &= c.do_step(t, H) == fmi2Status::OK;
            checksum += y[0];
        }
        full.push(t0.elapsed().as_secs_f64() / cycles as f64);
        assert!(ok, "a call failed");
        assert!(y[0].is_finite(), "i_v = {}", y[0]);
        assert_eq!(c.do_step(cycles as f64 * H, H), fmi2Status::OK);

        // set inputs + get i_v only (the law's evaluation).
        let mut c = controller();
        let t0 = Instant::now();
        for k in 0..cycles {
            c.set_real(&inputs, &fb[k % period]);
            c.get_real(&out, &mut y);
            checksum += y[0];
        }
        set_get.push(t0.elapsed().as_secs_f64() / cycles as f64);

        // doStep only (after new inputs, without reading the outputs).
        let mut c = controller();
        let t0 = Instant::now();
        for k in 0..cycles {
            c.set_real(&inputs, &fb[k % period]);
            c.do_step(k as f64 * H, H);
        }
        step_only.push(t0.elapsed().as_secs_f64() / cycles as f64);
    }
    std::hint::black_box(checksum);
    let ns = |v: &mut Vec<f64>| {
        let min = v.iter().copied().fold(f64::INFINITY, f64::min) * 1e9;
        (min, median(v) * 1e9)
    };
    let (f_min, f_med) = ns(&mut full);
    let (sg_min, sg_med) = ns(&mut set_get);
    let (s_min, s_med) = ns(&mut step_only);
    println!("controller FMU, {cycles} cycles × {rounds} rounds, default parameters (quintic, corrected flow velocity)");
    println!("  set x_p,v_p + get i_v + doStep: min {f_min:.1} ns, median {f_med:.1} ns per cycle");
    println!("  set x_p,v_p + get i_v:          min {sg_min:.1} ns, median {sg_med:.1} ns");
    println!("  set x_p,v_p + doStep:           min {s_min:.1} ns, median {s_med:.1} ns");
    println!(
        "aim well under 1 µs per cycle: {} (median {:.3} µs)",
        if f_med < 500.0 {
            "MET"
        } else if f_med < 1000.0 {
            "under 1 µs, but not by far"
        } else {
            "NOT MET"
        },
        f_med * 1e-3
    );
}
