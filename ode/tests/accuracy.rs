//! Accuracy: convergence order, tolerance proportionality, stiff and stiff-oscillatory problems.

mod common;

use common::*;
use nalgebra::{SVector, Vector1, Vector2, Vector3};
use ode::{Method, Rosenbrock, Settings, Tolerances};

fn fixed_error_forced(n: u32) -> f64 {
    let mut s = Rosenbrock::new(Tolerances::<1>::default());
    let (mut t, mut x) = (0.0, Vector1::new(1.0));
    let r = s.integrate_fixed(&mut Forced, &mut t, &mut x, 2.0, n);
    assert_eq!(r, Ok(()));
    assert_eq!(t, 2.0);
    (x[0] - forced_exact(2.0)).abs()
}

fn fixed_error_oscillator(n: u32) -> f64 {
    let mut s = Rosenbrock::new(Tolerances::<2>::default());
    let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
    let omega = 3.0;
    let t_end = 2.0;
    let r = s.integrate_fixed(&mut Oscillator { omega }, &mut t, &mut x, t_end, n);
    assert_eq!(r, Ok(()));
    let ex = Vector2::new((omega * t_end).cos(), -omega * (omega * t_end).sin());
    (x - ex).norm()
}

fn observed_orders(err: impl Fn(u32) -> f64) -> Vec<f64> {
    let ns = [10u32, 20, 40, 80, 160];
    let e: Vec<f64> = ns.iter().map(|&n| err(n)).collect();
    e.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn fixed_step_global_error_falls_as_h_to_the_4_non_autonomous() {
    // y' = −y + sin t needs the ∂f/∂t term: without it the order would drop to 1.
    let p = observed_orders(fixed_error_forced);
    println!("observed orders (forced): {p:?}");
    for q in &p {
        assert!((3.7..=4.3).contains(q), "observed orders {p:?}");
    }
}

#[test]
fn fixed_step_global_error_falls_as_h_to_the_4_oscillator() {
    let p = observed_orders(fixed_error_oscillator);
    println!("observed orders (oscillator): {p:?}");
    for q in &p {
        assert!((3.7..=4.3).contains(q), "observed orders {p:?}");
    }
}

#[test]
fn all_tableaus_converge_with_order_4() {
    for method in [Method::Rodas4, Method::Rodas4P, Method::Rodas4P2] {
        let err = |n: u32| {
            let set = Settings {
                method,
                ..Settings::default()
            };
            let mut s = Rosenbrock::with_settings(Tolerances::<1>::default(), set);
            let (mut t, mut x) = (0.0, Vector1::new(1.0));
            assert_eq!(
                s.integrate_fixed(&mut Forced, &mut t, &mut x, 2.0, n),
                Ok(())
            );
            (x[0] - forced_exact(2.0)).abs()
        };
        let p = observed_orders(err);
        for q in &p {
            assert!((3.7..=4.3).contains(q), "{method:?}: observed orders {p:?}");
        }
    }
}

/// Max global error over 20 output points of `[0, 10]` of the forced problem, adaptive.
fn adaptive_error_forced(rtol: f64) -> (f64, u64) {
    let mut s = Rosenbrock::new(Tolerances::uniform(rtol, rtol));
    let (mut t, mut x) = (0.0, Vector1::new(1.0));
    let mut e: f64 = 0.0;
    for k in 1..=20 {
        let t_end = 0.5 * f64::from(k);
        assert_eq!(s.advance(&mut Forced, &mut t, &mut x, t_end), Ok(()));
        e = e.max((x[0] - forced_exact(t_end)).abs());
    }
    (e, s.stats().steps)
}

#[test]
fn tightening_rtol_reduces_the_error_and_it_stays_near_the_tolerance() {
    let (e4, n4) = adaptive_error_forced(1e-4);
    let (e6, n6) = adaptive_error_forced(1e-6);
    let (e8, n8) = adaptive_error_forced(1e-8);
    println!("forced adaptive: {e4:e}/{n4}, {e6:e}/{n6}, {e8:e}/{n8} (error/steps)");
    // |y| ≤ 1.5 here, so atol = rtol makes the tolerance ~ rtol in absolute terms.
    assert!(e4 <= 5.0 * 1e-4, "e4 = {e4:e}");
    assert!(e6 <= 5.0 * 1e-6, "e6 = {e6:e}");
    assert!(e8 <= 5.0 * 1e-8, "e8 = {e8:e}");
    // 100× tighter ⇒ a much smaller error (≈ 100^(4/4)… at least 20×) for more steps.
    assert!(e6 < e4 / 20.0, "e4 = {e4:e}, e6 = {e6:e}");
    assert!(e8 < e6 / 20.0, "e6 = {e6:e}, e8 = {e8:e}");
    assert!(n4 < n6 && n6 < n8, "steps {n4} {n6} {n8}");
}

#[test]
fn oscillator_adaptive_error_tracks_the_tolerance() {
    let omega = 2.0 * std::f64::consts::PI * 150.0;
    let mut errs = Vec::new();
    for rtol in [1e-5, 1e-7, 1e-9] {
        let mut s = Rosenbrock::new(Tolerances::new(rtol, Vector2::new(rtol, rtol * omega)));
        let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
        // 15 periods in 1 ms calls.
        for k in 1..=100 {
            let t_end = 1e-3 * f64::from(k);
            assert_eq!(
                s.advance(&mut Oscillator { omega }, &mut t, &mut x, t_end),
                Ok(())
            );
        }
        let ex = Vector2::new((omega * t).cos(), -omega * (omega * t).sin());
        let e = (x[0] - ex[0]).abs().max((x[1] - ex[1]).abs() / omega);
        println!("osc rtol {rtol:e}: error {e:e} {:?}", s.stats());
        errs.push(e);
    }
    assert!(
        errs[1] < errs[0] / 20.0 && errs[2] < errs[1] / 20.0,
        "{errs:?}"
    );
    for (e, rtol) in errs.iter().zip([1e-5, 1e-7, 1e-9]) {
        assert!(*e < 50.0 * rtol, "rtol {rtol:e}: error {e:e}");
    }
}

#[test]
fn robertson_matches_published_values_with_few_steps() {
    // Reference at t = 40: HW II section IV.1 (also the IVP test set of Mazzia et al.).
    let reference = [
        0.715_827_068_719_4,
        9.185_534_764_557_8e-6,
        0.284_163_745_745_83,
    ];
    let tol = Tolerances::new(1e-7, Vector3::new(1e-10, 1e-14, 1e-10));
    let mut s = Rosenbrock::new(tol);
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.0, 0.0));
    assert_eq!(s.advance(&mut Robertson, &mut t, &mut x, 40.0), Ok(()));
    assert_eq!(t, 40.0);
    for i in 0..3 {
        let rel = (x[i] - reference[i]).abs() / reference[i];
        assert!(
            rel < 2e-6,
            "component {i}: {} vs {} (rel {rel:e})",
            x[i],
            reference[i]
        );
    }
    // Mass is conserved exactly by every linear combination of f values.
    assert!((x.sum() - 1.0).abs() < 1e-13);
    // Fast eigenvalue ≈ −1e4 near t = 40: explicit RK4 would need h < 2.8e-4, i.e. > 1.4e5
    // steps; the L-stable method needs a few hundred at most.
    let st = s.stats();
    println!("Robertson to 40: {st:?}");
    assert!(st.steps < 400, "{st:?}");
}

