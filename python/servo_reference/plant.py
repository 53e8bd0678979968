"""Reference model of the electrohydraulic servo plant, straight from plant.md.

Everything is SI (pressures absolute, Pa). The state order is the spec's:

    y = [p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p, x_p]

This is a *reference*: it favours clarity and tight numerics over speed. Scalar maths uses the
``math`` module because the right-hand side is called one state at a time by the integrator.
"""

from __future__ import annotations

import math
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, root

STATE_NAMES = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")

#: Defaults of plant.md's parameter table (names exactly as in the contract).
DEFAULT_PARAMS: dict[str, float] = {
    "p_s": 110e5,
    "p_T": 1e5,
    "A_1": 6.41e-4,
    "A_2": 2.56e-4,
    "stroke": 0.30,
    "V_01": 2e-5,
    "V_02": 2e-5,
    "beta": 1.4e9,
    "air_fraction": 1e-4,
    "p_cavitation": 0.3e5,
    "C_pin": 1e-13,
    "R_11": 6.57e8,
    "R_12": 6.57e8,
    "I_11": 3.75e7,
    "I_12": 3.75e7,
    "C_11": 1.072e-12,
    "C_12": 1.072e-12,
    "Q_N": 38e-3 / 60.0,  # 38 l/min
    "dp_N": 35e5,
    "i_N": 0.015,
    "K_0": 1.0e-9,
    "dp_reg": 1e4,
    "r_1": 1.04,
    "r_2": 0.08,
    "r_3": 1.64,
    "L_0": 0.55,
    "J_beam": 11.93,
    "J_cyl": 61.15,
    "m_load": 60.0,
    "m_p": 5.0,
    "beam_moment": 10.91,
    "cyl_moment": 0.0,
    "b_pin": 1.44e-7,
    "F_c": 50.0,
    "F_s": 80.0,
    "v_s": 0.01,
    "sigma": 300.0,
    "v_th": 1e-3,
    "k_stop": 1e8,
    "c_stop": 1e5,
    "g": 9.81,
    "x_0": 0.10,
}

#: Nominal magnitudes of the states, used to build the absolute tolerance (atol = rtol * nominal).
STATE_NOMINAL = np.array([1e6, 1e6, 1e6, 1e6, 1e-4, 1e-4, 1e-1, 1e-1])


def params_with(params: Mapping[str, float] | None = None, **overrides: float) -> dict[str, float]:
    """A full parameter dict: the defaults, updated by ``params`` and ``overrides``.

    Unknown names raise ``KeyError`` so that a typo cannot silently fall back to a default.
    """
    p = dict(DEFAULT_PARAMS)
    for source in (params or {}), overrides:
        for name, value in source.items():
            if name not in DEFAULT_PARAMS:
                raise KeyError(f"unknown plant parameter {name!r}")
            p[name] = float(value)
    return p


# --------------------------------------------------------------------------------------------
# Servovalve
# --------------------------------------------------------------------------------------------

def K1(p: Mapping[str, float]) -> float:
    """Valve gain K_1 = Q_N / (i_N sqrt(dp_N)), m^3/(s A sqrt(Pa))."""
    return p["Q_N"] / (p["i_N"] * math.sqrt(p["dp_N"]))


def clamp_current(i_v: float, p: Mapping[str, float]) -> float:
    return min(max(i_v, -p["i_N"]), p["i_N"])


def conductances(i_v: float, p: Mapping[str, float]) -> tuple[float, float, float, float]:
    """(k_PA, k_PB, k_BT, k_AT) for the valve current i_v (clamped to +-i_N here)."""
    i = clamp_current(i_v, p)
    k0 = p["K_0"]
    kopen = K1(p) * abs(i) + k0
    if i >= 0.0:
        return kopen, k0, kopen, k0
    return k0, kopen, k0, kopen


def orifice(dp: float, p_or_dpreg: Mapping[str, float] | float) -> float:
    """Regularised signed square root s(dp) = dp / (dp^2 + dp_reg^2)^(1/4)."""
    r = p_or_dpreg if isinstance(p_or_dpreg, (int, float)) else p_or_dpreg["dp_reg"]
    return dp / (dp * dp + r * r) ** 0.25


