//! Test systems shared by the integration tests.
#![allow(dead_code)]

use nalgebra::{SMatrix, SVector, Vector3};
use ode::System;

/// `y' = −y + sin t`, `y(0) = 1`: exact `y = 1.5 e^{−t} + (sin t − cos t)/2`. Non-autonomous.
pub struct Forced;

impl System<1> for Forced {
    fn rhs(&mut self, t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(-x[0] + t.sin())
    }
}

pub fn forced_exact(t: f64) -> f64 {
    1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos())
}

/// Harmonic oscillator `x'' = −ω² x` with analytic Jacobian; autonomous.
pub struct Oscillator {
    pub omega: f64,
}

impl System<2> for Oscillator {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, 2>) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(x[1], -self.omega * self.omega * x[0])
    }
    fn jacobian(&mut self, _t: f64, _x: &SVector<f64, 2>, j: &mut SMatrix<f64, 2, 2>) -> bool {
        *j = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -self.omega * self.omega, 0.0);
        true
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// Robertson's chemical kinetics (HW II section IV.1, eq. (1.4)); autonomous.
pub struct Robertson;

impl System<3> for Robertson {
    fn rhs(&mut self, _t: f64, y: &SVector<f64, 3>) -> SVector<f64, 3> {
        let r1 = 0.04 * y[0];
        let r2 = 1e4 * y[1] * y[2];
        let r3 = 3e7 * y[1] * y[1];
        Vector3::new(-r1 + r2, r1 - r2 - r3, r3)
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// Van der Pol in the scaled form of HW II eq. (IV.1.5'), `ε = 1/μ`:
/// `y1' = y2`, `y2' = μ((1 − y1²) y2 − y1)`; autonomous, FD Jacobian.
pub struct VanDerPol {
    pub mu: f64,
}

impl System<2> for VanDerPol {
    fn rhs(&mut self, _t: f64, y: &SVector<f64, 2>) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(y[1], self.mu * ((1.0 - y[0] * y[0]) * y[1] - y[0]))
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// Orthogonal, symmetric Householder matrix `I − 2vvᵀ`, `v = (1, 2, 2)/3`: its own inverse.
pub fn householder() -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(7.0, -4.0, -4.0, -4.0, 1.0, -8.0, -4.0, -8.0, 1.0) / 9.0
}

/// `x' = A x + b` with `A = T D T`, `D = diag(λ, [[σ, ω], [−ω, σ]])`: eigenvalues λ and
/// σ ± iω, like the plant's fast pole and an oil-column mode.
pub struct StiffOscillatory {
    pub a: SMatrix<f64, 3, 3>,
    pub b: SVector<f64, 3>,
    pub lambda: f64,
    pub sigma: f64,
    pub omega: f64,
}

impl StiffOscillatory {
    pub fn new(lambda: f64, sigma: f64, omega: f64, b: SVector<f64, 3>) -> Self {
        let t = householder();
        let d = SMatrix::<f64, 3, 3>::new(lambda, 0.0, 0.0, 0.0, sigma, omega, 0.0, -omega, sigma);
        Self {
            a: t * d * t,
            b,
            lambda,
            sigma,
            omega,
        }
    }

    /// The plant-like case: λ = −1e5, σ ± iω = −5 ± 2π·150 i.
    pub fn plant_like() -> Self {
        Self::new(
            -1e5,
            -5.0,
            2.0 * std::f64::consts::PI * 150.0,
            Vector3::new(2e4, -300.0, 1e3),
        )
    }

    /// Exact solution from `x0` at time `t` (from t = 0), by the eigen-decomposition above:
    /// `x(t) = x_ss + T e^{Dt} T (x0 − x_ss)`, `x_ss = −T D⁻¹ T b`.
    pub fn exact(&self, x0: &SVector<f64, 3>, t: f64) -> SVector<f64, 3> {
        let tr = householder();
        let (s, w) = (self.sigma, self.omega);
        let r2 = s * s + w * w;
        let dinv = SMatrix::<f64, 3, 3>::new(
            1.0 / self.lambda,
            0.0,
            0.0,
            0.0,
            s / r2,
            -w / r2,
            0.0,
            w / r2,
            s / r2,
        );
        let xss = -(tr * dinv * tr * self.b);
        let (sn, cs) = (w * t).sin_cos();
        let e = (s * t).exp();
        let exp_dt = SMatrix::<f64, 3, 3>::new(
            (self.lambda * t).exp(),
            0.0,
            0.0,
            0.0,
            e * cs,
            e * sn,
            0.0,
            -e * sn,
            e * cs,
        );
        xss + tr * exp_dt * tr * (x0 - xss)
    }
}

impl System<3> for StiffOscillatory {
    fn rhs(&mut self, _t: f64, x: &SVector<f64, 3>) -> SVector<f64, 3> {
        self.a * x + self.b
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// Prothero–Robinson problem `y' = λ(y − g(t)) + g'(t)`, `g = sin(2π·50 t)`: exact `y = g`.
/// Non-autonomous and stiff; exercises the `∂f/∂t` term.
pub struct ProtheroRobinson {
    pub lambda: f64,
}

pub fn pr_g(t: f64) -> f64 {
    (2.0 * std::f64::consts::PI * 50.0 * t).sin()
}

impl System<1> for ProtheroRobinson {
    fn rhs(&mut self, t: f64, y: &SVector<f64, 1>) -> SVector<f64, 1> {
        let w = 2.0 * std::f64::consts::PI * 50.0;
        SVector::<f64, 1>::new(self.lambda * (y[0] - pr_g(t)) + w * (w * t).cos())
    }
}
