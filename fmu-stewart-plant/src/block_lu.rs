//! The platform's iteration matrix `M = I/(hγ) − J` solved with its structure: six leg
//! blocks D_k (6×6) that touch only the rigid body's 13 states, and only through the
//! chamber pressures p_1, p_2 — a leg's rows see the body in their p_1, p_2 rows alone (the
//! chambers' volumes and flows move with x_k, ẋ_k), the body's rows see a leg in its p_1, p_2
//! columns alone (the leg force). So
//!
//! ```text
//! M = [ D_k   E·B_k ]      E = the p_1, p_2 columns of I₆,  B_k: 2×13,  C_k: 13×2
//!     [ C_k·Eᵀ  R   ]
//! ```
//!
//! and the body's Schur complement is `S = R − Σ C_k·(Eᵀ D_k⁻¹ E)·B_k` (13×13), which needs
//! of each leg only the 2×2 corner of D_k⁻¹. A factorisation is six 6×6 LUs with two solves
//! each and a 13×13 LU — about a tenth of the dense 49×49 LU's work; a solve is twelve 6×6
//! and one 13×13 triangular pair. A matrix without that structure (a Jacobian by
//! differences, whose zeros are not exact) goes to the dense LU.

use nalgebra::{SMatrix, SVector};
use ode::{DenseLu, LinearSolver};
use servo_physics::actuator::{N_HYDRAULIC, P_1, P_2};
use servo_physics::mechanism::stewart::LEGS;
use servo_physics::platform::{leg, BODY, N_STATES};

/// The body's state count.
const NB: usize = N_STATES - BODY;
/// The rows and columns of a leg that touch the body.
const PRESSURES: [usize; 2] = [P_1, P_2];
// The structure check takes the pressures as each leg's first two states.
const _: () = assert!(P_1 == 0 && P_2 == 1);

/// The factorised iteration matrix of the platform. The block factorisation lives on the
/// stack (no allocation in a step); the dense one, 20 KB, only for a matrix without the
/// structure (a Jacobian by differences, after a non-finite analytic one), on the heap.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // the large variant is the common one: no allocation
pub enum PlatformLu {
    /// With the platform's structure.
    Block(Block),
    /// Any other matrix.
    Dense(Box<DenseLu<N_STATES>>),
}

/// The block elimination of the legs and the LU of the body's Schur complement.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    legs: [Leg; LEGS],
    schur: DenseLu<NB>,
}

/// One leg of the elimination (plain arrays: nalgebra's views and iterators cost several
/// times the instructions in these short loops).
#[derive(Clone, Debug, Default, PartialEq)]
struct Leg {
    lu: DenseLu<N_HYDRAULIC>,
    /// `D_k⁻¹·E`: the p_1, p_2 columns of the leg block's inverse.
    inv_cols: [[f64; N_HYDRAULIC]; 2],
    /// `B_k`: the body columns of the leg's p_1, p_2 rows.
    b: [[f64; NB]; 2],
    /// `C_k`: the leg's p_1, p_2 columns of the body rows.
    c: [[f64; NB]; 2],
}

impl LinearSolver<N_STATES> for PlatformLu {
    fn factor(m: SMatrix<f64, N_STATES, N_STATES>) -> Option<Self> {
        if has_platform_structure(&m) {
            if let Some(b) = Block::factor(|r, c| m[(r, c)]) {
                return Some(PlatformLu::Block(b));
            }
        }
        DenseLu::factor(m).map(|lu| PlatformLu::Dense(Box::new(lu)))
    }

    /// From the Jacobian directly: the blocks read `−J` (plus `1/(hγ)` on the diagonal), so
    /// the 49×49 iteration matrix is formed only for the dense fallback.
    fn factor_iteration(jac: &SMatrix<f64, N_STATES, N_STATES>, h_gamma: f64) -> Option<Self> {
        let d = 1.0 / h_gamma;
        if has_platform_structure(jac) {
            let at = |r: usize, c: usize| {
                if r == c {
                    -jac[(r, c)] + d
                } else {
                    -jac[(r, c)]
                }
            };
            if let Some(b) = Block::factor(at) {
                return Some(PlatformLu::Block(b));
            }
        }
        DenseLu::factor(ode::iteration_matrix(jac, h_gamma))
            .map(|lu| PlatformLu::Dense(Box::new(lu)))
    }

    /// [`Self::factor_iteration`], but a block factorisation already in `slot` is overwritten
    /// in place (a new one is 6.6 KB built and moved on the stack: a third of its cost).
    fn refactor_iteration(
        slot: &mut Option<Self>,
        jac: &SMatrix<f64, N_STATES, N_STATES>,
        h_gamma: f64,
    ) -> bool {
        if let Some(PlatformLu::Block(block)) = slot {
            let d = 1.0 / h_gamma;
            let at = |r: usize, c: usize| {
                if r == c {
                    -jac[(r, c)] + d
                } else {
                    -jac[(r, c)]
                }
            };
            if has_platform_structure(jac) && block.factor_into(at) {
                return true;
            }
        }
        *slot = Self::factor_iteration(jac, h_gamma);
        slot.is_some()
    }

    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N_STATES>) {
        match self {
            PlatformLu::Block(block) => block.solve_in_place(b),
            PlatformLu::Dense(lu) => lu.solve_in_place(b),
        }
    }
}

