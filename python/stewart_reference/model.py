"""The electrohydraulic Stewart-Gough platform: statics, right-hand side, ZOH simulation.

State vector (49 entries, SI)
-----------------------------
====== ======================================================================================
index  meaning
====== ======================================================================================
0:3    absolute position (x, y, z) of the platform's centre of mass in the base frame, m
       (the pose outputs subtract the home position (0, 0, z_home))
3:7    attitude quaternion q = (q_w, q_x, q_y, q_z), Hamilton convention, rotating platform-
       frame vectors into the base frame: R(q) v = q (x) (0, v) (x) q*; R is computed from q/|q|
7:10   velocity v of the centre of mass, base frame, m/s
10:13  angular velocity omega, base frame, rad/s
13:49  hydraulics, leg-major: index 13 + 6 (k - 1) + j for leg k = 1..6 and
       j = 0..5 -> p_1, p_2, p_C11, p_C12 (Pa), Q_11, Q_12 (m^3/s)
====== ======================================================================================

Equations: p_dot = v; q_dot = 1/2 (0, omega) (x) q (keeps |q| constant); m_pl v_dot =
sum f_k n_k - m_pl g z; I_w omega_dot + omega x I_w omega = sum (R b_k) x f_k n_k with
I_w = R I_b R^T; per leg the servo's actuator (:func:`hydraulic_actuator.rates`) with the
leg's extension x_k as the piston position, its rate x_dot_k = (J t)_k as the piston velocity
and f_k = A_1 p_1 - A_2 p_2 - F_fr(x_dot_k) + F_stop(x_k, x_dot_k) as the leg force.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from hydraulic_actuator import actuator as act
from hydraulic_actuator.simulation import zoh_inputs, zoh_integrate

from .kinematics import (
    R_to_euler,
    base_joints,
    euler_to_quat,
    inverse_kinematics,
    jacobian_of_legs,
    legs_of_frame,
    platform_joints,
    quat_multiply,
    quat_to_R,
    workspace_violations,
    z_home,
)
from .params import params_with

N_LEGS = 6
N_STATES = 13 + 6 * N_LEGS
LEG_STATE_NAMES = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12")
RIGID_STATE_NAMES = (
    "x_abs",
    "y_abs",
    "z_abs",
    "q_w",
    "q_x",
    "q_y",
    "q_z",
    "v_x",
    "v_y",
    "v_z",
    "omega_x",
    "omega_y",
    "omega_z",
)
STATE_NAMES = RIGID_STATE_NAMES + tuple(
    f"{name}[{k}]" for k in range(1, N_LEGS + 1) for name in LEG_STATE_NAMES
)

#: Magnitudes of the states for the absolute tolerances (atol = rtol * nominal): position 0.1 m,
#: quaternion 1, velocities 0.1 m/s and 0.1 rad/s, pressures 10 bar, hose flows 1e-3 m^3/s
#: (the order of the rated valve flow Q_N).
STATE_NOMINAL = np.concatenate(
    [
        np.full(3, 0.1),
        np.ones(4),
        np.full(3, 0.1),
        np.full(3, 0.1),
        np.tile([1e6, 1e6, 1e6, 1e6, 1e-3, 1e-3], N_LEGS),
    ]
)


def hydraulic_index(leg: int, name: str) -> int:
    """State index of hydraulic state ``name`` of leg ``leg`` (1..6)."""
    return 13 + 6 * (leg - 1) + LEG_STATE_NAMES.index(name)


@dataclass
class Plant:
    """Parameters prepared for fast right-hand-side evaluations (build with ``Plant.of``)."""

    p: dict
    a: np.ndarray  # (6, 3) base joints
    b: np.ndarray  # (6, 3) platform joints, platform frame
    I_b: np.ndarray  # (3,) principal inertia
    z_home: float

    @classmethod
    def of(cls, params: Mapping[str, float] | None = None) -> Plant:
        p = params_with(params)
        return cls(
            p=p,
            a=base_joints(p),
            b=platform_joints(p),
            I_b=np.array([p["I_xx"], p["I_yy"], p["I_zz"]]),
            z_home=z_home(p),
        )


def _as_plant(params) -> Plant:
    return params if isinstance(params, Plant) else Plant.of(params)


def valve_arrays(i_v: Sequence[float], p: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Conductances of the six valves for the currents i_v, arranged for the port solves
    (:func:`hydraulic_actuator.port_conductances`), both of shape (2, 6, 1): port row, leg,
    and an axis that broadcasts over states. Constant over a communication step."""
    return act.port_conductances(np.asarray(i_v, dtype=float).reshape(N_LEGS, 1), p)


