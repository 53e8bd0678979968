//! The analytic Jacobian (`Plant::jacobian`) against central differences of
//! `Plant::derivatives`, over states that visit both current signs, valve null, saturation,
//! moving and resting pistons, both end stops and near-equal pressures.

use servo_physics::plant::jacobian::Jacobian;
use servo_physics::plant::{Plant, PortPressures, State, N_STATES, X_P};
use servo_physics::{ActuatorParams, PlantParams};

/// Scales of the states, for the difference increments (Pa, m³/s, m/s, m).
const SCALES: [f64; N_STATES] = [1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-2, 1e-1];

/// Central-difference Jacobian, each port solve warm-started from the exact ports at x.
fn central(plant: &Plant, x: &State, i_v: f64) -> Jacobian {
    let mut base = PortPressures::default();
    plant.derivatives(x, i_v, &mut base);
    let mut j = Jacobian::zeros();
    for c in 0..N_STATES {
        let h = 1e-6 * x[c].abs().max(SCALES[c]);
        let (mut xp, mut xm) = (*x, *x);
        xp[c] += h;
        xm[c] -= h;
        let (mut wp, mut wm) = (base, base);
        let col = (plant.derivatives(&xp, i_v, &mut wp) - plant.derivatives(&xm, i_v, &mut wm))
            / (xp[c] - xm[c]);
        j.set_column(c, &col);
    }
    j
}

/// Largest deviation per entry, relative to the largest entry of its row (rows mix units).
fn worst_deviation(a: &Jacobian, b: &Jacobian) -> (f64, usize, usize) {
    let mut worst = (0.0, 0, 0);
    for r in 0..N_STATES {
        let scale = a.row(r).abs().max().max(b.row(r).abs().max()).max(1e-300);
        for c in 0..N_STATES {
            let d = (a[(r, c)] - b[(r, c)]).abs() / scale;
            if d > worst.0 {
                worst = (d, r, c);
            }
        }
    }
    worst
}

fn state(p_1: f64, p_2: f64, q_11: f64, q_12: f64, v_p: f64, x_p: f64) -> State {
    State::from([p_1, p_2, 100e5, 2e5, q_11, q_12, v_p, x_p])
}

