//! Linear least squares `min ‖A·x − b‖₂` by the singular value decomposition of the
//! column-equilibrated matrix (never the normal equations), with the condition number, the
//! standard errors and the residual.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// Condition-number limit of the column-equilibrated regression matrix. Above it, a
/// parameter is practically undetermined by the data (its standard error explodes).
pub const CONDITION_LIMIT: f64 = 1e6;

/// A least-squares solution.
#[derive(Clone, Debug)]
pub struct LinearFit {
    /// The parameters.
    pub x: DVector<f64>,
    /// Standard errors, `sqrt(diag(s²·(AᵀA)⁻¹))` with `s² = ‖r‖²/(m − n)`.
    pub std_err: DVector<f64>,
    /// Residual `b − A·x`.
    pub residual: DVector<f64>,
    /// Condition number of `A·D` (`D` scales each column of A to unit norm).
    pub condition: f64,
}

impl LinearFit {
    /// RMS of the residual.
    pub fn residual_rms(&self) -> f64 {
        rms(self.residual.as_slice())
    }
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Solves `A·x ≈ b` for an overdetermined `A` (m > n). `names[j]` names parameter j in
/// errors; `problem` names the problem. Refuses fewer rows than `n + 1` and a condition
/// number above `limit`, naming the parameter the weakest singular direction points at.
pub fn solve(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    names: &[&str],
    problem: &str,
    limit: f64,
) -> Result<LinearFit> {
    let (m, n) = a.shape();
    if m <= n {
        return Err(Error::TooFewSamples {
            what: problem.to_string(),
            got: m,
            needed: n + 1,
        });
    }
    let name = |j: usize| {
        names
            .get(j)
            .map_or_else(|| format!("parameter {j}"), |s| s.to_string())
    };
    let norms: Vec<f64> = (0..n).map(|j| a.column(j).norm()).collect();
    if let Some(j) = norms.iter().position(|&v| v == 0.0 || !v.is_finite()) {
        return Err(Error::IllConditioned {
            problem: problem.to_string(),
            condition: f64::INFINITY,
            limit,
            weakest: name(j),
        });
    }
    let mut scaled = a.clone();
    for (j, nj) in norms.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / nj);
    }
    let svd = scaled.svd(true, true);
    let s = &svd.singular_values;
    let (s_max, s_min) = (s.max(), s.min());
    let condition = if s_min > 0.0 {
        s_max / s_min
    } else {
        f64::INFINITY
    };
    let v_t = svd
        .v_t
        .as_ref()
        .ok_or_else(|| Error::Invalid("SVD without V".into()))?;
    let u = svd
        .u
        .as_ref()
        .ok_or_else(|| Error::Invalid("SVD without U".into()))?;
    if condition.is_nan() || condition > limit {
        let k = s.imin();
        let weakest = (0..n)
            .max_by(|&p, &q| v_t[(k, p)].abs().total_cmp(&v_t[(k, q)].abs()))
            .unwrap_or(0);
        return Err(Error::IllConditioned {
            problem: problem.to_string(),
            condition,
            limit,
            weakest: name(weakest),
        });
    }
    // y = Σ⁻¹·Uᵀ·b, z = V·y, x = D·z.
    let utb = u.transpose() * b;
    let y = DVector::from_iterator(n, utb.iter().zip(s.iter()).map(|(c, si)| c / si));
    let z = v_t.transpose() * y;
    let x = DVector::from_iterator(n, z.iter().zip(&norms).map(|(zj, nj)| zj / nj));
    let residual = b - a * &x;
    let s2 = residual.norm_squared() / (m - n) as f64;
    // cov(x) = s²·D·V·Σ⁻²·Vᵀ·D.
    let std_err = DVector::from_iterator(
        n,
        (0..n).map(|j| {
            let var: f64 = (0..n).map(|k| (v_t[(k, j)] / s[k]).powi(2)).sum();
            (s2 * var).sqrt() / norms[j]
        }),
    );
    Ok(LinearFit {
        x,
        std_err,
        residual,
        condition,
    })
}

