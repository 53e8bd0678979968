//! The servovalve as a four-orifice bridge (`plant.md` "Servovalve", paper eqs. 3–5).
//!
//! Each orifice passes `Q = k·s(Δp)` with the regularised signed root `s`. The valve ports have
//! no volume, so the supply port pressure p_P and the return port pressure p_T' are algebraic:
//! each is the unique root of a strictly monotone scalar equation, solved here by a
//! safeguarded Newton–Halley iteration (a bracket that provably contains the root, steps from
//! the caller's warm start, bisection whenever a step would leave the bracket, and a
//! rigorous a-posteriori stopping rule). No allocation; typically 1–2 iterations warm.

/// Iteration cap of the port-pressure solvers. Bisection alone halves the bracket 200 times,
/// far more than the ~60 halvings from the widest admissible bracket to round-off.
const MAX_ITER: usize = 200;

/// Newton steps the port solvers take from the warm start before they build a bracket.
const FREE_NEWTON: usize = 3;

/// Relative tolerance of the public solvers: round-off, `4ε`.
pub const ROUND_OFF: f64 = 4.0 * f64::EPSILON;

/// Regularised signed square root `s(Δp) = Δp / (Δp² + dp_reg²)^(1/4)` (`plant.md`
/// "Servovalve"): `≈ sign(Δp)·√|Δp|` for `|Δp| ≫ dp_reg`, slope `1/√dp_reg` at `Δp = 0`.
///
/// Finite for every finite `dp` (no overflow of `Δp²`); `dp_reg` must be `> 0`
/// (with `dp_reg = 0` it is the plain signed root, `s(0) = 0`).
#[inline]
pub fn s(dp: f64, dp_reg: f64) -> f64 {
    let u = dp * dp + dp_reg * dp_reg;
    if u.is_finite() {
        if u > 0.0 {
            dp / u.sqrt().sqrt()
        } else {
            0.0
        }
    } else {
        // |Δp| > 1e154: Δp² overflows while dp_reg is negligible.
        dp.signum() * dp.abs().sqrt()
    }
}

/// Derivative of [`s`]: `ds/dΔp = (Δp²/2 + dp_reg²) / (Δp² + dp_reg²)^(5/4)` (> 0).
///
/// From `s = Δp·u^(−1/4)`, `u = Δp² + dp_reg²`: `s' = u^(−1/4) − ½Δp²·u^(−5/4)`.
#[inline]
pub fn ds(dp: f64, dp_reg: f64) -> f64 {
    s_ds(dp, dp_reg).1
}

/// [`s`] and [`ds`] together, sharing the roots.
#[inline]
pub fn s_ds(dp: f64, dp_reg: f64) -> (f64, f64) {
    let r2 = dp_reg * dp_reg;
    let u = dp * dp + r2;
    if u.is_finite() {
        if u > 0.0 {
            let q = u.sqrt().sqrt();
            (dp / q, ((0.5 * dp) * dp + r2) / (u * q))
        } else {
            (0.0, f64::INFINITY)
        }
    } else {
        let root = dp.abs().sqrt();
        (dp.signum() * root, 0.5 / root)
    }
}

/// [`s`], [`ds`] and the second derivative
/// `s'' = −Δp·(Δp²/4 + 3·dp_reg²/2) / (Δp² + dp_reg²)^(9/4)`.
#[inline]
pub fn s_d2(dp: f64, dp_reg: f64) -> (f64, f64, f64) {
    let [s0, s1, s2, _, _] = orifice(dp, dp_reg);
    (s0, s1, s2)
}

/// One orifice as the solver needs it: `[s, s', s'', q², 1/q]` with `q = (Δp² + dp_reg²)^(1/4)`.
/// One division (`1/q`; then `1/u = (1/q)⁴`).
#[inline]
fn orifice(dp: f64, r: f64) -> [f64; 5] {
    let r2 = r * r;
    let u = dp * dp + r2;
    if u.is_finite() {
        if u > 0.0 {
            let q2 = u.sqrt();
            let iq = 1.0 / q2.sqrt();
            let iq2 = iq * iq;
            let iu = iq2 * iq2;
            let dp2 = dp * dp;
            [
                dp * iq,
                (0.5 * dp2 + r2) * iu * iq,
                -dp * (0.25 * dp2 + 1.5 * r2) * iu * iu * iq,
                q2,
                iq,
            ]
        } else {
            [0.0, f64::INFINITY, 0.0, 0.0, f64::INFINITY]
        }
    } else {
        let root = dp.abs().sqrt();
        [
            dp.signum() * root,
            0.5 / root,
            -0.25 * dp.signum() / (root * dp.abs()),
            dp.abs(),
            1.0 / root,
        ]
    }
}

