//! Initial static equilibrium (plant.md "Initialisation").

use servo_physics::plant::{Plant, State, P_1, P_2, P_C11, P_C12, Q_11, Q_12, V_P, X_P};
use servo_physics::{ActuatorParams, BeamParams, PlantParams};

mod common;
use common::bisect;

fn s(dp: f64, r: f64) -> f64 {
    dp / (dp * dp + r * r).powf(0.25)
}

/// The derivatives at the equilibrium, each relative to a scale of its equation.
fn assert_stationary(plant: &Plant, x: &State, i: f64, ports: servo_physics::plant::PortPressures) {
    let p = &plant.params;
    let mut ports = ports;
    let d = plant.derivatives(x, i, &mut ports);
    let c_1 = (p.actuator.V_01 + p.actuator.A_1 * x[X_P]) / p.actuator.beta;
    let c_2 = (p.actuator.V_02 + p.actuator.A_2 * (p.actuator.stroke - x[X_P])) / p.actuator.beta;
    let q = x[Q_11].abs().max(1e-9);
    let m_min = p.beam.m_p;
    let scales = [
        q / c_1,
        q / c_2,
        q / p.actuator.C_11,
        q / p.actuator.C_12,
        p.actuator.p_s / p.actuator.I_11,
        p.actuator.p_s / p.actuator.I_12,
        p.actuator.A_1 * p.actuator.p_s / m_min,
        1.0,
    ];
    for j in 0..8 {
        assert!(
            d[j].abs() <= 1e-10 * scales[j],
            "derivative {j} = {} (scale {})",
            d[j],
            scales[j]
        );
    }
    assert_eq!(d[X_P], 0.0);
}

#[test]
fn spec_numbers_at_the_default_x_0() {
    let plant = Plant::new(PlantParams::default());
    let e = plant.equilibrium(0.10).expect("equilibrium");
    let x = e.state;
    assert!(
        (x[P_1] / 1e5 - 43.2).abs() < 0.05,
        "p_1 = {} bar",
        x[P_1] / 1e5
    );
    assert!(
        (x[P_2] / 1e5 - 67.8).abs() < 0.05,
        "p_2 = {} bar",
        x[P_2] / 1e5
    );
    assert!(
        (e.i_hold * 1e3 + 0.017).abs() < 0.0005,
        "i_hold = {} mA",
        e.i_hold * 1e3
    );
    // F_p = G(0.10) of the reference table, 1035.9732 N.
    let p = &plant.params;
    let f_p = p.actuator.A_1 * x[P_1] - p.actuator.A_2 * x[P_2];
    assert!((f_p - 1035.9732).abs() < 1e-4, "F_p = {f_p}");
    assert_eq!((x[V_P], x[X_P]), (0.0, 0.10));
    assert_stationary(&plant, &x, e.i_hold, e.ports);
}

/// Independent solution. The bridge near null is symmetric (both lands of each pair carry
/// the same conductance pattern), so p_1 − p_T' = p_P − p_2; with R_11 = R_12 the hose drops
/// cancel, p_P + p_T' = p_s + p_T, hence p_1 + p_2 = p_s + p_T and with the force balance
/// p_1 = (G + A_2·(p_s + p_T))/(A_1 + A_2). Then i_hold and Q follow by nested bisection of
/// the supply equation (in Q) and the chamber-1 balance (in i).
#[test]
fn matches_an_independent_solution() {
    let p = PlantParams::default();
    let plant = Plant::new(p);
    for (x_0, g) in [
        (0.0, 1053.6390),
        (0.10, 1035.9732),
        (0.15, 1031.0876),
        (0.30, 1019.7775),
    ] {
        let e = plant.equilibrium(x_0).expect("equilibrium");
        let p_1 = (g + p.actuator.A_2 * (p.actuator.p_s + p.actuator.p_T))
            / (p.actuator.A_1 + p.actuator.A_2);
        let p_2 = p.actuator.p_s + p.actuator.p_T - p_1;
        // The table's G has 8 digits; allow its rounding.
        assert!(
            (e.state[P_1] - p_1).abs() < 1e-4 / (p.actuator.A_1 + p.actuator.A_2),
            "x_0 {x_0}: p_1 {} vs {p_1}",
            e.state[P_1]
        );
        assert!(
            (e.state[P_2] - p_2).abs() < 1e-4 / (p.actuator.A_1 + p.actuator.A_2),
            "x_0 {x_0}: p_2"
        );
        // Use the exact identity with the plant's own p_1 for the current (G is not re-derived).
        let p_1 = e.state[P_1];
        let p_2 = p.actuator.p_s + p.actuator.p_T - p_1;
        let k_1 = p.actuator.Q_N / (p.actuator.i_N * p.actuator.dp_N.sqrt());
        let cond = |i: f64| {
            let open = k_1 * i.abs() + p.actuator.K_0;
            if i >= 0.0 {
                (open, p.actuator.K_0, open, p.actuator.K_0)
            } else {
                (p.actuator.K_0, open, p.actuator.K_0, open)
            }
        };
        let r = p.actuator.dp_reg;
        let flow = |i: f64| {
            let (k_pa, k_pb, _, _) = cond(i);
            bisect(-1e-2, 1e-2, |q| {
                let p_pp = p.actuator.p_s - p.actuator.R_11 * q;
                q - (k_pa * s(p_pp - p_1, r) + k_pb * s(p_pp - p_2, r))
            })
        };
        let i_hold = bisect(-p.actuator.i_N, p.actuator.i_N, |i| {
            let (k_pa, _, _, k_at) = cond(i);
            let q = flow(i);
            let (p_pp, p_tt) = (
                p.actuator.p_s - p.actuator.R_11 * q,
                p.actuator.p_T + p.actuator.R_12 * q,
            );
            k_pa * s(p_pp - p_1, r) - k_at * s(p_1 - p_tt, r) - p.actuator.C_pin * (p_1 - p_2)
        });
        assert!(
            (e.i_hold - i_hold).abs() < 1e-9 * i_hold.abs(),
            "x_0 {x_0}: {} vs {i_hold}",
            e.i_hold
        );
        let q = flow(i_hold);
        assert!((e.state[Q_11] - q).abs() < 1e-9 * q, "Q_11");
        assert!((e.state[Q_12] - q).abs() < 1e-9 * q, "Q_12");
        assert!((e.state[P_C11] - (p.actuator.p_s - p.actuator.R_11 * q)).abs() < 1e-6);
        assert!((e.state[P_C12] - (p.actuator.p_T + p.actuator.R_12 * q)).abs() < 1e-6);
        // The port solver's p_P at the state's Q_11 equals p_C11 up to the conditioning of the
        // near-closed valve (K_0·s' ≈ 2e-13 m³/(s·Pa) turns 1e-13 of Q into 2e-6 Pa).
        assert!(
            (e.ports.p_p() - e.state[P_C11]).abs() < 1e-12 * p.actuator.p_s,
            "p_P {} vs {}",
            e.ports.p_p(),
            e.state[P_C11]
        );
        assert!(
            (e.ports.p_r() - e.state[P_C12]).abs() < 1e-12 * p.actuator.p_s,
            "p_R {} vs {}",
            e.ports.p_r(),
            e.state[P_C12]
        );
    }
}

