"""Reference model of the electrohydraulic servo plant, straight from plant.md.

Everything is SI (pressures absolute, Pa). The state order is the spec's:

    y = [p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p, x_p]

The hydraulic actuator (valve bridge, port pressures, hoses, chambers with entrained air,
friction, end stops, its static equilibrium) is :mod:`hydraulic_actuator`, shared with the
Stewart platform's reference model; this module adds the 1-dof beam mechanism of plant.md
(eq. 16, reconstruction of Fig. 3) that the piston drives, the beam pin's friction, and the
plant's state vector, outputs, equilibrium and ZOH simulation. Everything is vectorised over
states (columns), so that the integrator evaluates its three Radau stages in one call.

This is a *reference*: it favours clarity and tight numerics over speed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from hydraulic_actuator import actuator as act
from hydraulic_actuator.actuator import (  # noqa: F401  (re-exported: the plant's physics)
    ACTUATOR_DEFAULTS,
    K1,
    beta_eff,
    clamp_current,
    conductances,
    end_stop_force,
    orifice,
    port_pressures,
)
from hydraulic_actuator.simulation import merged_params, zoh_inputs, zoh_integrate

STATE_NAMES = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")

#: Defaults of the beam mechanism, its pin friction, gravity and the initial position.
MECHANISM_DEFAULTS: dict[str, float] = {
    "r_1": 1.04,  # m, rod eye C = (r_1, -r_2) in beam coordinates
    "r_2": 0.08,  # m
    "r_3": 1.64,  # m, the load's distance along the beam
    "L_0": 0.55,  # m, pin-to-pin length at x_p = 0
    "J_beam": 11.93,  # kg m^2
    "J_cyl": 61.15,  # kg m^2
    "m_load": 60.0,  # kg
    "m_p": 5.0,  # kg
    "beam_moment": 10.91,  # kg m
    "cyl_moment": 0.0,  # kg m
    "b_pin": 1.44e-7,  # N m s, pin friction (b_pin phi'^2 v_p in F_fr)
    "g": 9.81,  # m/s^2
    "x_0": 0.10,  # m, initial piston position
}

#: Defaults of plant.md's parameter table (names exactly as in the contract): the actuator's
#: and the mechanism's.
DEFAULT_PARAMS: dict[str, float] = {**ACTUATOR_DEFAULTS, **MECHANISM_DEFAULTS}

#: Nominal magnitudes of the states, used to build the absolute tolerance (atol = rtol * nominal).
STATE_NOMINAL = np.array([1e6, 1e6, 1e6, 1e6, 1e-4, 1e-4, 1e-1, 1e-1])


def params_with(params: Mapping[str, float] | None = None, **overrides: float) -> dict[str, float]:
    """A full parameter dict: the defaults, updated by ``params`` and ``overrides``.

    Unknown names raise ``KeyError`` so that a typo cannot silently fall back to a default.
    """
    return merged_params(DEFAULT_PARAMS, params, overrides, "plant")


# --------------------------------------------------------------------------------------------
# Mechanism (eq. 16, reconstruction of Fig. 3)
# --------------------------------------------------------------------------------------------


def _geometry(p: Mapping[str, float]):
    c = (p["r_1"], -p["r_2"])
    b = (p["r_1"], -p["r_2"] - (p["L_0"] + 0.5 * p["stroke"]))
    return b, c


def mechanism(x_p, p: Mapping[str, float]) -> dict:
    """phi, theta and their first/second derivatives w.r.t. x_p, plus M, V/v_p^2 and G
    (x_p a float or an array).

    The derivatives are analytic (differentiating the law-of-cosines closed form); the tests
    check them against finite differences of ``phi`` and ``theta``.
    """
    (bx, by), (cx, cy) = _geometry(p)
    nb = math.hypot(bx, by)
    nc = math.hypot(cx, cy)
    bc = nb * nc
    L = p["L_0"] + x_p
    u = (nb * nb + nc * nc - L * L) / (2.0 * bc)  # cos of the angle between b and C
    w = np.sqrt(1.0 - u * u)  # its sine (> 0 inside the stroke)
    phi = math.atan2(by, bx) - math.atan2(cy, cx) + np.arccos(u)
    # d(acos u)/dL = -u'/w with u' = -L/bc
    dphi = L / (bc * w)
    # w' = -u u'/w = u L /(bc w);  phi'' = (w - L w') / (bc w^2)
    ddphi = (1.0 / w - L * L * u / (bc * w**3)) / bc

    cphi, sphi = np.cos(phi), np.sin(phi)
    Cx = cphi * cx - sphi * cy
    Cy = sphi * cx + cphi * cy
    dx, dy = Cx - bx, Cy - by
    theta = np.arctan2(dy, dx)
    # dC/dphi = (-Cy, Cx); d2C/dphi2 = (-Cx, -Cy)
    dx1, dy1 = -Cy * dphi, Cx * dphi
    dx2 = -Cy * ddphi - Cx * dphi * dphi
    dy2 = Cx * ddphi - Cy * dphi * dphi
    n2 = dx * dx + dy * dy
    num = dx * dy1 - dy * dx1
    dtheta = num / n2
    dnum = dx * dy2 - dy * dx2  # (dx' dy' - dy' dx' cancels)
    dn2 = 2.0 * (dx * dx1 + dy * dy1)
    ddtheta = (dnum * n2 - num * dn2) / (n2 * n2)

    J_A = p["J_beam"] + p["m_load"] * p["r_3"] ** 2
    J_c = p["J_cyl"]
    M = J_A * dphi**2 + J_c * dtheta**2 + p["m_p"]
    V_over_v2 = J_A * dphi * ddphi + J_c * dtheta * ddtheta
    G = p["g"] * (
        (p["beam_moment"] + p["m_load"] * p["r_3"]) * np.cos(phi) * dphi
        + p["cyl_moment"] * np.cos(theta) * dtheta
    )
    return {
        "phi": phi,
        "dphi": dphi,
        "ddphi": ddphi,
        "theta": theta,
        "dtheta": dtheta,
        "ddtheta": ddtheta,
        "M": M,
        "V_over_v2": V_over_v2,
        "G": G,
    }


def _pin_viscous(dphi, p: Mapping[str, float]):
    """The beam pin's friction b_pin phi'^2 v_p, as an extra viscous coefficient on the piston."""
    return p["b_pin"] * dphi**2


def friction(v_p, dphi, p: Mapping[str, float]):
    """F_fr(v_p) = [F_c + (F_s - F_c) exp(-(v_p/v_s)^2)] tanh(v_p/v_th) + sigma v_p
    + b_pin phi'^2 v_p: the actuator's friction plus the beam pin's."""
    return act.friction(v_p, p, _pin_viscous(dphi, p))


