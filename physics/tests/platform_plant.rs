//! The Stewart platform plant (`stewart.md` "Plant"): the static equilibrium (stationary,
//! the spec's numbers, workspace refusals), the equations of motion against the legs'
//! actuator and the rigid body written out, and the Jacobian against central differences.
#![allow(clippy::unwrap_used)]

use nalgebra::Vector6;
use servo_physics::actuator::{Actuator, Hydraulics};
use servo_physics::mechanism::stewart::{Pose, LEGS};
use servo_physics::platform::jacobian::Jacobian;
use servo_physics::platform::{
    body, leg, LegPorts, PlatformPlant, State, BODY, N_STATES, OMEGA, QUAT, VEL,
};
use servo_physics::StewartParams;

fn plant() -> PlatformPlant {
    PlatformPlant::new(StewartParams::default())
}

/// Scales of the states' rates: each leg's as the actuator's at rest, the body's 1.
fn assert_stationary(plant: &PlatformPlant, x: &State, i: &Vector6<f64>, ports: &LegPorts) {
    let mut ports = *ports;
    let d = plant.derivatives(x, i, &mut ports);
    let a = &plant.params.actuator;
    for k in 0..LEGS {
        let q = x[leg(k) + 4].abs().max(1e-9);
        let scales = [
            q * a.beta / a.V_01,
            q * a.beta / a.V_02,
            q / a.C_11,
            q / a.C_12,
            a.p_s / a.I_11,
            a.p_s / a.I_12,
        ];
        let rates = d.fixed_rows::<6>(leg(k));
        for (c, (r, s)) in rates.iter().zip(scales).enumerate() {
            assert!(r.abs() <= 1e-9 * s, "leg {k} rate {c} = {r} (scale {s})");
        }
    }
    for (c, r) in d.iter().enumerate().skip(BODY) {
        assert!(r.abs() < 1e-9, "body rate {} = {r}", c - BODY);
    }
}

#[test]
fn equilibrium_at_home_is_stationary_with_the_spec_numbers() {
    let plant = plant();
    let eq = plant.equilibrium(&[0.0; 6]).unwrap();
    assert_stationary(&plant, &eq.state, &eq.i_hold, &eq.ports);
    for k in 0..LEGS {
        assert!((eq.forces[k] - 452.378).abs() < 5e-3, "{}", eq.forces[k]);
        assert!(
            (eq.i_hold[k] * 1e3 + 0.02798).abs() < 5e-6,
            "{}",
            eq.i_hold[k]
        );
    }
    let out = plant.outputs(&eq.state);
    assert!(out.pose.iter().all(|v| v.abs() < 1e-12), "{:?}", out.pose);
    assert!((out.f_leg - eq.forces).amax() < 1e-6);
    assert!(!out.cavitating);
}

#[test]
fn equilibrium_at_a_displaced_pose_is_stationary_and_reports_that_pose() {
    let plant = plant();
    let d = [0.05, -0.02, 0.10, 0.02, 5f64.to_radians(), -0.03];
    let eq = plant.equilibrium(&d).unwrap();
    assert_stationary(&plant, &eq.state, &eq.i_hold, &eq.ports);
    let out = plant.outputs(&eq.state);
    for (c, (got, want)) in out.pose.iter().zip(d).enumerate() {
        assert!((got - want).abs() < 1e-12, "{c}: {got} vs {want}");
    }
    // Each leg holds its own force: A_1·p_1 − A_2·p_2 = f_k at rest.
    let a = &plant.params.actuator;
    for k in 0..LEGS {
        let f = a.A_1 * out.p_1[k] - a.A_2 * out.p_2[k];
        assert!((f - eq.forces[k]).abs() < 1e-6, "leg {k}");
    }
    assert!(
        eq.forces.iter().any(|&f| (f - eq.forces[0]).abs() > 10.0),
        "a tilted pose loads the legs unevenly"
    );
}

