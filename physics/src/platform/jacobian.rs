//! The Jacobian ∂f/∂x of the platform's equations of motion ([`PlatformPlant::derivatives`]).
//!
//! Each leg's hydraulic block is the actuator's, analytic
//! ([`Actuator::jacobian`](crate::actuator::Actuator::jacobian)); it meets the rigid body
//! only through the leg's x_k and ẋ_k (its rows) and through its force f_k (the body's
//! columns p_1, p_2, with ∂f_k/∂p_1 = A_1, ∂f_k/∂p_2 = −A_2). The force's slopes in x_k and
//! ẋ_k (friction, end stops) are analytic. The geometric part — how x_k, ẋ_k and the body's
//! rates move with the 13 rigid-body states at fixed leg forces — is taken by central
//! differences of [`PlatformPlant::kinematics`] and [`PlatformPlant::body_rates`], which
//! solve no port pressure and evaluate no friction, so they are smooth and cheap.

use super::{body, hydraulics, leg, Body, LegPorts, PlatformPlant, State, BODY, N_STATES};
use crate::actuator::friction::{end_stop_slopes, friction_slope};
use crate::actuator::{N_HYDRAULIC, P_1, P_2};
use crate::mechanism::stewart::LEGS;
use nalgebra::{SMatrix, Vector3, Vector6};

/// ∂f/∂x, rows and columns in state order.
pub type Jacobian = SMatrix<f64, N_STATES, N_STATES>;

/// ∛ε: relative increment of the central differences.
const CBRT_EPS: f64 = 6.055_454_452_393_343e-6;

/// Smallest magnitude each rigid-body state's increment is taken relative to: position 1 m,
/// quaternion 1, velocity 0.1 m/s, angular velocity 0.1 rad/s.
const SCALE: [f64; 13] = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1];

impl PlatformPlant {
    /// Writes ∂f/∂x at state `x` and currents `i_v` into `j`; `ports` as in
    /// [`PlatformPlant::derivatives`].
    pub fn jacobian(&self, x: &State, i_v: &Vector6<f64>, ports: &mut LegPorts, j: &mut Jacobian) {
        *j = Jacobian::zeros();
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

        // Geometry at fixed forces, by central differences over the 13 body states.
        let mut d_body = SMatrix::<f64, 13, 13>::zeros();
        let mut d_x = SMatrix::<f64, LEGS, 13>::zeros();
        let mut d_xdot = SMatrix::<f64, LEGS, 13>::zeros();
        for c in 0..13 {
            let step = CBRT_EPS * b[c].abs().max(SCALE[c]);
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
