//! Work and timing figures for stiff linear test systems (not a test).
//!
//! `cargo run --release -p ode --example bench`
//!
//! Each case simulates 1 s in 1 ms `advance` calls, like `fmi2DoStep` with a 1 kHz
//! communication step, driven by a 5 Hz sine input `u`:
//! * `smooth`: `u(t)` evaluated inside the RHS (non-autonomous, needs `∂f/∂t`);
//! * `ZOH`: `u` held constant over each call (FMI 2 co-simulation input), so every call starts
//!   with a jump in `f` that re-excites the fast pole and the oscillatory modes.

#[path = "../tests/common/mod.rs"]
mod common;

use nalgebra::{SMatrix, SVector};
use ode::{Rosenbrock, Stats, System, Tolerances};
use std::f64::consts::PI;
use std::time::Instant;

/// `x' = A x + b·u` with optional analytic Jacobian.
struct Linear<const N: usize> {
    a: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
    /// Held input (ZOH) or `None` for the smooth `u = sin(2π·5 t)`.
    held: Option<f64>,
    analytic: bool,
}

impl<const N: usize> System<N> for Linear<N> {
    fn rhs(&mut self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N> {
        let u = self.held.unwrap_or_else(|| (2.0 * PI * 5.0 * t).sin());
        self.a * x + self.b * u
    }
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, N>, j: &mut SMatrix<f64, N, N>) -> bool {
        if self.analytic {
            *j = self.a;
        }
        self.analytic
    }
    fn autonomous(&self) -> bool {
        self.held.is_some()
    }
}

/// 8 states: poles −1e5, −2e4, −30, −2 and modes −5 ± 2π·100 i, −8 ± 2π·220 i, mixed by an
/// orthogonal Householder transform so that every state sees every mode.
fn plant_like_8() -> (SMatrix<f64, 8, 8>, SVector<f64, 8>) {
    let mut d = SMatrix::<f64, 8, 8>::zeros();
    d[(0, 0)] = -1e5;
    d[(1, 1)] = -2e4;
    let (w1, w2) = (2.0 * PI * 100.0, 2.0 * PI * 220.0);
    d[(2, 2)] = -5.0;
    d[(3, 3)] = -5.0;
    d[(2, 3)] = w1;
    d[(3, 2)] = -w1;
    d[(4, 4)] = -8.0;
    d[(5, 5)] = -8.0;
    d[(4, 5)] = w2;
    d[(5, 4)] = -w2;
    d[(6, 6)] = -30.0;
    d[(7, 7)] = -2.0;
    let v = SVector::<f64, 8>::from_fn(|i, _| (i + 1) as f64);
    let t = SMatrix::<f64, 8, 8>::identity() - v * v.transpose() * (2.0 / v.dot(&v));
    let b = SVector::<f64, 8>::from_fn(|i, _| 1e3 * ((i as f64) - 3.5));
    (t * d * t, b)
}

/// Best of 5 runs: (stats, seconds for 1 s simulated).
fn run<const N: usize>(sys: &mut Linear<N>, zoh: bool, rtol: f64) -> (Stats, f64) {
    let mut best = f64::INFINITY;
    let mut stats = Stats::default();
    for _ in 0..5 {
        let mut solver = Rosenbrock::new(Tolerances::uniform(rtol, rtol * 1e-3));
        let mut t = 0.0;
        let mut x = SVector::<f64, N>::zeros();
        let start = Instant::now();
        for k in 1..=1000u32 {
            if zoh {
                sys.held = Some((2.0 * PI * 5.0 * t).sin());
            }
            if let Err(e) = solver.advance(sys, &mut t, &mut x, f64::from(k) * 1e-3) {
                println!("  failed: {e}");
                break;
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
        stats = solver.stats();
    }
    (stats, best)
}

fn report<const N: usize>(a: SMatrix<f64, N, N>, b: SVector<f64, N>) {
    for zoh in [false, true] {
        for analytic in [false, true] {
            for rtol in [1e-6, 1e-9] {
                let mut sys = Linear {
                    a,
                    b,
                    held: None,
                    analytic,
                };
                let (s, secs) = run(&mut sys, zoh, rtol);
                println!(
                    "{N} states {:<6} {:<8} J  rtol {rtol:.0e}: steps {:>6} rej {:>5} rhs {:>8} jac {:>6} lu {:>6} | {:>6.2} µs/call {:>6.2} ms/s {:>5.0} ns/attempt",
                    if zoh { "ZOH" } else { "smooth" },
                    if analytic { "analytic" } else { "FD" },
                    s.steps,
                    s.rejected,
                    s.rhs_evals,
                    s.jacobians,
                    s.lu,
                    secs * 1e6 / 1000.0,
                    secs * 1e3,
                    secs * 1e9 / (s.steps + s.rejected) as f64,
                );
            }
        }
    }
}

fn main() {
    let p3 = common::StiffOscillatory::plant_like();
    report(p3.a, p3.b / p3.b.norm() * 1e3);
    let (a8, b8) = plant_like_8();
    report(a8, b8);
}
