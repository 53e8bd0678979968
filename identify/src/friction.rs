//! Piston friction `F_fr(v_p)` of `plant.md` (eq. 16/17g, the curve of Fig. 5):
//!
//! ```text
//! F_fr(v) = [F_c + (F_s − F_c)·exp(−(v/v_s)²)]·tanh(v/v_th) + sigma·v + b_pin·φ′²·v
//! ```
//!
//! `F_c, F_s, v_s, sigma` are fitted by Levenberg–Marquardt ([`crate::lm`]) with `v_s`
//! parametrised as `ln v_s` (kept positive). `v_th` (a modelling choice, far below any
//! measured velocity) and `b_pin` (the pin joints, identified separately in the paper) are
//! known; `φ′(x_p)` comes from the mechanism of `plant.md` when `x_p` is given, else at x_0.
//! Start: for `v_s` on a log grid over the measured |v|, the other three are linear, solved by
//! least squares; the best grid point starts the iteration.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::hose::Estimate;
use crate::lm::{self, Residual};
use crate::lsq;

/// Friction samples, SI.
#[derive(Clone, Debug, Default)]
pub struct FrictionData {
    /// Piston velocity v_p, m/s.
    pub v: Vec<f64>,
    /// Friction force F_fr, N.
    pub f: Vec<f64>,
    /// Piston position x_p, m (optional: for φ′ of the pin term).
    pub x_p: Option<Vec<f64>>,
}

/// The known constants.
#[derive(Clone, Copy, Debug)]
pub struct FrictionOptions {
    /// tanh smoothing velocity v_th, m/s.
    pub v_th: f64,
    /// Pin viscous friction b_pin, N·m·s.
    pub b_pin: f64,
}

impl Default for FrictionOptions {
    /// The plant's defaults.
    fn default() -> Self {
        let p = servo_physics::PlantParams::default();
        FrictionOptions {
            v_th: p.actuator.v_th,
            b_pin: p.beam.b_pin,
        }
    }
}

/// The friction parameters `[F_c, F_s, v_s, sigma]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionParams {
    pub f_c: f64,
    pub f_s: f64,
    pub v_s: f64,
    pub sigma: f64,
}

/// The identified friction.
#[derive(Clone, Debug)]
pub struct FrictionFit {
    pub f_c: Estimate,
    pub f_s: Estimate,
    pub v_s: Estimate,
    pub sigma: Estimate,
    /// The start values (from the data).
    pub start: FrictionParams,
    /// RMS force residual, N, and relative to the RMS force.
    pub residual_rms: f64,
    pub residual_rel: f64,
    /// Condition number of the final (column-equilibrated) Jacobian.
    pub condition: f64,
    pub iterations: usize,
    /// Known constants used.
    pub options: FrictionOptions,
}

impl FrictionFit {
    /// The fitted parameters.
    pub fn params(&self) -> FrictionParams {
        FrictionParams {
            f_c: self.f_c.value,
            f_s: self.f_s.value,
            v_s: self.v_s.value,
            sigma: self.sigma.value,
        }
    }
}

/// `F_fr(v)` with pin factor `b_pin·φ′²` (plant.md).
pub fn model(p: &FrictionParams, opts: &FrictionOptions, v: f64, dphi: f64) -> f64 {
    let g = (-(v / p.v_s).powi(2)).exp();
    (p.f_c + (p.f_s - p.f_c) * g) * (v / opts.v_th).tanh()
        + (p.sigma + opts.b_pin * dphi * dphi) * v
}

struct Problem<'a> {
    v: &'a [f64],
    f: &'a [f64],
    /// `b_pin·φ′²·v` per sample (known).
    pin: Vec<f64>,
    v_th: f64,
}

impl Problem<'_> {
    /// Regressor columns of the parameters that are linear given v_s: F_c, F_s, sigma.
    fn linear_columns(&self, v_s: f64, k: usize) -> [f64; 3] {
        let v = self.v[k];
        let g = (-(v / v_s).powi(2)).exp();
        let th = (v / self.v_th).tanh();
        [(1.0 - g) * th, g * th, v]
    }
}

impl Residual for Problem<'_> {
    /// x = [F_c, F_s, ln v_s, sigma].
    fn eval(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let m = self.v.len();
        let v_s = x[2].exp();
        let mut r = DVector::zeros(m);
        let mut j = DMatrix::zeros(m, 4);
        for k in 0..m {
            let v = self.v[k];
            let [a, b, c] = self.linear_columns(v_s, k);
            r[k] = x[0] * a + x[1] * b + x[3] * c + self.pin[k] - self.f[k];
            let g = (-(v / v_s).powi(2)).exp();
            let th = (v / self.v_th).tanh();
            j[(k, 0)] = a;
            j[(k, 1)] = b;
            // ∂/∂ln v_s = v_s·∂/∂v_s = (F_s − F_c)·g·2(v/v_s)²·tanh(v/v_th).
            j[(k, 2)] = (x[1] - x[0]) * g * 2.0 * (v / v_s).powi(2) * th;
            j[(k, 3)] = c;
        }
        (r, j)
    }
}

/// Condition-number limit of the fit's (column-equilibrated) Jacobian at the minimum. Much
/// lower than the linear [`lsq::CONDITION_LIMIT`]: above ~100 the data confound the Stribeck
/// term with the Coulomb and viscous ones (e.g. no samples near or below v_s) and the fit
/// settles on a curve the data do not pin down, amplifying standard errors a hundredfold
/// over separable regressors. Well-spread data give 3–10.
pub const CONDITION_LIMIT: f64 = 100.0;