def _bridge_node(Q: float, ka: float, pa: float, kb: float, pb: float, r: float) -> float:
    """Root x of ka*s(x - pa) + kb*s(x - pb) = Q (strictly increasing in x)."""
    r2 = r * r

    def f(x: float) -> float:
        da = x - pa
        db = x - pb
        return ka * da / (da * da + r2) ** 0.25 + kb * db / (db * db + r2) ** 0.25 - Q

    # For d >= r: s(d) >= sqrt(d) / 2^(1/4); so d >= sqrt(2) (Q/k)^2 guarantees k s(d) >= |Q|.
    ktot = ka + kb
    delta = 2.0 * max(r, math.sqrt(2.0) * (Q / ktot) ** 2) + 1.0
    lo = min(pa, pb) - delta
    hi = max(pa, pb) + delta
    return brentq(f, lo, hi, xtol=1e-9, rtol=4.0 * np.finfo(float).eps, maxiter=500)


def port_pressures(p_1: float, p_2: float, Q_11: float, Q_12: float, i_v: float,
                   p: Mapping[str, float]) -> tuple[float, float]:
    """The valve's algebraic port pressures (p_P, p_T') for the given chamber pressures and flows.

    Q_11 = k_PA s(p_P - p_1) + k_PB s(p_P - p_2)
    Q_12 = k_AT s(p_1 - p_T') + k_BT s(p_2 - p_T')
    """
    k_PA, k_PB, k_BT, k_AT = conductances(i_v, p)
    r = p["dp_reg"]
    p_P = _bridge_node(Q_11, k_PA, p_1, k_PB, p_2, r)
    # s is odd: k_AT s(p_1 - x) + k_BT s(p_2 - x) = Q  <=>  k_AT s(x - p_1) + k_BT s(x - p_2) = -Q
    p_R = _bridge_node(-Q_12, k_AT, p_1, k_BT, p_2, r)
    return p_P, p_R


# --------------------------------------------------------------------------------------------
# Mechanism (eq. 16, reconstruction of Fig. 3)
# --------------------------------------------------------------------------------------------

def _geometry(p: Mapping[str, float]):
    c = (p["r_1"], -p["r_2"])
    b = (p["r_1"], -p["r_2"] - (p["L_0"] + 0.5 * p["stroke"]))
    return b, c


def mechanism(x_p: float, p: Mapping[str, float]) -> dict[str, float]:
    """phi, theta and their first/second derivatives w.r.t. x_p, plus M, V/v_p^2 and G.

    The derivatives are analytic (differentiating the law-of-cosines closed form); the tests
    check them against finite differences of ``phi`` and ``theta``.
    """
    (bx, by), (cx, cy) = _geometry(p)
    nb = math.hypot(bx, by)
    nc = math.hypot(cx, cy)
    bc = nb * nc
    L = p["L_0"] + x_p
    u = (nb * nb + nc * nc - L * L) / (2.0 * bc)          # cos of the angle between b and C
    w = math.sqrt(1.0 - u * u)                            # its sine (> 0 inside the stroke)
    phi = math.atan2(by, bx) - math.atan2(cy, cx) + math.acos(u)
    # d(acos u)/dL = -u'/w with u' = -L/bc
    dphi = L / (bc * w)
    # w' = -u u'/w = u L /(bc w);  phi'' = (w - L w') / (bc w^2)
    ddphi = (1.0 / w - L * L * u / (bc * w ** 3)) / bc

    cphi, sphi = math.cos(phi), math.sin(phi)
    Cx = cphi * cx - sphi * cy
    Cy = sphi * cx + cphi * cy
    dx, dy = Cx - bx, Cy - by
    theta = math.atan2(dy, dx)
    # dC/dphi = (-Cy, Cx); d2C/dphi2 = (-Cx, -Cy)
    dx1, dy1 = -Cy * dphi, Cx * dphi
    dx2 = -Cy * ddphi - Cx * dphi * dphi
    dy2 = Cx * ddphi - Cy * dphi * dphi
    n2 = dx * dx + dy * dy
    num = dx * dy1 - dy * dx1
    dtheta = num / n2
    dnum = dx * dy2 - dy * dx2                            # (dx' dy' - dy' dx' cancels)
    dn2 = 2.0 * (dx * dx1 + dy * dy1)
    ddtheta = (dnum * n2 - num * dn2) / (n2 * n2)

    J_A = p["J_beam"] + p["m_load"] * p["r_3"] ** 2
    J_c = p["J_cyl"]
    M = J_A * dphi ** 2 + J_c * dtheta ** 2 + p["m_p"]
    V_over_v2 = J_A * dphi * ddphi + J_c * dtheta * ddtheta
    G = p["g"] * ((p["beam_moment"] + p["m_load"] * p["r_3"]) * math.cos(phi) * dphi
                  + p["cyl_moment"] * math.cos(theta) * dtheta)
    return {
        "phi": phi, "dphi": dphi, "ddphi": ddphi,
        "theta": theta, "dtheta": dtheta, "ddtheta": ddtheta,
        "M": M, "V_over_v2": V_over_v2, "G": G,
    }


