//! Speed of the plant's Model Exchange face and partial derivatives (figures, not a test).
//!
//! `cargo run --release -p hydraulic-servo --example bench_exchange [-- --reps 5]`
//!
//! At states along a moving trajectory (the equilibrium with pressures, flows and the piston
//! moved), through `Instance<HydraulicServo>` as an importer calls it: fmi2SetContinuousStates
//! plus fmi2GetDerivatives, one fmi2GetDirectionalDerivative column (the eight derivatives
//! with respect to one Known) and the full 8×9 Jacobian by nine columns; each against the
//! physics called directly in the same run ([`Plant::derivatives`], [`Plant::jacobian`]).

// A measurement program: any failure should stop it loudly.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use hydraulic_servo::variables::{PARAM_BASE, V};
use hydraulic_servo::HydraulicServo;
use servo_physics::plant::jacobian::Jacobian;
use servo_physics::plant::{Plant, State, N_STATES};
use servo_physics::{ParamSet, PlantParams};
use std::hint::black_box;
use std::time::Instant;

const STATES: usize = 64;

fn continuous_time() -> Instance<HydraulicServo> {
    Instance::continuous_time(Logger::new(None, std::ptr::null_mut(), "bench", false)).unwrap()
}

/// Moving states near the equilibrium x0 (deterministic).
fn states(x0: &State) -> Vec<State> {
    let scale = [2e5, 2e5, 1e5, 1e5, 2e-5, 2e-5, 2e-2, 5e-3];
    (0..STATES)
        .map(|k| {
            let s = (k as f64 * 0.37).sin();
            State::from_fn(|i, _| x0[i] + scale[i] * s * (1.0 + 0.1 * i as f64))
        })
        .collect()
}

/// Nanoseconds per call of `f` over `reps` passes of the states (the best pass).
fn time(reps: usize, xs: &[State], mut f: impl FnMut(&State)) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        for _ in 0..200 {
            for x in xs {
                f(x);
            }
        }
        let per = start.elapsed().as_secs_f64() / (200 * xs.len()) as f64;
        best = best.min(per);
    }
    best * 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let mut inst = continuous_time();
    let p = PlantParams::from_values(|i| inst.store().real(PARAM_BASE + i));
    let plant = Plant::new(p);
    let eq = plant.equilibrium(0.1).unwrap();
    let xs = states(&eq.state);
    let i_v = 1e-3;
    assert_eq!(inst.set_real(&[V::I_V as u32], &[i_v]), fmi2Status::OK);

    let direct = time(reps, &xs, |x| {
        let mut ports = eq.ports;
        black_box(plant.derivatives(black_box(x), i_v, &mut ports));
    });
    let mut dx = [0.0; N_STATES];
    let me = time(reps, &xs, |x| {
        inst.set_continuous_states(x.as_slice());
        inst.get_derivatives(&mut dx);
        black_box(&dx);
    });
    let jacobian = time(reps, &xs, |x| {
        let mut ports = eq.ports;
        let mut j = Jacobian::zeros();
        plant.jacobian(black_box(x), i_v, &mut ports, &mut j);
        black_box(&j);
    });
    let ders: Vec<u32> = (0..N_STATES as u32)
        .map(|k| V::DER_P_1 as u32 + k)
        .collect();
    let knowns: Vec<u32> = [
        V::P_1,
        V::P_2,
        V::P_C11,
        V::P_C12,
        V::Q_11,
        V::Q_12,
        V::V_P,
        V::X_P,
        V::I_V,
    ]
    .map(|v| v as u32)
    .to_vec();
    let mut column = [0.0; N_STATES];
    let one_column = time(reps, &xs, |x| {
        inst.set_continuous_states(x.as_slice());
        inst.get_directional_derivative(&ders, &knowns[..1], &[1.0], &mut column);
        black_box(&column);
    });
    let full = time(reps, &xs, |x| {
        inst.set_continuous_states(x.as_slice());
        for k in &knowns {
            inst.get_directional_derivative(&ders, std::slice::from_ref(k), &[1.0], &mut column);
            black_box(&column);
        }
    });
    println!("plant Model Exchange, {STATES} moving states, best of {reps}:");
    println!("  Plant::derivatives (physics, baseline):       {direct:8.0} ns");
    println!(
        "  fmi2SetContinuousStates + fmi2GetDerivatives: {me:8.0} ns  ({:.2}x the physics)",
        me / direct
    );
    println!("  Plant::jacobian (physics, baseline):          {jacobian:8.0} ns");
    println!(
        "  one fmi2GetDirectionalDerivative column:      {one_column:8.0} ns  ({:.2}x the Jacobian)",
        one_column / jacobian
    );
    println!(
        "  full 8x9 Jacobian, nine columns:              {full:8.0} ns  ({:.2}x the Jacobian)",
        full / jacobian
    );
}