/// Exact inverse of [`s`]: the `Δp` with `s(Δp) = w`.
///
/// `Δp⁴ = w⁴(Δp² + r²)` is a quadratic in `Δp²`: `Δp² = (w⁴ + w²·√(w⁴ + 4r²)) / 2`.
#[inline]
pub fn s_inv(w: f64, dp_reg: f64) -> f64 {
    let w2 = w * w;
    w * (0.5 * (w2 + w2.hypot(2.0 * dp_reg))).sqrt()
}

/// The four orifice conductances of the bridge for one valve current (`plant.md` table,
/// paper eq. 5 extended to i < 0 by the symmetry eq. 4), m³/(s·√Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductances {
    /// Orifice 1, P→A.
    pub k_pa: f64,
    /// Orifice 2, P→B.
    pub k_pb: f64,
    /// Orifice 3, B→T.
    pub k_bt: f64,
    /// Orifice 4, A→T.
    pub k_at: f64,
}

impl Conductances {
    /// Conductances at current `i_v` (A) with valve gain `k_1 = K_1`, leakage `k_0 = K_0` and
    /// rated current `i_n = i_N`; the current is clamped to `±i_N` first.
    /// A NaN current gives NaN conductances (it is not silently replaced).
    #[inline]
    pub fn new(k_1: f64, k_0: f64, i_n: f64, i_v: f64) -> Self {
        let i_n = i_n.abs();
        // f64::clamp would panic on a NaN bound; max/min do not.
        let i = if i_v.is_nan() {
            f64::NAN
        } else {
            i_v.max(-i_n).min(i_n)
        };
        if i >= 0.0 {
            let open = k_1 * i + k_0;
            Conductances {
                k_pa: open,
                k_pb: k_0,
                k_bt: open,
                k_at: k_0,
            }
        } else if i < 0.0 {
            let open = k_1 * (-i) + k_0;
            Conductances {
                k_pa: k_0,
                k_pb: open,
                k_bt: k_0,
                k_at: open,
            }
        } else {
            Conductances {
                k_pa: i,
                k_pb: i,
                k_bt: i,
                k_at: i,
            }
        }
    }
}

impl Conductances {
    /// `∂k/∂i_v` of each conductance of [`Conductances::new`]: `±k_1` on the two opened
    /// orifices inside `|i_v| < i_N` (one-sided, the `i_v ≥ 0` side, at zero), 0 elsewhere.
    #[inline]
    pub fn slopes(k_1: f64, i_n: f64, i_v: f64) -> Self {
        let zero = Conductances {
            k_pa: 0.0,
            k_pb: 0.0,
            k_bt: 0.0,
            k_at: 0.0,
        };
        // Saturated, or a NaN current: no slope.
        let inside = i_v.abs() < i_n.abs();
        if !inside {
            zero
        } else if i_v >= 0.0 {
            Conductances {
                k_pa: k_1,
                k_bt: k_1,
                ..zero
            }
        } else {
            Conductances {
                k_pb: -k_1,
                k_at: -k_1,
                ..zero
            }
        }
    }
}

/// Supply port pressure p_P: the root of `Q_11 = k_PA·s(p_P − p_1) + k_PB·s(p_P − p_2)`
/// (`plant.md` "Servovalve"), warm-started at `guess`.
///
/// The right side is strictly increasing in p_P whenever `k_PA + k_PB > 0` (negative
/// conductances are treated as 0), so the root is unique; it is returned to relative
/// round-off. If both conductances vanish there is no root for `Q_11 ≠ 0` (and every p_P is
/// one for `Q_11 = 0`): then `guess` is returned if finite, else `(p_1 + p_2)/2`.
pub fn supply_port_pressure(
    q_11: f64,
    p_1: f64,
    p_2: f64,
    k_pa: f64,
    k_pb: f64,
    dp_reg: f64,
    guess: f64,
) -> f64 {
    supply_port_solve(q_11, p_1, p_2, k_pa, k_pb, dp_reg, guess, ROUND_OFF)
        .0
        .p
}