def _evaluate(
    y: np.ndarray, valve: tuple[np.ndarray, np.ndarray], plant: Plant, extra: bool = False
):
    """dy/dt for states y of shape (49, m) and the valve conductances of :func:`valve_arrays`.

    Written component by component on (6, m) arrays (legs x states) so that one call costs
    about the same for one state as for the ~50 of a finite-difference Jacobian. The test
    suite checks it against :func:`derivatives_reference`, the same equations composed from
    the kinematics module with matrix algebra. The legs' hydraulics are the actuator's
    :func:`hydraulic_actuator.rates` on (6, m) arrays.
    """
    p = plant.p
    m = y.shape[1]
    px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = y[:13]
    # rotation matrix of the normalised quaternion
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    s = 2.0 / (qw * qw + xx + yy + zz)
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wqx, wqy, wqz = qw * qx, qw * qy, qw * qz
    r00 = 1.0 - s * (yy + zz)
    r01 = s * (xy - wqz)
    r02 = s * (xz + wqy)
    r10 = s * (xy + wqz)
    r11 = 1.0 - s * (xx + zz)
    r12 = s * (yz - wqx)
    r20 = s * (xz - wqy)
    r21 = s * (yz + wqx)
    r22 = 1.0 - s * (xx + yy)
    # legs: R b_k, d_k, l_k, n_k, x_k and the leg rates (J t)_k; arrays (6, m)
    b = plant.b
    bx, by, bz = b[:, 0:1], b[:, 1:2], b[:, 2:3]
    Rbx = r00 * bx + r01 * by + r02 * bz
    Rby = r10 * bx + r11 * by + r12 * bz
    Rbz = r20 * bx + r21 * by + r22 * bz
    a = plant.a
    dx = Rbx + (px - a[:, 0:1])
    dy_ = Rby + (py - a[:, 1:2])
    dz = Rbz + (pz - a[:, 2:3])
    l = np.sqrt(dx * dx + dy_ * dy_ + dz * dz)
    il = 1.0 / l
    nx, ny, nz = dx * il, dy_ * il, dz * il
    x_leg = l - p["l_0"]
    vbx = vx + (wy * Rbz - wz * Rby)
    vby = vy + (wz * Rbx - wx * Rbz)
    vbz = vz + (wx * Rby - wy * Rbx)
    xd = nx * vbx + ny * vby + nz * vbz
    # hydraulics of the six legs (arrays (6, m)) and the leg forces f
    dy = np.empty((N_STATES, m))
    H = y[13:].reshape(N_LEGS, 6, m)
    rates, p_P, p_R, f = act.rates(x_leg, xd, *(H[:, j] for j in range(6)), valve, p)
    dy[13:].reshape(N_LEGS, 6, m)[:] = np.stack(rates, axis=1)
    # rigid body
    fx, fy, fz = f * nx, f * ny, f * nz
    Fx, Fy, Fz = fx.sum(axis=0), fy.sum(axis=0), fz.sum(axis=0)
    tx = (Rby * fz - Rbz * fy).sum(axis=0)
    ty = (Rbz * fx - Rbx * fz).sum(axis=0)
    tz = (Rbx * fy - Rby * fx).sum(axis=0)
    # Euler's equations in the platform frame: I_b wb_dot = R^T tau - wb x I_b wb
    wbx = r00 * wx + r10 * wy + r20 * wz
    wby = r01 * wx + r11 * wy + r21 * wz
    wbz = r02 * wx + r12 * wy + r22 * wz
    Ixx, Iyy, Izz = plant.I_b
    ax_ = ((r00 * tx + r10 * ty + r20 * tz) - (Izz - Iyy) * wby * wbz) / Ixx
    ay_ = ((r01 * tx + r11 * ty + r21 * tz) - (Ixx - Izz) * wbz * wbx) / Iyy
    az_ = ((r02 * tx + r12 * ty + r22 * tz) - (Iyy - Ixx) * wbx * wby) / Izz
    dy[0], dy[1], dy[2] = vx, vy, vz
    dy[3] = -0.5 * (wx * qx + wy * qy + wz * qz)  # q_dot = 1/2 (0, w) (x) q
    dy[4] = 0.5 * (qw * wx + wy * qz - wz * qy)
    dy[5] = 0.5 * (qw * wy + wz * qx - wx * qz)
    dy[6] = 0.5 * (qw * wz + wx * qy - wy * qx)
    m_pl = p["m_pl"]
    dy[7] = Fx / m_pl
    dy[8] = Fy / m_pl
    dy[9] = Fz / m_pl - p["g"]
    dy[10] = r00 * ax_ + r01 * ay_ + r02 * az_
    dy[11] = r10 * ax_ + r11 * ay_ + r12 * az_
    dy[12] = r20 * ax_ + r21 * ay_ + r22 * az_
    if not extra:
        return dy, None
    R = np.array([[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]])
    return dy, {
        "R": R,
        "x_leg": x_leg,
        "v_leg": xd,
        "force": f,
        "p_P": p_P,
        "p_R": p_R,
        "n": np.array([nx, ny, nz]),
        "Rb": np.array([Rbx, Rby, Rbz]),
        "l": l,
    }