#[test]
fn poses_outside_the_workspace_are_refused_naming_the_leg() {
    let plant = plant();
    let err = plant
        .equilibrium(&[0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert!(err.contains("leg 1") && err.contains("stroke"), "{err}");
    let err = plant
        .equilibrium(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.2])
        .unwrap_err();
    assert!(err.contains("stroke") || err.contains("singular"), "{err}");
}

#[test]
fn the_equations_of_motion_are_the_legs_actuator_and_the_rigid_body() {
    let plant = plant();
    let eq = plant
        .equilibrium(&[0.02, 0.01, 0.05, 0.03, -0.02, 0.04])
        .unwrap();
    let mut x = eq.state;
    x[VEL] = 0.1;
    x[VEL + 2] = -0.05;
    x[OMEGA + 1] = 0.2;
    for k in 0..LEGS {
        x[leg(k)] += 3e5 * k as f64;
    }
    let i = Vector6::from_fn(|k, _| 1e-3 * (k as f64 - 2.5));
    let mut ports = eq.ports;
    let d = plant.derivatives(&x, &i, &mut ports);
    let (legs, xdot, f) = plant.leg_state(&x);
    let actuator = Actuator::new(plant.params.actuator);
    for k in 0..LEGS {
        let h: Hydraulics = x.fixed_rows::<6>(leg(k)).into_owned();
        let mut p = eq.ports[k];
        let want = actuator.rates(&h, legs.x[k], xdot[k], i[k], &mut p);
        assert!(
            (d.fixed_rows::<6>(leg(k)) - want).amax() <= 1e-9 * want.amax(),
            "leg {k}"
        );
        assert_eq!(f[k], actuator.force(&h, legs.x[k], xdot[k], 0.0));
    }
    // The body: ṗ = v, and the accelerations of the platform under those forces.
    let b = body(&x);
    let pose = Pose {
        p: b.fixed_rows::<3>(0).into_owned(),
        r: servo_physics::mechanism::stewart::quaternion_rotation(
            &b.fixed_rows::<4>(3).into_owned(),
        ),
    };
    let (dv, dw) =
        plant
            .platform
            .accelerations(&pose.r, &b.fixed_rows::<3>(10).into_owned(), &legs, &f);
    assert_eq!(d.fixed_rows::<3>(BODY), b.fixed_rows::<3>(7));
    assert!(
        (d.fixed_rows::<3>(VEL) - dv).amax() < 1e-12
            && (d.fixed_rows::<3>(OMEGA) - dw).amax() < 1e-12
    );
}

/// Central differences of the derivatives, each port solve warm-started from the exact
/// ports at x.
fn central(plant: &PlatformPlant, x: &State, i: &Vector6<f64>, base: &LegPorts) -> Jacobian {
    let mut j = Jacobian::zeros();
    for c in 0..N_STATES {
        let scale = if c < BODY {
            [1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4][c % 6]
        } else {
            [
                1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2,
            ][c - BODY]
        };
        let h = 1e-6 * x[c].abs().max(scale);
        let (mut xp, mut xm) = (*x, *x);
        xp[c] += h;
        xm[c] -= h;
        let (mut wp, mut wm) = (*base, *base);
        let col = (plant.derivatives(&xp, i, &mut wp) - plant.derivatives(&xm, i, &mut wm))
            / (xp[c] - xm[c]);
        j.set_column(c, &col);
    }
    j
}

#[test]
fn the_jacobian_matches_central_differences() {
    let plant = plant();
    let eq = plant
        .equilibrium(&[0.03, -0.01, 0.06, 0.04, 0.02, -0.05])
        .unwrap();
    let cases: Vec<(&str, State, Vector6<f64>)> = {
        let mut moving = eq.state;
        moving[VEL] = 0.2;
        moving[VEL + 1] = -0.1;
        moving[VEL + 2] = 0.15;
        moving[OMEGA] = 0.3;
        moving[OMEGA + 2] = -0.2;
        for k in 0..LEGS {
            moving[leg(k)] += 4e5 * (k as f64 - 2.0);
            moving[leg(k) + 4] += 1e-5 * k as f64;
        }
        // The quaternion is normalised where used: its norm must not change the physics, and
        // the Jacobian's quaternion columns must carry the 1/|q|.
        let mut unnormalised = moving;
        for c in 0..4 {
            unnormalised[QUAT + c] *= 1.25;
        }
        vec![
            ("equilibrium", eq.state, eq.i_hold),
            (
                "moving, quaternion of norm 1.25",
                unnormalised,
                Vector6::from_fn(|k, _| 2e-3 * (k as f64 - 2.5)),
            ),
            (
                "moving, currents both ways",
                moving,
                Vector6::from_fn(|k, _| 3e-3 * (k as f64 - 2.5)),
            ),
            (
                "moving, saturated",
                moving,
                Vector6::from_fn(|k, _| if k % 2 == 0 { 20e-3 } else { -20e-3 }),
            ),
        ]
    };
    for (name, x, i) in cases {
        let mut ports = eq.ports;
        let mut base = eq.ports;
        plant.derivatives(&x, &i, &mut base);
        let mut j = Jacobian::zeros();
        plant.jacobian(&x, &i, &mut ports, &mut j);
        let fd = central(&plant, &x, &i, &base);
        for r in 0..N_STATES {
            let scale = j.row(r).abs().max().max(fd.row(r).abs().max()).max(1e-300);
            for c in 0..N_STATES {
                let dev = (j[(r, c)] - fd[(r, c)]).abs() / scale;
                assert!(
                    dev < 1e-6,
                    "{name}: entry ({r}, {c}) analytic {:e}, central {:e}",
                    j[(r, c)],
                    fd[(r, c)]
                );
            }
        }
        // Legs couple only through the body.
        for k in 0..LEGS {
            for m in 0..LEGS {
                if k != m {
                    assert_eq!(
                        j.fixed_view::<6, 6>(leg(k), leg(m)).amax(),
                        0.0,
                        "{name}: legs {k}, {m}"
                    );
                }
            }
        }
    }
}