/// A port pressure with its quadratic model about the point it was solved at: the warm start
/// of the next solve ([`PortModel::predict`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PortModel {
    /// The root, Pa.
    pub p: f64,
    /// `(Q, p_1, p_2)` where it was solved.
    pub at: [f64; 3],
    /// `∂p/∂Q`, `∂p/∂p_1`, `∂p/∂p_2` at the root (implicit derivatives of the port equation;
    /// zeros where the equation has no unique root).
    pub grad: [f64; 3],
    /// `c_a = k_a·s''_a/(2F')`, `c_b = k_b·s''_b/(2F')`: the second-order terms of the root,
    /// which along a change `d` of (Q, p_a, p_b) with first-order change `δ = grad·d` are
    /// `−c_a·(δ − Δp_a)² − c_b·(δ − Δp_b)²` (implicit differentiation of
    /// `F = k_a·s(p − p_a) + k_b·s(p − p_b) − Q` twice).
    pub curv: [f64; 2],
}

impl PortModel {
    /// Number of words of [`PortModel::to_words`].
    pub const WORDS: usize = 9;

    /// A root without a model: it predicts itself.
    pub fn at_rest(p: f64) -> Self {
        PortModel {
            p,
            ..Self::default()
        }
    }

    /// Second-order prediction of the root at `(q, p_1, p_2)`.
    #[inline]
    pub fn predict(&self, q: f64, p_1: f64, p_2: f64) -> f64 {
        let [g_q, g_1, g_2] = self.grad;
        let [c_a, c_b] = self.curv;
        let (d_1, d_2) = (p_1 - self.at[1], p_2 - self.at[2]);
        let delta = g_q * (q - self.at[0]) + g_1 * d_1 + g_2 * d_2;
        let (e_1, e_2) = (delta - d_1, delta - d_2);
        self.p + delta - c_a * e_1 * e_1 - c_b * e_2 * e_2
    }

    /// Every field, for an FMU state.
    pub fn to_words(&self) -> [f64; Self::WORDS] {
        let ([q, p_1, p_2], [g_q, g_1, g_2], [c_a, c_b]) = (self.at, self.grad, self.curv);
        [self.p, q, p_1, p_2, g_q, g_1, g_2, c_a, c_b]
    }

    /// The inverse of [`PortModel::to_words`].
    pub fn from_words(w: [f64; Self::WORDS]) -> Self {
        let [p, q, p_1, p_2, g_q, g_1, g_2, c_a, c_b] = w;
        PortModel {
            p,
            at: [q, p_1, p_2],
            grad: [g_q, g_1, g_2],
            curv: [c_a, c_b],
        }
    }
}

/// [`supply_port_pressure`] to the relative tolerance `rel_tol` (at least [`ROUND_OFF`]:
/// the result is within `rel_tol·max(|p_P|, |p_1|, |p_2|, dp_reg)` of the root), with the
/// root's model and the flows P→A, P→B at the root. The flows sum to Q exactly when the root
/// was reached by a Newton step (each is linearised about the last iterate, an error within
/// the tolerance).
#[allow(clippy::too_many_arguments)]
pub fn supply_port_solve(
    q_11: f64,
    p_1: f64,
    p_2: f64,
    k_pa: f64,
    k_pb: f64,
    dp_reg: f64,
    guess: f64,
    rel_tol: f64,
) -> (PortModel, [f64; 2]) {
    let r = solve_increasing(q_11, p_1, p_2, k_pa, k_pb, dp_reg, guess, rel_tol);
    (
        PortModel {
            p: r.x,
            at: [q_11, p_1, p_2],
            grad: r.grad,
            curv: r.curv,
        },
        r.flows,
    )
}