/// Legs touch each other nowhere, and the body only through their p_1, p_2 rows and columns
/// (of the iteration matrix or of the Jacobian: the same zeros). Checked column by column over
/// the column-major storage: each test is a contiguous run.
fn has_platform_structure(m: &SMatrix<f64, N_STATES, N_STATES>) -> bool {
    let s = m.as_slice();
    // ±0 has no bit set but the sign; an OR over the shifted bit patterns vectorises.
    let zero = |from: usize, to: usize| {
        s[from..to]
            .iter()
            .fold(0u64, |acc, v| acc | (v.to_bits() << 1))
            == 0
    };
    let leg_columns = (0..BODY).all(|c| {
        let (k, within) = (c / N_HYDRAULIC, c % N_HYDRAULIC);
        let col = c * N_STATES;
        let (own, end) = (col + leg(k), col + leg(k) + N_HYDRAULIC);
        // Rows of the other legs; the body's rows unless c is a pressure column.
        zero(col, own)
            && zero(end, col + BODY)
            && (PRESSURES.contains(&within) || zero(col + BODY, col + N_STATES))
    });
    // The body's columns: in each leg only the p_1, p_2 rows.
    let body_columns = (BODY..N_STATES).all(|c| {
        let col = c * N_STATES;
        (0..LEGS).all(|k| zero(col + leg(k) + P_2 + 1, col + leg(k) + N_HYDRAULIC))
    });
    leg_columns && body_columns
}

impl Block {
    /// Factors the legs, forms the Schur complement and factors it; `None` when a leg block
    /// or the complement is singular or not finite (the dense LU then decides).
    /// `at(r, c)`: the iteration matrix's entry.
    fn factor(at: impl Fn(usize, usize) -> f64) -> Option<Self> {
        let mut block = Block {
            legs: Default::default(),
            schur: DenseLu::default(),
        };
        block.factor_into(at).then_some(block)
    }

    /// [`Block::factor`] into `self`, overwriting every part; false (and `self` unusable)
    /// when a leg block or the complement is singular or not finite.
    fn factor_into(&mut self, at: impl Fn(usize, usize) -> f64) -> bool {
        let mut schur = SMatrix::<f64, NB, NB>::from_fn(|r, c| at(BODY + r, BODY + c));
        for (k, l) in self.legs.iter_mut().enumerate() {
            let Some(lu) =
                DenseLu::factor(SMatrix::<f64, N_HYDRAULIC, N_HYDRAULIC>::from_fn(|r, c| {
                    at(leg(k) + r, leg(k) + c)
                }))
            else {
                return false;
            };
            l.lu = lu;
            for (j, &p) in PRESSURES.iter().enumerate() {
                let mut e = SVector::<f64, N_HYDRAULIC>::zeros();
                e[p] = 1.0;
                l.lu.solve_in_place(&mut e);
                l.inv_cols[j].copy_from_slice(e.as_slice());
                for i in 0..NB {
                    l.b[j][i] = at(leg(k) + p, BODY + i);
                    l.c[j][i] = at(BODY + i, leg(k) + p);
                }
            }
            // S −= C_k·(corner·B_k), corner = the 2×2 of D_k⁻¹ at (p_1, p_2).
            let (inv_cols, b, c) = (&l.inv_cols, &l.b, &l.c);
            let corner = [
                [inv_cols[0][P_1], inv_cols[1][P_1]],
                [inv_cols[0][P_2], inv_cols[1][P_2]],
            ];
            let cb: [[f64; NB]; 2] = std::array::from_fn(|r| {
                std::array::from_fn(|i| corner[r][0] * b[0][i] + corner[r][1] * b[1][i])
            });
            for col in 0..NB {
                for row in 0..NB {
                    schur[(row, col)] -= c[0][row] * cb[0][col] + c[1][row] * cb[1][col];
                }
            }
        }
        if !schur.as_slice().iter().all(|v| v.is_finite()) {
            return false;
        }
        match DenseLu::factor(schur) {
            Some(lu) => {
                self.schur = lu;
                true
            }
            None => false,
        }
    }

    /// `y_k = D_k⁻¹·b_k`; `S·z = b_body − Σ C_k·y_k[p]`; `x_k = y_k − D_k⁻¹E·(B_k·z)`.
    #[inline]
    fn solve_in_place(&self, rhs: &mut SVector<f64, N_STATES>) {
        let s = rhs.as_mut_slice();
        let mut r = SVector::<f64, NB>::from_column_slice(&s[BODY..]);
        let mut y = [SVector::<f64, N_HYDRAULIC>::zeros(); LEGS];
        for (k, l) in self.legs.iter().enumerate() {
            let yk = &mut y[k];
            yk.as_mut_slice()
                .copy_from_slice(&s[leg(k)..leg(k) + N_HYDRAULIC]);
            l.lu.solve_in_place(yk);
            let (y1, y2) = (yk[P_1], yk[P_2]);
            for (ri, (c1, c2)) in r.as_mut_slice().iter_mut().zip(l.c[0].iter().zip(&l.c[1])) {
                *ri -= c1 * y1 + c2 * y2;
            }
        }
        self.schur.solve_in_place(&mut r);
        let z = r.as_slice();
        for (k, l) in self.legs.iter().enumerate() {
            let bz0: f64 = l.b[0].iter().zip(z).map(|(b, z)| b * z).sum();
            let bz1: f64 = l.b[1].iter().zip(z).map(|(b, z)| b * z).sum();
            for (i, xi) in s[leg(k)..leg(k) + N_HYDRAULIC].iter_mut().enumerate() {
                *xi = y[k][i] - (l.inv_cols[0][i] * bz0 + l.inv_cols[1][i] * bz1);
            }
        }
        s[BODY..].copy_from_slice(z);
    }
}