def friction(v_p: float, dphi: float, p: Mapping[str, float]) -> float:
    stribeck = p["F_c"] + (p["F_s"] - p["F_c"]) * math.exp(-(v_p / p["v_s"]) ** 2)
    return stribeck * math.tanh(v_p / p["v_th"]) + p["sigma"] * v_p + p["b_pin"] * dphi ** 2 * v_p


def end_stop_force(x_p: float, v_p: float, p: Mapping[str, float]) -> float:
    """Force on the piston from the end stops (positive = extending); zero inside the stroke."""
    if x_p < 0.0:
        d, dd = -x_p, -v_p
        return max(0.0, p["k_stop"] * d + p["c_stop"] * dd)
    if x_p > p["stroke"]:
        d, dd = x_p - p["stroke"], v_p
        return -max(0.0, p["k_stop"] * d + p["c_stop"] * dd)
    return 0.0


# --------------------------------------------------------------------------------------------
# Equations of motion
# --------------------------------------------------------------------------------------------

P_ATM = 1.01325e5     # Pa, where air_fraction is measured
P_FLOOR = 1.0         # Pa, guard of the air law


def beta_eff(pressure: float, p: Mapping[str, float]) -> float:
    """Effective bulk modulus of oil with entrained air (plant.md "Entrained air and cavitation").

    beta_eff = beta (1 + a/q) / (1 + a beta / q^2), a = air_fraction p_atm, q = max(p, p_floor).
    """
    a = p["air_fraction"] * P_ATM
    q = max(pressure, P_FLOOR)
    return p["beta"] * (1.0 + a / q) / (1.0 + a * p["beta"] / (q * q))


def _chamber_caps(x_p: float, p_1: float, p_2: float, p: Mapping[str, float]) -> tuple[float, float]:
    C_1 = max(p["V_01"] + p["A_1"] * x_p, p["V_01"] / 10.0) / beta_eff(p_1, p)
    C_2 = max(p["V_02"] + p["A_2"] * (p["stroke"] - x_p), p["V_02"] / 10.0) / beta_eff(p_2, p)
    return C_1, C_2


def _evaluate(y: Sequence[float], i_v: float, p: Mapping[str, float]):
    p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p, x_p = (float(v) for v in y)
    k_PA, k_PB, k_BT, k_AT = conductances(i_v, p)
    p_P, p_R = port_pressures(p_1, p_2, Q_11, Q_12, i_v, p)
    r = p["dp_reg"]
    q_PA = k_PA * orifice(p_P - p_1, r)
    q_PB = k_PB * orifice(p_P - p_2, r)
    q_BT = k_BT * orifice(p_2 - p_R, r)
    q_AT = k_AT * orifice(p_1 - p_R, r)
    leak = p["C_pin"] * (p_1 - p_2)
    C_1, C_2 = _chamber_caps(x_p, p_1, p_2, p)
    mech = mechanism(x_p, p)
    F_p = p["A_1"] * p_1 - p["A_2"] * p_2
    F_fr = friction(v_p, mech["dphi"], p)
    F_stop = end_stop_force(x_p, v_p, p)
    dy = np.array([
        (q_PA - q_AT - leak - p["A_1"] * v_p) / C_1,
        (q_PB - q_BT + leak + p["A_2"] * v_p) / C_2,
        ((p["p_s"] - p_C11) / p["R_11"] - Q_11) / p["C_11"],
        (Q_12 - (p_C12 - p["p_T"]) / p["R_12"]) / p["C_12"],
        (p_C11 - p_P) / p["I_11"],
        (p_R - p_C12) / p["I_12"],
        (F_p - mech["V_over_v2"] * v_p * v_p - mech["G"] - F_fr + F_stop) / mech["M"],
        v_p,
    ])
    extra = {"p_P": p_P, "p_R": p_R, "F_p": F_p, "F_fr": F_fr, "phi": mech["phi"], "mech": mech}
    return dy, extra