#[test]
fn analytic_jacobian_matches_central_differences() {
    let plant = Plant::new(PlantParams::default());
    let eq = plant.equilibrium(0.10).unwrap();
    let cases: Vec<(&str, State, f64)> = vec![
        ("equilibrium, hold current", eq.state, eq.i_hold),
        (
            "extending, +4 mA",
            state(60e5, 30e5, 2.5e-4, 1.0e-4, 0.3, 0.15),
            4e-3,
        ),
        (
            "retracting, −4 mA",
            state(30e5, 70e5, 1.0e-4, 2.5e-4, -0.4, 0.2),
            -4e-3,
        ),
        (
            "saturated +20 mA",
            state(80e5, 20e5, 5e-4, 2e-4, 0.5, 0.1),
            20e-3,
        ),
        (
            "saturated −20 mA",
            state(20e5, 90e5, 2e-4, 5e-4, -0.6, 0.25),
            -20e-3,
        ),
        (
            "valve null, at rest",
            state(50e5, 50.001e5, 1e-7, 1e-7, 0.0, 0.05),
            0.0,
        ),
        (
            "Stribeck range",
            state(45e5, 66e5, 3e-5, 3e-5, 4e-3, 0.12),
            1e-4,
        ),
        (
            "near Δp = 0 at port P",
            state(99.9e5, 40e5, 1e-6, 1e-6, 0.01, 0.1),
            5e-3,
        ),
        (
            "in the lower end stop",
            state(10e5, 90e5, 1e-5, 1e-5, -0.02, -1e-3),
            -2e-3,
        ),
        (
            "in the upper end stop",
            state(90e5, 10e5, 1e-5, 1e-5, 0.02, 0.3 + 1e-3),
            2e-3,
        ),
        (
            "chamber 1 clamped at V_01/10",
            state(5e5, 100e5, 1e-5, 1e-5, -0.01, -0.04),
            -1e-3,
        ),
        // Entrained air: chambers below 1 bar, where beta_eff(p) falls towards p.
        (
            "p_1 at 0.5 bar, retracting",
            state(0.5e5, 95e5, 1e-4, 3e-4, -0.2, 0.1),
            -15e-3,
        ),
        (
            "p_1 at 0.01 bar, saturated",
            state(1e3, 100e5, 1e-4, 4e-4, -0.3, 0.12),
            -20e-3,
        ),
        (
            "p_2 at 200 Pa, extending",
            state(100e5, 200.0, 4e-4, 1e-4, 0.4, 0.2),
            20e-3,
        ),
        (
            "both chambers near 0.3 bar",
            state(0.3e5, 0.32e5, 1e-6, 1e-6, 0.0, 0.15),
            0.0,
        ),
    ];
    for (name, x, i_v) in cases {
        let mut ports = PortPressures::default();
        let mut j = Jacobian::zeros();
        plant.jacobian(&x, i_v, &mut ports, &mut j);
        let fd = central(&plant, &x, i_v);
        let (d, r, c) = worst_deviation(&j, &fd);
        assert!(
            d < 1e-6,
            "{name}: entry ({r}, {c}) analytic {:e}, central {:e}",
            j[(r, c)],
            fd[(r, c)]
        );
        // The Jacobian leaves the port pressures solved at x, as derivatives() does.
        let mut again = PortPressures::default();
        plant.derivatives(&x, i_v, &mut again);
        assert!(
            (ports.p_p() - again.p_p()).abs() <= 1e-9 * again.p_p().abs(),
            "{name}: p_P"
        );
        assert!(
            (ports.p_r() - again.p_r()).abs() <= 1e-9 * again.p_r().abs().max(1e5),
            "{name}: p_T'"
        );
    }
}

#[test]
fn without_air_the_jacobian_is_the_constant_beta_one() {
    // α = 0: the P_1 and P_2 rows scale exactly by beta/V (no ∂beta_eff/∂p term).
    let plant = Plant::new(PlantParams {
        actuator: ActuatorParams {
            air_fraction: 0.0,
            ..Default::default()
        },
        ..PlantParams::default()
    });
    let stiff = Plant::new(PlantParams {
        actuator: ActuatorParams {
            air_fraction: 0.0,
            beta: 2.0 * 1.4e9,
            ..Default::default()
        },
        ..PlantParams::default()
    });
    let x = state(0.5e5, 95e5, 1e-4, 3e-4, -0.2, 0.1);
    let (mut j, mut j2) = (Jacobian::zeros(), Jacobian::zeros());
    plant.jacobian(&x, -15e-3, &mut PortPressures::default(), &mut j);
    stiff.jacobian(&x, -15e-3, &mut PortPressures::default(), &mut j2);
    for r in [0, 1] {
        for c in 0..N_STATES {
            assert!(
                (j2[(r, c)] - 2.0 * j[(r, c)]).abs() <= 1e-12 * j[(r, c)].abs(),
                "({r}, {c})"
            );
        }
    }
}

#[test]
fn jacobian_is_finite_over_extreme_states() {
    let plant = Plant::new(PlantParams::default());
    for &i_v in &[-1.0, -15e-3, 0.0, 15e-3, 1.0] {
        for &x_p in &[-0.05, 0.0, 0.15, 0.3, 0.35] {
            for &v_p in &[-5.0, 0.0, 5.0] {
                let x = state(-10e5, 300e5, -1e-3, 1e-3, v_p, x_p);
                let mut j = Jacobian::zeros();
                plant.jacobian(&x, i_v, &mut PortPressures::default(), &mut j);
                assert!(
                    j.iter().all(|v| v.is_finite()),
                    "i_v {i_v}, x_p {x_p}, v_p {v_p}"
                );
                assert_eq!(j[(X_P, 6)], 1.0);
            }
        }
    }
}
