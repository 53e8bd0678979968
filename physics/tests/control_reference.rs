//! The reference generator against the analytic forms of controller.md's table, written out
//! independently here, and against finite differences of itself.

use servo_physics::control::reference::{evaluate, Profile, ReferenceParams, Trajectory};
use std::f64::consts::PI;

fn params() -> ReferenceParams {
    ReferenceParams {
        t_start: 0.2,
        duration: 0.8,
        x_start: -0.3,
        x_end: 0.5,
        amplitude: 0.07,
        frequency: 2.5,
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Minimum jerk, written from the polynomial x(s) = x0 + Δ·(10s³ − 15s⁴ + 6s⁵) and its
/// derivatives in the expanded (not Horner) form.
fn quintic(p: &ReferenceParams, t: f64) -> Trajectory {
    let s = ((t - p.t_start) / p.duration).clamp(0.0, 1.0);
    let d = p.x_end - p.x_start;
    let inside = t > p.t_start && t < p.t_start + p.duration;
    Trajectory {
        x: p.x_start + d * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
        v: if inside {
            d / p.duration * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4))
        } else {
            0.0
        },
        a: if inside {
            d / p.duration.powi(2) * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3))
        } else {
            0.0
        },
    }
}

fn sine(p: &ReferenceParams, t: f64) -> Trajectory {
    if t < p.t_start {
        return Trajectory {
            x: p.x_start,
            v: 0.0,
            a: 0.0,
        };
    }
    let w = 2.0 * PI * p.frequency;
    let ph = w * (t - p.t_start);
    Trajectory {
        x: p.x_start + p.amplitude * ph.sin(),
        v: p.amplitude * w * ph.cos(),
        a: -p.amplitude * w * w * ph.sin(),
    }
}

fn times() -> impl Iterator<Item = f64> {
    (0..=1200).map(|k| -0.1 + k as f64 * 1.3e-3)
}

#[test]
fn defaults_are_the_spec_defaults() {
    let d = ReferenceParams::default();
    assert_eq!(
        (
            d.t_start,
            d.duration,
            d.x_start,
            d.x_end,
            d.amplitude,
            d.frequency
        ),
        (0.1, 0.5, 0.10, 0.20, 0.05, 1.0)
    );
    assert!(d.validate().is_ok());
}

#[test]
fn hold_is_constant() {
    let p = params();
    for t in times() {
        assert_eq!(
            evaluate(Profile::Hold, &p, t),
            Trajectory {
                x: -0.3,
                v: 0.0,
                a: 0.0
            }
        );
    }
}

#[test]
fn step_jumps_at_t_start() {
    let p = params();
    let before = evaluate(Profile::Step, &p, p.t_start - 1e-12);
    let at = evaluate(Profile::Step, &p, p.t_start);
    let after = evaluate(Profile::Step, &p, 5.0);
    assert_eq!(
        before,
        Trajectory {
            x: p.x_start,
            v: 0.0,
            a: 0.0
        }
    );
    assert_eq!(
        at,
        Trajectory {
            x: p.x_end,
            v: 0.0,
            a: 0.0
        }
    );
    assert_eq!(after, at);
    assert!(close(at.x - before.x, 0.8, 1e-15));
}

#[test]
fn quintic_matches_the_polynomial() {
    let p = params();
    for t in times() {
        let got = evaluate(Profile::Quintic, &p, t);
        let want = quintic(&p, t);
        assert!(close(got.x, want.x, 1e-14), "x at {t}: {got:?} vs {want:?}");
        assert!(close(got.v, want.v, 1e-13), "v at {t}: {got:?} vs {want:?}");
        assert!(close(got.a, want.a, 1e-12), "a at {t}: {got:?} vs {want:?}");
    }
    // Known values: midpoint x = (x0+x1)/2, peak v = 1.875·Δ/T, peak |a| = 10/√3·Δ/T² at
    // s = 1/2 ∓ √3/6.
    let mid = evaluate(Profile::Quintic, &p, p.t_start + 0.5 * p.duration);
    assert!(close(mid.x, 0.1, 1e-15));
    assert!(close(mid.v, 1.875 * 0.8 / 0.8, 1e-14));
    assert!(close(mid.a, 0.0, 1e-13));
    let s_a = 0.5 - 3f64.sqrt() / 6.0;
    let peak = evaluate(Profile::Quintic, &p, p.t_start + s_a * p.duration);
    assert!(
        close(peak.a, 10.0 / 3f64.sqrt() * 0.8 / 0.64, 1e-12),
        "{peak:?}"
    );
}

