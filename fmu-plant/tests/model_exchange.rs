//! The plant's Model Exchange face against its physics: the declared ModelStructure
//! `Derivatives` dependencies are exactly the structure of the analytic Jacobian (and of the
//! current's finite difference), and the instance's derivatives are `Plant::derivatives`.

// Test helpers fail loudly on a broken fixture.
#![allow(clippy::expect_used)]

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use hydraulic_servo::variables::V;
use hydraulic_servo::HydraulicServo;
use servo_physics::plant::{Plant, PortPressures, State, N_STATES};
use servo_physics::{ParamSet, PlantParams};
use std::collections::BTreeSet;
use test_support::Draws;

/// A valid state near the plant's working range: pressures within the supply, flows of a few
/// l/min, the piston inside the stroke.
fn random_state(d: &mut Draws, p: &PlantParams) -> State {
    let a = &p.actuator;
    State::from([
        d.between(5e5, 0.9 * a.p_s),
        d.between(5e5, 0.9 * a.p_s),
        d.between(0.5 * a.p_s, a.p_s),
        d.between(a.p_T + 1e5, a.p_T + 20e5),
        d.between(-1e-4, 3e-4),
        d.between(-1e-4, 3e-4),
        d.between(-0.2, 0.2),
        d.between(0.02, 0.98 * a.stroke),
    ])
}

/// The declared Knowns of each derivative, as (state index | 8 for i_v), from the generated
/// model description.
fn declared() -> Vec<BTreeSet<usize>> {
    let info = hydraulic_servo::info();
    let md = fmi_export::describe::model_description(info).expect("description");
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
                    let vr = index as usize - 1;
                    if vr == V::I_V as usize {
                        N_STATES
                    } else {
                        states.iter().position(|&s| s == vr).expect("a state")
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn derivative_dependencies_are_the_jacobians_structure() {
    let p = PlantParams::default();
    let plant = Plant::new(p);
    let eq = plant.equilibrium(0.1).expect("equilibrium");
    let want = declared();
    assert_eq!(want.len(), N_STATES);
    let mut seen = vec![BTreeSet::new(); N_STATES];
    let mut d = Draws(0x9e37_79b9_7f4a_7c15);
    for _ in 0..300 {
        let x = random_state(&mut d, &p);
        let i_v = d.between(-1.2, 1.2) * p.actuator.i_N;
        let mut ports = eq.ports;
        let mut j = nalgebra::SMatrix::<f64, N_STATES, N_STATES>::zeros();
        plant.jacobian(&x, i_v, &mut ports, &mut j);
        // The current: a central difference (the valve's gain is piecewise smooth in i_v).
        let h = 1e-6 * p.actuator.i_N;
        let up = plant.derivatives(&x, i_v + h, &mut ports.clone());
        let down = plant.derivatives(&x, i_v - h, &mut ports.clone());
        for (row, used) in seen.iter_mut().enumerate() {
            for col in 0..N_STATES {
                if j[(row, col)] != 0.0 {
                    used.insert(col);
                }
            }
            if up[row] != down[row] {
                used.insert(N_STATES);
            }
        }
    }
    for row in 0..N_STATES {
        assert_eq!(
            seen[row], want[row],
            "der of state {row}: Jacobian structure vs declared"
        );
    }
}

#[test]
fn the_model_exchange_face_evaluates_the_plant() {
    let mut inst = Instance::<HydraulicServo>::continuous_time(Logger::new(
        None,
        std::ptr::null_mut(),
        "me",
        false,
    ))
    .expect("continuous-time mode");
    let p = PlantParams::from_values(|i| {
        inst.store()
            .real(hydraulic_servo::variables::PARAM_BASE + i)
    });
    let plant = Plant::new(p);
    let eq = plant.equilibrium(0.1).expect("equilibrium");
    let mut x0 = [0.0; N_STATES];
    assert_eq!(inst.get_continuous_states(&mut x0), fmi2Status::OK);
    assert_eq!(x0.as_slice(), eq.state.as_slice());
    let mut d = Draws(42);
    for _ in 0..50 {
        let x = random_state(&mut d, &p);
        let i_v = d.between(-1.0, 1.0) * p.actuator.i_N;
        assert_eq!(inst.set_real(&[V::I_V as u32], &[i_v]), fmi2Status::OK);
        assert_eq!(inst.set_continuous_states(x.as_slice()), fmi2Status::OK);
        let mut dx = [0.0; N_STATES];
        assert_eq!(inst.get_derivatives(&mut dx), fmi2Status::OK);
        let mut ports: PortPressures = eq.ports;
        let want = plant.derivatives(&x, i_v, &mut ports);
        for k in 0..N_STATES {
            let scale = want[k].abs().max(1e-300);
            assert!(
                (dx[k] - want[k]).abs() <= 1e-9 * scale,
                "der {k}: {} vs {}",
                dx[k],
                want[k]
            );
        }
    }
    // Four indicators: the two end stops, the two chambers.
    let mut z = [0.0; 4];
    assert_eq!(inst.set_continuous_states(&x0), fmi2Status::OK);
    assert_eq!(inst.get_event_indicators(&mut z), fmi2Status::OK);
    let a = &p.actuator;
    assert_eq!(
        z,
        [
            0.1,
            a.stroke - 0.1,
            x0[0] - a.p_cavitation,
            x0[1] - a.p_cavitation
        ]
    );
}
