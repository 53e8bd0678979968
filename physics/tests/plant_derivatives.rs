//! Equations of motion (plant.md "Equations of motion") against a hand computation written
//! out from the spec, and finiteness over extreme states.

use servo_physics::plant::{Plant, PortPressures, State, N_STATES, P_1, P_2, X_P};
use servo_physics::{ActuatorParams, BeamParams, PlantParams};

mod common;
use common::bisect;

fn s(dp: f64, r: f64) -> f64 {
    dp / (dp * dp + r * r).powf(0.25)
}

/// φ(x_p) by the law of cosines and θ(x_p) = atan2(C − b), from plant.md's geometry.
fn angles(p: &PlantParams, x: f64) -> (f64, f64) {
    let (b_x, b_y) = (
        p.beam.r_1,
        -p.beam.r_2 - (p.beam.L_0 + p.actuator.stroke / 2.0),
    );
    let (c_x, c_y) = (p.beam.r_1, -p.beam.r_2);
    let (nb, nc) = (
        (b_x * b_x + b_y * b_y).sqrt(),
        (c_x * c_x + c_y * c_y).sqrt(),
    );
    let l = p.beam.L_0 + x;
    let phi =
        b_y.atan2(b_x) - c_y.atan2(c_x) + ((nb * nb + nc * nc - l * l) / (2.0 * nb * nc)).acos();
    let (cx, cy) = (
        phi.cos() * c_x - phi.sin() * c_y,
        phi.sin() * c_x + phi.cos() * c_y,
    );
    (phi, (cy - b_y).atan2(cx - b_x))
}

/// `beta_eff(p)` of plant.md "Entrained air and cavitation", written out.
fn beta_eff(p: &PlantParams, pressure: f64) -> f64 {
    let pt = pressure.max(1.0);
    let a = p.actuator.air_fraction * 1.01325e5;
    p.actuator.beta * (1.0 + a / pt) / (1.0 + a * p.actuator.beta / (pt * pt))
}

/// Five-point first and second differences.
fn d12(f: impl Fn(f64) -> f64, x: f64) -> (f64, f64) {
    let h = 1e-3;
    let (m2, m1, c, p1, p2) = (f(x - 2.0 * h), f(x - h), f(x), f(x + h), f(x + 2.0 * h));
    (
        (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * h),
        (-m2 + 16.0 * m1 - 30.0 * c + 16.0 * p1 - p2) / (12.0 * h * h),
    )
}

/// The eight right-hand sides, written out from plant.md.
fn by_hand(p: &PlantParams, x: [f64; 8], i_v: f64) -> [f64; 8] {
    let [p_1, p_2, p_c11, p_c12, q_11, q_12, v_p, x_p] = x;
    let k_1 = p.actuator.Q_N / (p.actuator.i_N * p.actuator.dp_N.sqrt());
    let i = i_v.clamp(-p.actuator.i_N, p.actuator.i_N);
    let open = k_1 * i.abs() + p.actuator.K_0;
    let (k_pa, k_pb, k_bt, k_at) = if i >= 0.0 {
        (open, p.actuator.K_0, open, p.actuator.K_0)
    } else {
        (p.actuator.K_0, open, p.actuator.K_0, open)
    };
    let r = p.actuator.dp_reg;
    let p_pp = bisect(-1e10, 1e10, |pp| {
        k_pa * s(pp - p_1, r) + k_pb * s(pp - p_2, r) - q_11
    });
    let p_tt = -bisect(-1e10, 1e10, |m| {
        k_at * s(p_1 + m, r) + k_bt * s(p_2 + m, r) - q_12
    });
    let c_1 =
        (p.actuator.V_01 + p.actuator.A_1 * x_p).max(p.actuator.V_01 / 10.0) / beta_eff(p, p_1);
    let c_2 = (p.actuator.V_02 + p.actuator.A_2 * (p.actuator.stroke - x_p))
        .max(p.actuator.V_02 / 10.0)
        / beta_eff(p, p_2);
    let leak = p.actuator.C_pin * (p_1 - p_2);
    let (dphi, ddphi) = d12(|x| angles(p, x).0, x_p);
    let (dtheta, ddtheta) = d12(|x| angles(p, x).1, x_p);
    let (phi, theta) = angles(p, x_p);
    let j_a = p.beam.J_beam + p.beam.m_load * p.beam.r_3 * p.beam.r_3;
    let m = j_a * dphi * dphi + p.beam.J_cyl * dtheta * dtheta + p.beam.m_p;
    let v = (j_a * dphi * ddphi + p.beam.J_cyl * dtheta * ddtheta) * v_p * v_p;
    let g = p.beam.g
        * ((p.beam.beam_moment + p.beam.m_load * p.beam.r_3) * phi.cos() * dphi
            + p.beam.cyl_moment * theta.cos() * dtheta);
    let f_fr = (p.actuator.F_c
        + (p.actuator.F_s - p.actuator.F_c) * (-(v_p / p.actuator.v_s).powi(2)).exp())
        * (v_p / p.actuator.v_th).tanh()
        + p.actuator.sigma * v_p
        + p.beam.b_pin * dphi * dphi * v_p;
    let f_stop = if x_p < 0.0 {
        (p.actuator.k_stop * -x_p + p.actuator.c_stop * -v_p).max(0.0)
    } else if x_p > p.actuator.stroke {
        -(p.actuator.k_stop * (x_p - p.actuator.stroke) + p.actuator.c_stop * v_p).max(0.0)
    } else {
        0.0
    };
    [
        (k_pa * s(p_pp - p_1, r) - k_at * s(p_1 - p_tt, r) - leak - p.actuator.A_1 * v_p) / c_1,
        (k_pb * s(p_pp - p_2, r) - k_bt * s(p_2 - p_tt, r) + leak + p.actuator.A_2 * v_p) / c_2,
        ((p.actuator.p_s - p_c11) / p.actuator.R_11 - q_11) / p.actuator.C_11,
        (q_12 - (p_c12 - p.actuator.p_T) / p.actuator.R_12) / p.actuator.C_12,
        (p_c11 - p_pp) / p.actuator.I_11,
        (p_tt - p_c12) / p.actuator.I_12,
        (p.actuator.A_1 * p_1 - p.actuator.A_2 * p_2 - v - g - f_fr + f_stop) / m,
        v_p,
    ]
}

