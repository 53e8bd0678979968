//! The Jacobian ∂f/∂x of the platform's equations of motion ([`PlatformPlant::derivatives`]).
//!
//! Each leg's hydraulic block is the actuator's, analytic
//! ([`Actuator::jacobian`](crate::actuator::Actuator::jacobian)); it meets the rigid body
//! only through the leg's x_k and ẋ_k (its rows) and through its force f_k (the body's
//! columns p_1, p_2, with ∂f_k/∂p_1 = A_1, ∂f_k/∂p_2 = −A_2). The force's slopes in x_k and
//! ẋ_k (friction, end stops) are analytic. The geometric part — how x_k, ẋ_k and the body's
//! rates move with the 13 rigid-body states at fixed leg forces — is analytic in position,
//! velocity and angular velocity (with `P_k = I − n_k n_kᵀ`: `∂x_k/∂p = n_kᵀ`,
//! `∂ẋ_k/∂p = (P_k v_bk)ᵀ/l_k`, `∂ẋ_k/∂v = n_kᵀ`, `∂ẋ_k/∂ω = (R b_k × n_k)ᵀ`,
//! `∂v̇/∂p = Σ f_k P_k/(m l_k)`, `∂ω̇/∂p = I_w⁻¹ Σ f_k [R b_k]× P_k/l_k`,
//! `∂ω̇/∂ω = I_w⁻¹([I_w ω]× − [ω]× I_w)`, `∂q̇/∂ω = ½[−q_vᵀ; q_w I − [q_v]×]`), and taken by
//! central differences of [`PlatformPlant::kinematics`] and [`PlatformPlant::body_rates`] in
//! the quaternion's components (which solve no port pressure and evaluate no friction, so
//! they are smooth and cheap).

use super::{body, hydraulics, leg, Body, LegPorts, PlatformPlant, State, BODY, N_STATES};
use crate::actuator::friction::{end_stop_slopes, friction_slope};
use crate::actuator::{N_HYDRAULIC, P_1, P_2};
use crate::mechanism::stewart::LEGS;
use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

/// ∂f/∂x, rows and columns in state order.
pub type Jacobian = SMatrix<f64, N_STATES, N_STATES>;

/// ∛ε: relative increment of the central differences.
const CBRT_EPS: f64 = 6.055_454_452_393_343e-6;

/// The quaternion's columns among the body's 13.
const QUAT_COLUMNS: std::ops::Range<usize> = 3..7;

impl PlatformPlant {
    /// Writes ∂f/∂x at state `x` and currents `i_v` into `j`, which must hold zeros on entry
    /// (as the integrator passes it: only the nonzero blocks are written); `ports` as in
    /// [`PlatformPlant::derivatives`].
    pub fn jacobian(&self, x: &State, i_v: &Vector6<f64>, ports: &mut LegPorts, j: &mut Jacobian) {
        let a = &self.params.actuator;
        let b = body(x);
        let (legs, xdot) = self.kinematics(&b);
        let mut f = Vector6::zeros();
        let (mut df_dx, mut df_dv) = (Vector6::zeros(), Vector6::zeros());
        let mut leg_dx = [Vector6::zeros(); LEGS];
        let mut leg_dv = [Vector6::zeros(); LEGS];
        for k in 0..LEGS {
            let h = hydraulics(x, k);
            let aj = self.actuator.jacobian(&h, legs.x[k], xdot[k], i_v[k], &mut ports[k]);
            j.fixed_view_mut::<N_HYDRAULIC, N_HYDRAULIC>(leg(k), leg(k)).copy_from(&aj.dh);
            (leg_dx[k], leg_dv[k]) = (aj.dx, aj.dv);
            f[k] = self.actuator.force(&h, legs.x[k], xdot[k], 0.0);
            let (stop_dx, stop_dv) = end_stop_slopes(a, legs.x[k], xdot[k]);
            df_dx[k] = stop_dx;
            df_dv[k] = stop_dv - friction_slope(a, xdot[k], 0.0);
        }

        // Geometry at fixed forces: analytic in p, v and ω; central differences in the
        // quaternion's four components (the normalised attitude's derivatives).
        let mut d_body = SMatrix::<f64, 13, 13>::zeros();
        let mut d_x = SMatrix::<f64, LEGS, 13>::zeros();
        let mut d_xdot = SMatrix::<f64, LEGS, 13>::zeros();
        for c in QUAT_COLUMNS {
            let step = CBRT_EPS * b[c].abs().max(1.0);
            let (mut plus, mut minus) = (b, b);
            plus[c] += step;
            minus[c] -= step;
            let (lp, vp) = self.kinematics(&plus);
            let (lm, vm) = self.kinematics(&minus);
            let width = plus[c] - minus[c];
            let rates: Body = (self.body_rates(&plus, &lp, &f) - self.body_rates(&minus, &lm, &f)) / width;
            d_body.set_column(c, &rates);
            d_x.set_column(c, &((lp.x - lm.x) / width));
            d_xdot.set_column(c, &((vp - vm) / width));
        }
        self.analytic_body_columns(&b, &legs, &f, &mut d_body, &mut d_x, &mut d_xdot);

        // The body's response to a unit force of leg k: v̇ by n_k/m, ω̇ by I_w⁻¹·(R·b_k × n_k).
        let pose = super::pose_of(&b);
        let unit = |k: usize| -> Body {
            let tau_b = pose.r.tr_mul(&legs.rb[k].cross(&legs.n[k]));
            let dw = pose.r * tau_b.component_div(&self.platform.inertia);
            let dv: Vector3<f64> = legs.n[k] / self.platform.m;
            Body::from_fn(|i, _| match i {
                7..=9 => dv[i - 7],
                10..=12 => dw[i - 10],
                _ => 0.0,
            })
        };
        for k in 0..LEGS {
            let u = unit(k);
            // The force's own dependence on the body through x_k and ẋ_k.
            let slope = d_x.row(k) * df_dx[k] + d_xdot.row(k) * df_dv[k];
            d_body += u * slope;
            // The chamber pressures push the body.
            j.fixed_view_mut::<13, 1>(BODY, leg(k) + P_1).copy_from(&(u * a.A_1));
            j.fixed_view_mut::<13, 1>(BODY, leg(k) + P_2).copy_from(&(u * -a.A_2));
            // The body moves the leg's chambers.
            let rows = leg_dx[k] * d_x.row(k) + leg_dv[k] * d_xdot.row(k);
            j.fixed_view_mut::<N_HYDRAULIC, 13>(leg(k), BODY).copy_from(&rows);
        }
        j.fixed_view_mut::<13, 13>(BODY, BODY).copy_from(&d_body);
    }
}

