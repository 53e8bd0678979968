//! Behaviour: exact landing, non-finite handling, errors, state save/restore.

mod common;

use common::*;
use nalgebra::{SVector, Vector1, Vector2, Vector3};
use ode::{Rosenbrock, Settings, SolverState, StepError, System, Tolerances};

fn plant_solver() -> Rosenbrock<3> {
    Rosenbrock::new(Tolerances::uniform(1e-6, 1e-9))
}

#[test]
fn lands_bit_exactly_for_short_medium_and_long_intervals() {
    for dt in [1e-6, 1e-3, 1.0] {
        let mut sys = StiffOscillatory::plant_like();
        let mut s = plant_solver();
        // A start time whose sums with dt are not exact in binary.
        let mut t = 0.1;
        let mut x = Vector3::new(1.0, 0.5, -0.3);
        let t_end = 0.1 + dt;
        assert_eq!(s.advance(&mut sys, &mut t, &mut x, t_end), Ok(()));
        assert_eq!(t.to_bits(), t_end.to_bits(), "dt = {dt}");
        let ex = StiffOscillatory::plant_like().exact(&Vector3::new(1.0, 0.5, -0.3), t_end - 0.1);
        assert!(
            (x - ex).amax() < 1e-4 * ex.amax().max(1.0),
            "dt = {dt}: {x:?} vs {ex:?}"
        );
    }
}

#[test]
fn many_consecutive_microsecond_calls_land_exactly_and_stay_accurate() {
    let mut sys = StiffOscillatory::plant_like();
    let exact = StiffOscillatory::plant_like();
    let x0 = Vector3::new(1.0, 0.5, -0.3);
    let mut s = plant_solver();
    let (mut t, mut x) = (0.0, x0);
    for k in 1..=5000u32 {
        let t_end = f64::from(k) * 1e-6;
        assert_eq!(s.advance(&mut sys, &mut t, &mut x, t_end), Ok(()));
        assert_eq!(t.to_bits(), t_end.to_bits(), "call {k}");
    }
    let ex = exact.exact(&x0, t);
    assert!((x - ex).amax() < 1e-5 * ex.amax(), "{x:?} vs {ex:?}");
    // About one step per call: a 1 µs interval is a single (shortened) step once the
    // controller has ramped up from its initial guess.
    assert!(s.stats().steps <= 5010, "{:?}", s.stats());
    // The step size wanted by the controller survives the shortened steps.
    assert!(s.state().h > 1e-5, "{:?}", s.state());
}

#[test]
fn zero_length_interval_is_a_no_op() {
    let mut sys = StiffOscillatory::plant_like();
    let mut s = plant_solver();
    let (mut t, mut x) = (0.25, Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(s.advance(&mut sys, &mut t, &mut x, 0.25), Ok(()));
    assert_eq!((t, x), (0.25, Vector3::new(1.0, 2.0, 3.0)));
    assert_eq!(s.stats().rhs_evals, 0);
}

#[test]
fn invalid_inputs_are_refused_without_touching_the_state() {
    let mut sys = StiffOscillatory::plant_like();
    let mut s = plant_solver();
    let x0 = Vector3::new(1.0, 2.0, 3.0);
    let (mut t, mut x) = (1.0, x0);
    assert_eq!(
        s.advance(&mut sys, &mut t, &mut x, 0.5),
        Err(StepError::InvalidInput { t: 1.0 })
    );
    assert_eq!(
        s.advance(&mut sys, &mut t, &mut x, f64::NAN),
        Err(StepError::InvalidInput { t: 1.0 })
    );
    let mut xn = Vector3::new(1.0, f64::NAN, 0.0);
    assert_eq!(
        s.advance(&mut sys, &mut t, &mut xn, 2.0),
        Err(StepError::InvalidInput { t: 1.0 })
    );
    s.set_tolerances(Tolerances::new(0.0, Vector3::new(1e-6, 0.0, 1e-6)));
    assert_eq!(
        s.advance(&mut sys, &mut t, &mut x, 2.0),
        Err(StepError::InvalidInput { t: 1.0 })
    );
    s.set_tolerances(Tolerances::uniform(1e-6, 1e-9));
    s.set_settings(Settings {
        fac_max: 0.5,
        ..Settings::default()
    });
    assert_eq!(
        s.advance(&mut sys, &mut t, &mut x, 2.0),
        Err(StepError::InvalidInput { t: 1.0 })
    );
    assert_eq!((t, x), (1.0, x0));
    assert_eq!(s.stats().rhs_evals, 0);
}

/// `y' = −y` for `t ≤ 1`, NaN beyond: the solver cannot pass t = 1.
struct NanAfterOne;

impl System<1> for NanAfterOne {
    fn rhs(&mut self, t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
        Vector1::new(if t <= 1.0 { -x[0] } else { f64::NAN })
    }
}

#[test]
fn nan_region_in_time_gives_an_error_with_the_last_finite_point() {
    let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, Vector1::new(1.0));
    let r = s.advance(&mut NanAfterOne, &mut t, &mut x, 2.0);
    let Err(e) = r else {
        unreachable!("passing t = 1 must fail, got {r:?}")
    };
    assert!(matches!(e, StepError::NonFinite { .. }), "{e:?}");
    // The error reports where the caller's state was left: just before t = 1.
    assert_eq!(e.time(), t);
    assert!(t <= 1.0 && t > 0.999, "t = {t}");
    assert!(x[0].is_finite());
    assert!(
        (x[0] - (-t).exp()).abs() < 1e-5,
        "{} vs {}",
        x[0],
        (-t).exp()
    );
    assert!(s.stats().rejected > 0);
    assert!(!e.to_string().is_empty());
    // The same solver still works afterwards on a good interval.
    let (mut t2, mut x2) = (0.0, Vector1::new(1.0));
    assert_eq!(s.advance(&mut NanAfterOne, &mut t2, &mut x2, 0.5), Ok(()));
    assert!((x2[0] - (-0.5f64).exp()).abs() < 1e-5);
}

