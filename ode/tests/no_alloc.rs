//! No heap allocation inside `advance` / `integrate_fixed`: a counting global allocator
//! (in its own test binary so it cannot disturb the other tests) counts allocations made on
//! the measuring thread.

mod common;

use common::*;
use nalgebra::{Vector1, Vector2, Vector3};
use ode::{Rosenbrock, StepError, Tolerances};

test_support::install_counting_allocator!();
use test_support::allocations_in as allocations;

#[test]
fn advance_never_allocates() {
    // Stiff linear 3-state system (FD Jacobian), in 1 ms and 1 µs calls.
    let mut sys = StiffOscillatory::plant_like();
    let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-9));
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.5, -0.3));
    let n = allocations(|| {
        for k in 1..=100u32 {
            let r = s.advance(&mut sys, &mut t, &mut x, 1e-3 * f64::from(k));
            assert!(r.is_ok());
        }
        for k in 1..=100u32 {
            let r = s.advance(&mut sys, &mut t, &mut x, 0.1 + 1e-6 * f64::from(k));
            assert!(r.is_ok());
        }
    });
    assert_eq!(n, 0, "allocations during advance");
    assert!(s.stats().steps > 100);

    // Non-autonomous (∂f/∂t by differences), analytic Jacobian, Robertson, and the
    // fixed-step path.
    let mut s1 = Rosenbrock::new(Tolerances::<1>::default());
    let mut s2 = Rosenbrock::new(Tolerances::<2>::default());
    let mut s3 = Rosenbrock::new(Tolerances::new(1e-6, Vector3::new(1e-10, 1e-14, 1e-10)));
    let n = allocations(|| {
        let (mut t, mut x) = (0.0, Vector1::new(1.0));
        assert!(s1.advance(&mut Forced, &mut t, &mut x, 5.0).is_ok());
        assert!(s1
            .integrate_fixed(&mut Forced, &mut t, &mut x, 6.0, 50)
            .is_ok());
        let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
        assert!(s2
            .advance(&mut Oscillator { omega: 10.0 }, &mut t, &mut x, 1.0)
            .is_ok());
        let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.0, 0.0));
        assert!(s3.advance(&mut Robertson, &mut t, &mut x, 40.0).is_ok());
    });
    assert_eq!(n, 0, "allocations during advance");
}

#[test]
fn error_paths_never_allocate() {
    struct NanAfterOne;
    impl ode::System<1> for NanAfterOne {
        fn rhs(&mut self, t: f64, x: &nalgebra::SVector<f64, 1>) -> nalgebra::SVector<f64, 1> {
            Vector1::new(if t <= 1.0 { -x[0] } else { f64::NAN })
        }
    }
    let mut s = Rosenbrock::new(Tolerances::<1>::default());
    let (mut t, mut x) = (0.0, Vector1::new(1.0));
    let mut r = Ok(());
    let n = allocations(|| r = s.advance(&mut NanAfterOne, &mut t, &mut x, 2.0));
    assert!(matches!(r, Err(StepError::NonFinite { .. })), "{r:?}");
    assert_eq!(n, 0);
}
