//! Work and timing figures for the stiff linear test systems (not a test).
//!
//! `cargo run --release -p ode --example bench`
//!
//! Each case simulates 1 s in 1 ms `advance` calls, like `fmi2DoStep` with a 1 kHz
//! communication step; the input is a 5 Hz sine held constant over each call (zero-order
//! hold, as an FMI 2 co-simulation input), so every call re-excites the oscillatory modes.

#[path = "../tests/common/mod.rs"]
mod common;

use nalgebra::{SMatrix, SVector};
use ode::{Rosenbrock, Stats, System, Tolerances};
use std::time::Instant;

/// Wraps a linear system `x' = A x + b·u` with a held input `u` and optional analytic Jacobian.
struct Linear<const N: usize> {
    a: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
    u: f64,
    analytic: bool,
}

impl<const N: usize> System<N> for Linear<N> {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.a * x + self.b * self.u
    }
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, N>, j: &mut SMatrix<f64, N, N>) -> bool {
        if self.analytic {
            *j = self.a;
        }
        self.analytic
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// 8 states: poles −1e5, −2e4, −30, −2 and modes −5 ± 2π·100 i, −8 ± 2π·220 i, mixed by an
/// orthogonal Householder transform so that every state sees every mode.
fn plant_like_8() -> (SMatrix<f64, 8, 8>, SVector<f64, 8>) {
    let tau = 2.0 * std::f64::consts::PI;
    let mut d = SMatrix::<f64, 8, 8>::zeros();
    d[(0, 0)] = -1e5;
    d[(1, 1)] = -2e4;
    let (w1, w2) = (tau * 100.0, tau * 220.0);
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

fn run<const N: usize>(sys: &mut Linear<N>, rtol: f64) -> (Stats, f64, SVector<f64, N>) {
    let mut best = f64::INFINITY;
    let mut stats = Stats::default();
    let mut x_end = SVector::<f64, N>::zeros();
    for _ in 0..5 {
        let mut solver = Rosenbrock::new(Tolerances::uniform(rtol, rtol * 1e-3));
        let mut t = 0.0;
        let mut x = SVector::<f64, N>::zeros();
        let start = Instant::now();
        for k in 1..=1000u32 {
            sys.u = (2.0 * std::f64::consts::PI * 5.0 * t).sin();
            let t_end = f64::from(k) * 1e-3;
            if let Err(e) = solver.advance(sys, &mut t, &mut x, t_end) {
                println!("  failed: {e}");
                break;
            }
        }
        let el = start.elapsed().as_secs_f64();
        if el < best {
            best = el;
        }
        stats = solver.stats();
        x_end = x;
    }
    (stats, best, x_end)
}

fn report<const N: usize>(name: &str, sys: &mut Linear<N>) {
    for rtol in [1e-6, 1e-9] {
        let (s, secs, _) = run(sys, rtol);
        println!(
            "{name:<34} rtol {rtol:.0e}: steps {:>6} rejected {:>4} rhs {:>7} jac {:>6} lu {:>6} | {:>6.2} µs/call, {:>6.2} ms per simulated s",
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.jacobians,
            s.lu,
            secs * 1e6 / 1000.0,
            secs * 1e3
        );
    }
}

fn main() {
    let p3 = common::StiffOscillatory::plant_like();
    let b3 = p3.b / p3.b.norm() * 1e3;
    for analytic in [false, true] {
        let mut sys = Linear { a: p3.a, b: b3, u: 0.0, analytic };
        let name = format!("3 states, {} Jacobian", if analytic { "analytic" } else { "FD" });
        report(&name, &mut sys);
    }
    let (a8, b8) = plant_like_8();
    for analytic in [false, true] {
        let mut sys = Linear { a: a8, b: b8, u: 0.0, analytic };
        let name = format!("8 states, {} Jacobian", if analytic { "analytic" } else { "FD" });
        report(&name, &mut sys);
    }
}