/// `y' = −k(y − 0.6)` with `f` NaN for `y < 0.5`: the solution (0.6 + 0.4 e^{−kt}) never enters
/// the NaN region, but the stages of a too-large step overshoot into it.
struct NanBelowHalf;

impl System<1> for NanBelowHalf {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
        Vector1::new(if x[0] < 0.5 {
            f64::NAN
        } else {
            -50.0 * (x[0] - 0.6)
        })
    }
    fn autonomous(&self) -> bool {
        true
    }
}

#[test]
fn nan_probed_only_by_trial_stages_is_rejected_and_the_step_shrunk() {
    let mut s = Rosenbrock::new(Tolerances::uniform(1e-8, 1e-10));
    // Force a huge first step whose stage arguments overshoot below 0.5.
    s.set_state(SolverState {
        h: 1.0,
        h_prev: 1.0,
        err_prev: 1.0,
        h_first: 0.0,
    });
    let (mut t, mut x) = (0.0, Vector1::new(1.0));
    assert_eq!(s.advance(&mut NanBelowHalf, &mut t, &mut x, 0.2), Ok(()));
    assert!(s.stats().rejected >= 1, "{:?}", s.stats());
    let ex = 0.6 + 0.4 * (-50.0f64 * 0.2).exp();
    assert!((x[0] - ex).abs() < 1e-7, "{} vs {ex}", x[0]);
}

#[test]
fn nan_at_the_initial_point_leaves_the_state_untouched() {
    let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, Vector1::new(0.4));
    let r = s.advance(&mut NanBelowHalf, &mut t, &mut x, 1.0);
    assert_eq!(r, Err(StepError::NonFinite { t: 0.0 }));
    assert_eq!((t, x[0]), (0.0, 0.4));
}

#[test]
fn too_many_steps_reports_the_time_reached() {
    let set = Settings {
        max_steps: 20,
        ..Settings::default()
    };
    let mut s = Rosenbrock::with_settings(Tolerances::uniform(1e-10, 1e-12), set);
    let omega = 2.0 * std::f64::consts::PI * 150.0;
    let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
    let r = s.advance(&mut Oscillator { omega }, &mut t, &mut x, 1.0);
    assert_eq!(r, Err(StepError::TooManySteps { t }));
    assert!(t > 0.0 && t < 1.0);
    let ex = (omega * t).cos();
    assert!((x[0] - ex).abs() < 1e-7, "{} vs {ex}", x[0]);
    // It can simply be continued.
    s.set_settings(Settings::default());
    assert_eq!(
        s.advance(&mut Oscillator { omega }, &mut t, &mut x, 1.0),
        Ok(())
    );
    assert_eq!(t, 1.0);
}

