//! The actuator at rest (`plant.md` "Initialisation"): the steady state of its hydraulic
//! network with the piston locked, and the hold current that makes a given force.
//!
//! For a given current i, the locked piston leaves a resistive network with nodes p_P, p_1,
//! p_2, p_T' (supply hose R_11 from p_s, the four orifices, the leak C_pin, the return hose
//! R_12 to p_T); its nodal flow balances are the gradient of a strictly convex function (sum
//! of the orifice "co-contents"), so their Jacobian is symmetric negative definite and a
//! Newton iteration with residual backtracking converges globally
//! ([`Actuator::locked_network`]). The hold current is then the root of the monotone scalar
//! force residual `A_1·p_1(i) − A_2·p_2(i) − F` on `[−i_N, i_N]` (Brent's method).

use super::valve::{s_ds, Conductances};
use super::{Actuator, Hydraulics, PortPressures, P_1, P_2, P_C11, P_C12, Q_11, Q_12};
use nalgebra::{Matrix4, Vector4};

/// Hydraulic node pressures of the locked-piston network: p_P, p_1, p_2, p_T' (Pa).
pub type Nodes = [f64; 4];

/// The actuator at rest making a given force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorEquilibrium {
    /// The hydraulic state: every time derivative zero at v = 0.
    pub h: Hydraulics,
    /// Valve current that holds it, A.
    pub i_hold: f64,
    /// Port pressures at the state (warm start for [`Actuator::rates`]).
    pub ports: PortPressures,
}

impl Actuator {
    /// The static equilibrium making the piston force `A_1·p_1 − A_2·p_2 = force` (N) at rest:
    /// Q_11 = (p_s − p_P)/R_11, Q_12 = (p_T' − p_T)/R_12, p_C11 = p_P, p_C12 = p_T'.
    ///
    /// Errors: a force that ±i_N cannot make, or no root (e.g. a leak-free valve,
    /// K_0 = C_pin = 0, whose force jumps at i = 0).
    pub fn equilibrium(&self, force: f64) -> Result<ActuatorEquilibrium, String> {
        let p = &self.params;
        let mut nodes: Nodes = [p.p_s, 0.5 * (p.p_s + p.p_T), 0.5 * (p.p_s + p.p_T), p.p_T];
        let i_n = p.i_N;
        let mut residual = |i: f64| -> Result<f64, String> {
            self.locked_network_at(i, &mut nodes)
                .map(|n| (p.A_1 * n[1] - p.A_2 * n[2]) - force)
        };
        let r_lo = residual(-i_n)?;
        let r_hi = residual(i_n)?;
        if r_lo > 0.0 || r_hi < 0.0 {
            return Err(format!(
                "the force {force} N lies outside the range [{}, {}] N the actuator makes at rest \
                 with |i| <= i_N",
                r_lo + force,
                r_hi + force
            ));
        }
        let i_hold = brent(&mut residual, -i_n, i_n, r_lo, r_hi, 1e-15 * i_n)?;
        let n = self.locked_network_at(i_hold, &mut nodes)?;
        let f_err = (p.A_1 * n[1] - p.A_2 * n[2]) - force;
        let f_scale = p.A_1 * p.p_s + p.A_2 * p.p_s + force.abs();
        if f_err.abs() > 1e-9 * f_scale {
            return Err(format!(
                "the force balance jumps by {f_err} N at i = {i_hold} A (leak-free valve?)"
            ));
        }
        let [p_pp, p_1, p_2, p_tt] = n;
        let mut h = Hydraulics::zeros();
        h[P_1] = p_1;
        h[P_2] = p_2;
        h[P_C11] = p_pp;
        h[P_C12] = p_tt;
        h[Q_11] = (p.p_s - p_pp) / p.R_11;
        h[Q_12] = (p_tt - p.p_T) / p.R_12;
        let mut ports = PortPressures::new(p_pp, p_tt);
        let k = self.conductances(i_hold);
        self.solve_ports(&h, &k, &mut ports);
        Ok(ActuatorEquilibrium { h, i_hold, ports })
    }

    /// [`Actuator::locked_network`] at current `i`; with a leak-free valve (K_0 = 0) the network
    /// is singular at exactly i = 0, and the one-sided limit (i = ±1e-12·i_N) is used instead.
    fn locked_network_at(&self, i: f64, nodes: &mut Nodes) -> Result<Nodes, String> {
        let start = *nodes;
        if let Some(n) = self.locked_network(&self.conductances(i), nodes) {
            return Ok(n);
        }
        for nudge in [1e-12, -1e-12] {
            *nodes = start;
            if let Some(n) =
                self.locked_network(&self.conductances(i + nudge * self.params.i_N), nodes)
            {
                return Ok(n);
            }
        }
        Err(format!(
            "locked-piston valve network has no unique solution at i = {i} A"
        ))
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
