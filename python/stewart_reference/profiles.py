"""Valve-current profiles for comparisons of the Stewart platform FMU with the reference model,
and a check that a run stayed physical."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .kinematics import jacobian
from .params import params_with

#: Default phase of each leg's sine (rad): six different phases, so the platform translates
#: and rotates instead of only heaving.
DEFAULT_PHASES = tuple(2.0 * np.pi * k / 6.0 for k in range(6))


def leg_current_profile(
    t_grid: Sequence[float],
    i_hold: Sequence[float],
    amplitude: float = 2e-3,
    frequency: float = 1.5,
    t_start: float = 0.02,
    ramp: float = 0.05,
    phases: Sequence[float] = DEFAULT_PHASES,
) -> np.ndarray:
    """Currents of shape (len(t_grid), 6): every leg's hold current plus a sine,

        i_k(t) = i_hold[k] + amplitude * w(t) * sin(2 pi frequency (t - t_start) + phase_k),

    with w a raised-cosine ramp from 0 at t_start to 1 at t_start + ramp (held at the hold
    currents before t_start). Row j is the current a master sets at t_grid[j] and holds over the
    step (zero-order hold). With the defaults (2 mA, 3 Hz) and a 0.4-0.5 s grid every leg
    extends and retracts by ~1-2 cm around mid-stroke, at up to ~0.2 m/s.
    """
    t = np.asarray(t_grid, dtype=float)
    tau = t - t_start
    w = np.where(
        tau <= 0.0,
        0.0,
        np.where(
            tau >= ramp, 1.0, 0.5 - 0.5 * np.cos(np.pi * np.clip(tau, 0, ramp) / max(ramp, 1e-300))
        ),
    )
    phase = np.asarray(phases, dtype=float)[None, :]
    return np.asarray(i_hold, dtype=float)[None, :] + amplitude * (
        w[:, None] * np.sin(2.0 * np.pi * frequency * tau[:, None] + phase)
    )


def check_run(
    result: Mapping[str, np.ndarray],
    params: Mapping[str, float] | None = None,
    margin: float = 0.01,
    cond_max: float = 50.0,
    v_min: float = 0.01,
    p_max: float | None = None,
) -> tuple[list[str], dict]:
    """Check a :func:`simulate` result: (violations, summary).

    Violations: a leg closer than ``margin`` to either end of its stroke, a chamber pressure
    below ``p_cavitation`` or above ``p_max`` (default p_s), cond(J) of a sampled pose above
    ``cond_max``, and a leg that did not move both ways (max v_p < v_min or min v_p > -v_min).
    The summary gives the ranges (x_p, p_1/p_2, v_p, cond(J), pose extrema).
    """
    p = params_with(params)
    p_hi = p["p_s"] if p_max is None else p_max
    why = []
    xp, vp = result["x_p"], result["v_p"]
    pr = np.concatenate([result["p_1"], result["p_2"]], axis=1)
    for k in range(xp.shape[1]):
        lo, hi = xp[:, k].min(), xp[:, k].max()
        if lo < margin or hi > p["stroke"] - margin:
            why.append(
                f"leg {k + 1}: x_p in [{lo:.4g}, {hi:.4g}] m, closer than {margin} m "
                f"to an end of the stroke"
            )
        if vp[:, k].max() < v_min or vp[:, k].min() > -v_min:
            why.append(
                f"leg {k + 1} did not move both ways (v_p in [{vp[:, k].min():.3g}, "
                f"{vp[:, k].max():.3g}] m/s)"
            )
    if pr.min() < p["p_cavitation"]:
        why.append(f"a chamber pressure fell to {pr.min() / 1e5:.4g} bar (< p_cavitation)")
    if pr.max() > p_hi:
        why.append(f"a chamber pressure rose to {pr.max() / 1e5:.4g} bar (> {p_hi / 1e5:g} bar)")
    poses = np.column_stack([result[n] for n in ("x", "y", "z", "roll", "pitch", "yaw")])
    step = max(1, len(poses) // 50)
    conds = [np.linalg.cond(jacobian(pose, p)) for pose in poses[::step]]
    if max(conds) > cond_max:
        why.append(f"cond(J) reached {max(conds):.3g} (> {cond_max:g})")
    summary = {
        "x_p_range": (float(xp.min()), float(xp.max())),
        "v_p_range": (float(vp.min()), float(vp.max())),
        "p_range_bar": (float(pr.min() / 1e5), float(pr.max() / 1e5)),
        "cond_J_max": float(max(conds)),
        "pose_min": poses.min(axis=0),
        "pose_max": poses.max(axis=0),
    }
    return why, summary
