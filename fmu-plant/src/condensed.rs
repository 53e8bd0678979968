//! The plant's iteration matrix `M = I/(hγ) − J` solved with its structure (`plant.md`
//! "Equations of motion"): the rows of x_p, p_C11 and p_C12 each tie their state to one
//! other state only (ẋ_p = v_p; ṗ_C11 to Q_11, ṗ_C12 to Q_12, besides themselves). These three
//! are eliminated first, and a dense 5×5 LU with partial pivoting solves for p_1, p_2, Q_11,
//! Q_12 and v_p: about a quarter of the 8×8 factorisation's work, and half of each solve's.
//!
//! The pivots of the elimination are `1/(hγ)` (x_p) and `1/(hγ) + 1/(R·C)` (the hose nodes),
//! taken without pivoting. Where that would grow an entry of the kept rows more than
//! tenfold (in an end stop with a long step, ∂v̇_p/∂x_p is large against 1/(hγ)), and for a
//! matrix without the structure (a Jacobian by differences, whose zeros are not exact), the
//! dense 8×8 LU with partial pivoting solves instead.

use nalgebra::{SMatrix, SVector};
use ode::{DenseLu, LinearSolver};
use servo_physics::plant::{N_STATES, P_1, P_2, P_C11, P_C12, Q_11, Q_12, V_P, X_P};

/// Largest growth of an entry of the kept rows that the elimination accepts.
const GROWTH: f64 = 10.0;

/// The states solved by the dense 5×5 LU.
const KEPT: [usize; 5] = [P_1, P_2, Q_11, Q_12, V_P];
/// Each eliminated state, the one other state its row involves, and that state's place in
/// [`KEPT`].
const CHAINS: [(usize, usize, usize); 3] = [(X_P, V_P, 4), (P_C11, Q_11, 2), (P_C12, Q_12, 3)];

/// The factorised iteration matrix of the plant.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantLu {
    /// With the plant's structure.
    Condensed(Condensed),
    /// Any other matrix.
    Dense(DenseLu<N_STATES>),
}

/// The elimination of x_p, p_C11 and p_C12, and the LU of what is left.
#[derive(Clone, Debug, PartialEq)]
pub struct Condensed {
    lu: DenseLu<5>,
    /// `1/M_ee` of each eliminated state e.
    inv_pivot: [f64; 3],
    /// `M_ec`: the eliminated row's entry for the state it involves.
    coupling: [f64; 3],
    /// `M_ke/M_ee` for each kept row k and eliminated state e.
    w: [[f64; 3]; 5],
}

impl LinearSolver<N_STATES> for PlantLu {
    fn factor(m: SMatrix<f64, N_STATES, N_STATES>) -> Option<Self> {
        if has_plant_structure(&m) {
            if let Some(c) = Condensed::factor(&m) {
                return Some(PlantLu::Condensed(c));
            }
        }
        DenseLu::factor(m).map(PlantLu::Dense)
    }

    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N_STATES>) {
        match self {
            PlantLu::Condensed(c) => c.solve_in_place(b),
            PlantLu::Dense(lu) => lu.solve_in_place(b),
        }
    }
}

/// Each eliminated row is exactly zero outside its diagonal and its one coupling.
fn has_plant_structure(m: &SMatrix<f64, N_STATES, N_STATES>) -> bool {
    CHAINS
        .iter()
        .all(|&(e, c, _)| (0..N_STATES).all(|j| j == e || j == c || m[(e, j)] == 0.0))
}

impl Condensed {
    /// `z_e = (b_e − M_ec·z_c)/M_ee` put into the kept rows (of a matrix with the plant's
    /// structure): their matrix gains `−(M_ke/M_ee)·M_ec` in column c, their right side
    /// `−(M_ke/M_ee)·b_e`. `None` when a pivot is zero or not finite, an entry would grow
    /// beyond [`GROWTH`], or the 5×5 LU fails: the dense LU then decides (with its own
    /// pivoting).
    fn factor(m: &SMatrix<f64, N_STATES, N_STATES>) -> Option<Self> {
        let mut inv_pivot = [0.0; 3];
        let mut coupling = [0.0; 3];
        for (i, &(e, c, _)) in CHAINS.iter().enumerate() {
            let pivot = m[(e, e)];
            if !(pivot != 0.0 && pivot.is_finite()) {
                return None;
            }
            inv_pivot[i] = 1.0 / pivot;
            coupling[i] = m[(e, c)];
        }
        let mut w = [[0.0; 3]; 5];
        let mut r = SMatrix::<f64, 5, 5>::zeros();
        for (a, &k) in KEPT.iter().enumerate() {
            for (b, &j) in KEPT.iter().enumerate() {
                r[(a, b)] = m[(k, j)];
            }
            for (i, &(e, _, c_at)) in CHAINS.iter().enumerate() {
                w[a][i] = m[(k, e)] * inv_pivot[i];
                let update = w[a][i] * coupling[i];
                // Element growth beyond GROWTH (an end stop with a long step): the dense
                // LU's pivoting does better.
                if update.abs() > GROWTH * r[(a, c_at)].abs() {
                    return None;
                }
                r[(a, c_at)] -= update;
            }
        }
        DenseLu::factor(r).map(|lu| Condensed {
            lu,
            inv_pivot,
            coupling,
            w,
        })
    }

    #[inline]
    fn solve_in_place(&self, b: &mut SVector<f64, N_STATES>) {
        let mut y = SVector::<f64, 5>::zeros();
        for (a, &k) in KEPT.iter().enumerate() {
            let mut v = b[k];
            for (i, &(e, _, _)) in CHAINS.iter().enumerate() {
                v -= self.w[a][i] * b[e];
            }
            y[a] = v;
        }
        self.lu.solve_in_place(&mut y);
        for (i, &(e, _, c_at)) in CHAINS.iter().enumerate() {
            b[e] = (b[e] - self.coupling[i] * y[c_at]) * self.inv_pivot[i];
        }
        for (a, &k) in KEPT.iter().enumerate() {
            b[k] = y[a];
        }
    }
}