/// Return port pressure p_T': the root of `Q_12 = k_AT·s(p_1 − p_T') + k_BT·s(p_2 − p_T')`
/// (`plant.md` "Servovalve"), warm-started at `guess`.
///
/// The right side is strictly decreasing in p_T'; solved as the supply problem in `−p_T'`.
/// Same degenerate-case rule as [`supply_port_pressure`].
pub fn return_port_pressure(
    q_12: f64,
    p_1: f64,
    p_2: f64,
    k_at: f64,
    k_bt: f64,
    dp_reg: f64,
    guess: f64,
) -> f64 {
    return_port_solve(q_12, p_1, p_2, k_at, k_bt, dp_reg, guess, ROUND_OFF)
        .0
        .p
}

/// [`return_port_pressure`] as [`supply_port_solve`] (flows A→T, B→T); solved as the supply
/// problem in −p_T'.
#[allow(clippy::too_many_arguments)]
pub fn return_port_solve(
    q_12: f64,
    p_1: f64,
    p_2: f64,
    k_at: f64,
    k_bt: f64,
    dp_reg: f64,
    guess: f64,
    rel_tol: f64,
) -> (PortModel, [f64; 2]) {
    let m = solve_increasing(q_12, -p_1, -p_2, k_at, k_bt, dp_reg, -guess, rel_tol);
    // p_T' = −m(Q, −p_1, −p_2): ∂p_T'/∂Q = −∂m/∂Q, ∂p_T'/∂p_j = ∂m/∂p_a, curvature negated.
    let model = PortModel {
        p: -m.x,
        at: [q_12, p_1, p_2],
        grad: [-m.grad[0], m.grad[1], m.grad[2]],
        curv: [-m.curv[0], -m.curv[1]],
    };
    (model, m.flows)
}

/// What [`solve_increasing`] finds: the root, its model in the solver's coordinates and the
/// two flows there.
struct Root {
    x: f64,
    grad: [f64; 3],
    curv: [f64; 2],
    flows: [f64; 2],
}

/// Root x of `F(x) = k_a·s(x − p_a) + k_b·s(x − p_b) − q` (increasing in x).
///
/// Bracket, with `K = k_a + k_b`, `w = q/K`, `d = max(dp_reg, √2·w²)`: since
/// `s(Δ) ≥ √Δ / 2^(1/4)` for `Δ ≥ dp_reg`, `F(max(p_a,p_b) + d) ≥ K·s(d) − q ≥ 0`; and
/// `F(min(p_a,p_b)) ≤ −q`. So for `q > 0` the root lies in `[min, max + d]`, for `q < 0` in
/// `[min − d, max]`, for `q = 0` in `[min, max]`.
///
/// Each iteration updates the bracket by the sign of F, then takes the Halley step (Newton
/// if the Halley factor is not within [½, 2]) if it stays strictly inside, else bisects.
///
/// Stopping rule (rigorous, so no extra confirming iteration): with `q_j = (Δ_j² + r²)^(1/4)`,
/// `|s''(Δ)| ≤ 0.65·q⁻³` and `s'(Δ) ≥ ½q⁻¹` for all Δ. If the Newton step n satisfies
/// `|n| ≤ 0.1·q_j²` then along the step `q_j` changes by < 5%, so
/// `|F''| ≤ 0.77·Σ k_j q_j⁻³` and `F' ≥ 0.47·F'(x)`; the Newton point's error is then
/// `≤ ½·max|F''|·n² / min F' ≤ 0.82·Σ(k_j q_j⁻³)·n² / F'(x)`, and it is returned once that is
/// below the tolerance `rel_tol·max(|x|, |p_a|, |p_b|, r)` (or `|n|` itself is).
///
/// The common case (both conductances positive, a finite guess close enough for the
/// stopping rule to accept one of the first [`FREE_NEWTON`] Newton points) takes
/// [`free_newton`] and never builds the bracket.
#[allow(clippy::too_many_arguments)]
#[inline]
fn solve_increasing(
    q: f64,
    p_a: f64,
    p_b: f64,
    k_a: f64,
    k_b: f64,
    r: f64,
    guess: f64,
    rel_tol: f64,
) -> Root {
    // The bracketed solve starts from the free steps' last finite iterate, else the guess.
    // (Passing `x` alone gives the same value but code measured 3–4 % slower for the step.)
    let mut x = guess;
    free_newton(q, p_a, p_b, k_a, k_b, r, &mut x, rel_tol).unwrap_or_else(|| {
        let start = if x.is_finite() { x } else { guess };
        solve_bracketed(q, p_a, p_b, k_a, k_b, r, start, rel_tol)
    })
}

