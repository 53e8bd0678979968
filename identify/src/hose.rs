//! Hose resistance R, inertance I and capacitance C from measured time series (paper eq. 7,
//! identified as in section IV.B, eqs. 18–19; topology of `plant.md`):
//!
//! ```text
//! p_in − p_m   = R·Q_in        (7a)
//! p_m − p_out  = I·dQ_out/dt   (7a)
//! Q_in − Q_out = C·dp_m/dt     (7b)
//! ```
//!
//! Every sample enters one overdetermined, block-weighted least-squares problem (eq. 19
//! stacked over all samples, each equation divided by its own residual scale so pressures and
//! flows weigh alike, Huber-reweighted against outliers). Each equation is taken in its
//! integral form over two sample intervals (central difference = trapezoid mean), which stays
//! exact where the flow changes within a few samples (valve null crossings), and both sides
//! then pass through the same Savitzky–Golay smoother: the smoothed central difference is the
//! noise-robust differentiator, and both sides of each equation carry the same filtering.

use nalgebra::{DMatrix, DVector};

use crate::csv::require_varying;
use crate::diff::{self, central_difference, sample_time, trapezoid_mean, Kernel, SavGol};
use crate::error::{Error, Result};
use crate::lsq::{self, correlation_inflation, LinearFit};

/// Measured hose signals, SI, uniformly sampled.
#[derive(Clone, Debug, Default)]
pub struct HoseData {
    /// Time, s.
    pub t: Vec<f64>,
    /// Inlet pressure p_in (pump side), Pa.
    pub p_in: Vec<f64>,
    /// Middle pressure p_m (p_C11 of the plant), Pa.
    pub p_m: Vec<f64>,
    /// Outlet pressure p_out (valve port p_P), Pa.
    pub p_out: Vec<f64>,
    /// Inlet flow Q_in (the plant's Q_s), m³/s.
    pub q_in: Vec<f64>,
    /// Outlet flow Q_out (the plant's Q_11), m³/s.
    pub q_out: Vec<f64>,
}

/// How to identify.
#[derive(Clone, Copy, Debug)]
pub struct HoseOptions {
    /// The differentiator (and smoother).
    pub sg: SavGol,
    /// Number of data groups of the paper's procedure (four in the paper).
    pub groups: usize,
    /// Huber reweighting passes after the first least-squares solve (0: plain least squares).
    pub robust_iterations: usize,
}

impl Default for HoseOptions {
    /// Window 41 samples, order 3 (4 ms at 10 kHz: −3 dB near 300 Hz, above the hose and
    /// oil-column modes); four groups as in the paper; 10 Huber passes.
    fn default() -> Self {
        HoseOptions {
            sg: SavGol {
                window: 41,
                order: 3,
            },
            groups: 4,
            robust_iterations: 10,
        }
    }
}

/// A value and its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub std_err: f64,
}

/// The identified hose.
#[derive(Clone, Debug)]
pub struct HoseFit {
    /// Resistance R, N·s/m⁵.
    pub r: Estimate,
    /// Inertance I, kg/m⁴.
    pub i: Estimate,
    /// Capacitance C, m⁵/N.
    pub c: Estimate,
    /// RMS residual of each equation in its own unit: Pa, Pa, m³/s.
    pub residual_rms: [f64; 3],
    /// The same divided by the RMS of the equation's left-hand side (1 − fraction explained).
    pub residual_rel: [f64; 3],
    /// Condition number of the (column-equilibrated) stacked problem.
    pub condition: f64,
    /// Errors-in-variables attenuation of `[R, I, C]` that was corrected (1: no noise on the
    /// regressors `Q_in`, `dQ_out/dt`, `dp_m/dt`).
    pub attenuation: [f64; 3],
    /// The paper's procedure: per group, the mean of the pointwise solutions of eq. (19);
    /// then the mean of the groups. `[R, I, C]`.
    pub paper: [f64; 3],
    /// The per-group means of the paper's procedure.
    pub paper_groups: Vec<[f64; 3]>,
    /// Samples used (after the filter's edges).
    pub samples: usize,
    /// For plots: time and, per equation, the measured left side and the fitted right side.
    pub series: HoseSeries,
}

/// Measured and fitted sides of the three equations over time.
#[derive(Clone, Debug, Default)]
pub struct HoseSeries {
    pub t: Vec<f64>,
    /// `[p_in − p_m, p_m − p_out, Q_in − Q_out]`.
    pub measured: [Vec<f64>; 3],
    /// `[R·Q_in, I·dQ_out/dt, C·dp_m/dt]`.
    pub fitted: [Vec<f64>; 3],
}

/// Minimum samples beyond the filter window.
const MIN_SAMPLES: usize = 20;

/// Pointwise solutions of the paper's diagonal eq. (19) are kept only where the regressor is at
/// least this fraction of its RMS (elsewhere the division amplifies noise without bound).
const PAPER_REGRESSOR_FRACTION: f64 = 0.5;