#[test]
fn quintic_is_c2_continuous_at_both_ends() {
    let p = params();
    for t in [p.t_start, p.t_start + p.duration] {
        let eps = 1e-9;
        let l = evaluate(Profile::Quintic, &p, t - eps);
        let r = evaluate(Profile::Quintic, &p, t + eps);
        // Jumps of an O(1) trajectory would show at once; the smooth one moves by
        // O(eps³), O(eps²), O(eps) in x, v, a.
        assert!(close(l.x, r.x, 1e-12), "x jumps at {t}: {l:?} {r:?}");
        assert!(close(l.v, r.v, 1e-12), "v jumps at {t}: {l:?} {r:?}");
        assert!(close(l.a, r.a, 1e-6), "a jumps at {t}: {l:?} {r:?}");
    }
    assert_eq!(evaluate(Profile::Quintic, &p, p.t_start - 1.0).x, p.x_start);
    assert_eq!(
        evaluate(Profile::Quintic, &p, p.t_start + p.duration).x,
        p.x_end
    );
    assert_eq!(
        evaluate(Profile::Quintic, &p, 100.0),
        Trajectory {
            x: p.x_end,
            v: 0.0,
            a: 0.0
        }
    );
}

#[test]
fn sine_starts_at_t_start() {
    let p = params();
    for t in times() {
        let got = evaluate(Profile::Sine, &p, t);
        let want = sine(&p, t);
        assert!(close(got.x, want.x, 1e-14), "x at {t}: {got:?} vs {want:?}");
        assert!(close(got.v, want.v, 1e-13), "v at {t}: {got:?} vs {want:?}");
        assert!(close(got.a, want.a, 1e-11), "a at {t}: {got:?} vs {want:?}");
    }
    let before = evaluate(Profile::Sine, &p, p.t_start - 1e-12);
    let at = evaluate(Profile::Sine, &p, p.t_start);
    assert_eq!(
        before,
        Trajectory {
            x: p.x_start,
            v: 0.0,
            a: 0.0
        }
    );
    assert!(close(at.x, p.x_start, 1e-15));
    assert!(close(at.v, 0.07 * 2.0 * PI * 2.5, 1e-14));
    // A quarter period later: the crest.
    let crest = evaluate(Profile::Sine, &p, p.t_start + 0.25 / p.frequency);
    assert!(close(crest.x, p.x_start + p.amplitude, 1e-14));
    assert!(close(crest.a, -p.amplitude * (5.0 * PI).powi(2), 1e-11));
}

#[test]
fn derivatives_are_consistent_with_finite_differences() {
    let p = params();
    let h = 1e-5;
    for profile in [Profile::Quintic, Profile::Sine] {
        for t in times() {
            // Skip the kinks of the piecewise definitions.
            let kinks = [p.t_start, p.t_start + p.duration];
            if kinks.iter().any(|k| (t - k).abs() < 2.0 * h) {
                continue;
            }
            let m = evaluate(profile, &p, t - h);
            let c = evaluate(profile, &p, t);
            let r = evaluate(profile, &p, t + h);
            let dx = (r.x - m.x) / (2.0 * h);
            let dv = (r.v - m.v) / (2.0 * h);
            assert!(
                close(dx, c.v, 1e-6 * (1.0 + c.v.abs())),
                "{profile:?} v at {t}: {dx} vs {}",
                c.v
            );
            assert!(
                close(dv, c.a, 1e-5 * (1.0 + c.a.abs())),
                "{profile:?} a at {t}: {dv} vs {}",
                c.a
            );
        }
    }
}

