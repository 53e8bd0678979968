//! The law's partial derivatives ([`JointSpaceLaw::partials`]) against central differences of
//! the law itself, on the beam (N = 1): every block (q, q̇, z, x_ref, v_ref, a_ref), both
//! flow velocities, both quadrants, with and without force saturation; zero rows where the
//! current is clamped.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use nalgebra::SVector;
use servo_physics::control::{
    FlowVelocity, Gains, JointSpaceLaw, JointTrajectory, LawSettings, WRT_A_REF, WRT_Q, WRT_QD,
    WRT_V_REF, WRT_X_REF, WRT_Z,
};
use servo_physics::mechanism::beam::Beam;
use servo_physics::PlantParams;

type V1 = SVector<f64, 1>;

#[derive(Clone, Copy)]
struct Point {
    q: f64,
    qd: f64,
    z: f64,
    x_ref: f64,
    v_ref: f64,
    a_ref: f64,
}

impl Point {
    fn get(&self, w: usize) -> f64 {
        [self.q, self.qd, self.z, self.x_ref, self.v_ref, self.a_ref][w]
    }
    fn with(&self, w: usize, v: f64) -> Point {
        let mut p = *self;
        match w {
            WRT_Q => p.q = v,
            WRT_QD => p.qd = v,
            WRT_Z => p.z = v,
            WRT_X_REF => p.x_ref = v,
            WRT_V_REF => p.v_ref = v,
            _ => p.a_ref = v,
        }
        p
    }
}

fn law() -> JointSpaceLaw<1, Beam> {
    let p = PlantParams::default();
    JointSpaceLaw::new(p.actuator, Beam::new(&p.beam, p.actuator.stroke))
}

fn evaluate(law: &JointSpaceLaw<1, Beam>, s: &LawSettings, p: &Point) -> (f64, f64, f64) {
    let one = V1::new;
    let reference = JointTrajectory {
        x: one(p.x_ref),
        v: one(p.v_ref),
        a: one(p.a_ref),
    };
    let out = law
        .evaluate(&mut (), s, &one(p.q), &one(p.qd), &reference, &one(p.z))
        .unwrap();
    (out.i_v[0], out.force[0], out.i_unclamped[0])
}

#[test]
fn partials_equal_central_differences_of_the_law() {
    let law = law();
    let points = [
        // Extending at 5 cm/s with a 1 mm error, mid stroke.
        Point {
            q: 0.12,
            qd: 0.05,
            z: 2e-5,
            x_ref: 0.121,
            v_ref: 0.06,
            a_ref: 0.3,
        },
        // Retracting (the other quadrant), near the bottom.
        Point {
            q: 0.04,
            qd: -0.08,
            z: -1e-5,
            x_ref: 0.039,
            v_ref: -0.09,
            a_ref: -0.5,
        },
        // At rest on the hold point.
        Point {
            q: 0.10,
            qd: 1e-4,
            z: 0.0,
            x_ref: 0.1001,
            v_ref: 0.0,
            a_ref: 0.0,
        },
    ];
    let mut checked = 0;
    for flow in [FlowVelocity::Measured, FlowVelocity::Corrected] {
        for leak in [false, true] {
            let s = LawSettings {
                gains: Gains::new(15.0, 1.0),
                flow,
                leakage_compensation: leak,
                i_max: 1.0, // no clamp here
            };
            for p in &points {
                let one = V1::new;
                let reference = JointTrajectory {
                    x: one(p.x_ref),
                    v: one(p.v_ref),
                    a: one(p.a_ref),
                };
                let out = law
                    .evaluate(&mut (), &s, &one(p.q), &one(p.qd), &reference, &one(p.z))
                    .unwrap();
                let d = law
                    .partials(&mut (), &s, &one(p.q), &one(p.qd), &reference, &out)
                    .unwrap();
                for w in 0..6 {
                    let x = p.get(w);
                    // Typical sizes of q, q̇, z, x_ref, v_ref, a_ref (roundoff vs truncation).
                    let typical = [0.1, 0.01, 1e-4, 0.1, 0.01, 1.0][w];
                    let h = 1e-5 * x.abs().max(typical);
                    let (ip, fp, _) = evaluate(&law, &s, &p.with(w, x + h));
                    let (im, fm, _) = evaluate(&law, &s, &p.with(w, x - h));
                    let (di, df) = ((ip - im) / (2.0 * h), (fp - fm) / (2.0 * h));
                    let close =
                        |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs().max(a.abs()) + 1e-12;
                    assert!(
                        close(d.di[w][(0, 0)], di),
                        "{flow:?} leak {leak} q {} wrt {w}: di {} vs {di}",
                        p.q,
                        d.di[w][(0, 0)]
                    );
                    assert!(
                        close(d.df[w][(0, 0)], df),
                        "{flow:?} wrt {w}: dF {} vs {df}",
                        d.df[w][(0, 0)]
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 2 * 2 * 3 * 6);
}

#[test]
fn a_clamped_current_has_no_slope_and_a_saturated_force_none_through_the_force() {
    let law = law();
    let one = V1::new;
    let reference = JointTrajectory {
        x: one(0.2),
        v: one(0.0),
        a: one(0.0),
    };
    // 10 cm of error at omega = 30: far beyond i_max.
    let s = LawSettings {
        gains: Gains::new(30.0, 1.0),
        flow: FlowVelocity::Corrected,
        leakage_compensation: false,
        i_max: 0.015,
    };
    let out = law
        .evaluate(&mut (), &s, &one(0.1), &one(0.0), &reference, &one(0.0))
        .unwrap();
    assert!(out.current_saturated);
    let d = law
        .partials(&mut (), &s, &one(0.1), &one(0.0), &reference, &out)
        .unwrap();
    assert!(d.di.iter().all(|b| b[(0, 0)] == 0.0));
    assert!(d.df[WRT_Q][(0, 0)] != 0.0, "the force still depends on q");
    // A force demand beyond the actuator (a huge acceleration): D_min is used, so the
    // current no longer depends on the force, only on the flow velocity.
    let reference = JointTrajectory {
        x: one(0.1),
        v: one(0.05),
        a: one(1e6),
    };
    let s = LawSettings { i_max: 1e9, ..s };
    let out = law
        .evaluate(&mut (), &s, &one(0.1), &one(0.05), &reference, &one(0.0))
        .unwrap();
    assert!(out.force_saturated);
    let d = law
        .partials(&mut (), &s, &one(0.1), &one(0.05), &reference, &out)
        .unwrap();
    assert_eq!(d.di[WRT_A_REF][(0, 0)], 0.0);
    assert!(d.di[WRT_V_REF][(0, 0)] > 0.0);
}
