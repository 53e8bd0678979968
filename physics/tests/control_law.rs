//! The control law of controller.md: gains (eq. 10), the force demand (eq. 15/21) against
//! plant.md's reference table, flow velocities, clamping, finiteness, and the error dynamics
//! of eq. (9) with an ideal (rigid, incompressible, leak-free) actuator.
#![allow(clippy::expect_used)]

use nalgebra::SVector;
use servo_physics::actuator::friction::friction_force;
use servo_physics::control::law::{
    advance_integral as advance, valve_current, FlowVelocity, Gains, JointSpaceLaw, LawSettings,
};
use servo_physics::control::reference::{evaluate, Profile, ReferenceParams, Trajectory};
use servo_physics::mechanism::beam::Beam;
use servo_physics::mechanism::JointTrajectory;
use servo_physics::{ActuatorParams, BeamParams, PlantParams};
use std::f64::consts::PI;

const I_MAX: f64 = 0.015;

/// The law's N = 1 case on the beam, with scalars in and out (as the 1-dof controller uses it).
struct Law {
    model: PlantParams,
    law: JointSpaceLaw<1, Beam>,
}

/// The law's result for the one actuator.
#[derive(Clone, Copy, Debug)]
struct LawOutput {
    i_v: f64,
    force: f64,
    e: f64,
    e_dot: f64,
    v_f: f64,
    force_saturated: bool,
    current_saturated: bool,
}

impl LawOutput {
    fn saturated(&self) -> bool {
        self.force_saturated || self.current_saturated
    }
}

impl Law {
    fn new(model: PlantParams) -> Self {
        Law {
            model,
            law: JointSpaceLaw::new(
                model.actuator,
                Beam::new(&model.beam, model.actuator.stroke),
            ),
        }
    }

    fn set_model(&mut self, model: PlantParams) {
        *self = Law::new(model);
    }

    fn k_1(&self) -> f64 {
        self.law.k_1()
    }

    fn mechanism(&self) -> &Beam {
        &self.law.mechanism
    }

    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        gains: Gains,
        flow: FlowVelocity,
        leakage_compensation: bool,
        i_max: f64,
        x_p: f64,
        v_p: f64,
        r: Trajectory,
        z: f64,
    ) -> LawOutput {
        let one = |v: f64| SVector::<f64, 1>::new(v);
        let settings = LawSettings {
            gains,
            flow,
            leakage_compensation,
            i_max,
        };
        let reference = JointTrajectory {
            x: one(r.x),
            v: one(r.v),
            a: one(r.a),
        };
        let o = self
            .law
            .evaluate(
                &mut (),
                &settings,
                &one(x_p),
                &one(v_p),
                &reference,
                &one(z),
            )
            .expect("the beam always evaluates");
        LawOutput {
            i_v: o.i_v[0],
            force: o.force[0],
            e: o.e[0],
            e_dot: o.e_dot[0],
            v_f: o.v_f[0],
            force_saturated: o.force_saturated,
            current_saturated: o.current_saturated,
        }
    }
}

fn law() -> Law {
    Law::new(PlantParams::default())
}

fn advance_integral(z: f64, e: f64, h: f64) -> f64 {
    advance(&SVector::<f64, 1>::new(z), &SVector::<f64, 1>::new(e), h)[0]
}

#[test]
fn gains_are_eq_10() {
    let g = Gains::new(10.0 * PI, 1.0);
    assert!((g.k_p - 100.0 * PI * PI).abs() < 1e-12);
    assert!((g.k_v - 20.0 * PI).abs() < 1e-13);
    let g = Gains::new(7.0, 0.3);
    assert_eq!((g.k_p, g.k_v), (49.0, 4.2));
}

#[test]
fn advance_integral_is_forward_euler() {
    assert_eq!(advance_integral(0.5, 2.0, 0.25), 1.0);
    let mut z = 0.0;
    for _ in 0..1000 {
        z = advance_integral(z, 0.002, 1e-3);
    }
    assert!((z - 0.002).abs() < 1e-15);
}