fn check(data: &HoseData, opts: &HoseOptions) -> Result<f64> {
    opts.sg.validate()?;
    let n = data.t.len();
    for (name, v) in [
        ("p_in", &data.p_in),
        ("p_m", &data.p_m),
        ("p_out", &data.p_out),
        ("Q_in", &data.q_in),
        ("Q_out", &data.q_out),
    ] {
        if v.len() != n {
            return Err(Error::Invalid(format!(
                "column `{name}` has {} samples, `t` has {n}",
                v.len()
            )));
        }
    }
    let needed = opts.sg.window + MIN_SAMPLES;
    if n < needed {
        return Err(Error::TooFewSamples {
            what: "the hose".into(),
            got: n,
            needed,
        });
    }
    require_varying(&data.q_in, "Q_in", "the resistance R")?;
    require_varying(&data.q_out, "Q_out", "the inertance I")?;
    require_varying(&data.p_m, "p_m", "the capacitance C")?;
    sample_time(&data.t)
}

/// Identifies R, I, C.
pub fn identify(data: &HoseData, opts: &HoseOptions) -> Result<HoseFit> {
    let dt = check(data, opts)?;
    let sg = opts.sg;
    // Two-sample integral form of each equation: the derivative over [t_{k−1}, t_{k+1}] as the
    // central difference, every other signal as its trapezoid mean over the same interval
    // (exact for eq. 7 but for the trapezoid rule); then the same smoothing filter on both
    // sides against the noise.
    let mean = |x: &[f64]| sg.apply(&trapezoid_mean(x), dt, 0);
    let (p_in, p_m, p_out) = (mean(&data.p_in)?, mean(&data.p_m)?, mean(&data.p_out)?);
    let (q_in, q_out) = (mean(&data.q_in)?, mean(&data.q_out)?);
    let dq_out = sg.apply(&central_difference(&data.q_out, dt), dt, 0)?;
    let dp_m = sg.apply(&central_difference(&data.p_m, dt), dt, 0)?;
    let lhs: [Vec<f64>; 3] = [
        p_in.iter().zip(&p_m).map(|(a, b)| a - b).collect(),
        p_m.iter().zip(&p_out).map(|(a, b)| a - b).collect(),
        q_in.iter().zip(&q_out).map(|(a, b)| a - b).collect(),
    ];
    let regressors: [&Vec<f64>; 3] = [&q_in, &dq_out, &dp_m];
    let names = ["R", "I", "C"];
    let m = q_in.len();
    // Iteratively reweighted least squares (Huber): equation k, sample j has weight
    // w_kj/σ_k, σ_k the robust residual scale of equation k.
    let mut weights = [vec![1.0; m], vec![1.0; m], vec![1.0; m]];
    let mut sigma = [1.0; 3];
    for k in 0..3 {
        let fit = single(regressors[k], &lhs[k], names[k])?;
        sigma[k] = positive_scale(fit.residual.as_slice(), &lhs[k]);
    }
    let mut fit = stacked(&regressors, &lhs, &sigma, &weights)?;
    for _ in 0..opts.robust_iterations {
        for k in 0..3 {
            let r: Vec<f64> = (0..m)
                .map(|j| lhs[k][j] - fit.x[k] * regressors[k][j])
                .collect();
            sigma[k] = positive_scale(&r, &lhs[k]);
            weights[k] = lsq::huber_weights(&r);
        }
        fit = stacked(&regressors, &lhs, &sigma, &weights)?;
    }
    // Errors in variables: noise on a regressor biases its estimate towards zero by the
    // factor λ = 1 − (weighted noise power)/(weighted regressor power); undo it.
    let noise_sd = [
        diff::white_noise_sd(&data.q_in) * sg.noise_gain(Kernel::Trapezoid)?,
        diff::white_noise_sd(&data.q_out) * sg.noise_gain(Kernel::CentralDifference)? / dt,
        diff::white_noise_sd(&data.p_m) * sg.noise_gain(Kernel::CentralDifference)? / dt,
    ];
    let mut attenuation = [1.0; 3];
    for k in 0..3 {
        let (mut power, mut noise) = (0.0, 0.0);
        for j in 0..m {
            let w2 = (weights[k][j] / sigma[k]).powi(2);
            power += w2 * regressors[k][j].powi(2);
            noise += w2 * noise_sd[k].powi(2);
        }
        attenuation[k] = 1.0 - noise / power;
        if attenuation[k].is_nan() || attenuation[k] <= 0.5 {
            return Err(Error::Invalid(format!(
                "{}: the noise on its regressor ({}) is too large against its variation (attenuation {:.2}); \
                 use a longer --window",
                names[k], ["Q_in", "dQ_out/dt", "dp_m/dt"][k], attenuation[k]
            )));
        }
    }
    let mut est = [Estimate {
        value: 0.0,
        std_err: 0.0,
    }; 3];
    let mut residual_rms = [0.0; 3];
    let mut residual_rel = [0.0; 3];
    let mut fitted: [Vec<f64>; 3] = Default::default();
    for k in 0..3 {
        let value = fit.x[k] / attenuation[k];
        let r: Vec<f64> = (0..m)
            .map(|j| lhs[k][j] - value * regressors[k][j])
            .collect();
        let inflate = correlation_inflation(&r, 4 * sg.window);
        est[k] = Estimate {
            value,
            std_err: fit.std_err[k] * inflate / attenuation[k],
        };
        residual_rms[k] = lsq::rms(&r);
        residual_rel[k] = residual_rms[k] / lsq::rms(&lhs[k]).max(f64::MIN_POSITIVE);
        fitted[k] = regressors[k].iter().map(|x| value * x).collect();
    }
    let (paper, paper_groups) = paper_procedure(&regressors, &lhs, opts.groups)?;
    let h = sg.half() + 1;
    let t = data.t[h..h + m].to_vec();
    Ok(HoseFit {
        r: est[0],
        i: est[1],
        c: est[2],
        residual_rms,
        residual_rel,
        condition: fit.condition,
        attenuation,
        paper,
        paper_groups,
        samples: m,
        series: HoseSeries {
            t,
            measured: lhs,
            fitted,
        },
    })
}

