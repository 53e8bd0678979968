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

use crate::CBRT_EPS;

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

/// One quantity's derivatives with respect to the eight states (`plant.md` order) and, last,
/// the current i_v.
pub type Row = [f64; N_STATES + 1];

/// The derivatives of the plant's non-state outputs ([`Plant::outputs`]) and the current's
/// column of the equations of motion: with [`Plant::jacobian`], every partial derivative of
/// the FMU's unknowns with respect to its Knowns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensitivities {
    /// ∂f/∂i_v: the valve's gain through both port solves (zero where the valve saturates).
    pub di: State,
    pub p_p: Row,
    pub p_r: Row,
    pub f_p: Row,
    pub q_s: Row,
    pub q_t: Row,
    pub f_fr: Row,
    pub phi: Row,
    pub y_tip: Row,
}

impl Plant {
    /// [`Sensitivities`] at `x` and `i_v`; `ports` as in [`Plant::derivatives`]. Analytic but
    /// for the friction's slope along x_p (the pin damping b_pin·φ′² moves with φ″), taken by
    /// one central difference of [`Beam::pose`](crate::mechanism::beam::Beam::pose) alone.
    pub fn sensitivities(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> Sensitivities {
        use crate::actuator::{P_C11, P_C12, Q_11, Q_12};
        let a = &self.params.actuator;
        let (v_p, x_p) = (x[V_P], x[X_P]);
        let s = self
            .actuator
            .port_sensitivities(&hydraulics(x), x_p, i_v, ports);
        let mut di = State::zeros();
        di.fixed_rows_mut::<N_HYDRAULIC>(0).copy_from(&s.di);
        let row = |entries: &[(usize, f64)]| {
            let mut r = [0.0; N_STATES + 1];
            for &(i, v) in entries {
                r[i] = v;
            }
            r
        };
        let current = N_STATES;
        let (phi, _, dphi) = self.mech.pose(x_p);
        let damping = |x_p: f64| self.mech.pin_damping(self.mech.pose(x_p).2);
        let h = CBRT_EPS * x_p.abs().max(0.1 * a.stroke);
        let fr = |x_p: f64| friction_force(a, v_p, damping(x_p));
        let fr_dx = (fr(x_p + h) - fr(x_p - h)) / ((x_p + h) - (x_p - h));
        Sensitivities {
            di,
            p_p: row(&[
                (P_1, s.p_p[0]),
                (P_2, s.p_p[1]),
                (Q_11, s.p_p[2]),
                (current, s.p_p[3]),
            ]),
            p_r: row(&[
                (P_1, s.p_r[0]),
                (P_2, s.p_r[1]),
                (Q_12, s.p_r[2]),
                (current, s.p_r[3]),
            ]),
            f_p: row(&[(P_1, a.A_1), (P_2, -a.A_2)]),
            q_s: row(&[(P_C11, -1.0 / a.R_11)]),
            q_t: row(&[(P_C12, 1.0 / a.R_12)]),
            f_fr: row(&[(V_P, friction_slope(a, v_p, damping(x_p))), (X_P, fr_dx)]),
            phi: row(&[(X_P, dphi)]),
            y_tip: row(&[(X_P, self.params.beam.r_3 * phi.cos() * dphi)]),
        }
    }
}