impl PlatformPlant {
    /// The columns of position, velocity and angular velocity of the body's geometric
    /// Jacobian at fixed leg forces `f` (module doc), written into `d_body`, `d_x`, `d_xdot`.
    fn analytic_body_columns(
        &self,
        b: &Body,
        legs: &crate::mechanism::stewart::Legs,
        f: &Vector6<f64>,
        d_body: &mut SMatrix<f64, 13, 13>,
        d_x: &mut SMatrix<f64, LEGS, 13>,
        d_xdot: &mut SMatrix<f64, LEGS, 13>,
    ) {
        let pose = super::pose_of(b);
        let (v, omega) = super::twist_of(b);
        let m = self.platform.m;
        let inv_w = pose.r * Matrix3::from_diagonal(&self.platform.inertia.map(|i| 1.0 / i)) * pose.r.transpose();
        let i_w = self.platform.world_inertia(&pose.r);
        let (mut dv_dp, mut dtau_dp) = (Matrix3::zeros(), Matrix3::zeros());
        for k in 0..LEGS {
            let (n, r, l) = (legs.n[k], legs.rb[k], legs.l[k]);
            let proj = (Matrix3::identity() - n * n.transpose()) / l;
            let v_b = v + omega.cross(&r);
            let dxdot_dp = proj * v_b;
            let r_x_n = r.cross(&n);
            for c in 0..3 {
                d_x[(k, c)] = n[c];
                d_xdot[(k, c)] = dxdot_dp[c];
                d_xdot[(k, 7 + c)] = n[c];
                d_xdot[(k, 10 + c)] = r_x_n[c];
            }
            dv_dp += proj * (f[k] / m);
            dtau_dp += r.cross_matrix() * proj * f[k];
        }
        let dw_dp = inv_w * dtau_dp;
        let dw_dw = inv_w * ((i_w * omega).cross_matrix() - omega.cross_matrix() * i_w);
        let (qw, qv) = (b[3], Vector3::new(b[4], b[5], b[6]));
        let dq_dw = (Matrix3::identity() * qw - qv.cross_matrix()) * 0.5;
        for r in 0..3 {
            d_body[(r, 7 + r)] = 1.0;
            d_body[(3, 10 + r)] = -0.5 * qv[r];
            for c in 0..3 {
                d_body[(4 + r, 10 + c)] = dq_dw[(r, c)];
                d_body[(7 + r, c)] = dv_dp[(r, c)];
                d_body[(10 + r, c)] = dw_dp[(r, c)];
                d_body[(10 + r, 10 + c)] = dw_dw[(r, c)];
            }
        }
    }
}
