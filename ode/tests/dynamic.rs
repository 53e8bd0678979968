//! The integrator over a run-time dimension (`DynRosenbrock`, `SystemOf<Dyn>`) against the
//! fixed-size one, and the one-step mode.

mod common;

use common::Robertson;
use nalgebra::{DMatrix, DVector, Dyn, Vector3};
use ode::{DynRosenbrock, Rosenbrock, Settings, System, SystemOf, Tolerances, TolerancesOf};

/// Robertson's kinetics with its size known at run time only.
struct DynRobertson;

impl SystemOf<Dyn> for DynRobertson {
    fn rhs(&mut self, t: f64, y: &DVector<f64>) -> DVector<f64> {
        let f = System::rhs(&mut Robertson, t, &Vector3::new(y[0], y[1], y[2]));
        DVector::from_column_slice(f.as_slice())
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// A linear system `x' = A x` with an analytic Jacobian, of any size.
struct Chain(DMatrix<f64>);

impl SystemOf<Dyn> for Chain {
    fn rhs(&mut self, _t: f64, x: &DVector<f64>) -> DVector<f64> {
        &self.0 * x
    }
    fn jacobian(&mut self, _t: f64, _x: &DVector<f64>, j: &mut DMatrix<f64>) -> bool {
        j.copy_from(&self.0);
        true
    }
    fn autonomous(&self) -> bool {
        true
    }
}

#[test]
fn run_time_dimension_takes_the_fixed_size_steps() {
    let (t_end, rtol, atol) = (40.0, 1e-6, 1e-10);
    let mut fixed = Rosenbrock::new(Tolerances::<3>::uniform(rtol, atol));
    let (mut tf, mut xf) = (0.0, Vector3::new(1.0, 0.0, 0.0));
    fixed
        .advance(&mut Robertson, &mut tf, &mut xf, t_end)
        .unwrap();

    let mut dynamic = DynRosenbrock::with_solver(
        TolerancesOf::uniform_dyn(3, rtol, atol),
        Settings::default(),
    );
    let (mut td, mut xd) = (0.0, DVector::from_vec(vec![1.0, 0.0, 0.0]));
    dynamic
        .advance(&mut DynRobertson, &mut td, &mut xd, t_end)
        .unwrap();

    assert_eq!(td, t_end);
    // Different LU codes round differently; the step sequence and the solution agree.
    let (sf, sd) = (fixed.stats(), dynamic.stats());
    assert!(sf.steps.abs_diff(sd.steps) <= 2, "{sf:?} vs {sd:?}");
    for i in 0..3 {
        let scale = atol + rtol * xf[i].abs();
        assert!((xf[i] - xd[i]).abs() < 1e-2 * scale, "{i}: {xf} vs {xd}");
    }
}

#[test]
fn one_step_mode_takes_one_accepted_step_per_call_and_lands() {
    // Two decoupled decays, -1 and -1e4 1/s: exact solution known.
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1e4]);
    let mut sys = Chain(a);
    let mut s = DynRosenbrock::with_solver(
        TolerancesOf::uniform_dyn(2, 1e-8, 1e-12),
        Settings::default(),
    );
    let (mut t, mut x) = (0.0, DVector::from_vec(vec![1.0, 1.0]));
    let mut calls = 0u64;
    while t < 1.0 {
        let before = s.stats().steps;
        let t_before = t;
        s.step(&mut sys, &mut t, &mut x, 1.0).unwrap();
        assert_eq!(s.stats().steps, before + 1);
        assert!(t > t_before && t <= 1.0);
        calls += 1;
        assert!(calls < 10_000, "no progress");
    }
    assert_eq!(t, 1.0);
    assert!((x[0] - (-1.0f64).exp()).abs() < 1e-7, "{x}");
    assert!(x[1].abs() < 1e-12, "{x}");
}

/// The chain of `one_step_mode...` that asks to stop once past `t_stop`.
struct StopAfter(Chain, f64);

impl SystemOf<Dyn> for StopAfter {
    fn rhs(&mut self, t: f64, x: &DVector<f64>) -> DVector<f64> {
        self.0.rhs(t, x)
    }
    fn jacobian(&mut self, t: f64, x: &DVector<f64>, j: &mut DMatrix<f64>) -> bool {
        self.0.jacobian(t, x, j)
    }
    fn stop(&mut self, t: f64, _x: &DVector<f64>) -> bool {
        t > self.1
    }
}

#[test]
fn a_system_can_end_a_call_at_an_accepted_point() {
    let a = DMatrix::from_row_slice(1, 1, &[-1.0]);
    let mut sys = StopAfter(Chain(a), 0.3);
    let mut s = DynRosenbrock::with_solver(
        TolerancesOf::uniform_dyn(1, 1e-8, 1e-12),
        Settings::default(),
    );
    let (mut t, mut x) = (0.0, DVector::from_vec(vec![1.0]));
    s.advance(&mut sys, &mut t, &mut x, 1.0).unwrap();
    // Stopped at the first accepted point past 0.3, not at 1.
    assert!(t > 0.3 && t < 1.0, "{t}");
    assert!((x[0] - (-t).exp()).abs() < 1e-7);
    // The next call goes on from there to the end.
    sys.1 = f64::INFINITY;
    s.advance(&mut sys, &mut t, &mut x, 1.0).unwrap();
    assert_eq!(t, 1.0);
    assert!((x[0] - (-1.0f64).exp()).abs() < 1e-7);
}