fn run_calls(s: &mut Rosenbrock<3>, t: &mut f64, x: &mut SVector<f64, 3>, from: u32, to: u32) {
    let mut sys = StiffOscillatory::plant_like();
    for k in from..to {
        let t_end = 1e-3 * f64::from(k + 1);
        assert_eq!(s.advance(&mut sys, t, x, t_end), Ok(()));
    }
}

#[test]
fn clone_and_restored_state_continue_bit_identically() {
    let mut a = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-8));
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    run_calls(&mut a, &mut t, &mut x, 0, 300);
    // Snapshot: the solver (Clone), its serialisable state, and the FMU's own t, x.
    let snap_solver = a.clone();
    let snap_state = a.state();
    let (snap_t, snap_x) = (t, x);

    run_calls(&mut a, &mut t, &mut x, 300, 600);

    let mut b = snap_solver;
    let (mut tb, mut xb) = (snap_t, snap_x);
    run_calls(&mut b, &mut tb, &mut xb, 300, 600);
    assert_eq!(tb.to_bits(), t.to_bits());
    assert_eq!(xb.map(f64::to_bits), x.map(f64::to_bits));
    assert_eq!(
        b, a,
        "clone must end in the same solver state (incl. stats)"
    );

    // A fresh solver given only the four words of SolverState does the same.
    let mut c = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-8));
    c.set_state(SolverState::from_words(snap_state.to_words()).unwrap());
    let (mut tc, mut xc) = (snap_t, snap_x);
    run_calls(&mut c, &mut tc, &mut xc, 300, 600);
    assert_eq!(xc.map(f64::to_bits), x.map(f64::to_bits));
    assert_eq!(c.state(), a.state());

    // Without the state (reset) the trajectory differs in the last bits: the test can fail.
    let mut d = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-8));
    let (mut td, mut xd) = (snap_t, snap_x);
    run_calls(&mut d, &mut td, &mut xd, 300, 600);
    assert_ne!(xd.map(f64::to_bits), x.map(f64::to_bits));
    assert!((xd - x).amax() < 1e-3, "{xd:?} vs {x:?}");
}

#[test]
fn solver_state_words_refuse_non_finite_and_negative_values() {
    let good = [1e-4, 2e-4, 0.5, 3e-4];
    assert!(SolverState::from_words(good).is_ok());
    for k in 0..4 {
        for bad in [f64::NAN, f64::INFINITY, -1e-4] {
            let mut words = good;
            words[k] = bad;
            assert!(
                SolverState::from_words(words).is_err(),
                "word {k} = {bad} accepted"
            );
        }
    }
}

#[test]
fn reset_forgets_the_step_size() {
    let mut s = plant_solver();
    let mut sys = StiffOscillatory::plant_like();
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    assert_eq!(s.advance(&mut sys, &mut t, &mut x, 1e-3), Ok(()));
    assert!(s.state().h > 0.0);
    s.reset();
    assert_eq!(s.state(), SolverState::default());
    assert!(s.stats().steps > 0, "stats survive reset");
    s.reset_stats();
    assert_eq!(s.stats(), ode::Stats::default());
}

#[test]
fn step_size_carries_over_between_calls() {
    // Second call starts with the step size left by the first: no fresh ramp-up.
    let mut s = plant_solver();
    let mut sys = StiffOscillatory::plant_like();
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    assert_eq!(s.advance(&mut sys, &mut t, &mut x, 0.05), Ok(()));
    let h = s.state().h;
    let before = s.stats();
    assert_eq!(s.advance(&mut sys, &mut t, &mut x, 0.05 + 10.0 * h), Ok(()));
    let steps = s.stats().steps - before.steps;
    assert!(steps <= 12, "{steps} steps for 10 h");
}

/// A fast pole (−2·10⁴ 1/s) following a zero-order-hold input `u`, driving a lightly damped
/// 150 Hz mode: the shape of the servo plant behind its valve current.
struct HeldInput {
    u: f64,
}