def derivatives(t: float, y: np.ndarray, i_v: Sequence[float], params) -> np.ndarray:
    """dy/dt for a state (49,) or a batch of states (49, m); i_v the six currents (A).

    ``params``: a parameter mapping or a prepared :class:`Plant`. t is unused (autonomous).
    """
    plant = _as_plant(params)
    y = np.asarray(y, dtype=float)
    single = y.ndim == 1
    dy, _ = _evaluate(y[:, None] if single else y, valve_arrays(i_v, plant.p), plant)
    return dy[:, 0] if single else dy


def derivatives_reference(y: np.ndarray, i_v: Sequence[float], params) -> np.ndarray:
    """dy/dt of one state (49,), composed plainly from :mod:`kinematics` (inverse kinematics,
    Jacobian) and the actuator's rates with matrix algebra. Slow; the check of the fused
    :func:`derivatives`."""
    plant = _as_plant(params)
    p = plant.p
    y = np.asarray(y, dtype=float)
    q = y[3:7]
    R = quat_to_R(q)
    legs = legs_of_frame(y[0:3], R, p)
    J = jacobian_of_legs(legs)
    twist = y[7:13]
    xd = J @ twist
    H = y[13:].reshape(N_LEGS, 6)
    rates, _, _, f = act.rates(
        legs["x"], xd, *H.T, act.port_conductances(np.asarray(i_v, dtype=float), p), p
    )
    wrench = J.T @ f  # (sum f_k n_k, sum (R b_k) x f_k n_k)
    I_w = R @ np.diag(plant.I_b) @ R.T
    w = twist[3:]
    dy = np.empty(N_STATES)
    dy[0:3] = twist[:3]
    dy[3:7] = 0.5 * quat_multiply(np.concatenate([[0.0], w]), q)
    dy[7:10] = wrench[:3] / p["m_pl"] - np.array([0.0, 0.0, p["g"]])
    dy[10:13] = np.linalg.solve(I_w, wrench[3:] - np.cross(w, I_w @ w))
    dy[13:] = np.column_stack(rates).ravel()
    return dy


def outputs(y: np.ndarray, i_v: Sequence[float], params) -> dict[str, np.ndarray]:
    """The FMU-style outputs of one state: pose (displacement from home), twist, per-leg
    x_p, v_p, p_1, p_2, F_leg, p_P, p_R (arrays of 6), cavitating, |q|, R."""
    plant = _as_plant(params)
    y = np.asarray(y, dtype=float)
    _, ex = _evaluate(y[:, None], valve_arrays(i_v, plant.p), plant, extra=True)
    R = ex["R"][:, :, 0]
    rpy = R_to_euler(R)
    H = y[13:].reshape(N_LEGS, 6)
    pc = plant.p["p_cavitation"]
    return {
        "x": y[0],
        "y": y[1],
        "z": y[2] - plant.z_home,
        "roll": rpy[0],
        "pitch": rpy[1],
        "yaw": rpy[2],
        "v_x": y[7],
        "v_y": y[8],
        "v_z": y[9],
        "omega_x": y[10],
        "omega_y": y[11],
        "omega_z": y[12],
        "x_p": ex["x_leg"][:, 0],
        "v_p": ex["v_leg"][:, 0],
        "p_1": H[:, 0].copy(),
        "p_2": H[:, 1].copy(),
        "F_leg": ex["force"][:, 0],
        "p_P": ex["p_P"][:, 0],
        "p_R": ex["p_R"][:, 0],
        "cavitating": bool(np.any(H[:, :2] < pc)),
        "q_norm": float(np.linalg.norm(y[3:7])),
        "R": R,
    }


