//! The joint-space control law (`controller.md`, "Control law"; paper section III,
//! eqs. (9)–(15), and section IV.D, eqs. (20)–(21)).
//!
//! Force demand (eq. 15/21), from the controller's own model of the plant:
//! `F = M(x_p)·(a_ref + K_v·ė + K_p·e) + V(x_p, v_p) + G(x_p) + F_fr(v_p)`.
//!
//! Four-quadrant inversion of the valve's steady-state flow model (eqs. 11–14, 20). For
//! `v_f ≥ 0` (extending, P→A and B→T open, conductance K_1·i) the orifice law gives
//! `p_1 = p_s − A_1²v_f²/(K_1 i)²`, `p_2 = p_T + A_2²v_f²/(K_1 i)²` (eq. 11), so
//! `A_1 p_1 − A_2 p_2 = p_s A_1 − p_T A_2 − S_3·v_f²/(K_1 i)²` with `S_3 = A_1³ + A_2³` (eq. 12);
//! for `v_f < 0` (P→B, A→T) likewise `A_1 p_1 − A_2 p_2 = p_T A_1 − p_s A_2 + S_3·v_f²/(K_1 i)²`.
//! Solving for i with `D` the force margin of the quadrant:
//!
//! ```text
//! v_f ≥ 0:  D = p_s·A_1 − p_T·A_2 − F          v_f < 0:  D = F + p_s·A_2 − p_T·A_1
//! i_v = [ v_f·√(S_3/D) − sign(v_f)·K_0·λ ] / K_1          (sign(0) = +1, λ = leakage_compensation)
//! ```

use super::reference::Trajectory;
use crate::friction::friction_force;
use crate::mechanism::Mechanism;
use crate::PlantParams;

/// `D_min = D_MIN_FRACTION·p_s·A_1`: the smallest force margin the inversion uses.
pub const D_MIN_FRACTION: f64 = 1e-3;

/// Which velocity the valve inversion asks the valve to deliver (`flow_velocity`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlowVelocity {
    /// `v_f = v_p`: eq. (14)/(20) literally (no current at standstill).
    Measured,
    /// `v_f = v_ref + K_v·e + K_p·z`, `z = ∫e dt`: yields the error dynamics of eq. (9).
    Corrected,
}

/// The feedback gains of eq. (10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// Position gain K_p, 1/s².
    pub k_p: f64,
    /// Velocity gain K_v, 1/s.
    pub k_v: f64,
}

impl Gains {
    /// Eq. (10): `K_p = ω²`, `K_v = 2ζω` from the closed-loop natural frequency ω (rad/s) and
    /// damping ratio ζ.
    pub fn new(omega: f64, zeta: f64) -> Self {
        Gains {
            k_p: omega * omega,
            k_v: 2.0 * zeta * omega,
        }
    }
}

/// The result of the valve inversion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inversion {
    /// The valve current, A (not clamped).
    pub i_v: f64,
    /// `D ≤ D_min`: the force is beyond what the actuator can make; D_min was used.
    pub force_saturated: bool,
}

/// Inverts the valve's steady-state model (eqs. 11–14, 20, four quadrants): the current at
/// which the valve makes the piston force `force` (N) while delivering the flow velocity `v_f`
/// (m/s). `k_1` is the valve gain K_1; `leakage_compensation` is λ = 1 (the paper's −K_0/K_1
/// offset) or λ = 0.
pub fn valve_current(
    p: &PlantParams,
    k_1: f64,
    force: f64,
    v_f: f64,
    leakage_compensation: bool,
) -> Inversion {
    let s_3 = p.A_1 * p.A_1 * p.A_1 + p.A_2 * p.A_2 * p.A_2;
    let (d, sign) = if v_f >= 0.0 {
        (p.p_s * p.A_1 - p.p_T * p.A_2 - force, 1.0)
    } else {
        (force + p.p_s * p.A_2 - p.p_T * p.A_1, -1.0)
    };
    let d_min = D_MIN_FRACTION * p.p_s * p.A_1;
    let force_saturated = d.is_nan() || d <= d_min;
    let d = if force_saturated { d_min } else { d };
    let lambda = if leakage_compensation { 1.0 } else { 0.0 };
    Inversion {
        i_v: (v_f * (s_3 / d).sqrt() - sign * p.K_0 * lambda) / k_1,
        force_saturated,
    }
}

