//! Inverse kinematics against the mechanism's forward kinematics (round trips across the
//! stroke, in beam and tip space), against plant.md's reference table, and its chain-rule
//! derivatives against finite differences of the maps along smooth task trajectories.

use servo_physics::control::kinematics::{
    beam_angle_map, joint_from_beam_angle, joint_map, to_joint, Space,
};
use servo_physics::control::reference::Trajectory;
use servo_physics::mechanism::beam::Beam;
use servo_physics::PlantParams;

fn setup() -> (PlantParams, Beam) {
    let p = PlantParams::default();
    let m = Beam::new(&p.beam, p.actuator.stroke);
    (p, m)
}

fn rest(x: f64) -> Trajectory {
    Trajectory { x, v: 0.0, a: 0.0 }
}

fn stroke_points(p: &PlantParams) -> impl Iterator<Item = f64> + '_ {
    (0..=30).map(move |k| p.actuator.stroke * k as f64 / 30.0)
}

#[test]
fn eyes_are_those_of_plant_md() {
    let (p, m) = setup();
    let b = m.base_eye();
    let c = m.rod_eye();
    assert!(
        (b[0] - p.beam.r_1).abs() < 1e-15
            && (b[1] + p.beam.r_2 + p.beam.L_0 + 0.5 * p.actuator.stroke).abs() < 1e-15
    );
    assert!((c[0] - p.beam.r_1).abs() < 1e-15 && (c[1] + p.beam.r_2).abs() < 1e-15);
    // Horizontal beam at mid-stroke (plant.md).
    assert!((joint_from_beam_angle(&m, 0.0) - 0.5 * p.actuator.stroke).abs() < 1e-14);
}

#[test]
fn round_trip_through_the_forward_kinematics() {
    let (p, m) = setup();
    for x_p in stroke_points(&p) {
        let phi = m.kinematics(x_p).phi;
        let y = p.beam.r_3 * phi.sin();
        assert!(
            (joint_from_beam_angle(&m, phi) - x_p).abs() < 1e-12,
            "x_p = {x_p}"
        );
        let beam = to_joint(&m, p.beam.r_3, Space::Beam, rest(phi));
        let tip = to_joint(&m, p.beam.r_3, Space::Tip, rest(y));
        for (name, r) in [("beam", beam), ("tip", tip)] {
            match r {
                Ok(j) => {
                    assert!((j.x - x_p).abs() < 1e-12, "{name} x_p = {x_p}: {j:?}");
                    assert_eq!((j.v, j.a), (0.0, 0.0));
                }
                Err(e) => panic!("{name} at x_p = {x_p}: {e}"),
            }
        }
    }
    // Joint space passes through unchanged.
    let t = Trajectory {
        x: 0.12,
        v: -0.3,
        a: 2.0,
    };
    assert_eq!(to_joint(&m, p.beam.r_3, Space::Joint, t), Ok(t));
}

#[test]
fn slopes_match_the_reference_table_of_plant_md() {
    // plant.md: (x_p, φ in deg, φ' in rad/m), computed independently.
    let (p, m) = setup();
    let table = [
        (0.00, -8.3663f64, 0.993138),
        (0.10, -2.7619, 0.967218),
        (0.15, 0.0000, 0.961538),
        (0.30, 8.2467, 0.960928),
    ];
    for (x_p, phi_deg, dphi) in table {
        let phi = phi_deg.to_radians();
        // A unit beam rate maps to v_p = dx_p/dφ = 1/φ'.
        let j = match to_joint(
            &m,
            p.beam.r_3,
            Space::Beam,
            Trajectory {
                x: phi,
                v: 1.0,
                a: 0.0,
            },
        ) {
            Ok(j) => j,
            Err(e) => panic!("{e}"),
        };
        assert!((j.x - x_p).abs() < 2e-6, "x_p {x_p}: {j:?}"); // table φ has 1e-4 deg
        assert!(
            (j.v * dphi - 1.0).abs() < 2e-6,
            "slope at {x_p}: {} vs {}",
            j.v,
            1.0 / dphi
        );
    }
}

#[test]
fn map_derivatives_match_finite_differences() {
    let (p, m) = setup();
    let (b, c, l_0) = (m.base_eye(), m.rod_eye(), p.beam.L_0);
    let h = 1e-5;
    for x_p in stroke_points(&p) {
        let phi = m.kinematics(x_p).phi;
        let f = |u: f64| joint_map(b, c, l_0, u).map_or(f64::NAN, |j| j.f);
        let jet = match joint_map(b, c, l_0, phi) {
            Some(j) => j,
            None => panic!("no jet at {phi}"),
        };
        let d1 = (f(phi + h) - f(phi - h)) / (2.0 * h);
        let d2 = (f(phi + h) - 2.0 * f(phi) + f(phi - h)) / (h * h);
        assert!(
            (jet.df - d1).abs() < 1e-8,
            "x_p' at {x_p}: {} vs {d1}",
            jet.df
        );
        assert!(
            (jet.ddf - d2).abs() < 1e-4,
            "x_p'' at {x_p}: {} vs {d2}",
            jet.ddf
        );
        // dx_p/dφ is the reciprocal of the forward φ'(x_p) and d²x_p/dφ² = −φ''/φ'³.
        let k = m.kinematics(x_p);
        assert!((jet.df * k.dphi - 1.0).abs() < 1e-10, "at {x_p}");
        assert!(
            (jet.ddf + k.ddphi / k.dphi.powi(3)).abs() < 1e-8 * (1.0 + jet.ddf.abs()),
            "at {x_p}"
        );

        let y = p.beam.r_3 * phi.sin();
        let g = |u: f64| beam_angle_map(p.beam.r_3, u).map_or(f64::NAN, |j| j.f);
        let jy = match beam_angle_map(p.beam.r_3, y) {
            Some(j) => j,
            None => panic!("no jet at {y}"),
        };
        let e1 = (g(y + h) - g(y - h)) / (2.0 * h);
        let e2 = (g(y + h) - 2.0 * g(y) + g(y - h)) / (h * h);
        assert!((jy.df - e1).abs() < 1e-9, "phi' at {y}: {} vs {e1}", jy.df);
        assert!(
            (jy.ddf - e2).abs() < 1e-4,
            "phi'' at {y}: {} vs {e2}",
            jy.ddf
        );
    }
}