impl System<3> for HeldInput {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, 3>) -> SVector<f64, 3> {
        let omega = 2.0 * std::f64::consts::PI * 150.0;
        Vector3::new(
            -2e4 * (x[0] - self.u),
            x[2],
            omega * omega * (x[0] - x[1]) - 0.1 * omega * x[2],
        )
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// 1000 calls of 1 ms, the input changed before each; with `forget_first`, the first-step
/// proposal is erased before every call. Returns the end state and the work.
fn held_input_run(tol: f64, forget_first: bool) -> (SVector<f64, 3>, ode::Stats) {
    let mut s = Rosenbrock::new(Tolerances::uniform(tol, tol));
    let (mut t, mut x) = (0.0, Vector3::zeros());
    for k in 0..1000 {
        let t_k = 1e-3 * f64::from(k);
        let mut sys = HeldInput {
            u: (2.0 * std::f64::consts::PI * 7.0 * t_k).sin(),
        };
        if forget_first {
            s.set_state(SolverState {
                h_first: 0.0,
                ..s.state()
            });
        }
        assert_eq!(s.advance(&mut sys, &mut t, &mut x, t_k + 1e-3), Ok(()));
    }
    (x, s.stats())
}

#[test]
fn first_step_proposal_avoids_rejections_after_input_changes() {
    let (x_ref, _) = held_input_run(1e-11, false);
    let (x_with, with) = held_input_run(1e-6, false);
    let (x_without, without) = held_input_run(1e-6, true);
    eprintln!(
        "with the first-step proposal: {with:?}, error {:.2e}",
        (x_with - x_ref).amax()
    );
    eprintln!(
        "without: {without:?}, error {:.2e}",
        (x_without - x_ref).amax()
    );
    assert!(
        without.rejected > 300,
        "the input changes must cause rejections: {without:?}"
    );
    assert!(
        with.rejected * 5 < without.rejected,
        "{with:?} vs {without:?}"
    );
    assert!(
        with.steps + with.rejected < without.steps + without.rejected,
        "{with:?} vs {without:?}"
    );
    // Both stay within a few tolerances of a 1e-11 run. (The run without is some 10× more
    // accurate than asked: a first step retried after a rejection lands far below its
    // tolerance, while with the proposal the first steps are accepted near it.)
    let (e_with, e_without) = ((x_with - x_ref).amax(), (x_without - x_ref).amax());
    assert!(
        e_with < 5e-6 && e_without < 5e-6,
        "{e_with:e} {e_without:e}"
    );
}

/// Calls of 1 µs and 1 ms in turn, the input changed before each, with and without the
/// first-step proposal: the short calls' shortened steps must not drag the long calls'
/// first steps down (they may only raise the proposal).
#[test]
fn short_calls_between_long_ones_do_not_shrink_the_first_step() {
    let attempts = |forget_first: bool| {
        let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-6));
        let (mut t, mut x) = (0.0, Vector3::zeros());
        for k in 0..1000 {
            let mut sys = HeldInput {
                u: (2.0 * std::f64::consts::PI * 7.0 * t).sin(),
            };
            if forget_first {
                s.set_state(SolverState {
                    h_first: 0.0,
                    ..s.state()
                });
            }
            let t_end = t + if k % 2 == 0 { 1e-6 } else { 1e-3 };
            assert_eq!(s.advance(&mut sys, &mut t, &mut x, t_end), Ok(()));
        }
        s.stats().steps + s.stats().rejected
    };
    let (with, without) = (attempts(false), attempts(true));
    assert!(
        with as f64 <= 1.01 * without as f64,
        "{with} attempts with the proposal, {without} without"
    );
}

/// A restored state may hold any finite step size: one below the smallest admissible step
/// (here subnormal or 1e-300) counts as unknown and is estimated afresh, so the call neither
/// fails nor crawls.
#[test]
fn tiny_restored_step_sizes_are_estimated_afresh() {
    for tiny in [5e-324, 1e-300] {
        for state in [
            SolverState {
                h: tiny,
                h_prev: 1e-4,
                err_prev: 0.5,
                h_first: 0.0,
            },
            SolverState {
                h: 1e-4,
                h_prev: 1e-4,
                err_prev: 0.5,
                h_first: tiny,
            },
        ] {
            let mut s = plant_solver();
            s.set_state(state);
            let mut sys = StiffOscillatory::plant_like();
            let (mut t, mut x) = (1.0, Vector3::new(1.0, 0.5, -0.3));
            assert_eq!(
                s.advance(&mut sys, &mut t, &mut x, 1.001),
                Ok(()),
                "{state:?}"
            );
            assert!(
                s.stats().steps + s.stats().rejected < 60,
                "{state:?}: {:?}",
                s.stats()
            );
        }
    }
}

