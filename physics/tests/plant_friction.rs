//! Friction and end stops (plant.md "The one-dof mechanism").

use servo_physics::actuator::friction::end_stop_force;
use servo_physics::mechanism::beam::Beam;
use servo_physics::PlantParams;

fn p() -> PlantParams {
    PlantParams::default()
}

/// The piston friction with the beam's pin term at φ′ = `dphi` (what the plant evaluates).
fn friction_force(p: &PlantParams, v: f64, dphi: f64) -> f64 {
    let beam = Beam::new(&p.beam, p.actuator.stroke);
    servo_physics::actuator::friction::friction_force(&p.actuator, v, beam.pin_damping(dphi))
}

#[test]
fn zero_at_rest() {
    assert_eq!(friction_force(&p(), 0.0, 0.97), 0.0);
}

/// At v_p = v_s the Stribeck term has decayed to 1/e of F_s − F_c.
#[test]
fn stribeck_velocity() {
    let p = p();
    let dphi: f64 = 0.97;
    let v = 0.01; // v_s
    let expect =
        (50.0 + 30.0 * (-1.0f64).exp()) * (10.0f64).tanh() + 300.0 * v + 1.44e-7 * dphi * dphi * v;
    let got = friction_force(&p, v, dphi);
    assert!((got - expect).abs() < 1e-12 * expect, "{got} vs {expect}");
}

/// Large velocity: Coulomb plus viscous, the Stribeck bump gone.
#[test]
fn large_velocity_is_coulomb_plus_viscous() {
    let p = p();
    for v in [0.1, 0.5, 2.0] {
        let expect = 50.0 + (300.0 + 1.44e-7 * 0.96 * 0.96) * v;
        let got = friction_force(&p, v, 0.96);
        assert!(
            (got - expect).abs() < 1e-9 * expect,
            "v={v}: {got} vs {expect}"
        );
    }
}

/// Just past the tanh smoothing the force is near the static level F_s.
#[test]
fn breakaway_near_static_friction() {
    let p = p();
    let v = 5e-3; // 5·v_th = v_s/2
    let got = friction_force(&p, v, 0.0);
    let expect = (50.0 + 30.0 * (-0.25f64).exp()) * (5.0f64).tanh() + 300.0 * v;
    assert!((got - expect).abs() < 1e-12 * expect);
    assert!(got > 70.0 && got < 80.0 + 300.0 * v);
    // Smoothing: linear with slope F_s/v_th + sigma at the origin.
    let tiny = 1e-9;
    let slope = friction_force(&p, tiny, 0.0) / tiny;
    assert!((slope - (80.0 / 1e-3 + 300.0)).abs() < 1e-3 * slope);
}

#[test]
fn odd_in_velocity() {
    let p = p();
    for v in [1e-6, 1e-4, 1e-3, 7e-3, 0.02, 0.3, 5.0] {
        for dphi in [0.0, 0.96, 3.0] {
            assert_eq!(friction_force(&p, -v, dphi), -friction_force(&p, v, dphi));
            assert!(friction_force(&p, v, dphi) > 0.0);
        }
    }
}

#[test]
fn pin_friction_scales_with_the_lever() {
    let mut p = p();
    p.beam.b_pin = 10.0;
    let v = 0.2;
    let d = friction_force(&p, v, 2.0) - friction_force(&p, v, 1.0);
    assert!((d - 10.0 * 3.0 * v).abs() < 1e-9);
}

#[test]
fn end_stops() {
    let p = p();
    for x in [0.0, 1e-9, 0.1, 0.3 - 1e-9, 0.3] {
        for v in [-1.0, 0.0, 1.0] {
            assert_eq!(end_stop_force(&p.actuator, x, v), 0.0, "inside at x={x}");
        }
    }
    // Below 0: k·d + c·ḋ with d = −x, ḋ = −v, pushing towards +x.
    let f = end_stop_force(&p.actuator, -1e-3, 0.0);
    assert!((f - 1e8 * 1e-3).abs() < 1e-6);
    let f = end_stop_force(&p.actuator, -1e-3, -0.1);
    assert!((f - (1e8 * 1e-3 + 1e5 * 0.1)).abs() < 1e-6);
    // Rebounding fast: the stop does not pull.
    assert_eq!(end_stop_force(&p.actuator, -1e-3, 2.0), 0.0);
    let f = end_stop_force(&p.actuator, -1e-3, 0.5);
    assert!((f - (1e5 - 0.5e5)).abs() < 1e-6);
    // Above the stroke: negative.
    let f = end_stop_force(&p.actuator, 0.302, 0.0);
    assert!((f + 1e8 * 0.002).abs() < 1e-5);
    let f = end_stop_force(&p.actuator, 0.302, 0.1);
    assert!((f + (1e8 * 0.002 + 1e5 * 0.1)).abs() < 1e-5);
    assert_eq!(end_stop_force(&p.actuator, 0.302, -3.0), 0.0);
}

/// The short cuts of exp and tanh in the friction law are exact: the force equals the
/// formula evaluated with the library functions, bit for bit, across the whole range.
#[test]
fn friction_short_cuts_are_exact() {
    let p = servo_physics::PlantParams::default();
    let mut v = -5.0f64;
    while v <= 5.0 {
        for dphi in [0.0, 0.96] {
            let r = v / p.actuator.v_s;
            let direct = ((p.actuator.F_s - p.actuator.F_c) * (-r * r).exp() + p.actuator.F_c)
                * (v / p.actuator.v_th).tanh()
                + (p.beam.b_pin * (dphi * dphi) + p.actuator.sigma) * v;
            assert_eq!(
                friction_force(&p, v, dphi).to_bits(),
                direct.to_bits(),
                "v_p = {v}"
            );
        }
        v += 1.3e-4;
    }
}