/// Minimum samples: four parameters and some redundancy.
const NEEDED: usize = 8;

/// Identifies F_c, F_s, v_s, sigma.
pub fn identify(data: &FrictionData, opts: &FrictionOptions) -> Result<FrictionFit> {
    let n = data.v.len();
    if data.f.len() != n || data.x_p.as_ref().is_some_and(|x| x.len() != n) {
        return Err(Error::Invalid("friction columns differ in length".into()));
    }
    if !(opts.v_th > 0.0 && opts.b_pin >= 0.0) {
        return Err(Error::Invalid(
            "v_th must be positive and b_pin non-negative".into(),
        ));
    }
    if n < NEEDED {
        return Err(Error::TooFewSamples {
            what: "the friction curve".into(),
            got: n,
            needed: NEEDED,
        });
    }
    crate::csv::require_varying(&data.v, "v", "the friction curve")?;
    crate::csv::require_varying(&data.f, "F", "the friction curve")?;
    let pin = pin_term(data, opts);
    let problem = Problem {
        v: &data.v,
        f: &data.f,
        pin,
        v_th: opts.v_th,
    };
    let start = start_values(&problem)?;
    let x0 = DVector::from_column_slice(&[start.f_c, start.f_s, start.v_s.ln(), start.sigma]);
    let res = lm::minimise(&problem, x0, "friction")?;
    let (r, j) = problem.eval(&res.x);
    // Linearisation at the minimum: standard errors and the condition check.
    let lin = lsq::solve(
        &j,
        &(-&r),
        &["F_c", "F_s", "v_s", "sigma"],
        "friction",
        CONDITION_LIMIT,
    )?;
    let v_s = res.x[2].exp();
    let est = |k: usize| Estimate {
        value: res.x[k],
        std_err: lin.std_err[k],
    };
    let rms = lsq::rms(r.as_slice());
    Ok(FrictionFit {
        f_c: est(0),
        f_s: est(1),
        v_s: Estimate {
            value: v_s,
            std_err: v_s * lin.std_err[2],
        },
        sigma: est(3),
        start,
        residual_rms: rms,
        residual_rel: rms / lsq::rms(&data.f),
        condition: lin.condition,
        iterations: res.iterations,
        options: *opts,
    })
}

/// Piston position for φ′ when the data give none: the plant's default x_0, m.
pub const DEFAULT_X_P: f64 = 0.10;

/// `b_pin·φ′(x_p)²·v` per sample: φ′ from the plant's default mechanism at the given x_p, or
/// at [`DEFAULT_X_P`] without positions.
fn pin_term(data: &FrictionData, opts: &FrictionOptions) -> Vec<f64> {
    let p = servo_physics::PlantParams::default();
    let mech = servo_physics::mechanism::beam::Beam::new(&p.beam, p.actuator.stroke);
    let dphi = |k: usize| {
        let x = data
            .x_p
            .as_ref()
            .and_then(|x| x.get(k).copied())
            .unwrap_or(DEFAULT_X_P);
        mech.kinematics(x).dphi
    };
    (0..data.v.len())
        .map(|k| opts.b_pin * dphi(k).powi(2) * data.v[k])
        .collect()
}

/// Variable projection on a grid: 60 values of v_s log-spaced over [min |v|, max |v|] (v ≠ 0),
/// each with F_c, F_s, sigma by linear least squares; the grid point of least residual.
fn start_values(p: &Problem<'_>) -> Result<FrictionParams> {
    let speeds: Vec<f64> = p.v.iter().map(|v| v.abs()).filter(|v| *v > 0.0).collect();
    let lo = speeds.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = speeds.iter().copied().fold(0.0, f64::max);
    let m = p.v.len();
    let b = DVector::from_fn(m, |k, _| p.f[k] - p.pin[k]);
    let mut best: Option<(f64, FrictionParams)> = None;
    const GRID: usize = 60;
    for g in 0..GRID {
        let v_s = lo * (hi / lo).powf((g as f64 + 0.5) / GRID as f64);
        let a = DMatrix::from_fn(m, 3, |k, c| p.linear_columns(v_s, k)[c]);
        let Ok(fit) = lsq::solve(&a, &b, &["F_c", "F_s", "sigma"], "friction", 1e12) else {
            continue;
        };
        let cost = fit.residual.norm_squared();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((
                cost,
                FrictionParams {
                    f_c: fit.x[0],
                    f_s: fit.x[1],
                    v_s,
                    sigma: fit.x[2],
                },
            ));
        }
    }
    best.map(|(_, p)| p).ok_or_else(|| Error::IllConditioned {
        problem: "friction".into(),
        condition: f64::INFINITY,
        limit: lsq::CONDITION_LIMIT,
        weakest: "F_c, F_s and sigma (velocities of one sign or magnitude only)".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_is_the_plants_friction_law() {
        let p = servo_physics::ActuatorParams::default();
        let opts = FrictionOptions {
            v_th: p.v_th,
            b_pin: 2.0,
        };
        let fp = FrictionParams {
            f_c: p.F_c,
            f_s: p.F_s,
            v_s: p.v_s,
            sigma: p.sigma,
        };
        for v in [-0.3, -0.01, -1e-4, 0.0, 2e-3, 0.05, 0.5] {
            let ours = model(&fp, &opts, v, 0.9);
            let theirs = servo_physics::actuator::friction::friction_force(&p, v, 2.0 * 0.9 * 0.9);
            assert!(
                (ours - theirs).abs() <= 1e-12 * theirs.abs().max(1.0),
                "{v}: {ours} {theirs}"
            );
        }
    }
}
