"""The hydraulic actuator of plant.md: one valve-controlled cylinder with its two hoses.

Four-orifice servovalve bridge with leakage (conductances, regularised orifice law, the two
algebraic port pressures), supply and return R-I-C hoses, two chambers whose bulk modulus
includes entrained air, cylinder leakage, friction and end stops. Its six states are

    p_1, p_2, p_C11, p_C12, Q_11, Q_12

(chamber pressures, hose-end pressures at the supply and return, hose flows). :func:`rates`
gives their time derivatives for a piston position x and velocity v and returns the force the
actuator puts on what it drives; :func:`static_equilibrium` holds it at rest carrying a given
force. The mechanism (the 1-dof beam of ``servo_reference``, a leg of ``stewart_reference``'s
platform) is not part of it: it hands in x and v and takes the force back. The beam's pin
friction b_pin phi'(x)^2 v enters as an extra viscous coefficient (``viscous``); a leg has none.

Functions take floats or numpy arrays and broadcast, so that one call serves one actuator, the
six legs, or a batch of states. SI units, pressures absolute.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy.optimize import root

#: Defaults of the actuator's parameters (names and values of plant.md's parameter table).
ACTUATOR_DEFAULTS: dict[str, float] = {
    "p_s": 110e5,  # Pa, supply pressure (absolute)
    "p_T": 1e5,  # Pa, tank pressure
    "A_1": 6.41e-4,  # m^2, cap-side piston area
    "A_2": 2.56e-4,  # m^2, rod-side annulus area
    "stroke": 0.30,  # m
    "V_01": 2e-5,  # m^3, dead volume of chamber 1
    "V_02": 2e-5,  # m^3, dead volume of chamber 2
    "beta": 1.4e9,  # Pa, bulk modulus of air-free oil
    "air_fraction": 1e-4,  # 1, entrained air volume fraction at p_atm
    "p_cavitation": 0.3e5,  # Pa, threshold of the cavitation flag
    "C_pin": 1e-13,  # m^3/(s Pa), cylinder (piston) leakage
    "R_11": 6.57e8,  # N s/m^5, supply hose resistance
    "R_12": 6.57e8,  # N s/m^5, return hose resistance
    "I_11": 3.75e7,  # kg/m^4, supply hose inertance
    "I_12": 3.75e7,  # kg/m^4, return hose inertance
    "C_11": 1.072e-12,  # m^5/N, supply hose capacitance
    "C_12": 1.072e-12,  # m^5/N, return hose capacitance
    "Q_N": 38e-3 / 60.0,  # m^3/s, rated flow (38 l/min)
    "dp_N": 35e5,  # Pa, rated pressure drop per land
    "i_N": 0.015,  # A, rated current (the current is clamped to +-i_N)
    "K_0": 1.0e-9,  # m^3/(s sqrt(Pa)), leakage conductance of a closed orifice
    "dp_reg": 1e4,  # Pa, regularisation of the orifice law
    "F_c": 50.0,  # N, Coulomb friction
    "F_s": 80.0,  # N, static friction
    "v_s": 0.01,  # m/s, Stribeck velocity
    "sigma": 300.0,  # N s/m, viscous friction
    "v_th": 1e-3,  # m/s, tanh smoothing velocity
    "k_stop": 1e8,  # N/m, end-stop stiffness
    "c_stop": 1e5,  # N s/m, end-stop damping
}

#: Atmospheric pressure of the entrained-air law (where air_fraction is measured), Pa.
P_ATM = 1.01325e5
#: Pressure floor of the entrained-air law (a guard only), Pa.
P_FLOOR = 1.0


# --------------------------------------------------------------------------------------------
# Entrained air, chambers
# --------------------------------------------------------------------------------------------


def beta_eff(
    pressure,
    beta: float | Mapping[str, float],
    air_fraction: float | None = None,
    p_floor: float = P_FLOOR,
):
    """Effective bulk modulus of oil with entrained air (isothermal; plant.md "Entrained air
    and cavitation"):

        beta_eff(p) = beta (1 + a/p~) / (1 + a beta / p~^2),   a = air_fraction p_atm,
        p~ = max(p, p_floor).

    Called as ``beta_eff(p, beta, air_fraction)`` or ``beta_eff(p, params)`` (a parameter
    mapping with ``beta`` and ``air_fraction``). air_fraction = 0 gives beta exactly; as
    p -> 0, beta_eff -> p (for p << a).
    """
    if isinstance(beta, Mapping):
        beta, air_fraction = beta["beta"], beta["air_fraction"]
    pt = np.maximum(pressure, p_floor)
    a = air_fraction * P_ATM
    return beta * (1.0 + a / pt) / (1.0 + a * beta / (pt * pt))


def chamber_capacitances(x, p_1, p_2, p: Mapping[str, float]):
    """C_1 = max(V_01 + A_1 x, V_01/10) / beta_eff(p_1), C_2 likewise with the rod side
    (V_02 + A_2 (stroke - x)); x the piston position (0 = fully retracted)."""
    V1 = np.maximum(p["V_01"] + p["A_1"] * x, p["V_01"] / 10.0)
    V2 = np.maximum(p["V_02"] + p["A_2"] * (p["stroke"] - x), p["V_02"] / 10.0)
    return (
        V1 / beta_eff(p_1, p["beta"], p["air_fraction"]),
        V2 / beta_eff(p_2, p["beta"], p["air_fraction"]),
    )


# --------------------------------------------------------------------------------------------
# Servovalve
# --------------------------------------------------------------------------------------------


def K1(p: Mapping[str, float]) -> float:
    """Servovalve gain K_1 = Q_N / (i_N sqrt(dp_N)), m^3/(s A sqrt(Pa))."""
    return p["Q_N"] / (p["i_N"] * math.sqrt(p["dp_N"]))


def clamp_current(i_v, p: Mapping[str, float]):
    """The valve current clamped to +-i_N."""
    return np.clip(i_v, -p["i_N"], p["i_N"])


def conductances(i_v, p: Mapping[str, float]):
    """(k_PA, k_PB, k_BT, k_AT) for currents i_v (float or array), the current clamped to +-i_N.

    i >= 0: P->A and B->T open (K_1 i + K_0), the others K_0; i < 0 the other pair opens.
    """
    i = clamp_current(np.asarray(i_v, dtype=float), p)
    k0 = p["K_0"]
    kopen = K1(p) * np.abs(i) + k0
    pos = i >= 0.0
    k_PA = np.where(pos, kopen, k0)[()]  # [()]: a float for a float current
    k_PB = np.where(pos, k0, kopen)[()]
    return k_PA, k_PB, k_PA.copy(), k_PB.copy()


def port_conductances(i_v, p: Mapping[str, float]):
    """The conductances arranged for the two port solves of :func:`rates`: (ka, kb), each with
    a leading axis of two rows, port P (k_PA, k_PB) and return port T' (k_AT, k_BT), so that
    row r is ka[r] s(x - p_1) + kb[r] s(x - p_2) = (Q_11, -Q_12)[r]. They are constant while
    the current is held (over a communication step), so a model computes them once per step.
    For the six legs pass i_v as a (6, 1) column to broadcast against (6, m) states."""
    k_PA, k_PB, k_BT, k_AT = conductances(i_v, p)
    return np.stack([k_PA, k_AT]), np.stack([k_PB, k_BT])


def orifice(dp, dp_reg: float | Mapping[str, float]):
    """Regularised signed square root s(dp) = dp / (dp^2 + dp_reg^2)^(1/4).

    ``dp_reg``: the regularisation pressure, or a parameter mapping holding it."""
    r = dp_reg["dp_reg"] if isinstance(dp_reg, Mapping) else dp_reg
    return dp / (dp * dp + r * r) ** 0.25


def orifice_slope(dp, dp_reg: float):
    """ds/d(dp) = (dp^2/2 + dp_reg^2) / (dp^2 + dp_reg^2)^(5/4) > 0."""
    q = dp * dp + dp_reg * dp_reg
    return (0.5 * dp * dp + dp_reg * dp_reg) / q**1.25


def sqrt_law_node(Q, ka, pa, kb, pb):
    """Closed-form root of ka g(x - pa) + kb g(x - pb) = Q for the *unregularised* law
    g(d) = sign(d) sqrt|d|: the starting point of :func:`bridge_node_flows`.

    With the nodes ordered p_h >= p_l (conductances k_h, k_l, gap D = p_h - p_l) the root lies
    above p_h if Q >= k_l sqrt(D), below p_l if Q <= -k_h sqrt(D), else in between; in each
    case squaring twice leaves a quadratic in s = sqrt|x - node|:

        above:   k_h s + k_l sqrt(s^2 + D) = Q,   x = p_h + s^2
        below:   k_l s + k_h sqrt(s^2 + D) = -Q,  x = p_l - s^2
        between: k_l sqrt(D - s^2) = Q + k_h s,   x = p_h - s^2
    """
    ahi = pa >= pb
    ph = np.maximum(pa, pb)
    pl = np.minimum(pa, pb)
    kh = np.where(ahi, ka, kb)
    kl = np.where(ahi, kb, ka)
    gap = ph - pl
    kh2 = kh * kh
    kl2 = kl * kl
    Q2 = Q * Q
    dk = (kh2 - kl2) * gap
    with np.errstate(all="ignore"):  # the branches not taken may be 0/0
        sA = (Q2 - kl2 * gap) / (Q * kh + kl * np.sqrt(np.abs(Q2 + dk)))
        sC = (Q2 - kh2 * gap) / (kh * np.sqrt(np.abs(Q2 - dk)) - Q * kl)
        sB = (kl * np.sqrt(np.abs((kh2 + kl2) * gap - Q2)) - Q * kh) / (kh2 + kl2)
        sq = np.sqrt(gap)
        return np.where(
            Q >= kl * sq, ph + sA * sA, np.where(Q <= -kh * sq, pl - sC * sC, ph - sB * sB)
        )


def _bridge_node_safeguarded(Q, ka, pa, kb, pb, dp_reg: float, max_iter: int = 300):
    """Bracketed Newton (bisection whenever the Newton point leaves the bracket): the slow,
    always-convergent fallback of :func:`bridge_node_flows`."""
    r = dp_reg
    D = 2.0 * np.maximum(r, np.sqrt(2.0) * (Q / (ka + kb)) ** 2) + 1.0
    lo = np.minimum(pa, pb) - D
    hi = np.maximum(pa, pb) + D
    x = 0.5 * (lo + hi)
    scale = 1e-15 * (np.abs(pa) + np.abs(pb) + D)
    done = False
    for _ in range(max_iter):
        da = x - pa
        db = x - pb
        f = ka * orifice(da, r) + kb * orifice(db, r) - Q
        df = ka * orifice_slope(da, r) + kb * orifice_slope(db, r)
        neg = f < 0.0
        lo = np.where(neg, x, lo)
        hi = np.where(neg, hi, x)
        xn = x - f / df
        xn = np.where((xn >= lo) & (xn <= hi), xn, 0.5 * (lo + hi))
        step = np.abs(xn - x)
        x = np.where(f == 0.0, x, xn)
        if done:
            return x
        done = bool(np.all((step <= scale) | (f == 0.0)))
    raise RuntimeError("valve port pressure solve did not converge")


def bridge_node_flows(Q, ka, pa, kb, pb, dp_reg: float, max_iter: int = 30):
    """The root x of ka s(x - pa) + kb s(x - pb) = Q, elementwise (arrays broadcast), and the
    two orifice flows (ka s(x - pa), kb s(x - pb)) at that root.

    The left side is strictly increasing in x, so the root is unique; it lies in
    [min(pa, pb) - D, max(pa, pb) + D] with D = 2 max(dp_reg, sqrt(2) (Q/(ka+kb))^2) + 1
    (for |d| >= dp_reg, s(d) >= sqrt(|d|)/2^(1/4)). Newton's method starts from the exact root
    of the unregularised square-root law (:func:`sqrt_law_node`), which differs from the
    regularised root only where a pressure drop is of the order of dp_reg. It stops when every
    Newton step is below 1e-15 of the pressure scale (|pa| + |pb| + |x| + dp_reg, a few ulp:
    converged to round-off), typically after 2-4 evaluations. As the slope of the left side is
    bounded by (ka + kb)/sqrt(dp_reg), a step that small means a residual at round-off, and the
    root is unique. Elements that do not converge in ``max_iter`` evaluations are re-solved by a
    bracketed Newton-bisection iteration.
    """
    r2 = dp_reg * dp_reg
    x = sqrt_law_node(Q, ka, pa, kb, pb)
    # same-shape operands make numpy's elementwise loops faster than broadcasting ones
    zero = np.zeros(x.shape)
    Q, ka, pa, kb, pb = (v if np.shape(v) == x.shape else v + zero for v in (Q, ka, pa, kb, pb))
    scale = 1e-15 * (np.abs(pa) + np.abs(pb) + np.abs(x) + dp_reg)
    converged = False
    with np.errstate(all="ignore"):
        for _ in range(max_iter):
            da = x - pa
            db = x - pb
            da2 = da * da
            db2 = db * db
            qa = da2 + r2
            qb = db2 + r2
            ta = ka * qa**-0.25
            tb = kb * qb**-0.25
            fa = ta * da
            fb = tb * db
            df = ta * (1.0 - 0.5 * da2 / qa) + tb * (1.0 - 0.5 * db2 / qb)
            step = (fa + fb - Q) / df
            if (abs(step) <= scale).all():
                converged = True
                break
            x = x - step
    if not converged:
        # A converged step means the root: |f| <= |step| max(df) and df <= (ka + kb)/sqrt(dp_reg).
        bad = ~(np.abs(step) <= scale)  # also catches NaN
        x = x.copy()
        x[bad] = _bridge_node_safeguarded(Q[bad], ka[bad], pa[bad], kb[bad], pb[bad], dp_reg)
        fa = ka * orifice(x - pa, dp_reg)
        fb = kb * orifice(x - pb, dp_reg)
    return x, fa, fb


def bridge_node(Q, ka, pa, kb, pb, dp_reg: float):
    """The root x of ka s(x - pa) + kb s(x - pb) = Q (see :func:`bridge_node_flows`)."""
    return bridge_node_flows(Q, ka, pa, kb, pb, dp_reg)[0]


def _solve_ports(p_1, p_2, Q_11, Q_12, valve, p: Mapping[str, float]):
    """Both ports in one vectorised solve (s is odd, so the return port's
    Q_12 = k_AT s(p_1 - p_T') + k_BT s(p_2 - p_T') is k_AT s(x - p_1) + k_BT s(x - p_2) = -Q_12):
    the port pressures (p_P, p_T') and the flows ((q_PA, -q_AT), (q_PB, -q_BT))."""
    if np.shape(Q_11) != np.shape(Q_12):
        Q_11, Q_12 = np.broadcast_arrays(Q_11, Q_12)
    ka, kb = valve
    Q = np.array([Q_11, Q_12], dtype=float)  # row 0 port P, row 1 return port T'
    Q[1] = -Q[1]
    return bridge_node_flows(Q, ka, p_1, kb, p_2, p["dp_reg"])


def port_pressures(p_1, p_2, Q_11, Q_12, i_v, p: Mapping[str, float]):
    """The valve's algebraic port pressures (p_P, p_T') for chamber pressures and hose flows:

        Q_11 = k_PA s(p_P - p_1) + k_PB s(p_P - p_2)
        Q_12 = k_AT s(p_1 - p_T') + k_BT s(p_2 - p_T')

    solved to round-off (:func:`bridge_node_flows`); arrays broadcast.
    """
    x = _solve_ports(p_1, p_2, Q_11, Q_12, port_conductances(i_v, p), p)[0]
    return x[0], x[1]


# --------------------------------------------------------------------------------------------
# Friction, end stops
# --------------------------------------------------------------------------------------------


def friction(v, p: Mapping[str, float], viscous=0.0):
    """F_fr(v) = [F_c + (F_s - F_c) exp(-(v/v_s)^2)] tanh(v/v_th) + sigma v + viscous v.

    ``viscous``: an extra viscous coefficient from the mechanism, N s/m (the 1-dof beam's pin
    friction b_pin phi'(x)^2; 0 for a platform leg)."""
    v = np.asarray(v, dtype=float)
    stribeck = p["F_c"] + (p["F_s"] - p["F_c"]) * np.exp(-((v / p["v_s"]) ** 2))
    return stribeck * np.tanh(v / p["v_th"]) + p["sigma"] * v + viscous * v


def end_stop_force(x, v, p: Mapping[str, float]):
    """End-stop force on the piston (positive extending): max(0, k d + c d_dot) pushing back
    inside, d the penetration below 0 or above the stroke; zero inside the stroke (the stop
    never pulls, also when the piston leaves it fast)."""
    x = np.asarray(x, dtype=float)
    v = np.asarray(v, dtype=float)
    below = np.maximum(0.0, p["k_stop"] * (-x) + p["c_stop"] * (-v))
    above = np.maximum(0.0, p["k_stop"] * (x - p["stroke"]) + p["c_stop"] * v)
    return (np.where(x < 0.0, below, 0.0) - np.where(x > p["stroke"], above, 0.0))[()]


# --------------------------------------------------------------------------------------------
# The six hydraulic rates and the force
# --------------------------------------------------------------------------------------------


def rates(x, v, p_1, p_2, p_C11, p_C12, Q_11, Q_12, valve, p: Mapping[str, float], viscous=0.0):
    """Time derivatives of the actuator's six hydraulic states (arrays broadcast):

        dp_1/dt   = (q_PA - q_AT - C_pin (p_1 - p_2) - A_1 v) / C_1
        dp_2/dt   = (q_PB - q_BT + C_pin (p_1 - p_2) + A_2 v) / C_2
        dp_C11/dt = ((p_s - p_C11)/R_11 - Q_11) / C_11
        dp_C12/dt = (Q_12 - (p_C12 - p_T)/R_12) / C_12
        dQ_11/dt  = (p_C11 - p_P) / I_11
        dQ_12/dt  = (p_T' - p_C12) / I_12

    with the orifice flows q at the port pressures p_P, p_T' (:func:`port_pressures`) and the
    chamber capacitances C_1, C_2 at piston position x (:func:`chamber_capacitances`).
    ``valve``: :func:`port_conductances` of the held current. ``viscous``: see :func:`friction`.

    Returns ((dp_1, dp_2, dp_C11, dp_C12, dQ_11, dQ_12), p_P, p_T', force), force being
    A_1 p_1 - A_2 p_2 - F_fr(v) + F_stop(x, v), what the piston rod puts on the mechanism
    (positive extending).
    """
    (p_P, p_R), (q_PA, mq_AT), (q_PB, mq_BT) = _solve_ports(p_1, p_2, Q_11, Q_12, valve, p)
    leak = p["C_pin"] * (p_1 - p_2)
    C_1, C_2 = chamber_capacitances(x, p_1, p_2, p)
    A_1, A_2 = p["A_1"], p["A_2"]
    dstates = (
        (q_PA + mq_AT - leak - A_1 * v) / C_1,
        (q_PB + mq_BT + leak + A_2 * v) / C_2,
        ((p["p_s"] - p_C11) / p["R_11"] - Q_11) / p["C_11"],
        (Q_12 - (p_C12 - p["p_T"]) / p["R_12"]) / p["C_12"],
        (p_C11 - p_P) / p["I_11"],
        (p_R - p_C12) / p["I_12"],
    )
    force = A_1 * p_1 - A_2 * p_2 - friction(v, p, viscous)
    x = np.asarray(x)
    if x.min() < 0.0 or x.max() > p["stroke"]:  # the stops act only outside
        force = force + end_stop_force(x, v, p)
    return dstates, p_P, p_R, force


# --------------------------------------------------------------------------------------------
# Static equilibrium carrying a force
# --------------------------------------------------------------------------------------------

_EQ_SCALE = np.array([1e5, 1e5, 1e-6, 1e-6, 1e-5])  # bar, bar, ml/s, ml/s, 10 uA
_EQ_RES_SCALE = np.array([1e-9, 1e-9, 1e-9, 1e-9, 1e-3])  # m^3/s (flows), N (force)


def _equilibrium_residual(z, force, p):
    p_1, p_2, Q_11, Q_12, i = z * _EQ_SCALE
    p_P = p["p_s"] - p["R_11"] * Q_11  # dp_C11/dt = 0 and dQ_11/dt = 0
    p_R = p["p_T"] + p["R_12"] * Q_12  # dp_C12/dt = 0 and dQ_12/dt = 0
    k_PA, k_PB, k_BT, k_AT = conductances(i, p)
    r = p["dp_reg"]
    q_PA = k_PA * orifice(p_P - p_1, r)
    q_PB = k_PB * orifice(p_P - p_2, r)
    q_BT = k_BT * orifice(p_2 - p_R, r)
    q_AT = k_AT * orifice(p_1 - p_R, r)
    leak = p["C_pin"] * (p_1 - p_2)
    res = np.array(
        [
            q_PA + q_PB - Q_11,  # port P
            q_AT + q_BT - Q_12,  # port T
            q_PA - q_AT - leak,  # chamber 1 at rest
            q_PB - q_BT + leak,  # chamber 2 at rest
            p["A_1"] * p_1 - p["A_2"] * p_2 - force,  # force balance (no friction at rest)
        ],
        dtype=float,
    )
    return res / _EQ_RES_SCALE


def static_equilibrium(force: float, p: Mapping[str, float]) -> dict[str, float]:
    """Static equilibrium of the actuator at rest (v = 0, inside the stroke) carrying ``force``
    (A_1 p_1 - A_2 p_2 = force): the five unknowns p_1, p_2, Q_11, Q_12 and the hold current
    i_hold solve the two port equations, the two chamber flow balances and the force balance,
    with the hoses at steady state (p_C11 = p_s - R_11 Q_11 = p_P, p_C12 = p_T + R_12 Q_12 =
    p_T'); then Q_11 = Q_12 = Q, the leakage flow through the bridge and the piston.

    Returns p_1, p_2, Q_11, Q_12, Q, i_hold, p_C11, p_C12, force and the residual (flows in
    m^3/s, force in N). Raises RuntimeError when the solve does not converge (flows to
    1e-18 m^3/s, 1e-9 of the leakage flow; force to 1 uN) or |i_hold| > i_N.
    """
    p_mid = 0.5 * (p["p_s"] + p["p_T"])
    guess = np.array([(force + p["A_2"] * p_mid) / p["A_1"], p_mid, 2e-6, 2e-6, 0.0])
    sol = root(
        _equilibrium_residual,
        guess / _EQ_SCALE,
        args=(float(force), p),
        method="hybr",
        options={"xtol": 1e-15, "maxfev": 20000},
    )
    z = sol.x
    res = _equilibrium_residual(z, force, p) * _EQ_RES_SCALE
    if not (np.all(np.abs(res[:4]) < 1e-18) and abs(res[4]) < 1e-6):
        raise RuntimeError(f"actuator equilibrium did not converge ({sol.message}); residual {res}")
    p_1, p_2, Q_11, Q_12, i_hold = z * _EQ_SCALE
    if abs(i_hold) > p["i_N"]:
        raise RuntimeError(f"force {force:.6g} N needs |i_hold| > i_N")
    return {
        "p_1": p_1,
        "p_2": p_2,
        "Q_11": Q_11,
        "Q_12": Q_12,
        "Q": 0.5 * (Q_11 + Q_12),
        "i_hold": i_hold,
        "p_C11": p["p_s"] - p["R_11"] * Q_11,
        "p_C12": p["p_T"] + p["R_12"] * Q_12,
        "force": float(force),
        "residual": res,
    }
