//! The 1-dof hydraulic servo of the paper's section IV (`plant.md` "Equations of motion",
//! "Initialisation"; eqs. 17a–h with the corrections of `paper-notes.md`): one
//! [`Actuator`] driving the [`Beam`]. The actuator's six hydraulic states come first, then the
//! piston's velocity and displacement.

pub mod jacobian;

use crate::actuator::equilibrium::ActuatorEquilibrium;
use crate::actuator::friction::{end_stop_force, friction_force};
use crate::actuator::{self, Actuator, Hydraulics};
use crate::mechanism::beam::Beam;
use crate::params::{ParamError, PlantParams};

pub use crate::actuator::PortPressures;

/// Number of states (eq. 17).
pub const N_STATES: usize = 8;
/// The state vector in `plant.md` order.
pub type State = nalgebra::SVector<f64, N_STATES>;

/// Index of p_1, piston-side chamber pressure (Pa).
pub const P_1: usize = actuator::P_1;
/// Index of p_2, rod-side chamber pressure (Pa).
pub const P_2: usize = actuator::P_2;
/// Index of p_C11, supply hose mid pressure (Pa).
pub const P_C11: usize = actuator::P_C11;
/// Index of p_C12, return hose mid pressure (Pa).
pub const P_C12: usize = actuator::P_C12;
/// Index of Q_11, supply hose flow towards the valve (m³/s).
pub const Q_11: usize = actuator::Q_11;
/// Index of Q_12, return hose flow towards the tank (m³/s).
pub const Q_12: usize = actuator::Q_12;
/// Index of v_p, piston velocity (m/s).
pub const V_P: usize = 6;
/// Index of x_p, piston displacement (m).
pub const X_P: usize = 7;

/// The actuator's hydraulic states of a plant state.
#[inline]
pub fn hydraulics(x: &State) -> Hydraulics {
    x.fixed_rows::<{ actuator::N_HYDRAULIC }>(0).into_owned()
}

/// The plant outputs that are not states (`plant.md` "Interface").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Supply port pressure p_P, Pa.
    pub p_p: f64,
    /// Return port pressure p_T', Pa.
    pub p_r: f64,
    /// The outputs that depend on the state alone.
    pub state: StateOutputs,
}

/// The outputs that depend on the state alone (not on the current).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StateOutputs {
    /// Piston force `F_p = A_1·p_1 − A_2·p_2` (eq. 2b), N.
    pub f_p: f64,
    /// Beam angle φ, rad.
    pub phi: f64,
    /// Load height `y_tip = r_3·sin φ`, m.
    pub y_tip: f64,
    /// `p_1 < p_cavitation || p_2 < p_cavitation` (`plant.md` "Validity").
    pub cavitating: bool,
    /// Flow from the pump into the supply hose, `(p_s − p_C11)/R_11`, m³/s.
    pub q_s: f64,
    /// Flow from the return hose into the tank, `(p_C12 − p_T)/R_12`, m³/s.
    pub q_t: f64,
    /// Friction force F_fr(v_p) opposing the piston (eq. 16), N.
    pub f_fr: f64,
}

/// The static equilibrium of `plant.md` "Initialisation".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// The state, with v_p = 0 and x_p = x_0.
    pub state: State,
    /// Valve current that holds it, A.
    pub i_hold: f64,
    /// Port pressures at the state (warm start for [`Plant::derivatives`]).
    pub ports: PortPressures,
}

/// The hydraulic servo: parameters, the actuator and the precomputed mechanism.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// The parameters (not re-read after construction by `actuator`/`mech`).
    pub params: PlantParams,
    /// The cylinder's hydraulic actuator.
    pub actuator: Actuator,
    /// Mechanism geometry precomputed from `params`.
    pub mech: Beam,
}