/// One step of the integral state of the corrected flow velocity, `z ← z + e·h` (forward
/// Euler on the communication grid, controller.md "Flow velocity").
pub fn advance_integral(z: f64, e: f64, h: f64) -> f64 {
    z + e * h
}

/// What the law computes at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput {
    /// Valve current, clamped to ±i_max, A.
    pub i_v: f64,
    /// The force demand F of eq. (15)/(21), N (output `F_cmd`).
    pub force: f64,
    /// Position error `e = x_ref − x_p`, m.
    pub e: f64,
    /// Velocity error `ė = v_ref − v_p`, m/s.
    pub e_dot: f64,
    /// The flow velocity the inversion used, m/s.
    pub v_f: f64,
    /// The force demand was beyond the actuator (D ≤ D_min).
    pub force_saturated: bool,
    /// The current was clamped to ±i_max.
    pub current_saturated: bool,
}

impl LawOutput {
    /// The `saturated` output: force or current saturation.
    pub fn saturated(&self) -> bool {
        self.force_saturated || self.current_saturated
    }
}

/// The model-based joint-space law, built from the controller's own copy of the plant
/// parameters (which may differ from the plant's true values).
#[derive(Clone, Debug)]
pub struct JointSpaceLaw {
    /// The controller's model of the plant. The mechanism and K_1 are cached from it: after
    /// changing it, rebuild with [`JointSpaceLaw::new`] or [`JointSpaceLaw::set_model`].
    pub model: PlantParams,
    mech: Mechanism,
    k_1: f64,
}

impl JointSpaceLaw {
    /// The law for the plant model `model`.
    pub fn new(model: PlantParams) -> Self {
        JointSpaceLaw {
            mech: Mechanism::new(&model),
            k_1: model.k_1(),
            model,
        }
    }

    /// Replaces the model and rebuilds the cached mechanism and K_1.
    pub fn set_model(&mut self, model: PlantParams) {
        *self = JointSpaceLaw::new(model);
    }

    /// The controller's mechanism model (for the inverse kinematics of the reference).
    pub fn mechanism(&self) -> &Mechanism {
        &self.mech
    }

    /// The valve gain K_1 of the model.
    pub fn k_1(&self) -> f64 {
        self.k_1
    }

    /// Evaluates the law at one instant: force demand (eq. 15/21), flow velocity, valve
    /// inversion (eq. 14/20, four quadrants), clamp to ±i_max.
    ///
    /// The model's M, V, G, φ' are evaluated at x_p clamped to [0, stroke] (the mechanism is
    /// defined only there; beyond it the end stops act). No allocation. For finite inputs and
    /// a sane model the result is finite; should it not be, the current is 0 and `saturated`.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &self,
        gains: Gains,
        flow: FlowVelocity,
        leakage_compensation: bool,
        i_max: f64,
        x_p: f64,
        v_p: f64,
        reference: Trajectory,
        z: f64,
    ) -> LawOutput {
        let p = &self.model;
        let e = reference.x - x_p;
        let e_dot = reference.v - v_p;
        let x_model = x_p.max(0.0).min(p.stroke);
        let dynamics = self.mech.dynamics(x_model);
        let force = dynamics.m * (reference.a + gains.k_v * e_dot + gains.k_p * e)
            + dynamics.v_coeff * v_p * v_p
            + dynamics.g
            + friction_force(p, v_p, dynamics.kin.dphi);
        let v_f = match flow {
            FlowVelocity::Measured => v_p,
            FlowVelocity::Corrected => reference.v + gains.k_v * e + gains.k_p * z,
        };
        let inversion = valve_current(p, self.k_1, force, v_f, leakage_compensation);
        let i_max = i_max.abs();
        let (i_v, current_saturated) = if !inversion.i_v.is_finite() {
            (0.0, true)
        } else if inversion.i_v.abs() > i_max {
            (i_max.copysign(inversion.i_v), true)
        } else {
            (inversion.i_v, false)
        };
        LawOutput {
            i_v,
            force,
            e,
            e_dot,
            v_f,
            force_saturated: inversion.force_saturated,
            current_saturated,
        }
    }
}
