//! The actuator's part of a plant Jacobian: the derivatives of its six hydraulic equations
//! ([`Actuator::rates`]) with respect to its own states and to the piston's displacement and
//! velocity, all analytic.
//!
//! The port pressures p_P(Q_11, p_1, p_2) and p_T'(Q_12, p_1, p_2) are algebraic; their
//! sensitivities come from differentiating the port equations implicitly:
//! `∂p_P/∂p_1 = a_1/(a_1 + a_2)`, `∂p_P/∂Q_11 = 1/(a_1 + a_2)` with `a_j = k_Pj·s'(p_P − p_j)`,
//! and likewise for p_T'. The chambers' `ṗ_j = n_j·beta_eff(p_j)/V_j(x)` add
//! `n_j·beta_eff′(p_j)/V_j` on the diagonal and move with x where V_j is not floored.

use super::valve::{s_ds, Conductances};
use super::{Actuator, Hydraulics, PortPressures, N_HYDRAULIC, P_1, P_2, P_C11, P_C12, Q_11, Q_12};
use nalgebra::SMatrix;

/// ∂ḣ/∂h, rows and columns in hydraulic state order.
pub type HydraulicJacobian = SMatrix<f64, N_HYDRAULIC, N_HYDRAULIC>;

/// How the valve's port pressures and the actuator's rates move with the Knowns that are not
/// the integrator's states: `∂p_P`, `∂p_T'` with respect to p_1, p_2, the port's hose flow
/// and the current, and `∂ḣ/∂i_v` (implicit differentiation of the port equations, as
/// [`Actuator::jacobian`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PortSensitivities {
    /// ∂p_P/∂p_1, ∂p_P/∂p_2, ∂p_P/∂Q_11, ∂p_P/∂i_v.
    pub p_p: [f64; 4],
    /// ∂p_T'/∂p_1, ∂p_T'/∂p_2, ∂p_T'/∂Q_12, ∂p_T'/∂i_v.
    pub p_r: [f64; 4],
    /// ∂ḣ/∂i_v, in hydraulic state order.
    pub di: Hydraulics,
}

/// The valve bridge at its port solution: the orifice functions `s` (PA, PB, AT, BT), the
/// conductance-weighted slopes `a_j = k_Pj·s'`, `b_j = k_jT·s'` and their sums per port.
struct Bridge {
    s: [f64; 4],
    a_1: f64,
    a_2: f64,
    b_1: f64,
    b_2: f64,
    d_p: f64,
    d_t: f64,
}

/// The derivatives of the actuator's hydraulic equations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorJacobian {
    /// ∂ḣ/∂h.
    pub dh: HydraulicJacobian,
    /// ∂ḣ/∂x, the piston displacement (chamber volumes), 1/s per m.
    pub dx: Hydraulics,
    /// ∂ḣ/∂v, the piston velocity.
    pub dv: Hydraulics,
}

impl Actuator {
    /// Solves the ports at `h` (warm start and result in `ports`) and returns the
    /// [`Bridge`] there: the orifice flows and their slopes with respect to their own pressure
    /// drop.
    fn bridge(&self, h: &Hydraulics, k: &Conductances, ports: &mut PortPressures) -> Bridge {
        let r = self.params.dp_reg;
        self.solve_ports(h, k, ports);
        let (p_1, p_2) = (h[P_1], h[P_2]);
        let (p_pp, p_tt) = (ports.p_p(), ports.p_r());
        let (s_pa, ds_pa) = s_ds(p_pp - p_1, r);
        let (s_pb, ds_pb) = s_ds(p_pp - p_2, r);
        let (s_at, ds_at) = s_ds(p_1 - p_tt, r);
        let (s_bt, ds_bt) = s_ds(p_2 - p_tt, r);
        let (a_1, a_2) = (k.k_pa * ds_pa, k.k_pb * ds_pb);
        let (b_1, b_2) = (k.k_at * ds_at, k.k_bt * ds_bt);
        Bridge {
            s: [s_pa, s_pb, s_at, s_bt],
            a_1,
            a_2,
            b_1,
            b_2,
            d_p: a_1 + a_2,
            d_t: b_1 + b_2,
        }
    }