def derivatives(t: float, y: Sequence[float], i_v: float, p: Mapping[str, float]) -> np.ndarray:
    """The 8 time derivatives in the spec's state order (t is unused: the plant is autonomous)."""
    return _evaluate(y, i_v, p)[0]


def outputs(y: Sequence[float], i_v: float, p: Mapping[str, float]) -> dict[str, float]:
    """The plant's outputs (names of the FMU interface) for state y and current i_v."""
    _, extra = _evaluate(y, i_v, p)
    out = {name: float(v) for name, v in zip(STATE_NAMES, y)}
    out.update(p_P=extra["p_P"], p_R=extra["p_R"], F_p=extra["F_p"], F_fr=extra["F_fr"],
               Q_s=(p["p_s"] - out["p_C11"]) / p["R_11"], Q_T=(out["p_C12"] - p["p_T"]) / p["R_12"],
               phi=extra["phi"], y_tip=p["r_3"] * math.sin(extra["phi"]),
               cavitating=bool(min(out["p_1"], out["p_2"]) < p["p_cavitation"]))
    return out


# --------------------------------------------------------------------------------------------
# Initialisation: static equilibrium at x_0
# --------------------------------------------------------------------------------------------

_EQ_SCALE = np.array([1e5, 1e5, 1e-6, 1e-6, 1e-5])      # bar, bar, ml/s, ml/s, 10 uA
_EQ_RES_SCALE = np.array([1e-9, 1e-9, 1e-9, 1e-9, 1e-3])  # flows (m^3/s), force (N)


def _equilibrium_residual(z: np.ndarray, G: float, p: Mapping[str, float]) -> np.ndarray:
    p_1, p_2, Q_11, Q_12, i = z * _EQ_SCALE
    p_P = p["p_s"] - p["R_11"] * Q_11
    p_R = p["p_T"] + p["R_12"] * Q_12
    k_PA, k_PB, k_BT, k_AT = conductances(i, p)
    r = p["dp_reg"]
    q_PA = k_PA * orifice(p_P - p_1, r)
    q_PB = k_PB * orifice(p_P - p_2, r)
    q_BT = k_BT * orifice(p_2 - p_R, r)
    q_AT = k_AT * orifice(p_1 - p_R, r)
    leak = p["C_pin"] * (p_1 - p_2)
    res = np.array([
        q_PA + q_PB - Q_11,                     # port P
        q_AT + q_BT - Q_12,                     # port T
        q_PA - q_AT - leak,                     # chamber 1 (v_p = 0)
        q_PB - q_BT + leak,                     # chamber 2
        p["A_1"] * p_1 - p["A_2"] * p_2 - G,    # force balance (friction and V vanish at rest)
    ])
    return res / _EQ_RES_SCALE


def equilibrium(p: Mapping[str, float] | None = None, x_0: float | None = None) -> dict:
    """Static equilibrium at x_0 (default: the parameter x_0) with v_p = 0.

    Returns p_1, p_2, Q (= Q_11 = Q_12), i_hold, the port/hose pressures and the 8-state vector.
    """
    p = params_with(p)
    x0 = p["x_0"] if x_0 is None else float(x_0)
    G = mechanism(x0, p)["G"]
    # Guess: force balance with the leakage bridge's mid pressures, tiny leakage flow.
    p_mid = 0.5 * (p["p_s"] + p["p_T"])
    p1_guess = (G + p["A_2"] * p_mid) / p["A_1"]
    z0 = np.array([p1_guess, p_mid, 2e-6, 2e-6, 0.0]) / _EQ_SCALE
    sol = root(_equilibrium_residual, z0, args=(G, p), method="hybr",
               options={"xtol": 1e-14, "maxfev": 20000})
    z = sol.x
    res = _equilibrium_residual(z, G, p)
    if not sol.success and np.max(np.abs(res)) > 1e-6:
        raise RuntimeError(f"equilibrium did not converge: {sol.message}; residual {res}")
    p_1, p_2, Q_11, Q_12, i_hold = z * _EQ_SCALE
    p_C11 = p["p_s"] - p["R_11"] * Q_11
    p_C12 = p["p_T"] + p["R_12"] * Q_12
    state = np.array([p_1, p_2, p_C11, p_C12, Q_11, Q_12, 0.0, x0])
    return {
        "p_1": p_1, "p_2": p_2, "Q": 0.5 * (Q_11 + Q_12), "Q_11": Q_11, "Q_12": Q_12,
        "i_hold": i_hold, "p_C11": p_C11, "p_C12": p_C12, "p_P": p_C11, "p_R": p_C12,
        "x_0": x0, "G": G, "state": state, "residual": res * _EQ_RES_SCALE,
    }