# --------------------------------------------------------------------------------------------
# Statics and initialisation
# --------------------------------------------------------------------------------------------


def static_leg_forces(pose: Sequence[float], params) -> np.ndarray:
    """Leg forces f (6,) holding the platform at rest at ``pose``: J^T f = (0, 0, m g, 0, 0, 0)."""
    plant = _as_plant(params)
    J = jacobian_of_legs(inverse_kinematics(pose, plant.p))
    wrench = np.array([0.0, 0.0, plant.p["m_pl"] * plant.p["g"], 0.0, 0.0, 0.0])
    return np.linalg.solve(J.T, wrench)


def initial_pose(params) -> np.ndarray:
    p = _as_plant(params).p
    return np.array([p[k] for k in ("x_0", "y_0", "z_0", "roll_0", "pitch_0", "yaw_0")])


def equilibrium(params=None, pose: Sequence[float] | None = None) -> dict:
    """Static equilibrium at ``pose`` (default: the initial-pose parameters x_0 ... yaw_0).

    Refuses (ValueError, naming the reason) a pose outside the workspace. Returns the 49-state
    vector ``state``, the leg forces ``F_leg``, per-leg ``p_1``, ``p_2``, ``Q``, ``p_C11``,
    ``p_C12``, ``i_hold`` (arrays of 6), the Jacobian ``J`` and its 2-norm condition ``cond_J``.
    """
    plant = _as_plant(params)
    p = plant.p
    pose = initial_pose(plant) if pose is None else np.asarray(pose, dtype=float)
    ik = inverse_kinematics(pose, p)
    J = jacobian_of_legs(ik)
    why = workspace_violations(ik["x"], J, p)
    if why:
        raise ValueError("initial pose outside the workspace: " + "; ".join(why))
    f = static_leg_forces(pose, plant)
    legs = [act.static_equilibrium(fk, p) for fk in f]
    y = np.zeros(N_STATES)
    y[0:3] = ik["pos"]
    y[3:7] = euler_to_quat(*pose[3:6])
    for k, e in enumerate(legs):
        y[13 + 6 * k : 19 + 6 * k] = [
            e["p_1"],
            e["p_2"],
            e["p_C11"],
            e["p_C12"],
            e["Q_11"],
            e["Q_12"],
        ]
    col = lambda name: np.array([e[name] for e in legs])  # noqa: E731
    return {
        "state": y,
        "pose": pose,
        "F_leg": f,
        "x_p": ik["x"],
        "J": J,
        "cond_J": float(np.linalg.cond(J)),
        "p_1": col("p_1"),
        "p_2": col("p_2"),
        "Q": col("Q"),
        "p_C11": col("p_C11"),
        "p_C12": col("p_C12"),
        "i_hold": col("i_hold"),
        "legs": legs,
    }


# --------------------------------------------------------------------------------------------
# Simulation with zero-order-hold currents
# --------------------------------------------------------------------------------------------


OUTPUT_NAMES = (
    "x",
    "y",
    "z",
    "roll",
    "pitch",
    "yaw",
    "v_x",
    "v_y",
    "v_z",
    "omega_x",
    "omega_y",
    "omega_z",
)
LEG_OUTPUT_NAMES = ("x_p", "v_p", "p_1", "p_2", "F_leg")