#[test]
fn robertson_to_1e11_matches_the_test_set_reference() {
    // IVP test set (Mazzia & Magherini), problem ROBER, reference at t = 1e11.
    let reference = [
        2.083_340_149_701_255e-8,
        8.333_360_770_334_713e-14,
        0.999_999_979_166_505,
    ];
    let tol = Tolerances::new(1e-8, Vector3::new(1e-14, 1e-20, 1e-14));
    let mut s = Rosenbrock::new(tol);
    let (mut t, mut x) = (0.0, Vector3::new(1.0, 0.0, 0.0));
    assert_eq!(s.advance(&mut Robertson, &mut t, &mut x, 1e11), Ok(()));
    for i in 0..3 {
        let rel = (x[i] - reference[i]).abs() / reference[i];
        assert!(
            rel < 1e-5,
            "component {i}: {:e} vs {:e} (rel {rel:e})",
            x[i],
            reference[i]
        );
    }
    println!("Robertson to 1e11: {:?}", s.stats());
    assert!(s.stats().steps < 2000, "{:?}", s.stats());
}

#[test]
fn van_der_pol_mu_1e6_agrees_with_a_tight_run_in_few_steps() {
    // HW II eq. (IV.1.5'), ε = 1e-6, y0 = (2, −0.66), t ∈ [0, 2]: relaxation oscillation with
    // one fast jump; |λ| up to ~1e6·3.
    let run = |rtol: f64| {
        let mut s = Rosenbrock::new(Tolerances::uniform(rtol, rtol));
        let (mut t, mut x) = (0.0, Vector2::new(2.0, -0.66));
        assert_eq!(
            s.advance(&mut VanDerPol { mu: 1e6 }, &mut t, &mut x, 2.0),
            Ok(())
        );
        (x, s.stats())
    };
    let (reference, _) = run(1e-12);
    let (x, st) = run(1e-6);
    let e = ((x[0] - reference[0]) / reference[0]).abs();
    assert!(e < 1e-4, "{x:?} vs {reference:?}");
    println!("Van der Pol mu = 1e6, rtol 1e-6: {st:?}");
    // An explicit method would need ~|λ|·T ≈ 1e6 steps.
    assert!(st.steps < 2000, "{st:?}");
}