#[test]
fn force_demand_matches_the_reference_table() {
    // plant.md at x_p = 0.15: M = 165.9696 kg, G = 1031.0876 N, V/v_p² = −24.6070 kg/m,
    // φ' = 0.961538 rad/m.
    let (m, g, v_coeff, dphi) = (165.9696, 1031.0876, -24.6070, 0.961538);
    let law = law();
    let p = law.model;
    let gains = Gains::new(10.0 * PI, 1.0);
    let r = Trajectory {
        x: 0.151,
        v: 0.01,
        a: 0.5,
    };
    for v_p in [0.0, 0.05, -0.2, 2e-4] {
        let out = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            I_MAX,
            0.15,
            v_p,
            r,
            0.0,
        );
        let (e, e_dot) = (0.001, 0.01 - v_p);
        assert!((out.e - e).abs() < 1e-15 && (out.e_dot - e_dot).abs() < 1e-15);
        // F_fr of plant.md, written out.
        let f_fr = (p.actuator.F_c
            + (p.actuator.F_s - p.actuator.F_c) * (-(v_p / p.actuator.v_s).powi(2)).exp())
            * (v_p / p.actuator.v_th).tanh()
            + p.actuator.sigma * v_p
            + p.beam.b_pin * dphi * dphi * v_p;
        let want = m * (r.a + gains.k_v * e_dot + gains.k_p * e) + v_coeff * v_p * v_p + g + f_fr;
        assert!(
            (out.force - want).abs() < 2e-3,
            "v_p = {v_p}: {} vs {want}",
            out.force
        );
    }
}

#[test]
fn current_is_the_inversion_of_the_force_at_the_flow_velocity() {
    let law = law();
    let gains = Gains::new(10.0 * PI, 1.0);
    let r = Trajectory {
        x: 0.15,
        v: 0.2,
        a: -1.0,
    };
    for (x_p, v_p, z) in [
        (0.1495, 0.19, 1e-5),
        (0.1502, 0.21, -3e-5),
        (0.15, -0.01, 0.0),
    ] {
        for lambda in [false, true] {
            let c = law.evaluate(
                gains,
                FlowVelocity::Corrected,
                lambda,
                I_MAX,
                x_p,
                v_p,
                r,
                z,
            );
            let want_vf = r.v + gains.k_v * (r.x - x_p) + gains.k_p * z;
            assert!((c.v_f - want_vf).abs() < 1e-15, "{c:?}");
            let inv = valve_current(&law.model.actuator, law.k_1(), c.force, c.v_f, lambda);
            assert!(
                !c.current_saturated && !c.force_saturated && !c.saturated(),
                "{c:?}"
            );
            assert_eq!(c.i_v, inv.i_v);
            let m = law.evaluate(gains, FlowVelocity::Measured, lambda, I_MAX, x_p, v_p, r, z);
            assert_eq!(m.v_f, v_p);
            assert_eq!(m.force, c.force); // F does not depend on the flow velocity choice
            assert_eq!(
                m.i_v,
                valve_current(&law.model.actuator, law.k_1(), m.force, v_p, lambda).i_v
            );
        }
    }
}

#[test]
fn measured_flow_velocity_gives_no_current_at_standstill() {
    // controller.md: with v_f = v_p the servo cannot start from rest, whatever the error.
    let law = law();
    let gains = Gains::new(10.0 * PI, 1.0);
    for e in [-0.05, -0.002, 0.002, 0.05] {
        let r = Trajectory {
            x: 0.1 + e,
            v: 0.0,
            a: 0.0,
        };
        let m = law.evaluate(
            gains,
            FlowVelocity::Measured,
            false,
            I_MAX,
            0.1,
            0.0,
            r,
            0.0,
        );
        assert_eq!(m.i_v, 0.0, "e = {e}");
        let m1 = law.evaluate(gains, FlowVelocity::Measured, true, I_MAX, 0.1, 0.0, r, 0.0);
        assert!(
            (m1.i_v + law.model.actuator.K_0 / law.k_1()).abs() < 1e-18,
            "e = {e}: {m1:?}"
        );
        // The corrected law pushes towards the reference.
        let c = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            I_MAX,
            0.1,
            0.0,
            r,
            0.0,
        );
        assert_eq!(c.i_v > 0.0, e > 0.0, "e = {e}: {c:?}");
    }
}

#[test]
fn current_is_clamped_and_flagged() {
    let law = law();
    let gains = Gains::new(10.0 * PI, 1.0);
    for (e, sign) in [(0.05, 1.0), (-0.05, -1.0)] {
        let r = Trajectory {
            x: 0.15 + e,
            v: 0.0,
            a: 0.0,
        };
        let out = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            I_MAX,
            0.15,
            0.0,
            r,
            0.0,
        );
        let raw = valve_current(&law.model.actuator, law.k_1(), out.force, out.v_f, false);
        assert!(raw.i_v.abs() > I_MAX, "{raw:?}");
        assert_eq!(out.i_v, sign * I_MAX);
        assert!(out.current_saturated && out.saturated());
        let small = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            0.002,
            0.15,
            0.0,
            r,
            0.0,
        );
        assert_eq!(small.i_v, sign * 0.002);
    }
    // A demand beyond the actuator's force: force saturation, still finite and clamped.
    let r = Trajectory {
        x: 0.15,
        v: 0.1,
        a: 1e4,
    };
    let out = law.evaluate(
        gains,
        FlowVelocity::Corrected,
        false,
        I_MAX,
        0.15,
        0.1,
        r,
        0.0,
    );
    assert!(
        out.force > law.model.actuator.p_s * law.model.actuator.A_1,
        "{out:?}"
    );
    assert!(
        out.force_saturated && out.saturated() && out.i_v.is_finite() && out.i_v.abs() <= I_MAX
    );
}