/// Plain Newton steps from `x`, at most [`FREE_NEWTON`]: the first Newton point the stopping
/// rule of [`solve_increasing`] proves within the tolerance of the root. `None` (the
/// bracketed solve then takes over from the last iterate) when none does, or when an
/// argument is not finite or a conductance not positive. These are the iterations of
/// [`solve_bracketed`] without the bracket, which an accepted Newton point does not need.
#[allow(clippy::too_many_arguments)]
#[inline]
fn free_newton(
    q: f64,
    p_a: f64,
    p_b: f64,
    k_a: f64,
    k_b: f64,
    r: f64,
    x: &mut f64,
    rel_tol: f64,
) -> Option<Root> {
    // NaN fails every comparison below, so non-finite input falls through to the bracket.
    let finite = [q, p_a, p_b, *x].iter().all(|v| v.abs() < f64::INFINITY);
    if !(finite && k_a > 0.0 && k_b > 0.0 && k_a + k_b < f64::INFINITY) {
        return None;
    }
    let rel_tol = rel_tol.max(ROUND_OFF);
    let p_ab = p_a.abs().max(p_b.abs()).max(r);
    for _ in 0..FREE_NEWTON {
        let [s_a, ds_a, dds_a, q2_a, iq_a] = orifice(*x - p_a, r);
        let [s_b, ds_b, dds_b, q2_b, iq_b] = orifice(*x - p_b, r);
        let f = (k_a * s_a + k_b * s_b) - q;
        let df = k_a * ds_a + k_b * ds_b;
        let inv_df = 1.0 / df;
        let newton = f * inv_df;
        let tol = rel_tol * x.abs().max(p_ab);
        let reach = q2_a.min(q2_b);
        let curv = k_a * iq_a * iq_a * iq_a + k_b * iq_b * iq_b * iq_b;
        let n_abs = newton.abs();
        if n_abs <= tol || (n_abs <= 0.1 * reach && curv * newton * newton <= tol * df) {
            let grad = [inv_df, k_a * ds_a * inv_df, k_b * ds_b * inv_df];
            let curv = [0.5 * k_a * dds_a * inv_df, 0.5 * k_b * dds_b * inv_df];
            let flows = [k_a * (s_a - ds_a * newton), k_b * (s_b - ds_b * newton)];
            return Some(Root {
                x: *x - newton,
                grad,
                curv,
                flows,
            });
        }
        let next = *x - newton;
        if !next.is_finite() {
            return None;
        }
        *x = next;
    }
    None
}