fn compare(p: PlantParams, x: [f64; 8], i_v: f64) {
    let plant = Plant::new(p);
    let expect = by_hand(&p, x, i_v);
    let state = State::from(x);
    let mut ports = PortPressures::default();
    let got = plant.derivatives(&state, i_v, &mut ports);
    // Scales: each equation's largest term.
    let c_1 =
        (p.actuator.V_01 + p.actuator.A_1 * x[7]).max(p.actuator.V_01 / 10.0) / beta_eff(&p, x[0]);
    let c_2 = (p.actuator.V_02 + p.actuator.A_2 * (p.actuator.stroke - x[7]))
        .max(p.actuator.V_02 / 10.0)
        / beta_eff(&p, x[1]);
    let q = x[4].abs().max(x[5].abs()).max(p.actuator.A_1 * x[6].abs());
    let scales = [
        q / c_1,
        q / c_2,
        expect[2].abs(),
        expect[3].abs(),
        p.actuator.p_s / p.actuator.I_11,
        p.actuator.p_s / p.actuator.I_12,
        (p.actuator.A_1 * x[0].abs() + p.actuator.A_2 * x[1].abs()) / p.beam.m_p,
        1.0,
    ];
    for j in 0..N_STATES {
        assert!(
            (got[j] - expect[j]).abs() <= 1e-9 * scales[j],
            "equation {j}: {} vs {} (scale {})",
            got[j],
            expect[j],
            scales[j]
        );
    }
    // Warm-started again from the returned ports: the same answer.
    let again = plant.derivatives(&state, i_v, &mut ports);
    for j in 0..N_STATES {
        assert!((again[j] - got[j]).abs() <= 1e-12 * scales[j]);
    }
}

#[test]
fn hand_computation_extending_with_positive_current() {
    let x = [50e5, 30e5, 105e5, 3e5, 2e-4, 1.5e-4, 0.05, 0.12];
    compare(PlantParams::default(), x, 5e-3);
}

#[test]
fn hand_computation_negative_current_at_the_upper_stop() {
    let x = [20e5, 80e5, 108e5, 2.2e5, -1e-5, 3e-4, 0.02, 0.301];
    compare(PlantParams::default(), x, -8e-3);
}