# --------------------------------------------------------------------------------------------
# Equations of motion
# --------------------------------------------------------------------------------------------


def _valve(i_v, p: Mapping[str, float]):
    """:func:`hydraulic_actuator.port_conductances` for a current (or one current per state
    column), shaped to broadcast against rows of states."""
    return act.port_conductances(np.reshape(np.asarray(i_v, dtype=float), -1), p)


def _evaluate(y: np.ndarray, valve, p: Mapping[str, float]):
    """dy/dt for states y of shape (8, m) and the valve of :func:`_valve`; the port pressures
    and the mechanism's quantities (arrays of m)."""
    p_1, p_2, p_C11, p_C12, Q_11, Q_12, v_p, x_p = y
    mech = mechanism(x_p, p)
    hydraulic, p_P, p_R, force = act.rates(
        x_p,
        v_p,
        p_1,
        p_2,
        p_C11,
        p_C12,
        Q_11,
        Q_12,
        valve,
        p,
        viscous=_pin_viscous(mech["dphi"], p),
    )
    dy = np.empty(y.shape)
    dy[:6] = hydraulic
    dy[6] = (force - mech["V_over_v2"] * v_p * v_p - mech["G"]) / mech["M"]
    dy[7] = v_p
    return dy, {"p_P": p_P, "p_R": p_R, "mech": mech}


def _held(t: float, y: np.ndarray, valve, p: Mapping[str, float]) -> np.ndarray:
    """The right-hand side over a communication step: the valve's conductances are those of
    the held current, computed once for the step."""
    return _evaluate(y, valve, p)[0]


def derivatives(t: float, y: Sequence[float], i_v: float, p: Mapping[str, float]) -> np.ndarray:
    """The 8 time derivatives in the spec's state order (t is unused: the plant is autonomous);
    y one state (8,) or states as columns (8, m)."""
    y = np.asarray(y, dtype=float)
    single = y.ndim == 1
    dy = _evaluate(y[:, None] if single else y, _valve(i_v, p), p)[0]
    return dy[:, 0] if single else dy


_ALGEBRAIC = ("p_P", "p_R", "F_p", "F_fr", "Q_s", "Q_T", "phi", "y_tip")


