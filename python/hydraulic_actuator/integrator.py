"""scipy's Radau IIA (order 5) with the three stage evaluations of a Newton iteration made in
one vectorised call of the right-hand side.

scipy's ``Radau`` evaluates the right-hand side at the three collocation points one state at a
time. For the two reference models one evaluation costs about as much for three states as for
one (numpy's per-call overhead dominates), so :class:`BatchedRadau` runs scipy's own step (error
control, step-size selection, Jacobian and LU reuse: the same code object,
``Radau._step_impl``) with a collocation solve that evaluates the three stages together. The
collocation solve below is scipy's algorithm (simplified Newton on the transformed system, same
convergence tests); only the stage loop is replaced by one call. The right-hand side must be
autonomous (it is called with the step's start time for all three stages) and vectorised.
``nfev`` counts states, as scipy does.
"""

from __future__ import annotations

import types

import numpy as np
import scipy.integrate._ivp.radau as _radau
from scipy.integrate import Radau


def _collocation_batched(fun, t, y, h, Z0, scale, tol, LU_real, LU_complex, solve_lu):
    stages = getattr(fun, "stages", None)
    if stages is None:  # not one of ours: scipy's own solve
        return _radau.solve_collocation_system(
            fun, t, y, h, Z0, scale, tol, LU_real, LU_complex, solve_lu
        )
    M_real = _radau.MU_REAL / h
    M_complex = _radau.MU_COMPLEX / h
    W = _radau.TI.dot(Z0)
    Z = Z0
    dW_norm_old = None
    dW = np.empty_like(W)
    converged = False
    rate = None
    k = 0
    for k in range(_radau.NEWTON_MAXITER):
        F = stages(t, y[:, None] + Z.T).T  # (3, n): the three stages at once
        if not np.all(np.isfinite(F)):
            break
        f_real = F.T.dot(_radau.TI_REAL) - M_real * W[0]
        f_complex = F.T.dot(_radau.TI_COMPLEX) - M_complex * (W[1] + 1j * W[2])
        dW_real = solve_lu(LU_real, f_real)
        dW_complex = solve_lu(LU_complex, f_complex)
        dW[0] = dW_real
        dW[1] = dW_complex.real
        dW[2] = dW_complex.imag
        dW_norm = _radau.norm(dW / scale)
        if dW_norm_old is not None:
            rate = dW_norm / dW_norm_old
        if rate is not None and (
            rate >= 1 or rate ** (_radau.NEWTON_MAXITER - k) / (1 - rate) * dW_norm > tol
        ):
            break
        W += dW
        Z = _radau.T.dot(W)
        if dW_norm == 0 or (rate is not None and rate / (1 - rate) * dW_norm < tol):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, Z, rate


_step_globals = dict(vars(_radau))
_step_globals["solve_collocation_system"] = _collocation_batched


class BatchedRadau(Radau):
    """``scipy.integrate.Radau`` with batched stage evaluations (see the module docstring).
    Use as ``solve_ivp(fun, ..., method=BatchedRadau)`` with an autonomous, vectorised fun."""

    def __init__(self, fun, t0, y0, t_bound, **options):
        options["vectorized"] = True
        super().__init__(fun, t0, y0, t_bound, **options)
        solver = self

        def stages(t, Y):
            solver.nfev += Y.shape[1]
            return solver.fun_vectorized(t, Y)

        self.fun.stages = stages

    _step_impl = types.FunctionType(
        Radau._step_impl.__code__,
        _step_globals,
        "_step_impl",
        Radau._step_impl.__defaults__,
        Radau._step_impl.__closure__,
    )
