//! The platform's Model Exchange face: the declared `Derivatives` dependencies are exactly
//! what each rate responds to (every state and current perturbed at random moving states:
//! a rate that does not depend on a Known is computed without it, so it does not change in a
//! single bit), the states round-trip, and the quaternion's rate carries the norm-restoring
//! term.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use servo_physics::platform::{N_STATES, QUAT, QUATERNION_RESTORE};
use std::collections::BTreeSet;
use stewart_platform::variables::{vr, Array};
use stewart_platform::StewartPlatform;
use test_support::Draws;

fn continuous_time() -> Instance<StewartPlatform> {
    Instance::continuous_time(Logger::new(None, std::ptr::null_mut(), "me", false)).unwrap()
}

/// Knowns as column indices: the 49 states, then the six currents (49 + k).
fn declared() -> Vec<BTreeSet<usize>> {
    let info = stewart_platform::info();
    let md = fmi_export::describe::model_description(info).unwrap();
    let states: Vec<usize> = info.state_references().collect();
    md.model_structure
        .derivatives
        .iter()
        .map(|u| {
            u.dependencies
                .as_ref()
                .expect("every derivative lists its dependencies")
                .iter()
                .map(|&index| {
                    let v = index as usize - 1;
                    match states.iter().position(|&s| s == v) {
                        Some(i) => i,
                        None => N_STATES + (0..6).find(|&k| vr(Array::IV, k) == v).expect("i_v"),
                    }
                })
                .collect()
        })
        .collect()
}

fn derivatives(inst: &mut Instance<StewartPlatform>, x: &[f64], i: &[f64; 6]) -> Vec<f64> {
    let vrs: Vec<u32> = (0..6).map(|k| vr(Array::IV, k) as u32).collect();
    assert_eq!(inst.set_real(&vrs, i), fmi2Status::OK);
    assert_eq!(inst.set_continuous_states(x), fmi2Status::OK);
    let mut dx = vec![0.0; N_STATES];
    assert_eq!(inst.get_derivatives(&mut dx), fmi2Status::OK);
    dx
}

#[test]
fn derivative_dependencies_are_what_each_rate_responds_to() {
    let mut inst = continuous_time();
    let mut x0 = vec![0.0; N_STATES];
    assert_eq!(inst.get_continuous_states(&mut x0), fmi2Status::OK);
    let nominals = {
        let mut n = vec![0.0; N_STATES];
        assert_eq!(
            inst.get_nominals_of_continuous_states(&mut n),
            fmi2Status::OK
        );
        n
    };
    let want = declared();
    assert_eq!(want.len(), N_STATES);
    let mut seen = vec![BTreeSet::new(); N_STATES];
    let mut d = Draws(7);
    for _ in 0..8 {
        // A moving state near the equilibrium: pressures, flows, a few mm and mrad off, a twist.
        let x: Vec<f64> = x0
            .iter()
            .zip(&nominals)
            .map(|(v, n)| v + 5.0 * n * d.sym())
            .collect();
        let i: [f64; 6] = std::array::from_fn(|_| 3e-3 * d.sym());
        let base = derivatives(&mut inst, &x, &i);
        for j in 0..N_STATES + 6 {
            let (mut xj, mut ij) = (x.clone(), i);
            if j < N_STATES {
                xj[j] += 1e-3 * nominals[j];
            } else {
                ij[j - N_STATES] += 1e-4;
            }
            let moved = derivatives(&mut inst, &xj, &ij);
            for (row, used) in seen.iter_mut().enumerate() {
                if moved[row].to_bits() != base[row].to_bits() {
                    used.insert(j);
                }
            }
        }
    }
    for row in 0..N_STATES {
        assert_eq!(
            seen[row], want[row],
            "derivative {row}: responds to vs declared"
        );
    }
}

#[test]
fn the_quaternion_rate_restores_its_norm() {
    let mut inst = continuous_time();
    let mut x = vec![0.0; N_STATES];
    assert_eq!(inst.get_continuous_states(&mut x), fmi2Status::OK);
    let i = [0.0; 6];
    let on_sphere = derivatives(&mut inst, &x, &i);
    // Scaled off the sphere: the rate gains −γ(|q|² − 1)q, the rest of the model is unchanged
    // (the rotation is computed from the normalised quaternion).
    let s = 1.0 + 1e-6;
    let mut off = x.clone();
    for c in 0..4 {
        off[QUAT + c] *= s;
    }
    let scaled = derivatives(&mut inst, &off, &i);
    for c in 0..4 {
        let q = off[QUAT + c];
        let want = s * on_sphere[QUAT + c] - QUATERNION_RESTORE * (s * s - 1.0) * q;
        assert!(
            (scaled[QUAT + c] - want).abs() <= 1e-12 * want.abs().max(1e-9),
            "q[{c}]"
        );
    }
    for row in (0..N_STATES).filter(|r| !(QUAT..QUAT + 4).contains(r)) {
        assert_eq!(scaled[row], on_sphere[row], "row {row} moved with |q|");
    }
}
