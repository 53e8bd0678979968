//! The electrohydraulic actuator (`plant.md` "Topology", "Servovalve", "Equations of motion"):
//! a four-orifice servovalve bridge with leakage between R–I–C supply and return hoses and
//! the two chambers of a single-rod cylinder with entrained air, cross-piston leakage,
//! friction and end stops. The 1-dof servo has one; the Stewart platform has six, one per leg.
//!
//! The actuator owns its six hydraulic states and makes the piston force; the mechanism it
//! drives owns the piston's motion and gives it the piston displacement x and velocity v.

pub mod chamber;
pub mod equilibrium;
pub mod friction;
pub mod jacobian;
pub mod params;
pub mod validity;
pub mod valve;

use chamber::{AirLaw, Volumes};
use friction::{end_stop_force, friction_force};
use params::ActuatorParams;
use valve::{return_port_solve, supply_port_solve, Conductances, PortModel};

/// Number of hydraulic states of one actuator.
pub const N_HYDRAULIC: usize = 6;
/// The hydraulic states `[p_1, p_2, p_C11, p_C12, Q_11, Q_12]` (Pa, m³/s), `plant.md` order.
pub type Hydraulics = nalgebra::SVector<f64, N_HYDRAULIC>;

/// Index of p_1, piston-side chamber pressure (Pa).
pub const P_1: usize = 0;
/// Index of p_2, rod-side chamber pressure (Pa).
pub const P_2: usize = 1;
/// Index of p_C11, supply hose mid pressure (Pa).
pub const P_C11: usize = 2;
/// Index of p_C12, return hose mid pressure (Pa).
pub const P_C12: usize = 3;
/// Index of Q_11, supply hose flow towards the valve (m³/s).
pub const Q_11: usize = 4;
/// Index of Q_12, return hose flow towards the tank (m³/s).
pub const Q_12: usize = 5;

/// Relative tolerance of the port pressures inside the equations of motion: 1e-12 puts
/// their error (≈ 1e-5 Pa) some 10⁴ below the integrator's absolute tolerance on the chamber
/// pressures at its tightest setting; the valve's own functions solve to round-off.
pub const PORT_RTOL: f64 = 1e-12;

/// The valve's algebraic port pressures p_P and p_T' (Pa), each with its quadratic model
/// ([`PortModel`]): the warm start of the next evaluation, which mostly leaves one iteration
/// to do. Pass the same value back in.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortPressures {
    /// Supply port pressure p_P and its model in (Q_11, p_1, p_2).
    pub supply: PortModel,
    /// Return port pressure p_T' (output `p_R`) and its model in (Q_12, p_1, p_2).
    pub ret: PortModel,
}

impl PortPressures {
    /// Number of words of [`PortPressures::to_words`].
    pub const WORDS: usize = 2 * PortModel::WORDS;

    /// Port pressures without a model (the next solve starts from `p_p`, `p_r`).
    pub fn new(p_p: f64, p_r: f64) -> Self {
        PortPressures {
            supply: PortModel::at_rest(p_p),
            ret: PortModel::at_rest(p_r),
        }
    }

    /// Supply port pressure p_P, Pa.
    pub fn p_p(&self) -> f64 {
        self.supply.p
    }

    /// Return port pressure p_T', Pa.
    pub fn p_r(&self) -> f64 {
        self.ret.p
    }

    /// Everything, for an FMU state: a restored warm start continues bit for bit.
    pub fn to_words(&self) -> [f64; Self::WORDS] {
        let mut w = [0.0; Self::WORDS];
        w[..PortModel::WORDS].copy_from_slice(&self.supply.to_words());
        w[PortModel::WORDS..].copy_from_slice(&self.ret.to_words());
        w
    }

    /// The inverse of [`PortPressures::to_words`].
    pub fn from_words(w: [f64; Self::WORDS]) -> Self {
        let mut supply = [0.0; PortModel::WORDS];
        let mut ret = [0.0; PortModel::WORDS];
        supply.copy_from_slice(&w[..PortModel::WORDS]);
        ret.copy_from_slice(&w[PortModel::WORDS..]);
        PortPressures {
            supply: PortModel::from_words(supply),
            ret: PortModel::from_words(ret),
        }
    }
}