/// Records every accepted point ([`System::accepted`]) of the wrapped system.
struct Recorder<S> {
    sys: S,
    points: Vec<(f64, SVector<f64, 3>)>,
}

impl<S: System<3>> System<3> for Recorder<S> {
    fn rhs(&mut self, t: f64, x: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.sys.rhs(t, x)
    }
    fn accepted(&mut self, t: f64, x: &SVector<f64, 3>) {
        self.points.push((t, *x));
    }
}

#[test]
fn every_accepted_step_is_reported_once_with_its_end_point() {
    let mut rec = Recorder {
        sys: StiffOscillatory::plant_like(),
        points: Vec::new(),
    };
    let mut s = plant_solver();
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    for k in 1..=20u32 {
        assert_eq!(
            s.advance(&mut rec, &mut t, &mut x, f64::from(k) * 1e-2),
            Ok(())
        );
        // The call's last report is the point it returns.
        assert_eq!(rec.points.last().copied(), Some((t, x)));
    }
    assert_eq!(rec.points.len() as u64, s.stats().steps);
    assert!(
        rec.points.windows(2).all(|w| w[1].0 > w[0].0),
        "times increase"
    );
    // Fixed steps report each step too.
    let mut fixed = Recorder {
        sys: StiffOscillatory::plant_like(),
        points: Vec::new(),
    };
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    assert_eq!(
        plant_solver().integrate_fixed(&mut fixed, &mut t, &mut x, 0.1, 7),
        Ok(())
    );
    assert_eq!(fixed.points.len(), 7);
    assert_eq!(fixed.points[6], (t, x));
}

#[test]
fn advance_or_fixed_bounds_the_work_per_call_and_reports_its_coarseness() {
    let sys = || StiffOscillatory::plant_like();
    let x0 = Vector3::new(1.0, 0.5, -0.3);
    // 0: the error-controlled advance, to the bit.
    let (mut a, mut b) = (plant_solver(), plant_solver());
    let (mut ta, mut xa, mut tb, mut xb) = (0.0, x0, 0.0, x0);
    for k in 1..=20 {
        let t_end = 1e-3 * f64::from(k);
        a.advance(&mut sys(), &mut ta, &mut xa, t_end).unwrap();
        b.advance_or_fixed(&mut sys(), &mut tb, &mut xb, t_end, 0)
            .unwrap();
    }
    assert_eq!((ta, xa), (tb, xb));
    assert_eq!(b.last_fixed_error(), 0.0, "no fixed steps taken");
    // n > 0: exactly n steps, one Jacobian and one factorisation each, per call, whatever
    // the error control would have wanted; the coarseness is reported.
    let mut s = plant_solver();
    let (mut t, mut x) = (0.0, x0);
    for k in 1..=20 {
        let before = s.stats();
        s.advance_or_fixed(&mut sys(), &mut t, &mut x, 1e-3 * f64::from(k), 3)
            .unwrap();
        let after = s.stats();
        assert_eq!(after.steps - before.steps, 3);
        assert_eq!(after.rejected, before.rejected);
        assert_eq!(after.jacobians - before.jacobians, 3);
        assert_eq!(after.lu - before.lu, 3);
        assert!(s.last_fixed_error() > 0.0 && s.last_fixed_error().is_finite());
    }
    assert_eq!(t, 0.02);
    // The fixed solution tracks the adaptive one the closer, the more steps. (The estimate
    // need not fall with the step: a stiff transient's is largest where the steps resolve it.)
    let coarse = |n: u32| {
        let mut s = plant_solver();
        let (mut t, mut x) = (0.0, x0);
        s.advance_or_fixed(&mut sys(), &mut t, &mut x, 0.02, n)
            .unwrap();
        x
    };
    let (x_coarse, x_fine) = (coarse(50), coarse(400));
    assert!((x_fine - xa).norm() < (x_coarse - xa).norm());
    assert!(
        (x_fine - xa).norm() < 1e-4 * xa.norm(),
        "{x_fine} against {xa}"
    );
}
