//! The Jacobian ∂f/∂x of the platform's equations of motion ([`PlatformPlant::derivatives`]).
//!
//! Each leg's hydraulic block is the actuator's, analytic
//! ([`Actuator::jacobian`](crate::actuator::Actuator::jacobian)); it meets the rigid body
//! only through the leg's x_k and ẋ_k (its rows) and through its force f_k (the body's
//! columns p_1, p_2, with ∂f_k/∂p_1 = A_1, ∂f_k/∂p_2 = −A_2). The force's slopes in x_k and
//! ẋ_k (friction, end stops) are analytic. The geometric part — how x_k, ẋ_k and the body's
//! rates move with the 13 rigid-body states at fixed leg forces — is analytic too. With
//! `P_k = I − n_k n_kᵀ`, `r_k = R·b_k`, `v_bk = v + ω × r_k`:
//! `∂x_k/∂p = n_kᵀ`, `∂ẋ_k/∂p = (P_k v_bk)ᵀ/l_k`, `∂ẋ_k/∂v = n_kᵀ`, `∂ẋ_k/∂ω = (r_k × n_k)ᵀ`,
//! `∂v̇/∂p = Σ f_k P_k/(m l_k)`, `∂ω̇/∂p = I_w⁻¹ Σ f_k [r_k]× P_k/l_k`,
//! `∂ω̇/∂ω = I_w⁻¹([I_w ω]× − [ω]× I_w)`, `∂q̇/∂ω = ½[−q_vᵀ; q_w I − [q_v]×]`. The
//! quaternion's columns go through a small rotation δθ of the body (`R → (I + [δθ]×)·R`,
//! `attitude_of_quaternion`): `∂x_k/∂θ = (r_k × n_k)ᵀ`,
//! `∂ẋ_k/∂θ = (r_k × (P_k v_bk/l_k + n_k × ω))ᵀ`, `∂v̇/∂θ = −Σ f_k P_k [r_k]×/(m l_k)`,
//! `∂τ/∂θ = Σ f_k ([n_k]×[r_k]× − [r_k]× P_k [r_k]×/l_k)` and, with `u = τ − ω × I_w ω`,
//! `∂ω̇/∂θ = I_w⁻¹([u]× + ∂τ/∂θ + [ω]×([I_w ω]× − I_w [ω]×)) − [ω̇]×`; `q̇ = ½(0, ω) ⊗ q` is
//! linear in q.

use super::{body, hydraulics, leg, Body, LegPorts, PlatformPlant, State, BODY, N_STATES};
use crate::actuator::friction::{end_stop_slopes, friction_slope};
use crate::actuator::{Hydraulics, N_HYDRAULIC, P_1, P_2};
use crate::mechanism::stewart::{euler_rate_map, LEGS};
use nalgebra::{Matrix3, SMatrix, Vector3, Vector6};

/// ∂f/∂x, rows and columns in state order.
pub type Jacobian = SMatrix<f64, N_STATES, N_STATES>;

/// The quaternion's first column among the body's 13.
const Q: usize = 3;

/// How the legs move with the rigid body at one state: rows leg by leg, columns the body's
/// 13 states. Written by [`PlatformPlant::jacobian`]'s geometric part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegMotion {
    /// ∂x_k/∂(body).
    pub x: SMatrix<f64, LEGS, 13>,
    /// ∂ẋ_k/∂(body).
    pub xdot: SMatrix<f64, LEGS, 13>,
    /// ∂f_k/∂(body) at fixed chamber pressures: the friction's and end stop's slopes through
    /// the leg's motion (∂f_k/∂p_1 = A_1, ∂f_k/∂p_2 = −A_2 besides).
    pub force: SMatrix<f64, LEGS, 13>,
}

/// The partial derivatives of the platform's rates and outputs (the Knowns: the 49 states
/// and the six currents) at one state, for directional derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformPartials {
    /// ∂f/∂x of [`PlatformPlant::derivatives`].
    pub j: Jacobian,
    /// ∂ḣ_k/∂i_v[k]: each current moves its own leg's hydraulic rates only
    /// ([`Actuator::port_sensitivities`](crate::actuator::Actuator::port_sensitivities)).
    pub di: [Hydraulics; LEGS],
    /// The legs' displacements, velocities and forces against the body.
    pub legs: LegMotion,
    /// ∂(x, y, z, roll, pitch, yaw)/∂(r, q) of [`PlatformOutputs::pose`](super::PlatformOutputs):
    /// the identity for the position, `E(η)⁻¹·∂θ/∂q` for the Euler angles (E of
    /// [`euler_rate_map`], ω = E·η̇).
    pub pose: SMatrix<f64, 6, 7>,
}

