//! The Jacobian ∂f/∂x of the plant's equations of motion ([`Plant::derivatives`], `plant.md`
//! "Equations of motion"), for the implicit integrator inside fmi2DoStep.
//!
//! The port pressures p_P(Q_11, p_1, p_2) and p_T'(Q_12, p_1, p_2) are algebraic; their
//! sensitivities come from differentiating the port equations implicitly:
//! `∂p_P/∂p_1 = a_1/(a_1 + a_2)`, `∂p_P/∂Q_11 = 1/(a_1 + a_2)` with `a_j = k_Pj·s'(p_P − p_j)`,
//! and likewise for p_T'. Every entry is analytic except the mechanism's part of
//! `∂v̇_p/∂x_p` (M, V/v_p², G and φ′ depend on x_p through φ‴ and θ‴), taken by one
//! central difference of [`Mechanism::mass_terms`](crate::mechanism::Mechanism::mass_terms)
//! alone: no port solve, so the solver's round-off does not enter it.

use crate::friction::{end_stop_force, end_stop_slopes, friction_force, friction_slope};
use crate::plant::{Plant, PortPressures, State, N_STATES, P_1, P_2, P_C11, P_C12, Q_11, Q_12, V_P, X_P};
use crate::valve::s_ds;
use nalgebra::SMatrix;

/// ∂f/∂x, rows and columns in `plant.md` state order.
pub type Jacobian = SMatrix<f64, N_STATES, N_STATES>;

/// ∛ε: relative increment of the one central difference (x_p column of the v_p row).
const CBRT_EPS: f64 = 6.055_454_452_393_343e-6;

