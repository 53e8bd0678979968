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

/// One leg of the elimination.
#[derive(Clone, Debug, PartialEq)]
struct Leg {
    lu: DenseLu<N_HYDRAULIC>,
    /// `D_k⁻¹·E`: the p_1, p_2 columns of the leg block's inverse.
    inv_cols: SMatrix<f64, N_HYDRAULIC, 2>,
    /// `B_k`: the body columns of the leg's p_1, p_2 rows.
    b: SMatrix<f64, 2, NB>,
    /// `C_k`: the leg's p_1, p_2 columns of the body rows.
    c: SMatrix<f64, NB, 2>,
}

impl LinearSolver<N_STATES> for PlatformLu {
    fn factor(m: SMatrix<f64, N_STATES, N_STATES>) -> Option<Self> {
        if has_platform_structure(&m) {
            if let Some(b) = Block::factor(&m) {
                return Some(PlatformLu::Block(b));
            }
        }
        DenseLu::factor(m).map(|lu| PlatformLu::Dense(Box::new(lu)))
    }

    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N_STATES>) {
        match self {
            PlatformLu::Block(block) => block.solve_in_place(b),
            PlatformLu::Dense(lu) => lu.solve_in_place(b),
        }
    }
}

/// Legs touch each other nowhere, and the body only through their p_1, p_2 rows and columns.
/// Checked column by column over the column-major storage: each test is a contiguous run.
fn has_platform_structure(m: &SMatrix<f64, N_STATES, N_STATES>) -> bool {
    let s = m.as_slice();
    // ±0 has no bit set but the sign; an OR over the shifted bit patterns vectorises.
    let zero = |from: usize, to: usize| s[from..to].iter().fold(0u64, |acc, v| acc | (v.to_bits() << 1)) == 0;
    let leg_columns = (0..BODY).all(|c| {
        let (k, within) = (c / N_HYDRAULIC, c % N_HYDRAULIC);
        let col = c * N_STATES;
        let (own, end) = (col + leg(k), col + leg(k) + N_HYDRAULIC);
        // Rows of the other legs; the body's rows unless c is a pressure column.
        zero(col, own) && zero(end, col + BODY) && (PRESSURES.contains(&within) || zero(col + BODY, col + N_STATES))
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
    fn factor(m: &SMatrix<f64, N_STATES, N_STATES>) -> Option<Self> {
        let mut schur: SMatrix<f64, NB, NB> = m.fixed_view::<NB, NB>(BODY, BODY).into_owned();
        let mut legs: [Option<Leg>; LEGS] = Default::default();
        for (k, slot) in legs.iter_mut().enumerate() {
            let lu = DenseLu::factor(m.fixed_view::<N_HYDRAULIC, N_HYDRAULIC>(leg(k), leg(k)).into_owned())?;
            let mut inv_cols = SMatrix::<f64, N_HYDRAULIC, 2>::zeros();
            let mut b = SMatrix::<f64, 2, NB>::zeros();
            let mut c = SMatrix::<f64, NB, 2>::zeros();
            for (j, &p) in PRESSURES.iter().enumerate() {
                let mut e = SVector::<f64, N_HYDRAULIC>::zeros();
                e[p] = 1.0;
                lu.solve_in_place(&mut e);
                inv_cols.set_column(j, &e);
                b.set_row(j, &m.fixed_view::<1, NB>(leg(k) + p, BODY));
                c.set_column(j, &m.fixed_view::<NB, 1>(BODY, leg(k) + p));
            }
            let corner = SMatrix::<f64, 2, 2>::from_fn(|i, j| inv_cols[(PRESSURES[i], j)]);
            schur -= c * (corner * b);
            *slot = Some(Leg { lu, inv_cols, b, c });
        }
        if !schur.iter().all(|v| v.is_finite()) {
            return None;
        }
        let schur = DenseLu::factor(schur)?;
        let [a, b, c, d, e, f] = legs;
        Some(Block { legs: [a?, b?, c?, d?, e?, f?], schur })
    }

    /// `y_k = D_k⁻¹·b_k`; `S·z = b_body − Σ C_k·y_k[p]`; `x_k = y_k − D_k⁻¹E·(B_k·z)`.
    #[inline]
    fn solve_in_place(&self, rhs: &mut SVector<f64, N_STATES>) {
        let mut r: SVector<f64, NB> = rhs.fixed_rows::<NB>(BODY).into_owned();
        let mut y = [SVector::<f64, N_HYDRAULIC>::zeros(); LEGS];
        for (k, l) in self.legs.iter().enumerate() {
            let mut yk: SVector<f64, N_HYDRAULIC> = rhs.fixed_rows::<N_HYDRAULIC>(leg(k)).into_owned();
            l.lu.solve_in_place(&mut yk);
            r -= l.c * SVector::<f64, 2>::new(yk[P_1], yk[P_2]);
            y[k] = yk;
        }
        self.schur.solve_in_place(&mut r);
        for (k, l) in self.legs.iter().enumerate() {
            let xk = y[k] - l.inv_cols * (l.b * r);
            rhs.fixed_rows_mut::<N_HYDRAULIC>(leg(k)).copy_from(&xk);
        }
        rhs.fixed_rows_mut::<NB>(BODY).copy_from(&r);
    }
}

