"""Geometry and kinematics of the 6-6 Stewart-Gough platform.

Frames and conventions
----------------------
* Base frame: z up, origin at the centre of the base joint circle (the base joints lie in the
  plane z = 0); gravity is -g z.
* Platform frame: origin at the platform's centre of mass; the platform joints lie in its plane
  z = -h_c.
* Orientation ``R = Rz(yaw) Ry(pitch) Rx(roll)`` maps platform-frame vectors to the base frame.
* A *pose* (the FMUs' convention) is the 6-vector ``(x, y, z, roll, pitch, yaw)``: the centre of
  mass's displacement from its home position ``(0, 0, z_home)`` and the ZYX Euler angles. The
  home pose is all zeros. Internally the *absolute* position ``p = (x, y, z_home + z)`` is used.
* A twist is ``t = (v, omega)``: the velocity of the centre of mass and the angular velocity,
  both in the base frame.
* Legs k = 1..6 are rows/indices 0..5.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

# --------------------------------------------------------------------------------------------
# Joints and home pose
# --------------------------------------------------------------------------------------------


def base_joint_angles(p: Mapping[str, float]) -> np.ndarray:
    """Angles (rad) of the base joints a_1..a_6: -b, +b, 120-b, 120+b, 240-b, 240+b degrees."""
    ba = p["beta_a"]
    c = np.radians([0.0, 0.0, 120.0, 120.0, 240.0, 240.0])
    return c + ba * np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0])


def platform_joint_angles(p: Mapping[str, float]) -> np.ndarray:
    """Angles (rad) of the platform joints joined to legs 1..6:
    300+b, 60-b, 60+b, 180-b, 180+b, 300-b degrees."""
    bb = p["beta_b"]
    c = np.radians([300.0, 60.0, 60.0, 180.0, 180.0, 300.0])
    return c + bb * np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def base_joints(p: Mapping[str, float]) -> np.ndarray:
    """Base joints a_k in the base frame, shape (6, 3) (row k-1 = leg k), z = 0."""
    ang = base_joint_angles(p)
    return np.column_stack([p["r_a"] * np.cos(ang), p["r_a"] * np.sin(ang), np.zeros(6)])


def platform_joints(p: Mapping[str, float]) -> np.ndarray:
    """Platform joints b_k in the platform frame, shape (6, 3), z = -h_c."""
    ang = platform_joint_angles(p)
    return np.column_stack([p["r_b"] * np.cos(ang), p["r_b"] * np.sin(ang), np.full(6, -p["h_c"])])


def z_home(p: Mapping[str, float]) -> float:
    """Home height of the centre of mass above the base joint plane.

    At home R = I, the centre of mass is above the base centre and every leg is at mid-stroke,
    l = l_0 + stroke/2. All six legs have the same horizontal span |a_k - b_k|_xy (the layout is
    symmetric), so z_home = h_c + sqrt(l^2 - span^2); the function checks that symmetry.
    """
    a = base_joints(p)
    b = platform_joints(p)
    span2 = np.sum((a[:, :2] - b[:, :2]) ** 2, axis=1)
    if np.ptp(span2) > 1e-12 * np.max(span2):
        raise ValueError("the joint layout is not symmetric: legs differ at home")
    l_mid = p["l_0"] + 0.5 * p["stroke"]
    h2 = l_mid * l_mid - span2[0]
    if h2 <= 0.0:
        raise ValueError("mid-stroke legs are too short to reach the platform")
    return p["h_c"] + math.sqrt(h2)


# --------------------------------------------------------------------------------------------
# Rotations: Euler angles, quaternions
# --------------------------------------------------------------------------------------------


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_to_R(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def R_to_euler(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2]."""
    roll = math.atan2(R[2, 1], R[2, 2])
    pitch = math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2]))
    yaw = math.atan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a (x) b of quaternions (w, x, y, z); broadcasts over trailing axes."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def euler_to_quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll) = qz (x) qy (x) qx."""
    qx = np.array([math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0])
    qy = np.array([math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0])
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    return quat_multiply(qz, quat_multiply(qy, qx))