def _algebraic(y: np.ndarray, i_v, p: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The algebraic outputs of states y (8, m) under currents i_v (one, or one per column)."""
    _, extra = _evaluate(y, _valve(i_v, p), p)
    p_1, p_2, p_C11, p_C12, _, _, v_p, _ = y
    phi = extra["mech"]["phi"]
    return {
        "p_P": extra["p_P"],
        "p_R": extra["p_R"],
        "F_p": p["A_1"] * p_1 - p["A_2"] * p_2,
        "F_fr": friction(v_p, extra["mech"]["dphi"], p),
        "Q_s": (p["p_s"] - p_C11) / p["R_11"],
        "Q_T": (p_C12 - p["p_T"]) / p["R_12"],
        "phi": phi,
        "y_tip": p["r_3"] * np.sin(phi),
    }


def outputs(y: Sequence[float], i_v: float, p: Mapping[str, float]) -> dict[str, float]:
    """The plant's outputs (names of the FMU interface) for state y and current i_v."""
    y = np.asarray(y, dtype=float)
    out = {name: float(v) for name, v in zip(STATE_NAMES, y)}
    out.update({name: float(v[0]) for name, v in _algebraic(y[:, None], i_v, p).items()})
    out["cavitating"] = bool(min(out["p_1"], out["p_2"]) < p["p_cavitation"])
    return out


# --------------------------------------------------------------------------------------------
# Initialisation: static equilibrium at x_0
# --------------------------------------------------------------------------------------------


def equilibrium(p: Mapping[str, float] | None = None, x_0: float | None = None) -> dict:
    """Static equilibrium at x_0 (default: the parameter x_0) with v_p = 0: the actuator's
    (:func:`hydraulic_actuator.static_equilibrium`) carrying the mechanism's gravity term
    G(x_0) (friction and V vanish at rest).

    Returns p_1, p_2, Q (= Q_11 = Q_12), i_hold, the port/hose pressures and the 8-state vector.
    """
    p = params_with(p)
    x0 = p["x_0"] if x_0 is None else float(x_0)
    G = float(mechanism(x0, p)["G"])
    e = act.static_equilibrium(G, p)
    state = np.array([e["p_1"], e["p_2"], e["p_C11"], e["p_C12"], e["Q_11"], e["Q_12"], 0.0, x0])
    return {
        "p_1": e["p_1"],
        "p_2": e["p_2"],
        "Q": e["Q"],
        "Q_11": e["Q_11"],
        "Q_12": e["Q_12"],
        "i_hold": e["i_hold"],
        "p_C11": e["p_C11"],
        "p_C12": e["p_C12"],
        "p_P": e["p_C11"],
        "p_R": e["p_C12"],
        "x_0": x0,
        "G": G,
        "state": state,
        "residual": e["residual"],
    }


def initial_state(p: Mapping[str, float] | None = None) -> np.ndarray:
    return equilibrium(p)["state"]


# --------------------------------------------------------------------------------------------
# Simulation with a zero-order-hold current
# --------------------------------------------------------------------------------------------


def simulate(
    current: Callable[[float], float] | Sequence[float] | float,
    t_grid: Sequence[float],
    params: Mapping[str, float] | None = None,
    rtol: float = 1e-10,
    atol: float | Sequence[float] | None = None,
    y0: Sequence[float] | None = None,
    method: str = "Radau",
) -> dict[str, np.ndarray]:
    """Integrate the plant over the communication grid t_grid with a zero-order-hold current.

    ``current`` is either a function of time, sampled at each grid point, or the samples
    themselves (one per grid point, or one per step), or a constant. Over [t_k, t_{k+1}] the
    current is held at its value at t_k, exactly as a co-simulation master does with
    fmi2SetReal + fmi2DoStep; the integrator restarts at every communication point
    (:func:`hydraulic_actuator.zoh_integrate`; ``method`` "Radau" is scipy's Radau IIA with
    the three stages evaluated in one call, "scipy-Radau" scipy's own, or another solve_ivp
    method).

    The initial state is the static equilibrium at x_0 unless ``y0`` is given.

    Returns a dict of arrays, one value per grid point: ``time``, the 8 states, ``i_v`` (the
    sample applied from that point on), ``p_P``, ``p_R``, ``F_p``, ``F_fr``, ``Q_s``, ``Q_T``,
    ``phi``, ``y_tip``, ``cavitating`` (algebraic outputs at t_k use the current held over the
    step ending at t_k, at t_0 the first sample), ``i_hold`` (scalar, from the equilibrium) and
    the solver counts ``nfev``, ``njev``, ``nlu``.
    """
    p = params_with(params)
    t, u = zoh_inputs(current, t_grid)
    eq = equilibrium(p)
    y = eq["state"] if y0 is None else y0
    if atol is None:
        atol = rtol * STATE_NOMINAL
    Y, counts = zoh_integrate(_held, t, y, lambda k: (_valve(u[k], p), p), rtol, atol, method)
    result: dict[str, np.ndarray] = {"time": t}
    for j, name in enumerate(STATE_NAMES):
        result[name] = Y[:, j].copy()
    result["i_v"] = u
    # all grid points in one batch, each under the current held over the step ending there
    result.update(_algebraic(Y.T.copy(), np.concatenate([u[:1], u[:-1]]), p))
    result["cavitating"] = np.minimum(Y[:, 0], Y[:, 1]) < p["p_cavitation"]
    result["i_hold"] = eq["i_hold"]
    result.update(counts)
    return result