fn finite(o: &LawOutput) -> bool {
    [o.i_v, o.force, o.e, o.e_dot, o.v_f]
        .iter()
        .all(|v| v.is_finite())
}

#[test]
fn never_nan_for_finite_inputs() {
    let law = law();
    let mut n = 0;
    for omega in [0.0, 2.5 * PI, 1e4] {
        let gains = Gains::new(omega, 1.0);
        for x_p in [-1e3, -0.5, -1e-3, 0.0, 0.15, 0.3, 0.31, 5.0, 1e6] {
            for v_p in [-1e3, -1.0, -1e-9, 0.0, 2.0, 1e3] {
                for r in [
                    Trajectory {
                        x: 0.15,
                        v: 0.0,
                        a: 0.0,
                    },
                    Trajectory {
                        x: -2.0,
                        v: 50.0,
                        a: -1e6,
                    },
                    Trajectory {
                        x: 1e3,
                        v: -1e3,
                        a: 1e9,
                    },
                ] {
                    for z in [-1e3, 0.0, 1e-3] {
                        for flow in [FlowVelocity::Measured, FlowVelocity::Corrected] {
                            for lambda in [false, true] {
                                for i_max in [0.0, I_MAX, f64::MAX] {
                                    let o =
                                        law.evaluate(gains, flow, lambda, i_max, x_p, v_p, r, z);
                                    assert!(finite(&o), "{x_p} {v_p} {r:?} {z}: {o:?}");
                                    assert!(o.i_v.abs() <= i_max);
                                    n += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(n > 10_000);
}

/// The ideal actuator: the piston moves at exactly the flow velocity the law asks for
/// (rigid, incompressible, leak-free). Returns e(t_k) on the grid t_k = k·h.
fn ideal_actuator(gains: Gains, profile: Profile, x_0: f64, h: f64, t_end: f64) -> Vec<(f64, f64)> {
    let law = law();
    let rp = ReferenceParams::default();
    let (mut x_p, mut z) = (x_0, 0.0);
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * h;
        let r = evaluate(profile, &rp, t);
        // v_f does not depend on v_p in the corrected law: one call gives it, the second one
        // evaluates the law at the actual piston velocity v_p = v_f.
        let v_f = law
            .evaluate(
                gains,
                FlowVelocity::Corrected,
                false,
                f64::MAX,
                x_p,
                0.0,
                r,
                z,
            )
            .v_f;
        let o = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            f64::MAX,
            x_p,
            v_f,
            r,
            z,
        );
        assert!(
            (o.e_dot + gains.k_v * o.e + gains.k_p * z).abs() < 1e-12,
            "{o:?}"
        );
        out.push((t, o.e));
        x_p += h * v_f;
        z = advance_integral(z, o.e, h);
    }
    out
}

/// e(t) of ë + K_v ė + K_p e = 0 with e(0) = e_0, ė(0) = −K_v·e_0 (z(0) = 0).
fn analytic(omega: f64, zeta: f64, e_0: f64, t: f64) -> f64 {
    if (zeta - 1.0).abs() < 1e-12 {
        e_0 * (1.0 - omega * t) * (-omega * t).exp()
    } else {
        let w_d = omega * (1.0 - zeta * zeta).sqrt();
        (-zeta * omega * t).exp() * e_0 * ((w_d * t).cos() - zeta * omega / w_d * (w_d * t).sin())
    }
}

#[test]
fn ideal_actuator_follows_the_error_dynamics_of_eq_9() {
    let e_0 = 0.002;
    for (omega, zeta, profile) in [
        (10.0 * PI, 1.0, Profile::Hold),
        (10.0 * PI, 1.0, Profile::Quintic),
        (5.0 * PI, 0.5, Profile::Quintic),
    ] {
        let gains = Gains::new(omega, zeta);
        let x_start = ReferenceParams::default().x_start;
        let run = ideal_actuator(gains, profile, x_start - e_0, 1e-6, 1.0);
        let mut worst: f64 = 0.0;
        for &(t, e) in run.iter().step_by(1000) {
            worst = worst.max((e - analytic(omega, zeta, e_0, t)).abs());
        }
        // Forward Euler at h = 1e-6: global error O(h·ω) relative to e_0.
        assert!(
            worst < 2e-4 * e_0,
            "ω={omega} ζ={zeta} {profile:?}: worst {worst}"
        );
        if zeta == 1.0 {
            // 2 % settling time of the critically damped error. With ė(0) = −K_v·e_0 (the
            // piston jumps to v_f at once) the last 2 % crossing of e_0(1 − ωt)e^(−ωt) is at
            // (ωt − 1)e^(−ωt) = 0.02, i.e. ωt = 5.39; the 5.83/ω of controller.md item 2 is
            // the ė(0) = 0 response (1 + ωt)e^(−ωt), which a compressible plant approaches.
            let mut lo_hi = (2.0f64, 20.0f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo_hi.0 + lo_hi.1);
                if (mid - 1.0) * (-mid).exp() > 0.02 {
                    lo_hi.0 = mid
                } else {
                    lo_hi.1 = mid
                }
            }
            let x_s = lo_hi.0;
            assert!((x_s - 5.39).abs() < 0.01, "{x_s}");
            let settle = run
                .iter()
                .rev()
                .find(|&&(_, e)| e.abs() > 0.02 * e_0)
                .map_or(0.0, |&(t, _)| t);
            assert!(
                (settle * omega - x_s).abs() < 1e-3,
                "{profile:?}: t_s·ω = {} vs {x_s}",
                settle * omega
            );
        }
    }
}

#[test]
fn ideal_motion_is_consistent_with_the_rigid_body_force() {
    // Along the ideal motion v_p = v_f, the demand F equals the rigid-body force of that
    // motion, M·dv_f/dt + V + G + F_fr (because dv_f/dt = a_ref + K_v·ė + K_p·e): the
    // assumption v_p = v_f is self-consistent with eq. (16).
    let law = law();
    let p = law.model;
    let gains = Gains::new(10.0 * PI, 1.0);
    let rp = ReferenceParams::default();
    let h = 1e-6;
    let (mut x_p, mut z) = (0.098, 0.0);
    let mut run = Vec::new(); // (x_p, v_f, F) at t_k = k·h
    for k in 0..700_000usize {
        let r = evaluate(Profile::Quintic, &rp, k as f64 * h);
        let v_f = law
            .evaluate(
                gains,
                FlowVelocity::Corrected,
                false,
                f64::MAX,
                x_p,
                0.0,
                r,
                z,
            )
            .v_f;
        let o = law.evaluate(
            gains,
            FlowVelocity::Corrected,
            false,
            f64::MAX,
            x_p,
            v_f,
            r,
            z,
        );
        run.push((x_p, v_f, o.force));
        x_p += h * v_f;
        z = advance_integral(z, o.e, h);
    }
    let mut checked = 0;
    for k in (1..run.len() - 1).step_by(25_000) {
        let (x, v, force) = run[k];
        let dvdt = (run[k + 1].1 - run[k - 1].1) / (2.0 * h);
        let d = law.mechanism().dynamics(x);
        let rigid = d.m * dvdt
            + d.v_coeff * v * v
            + d.g
            + friction_force(&p.actuator, v, law.mechanism().pin_damping(d.kin.dphi));
        // Euler on the grid: O(h·K_v) relative to the inertial force M·dv_f/dt.
        let tol = 1e-4 * (d.m * dvdt).abs() + 1e-3;
        assert!(
            (force - rigid).abs() < tol,
            "t = {}: {force} vs {rigid}",
            k as f64 * h
        );
        checked += 1;
    }
    assert_eq!(checked, 28);
}

#[test]
fn set_model_rebuilds_the_cached_terms() {
    let mut law = law();
    let gains = Gains::new(10.0 * PI, 1.0);
    // e = ė = 0, a_ref = 0, v_p tiny: F = G + F_fr up to a negligible V.
    let r = Trajectory {
        x: 0.15,
        v: 1e-3,
        a: 0.0,
    };
    let before = law.evaluate(
        gains,
        FlowVelocity::Corrected,
        false,
        I_MAX,
        0.15,
        1e-3,
        r,
        0.0,
    );
    let heavier = PlantParams {
        actuator: ActuatorParams {
            Q_N: 2.0 * PlantParams::default().actuator.Q_N,
            ..law.model.actuator
        },
        beam: BeamParams {
            m_load: 120.0,
            ..law.model.beam
        },
    };
    law.set_model(heavier);
    assert_eq!(law.k_1(), heavier.k_1());
    let after = law.evaluate(
        gains,
        FlowVelocity::Corrected,
        false,
        I_MAX,
        0.15,
        1e-3,
        r,
        0.0,
    );
    // Gravity at x_p = 0.15 (φ = 0): G = g·(beam_moment + m_load·r_3)·φ'.
    let dg = 9.81 * 60.0 * 1.64 * 0.961538;
    assert!(
        (after.force - before.force - dg).abs() < 0.01,
        "{} {}",
        after.force,
        before.force
    );
    assert!(after.i_v < before.i_v); // twice the valve gain (and a larger force)
}
