//! The Jacobian ∂f/∂x of the 1-dof servo's equations of motion ([`Plant::derivatives`],
//! `plant.md` "Equations of motion"), for the implicit integrator inside fmi2DoStep.
//!
//! The hydraulic rows are the actuator's ([`Actuator::jacobian`](crate::actuator::Actuator::jacobian)).
//! The piston row is analytic except the mechanism's part of `∂v̇_p/∂x_p` (M, V/v_p², G and φ′
//! depend on x_p through φ‴ and θ‴), taken by one central difference of
//! [`Beam::mass_terms`](crate::mechanism::beam::Beam::mass_terms) alone: no port solve, so the
//! solver's round-off does not enter it.

use super::{hydraulics, Plant, PortPressures, State, N_STATES, P_1, P_2, V_P, X_P};
use crate::actuator::friction::{end_stop_force, end_stop_slopes, friction_force, friction_slope};
use crate::actuator::N_HYDRAULIC;
use nalgebra::SMatrix;

/// ∂f/∂x, rows and columns in `plant.md` state order.
pub type Jacobian = SMatrix<f64, N_STATES, N_STATES>;

/// ∛ε: relative increment of the one central difference (x_p column of the v_p row).
const CBRT_EPS: f64 = 6.055_454_452_393_343e-6;

impl Plant {
    /// Writes ∂f/∂x at state `x` and current `i_v` into `j`. `ports` as in
    /// [`Plant::derivatives`] (warm start in, solution at `x` out).
    pub fn jacobian(&self, x: &State, i_v: f64, ports: &mut PortPressures, j: &mut Jacobian) {
        let p = &self.params.actuator;
        let (p_1, p_2, v_p, x_p) = (x[P_1], x[P_2], x[V_P], x[X_P]);
        let a = self.actuator.jacobian(&hydraulics(x), x_p, v_p, i_v, ports);
        let mt = self.mech.mass_terms(x_p);
        *j = Jacobian::zeros();
        j.fixed_view_mut::<N_HYDRAULIC, N_HYDRAULIC>(0, 0)
            .copy_from(&a.dh);
        j.fixed_view_mut::<N_HYDRAULIC, 1>(0, V_P).copy_from(&a.dv);
        j.fixed_view_mut::<N_HYDRAULIC, 1>(0, X_P).copy_from(&a.dx);

        // Piston: v̇_p = F/M with F = A_1·p_1 − A_2·p_2 − V·v_p² − G − F_fr + F_stop.
        let damping = |dphi: f64| self.mech.pin_damping(dphi);
        let (stop_dx, stop_dv) = end_stop_slopes(p, x_p, v_p);
        j[(V_P, P_1)] = p.A_1 / mt.m;
        j[(V_P, P_2)] = -p.A_2 / mt.m;
        j[(V_P, V_P)] =
            (-2.0 * mt.v_coeff * v_p - friction_slope(p, v_p, damping(mt.dphi)) + stop_dv) / mt.m;
        // The x_p slope of the mechanism terms (with F_stop held) by one difference; the stop
        // force's own kinked slope exactly.
        let f_held = p.A_1 * p_1 - p.A_2 * p_2 + end_stop_force(p, x_p, v_p);
        let accel = |x_p: f64| {
            let mt = self.mech.mass_terms(x_p);
            (f_held - mt.v_coeff * v_p * v_p - mt.g - friction_force(p, v_p, damping(mt.dphi)))
                / mt.m
        };
        let dx = CBRT_EPS * x_p.abs().max(0.1 * p.stroke);
        let (x_plus, x_minus) = (x_p + dx, x_p - dx);
        let mech_dx = (accel(x_plus) - accel(x_minus)) / (x_plus - x_minus);
        j[(V_P, X_P)] = mech_dx + stop_dx / mt.m;
        j[(X_P, V_P)] = 1.0;
    }
}