fn stiff_oscillatory_max_error(rtol: f64, call: f64, t_final: f64) -> (f64, ode::Stats) {
    let mut sys = StiffOscillatory::plant_like();
    let exact = StiffOscillatory::plant_like();
    let x0 = Vector3::new(1.0, 0.5, -0.3);
    let mut s = Rosenbrock::new(Tolerances::uniform(rtol, rtol * 1e-3));
    let (mut t, mut x) = (0.0, x0);
    let mut e: f64 = 0.0;
    let n = (t_final / call).round() as u32;
    for k in 1..=n {
        let t_end = call * f64::from(k);
        assert_eq!(s.advance(&mut sys, &mut t, &mut x, t_end), Ok(()));
        e = e.max((x - exact.exact(&x0, t_end)).amax());
    }
    // Errors relative to the largest state magnitude along the exact trajectory.
    let scale = (0..=10_000)
        .map(|k| exact.exact(&x0, t_final * f64::from(k) / 1e4).amax())
        .fold(0.0, f64::max);
    println!(
        "stiff osc rtol {rtol:e} call {call}: rel error {:e} {:?}",
        e / scale,
        s.stats()
    );
    (e / scale, s.stats())
}

#[test]
fn stiff_oscillatory_linear_system_matches_the_matrix_exponential() {
    // Eigenvalues −1e5 and −5 ± 2π·150 i; 15 periods in 1 ms calls.
    let (e6, st6) = stiff_oscillatory_max_error(1e-6, 1e-3, 0.1);
    let (e9, st9) = stiff_oscillatory_max_error(1e-9, 1e-3, 0.1);
    assert!(e6 < 1e-5, "rtol 1e-6: relative error {e6:e} ({st6:?})");
    assert!(e9 < 1e-8, "rtol 1e-9: relative error {e9:e} ({st9:?})");
    assert!(e9 < e6 / 100.0, "{e6:e} {e9:e}");
    // The 1e5 pole never limits the step: an explicit method would need h < 2.8e-5 (3600
    // steps for 0.1 s); here the step is set by the 150 Hz mode alone.
    assert!(st6.steps < 1500, "{st6:?}");
    // And the same problem in one call over 0.1 s.
    let (e_one, _) = stiff_oscillatory_max_error(1e-6, 0.1, 0.1);
    assert!(e_one < 1e-5, "{e_one:e}");
}