impl Plant {
    /// Build the plant. Does not validate: call [`PlantParams::validate`] first (or use
    /// [`Plant::try_new`]); with invalid parameters the results may be non-finite.
    pub fn new(params: PlantParams) -> Self {
        Plant {
            params,
            actuator: Actuator::new(params.actuator),
            mech: Beam::new(&params.beam, params.actuator.stroke),
        }
    }

    /// [`Plant::new`] after [`PlantParams::validate`].
    pub fn try_new(params: PlantParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self::new(params))
    }

    /// Valve gain K_1 = Q_N/(i_N·√dp_N).
    pub fn k_1(&self) -> f64 {
        self.actuator.k_1
    }

    /// The eight equations of motion (`plant.md` "Equations of motion") at state `x` and valve
    /// current `i_v`. `ports` is read as the Newton warm start of the port pressures and
    /// overwritten with their solution at `x`.
    pub fn derivatives(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> State {
        let a = &self.params.actuator;
        let (x_p, v_p) = (x[X_P], x[V_P]);
        let h = hydraulics(x);
        let dh = self.actuator.rates(&h, x_p, v_p, i_v, ports);
        let mt = self.mech.mass_terms(x_p);
        let force = self.actuator.pressure_force(&h)
            - mt.v_coeff * v_p * v_p
            - mt.g
            - friction_force(a, v_p, self.mech.pin_damping(mt.dphi))
            + end_stop_force(a, x_p, v_p);
        State::from([dh[0], dh[1], dh[2], dh[3], dh[4], dh[5], force / mt.m, v_p])
    }

    /// The non-state outputs at `x` (`plant.md` "Interface"); `ports` as in
    /// [`Plant::derivatives`]. [`Plant::state_outputs`] with the port pressures.
    pub fn outputs(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> Outputs {
        let (p_p, p_r) = self.port_outputs(x, i_v, ports);
        Outputs {
            p_p,
            p_r,
            state: self.state_outputs(x),
        }
    }

    /// The port pressures p_P, p_T' at `x` and `i_v` (the outputs that depend on the current);
    /// `ports` as in [`Plant::derivatives`].
    pub fn port_outputs(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> (f64, f64) {
        self.actuator
            .solve_ports(&hydraulics(x), &self.actuator.conductances(i_v), ports);
        (ports.p_p(), ports.p_r())
    }

    /// The outputs that depend on the state alone.
    pub fn state_outputs(&self, x: &State) -> StateOutputs {
        let (phi, sin_phi, dphi) = self.mech.pose(x[X_P]);
        let h = hydraulics(x);
        StateOutputs {
            f_p: self.actuator.pressure_force(&h),
            phi,
            y_tip: self.params.beam.r_3 * sin_phi,
            cavitating: self.actuator.cavitating(&h),
            q_s: self.actuator.supply_flow(&h),
            q_t: self.actuator.tank_flow(&h),
            f_fr: friction_force(&self.params.actuator, x[V_P], self.mech.pin_damping(dphi)),
        }
    }

    /// Static equilibrium at `x_0` with v_p = 0 (`plant.md` "Initialisation"): the actuator at
    /// rest making the gravity term G(x_0) ([`Actuator::equilibrium`]).
    ///
    /// Errors: x_0 outside `[0, stroke]`, a load that ±i_N cannot hold, or no root (e.g. a
    /// leak-free valve, K_0 = C_pin = 0, whose force jumps at i = 0).
    pub fn equilibrium(&self, x_0: f64) -> Result<Equilibrium, String> {
        self.params.validate_x0(x_0).map_err(|e| e.to_string())?;
        let g = self.mech.mass_terms(x_0).g;
        let ActuatorEquilibrium { h, i_hold, ports } = self
            .actuator
            .equilibrium(g)
            .map_err(|e| format!("no equilibrium at x_0 = {x_0} m: the load G = {g} N: {e}"))?;
        let state = State::from([h[0], h[1], h[2], h[3], h[4], h[5], 0.0, x_0]);
        Ok(Equilibrium {
            state,
            i_hold,
            ports,
        })
    }
}
