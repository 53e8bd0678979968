//! The platform's partial derivatives as `fmi2GetDirectionalDerivative` indexes them: the
//! Knowns are the 49 continuous states (in the physics' order) and the six currents, the
//! unknowns the state derivatives and the Real outputs, each unknown a row over the Knowns
//! from [`PlatformPartials`] (analytic: `servo_physics::platform::jacobian`).

use crate::variables::{self, Array, DER_BASE, V};
use servo_physics::actuator::{N_HYDRAULIC, P_1, P_2};
use servo_physics::mechanism::stewart::LEGS;
use servo_physics::platform::jacobian::PlatformPartials;
use servo_physics::platform::{leg, PlatformPlant, State, BODY, N_STATES, QUAT};
use std::sync::OnceLock;

/// The value references of the continuous states, in the physics' order.
pub fn state_references() -> &'static [usize; N_STATES] {
    static STATES: OnceLock<[usize; N_STATES]> = OnceLock::new();
    STATES.get_or_init(|| {
        let mut states = [0; N_STATES];
        for (s, vr) in states.iter_mut().zip(crate::info().state_references()) {
            *s = vr;
        }
        states
    })
}

/// Column of Known `vr` (a table by value reference: the directional derivatives look every
/// Known up for every unknown).
pub fn known_column(vr: u32) -> Option<usize> {
    static COLUMNS: OnceLock<Vec<Option<usize>>> = OnceLock::new();
    let columns = COLUMNS.get_or_init(|| {
        let mut columns = vec![None; crate::variables::N_VARIABLES];
        for (c, &s) in state_references().iter().enumerate() {
            columns[s] = Some(c);
        }
        for k in 0..LEGS {
            columns[variables::vr(Array::IV, k)] = Some(N_STATES + k);
        }
        columns
    });
    columns.get(vr as usize).copied().flatten()
}

/// [`PlatformPlant::partials`] at `x`, with the Model Exchange rate's norm-restoring term
/// ([`PlatformPlant::quaternion_restoring_jacobian`]) in the quaternion's block: the partial
/// derivatives of what `fmi2GetDerivatives` returns.
pub fn with_restoring_term(mut p: PlatformPartials, x: &State) -> PlatformPartials {
    let restore = PlatformPlant::quaternion_restoring_jacobian(x);
    let mut block = p.j.fixed_view_mut::<4, 4>(QUAT, QUAT);
    block += restore;
    p
}

/// An unknown of the directional derivatives, as its partial derivatives are found in
/// [`PlatformPartials`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// der(x_i): row i of the Jacobian, with its leg's current column.
    Rate(usize),
    /// A state as an output (x_i itself).
    State(usize),
    /// The pose output c (x, y, z, roll, pitch, yaw).
    Pose(usize),
    /// x_p[k], v_p[k] or F_leg[k].
    Leg(Array, usize),
}

/// The unknown of value reference `vr` (a table by value reference), `None` for a variable
/// that is neither a state derivative nor a Real output.
pub fn unknown(vr: u32) -> Option<Unknown> {
    static UNKNOWNS: OnceLock<Vec<Option<Unknown>>> = OnceLock::new();
    let table = UNKNOWNS.get_or_init(|| {
        let mut table = vec![None; crate::variables::N_VARIABLES];
        for (i, slot) in table.iter_mut().skip(DER_BASE).take(N_STATES).enumerate() {
            *slot = Some(Unknown::Rate(i));
        }
        for (i, &s) in state_references().iter().enumerate() {
            table[s] = Some(Unknown::State(i));
        }
        let pose = [V::X, V::Y, V::Z, V::ROLL, V::PITCH, V::YAW];
        for (c, v) in pose.into_iter().enumerate() {
            table[v as usize] = Some(Unknown::Pose(c));
        }
        for array in [Array::XP, Array::VP, Array::FLeg] {
            for k in 0..LEGS {
                table[variables::vr(array, k)] = Some(Unknown::Leg(array, k));
            }
        }
        table
    });
    table.get(vr as usize).copied().flatten()
}

/// `∂u/∂(Known c)` from the partial derivatives `p`; `a_1`, `a_2` the piston areas (a leg
/// force's chamber columns).
pub fn entry(u: &Unknown, c: usize, p: &PlatformPartials, a_1: f64, a_2: f64) -> f64 {
    match *u {
        Unknown::Rate(i) if c < N_STATES => p.j[(i, c)],
        Unknown::Rate(i) if i < BODY && c - N_STATES == i / N_HYDRAULIC => {
            p.di[i / N_HYDRAULIC][i % N_HYDRAULIC]
        }
        Unknown::Rate(_) => 0.0,
        Unknown::State(i) => f64::from(u8::from(c == i)),
        Unknown::Pose(row) if (BODY..BODY + 7).contains(&c) => p.pose[(row, c - BODY)],
        Unknown::Pose(_) => 0.0,
        Unknown::Leg(array, k) => {
            let rows = match array {
                Array::XP => &p.legs.x,
                Array::VP => &p.legs.xdot,
                _ => &p.legs.force,
            };
            match c {
                c if (BODY..BODY + 13).contains(&c) => rows[(k, c - BODY)],
                c if array == Array::FLeg && c == leg(k) + P_1 => a_1,
                c if array == Array::FLeg && c == leg(k) + P_2 => -a_2,
                _ => 0.0,
            }
        }
    }
}