#[test]
fn hand_computation_lower_stop_slow_and_saturated() {
    let p = PlantParams {
        beam: BeamParams {
            cyl_moment: 4.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let x = [70e5, 10e5, 100e5, 4e5, 5e-4, 4e-4, -3e-3, -2e-4];
    compare(p, x, 0.05);
}

#[test]
fn hand_computation_near_null_and_stribeck_region() {
    let x = [
        43e5,
        68e5,
        110e5 - 3000.0,
        1e5 + 3000.0,
        5.4e-6,
        5.4e-6,
        4e-3,
        0.2,
    ];
    compare(PlantParams::default(), x, -1.7e-5);
}

#[test]
fn hand_computation_with_a_chamber_near_zero_pressure() {
    // p_1 at 0.02 bar and 30 Pa: the air law's modulus is far below beta there.
    for p_1 in [2e3, 30.0] {
        let x = [p_1, 90e5, 108e5, 1.5e5, 2e-4, 3e-4, -0.2, 0.1];
        compare(PlantParams::default(), x, -12e-3);
        compare(
            PlantParams {
                actuator: ActuatorParams {
                    air_fraction: 1e-2,
                    ..Default::default()
                },
                ..Default::default()
            },
            x,
            -12e-3,
        );
    }
    // Without air, the paper's constant beta.
    let x = [0.5e5, 70e5, 108e5, 1.5e5, 2e-4, 3e-4, -0.2, 0.1];
    compare(
        PlantParams {
            actuator: ActuatorParams {
                air_fraction: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
        x,
        -12e-3,
    );
}

#[test]
fn outputs_follow_the_spec() {
    let p = PlantParams::default();
    let plant = Plant::new(p);
    let x = State::from([50e5, 30e5, 105e5, 3e5, 2e-4, 1.5e-4, 0.05, 0.12]);
    let mut ports = PortPressures::default();
    let o = plant.outputs(&x, 5e-3, &mut ports);
    assert_eq!((o.p_p, o.p_r), (ports.p_p(), ports.p_r()));
    let mut ports_d = PortPressures::default();
    plant.derivatives(&x, 5e-3, &mut ports_d);
    assert!((ports_d.p_p() - o.p_p).abs() < 1e-6 && (ports_d.p_r() - o.p_r).abs() < 1e-6);
    assert!((o.state.f_p - (6.41e-4 * 50e5 - 2.56e-4 * 30e5)).abs() < 1e-9);
    let (phi, _) = angles(&p, 0.12);
    assert!((o.state.phi - phi).abs() < 1e-13);
    assert!((o.state.y_tip - 1.64 * phi.sin()).abs() < 1e-13);
    assert!(!o.state.cavitating);
    // cavitating: either chamber below p_cavitation (0.3 bar by default).
    let mut y = x;
    y[P_2] = 0.29e5;
    assert!(plant.outputs(&y, 0.0, &mut ports).state.cavitating);
    y[P_2] = 0.31e5;
    assert!(!plant.outputs(&y, 0.0, &mut ports).state.cavitating);
    y[P_1] = -1e3;
    assert!(plant.outputs(&y, 0.0, &mut ports).state.cavitating);
    let no_threshold = Plant::new(PlantParams {
        actuator: ActuatorParams {
            p_cavitation: 0.0,
            ..p.actuator
        },
        ..p
    });
    assert!(!no_threshold.outputs(&x, 0.0, &mut ports).state.cavitating);
    y[P_1] = 1e3;
    assert!(!no_threshold.outputs(&y, 0.0, &mut ports).state.cavitating);
    y[P_1] = -1e3;
    assert!(no_threshold.outputs(&y, 0.0, &mut ports).state.cavitating);
}

#[test]
fn finite_over_extreme_states_and_currents() {
    let p = PlantParams::default();
    let plant = Plant::new(p);
    let pressures = [-1e7, 0.0, 1e5, 5e6, 2e7, 1e9];
    let hose = [-1e6, 1e5, 1.2e7];
    let flows = [-0.01, -1e-6, 0.0, 1e-4, 0.05];
    let velocities = [-20.0, -1e-3, 0.0, 1e-5, 20.0];
    let positions = [-0.05, 0.0, 0.15, 0.3, 0.35, 2.0];
    let currents = [-1.0, -p.actuator.i_N, -1e-7, 0.0, 1e-4, p.actuator.i_N, 5.0];
    let mut ports = PortPressures::default();
    let mut n = 0usize;
    for &p_1 in &pressures {
        for &p_2 in &pressures {
            for &p_c11 in &hose {
                for &p_c12 in &hose {
                    for &q_11 in &flows {
                        for &q_12 in &flows {
                            for &v in &velocities {
                                for &x_p in &positions {
                                    for &i in &currents {
                                        let x = State::from([
                                            p_1, p_2, p_c11, p_c12, q_11, q_12, v, x_p,
                                        ]);
                                        if n.is_multiple_of(7) {
                                            ports = PortPressures::default();
                                        }
                                        let d = plant.derivatives(&x, i, &mut ports);
                                        assert!(
                                            d.iter().all(|v| v.is_finite()),
                                            "{x:?} i={i}: {d:?}"
                                        );
                                        assert!(ports.p_p().is_finite() && ports.p_r().is_finite());
                                        n += 1;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(n > 1_000_000);
}

/// Absurd but finite inputs: the result may overflow to ±inf but is never NaN.
#[test]
fn no_nan_for_absurd_finite_inputs() {
    let plant = Plant::new(PlantParams::default());
    let big = [-1e300, -1e150, -1.0, 0.0, 1e-300, 1e150, 1e300];
    let mut ports = PortPressures::default();
    for &a in &big {
        for &b in &big {
            for j in 0..N_STATES {
                let mut x = State::from([43e5, 68e5, 110e5, 1e5, 1e-5, 1e-5, 0.01, 0.1]);
                x[j] = a;
                x[(j + 3) % N_STATES] = b;
                for i in [-1e300, 0.0, 3e-3, 1e300] {
                    let d = plant.derivatives(&x, i, &mut ports);
                    assert!(d.iter().all(|v| !v.is_nan()), "{x:?} i={i}: {d:?}");
                    let o = plant.outputs(&x, i, &mut ports);
                    assert!(
                        !o.p_p.is_nan()
                            && !o.p_r.is_nan()
                            && !o.state.phi.is_nan()
                            && !o.state.y_tip.is_nan()
                    );
                }
            }
        }
    }
    let _ = (P_1, X_P);
}
