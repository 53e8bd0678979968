//! The plant's equations of motion, outputs and initial equilibrium (`plant.md` "Equations of
//! motion", "Initialisation"; paper eqs. 17a–h with the corrections of `paper-notes.md`).

use nalgebra::{Matrix4, Vector4};

use crate::chamber::{AirLaw, Volumes};
use crate::friction::{end_stop_force, friction_force};
use crate::mechanism::Mechanism;
use crate::params::{ParamError, PlantParams};
use crate::valve::{return_port_solve, s_ds, supply_port_solve, Conductances, PortModel};

/// Number of states (eq. 17).
pub const N_STATES: usize = 8;
/// The state vector in `plant.md` order.
pub type State = nalgebra::SVector<f64, N_STATES>;

/// Relative tolerance of the port pressures inside the equations of motion: 1e-12 puts
/// their error (≈ 1e-5 Pa) some 10⁴ below the integrator's absolute tolerance on the chamber
/// pressures at its tightest setting; the valve's own functions solve to round-off.
pub const PORT_RTOL: f64 = 1e-12;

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
/// Index of v_p, piston velocity (m/s).
pub const V_P: usize = 6;
/// Index of x_p, piston displacement (m).
pub const X_P: usize = 7;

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
        PortPressures { supply: PortModel::at_rest(p_p), ret: PortModel::at_rest(p_r) }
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
        PortPressures { supply: PortModel::from_words(supply), ret: PortModel::from_words(ret) }
    }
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

/// The hydraulic servo: parameters and the precomputed mechanism.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// The parameters (not re-read after construction by `mech`/`k_1`).
    pub params: PlantParams,
    /// Mechanism geometry precomputed from `params`.
    pub mech: Mechanism,
    /// Valve gain K_1 = Q_N/(i_N·√dp_N).
    pub k_1: f64,
    /// The chambers' effective bulk modulus (`beta`, `air_fraction`).
    pub air: AirLaw,
}

/// Hydraulic node pressures of the locked-piston network: p_P, p_1, p_2, p_T' (Pa).
pub type Nodes = [f64; 4];

impl Plant {
    /// Build the plant. Does not validate: call [`PlantParams::validate`] first (or use
    /// [`Plant::try_new`]); with invalid parameters the results may be non-finite.
    pub fn new(params: PlantParams) -> Self {
        Plant { params, mech: Mechanism::new(&params), k_1: params.k_1(), air: AirLaw::new(params.beta, params.air_fraction) }
    }

