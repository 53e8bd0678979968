//! Servovalve orifice functions of eq. (5): main path `f_1(i) = K_1·i + K_0`, leakage path
//! `f_2 = K_0`, in the four-quadrant form of `plant.md` (the main path opens with `|i|`), with
//! the orifice law `Q = f·s(Δp)`, `s(Δp) = Δp/(Δp² + dp_reg²)^(1/4)` (plant.md "Servovalve").
//!
//! Both paths enter one linear least-squares problem in `(K_1, K_0)`:
//! main-path rows `[|i|·s(Δp), s(Δp)]`, leakage rows `[0, s(Δp)]`, right side `Q`.

use nalgebra::{DMatrix, DVector};
use servo_physics::actuator::valve::s;

use crate::error::{Error, Result};
use crate::hose::Estimate;
use crate::lsq;

/// Which orifice of the valve a sample was measured on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The metering orifice opened by the current (P→A for i ≥ 0, P→B for i < 0, …).
    Main,
    /// A closed orifice (its flow is leakage only).
    Leakage,
}

/// Valve samples, SI.
#[derive(Clone, Debug, Default)]
pub struct ValveData {
    /// Current i, A (sign irrelevant: the main path opens with |i|).
    pub i: Vec<f64>,
    /// Flow through the orifice, m³/s.
    pub q: Vec<f64>,
    /// Pressure drop across it, Pa.
    pub dp: Vec<f64>,
    /// The path of each sample.
    pub path: Vec<Path>,
}

/// Model constants taken as known.
#[derive(Clone, Copy, Debug)]
pub struct ValveOptions {
    /// Regularisation pressure of `s`, Pa (plant default 1e4).
    pub dp_reg: f64,
    /// Rated current used to express K_1 as Q_N, A.
    pub i_n: f64,
    /// Rated pressure drop per land used to express K_1 as Q_N, Pa.
    pub dp_n: f64,
}

impl Default for ValveOptions {
    /// The plant's defaults (`servo_physics::ActuatorParams::default()`).
    fn default() -> Self {
        let p = servo_physics::ActuatorParams::default();
        ValveOptions {
            dp_reg: p.dp_reg,
            i_n: p.i_N,
            dp_n: p.dp_N,
        }
    }
}

/// The identified valve.
#[derive(Clone, Debug)]
pub struct ValveFit {
    /// Valve gain K_1, m³/(s·A·√Pa).
    pub k_1: Estimate,
    /// Leakage conductance K_0, m³/(s·√Pa).
    pub k_0: Estimate,
    /// The rated flow with the options' i_N, dp_N: `Q_N = K_1·i_N·√dp_N` (plant.md), m³/s.
    pub q_n: f64,
    /// RMS flow residual, m³/s, and relative to the RMS flow.
    pub residual_rms: f64,
    pub residual_rel: f64,
    /// Condition number of the column-equilibrated problem.
    pub condition: f64,
    /// Samples on the main and the leakage path.
    pub samples: (usize, usize),
    /// Fig. 4(a) points: `(|i|, Q/s(Δp), path)` where `|Δp| ≥ 10·dp_reg` (well-defined ratio).
    pub points: Vec<(f64, f64, Path)>,
}

impl ValveFit {
    /// The fitted orifice function of Fig. 4(a) at current `i`: `(main, leakage)`.
    pub fn orifice_function(&self, i: f64) -> (f64, f64) {
        (self.k_1.value * i.abs() + self.k_0.value, self.k_0.value)
    }

    /// Fig. 4(b): flow through the main path at opening `fraction` of i_N and pressure drop
    /// `dp`, and through the leakage path, m³/s.
    pub fn flow(&self, fraction: f64, i_n: f64, dp: f64, dp_reg: f64) -> (f64, f64) {
        let (main, leak) = self.orifice_function(fraction * i_n);
        (main * s(dp, dp_reg), leak * s(dp, dp_reg))
    }
}

/// Identifies K_1 and K_0.
pub fn identify(data: &ValveData, opts: &ValveOptions) -> Result<ValveFit> {
    let n = data.q.len();
    if data.i.len() != n || data.dp.len() != n || data.path.len() != n {
        return Err(Error::Invalid("valve columns differ in length".into()));
    }
    if !(opts.dp_reg > 0.0 && opts.i_n > 0.0 && opts.dp_n > 0.0) {
        return Err(Error::Invalid(
            "dp_reg, i_N and dp_N must be positive".into(),
        ));
    }
    const NEEDED: usize = 5;
    if n < NEEDED {
        return Err(Error::TooFewSamples {
            what: "the valve".into(),
            got: n,
            needed: NEEDED,
        });
    }
    crate::csv::require_varying(&data.q, "Q", "K_1 and K_0")?;
    crate::csv::require_varying(&data.dp, "dp", "K_1 and K_0")?;
    let a = DMatrix::from_fn(n, 2, |r, c| {
        let sr = s(data.dp[r], opts.dp_reg);
        match (c, data.path[r]) {
            (0, Path::Main) => data.i[r].abs() * sr,
            (0, Path::Leakage) => 0.0,
            _ => sr,
        }
    });
    let b = DVector::from_column_slice(&data.q);
    let fit = lsq::solve(&a, &b, &["K_1", "K_0"], "valve", lsq::CONDITION_LIMIT)?;
    let k_1 = Estimate {
        value: fit.x[0],
        std_err: fit.std_err[0],
    };
    let k_0 = Estimate {
        value: fit.x[1],
        std_err: fit.std_err[1],
    };
    let points = (0..n)
        .filter(|&r| data.dp[r].abs() >= 10.0 * opts.dp_reg)
        .map(|r| {
            (
                data.i[r].abs(),
                data.q[r] / s(data.dp[r], opts.dp_reg),
                data.path[r],
            )
        })
        .collect();
    let main = data.path.iter().filter(|p| **p == Path::Main).count();
    Ok(ValveFit {
        k_1,
        k_0,
        q_n: k_1.value * opts.i_n * opts.dp_n.sqrt(),
        residual_rms: fit.residual_rms(),
        residual_rel: fit.residual_rms() / lsq::rms(&data.q),
        condition: fit.condition,
        samples: (main, n - main),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_exact_parameters_and_refuses_collinear_data() {
        let (k_1, k_0) = (2.25687e-5, 1e-9);
        let mut d = ValveData::default();
        for r in 0..40 {
            let i = (r as f64 - 20.0) * 5e-4;
            let dp = 5e5 + r as f64 * 1e5;
            let path = if r % 4 == 0 {
                Path::Leakage
            } else {
                Path::Main
            };
            let k = if path == Path::Main {
                k_1 * i.abs() + k_0
            } else {
                k_0
            };
            d.i.push(i);
            d.dp.push(dp);
            d.q.push(k * s(dp, 1e4));
            d.path.push(path);
        }
        let fit = identify(&d, &ValveOptions::default()).unwrap();
        assert!((fit.k_1.value / k_1 - 1.0).abs() < 1e-9);
        assert!((fit.k_0.value / k_0 - 1.0).abs() < 1e-6);
        // Constant current on the main path only: |i|·s and s are collinear.
        let mut c = d.clone();
        c.path = vec![Path::Main; 40];
        c.i = vec![3e-3; 40];
        let e = identify(&c, &ValveOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("ill-conditioned valve"), "{e}");
    }
}