/// [`solve_increasing`] from the bracket (doc there).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn solve_bracketed(
    q: f64,
    p_a: f64,
    p_b: f64,
    k_a: f64,
    k_b: f64,
    r: f64,
    guess: f64,
    rel_tol: f64,
) -> Root {
    let k_a = k_a.max(0.0);
    let k_b = k_b.max(0.0);
    let k = k_a + k_b;
    let fallback = if guess.is_finite() {
        guess
    } else {
        0.5 * (p_a + p_b)
    };
    if k <= 0.0 || !k.is_finite() || !q.is_finite() || !p_a.is_finite() || !p_b.is_finite() {
        let flows = [k_a * s(fallback - p_a, r), k_b * s(fallback - p_b, r)];
        return Root {
            x: fallback,
            grad: [0.0; 3],
            curv: [0.0; 2],
            flows,
        };
    }
    let (p_min, p_max) = if p_a <= p_b { (p_a, p_b) } else { (p_b, p_a) };
    let w = q / k;
    let d = (std::f64::consts::SQRT_2 * w * w).max(r).min(1e300);
    let (mut lo, mut hi) = if q > 0.0 {
        (p_min, p_max + d)
    } else if q < 0.0 {
        (p_min - d, p_max)
    } else {
        (p_min, p_max)
    };
    let mut x = if guess >= lo && guess <= hi {
        guess
    } else {
        // Exact when p_a = p_b: the pressure behind the dominant orifice plus s⁻¹(q/K).
        let p_dom = if k_a >= k_b { p_a } else { p_b };
        (p_dom + s_inv(w, r)).max(lo).min(hi)
    };
    let rel_tol = rel_tol.max(ROUND_OFF);
    let scale = rel_tol * p_min.abs().max(p_max.abs()).max(r);
    // ∂x/∂(q, p_a, p_b) = (1, k_a·s'_a, k_b·s'_b)/F' at the latest evaluation.
    let (mut grad, mut second) = ([0.0; 3], [0.0; 2]);
    for _ in 0..MAX_ITER {
        let [s_a, ds_a, dds_a, q2_a, iq_a] = orifice(x - p_a, r);
        let [s_b, ds_b, dds_b, q2_b, iq_b] = orifice(x - p_b, r);
        let f = (k_a * s_a + k_b * s_b) - q;
        let df = k_a * ds_a + k_b * ds_b;
        let inv_df = 1.0 / df;
        grad = [inv_df, k_a * ds_a * inv_df, k_b * ds_b * inv_df];
        second = [0.5 * k_a * dds_a * inv_df, 0.5 * k_b * dds_b * inv_df];
        if f == 0.0 {
            return Root {
                x,
                grad,
                curv: second,
                flows: [k_a * s_a, k_b * s_b],
            };
        }
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = f * inv_df;
        let tol = scale.max(rel_tol * x.abs());
        // Stop when the Newton point is provably within tol of the root (doc above).
        let (reach, curv) = match (k_a > 0.0, k_b > 0.0) {
            (true, true) => (
                q2_a.min(q2_b),
                k_a * iq_a * iq_a * iq_a + k_b * iq_b * iq_b * iq_b,
            ),
            (true, false) => (q2_a, k_a * iq_a * iq_a * iq_a),
            _ => (q2_b, k_b * iq_b * iq_b * iq_b),
        };
        let n_abs = newton.abs();
        if n_abs <= tol || (n_abs <= 0.1 * reach && curv * newton * newton <= tol * df) {
            let p = (x - newton).max(lo).min(hi);
            let flows = if p == x - newton {
                [k_a * (s_a - ds_a * newton), k_b * (s_b - ds_b * newton)]
            } else {
                [k_a * s(p - p_a, r), k_b * s(p - p_b, r)]
            };
            return Root {
                x: p,
                grad,
                curv: second,
                flows,
            };
        }
        // Halley's correction of the Newton step (cubic convergence), when moderate.
        let ddf = k_a * dds_a + k_b * dds_b;
        let h = 1.0 - 0.5 * newton * ddf * inv_df;
        let step = if (0.5..=2.0).contains(&h) {
            newton / h
        } else {
            newton
        };
        let x_n = x - step;
        if x_n > lo && x_n < hi {
            x = x_n;
            continue;
        }
        x = 0.5 * (lo + hi);
        if hi - lo <= tol {
            break;
        }
    }
    Root {
        x,
        grad,
        curv: second,
        flows: [k_a * s(x - p_a, r), k_b * s(x - p_b, r)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn s_matches_its_definition_and_inverse() {
        for &r in &[1e4_f64, 1.0, 1e-3] {
            for &dp in &[-3e7_f64, -1e4, -1.0, 0.0, 0.5, 1e4, 2.5e6, 1e160] {
                let expect = if dp.abs() < 1e150 {
                    dp / (dp * dp + r * r).powf(0.25)
                } else {
                    dp.sqrt()
                };
                let got = s(dp, r);
                assert!(
                    (got - expect).abs() <= 1e-14 * expect.abs().max(1e-300),
                    "{dp} {r}"
                );
                let back = s_inv(got, r);
                assert!(
                    (back - dp).abs() <= 1e-12 * dp.abs().max(r),
                    "{dp} {r} {back}"
                );
            }
        }
    }

    #[test]
    fn ds_matches_central_difference() {
        let r = 1e4;
        for &dp in &[-2e6_f64, -3e4, -1e4, -10.0, 0.0, 7e3, 1e5, 9e6] {
            let h = 1e-5 * (dp.abs() + r);
            let fd = (s(dp + h, r) - s(dp - h, r)) / (2.0 * h);
            let d = ds(dp, r);
            assert!(d > 0.0);
            assert!((d - fd).abs() <= 1e-7 * d, "{dp}: {d} vs {fd}");
        }
    }
}