/// One actuator: its parameters and what is precomputed from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// The parameters (not re-read after construction by `k_1`/`air`).
    pub params: ActuatorParams,
    /// Valve gain K_1 = Q_N/(i_N·√dp_N).
    pub k_1: f64,
    /// The leakage conductance in use: `K_0`, or 0 below [`LEAK_FLOOR`]·K_1·i_N.
    pub k_0: f64,
    /// The chambers' effective bulk modulus (`beta`, `air_fraction`).
    pub air: AirLaw,
}

/// Leakage conductances below this fraction of the rated conductance K_1·i_N count as none
/// (a leak-free valve). A closed valve's port pressures move like 1/K_0² in the Jacobian, so
/// a K_0 near the bottom of the floating-point range (1e-200 m³/(s·√Pa), say) overflows it and
/// drives the integrator into tiny steps and a discard after seconds, where the physics is
/// already that of K_0 = 0, which the model handles: a leak of 1e-60 of the rated flow is none.
pub const LEAK_FLOOR: f64 = 1e-60;

impl Actuator {
    /// The actuator. Does not validate: call [`ActuatorParams::validate`] first; with invalid
    /// parameters the results may be non-finite.
    pub fn new(params: ActuatorParams) -> Self {
        let k_1 = params.k_1();
        let k_0 = if params.K_0 < LEAK_FLOOR * k_1 * params.i_N.abs() {
            0.0
        } else {
            params.K_0
        };
        Actuator {
            params,
            k_1,
            k_0,
            air: AirLaw::new(params.beta, params.air_fraction),
        }
    }

    /// Valve conductances at current `i_v` (clamped to ±i_N).
    #[inline]
    pub fn conductances(&self, i_v: f64) -> Conductances {
        Conductances::new(self.k_1, self.k_0, self.params.i_N, i_v)
    }

    /// Solves both port pressures at the hydraulic state `h` (warm start and result in
    /// `ports`); returns the four orifice flows `[q_PA, q_PB, q_AT, q_BT]` at the solution.
    #[inline]
    pub fn solve_ports(
        &self,
        h: &Hydraulics,
        k: &Conductances,
        ports: &mut PortPressures,
    ) -> [f64; 4] {
        let r = self.params.dp_reg;
        let (q_11, q_12, p_1, p_2) = (h[Q_11], h[Q_12], h[P_1], h[P_2]);
        let guess_p = ports.supply.predict(q_11, p_1, p_2);
        let guess_r = ports.ret.predict(q_12, p_1, p_2);
        let (supply, [q_pa, q_pb]) =
            supply_port_solve(q_11, p_1, p_2, k.k_pa, k.k_pb, r, guess_p, PORT_RTOL);
        let (ret, [q_at, q_bt]) =
            return_port_solve(q_12, p_1, p_2, k.k_at, k.k_bt, r, guess_r, PORT_RTOL);
        *ports = PortPressures { supply, ret };
        [q_pa, q_pb, q_at, q_bt]
    }

    /// The chambers' oil volumes at piston displacement `x` ([`Volumes::at`]).
    #[inline]
    pub fn volumes(&self, x: f64) -> Volumes {
        let p = &self.params;
        Volumes::at(p.A_1, p.A_2, p.V_01, p.V_02, p.stroke, x)
    }

    /// Chamber capacitances `C_1 = max(V_01 + A_1·x, V_01/10)/beta_eff(p_1)`,
    /// `C_2 = max(V_02 + A_2·(stroke − x), V_02/10)/beta_eff(p_2)` (m³/Pa).
    #[inline]
    pub fn chamber_capacitances(&self, x: f64, p_1: f64, p_2: f64) -> (f64, f64) {
        let v = self.volumes(x);
        (
            v.v_1 / self.air.beta_eff(p_1),
            v.v_2 / self.air.beta_eff(p_2),
        )
    }