/// Differences along a smooth task trajectory u(t): the joint trajectory's v and a must be the
/// time derivatives of its x and v.
fn check_chain_rule(space: Space, u: impl Fn(f64) -> Trajectory) {
    let (p, m) = setup();
    let joint = |t: f64| {
        let j = to_joint(&m, p.beam.r_3, space, u(t));
        assert!(j.is_ok(), "{space:?} at t = {t}: {j:?}");
        j.unwrap_or_default()
    };
    let h = 1e-5;
    let mut max_v: f64 = 0.0;
    let mut max_a: f64 = 0.0;
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        let (jm, jc, jp) = (joint(t - h), joint(t), joint(t + h));
        let dx = (jp.x - jm.x) / (2.0 * h);
        let dv = (jp.v - jm.v) / (2.0 * h);
        assert!(
            (dx - jc.v).abs() < 1e-7,
            "{space:?} v at {t}: {} vs {dx}",
            jc.v
        );
        assert!(
            (dv - jc.a).abs() < 1e-5,
            "{space:?} a at {t}: {} vs {dv}",
            jc.a
        );
        max_v = max_v.max(jc.v.abs());
        max_a = max_a.max(jc.a.abs());
    }
    // The trajectory really moves (the test would be empty otherwise).
    assert!(max_v > 0.05 && max_a > 0.3, "{max_v} {max_a}");
}

#[test]
fn chain_rule_in_beam_space() {
    // φ(t) sweeps ±7.5° around −0.5° at 0.7 Hz: x_p spans most of the stroke.
    check_chain_rule(Space::Beam, |t| {
        let w = 2.0 * std::f64::consts::PI * 0.7;
        let (amp, off) = (7.5f64.to_radians(), -0.5f64.to_radians());
        Trajectory {
            x: off + amp * (w * t).sin(),
            v: amp * w * (w * t).cos(),
            a: -amp * w * w * (w * t).sin(),
        }
    });
}

#[test]
fn chain_rule_in_tip_space() {
    // y(t) = −0.02 + 0.2·sin(ωt) + 0.01·cos(3ωt) m.
    check_chain_rule(Space::Tip, |t| {
        let w = 2.0 * std::f64::consts::PI * 0.6;
        Trajectory {
            x: -0.02 + 0.2 * (w * t).sin() + 0.01 * (3.0 * w * t).cos(),
            v: 0.2 * w * (w * t).cos() - 0.03 * w * (3.0 * w * t).sin(),
            a: -0.2 * w * w * (w * t).sin() - 0.09 * w * w * (3.0 * w * t).cos(),
        }
    });
}

#[test]
fn out_of_reach_is_an_error_never_nan() {
    let (p, m) = setup();
    for y in [
        p.beam.r_3,
        -p.beam.r_3,
        1.5 * p.beam.r_3,
        f64::NAN,
        f64::INFINITY,
    ] {
        assert!(
            to_joint(&m, p.beam.r_3, Space::Tip, rest(y)).is_err(),
            "y = {y}"
        );
    }
    // φ = π puts C on the far side of the hinge: off the forward kinematics' branch.
    assert!(to_joint(&m, p.beam.r_3, Space::Beam, rest(std::f64::consts::PI)).is_err());
    assert!(to_joint(
        &m,
        p.beam.r_3,
        Space::Beam,
        Trajectory {
            x: 0.0,
            v: f64::NAN,
            a: 0.0
        }
    )
    .is_err());
    assert!(to_joint(&m, 0.0, Space::Tip, rest(0.0)).is_err());
    // A sweep over every angle and many tip heights: Ok values are finite, on the branch,
    // and round-trip through the forward kinematics where they are inside the stroke.
    for k in 0..=720 {
        let phi = -std::f64::consts::PI + k as f64 * std::f64::consts::PI / 360.0;
        let task = Trajectory {
            x: phi,
            v: 0.3,
            a: -1.0,
        };
        if let Ok(j) = to_joint(&m, p.beam.r_3, Space::Beam, task) {
            assert!(
                j.x.is_finite() && j.v.is_finite() && j.a.is_finite(),
                "{phi}: {j:?}"
            );
            assert!(j.v > 0.0, "{phi}: {j:?}");
            if (0.0..=p.actuator.stroke).contains(&j.x) {
                assert!((m.kinematics(j.x).phi - phi).abs() < 1e-9, "{phi}: {j:?}");
            }
        }
        let y = 0.999_999 * p.beam.r_3 * phi.sin();
        if let Ok(j) = to_joint(
            &m,
            p.beam.r_3,
            Space::Tip,
            Trajectory {
                x: y,
                v: 1.0,
                a: 1.0,
            },
        ) {
            assert!(
                j.x.is_finite() && j.v.is_finite() && j.a.is_finite(),
                "{y}: {j:?}"
            );
        }
    }
}