impl PlatformPlant {
    /// Writes ∂f/∂x at state `x` and currents `i_v` into `j`, which must hold zeros on entry
    /// (as the integrator passes it: only the nonzero blocks are written); `ports` as in
    /// [`PlatformPlant::derivatives`].
    pub fn jacobian(&self, x: &State, i_v: &Vector6<f64>, ports: &mut LegPorts, j: &mut Jacobian) {
        self.jacobian_with_motion(x, i_v, ports, j);
    }

    /// [`PlatformPlant::jacobian`] (into a zeroed `j`), the currents' columns, the legs'
    /// motion and the pose's derivatives at `x`, `i_v`; `ports` as there.
    pub fn partials(
        &self,
        x: &State,
        i_v: &Vector6<f64>,
        ports: &mut LegPorts,
    ) -> PlatformPartials {
        let mut j = Jacobian::zeros();
        let legs = self.jacobian_with_motion(x, i_v, ports, &mut j);
        let b = body(x);
        let (lengths, _) = self.kinematics(&b);
        let di = std::array::from_fn(|k| {
            self.actuator
                .port_sensitivities(&hydraulics(x, k), lengths.x[k], i_v[k], &mut ports[k])
                .di
        });
        let eta = super::pose_of(&b).displacement(self.platform.z_home);
        let (e, _) = euler_rate_map([eta[3], eta[4], eta[5]], [0.0; 3]);
        let turn = e
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_element(f64::NAN))
            * attitude_of_quaternion(&b);
        let mut pose = SMatrix::<f64, 6, 7>::zeros();
        pose.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        pose.fixed_view_mut::<3, 4>(3, Q).copy_from(&turn);
        PlatformPartials { j, di, legs, pose }
    }

    /// [`PlatformPlant::jacobian`], returning the legs' motion it is built from.
    fn jacobian_with_motion(
        &self,
        x: &State,
        i_v: &Vector6<f64>,
        ports: &mut LegPorts,
        j: &mut Jacobian,
    ) -> LegMotion {
        let a = &self.params.actuator;
        let b = body(x);
        let (legs, xdot) = self.kinematics(&b);
        let mut f = Vector6::zeros();
        let (mut df_dx, mut df_dv) = (Vector6::zeros(), Vector6::zeros());
        let mut leg_dx = [Vector6::zeros(); LEGS];
        let mut leg_dv = [Vector6::zeros(); LEGS];
        for k in 0..LEGS {
            let h = hydraulics(x, k);
            let aj = self
                .actuator
                .jacobian(&h, legs.x[k], xdot[k], i_v[k], &mut ports[k]);
            j.fixed_view_mut::<N_HYDRAULIC, N_HYDRAULIC>(leg(k), leg(k))
                .copy_from(&aj.dh);
            (leg_dx[k], leg_dv[k]) = (aj.dx, aj.dv);
            f[k] = self.actuator.force(&h, legs.x[k], xdot[k], 0.0);
            let (stop_dx, stop_dv) = end_stop_slopes(a, legs.x[k], xdot[k]);
            df_dx[k] = stop_dx;
            df_dv[k] = stop_dv - friction_slope(a, xdot[k], 0.0);
        }

        // Geometry at fixed forces (module doc).
        let mut d_body = SMatrix::<f64, 13, 13>::zeros();
        let mut d_x = SMatrix::<f64, LEGS, 13>::zeros();
        let mut d_xdot = SMatrix::<f64, LEGS, 13>::zeros();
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
        let mut d_force = SMatrix::<f64, LEGS, 13>::zeros();
        for k in 0..LEGS {
            let u = unit(k);
            // The force's own dependence on the body through x_k and ẋ_k.
            let slope = d_x.row(k) * df_dx[k] + d_xdot.row(k) * df_dv[k];
            d_force.set_row(k, &slope);
            d_body += u * slope;
            // The chamber pressures push the body.
            j.fixed_view_mut::<13, 1>(BODY, leg(k) + P_1)
                .copy_from(&(u * a.A_1));
            j.fixed_view_mut::<13, 1>(BODY, leg(k) + P_2)
                .copy_from(&(u * -a.A_2));
            // The body moves the leg's chambers.
            let rows = leg_dx[k] * d_x.row(k) + leg_dv[k] * d_xdot.row(k);
            j.fixed_view_mut::<N_HYDRAULIC, 13>(leg(k), BODY)
                .copy_from(&rows);
        }
        j.fixed_view_mut::<13, 13>(BODY, BODY).copy_from(&d_body);
        LegMotion {
            x: d_x,
            xdot: d_xdot,
            force: d_force,
        }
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
        let inv_w = pose.r
            * Matrix3::from_diagonal(&self.platform.inertia.map(|i| 1.0 / i))
            * pose.r.transpose();
        let i_w = self.platform.world_inertia(&pose.r);
        let t = attitude_of_quaternion(b);
        let (mut dv_dp, mut dtau_dp) = (Matrix3::zeros(), Matrix3::zeros());
        let (mut dv_dth, mut dtau_dth) = (Matrix3::zeros(), Matrix3::zeros());
        let mut tau = Vector3::zeros();
        for k in 0..LEGS {
            let (n, r, l) = (legs.n[k], legs.rb[k], legs.l[k]);
            let proj = (Matrix3::identity() - n * n.transpose()) / l;
            let v_b = v + omega.cross(&r);
            let dxdot_dp = proj * v_b;
            let r_x_n = r.cross(&n);
            let dxdot_dth = (t.transpose() * r.cross(&(dxdot_dp + n.cross(&omega)))).transpose();
            let dx_dth = (t.transpose() * r_x_n).transpose();
            for c in 0..3 {
                d_x[(k, c)] = n[c];
                d_xdot[(k, c)] = dxdot_dp[c];
                d_xdot[(k, 7 + c)] = n[c];
                d_xdot[(k, 10 + c)] = r_x_n[c];
            }
            d_x.fixed_view_mut::<1, 4>(k, Q).copy_from(&dx_dth);
            d_xdot.fixed_view_mut::<1, 4>(k, Q).copy_from(&dxdot_dth);
            let (r_x, dn_dp) = (r.cross_matrix(), proj * f[k]);
            dv_dp += dn_dp / m;
            dtau_dp += r_x * dn_dp;
            // A rotation δθ moves R·b_k by δθ × R·b_k = −[R·b_k]×·δθ.
            dv_dth -= dn_dp * r_x / m;
            dtau_dth += n.cross_matrix() * r_x * f[k] - r_x * dn_dp * r_x;
            tau += r_x_n * f[k];
        }
        let dw_dp = inv_w * dtau_dp;
        let w_x = omega.cross_matrix();
        let gyro = (i_w * omega).cross_matrix() - w_x * i_w;
        let dw_dw = inv_w * gyro;
        // ω̇ = I_w⁻¹·u with u = τ − ω × I_w·ω; I_w = R·I·Rᵀ turns with R.
        let u = tau - omega.cross(&(i_w * omega));
        let turn = w_x * ((i_w * omega).cross_matrix() - i_w * w_x);
        let dw_dth = inv_w * (u.cross_matrix() + dtau_dth + turn) - (inv_w * u).cross_matrix();
        let (qw, qv) = (b[3], Vector3::new(b[4], b[5], b[6]));
        let dq_dw = (Matrix3::identity() * qw - qv.cross_matrix()) * 0.5;
        let dv_dq = dv_dth * t;
        let dw_dq = dw_dth * t;
        for r in 0..3 {
            d_body[(r, 7 + r)] = 1.0;
            d_body[(3, 10 + r)] = -0.5 * qv[r];
            // q̇ = ½·(0, ω) ⊗ q is linear in the (unnormalised) quaternion.
            d_body[(3, Q + 1 + r)] = -0.5 * omega[r];
            d_body[(4 + r, Q)] = 0.5 * omega[r];
            for c in 0..3 {
                d_body[(4 + r, 10 + c)] = dq_dw[(r, c)];
                d_body[(4 + r, Q + 1 + c)] = 0.5 * w_x[(r, c)];
                d_body[(7 + r, c)] = dv_dp[(r, c)];
                d_body[(10 + r, c)] = dw_dp[(r, c)];
                d_body[(10 + r, 10 + c)] = dw_dw[(r, c)];
            }
            for c in 0..4 {
                d_body[(7 + r, Q + c)] = dv_dq[(r, c)];
                d_body[(10 + r, Q + c)] = dw_dq[(r, c)];
            }
        }
    }
}

/// ∂θ/∂q: the small rotation δθ (base frame, `R → (I + [δθ]×)·R`) that a change δq of the
/// unnormalised quaternion q = |q|·(w, v) makes, `δθ = (2/|q|)·[−v | w·I + [v]×]·δq` (from
/// `δq̂ = ½·(0, δθ) ⊗ q̂`; the component of δq along q turns nothing).
fn attitude_of_quaternion(b: &Body) -> SMatrix<f64, 3, 4> {
    let q = nalgebra::Vector4::new(b[3], b[4], b[5], b[6]);
    let norm = q.norm();
    let (w, v) = (q[0] / norm, Vector3::new(q[1], q[2], q[3]) / norm);
    let vw = Matrix3::identity() * w + v.cross_matrix();
    let mut t = SMatrix::<f64, 3, 4>::zeros();
    for r in 0..3 {
        t[(r, 0)] = -v[r];
        for c in 0..3 {
            t[(r, 1 + c)] = vw[(r, c)];
        }
    }
    t * (2.0 / norm)
}