impl Plant {
    /// Writes ∂f/∂x at state `x` and current `i_v` into `j`. `ports` as in
    /// [`Plant::derivatives`] (warm start in, solution at `x` out).
    pub fn jacobian(&self, x: &State, i_v: f64, ports: &mut PortPressures, j: &mut Jacobian) {
        let p = &self.params;
        let r = p.dp_reg;
        let k = self.conductances(i_v);
        self.solve_ports(x, &k, ports);
        let (p_1, p_2, v_p, x_p) = (x[P_1], x[P_2], x[V_P], x[X_P]);
        let (p_pp, p_tt) = (ports.p_p(), ports.p_r());

        // Orifice flows and their slopes with respect to their own pressure drop.
        let (s_pa, ds_pa) = s_ds(p_pp - p_1, r);
        let (s_pb, ds_pb) = s_ds(p_pp - p_2, r);
        let (s_at, ds_at) = s_ds(p_1 - p_tt, r);
        let (s_bt, ds_bt) = s_ds(p_2 - p_tt, r);
        let (a_1, a_2) = (k.k_pa * ds_pa, k.k_pb * ds_pb);
        let (b_1, b_2) = (k.k_at * ds_at, k.k_bt * ds_bt);
        let (d_p, d_t) = (a_1 + a_2, b_1 + b_2);

        // Implicit port sensitivities.
        let (pp_1, pp_2, pp_q) = (a_1 / d_p, a_2 / d_p, 1.0 / d_p);
        let (pt_1, pt_2, pt_q) = (b_1 / d_t, b_2 / d_t, -1.0 / d_t);

        let vol = self.volumes(x_p);
        let ((beta_1, dbeta_1), (beta_2, dbeta_2)) = (self.air.beta_eff_slope(p_1), self.air.beta_eff_slope(p_2));
        let (c_1, c_2) = (vol.v_1 / beta_1, vol.v_2 / beta_2);
        let mt = self.mech.mass_terms(x_p);
        *j = Jacobian::zeros();

        // Chamber balances: n_1 = q_PA − q_AT − leak − A_1·v_p, n_2 = q_PB − q_BT + leak + A_2·v_p.
        let dn1_dp1 = a_1 * (pp_1 - 1.0) - b_1 * (1.0 - pt_1) - p.C_pin;
        let dn1_dp2 = a_1 * pp_2 + b_1 * pt_2 + p.C_pin;
        let dn2_dp1 = a_2 * pp_1 + b_2 * pt_1 + p.C_pin;
        let dn2_dp2 = a_2 * (pp_2 - 1.0) - b_2 * (1.0 - pt_2) - p.C_pin;
        j[(P_1, P_1)] = dn1_dp1 / c_1;
        j[(P_1, P_2)] = dn1_dp2 / c_1;
        j[(P_1, Q_11)] = a_1 * pp_q / c_1;
        j[(P_1, Q_12)] = b_1 * pt_q / c_1;
        j[(P_1, V_P)] = -p.A_1 / c_1;
        j[(P_2, P_1)] = dn2_dp1 / c_2;
        j[(P_2, P_2)] = dn2_dp2 / c_2;
        j[(P_2, Q_11)] = a_2 * pp_q / c_2;
        j[(P_2, Q_12)] = b_2 * pt_q / c_2;
        j[(P_2, V_P)] = p.A_2 / c_2;
        // ṗ_j = n_j·beta_eff(p_j)/V_j(x_p): the air law adds n_j·beta_eff′(p_j)/V_j on the
        // diagonal, and V_j moves with x_p where it is not floored at V_0j/10.
        let n_1 = k.k_pa * s_pa - k.k_at * s_at - p.C_pin * (p_1 - p_2) - p.A_1 * v_p;
        let n_2 = k.k_pb * s_pb - k.k_bt * s_bt + p.C_pin * (p_1 - p_2) + p.A_2 * v_p;
        if dbeta_1 != 0.0 {
            j[(P_1, P_1)] += n_1 * dbeta_1 / vol.v_1;
        }
        if dbeta_2 != 0.0 {
            j[(P_2, P_2)] += n_2 * dbeta_2 / vol.v_2;
        }
        if vol.v_1_moves {
            j[(P_1, X_P)] = -n_1 * (p.A_1 / beta_1) / (c_1 * c_1);
        }
        if vol.v_2_moves {
            j[(P_2, X_P)] = n_2 * (p.A_2 / beta_2) / (c_2 * c_2);
        }

        // Hoses.
        j[(P_C11, P_C11)] = -1.0 / (p.R_11 * p.C_11);
        j[(P_C11, Q_11)] = -1.0 / p.C_11;
        j[(P_C12, P_C12)] = -1.0 / (p.R_12 * p.C_12);
        j[(P_C12, Q_12)] = 1.0 / p.C_12;
        j[(Q_11, P_1)] = -pp_1 / p.I_11;
        j[(Q_11, P_2)] = -pp_2 / p.I_11;
        j[(Q_11, P_C11)] = 1.0 / p.I_11;
        j[(Q_11, Q_11)] = -pp_q / p.I_11;
        j[(Q_12, P_1)] = pt_1 / p.I_12;
        j[(Q_12, P_2)] = pt_2 / p.I_12;
        j[(Q_12, P_C12)] = -1.0 / p.I_12;
        j[(Q_12, Q_12)] = pt_q / p.I_12;

        // Piston: v̇_p = F/M with F = A_1·p_1 − A_2·p_2 − V·v_p² − G − F_fr + F_stop.
        let (stop_dx, stop_dv) = end_stop_slopes(p, x_p, v_p);
        j[(V_P, P_1)] = p.A_1 / mt.m;
        j[(V_P, P_2)] = -p.A_2 / mt.m;
        j[(V_P, V_P)] = (-2.0 * mt.v_coeff * v_p - friction_slope(p, v_p, mt.dphi) + stop_dv) / mt.m;
        // The x_p slope of the mechanism terms (with F_stop held) by one difference; the stop
        // force's own kinked slope exactly.
        let f_held = p.A_1 * p_1 - p.A_2 * p_2 + end_stop_force(p, x_p, v_p);
        let accel = |x_p: f64| {
            let mt = self.mech.mass_terms(x_p);
            (f_held - mt.v_coeff * v_p * v_p - mt.g - friction_force(p, v_p, mt.dphi)) / mt.m
        };
        let dx = CBRT_EPS * x_p.abs().max(0.1 * p.stroke);
        let (x_plus, x_minus) = (x_p + dx, x_p - dx);
        let mech_dx = (accel(x_plus) - accel(x_minus)) / (x_plus - x_minus);
        j[(V_P, X_P)] = mech_dx + stop_dx / mt.m;
        j[(X_P, V_P)] = 1.0;
    }
}