#[test]
fn stationary_over_the_stroke_and_parameter_variants() {
    let d = PlantParams::default();
    let variants = [
        d,
        PlantParams {
            actuator: ActuatorParams {
                K_0: 0.0,
                ..d.actuator
            },
            ..d
        },
        PlantParams {
            actuator: ActuatorParams {
                C_pin: 0.0,
                ..d.actuator
            },
            ..d
        },
        PlantParams {
            actuator: ActuatorParams {
                R_12: 2e9,
                C_12: 3e-12,
                ..d.actuator
            },
            beam: BeamParams {
                m_load: 150.0,
                ..d.beam
            },
        },
        PlantParams {
            actuator: ActuatorParams {
                dp_reg: 1.0,
                K_0: 1e-8,
                ..d.actuator
            },
            ..d
        },
    ];
    for p in variants {
        let plant = Plant::new(p);
        for x_0 in [0.0, 0.05, 0.1, 0.2, 0.3] {
            let e = plant
                .equilibrium(x_0)
                .unwrap_or_else(|m| panic!("{m} for {p:?}"));
            assert!(e.i_hold.abs() <= p.actuator.i_N);
            let x = e.state;
            let g = plant.mech.dynamics(x_0).g;
            assert!((p.actuator.A_1 * x[P_1] - p.actuator.A_2 * x[P_2] - g).abs() < 1e-9 * g);
            assert_stationary(&plant, &x, e.i_hold, e.ports);
        }
    }
}

#[test]
fn refuses_x_0_outside_the_stroke() {
    let plant = Plant::new(PlantParams::default());
    for x_0 in [-1e-9, -0.1, 0.30 + 1e-9, 1.0, f64::NAN, f64::INFINITY] {
        let err = plant.equilibrium(x_0).err().unwrap_or_default();
        assert!(err.contains("x_0"), "x_0 = {x_0}: {err:?}");
    }
    assert!(plant.equilibrium(0.0).is_ok() && plant.equilibrium(0.30).is_ok());
}

#[test]
fn refuses_unholdable_loads_and_a_leak_free_valve() {
    let d = PlantParams::default();
    assert!(Plant::new(PlantParams {
        beam: BeamParams {
            m_load: 1e4,
            ..d.beam
        },
        ..d
    })
    .equilibrium(0.1)
    .is_err());
    // A counterweight pulling the piston out beyond what the rod side holds.
    assert!(Plant::new(PlantParams {
        beam: BeamParams {
            beam_moment: -1e4,
            ..d.beam
        },
        ..d
    })
    .equilibrium(0.1)
    .is_err());
    let p = PlantParams {
        actuator: ActuatorParams {
            K_0: 0.0,
            C_pin: 0.0,
            ..d.actuator
        },
        ..d
    };
    let err = Plant::new(p).equilibrium(0.1).err().unwrap_or_default();
    assert!(err.contains("no equilibrium"), "{err}");
}