def quat_to_R(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of the quaternion q = (w, x, y, z) (normalised here first).

    Works on shape (4,) -> (3, 3) and on batches (4, m) -> (3, 3, m).
    """
    q = np.asarray(q, dtype=float)
    w, x, y, z = q / np.sqrt(np.sum(q * q, axis=0))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rotation_vector_to_R(phi: np.ndarray) -> np.ndarray:
    """exp([phi]x) by Rodrigues' formula."""
    th = float(np.linalg.norm(phi))
    K = skew(phi)
    if th < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + math.sin(th) / th * K + (1 - math.cos(th)) / th**2 * K @ K


def euler_rate_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """E with omega = E (roll_dot, pitch_dot, yaw_dot), omega in the base frame.

    omega = yaw_dot z + pitch_dot Rz(yaw) y + roll_dot Rz(yaw) Ry(pitch) x. Singular at
    pitch = +-90 deg. (roll does not enter.)
    """
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def euler_rates_to_omega(angles: Sequence[float], rates: Sequence[float]) -> np.ndarray:
    """Angular velocity (base frame) from ZYX Euler angles (roll, pitch, yaw) and their rates."""
    return euler_rate_matrix(*angles) @ np.asarray(rates, dtype=float)


def omega_to_euler_rates(angles: Sequence[float], omega: Sequence[float]) -> np.ndarray:
    """(roll_dot, pitch_dot, yaw_dot) from the base-frame angular velocity."""
    return np.linalg.solve(euler_rate_matrix(*angles), np.asarray(omega, dtype=float))


def euler_acc_to_omega_dot(
    angles: Sequence[float], rates: Sequence[float], accs: Sequence[float]
) -> np.ndarray:
    """Angular acceleration (base frame) from Euler angles, rates and accelerations:
    omega_dot = E(angles) accs + dE/dt rates."""
    _, pitch, yaw = angles
    _rd, pd, yd = rates
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    dE = np.array(
        [
            [-sy * yd * cp - cy * sp * pd, -cy * yd, 0.0],
            [cy * yd * cp - sy * sp * pd, -sy * yd, 0.0],
            [-cp * pd, 0.0, 0.0],
        ]
    )
    return euler_rate_matrix(*angles) @ np.asarray(accs, float) + dE @ np.asarray(rates, float)


# --------------------------------------------------------------------------------------------
# Poses
# --------------------------------------------------------------------------------------------


def pose_to_frame(pose: Sequence[float], p: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(absolute position of the centre of mass, R) of a pose given as displacement from home."""
    x, y, z, roll, pitch, yaw = (float(v) for v in pose)
    return np.array([x, y, z_home(p) + z]), euler_to_R(roll, pitch, yaw)


def frame_to_pose(pos: np.ndarray, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
    """The pose (x, y, z, roll, pitch, yaw), displacement from home, of (position, R)."""
    return np.concatenate([np.asarray(pos, float) - np.array([0.0, 0.0, z_home(p)]), R_to_euler(R)])


# --------------------------------------------------------------------------------------------
# Inverse kinematics, Jacobian, J-dot t
# --------------------------------------------------------------------------------------------


def legs_of_frame(pos: np.ndarray, R: np.ndarray, p: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Inverse kinematics in absolute terms: d_k, l_k, n_k, x_k = l_k - l_0, R b_k (rows = legs)."""
    Rb = platform_joints(p) @ R.T
    d = pos[None, :] + Rb - base_joints(p)
    l = np.linalg.norm(d, axis=1)
    return {"d": d, "l": l, "n": d / l[:, None], "x": l - p["l_0"], "Rb": Rb}


def inverse_kinematics(pose: Sequence[float], p: Mapping[str, float]) -> dict[str, np.ndarray]:
    """Leg lengths l (6,), unit vectors n (6, 3), piston displacements x (6,) of a pose
    (displacement from home); also d, R b_k, the absolute position and R."""
    pos, R = pose_to_frame(pose, p)
    out = legs_of_frame(pos, R, p)
    out.update(pos=pos, R=R)
    return out


def jacobian_of_legs(legs: Mapping[str, np.ndarray]) -> np.ndarray:
    """J (6, 6), row k = [n_k^T, ((R b_k) x n_k)^T], so that x_dot = J (v, omega)."""
    return np.hstack([legs["n"], np.cross(legs["Rb"], legs["n"])])


def jacobian(pose: Sequence[float], p: Mapping[str, float]) -> np.ndarray:
    """The leg-rate Jacobian J at a pose (displacement from home)."""
    return jacobian_of_legs(inverse_kinematics(pose, p))


def jdot_t_of_legs(legs: Mapping[str, np.ndarray], twist: Sequence[float]) -> np.ndarray:
    """(J_dot t)_k = n_k . (w x (w x R b_k)) + (|v_bk|^2 - (n_k . v_bk)^2) / l_k,
    v_bk = v + w x R b_k."""
    t = np.asarray(twist, dtype=float)
    v, w = t[:3], t[3:]
    n, Rb, l = legs["n"], legs["Rb"], legs["l"]
    wxRb = np.cross(w[None, :], Rb)
    vb = v[None, :] + wxRb
    centripetal = np.sum(n * np.cross(w[None, :], wxRb), axis=1)
    nvb = np.sum(n * vb, axis=1)
    return centripetal + (np.sum(vb * vb, axis=1) - nvb * nvb) / l


def jdot_t(pose: Sequence[float], twist: Sequence[float], p: Mapping[str, float]) -> np.ndarray:
    """J_dot t at a pose for the twist t = (v, omega): the leg accelerations at zero t_dot."""
    return jdot_t_of_legs(inverse_kinematics(pose, p), twist)


def twist_from_pose_rates(pose: Sequence[float], pose_rates: Sequence[float]) -> np.ndarray:
    """The twist (v, omega) of pose rates (x_dot, y_dot, z_dot, roll_dot, pitch_dot, yaw_dot)."""
    r = np.asarray(pose_rates, dtype=float)
    return np.concatenate([r[:3], euler_rates_to_omega(pose[3:6], r[3:6])])


# --------------------------------------------------------------------------------------------
# Workspace and forward kinematics
# --------------------------------------------------------------------------------------------


def workspace_violations(
    x_legs: np.ndarray, J: np.ndarray, p: Mapping[str, float], cond_max: float = 1e6
) -> list[str]:
    """Reasons why a pose is outside the workspace (legs beyond the stroke, J near-singular)."""
    why = []
    for k, xk in enumerate(x_legs):
        if xk < 0.0 or xk > p["stroke"]:
            why.append(f"leg {k + 1} at x = {xk:.6g} m is beyond its stroke [0, {p['stroke']:g}] m")
    c = np.linalg.cond(J)
    if not np.isfinite(c) or c > cond_max:
        why.append(f"the Jacobian is near-singular (cond = {c:.3g})")
    return why


def forward_kinematics(
    x_legs: Sequence[float],
    p: Mapping[str, float],
    guess: Sequence[float] | None = None,
    tol: float = 1e-12,
    max_iter: int = 50,
) -> tuple[np.ndarray, dict]:
    """The pose (displacement from home) whose piston displacements are ``x_legs``.

    Newton's method on x(p, R) = x_legs from the warm start ``guess`` (default home): each step
    solves J ds = x_legs - x(p, R) for ds = (dp, dtheta) and updates p += dp,
    R = exp([dtheta]x) R (dtheta in the base frame, consistent with J's angular columns).
    Converged when max |x - x_legs| <= tol (m); one more step is then taken, so the result is
    at round-off. Raises RuntimeError if it does not converge in ``max_iter`` steps.
    Returns (pose, info) with info = {"iterations", "residual", "R", "pos"}.
    """
    target = np.asarray(x_legs, dtype=float)
    pos, R = pose_to_frame(np.zeros(6) if guess is None else guess, p)
    converged_at = None
    res = np.inf
    for it in range(1, max_iter + 1):
        legs = legs_of_frame(pos, R, p)
        err = target - legs["x"]
        res = float(np.max(np.abs(err)))
        if converged_at is None and res <= tol:
            converged_at = it
        elif converged_at is not None:
            break  # one polishing step has been taken
        ds = np.linalg.solve(jacobian_of_legs(legs), err)
        pos = pos + ds[:3]
        R = rotation_vector_to_R(ds[3:]) @ R
        # keep R orthonormal against round-off drift over many steps
        u, _, vt = np.linalg.svd(R)
        R = u @ vt
    else:
        if converged_at is None:
            raise RuntimeError(f"forward kinematics did not converge: residual {res:.3g} m")
    legs = legs_of_frame(pos, R, p)
    res = float(np.max(np.abs(target - legs["x"])))
    return frame_to_pose(pos, R, p), {"iterations": it, "residual": res, "R": R, "pos": pos}