    /// The six hydraulic equations of motion (`plant.md` "Equations of motion": chambers and
    /// hoses) at hydraulic state `h`, piston displacement `x` and velocity `v` (m, m/s) and
    /// valve current `i_v`. `ports` is read as the warm start of the port pressures and
    /// overwritten with their solution at `h`.
    #[inline]
    pub fn rates(
        &self,
        h: &Hydraulics,
        x: f64,
        v: f64,
        i_v: f64,
        ports: &mut PortPressures,
    ) -> Hydraulics {
        let p = &self.params;
        let k = self.conductances(i_v);
        let [q_pa, q_pb, q_at, q_bt] = self.solve_ports(h, &k, ports);
        let (p_1, p_2) = (h[P_1], h[P_2]);
        let (p_pp, p_tt) = (ports.p_p(), ports.p_r());
        let leak = p.C_pin * (p_1 - p_2);
        let (c_1, c_2) = self.chamber_capacitances(x, p_1, p_2);
        Hydraulics::from([
            (q_pa - q_at - leak - p.A_1 * v) / c_1,
            (q_pb - q_bt + leak + p.A_2 * v) / c_2,
            ((p.p_s - h[P_C11]) / p.R_11 - h[Q_11]) / p.C_11,
            (h[Q_12] - (h[P_C12] - p.p_T) / p.R_12) / p.C_12,
            (h[P_C11] - p_pp) / p.I_11,
            (p_tt - h[P_C12]) / p.I_12,
        ])
    }

    /// The pressure force on the piston, `F_p = A_1·p_1 − A_2·p_2` (eq. 2b), N.
    #[inline]
    pub fn pressure_force(&self, h: &Hydraulics) -> f64 {
        self.params.A_1 * h[P_1] - self.params.A_2 * h[P_2]
    }

    /// The force the actuator makes on its mechanism, N: `F_p − F_fr(v) + F_stop(x, v)`, with
    /// the mechanism's joint friction `damping` (N·s/m) in F_fr.
    #[inline]
    pub fn force(&self, h: &Hydraulics, x: f64, v: f64, damping: f64) -> f64 {
        self.pressure_force(h) - friction_force(&self.params, v, damping)
            + end_stop_force(&self.params, x, v)
    }

    /// Flow from the pump into the supply hose, `(p_s − p_C11)/R_11`, m³/s.
    #[inline]
    pub fn supply_flow(&self, h: &Hydraulics) -> f64 {
        (self.params.p_s - h[P_C11]) / self.params.R_11
    }

    /// Flow from the return hose into the tank, `(p_C12 − p_T)/R_12`, m³/s.
    #[inline]
    pub fn tank_flow(&self, h: &Hydraulics) -> f64 {
        (h[P_C12] - self.params.p_T) / self.params.R_12
    }

    /// Full scale of each hydraulic state, for an integrator's absolute tolerances: p_s for
    /// the pressures, ten times the rated flow Q_N for the hose flows.
    ///
    /// Why 10·Q_N: the hose flows end at the valve, whose port pressures tie them to the
    /// chamber pressures through fast poles (10⁴–10⁵ 1/s near null). After each change of the
    /// current their local error estimates are large while little of it reaches the
    /// communication points. Measured on the 1-dof servo at the default tolerance over its test
    /// profile against a 1e-10 run: with Q_N the flows' largest error is 1.95e-9 m³/s, with
    /// 10·Q_N 2.14e-9 m³/s, p_1 and p_2 move by under 9 Pa (limit 1000 Pa), and the step
    /// attempts drop by a quarter.
    pub fn full_scales(&self) -> Hydraulics {
        let (p_s, q) = (self.params.p_s.abs(), 10.0 * self.params.Q_N.abs());
        Hydraulics::from([p_s, p_s, p_s, p_s, q, q])
    }

    /// The chamber pressure below which the entrained air lowers the bulk modulus by more
    /// than 1 % (`beta_eff/beta ≈ 1/(1 + α·p_atm·beta/p²)`): `10·√(α·p_atm·beta)`, 11.9 bar
    /// at the defaults, 0 without air. Below it an integrator should hold the chamber
    /// pressures relative to their own size: there the air's modulus makes the chambers'
    /// dynamics depend on p in proportion (≈ p²/(α·p_atm) near vacuum).
    pub fn air_knee(&self) -> f64 {
        10.0 * (self.params.air_fraction * chamber::P_ATM * self.params.beta).sqrt()
    }

    /// Either chamber below `p_cavitation` (`plant.md` "Validity").
    #[inline]
    pub fn cavitating(&self, h: &Hydraulics) -> bool {
        h[P_1] < self.params.p_cavitation || h[P_2] < self.params.p_cavitation
    }
}
