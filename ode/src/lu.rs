//! Fixed-size LU factorisation with partial pivoting, on the stack.
//!
//! Gaussian elimination with partial (row) pivoting (Golub & Van Loan, *Matrix
//! Computations*, 4th ed., algorithm 3.4.1). Written here rather than using `nalgebra::linalg::LU` because
//! nalgebra's LU needs the `Const<N>: DimMin<Const<N>>` bound, which only holds for concrete
//! sizes and would leak into every generic signature of this crate; this one works for any
//! `const N` and never allocates.

use nalgebra::{DMatrix, DVector, Dyn, SMatrix, SVector};

/// `P·A = L·U`: unit lower `L` below the diagonal, `U` on and above it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseLu<const N: usize> {
    /// Column-major factors (`lu[j][i]` = row `i`, column `j`): the solves run down columns.
    lu: [[f64; N]; N],
    /// Reciprocals of the diagonal of `U`: the solves multiply instead of divide (divisions
    /// are the latency bottleneck of small triangular solves).
    inv_diag: [f64; N],
    /// Row `i` of `P·A` is row `perm[i]` of `A`.
    perm: [usize; N],
}

impl<const N: usize> Default for DenseLu<N> {
    /// The factorisation of the identity (a placeholder to factor into).
    fn default() -> Self {
        let mut lu = [[0.0f64; N]; N];
        for (j, col) in lu.iter_mut().enumerate() {
            col[j] = 1.0;
        }
        Self {
            lu,
            inv_diag: [1.0; N],
            perm: std::array::from_fn(|i| i),
        }
    }
}

impl<const N: usize> DenseLu<N> {
    /// Factorises `a`. Returns `None` when a pivot is zero or not finite (singular or
    /// overflowed matrix), so no solve can ever divide by zero.
    pub fn factor(a: SMatrix<f64, N, N>) -> Option<Self> {
        // Row-major working copy `u` whose eliminated entries are kept at exactly zero, so
        // every row update runs over the full, fixed-length row (unrolled and vectorised);
        // the multipliers go to `l`, whose rows are exchanged together with those of `u`.
        let mut u = [[0.0f64; N]; N];
        for (i, row) in u.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = a[(i, j)];
            }
        }
        let mut l = [[0.0f64; N]; N];
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let mut inv_diag = [0.0; N];
        for k in 0..N {
            // Pivot: largest magnitude in column k at or below the diagonal.
            let mut p = k;
            let mut best = u[k][k].abs();
            for (i, row) in u.iter().enumerate().skip(k + 1) {
                let v = row[k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if p != k {
                perm.swap(k, p);
                u.swap(k, p);
                l.swap(k, p);
            }
            let inv = 1.0 / u[k][k];
            inv_diag[k] = inv;
            let pivot_row = u[k];
            for (row, lrow) in u.iter_mut().zip(l.iter_mut()).skip(k + 1) {
                let m = row[k] * inv;
                lrow[k] = m;
                for (v, pv) in row.iter_mut().zip(pivot_row) {
                    *v -= m * pv;
                }
                row[k] = 0.0;
            }
        }
        let mut lu = [[0.0f64; N]; N];
        for (j, col) in lu.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().enumerate() {
                *v = if i > j { l[i][j] } else { u[i][j] };
            }
        }
        Some(Self { lu, inv_diag, perm })
    }

    /// Solves `A·x = b` in place.
    #[inline]
    pub fn solve_in_place(&self, b: &mut SVector<f64, N>) {
        let mut y = [0.0f64; N];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = b[self.perm[i]];
        }
        // Forward substitution with the unit lower factor (column oriented).
        for (j, col) in self.lu.iter().enumerate() {
            let (head, tail) = y.split_at_mut(j + 1);
            let yj = head[j];
            for (yi, lij) in tail.iter_mut().zip(&col[j + 1..]) {
                *yi -= lij * yj;
            }
        }
        // Back substitution with the upper factor.
        for (j, col) in self.lu.iter().enumerate().rev() {
            let (head, tail) = y.split_at_mut(j);
            let yj = tail[0] * self.inv_diag[j];
            tail[0] = yj;
            for (yi, uij) in head.iter_mut().zip(col) {
                *yi -= uij * yj;
            }
        }
        b.as_mut_slice().copy_from_slice(&y);
    }
}

impl<const N: usize> crate::LinearSolver<N> for DenseLu<N> {
    #[inline]
    fn factor(m: SMatrix<f64, N, N>) -> Option<Self> {
        DenseLu::factor(m)
    }
    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N>) {
        DenseLu::solve_in_place(self, b)
    }
}

/// LU factorisation with partial pivoting of a matrix whose size is known at run time only
/// (`nalgebra`'s, on the heap): the solver of [`crate::DynRosenbrock`].
#[derive(Clone, Debug)]
pub struct DynLu(nalgebra::linalg::LU<f64, Dyn, Dyn>);

impl crate::FactorOf<Dyn> for DynLu {
    /// `None` when the matrix is not finite or has a zero pivot.
    fn factor_iteration(jac: &DMatrix<f64>, h_gamma: f64) -> Option<Self> {
        let m = crate::iteration_matrix(jac, h_gamma);
        if !m.iter().all(|v| v.is_finite()) {
            return None;
        }
        let lu = m.lu();
        lu.is_invertible().then_some(DynLu(lu))
    }
    fn solve_in_place(&self, b: &mut DVector<f64>) {
        // Invertible by construction, so the solve cannot fail.
        let _ = self.0.solve_mut(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_needing_pivoting() {
        // Zero leading entry forces a row exchange.
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 3.0);
        let x = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let mut b = a * x;
        let Some(lu) = DenseLu::factor(a) else {
            unreachable!("matrix is regular")
        };
        lu.solve_in_place(&mut b);
        assert!((b - x).amax() < 1e-14, "{b:?}");
    }

    #[test]
    fn random_like_8x8_matches_residual() {
        let mut a = SMatrix::<f64, 8, 8>::zeros();
        for i in 0..8 {
            for j in 0..8 {
                let s = ((i * 7 + j * 13) % 17) as f64 - 8.0;
                a[(i, j)] = s * 0.1 + if i == j { 0.05 } else { 0.0 };
            }
        }
        let x = SVector::<f64, 8>::from_fn(|i, _| (i as f64 + 1.0).sin());
        let mut b = a * x;
        let Some(lu) = DenseLu::factor(a) else {
            unreachable!("matrix is regular")
        };
        lu.solve_in_place(&mut b);
        assert!((b - x).amax() < 1e-11, "{:e}", (b - x).amax());
    }

    #[test]
    fn singular_and_nonfinite_are_refused() {
        let a = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0);
        assert!(DenseLu::factor(a).is_none());
        let b = SMatrix::<f64, 2, 2>::new(f64::NAN, 0.0, 0.0, 1.0);
        assert!(DenseLu::factor(b).is_none());
        // A NaN off the pivot path must still be caught (it reaches a pivot eventually).
        let c = SMatrix::<f64, 3, 3>::new(5.0, 1.0, 0.0, f64::NAN, 1.0, 0.0, 1.0, 0.0, 2.0);
        assert!(DenseLu::factor(c).is_none());
    }
}
