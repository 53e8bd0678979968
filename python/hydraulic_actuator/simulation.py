"""What the two plant models around the actuator do alike: a parameter dict whose names are
checked, valve currents held over each communication step (zero-order hold), and the
integration restarted at every grid point, as a co-simulation master drives an FMU."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from .integrator import BatchedRadau


def merged_params(
    defaults: Mapping[str, float],
    params: Mapping[str, float] | None,
    overrides: Mapping[str, float],
    model: str,
) -> dict[str, float]:
    """``defaults`` updated by ``params`` and then ``overrides``, as floats. A name that is not
    in ``defaults`` raises KeyError (naming the ``model``), so that a typo cannot silently fall
    back to a default."""
    p = dict(defaults)
    for source in (params or {}), overrides:
        for name, value in source.items():
            if name not in defaults:
                raise KeyError(f"unknown {model} parameter {name!r}")
            p[name] = float(value)
    return p


def zoh_inputs(current, t_grid: Sequence[float], shape: tuple[int, ...] = ()):
    """The communication grid and the held inputs on it: (t, u) with u of shape
    (len(t),) + ``shape``; row k is what a master sets at t_k and holds over [t_k, t_{k+1}].

    ``current``: a function of time (sampled at the grid points), the samples themselves (one
    row per grid point, or one per step: the last row is then repeated, it is never applied),
    or a constant of ``shape``. For ``shape = ()`` the samples are flattened. Raises ValueError
    for a grid that is not strictly increasing with >= 2 points, or samples of another shape.
    """
    t = np.asarray(t_grid, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t_grid must be a strictly increasing 1-D grid with >= 2 points")
    if callable(current):
        return t, np.array([np.asarray(current(tk), dtype=float).reshape(shape) for tk in t])
    u = np.asarray(current, dtype=float)
    if u.shape == shape:  # a constant
        u = np.broadcast_to(u, (t.size, *shape)).copy()
    elif not shape:
        u = u.ravel()
    if u.shape[1:] != shape or u.ndim != 1 + len(shape):
        raise ValueError(f"inputs must have shape (n,) + {shape}, got {u.shape}")
    if u.shape[0] == t.size - 1:
        u = np.concatenate([u, u[-1:]])
    if u.shape[0] != t.size:
        raise ValueError(f"need {t.size} (or {t.size - 1}) input rows, got {u.shape[0]}")
    return t, u


def zoh_integrate(
    fun: Callable,
    t: np.ndarray,
    y0: Sequence[float],
    step_args: Callable[[int], tuple],
    rtol: float,
    atol,
    method: str = "Radau",
):
    """Integrate y' = fun(t, y, *step_args(k)) over every [t_k, t_{k+1}] of the grid ``t``
    with solve_ivp, restarted at every grid point (the held inputs jump there). Each
    interval's first step is the last full step of the one before (its final step is clipped
    to the grid point), so that a restart does not fall back to solve_ivp's cautious initial
    step.

    ``fun`` must be autonomous and vectorised (states as columns of an (n, m) array).
    ``method``: "Radau" is scipy's Radau IIA with the three stage evaluations of each Newton
    iteration batched into one call (:class:`~.integrator.BatchedRadau`, the same steps as
    scipy's); "scipy-Radau" is scipy's unchanged; any other solve_ivp method name is passed on.

    Returns (Y, counts): Y of shape (len(t), len(y0)) with Y[0] = y0, counts the totals of
    ``nfev``, ``njev`` and ``nlu``. Raises RuntimeError when solve_ivp fails on an interval.
    """
    solver = {"Radau": BatchedRadau, "scipy-Radau": "Radau"}.get(method, method)
    y = np.array(y0, dtype=float)
    Y = np.empty((t.size, y.size))
    Y[0] = y
    counts = {"nfev": 0, "njev": 0, "nlu": 0}
    h_next = None
    for k in range(t.size - 1):
        span = t[k + 1] - t[k]
        first = None if h_next is None else min(h_next, span)
        sol = solve_ivp(
            fun,
            (t[k], t[k + 1]),
            y,
            method=solver,
            rtol=rtol,
            atol=atol,
            args=step_args(k),
            first_step=first,
            vectorized=True,
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{t[k]}, {t[k + 1]}]: {sol.message}")
        y = sol.y[:, -1]
        Y[k + 1] = y
        for name in counts:
            counts[name] += getattr(sol, name)
        if sol.t.size >= 3:
            h_next = sol.t[-2] - sol.t[-3]  # the last full step (the final one is clipped)
        elif sol.t.size == 2:
            h_next = sol.t[-1] - sol.t[-2]
    return Y, counts