def initial_state(p: Mapping[str, float] | None = None) -> np.ndarray:
    return equilibrium(p)["state"]


# --------------------------------------------------------------------------------------------
# Simulation with a zero-order-hold current
# --------------------------------------------------------------------------------------------

def _zoh_samples(current: Callable[[float], float] | Sequence[float], t: np.ndarray) -> np.ndarray:
    if callable(current):
        return np.array([float(current(tk)) for tk in t])
    u = np.asarray(current, dtype=float).ravel()
    if u.size == t.size - 1:
        u = np.append(u, u[-1])
    if u.size != t.size:
        raise ValueError(f"need {t.size} (or {t.size - 1}) current samples, got {u.size}")
    return u


def simulate(current: Callable[[float], float] | Sequence[float], t_grid: Sequence[float],
             params: Mapping[str, float] | None = None, rtol: float = 1e-10,
             atol: float | Sequence[float] | None = None, y0: Sequence[float] | None = None,
             method: str = "Radau") -> dict[str, np.ndarray]:
    """Integrate the plant over the communication grid t_grid with a zero-order-hold current.

    ``current`` is either a function of time, sampled at each grid point, or the samples
    themselves (one per grid point, or one per step). Over [t_k, t_{k+1}] the current is held at
    its value at t_k, exactly as a co-simulation master does with fmi2SetReal + fmi2DoStep; the
    integrator restarts at every communication point.

    The initial state is the static equilibrium at x_0 unless ``y0`` is given.

    Returns a dict of arrays, one value per grid point: ``time``, the 8 states, ``i_v`` (the
    sample applied from that point on), ``p_P``, ``p_R``, ``F_p``, ``phi``, ``y_tip``,
    ``cavitating`` (algebraic outputs at t_k use the current held over the step ending at t_k,
    at t_0 the first sample), ``i_hold`` (scalar, from the equilibrium) and the solver counts
    ``nfev``, ``njev``, ``nlu``.
    """
    p = params_with(params)
    t = np.asarray(t_grid, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t_grid must be a strictly increasing 1-D grid with >= 2 points")
    u = _zoh_samples(current, t)
    eq = equilibrium(p)
    y = np.array(eq["state"] if y0 is None else y0, dtype=float)
    if atol is None:
        atol = rtol * STATE_NOMINAL
    Y = np.empty((t.size, 8))
    Y[0] = y
    nfev = njev = nlu = 0
    h_next = None
    for k in range(t.size - 1):
        span = t[k + 1] - t[k]
        first = None if h_next is None else min(h_next, span)
        sol = solve_ivp(derivatives, (t[k], t[k + 1]), y, method=method, rtol=rtol, atol=atol,
                        args=(u[k], p), first_step=first)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{t[k]}, {t[k + 1]}]: {sol.message}")
        y = sol.y[:, -1]
        Y[k + 1] = y
        nfev += sol.nfev
        njev += sol.njev
        nlu += sol.nlu
        if sol.t.size >= 3:
            h_next = sol.t[-2] - sol.t[-3]     # last full step (the final one may be clipped)
        elif sol.t.size == 2:
            h_next = sol.t[-1] - sol.t[-2]
    result: dict[str, np.ndarray] = {"time": t}
    for j, name in enumerate(STATE_NAMES):
        result[name] = Y[:, j].copy()
    result["i_v"] = u
    alg = {name: np.empty(t.size) for name in ("p_P", "p_R", "F_p", "F_fr", "Q_s", "Q_T", "phi", "y_tip")}
    for k in range(t.size):
        o = outputs(Y[k], u[max(k - 1, 0)], p)
        for name in alg:
            alg[name][k] = o[name]
    result.update(alg)
    result["cavitating"] = np.minimum(Y[:, 0], Y[:, 1]) < p["p_cavitation"]
    result["i_hold"] = eq["i_hold"]
    result["nfev"] = nfev
    result["njev"] = njev
    result["nlu"] = nlu
    return result