#[test]
fn validate_rejects_bad_parameters() {
    let ok = params();
    assert!(ok.validate().is_ok());
    let cases: [(&str, ReferenceParams); 6] = [
        (
            "duration",
            ReferenceParams {
                duration: 0.0,
                ..ok
            },
        ),
        (
            "duration",
            ReferenceParams {
                duration: -1.0,
                ..ok
            },
        ),
        (
            "frequency",
            ReferenceParams {
                frequency: -0.1,
                ..ok
            },
        ),
        (
            "t_start",
            ReferenceParams {
                t_start: f64::NAN,
                ..ok
            },
        ),
        (
            "x_end",
            ReferenceParams {
                x_end: f64::INFINITY,
                ..ok
            },
        ),
        (
            "amplitude",
            ReferenceParams {
                amplitude: f64::NEG_INFINITY,
                ..ok
            },
        ),
    ];
    for (name, bad) in cases {
        match bad.validate() {
            Err((n, msg)) => {
                assert_eq!(n, name);
                assert!(msg.contains(name), "{msg}");
            }
            Ok(()) => panic!("{bad:?} accepted"),
        }
    }
    // frequency 0 is allowed (the sine is then constant at x_start).
    let still = ReferenceParams {
        frequency: 0.0,
        ..ok
    };
    assert!(still.validate().is_ok());
    assert_eq!(evaluate(Profile::Sine, &still, 3.0).x, ok.x_start);
}

#[test]
fn degenerate_duration_stays_finite() {
    let p = ReferenceParams {
        duration: 0.0,
        ..params()
    };
    for t in [p.t_start - 1.0, p.t_start, p.t_start + 1.0] {
        let r = evaluate(Profile::Quintic, &p, t);
        assert!(
            r.x.is_finite() && r.v.is_finite() && r.a.is_finite(),
            "{r:?}"
        );
    }
}

#[test]
fn corners_are_where_the_reference_or_its_derivatives_jump() {
    use servo_physics::control::reference::{corners, next_corner};
    let p = params();
    let end = p.t_start + p.duration;
    assert_eq!(corners(Profile::Hold, &p), [None, None]);
    assert_eq!(corners(Profile::Step, &p), [Some(p.t_start), None]);
    assert_eq!(corners(Profile::Sine, &p), [Some(p.t_start), None]);
    assert_eq!(corners(Profile::Quintic, &p), [Some(p.t_start), Some(end)]);
    // At each corner something jumps: the step's x, the sine's v, the quintic's jerk
    // (its acceleration's slope), measured across the corner.
    let h = 1e-7;
    let jump = |profile, t: f64, f: &dyn Fn(Trajectory) -> f64| {
        (f(evaluate(profile, &p, t + h)) - f(evaluate(profile, &p, t - h))).abs()
    };
    assert!(jump(Profile::Step, p.t_start, &|r| r.x) > 0.05);
    assert!(jump(Profile::Sine, p.t_start, &|r| r.v) > 0.1);
    let jerk = |t: f64| {
        (evaluate(Profile::Quintic, &p, t + h).a - evaluate(Profile::Quintic, &p, t).a) / h
    };
    let before = |t: f64| {
        (evaluate(Profile::Quintic, &p, t).a - evaluate(Profile::Quintic, &p, t - h).a) / h
    };
    for c in [p.t_start, end] {
        assert!((jerk(c) - before(c)).abs() > 1.0, "no jerk jump at {c}");
    }
    // The next corner strictly after t.
    assert_eq!(next_corner(Profile::Quintic, &p, 0.0), Some(p.t_start));
    assert_eq!(next_corner(Profile::Quintic, &p, p.t_start), Some(end));
    assert_eq!(next_corner(Profile::Quintic, &p, end), None);
    assert_eq!(next_corner(Profile::Step, &p, p.t_start + 1.0), None);
    assert_eq!(next_corner(Profile::Hold, &p, -1.0), None);
}
