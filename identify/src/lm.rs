//! Levenberg–Marquardt for small nonlinear least-squares problems `min ‖r(x)‖²`: each step
//! solves the damped linear problem `[J; √μ·D]·δ ≈ [−r; 0]` by SVD (never the normal
//! equations), `D` the column norms of J (Marquardt's scaling), μ raised on a failed step and
//! lowered on a successful one. At the minimum, [`crate::lsq::solve`] on the final Jacobian
//! gives standard errors and the condition number.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// Iteration cap.
pub const MAX_ITER: usize = 200;

/// `r(x)` and its Jacobian `∂r/∂x` (m × n).
pub trait Residual {
    fn eval(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>);
}

/// The minimiser and the iterations it took.
pub struct LmResult {
    pub x: DVector<f64>,
    pub iterations: usize,
}

/// Minimises `‖r(x)‖²` from `x0`. Converged when a step changes the cost by less than
/// `1e-14` relative or the step is below `1e-12` of `x` (per component, scaled).
pub fn minimise(problem: &impl Residual, x0: DVector<f64>, what: &str) -> Result<LmResult> {
    let n = x0.len();
    let mut x = x0;
    let (mut r, mut j) = problem.eval(&x);
    let mut cost = r.norm_squared();
    if !(cost.is_finite() && j.iter().all(|v| v.is_finite())) {
        return Err(Error::Invalid(format!(
            "{what}: the residual or its Jacobian is not finite at the start"
        )));
    }
    let mut mu: f64 = 1e-3;
    for it in 1..=MAX_ITER {
        let d: Vec<f64> = (0..n).map(|c| j.column(c).norm().max(1e-300)).collect();
        let m = j.nrows();
        let mut a = DMatrix::zeros(m + n, n);
        a.view_mut((0, 0), (m, n)).copy_from(&j);
        let mut b = DVector::zeros(m + n);
        b.rows_mut(0, m).copy_from(&(-&r));
        for c in 0..n {
            a[(m + c, c)] = mu.sqrt() * d[c];
        }
        let delta = a
            .svd(true, true)
            .solve(&b, 1e-300)
            .map_err(|e| Error::Invalid(format!("{what}: {e}")))?;
        let x_new = &x + &delta;
        let (r_new, j_new) = problem.eval(&x_new);
        let cost_new = r_new.norm_squared();
        // A non-finite Jacobian is refused as a step: nalgebra's SVD need not terminate on it.
        if cost_new.is_finite() && cost_new <= cost && j_new.iter().all(|v| v.is_finite()) {
            let small_step =
                (0..n).all(|c| delta[c].abs() * d[c] <= 1e-12 * (x_new[c].abs() * d[c] + 1e-300));
            let small_gain = cost - cost_new <= 1e-14 * cost;
            x = x_new;
            r = r_new;
            j = j_new;
            cost = cost_new;
            mu = (mu * 0.3).max(1e-12);
            if small_step || small_gain {
                return Ok(LmResult { x, iterations: it });
            }
        } else {
            mu *= 10.0;
            if mu > 1e16 {
                return Ok(LmResult { x, iterations: it });
            }
        }
    }
    Err(Error::NoConvergence {
        problem: what.to_string(),
        iterations: MAX_ITER,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Exp {
        t: Vec<f64>,
        y: Vec<f64>,
    }

    impl Residual for Exp {
        fn eval(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
            let m = self.t.len();
            let r = DVector::from_fn(m, |i, _| x[0] * (-x[1] * self.t[i]).exp() - self.y[i]);
            let j = DMatrix::from_fn(m, 2, |i, c| {
                let e = (-x[1] * self.t[i]).exp();
                if c == 0 {
                    e
                } else {
                    -x[0] * self.t[i] * e
                }
            });
            (r, j)
        }
    }

    #[test]
    fn fits_an_exponential_from_a_poor_start() {
        let t: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let y = t.iter().map(|t| 3.0 * (-1.7 * t).exp()).collect();
        let p = Exp { t, y };
        let res = minimise(&p, DVector::from_column_slice(&[1.0, 0.2]), "exp").unwrap();
        assert!(
            (res.x[0] - 3.0).abs() < 1e-8 && (res.x[1] - 1.7).abs() < 1e-8,
            "{:?}",
            res.x
        );
    }

    #[test]
    fn a_non_finite_start_is_refused() {
        let p = Exp {
            t: vec![0.0, 0.1, f64::NAN],
            y: vec![1.0, 0.9, 0.8],
        };
        let e = minimise(&p, DVector::from_column_slice(&[1.0, 0.2]), "exp")
            .err()
            .map(|e| e.to_string());
        assert!(
            e.as_deref().is_some_and(|m| m.contains("not finite")),
            "{e:?}"
        );
    }
}