    /// [`PortSensitivities`] at `h` and `i_v` (A); `ports` as in [`Actuator::rates`]. The
    /// valve's gain slopes [`Conductances::slopes`] make the current's column; at the rated
    /// current and beyond it is zero (the valve is saturated).
    pub fn port_sensitivities(
        &self,
        h: &Hydraulics,
        x: f64,
        i_v: f64,
        ports: &mut PortPressures,
    ) -> PortSensitivities {
        let p = &self.params;
        let k = self.conductances(i_v);
        let dk = Conductances::slopes(self.k_1, p.i_N, i_v);
        let (p_1, p_2) = (h[P_1], h[P_2]);
        let b = self.bridge(h, &k, ports);
        let ([s_pa, s_pb, s_at, s_bt], a_1, a_2, b_1, b_2) = (b.s, b.a_1, b.a_2, b.b_1, b.b_2);
        let (d_p, d_t) = (b.d_p, b.d_t);
        // Q_11 = k_PA·s_PA + k_PB·s_PB at fixed Q_11: dk·s + d_p·dp_P = 0; likewise the return.
        let pp_i = -(dk.k_pa * s_pa + dk.k_pb * s_pb) / d_p;
        let pt_i = (dk.k_at * s_at + dk.k_bt * s_bt) / d_t;
        let dq_pa = dk.k_pa * s_pa + a_1 * pp_i;
        let dq_pb = dk.k_pb * s_pb + a_2 * pp_i;
        let dq_at = dk.k_at * s_at - b_1 * pt_i;
        let dq_bt = dk.k_bt * s_bt - b_2 * pt_i;
        let (c_1, c_2) = self.chamber_capacitances(x, p_1, p_2);
        let mut di = Hydraulics::zeros();
        di[P_1] = (dq_pa - dq_at) / c_1;
        di[P_2] = (dq_pb - dq_bt) / c_2;
        di[Q_11] = -pp_i / p.I_11;
        di[Q_12] = pt_i / p.I_12;
        PortSensitivities {
            p_p: [a_1 / d_p, a_2 / d_p, 1.0 / d_p, pp_i],
            p_r: [b_1 / d_t, b_2 / d_t, -1.0 / d_t, pt_i],
            di,
        }
    }

    /// The Jacobian of [`Actuator::rates`] at `h`, `x`, `v`, `i_v`; `ports` as there (warm
    /// start in, solution at `h` out).
    pub fn jacobian(
        &self,
        h: &Hydraulics,
        x: f64,
        v: f64,
        i_v: f64,
        ports: &mut PortPressures,
    ) -> ActuatorJacobian {
        let p = &self.params;
        let k = self.conductances(i_v);
        let (p_1, p_2) = (h[P_1], h[P_2]);
        let Bridge {
            s: [s_pa, s_pb, s_at, s_bt],
            a_1,
            a_2,
            b_1,
            b_2,
            d_p,
            d_t,
        } = self.bridge(h, &k, ports);

        // Implicit port sensitivities.
        let (pp_1, pp_2, pp_q) = (a_1 / d_p, a_2 / d_p, 1.0 / d_p);
        let (pt_1, pt_2, pt_q) = (b_1 / d_t, b_2 / d_t, -1.0 / d_t);

        let vol = self.volumes(x);
        let ((beta_1, dbeta_1), (beta_2, dbeta_2)) =
            (self.air.beta_eff_slope(p_1), self.air.beta_eff_slope(p_2));
        let (c_1, c_2) = (vol.v_1 / beta_1, vol.v_2 / beta_2);
        let mut j = HydraulicJacobian::zeros();
        let (mut dx, mut dv) = (Hydraulics::zeros(), Hydraulics::zeros());

        // Chamber balances: n_1 = q_PA − q_AT − leak − A_1·v, n_2 = q_PB − q_BT + leak + A_2·v.
        let dn1_dp1 = a_1 * (pp_1 - 1.0) - b_1 * (1.0 - pt_1) - p.C_pin;
        let dn1_dp2 = a_1 * pp_2 + b_1 * pt_2 + p.C_pin;
        let dn2_dp1 = a_2 * pp_1 + b_2 * pt_1 + p.C_pin;
        let dn2_dp2 = a_2 * (pp_2 - 1.0) - b_2 * (1.0 - pt_2) - p.C_pin;
        j[(P_1, P_1)] = dn1_dp1 / c_1;
        j[(P_1, P_2)] = dn1_dp2 / c_1;
        j[(P_1, Q_11)] = a_1 * pp_q / c_1;
        j[(P_1, Q_12)] = b_1 * pt_q / c_1;
        dv[P_1] = -p.A_1 / c_1;
        j[(P_2, P_1)] = dn2_dp1 / c_2;
        j[(P_2, P_2)] = dn2_dp2 / c_2;
        j[(P_2, Q_11)] = a_2 * pp_q / c_2;
        j[(P_2, Q_12)] = b_2 * pt_q / c_2;
        dv[P_2] = p.A_2 / c_2;
        // The air law's slope on the diagonal; V_j moves with x where it is not floored.
        let n_1 = k.k_pa * s_pa - k.k_at * s_at - p.C_pin * (p_1 - p_2) - p.A_1 * v;
        let n_2 = k.k_pb * s_pb - k.k_bt * s_bt + p.C_pin * (p_1 - p_2) + p.A_2 * v;
        if dbeta_1 != 0.0 {
            j[(P_1, P_1)] += n_1 * dbeta_1 / vol.v_1;
        }
        if dbeta_2 != 0.0 {
            j[(P_2, P_2)] += n_2 * dbeta_2 / vol.v_2;
        }
        if vol.v_1_moves {
            dx[P_1] = -n_1 * (p.A_1 / beta_1) / (c_1 * c_1);
        }
        if vol.v_2_moves {
            dx[P_2] = n_2 * (p.A_2 / beta_2) / (c_2 * c_2);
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
        ActuatorJacobian { dh: j, dx, dv }
    }
}