/// Inflation factor of standard errors for serially correlated residuals (filtered data):
/// `sqrt(1 + 2·Σ_{k=1..L} ρ_k)` with the residual's autocorrelation ρ_k (Bartlett-weighted,
/// floored at 1), i.e. the square root of the ratio of samples to effectively independent ones.
pub fn correlation_inflation(r: &[f64], max_lag: usize) -> f64 {
    let n = r.len();
    let r0: f64 = r.iter().map(|v| v * v).sum();
    if n < 2 || r0 == 0.0 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=max_lag.min(n - 1) {
        let rk: f64 = r[..n - k].iter().zip(&r[k..]).map(|(a, b)| a * b).sum();
        let w = 1.0 - k as f64 / (max_lag as f64 + 1.0);
        sum += w * rk / r0;
    }
    (1.0 + 2.0 * sum).max(1.0).sqrt()
}

/// Huber's tuning constant (95 % efficiency under Gaussian errors).
pub const HUBER_K: f64 = 1.345;

/// Robust scale of residuals: the median absolute deviation from zero, times 1.4826 (the
/// standard deviation for Gaussian residuals).
pub fn mad_scale(r: &[f64]) -> f64 {
    let mut a: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    a.sort_by(f64::total_cmp);
    let n = a.len();
    if n == 0 {
        return 0.0;
    }
    let med = if n % 2 == 1 {
        a[n / 2]
    } else {
        0.5 * (a[n / 2 - 1] + a[n / 2])
    };
    1.4826 * med
}

/// Huber weights `min(1, k·σ/|r|)` of residuals `r` with robust scale σ = [`mad_scale`]:
/// samples that fit within `k·σ` keep full weight, gross outliers (sensor spikes, transients
/// the sampling cannot resolve) only bounded influence.
pub fn huber_weights(r: &[f64]) -> Vec<f64> {
    let s = mad_scale(r);
    if s == 0.0 {
        return vec![1.0; r.len()];
    }
    r.iter()
        .map(|v| {
            if v.abs() <= HUBER_K * s {
                1.0
            } else {
                HUBER_K * s / v.abs()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_line_with_badly_scaled_columns() {
        // b = 3e8·x1 + 2e-12·x2 exactly: columns differ by 20 orders of magnitude.
        let m = 50;
        let a = DMatrix::from_fn(m, 2, |i, j| {
            let t = i as f64 / m as f64;
            if j == 0 {
                1e-6 * t
            } else {
                1e12 * (1.0 - t * t)
            }
        });
        let b = DVector::from_fn(m, |i, _| 3e8 * a[(i, 0)] + 2e-12 * a[(i, 1)]);
        let fit = solve(&a, &b, &["a", "b"], "test", CONDITION_LIMIT).unwrap();
        assert!((fit.x[0] / 3e8 - 1.0).abs() < 1e-10);
        assert!((fit.x[1] / 2e-12 - 1.0).abs() < 1e-10);
        assert!(fit.residual_rms() < 1e-9);
        assert!(fit.condition > 1.0 && fit.condition < 100.0);
    }

    #[test]
    fn standard_error_matches_the_textbook_formula() {
        // One column: se = s / ‖a‖.
        let a = DMatrix::from_column_slice(4, 1, &[1.0, 2.0, 3.0, 4.0]);
        let b = DVector::from_column_slice(&[1.1, 1.9, 3.2, 3.9]);
        let fit = solve(&a, &b, &["k"], "test", CONDITION_LIMIT).unwrap();
        let s = (fit.residual.norm_squared() / 3.0).sqrt();
        assert!((fit.std_err[0] - s / 30f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn collinear_columns_are_refused() {
        let a = DMatrix::from_fn(10, 2, |i, j| (i as f64 + 1.0) * (j as f64 + 1.0));
        let b = DVector::from_fn(10, |i, _| i as f64);
        let e = solve(&a, &b, &["K_1", "K_0"], "valve", CONDITION_LIMIT)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ill-conditioned valve") && e.contains("condition number"),
            "{e}"
        );
        let e = solve(
            &a.rows(0, 2).into_owned(),
            &b.rows(0, 2).into_owned(),
            &["a", "b"],
            "x",
            1e6,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("too few samples"), "{e}");
    }
}