def simulate(
    currents: Callable[[float], Sequence[float]] | np.ndarray,
    t_grid: Sequence[float],
    params=None,
    rtol: float = 1e-10,
    atol: float | np.ndarray | None = None,
    y0: np.ndarray | None = None,
    method: str = "Radau",
) -> dict:
    """Integrate the platform over the communication grid with zero-order-hold currents.

    ``currents``: shape (len(t_grid) - 1, 6) or (len(t_grid), 6) (the last row is then unused),
    a constant (6,), or a function t -> (6,) sampled at the grid points. Over [t_j, t_{j+1}]
    the currents are held at row j and the integrator is restarted at every grid point, as a
    co-simulation master drives an FMU (:func:`hydraulic_actuator.zoh_integrate`). The start
    is the static equilibrium at the initial pose unless ``y0`` is given.

    ``method``: "Radau" (default) is scipy's Radau IIA with the three stage evaluations of each
    Newton iteration batched into one call (:class:`hydraulic_actuator.BatchedRadau`; same
    steps as scipy's); "scipy-Radau" is scipy's unchanged; any other solve_ivp method name is
    passed on. The right-hand side is vectorised, so the finite-difference Jacobian costs one
    batched evaluation. ``atol`` defaults to ``rtol * STATE_NOMINAL`` (0.1 m, 1, 0.1 m/s, 0.1 rad/s,
    10 bar, 1e-3 m^3/s). Measured on the 2-core development machine, the 0.5 s profile of
    :func:`~.profiles.leg_current_profile` at 1 ms took 33 s at rtol 1e-10, 21 s at 1e-9 and
    12 s at 1e-8; against 1e-10, rtol 1e-8 is within 3e-13 m and 1e-8 bar.

    Returns a dict of arrays over the grid: ``time``; ``x, y, z, roll, pitch, yaw`` (pose as
    displacement from home); ``v_x, v_y, v_z, omega_x, omega_y, omega_z``; ``x_p, v_p, p_1,
    p_2, F_leg`` of shape (n, 6) (column k-1 = leg k); ``i_v`` (n, 6) (the row applied from
    that point on); ``cavitating`` (n,); ``q_norm`` (n,) the norm of the integrated
    quaternion (the outputs use it normalised); ``state`` (n, 49); ``i_hold`` (6,); the
    counts ``nfev``, ``njev``, ``nlu`` and the ``wall_time`` in s.
    """
    wall0 = _time.perf_counter()
    plant = _as_plant(params)
    t, u = zoh_inputs(currents, t_grid, shape=(N_LEGS,))
    eq = equilibrium(plant)
    y = eq["state"] if y0 is None else y0
    if atol is None:
        atol = rtol * STATE_NOMINAL

    def fun(_t, yy, valve):
        return _evaluate(yy, valve, plant)[0]

    Y, counts = zoh_integrate(
        fun, t, y, lambda j: (valve_arrays(u[j], plant.p),), rtol, atol, method
    )
    # outputs: all grid points in one batch; algebraic outputs do not depend on the current
    # except p_P, p_R (not returned here), so the row applied is immaterial for them.
    _, ex = _evaluate(Y.T.copy(), valve_arrays(u[0], plant.p), plant, extra=True)
    res: dict = {"time": t}
    R = ex["R"]
    res["x"] = Y[:, 0].copy()
    res["y"] = Y[:, 1].copy()
    res["z"] = Y[:, 2] - plant.z_home
    res["roll"] = np.arctan2(R[2, 1], R[2, 2])
    res["pitch"] = np.arctan2(-R[2, 0], np.hypot(R[2, 1], R[2, 2]))
    res["yaw"] = np.arctan2(R[1, 0], R[0, 0])
    for k, name in enumerate(("v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z")):
        res[name] = Y[:, 7 + k].copy()
    H = Y[:, 13:].reshape(t.size, N_LEGS, 6)
    res["x_p"] = ex["x_leg"].T.copy()
    res["v_p"] = ex["v_leg"].T.copy()
    res["p_1"] = H[:, :, 0].copy()
    res["p_2"] = H[:, :, 1].copy()
    res["F_leg"] = ex["force"].T.copy()
    res["i_v"] = u
    res["cavitating"] = np.any(H[:, :, :2] < plant.p["p_cavitation"], axis=(1, 2))
    res["q_norm"] = np.linalg.norm(Y[:, 3:7], axis=1)
    res["state"] = Y
    res["i_hold"] = eq["i_hold"]
    res.update(counts)
    res["wall_time"] = _time.perf_counter() - wall0
    return res


def fmu_columns(result: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The result under the FMU's structured names: ``x_p[1]`` ... ``F_leg[6]``, ``i_v[k]``."""
    out = {"time": result["time"]}
    for name in OUTPUT_NAMES:
        out[name] = result[name]
    for name in (*LEG_OUTPUT_NAMES, "i_v"):
        for k in range(N_LEGS):
            out[f"{name}[{k + 1}]"] = result[name][:, k]
    out["cavitating"] = result["cavitating"]
    return out