/// A residual scale for weighting: the robust scale of `r`, or (exact data) a tiny fraction of
/// the size of the left side `y`, or 1.
fn positive_scale(r: &[f64], y: &[f64]) -> f64 {
    let s = lsq::mad_scale(r).max(1e-12 * lsq::rms(y));
    if s > 0.0 {
        s
    } else {
        1.0
    }
}

/// One equation `y ≈ x·a` by least squares.
fn single(a: &[f64], y: &[f64], name: &str) -> Result<LinearFit> {
    let am = DMatrix::from_column_slice(a.len(), 1, a);
    lsq::solve(
        &am,
        &DVector::from_column_slice(y),
        &[name],
        "hose",
        lsq::CONDITION_LIMIT,
    )
}

/// Eq. (19) over all samples: rows `[Q_in 0 0]`, `[0 dQ_out/dt 0]`, `[0 0 dp_m/dt]`, each
/// block divided by its residual scale σ_k.
fn stacked(
    regressors: &[&Vec<f64>; 3],
    lhs: &[Vec<f64>; 3],
    sigma: &[f64; 3],
    weights: &[Vec<f64>; 3],
) -> Result<LinearFit> {
    let m = lhs[0].len();
    let mut a = DMatrix::zeros(3 * m, 3);
    let mut b = DVector::zeros(3 * m);
    for k in 0..3 {
        for j in 0..m {
            let w = weights[k][j] / sigma[k];
            a[(k * m + j, k)] = regressors[k][j] * w;
            b[k * m + j] = lhs[k][j] * w;
        }
    }
    lsq::solve(&a, &b, &["R", "I", "C"], "hose", lsq::CONDITION_LIMIT)
}

/// The paper's procedure: the data split into `groups` consecutive groups; in each, eq. (19)
/// (diagonal A) solved sample by sample where the regressor is not small, and averaged; the
/// result is the mean of the group means.
fn paper_procedure(
    regressors: &[&Vec<f64>; 3],
    lhs: &[Vec<f64>; 3],
    groups: usize,
) -> Result<([f64; 3], Vec<[f64; 3]>)> {
    let m = lhs[0].len();
    if groups == 0 || groups > m / 10 {
        return Err(Error::Invalid(format!(
            "--groups {groups}: must be between 1 and {}",
            m / 10
        )));
    }
    let thresholds: Vec<f64> = regressors
        .iter()
        .map(|r| PAPER_REGRESSOR_FRACTION * lsq::rms(r))
        .collect();
    let mut means = Vec::with_capacity(groups);
    for g in 0..groups {
        let (lo, hi) = (g * m / groups, (g + 1) * m / groups);
        let mut mean = [f64::NAN; 3];
        for k in 0..3 {
            let vals: Vec<f64> = (lo..hi)
                .filter(|&j| regressors[k][j].abs() >= thresholds[k])
                .map(|j| lhs[k][j] / regressors[k][j])
                .collect();
            if !vals.is_empty() {
                mean[k] = vals.iter().sum::<f64>() / vals.len() as f64;
            }
        }
        means.push(mean);
    }
    let mut total = [0.0; 3];
    for k in 0..3 {
        let ok: Vec<f64> = means
            .iter()
            .map(|g| g[k])
            .filter(|v| v.is_finite())
            .collect();
        total[k] = if ok.is_empty() {
            f64::NAN
        } else {
            ok.iter().sum::<f64>() / ok.len() as f64
        };
    }
    Ok((total, means))
}
