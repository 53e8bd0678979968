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

/// Columns: the states, then i_v[1] … i_v[6].
pub const KNOWNS: usize = N_STATES + LEGS;

/// An unknown's partial derivatives over the Knowns.
pub type Row = [f64; KNOWNS];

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

/// The row of unknown `vr`: a state derivative's row of the Jacobian with its leg's current
/// column, a state output's unit row, or the pose's, a leg's displacement, velocity or force
/// row; `None` for a variable that is neither.
pub fn unknown_row(vr: u32, p: &PlatformPartials, a_1: f64, a_2: f64) -> Option<Row> {
    let vr = vr as usize;
    let mut row = [0.0; KNOWNS];
    if (DER_BASE..DER_BASE + N_STATES).contains(&vr) {
        let i = vr - DER_BASE;
        for (c, r) in row.iter_mut().take(N_STATES).enumerate() {
            *r = p.j[(i, c)];
        }
        if i < BODY {
            row[N_STATES + i / N_HYDRAULIC] = p.di[i / N_HYDRAULIC][i % N_HYDRAULIC];
        }
        return Some(row);
    }
    if let Some(i) = known_column(vr as u32).filter(|&c| c < N_STATES) {
        row[i] = 1.0;
        return Some(row);
    }
    let pose = [V::X, V::Y, V::Z, V::ROLL, V::PITCH, V::YAW];
    if let Some(c) = pose.iter().position(|v| *v as usize == vr) {
        for j in 0..7 {
            row[BODY + j] = p.pose[(c, j)];
        }
        return Some(row);
    }
    let per_leg = [
        (Array::XP, &p.legs.x),
        (Array::VP, &p.legs.xdot),
        (Array::FLeg, &p.legs.force),
    ];
    for (array, rows) in per_leg {
        if let Some(k) = (0..LEGS).find(|&k| variables::vr(array, k) == vr) {
            for j in 0..13 {
                row[BODY + j] = rows[(k, j)];
            }
            if array == Array::FLeg {
                row[leg(k) + P_1] = a_1;
                row[leg(k) + P_2] = -a_2;
            }
            return Some(row);
        }
    }
    None
}