#[test]
fn stiff_component_is_damped_in_one_large_step() {
    // x' = λ(x − 1), λ = −1e5, one step of h = 1e-2 (hλ = −1000): an L-stable, stiffly
    // accurate method lands on the equilibrium within |R(−1000)| ≈ 1e-2 of the initial gap;
    // an A-stable-only method with R(∞) = −1 would leave it near −1.
    struct Relax;
    impl ode::System<1> for Relax {
        fn rhs(&mut self, _t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
            Vector1::new(-1e5 * (x[0] - 1.0))
        }
        fn autonomous(&self) -> bool {
            true
        }
    }
    let mut s = Rosenbrock::new(Tolerances::<1>::default());
    let (mut t, mut x) = (0.0, Vector1::new(0.0));
    assert_eq!(
        s.integrate_fixed(&mut Relax, &mut t, &mut x, 1e-2, 1),
        Ok(())
    );
    assert!((x[0] - 1.0).abs() < 0.02, "{x:?}");
    assert_eq!(
        s.integrate_fixed(&mut Relax, &mut t, &mut x, 2e-2, 1),
        Ok(())
    );
    assert!((x[0] - 1.0).abs() < 1e-3, "{x:?}");
}

#[test]
fn prothero_robinson_is_tracked_without_order_reduction() {
    // y' = λ(y − g) + g', λ = −1e5, exact y = g = sin(2π·50 t): large steps must follow g.
    let mut s = Rosenbrock::new(Tolerances::uniform(1e-6, 1e-6));
    let (mut t, mut x) = (0.0, Vector1::new(0.0));
    let mut e: f64 = 0.0;
    for k in 1..=100 {
        let t_end = 1e-3 * f64::from(k);
        assert_eq!(
            s.advance(
                &mut ProtheroRobinson { lambda: -1e5 },
                &mut t,
                &mut x,
                t_end
            ),
            Ok(())
        );
        e = e.max((x[0] - pr_g(t_end)).abs());
    }
    assert!(e < 2e-6, "max error {e:e}");
    // Rodas4P needs about one step per 1 ms call here (RODAS4 needs >10× more at this
    // tolerance because of its order reduction).
    println!("Prothero-Robinson: max error {e:e}, {:?}", s.stats());
    assert!(s.stats().steps < 300, "{:?}", s.stats());
}

#[test]
fn analytic_and_finite_difference_jacobians_agree_and_analytic_is_cheaper() {
    struct FdOsc(Oscillator);
    impl ode::System<2> for FdOsc {
        fn rhs(&mut self, t: f64, x: &SVector<f64, 2>) -> SVector<f64, 2> {
            self.0.rhs(t, x)
        }
        fn autonomous(&self) -> bool {
            true
        }
    }
    let omega = 50.0;
    let tol = Tolerances::uniform(1e-8, 1e-10);
    let mut sa = Rosenbrock::new(tol);
    let mut sf = Rosenbrock::new(tol);
    let (mut ta, mut xa) = (0.0, Vector2::new(1.0, 0.0));
    let (mut tf, mut xf) = (0.0, Vector2::new(1.0, 0.0));
    assert_eq!(
        sa.advance(&mut Oscillator { omega }, &mut ta, &mut xa, 1.0),
        Ok(())
    );
    assert_eq!(
        sf.advance(&mut FdOsc(Oscillator { omega }), &mut tf, &mut xf, 1.0),
        Ok(())
    );
    assert!((xa - xf).norm() < 1e-7, "{xa:?} {xf:?}");
    let (a, f) = (sa.stats(), sf.stats());
    // Forward differences cost N = 2 extra evaluations per Jacobian.
    let per_jac = |s: ode::Stats| s.rhs_evals as f64 / s.jacobians as f64;
    assert!(per_jac(a) + 1.5 < per_jac(f), "{a:?} {f:?}");
}