    /// [`Plant::new`] after [`PlantParams::validate`].
    pub fn try_new(params: PlantParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self::new(params))
    }

    /// Valve conductances at current `i_v` (clamped to ±i_N).
    #[inline]
    pub fn conductances(&self, i_v: f64) -> Conductances {
        Conductances::new(self.k_1, self.params.K_0, self.params.i_N, i_v)
    }

    /// Solve both port pressures at state `x` (warm start and result in `ports`).
    #[inline]
    /// Returns the four orifice flows `[q_PA, q_PB, q_AT, q_BT]` at the solution.
    pub(crate) fn solve_ports(&self, x: &State, k: &Conductances, ports: &mut PortPressures) -> [f64; 4] {
        let r = self.params.dp_reg;
        let (q_11, q_12, p_1, p_2) = (x[Q_11], x[Q_12], x[P_1], x[P_2]);
        let guess_p = ports.supply.predict(q_11, p_1, p_2);
        let guess_r = ports.ret.predict(q_12, p_1, p_2);
        let (supply, [q_pa, q_pb]) = supply_port_solve(q_11, p_1, p_2, k.k_pa, k.k_pb, r, guess_p, PORT_RTOL);
        let (ret, [q_at, q_bt]) = return_port_solve(q_12, p_1, p_2, k.k_at, k.k_bt, r, guess_r, PORT_RTOL);
        *ports = PortPressures { supply, ret };
        [q_pa, q_pb, q_at, q_bt]
    }

    /// The chambers' oil volumes at `x_p` ([`Volumes::at`]).
    #[inline]
    pub fn volumes(&self, x_p: f64) -> Volumes {
        let p = &self.params;
        Volumes::at(p.A_1, p.A_2, p.V_01, p.V_02, p.stroke, x_p)
    }

    /// Chamber capacitances `C_1 = max(V_01 + A_1·x_p, V_01/10)/beta_eff(p_1)`,
    /// `C_2 = max(V_02 + A_2·(stroke − x_p), V_02/10)/beta_eff(p_2)` (m³/Pa).
    #[inline]
    pub fn chamber_capacitances(&self, x_p: f64, p_1: f64, p_2: f64) -> (f64, f64) {
        let v = self.volumes(x_p);
        (v.v_1 / self.air.beta_eff(p_1), v.v_2 / self.air.beta_eff(p_2))
    }

    /// The eight equations of motion (`plant.md` "Equations of motion") at state `x` and valve
    /// current `i_v`. `ports` is read as the Newton warm start of the port pressures and
    /// overwritten with their solution at `x`.
    pub fn derivatives(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> State {
        let p = &self.params;
        let k = self.conductances(i_v);
        let [q_pa, q_pb, q_at, q_bt] = self.solve_ports(x, &k, ports);
        let (p_1, p_2, x_p, v_p) = (x[P_1], x[P_2], x[X_P], x[V_P]);
        let (p_pp, p_tt) = (ports.p_p(), ports.p_r());
        let leak = p.C_pin * (p_1 - p_2);
        let (c_1, c_2) = self.chamber_capacitances(x_p, p_1, p_2);

        let mt = self.mech.mass_terms(x_p);
        let force = p.A_1 * p_1 - p.A_2 * p_2
            - mt.v_coeff * v_p * v_p
            - mt.g
            - friction_force(p, v_p, mt.dphi)
            + end_stop_force(p, x_p, v_p);

        State::from([
            (q_pa - q_at - leak - p.A_1 * v_p) / c_1,
            (q_pb - q_bt + leak + p.A_2 * v_p) / c_2,
            ((p.p_s - x[P_C11]) / p.R_11 - x[Q_11]) / p.C_11,
            (x[Q_12] - (x[P_C12] - p.p_T) / p.R_12) / p.C_12,
            (x[P_C11] - p_pp) / p.I_11,
            (p_tt - x[P_C12]) / p.I_12,
            force / mt.m,
            v_p,
        ])
    }

    /// The non-state outputs at `x` (`plant.md` "Interface"); `ports` as in
    /// [`Plant::derivatives`]. [`Plant::state_outputs`] with the port pressures.
    pub fn outputs(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> Outputs {
        let (p_p, p_r) = self.port_outputs(x, i_v, ports);
        Outputs { p_p, p_r, state: self.state_outputs(x) }
    }

    /// The port pressures p_P, p_T' at `x` and `i_v` (the outputs that depend on the current);
    /// `ports` as in [`Plant::derivatives`].
    pub fn port_outputs(&self, x: &State, i_v: f64, ports: &mut PortPressures) -> (f64, f64) {
        self.solve_ports(x, &self.conductances(i_v), ports);
        (ports.p_p(), ports.p_r())
    }

    /// The outputs that depend on the state alone.
    pub fn state_outputs(&self, x: &State) -> StateOutputs {
        let p = &self.params;
        let (phi, sin_phi, dphi) = self.mech.pose(x[X_P]);
        StateOutputs {
            f_p: p.A_1 * x[P_1] - p.A_2 * x[P_2],
            phi,
            y_tip: p.r_3 * sin_phi,
            cavitating: x[P_1] < p.p_cavitation || x[P_2] < p.p_cavitation,
            q_s: (p.p_s - x[P_C11]) / p.R_11,
            q_t: (x[P_C12] - p.p_T) / p.R_12,
            f_fr: friction_force(p, x[V_P], dphi),
        }
    }

    /// Static equilibrium at `x_0` with v_p = 0 (`plant.md` "Initialisation").
    ///
    /// Method: for a given current i, the locked piston leaves a resistive network with nodes
    /// p_P, p_1, p_2, p_T' (supply hose R_11 from p_s, the four orifices, the leak C_pin, the
    /// return hose R_12 to p_T); its nodal flow balances are the gradient of a strictly convex
    /// function (sum of the orifice "co-contents"), so their Jacobian is symmetric negative
    /// definite and a Newton iteration with residual backtracking converges globally
    /// ([`Plant::locked_network`]). The hold current is then the root of the monotone scalar
    /// force residual `A_1·p_1(i) − A_2·p_2(i) − G(x_0)` on `[−i_N, i_N]` (Brent's method).
    /// Q_11 = (p_s − p_P)/R_11, Q_12 = (p_T' − p_T)/R_12, p_C11 = p_P, p_C12 = p_T'.
    ///
    /// Errors: x_0 outside `[0, stroke]`, a load that ±i_N cannot hold, or no root (e.g. a
    /// leak-free valve, K_0 = C_pin = 0, whose force jumps at i = 0).
    pub fn equilibrium(&self, x_0: f64) -> Result<Equilibrium, String> {
        let p = &self.params;
        p.validate_x0(x_0).map_err(|e| e.to_string())?;
        let g = self.mech.mass_terms(x_0).g;
        let mut nodes: Nodes = [p.p_s, 0.5 * (p.p_s + p.p_T), 0.5 * (p.p_s + p.p_T), p.p_T];
        let i_n = p.i_N;
        let mut residual = |i: f64| -> Result<f64, String> {
            self.locked_network_at(i, &mut nodes)
                .map(|n| (p.A_1 * n[1] - p.A_2 * n[2]) - g)
        };
        let r_lo = residual(-i_n)?;
        let r_hi = residual(i_n)?;
        if r_lo > 0.0 || r_hi < 0.0 {
            return Err(format!(
                "no equilibrium at x_0 = {x_0} m: the load G = {g} N lies outside the force \
                 range [{}, {}] N reachable with |i| <= i_N",
                r_lo + g,
                r_hi + g
            ));
        }
        let i_hold = brent(&mut residual, -i_n, i_n, r_lo, r_hi, 1e-15 * i_n)?;
        let n = self.locked_network_at(i_hold, &mut nodes)?;
        let f_err = (p.A_1 * n[1] - p.A_2 * n[2]) - g;
        let f_scale = p.A_1 * p.p_s + p.A_2 * p.p_s + g.abs();
        if f_err.abs() > 1e-9 * f_scale {
            return Err(format!(
                "no equilibrium at x_0 = {x_0} m: the force balance jumps by {f_err} N at \
                 i = {i_hold} A (leak-free valve?)"
            ));
        }
        let [p_pp, p_1, p_2, p_tt] = n;
        let mut state = State::zeros();
        state[P_1] = p_1;
        state[P_2] = p_2;
        state[P_C11] = p_pp;
        state[P_C12] = p_tt;
        state[Q_11] = (p.p_s - p_pp) / p.R_11;
        state[Q_12] = (p_tt - p.p_T) / p.R_12;
        state[V_P] = 0.0;
        state[X_P] = x_0;
        let mut ports = PortPressures::new(p_pp, p_tt);
        let k = self.conductances(i_hold);
        self.solve_ports(&state, &k, &mut ports);
        Ok(Equilibrium { state, i_hold, ports })
    }

    /// [`Plant::locked_network`] at current `i`; with a leak-free valve (K_0 = 0) the network
    /// is singular at exactly i = 0, and the one-sided limit (i = ±1e-12·i_N) is used instead.
    fn locked_network_at(&self, i: f64, nodes: &mut Nodes) -> Result<Nodes, String> {
        let start = *nodes;
        if let Some(n) = self.locked_network(&self.conductances(i), nodes) {
            return Ok(n);
        }
        for nudge in [1e-12, -1e-12] {
            *nodes = start;
            if let Some(n) = self.locked_network(&self.conductances(i + nudge * self.params.i_N), nodes)
            {
                return Ok(n);
            }
        }
        Err(format!("locked-piston valve network has no unique solution at i = {i} A"))
    }

    /// Steady state of the hydraulic network with the piston locked (v_p = 0) and all hose
    /// states stationary, for conductances `k`; `nodes` = [p_P, p_1, p_2, p_T'] is the start
    /// and receives the solution. `None` if the network is singular (a floating node).
    pub fn locked_network(&self, k: &Conductances, nodes: &mut Nodes) -> Option<Nodes> {
        let mut n = *nodes;
        let (mut res, mut jac, mut scale) = self.network_eval(k, &n);
        let mut norm = res.norm();
        for _ in 0..200 {
            if norm <= 4.0 * f64::EPSILON * scale {
                break;
            }
            // J = −H with H SPD (graph Laplacian plus the two hose groundings).
            let h = -jac;
            let delta = match h.cholesky() {
                Some(ch) => ch.solve(&res),
                None => h.lu().solve(&res)?,
            };
            if !delta.iter().all(|d| d.is_finite()) {
                return None;
            }
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                let trial = [
                    n[0] + t * delta[0],
                    n[1] + t * delta[1],
                    n[2] + t * delta[2],
                    n[3] + t * delta[3],
                ];
                let (r_t, j_t, s_t) = self.network_eval(k, &trial);
                let norm_t = r_t.norm();
                if norm_t <= (1.0 - 1e-4 * t) * norm {
                    n = trial;
                    res = r_t;
                    jac = j_t;
                    scale = s_t;
                    norm = norm_t;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            let n_max = n.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            if !accepted || delta.amax() * t <= 4.0 * f64::EPSILON * n_max {
                break;
            }
        }
        if norm.is_nan() || norm > 1e-9 * scale {
            return None;
        }
        *nodes = n;
        Some(n)
    }

    /// Nodal inflow residuals (m³/s) of the locked network, their Jacobian with respect to
    /// [p_P, p_1, p_2, p_T'], and the largest element flow (residual scale).
    fn network_eval(&self, k: &Conductances, n: &Nodes) -> (Vector4<f64>, Matrix4<f64>, f64) {
        let p = &self.params;
        let r = p.dp_reg;
        let [p_pp, p_1, p_2, p_tt] = *n;
        let (s_pa, d_pa) = s_ds(p_pp - p_1, r);
        let (s_pb, d_pb) = s_ds(p_pp - p_2, r);
        let (s_at, d_at) = s_ds(p_1 - p_tt, r);
        let (s_bt, d_bt) = s_ds(p_2 - p_tt, r);
        let (q_pa, g_pa) = (k.k_pa * s_pa, k.k_pa * d_pa);
        let (q_pb, g_pb) = (k.k_pb * s_pb, k.k_pb * d_pb);
        let (q_at, g_at) = (k.k_at * s_at, k.k_at * d_at);
        let (q_bt, g_bt) = (k.k_bt * s_bt, k.k_bt * d_bt);
        let q_in = (p.p_s - p_pp) / p.R_11;
        let q_out = (p_tt - p.p_T) / p.R_12;
        let leak = p.C_pin * (p_1 - p_2);
        let res = Vector4::new(
            q_in - q_pa - q_pb,
            q_pa - q_at - leak,
            q_pb - q_bt + leak,
            q_at + q_bt - q_out,
        );
        let (g_in, g_out, c) = (1.0 / p.R_11, 1.0 / p.R_12, p.C_pin);
        #[rustfmt::skip]
        let jac = Matrix4::new(
            -g_in - g_pa - g_pb, g_pa,              g_pb,              0.0,
            g_pa,                -g_pa - g_at - c,  c,                 g_at,
            g_pb,                c,                 -g_pb - g_bt - c,  g_bt,
            0.0,                 g_at,              g_bt,              -g_at - g_bt - g_out,
        );
        let scale = [q_in, q_pa, q_pb, q_at, q_bt, q_out, leak]
            .iter()
            .fold(f64::MIN_POSITIVE, |a, v| a.max(v.abs()));
        (res, jac, scale)
    }
}

/// Brent's root finder (zeroin) on a bracket `[a, b]` with `f(a)·f(b) ≤ 0`, to absolute
/// tolerance `tol` plus relative round-off.
fn brent<F>(f: &mut F, a: f64, b: f64, fa: f64, fb: f64, tol: f64) -> Result<f64, String>
where
    F: FnMut(f64) -> Result<f64, String>,
{
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return Ok(a);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..300 {
        if (fb > 0.0) == (fc > 0.0) && fb != 0.0 && fc != 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Ok(b)
}
