"""The oil-column mode of the 1-dof plant linearised at the hold point, for the classic bound
of valve-controlled hydraulic servos, K_v < 2·ζ_h·ω_h.

Two sources: :func:`oil_column_fmu` asks the plant FMU itself (``cosim linearize``: its
analytic directional derivatives at the operating point of its initialization, the input at
the hold current), :func:`oil_column` the independent scipy reference model
(python/servo_reference, the same equations as plant.md) by central differences at its
static equilibrium at x_0 with the hold current. They agree to about 1e-5
(tests/test_linearize.py): the same equations, one differentiated analytically, one
numerically; a larger gap would be a drift between the FMU and its reference. The Coulomb
and Stribeck friction (F_c, F_s) are left out of the linearisation: at rest their tanh sign
smoothing (v_th = 1 mm/s) is a viscous slope of about F_s/v_th = 8e4 N·s/m that makes every
mode real, while in a sustained oscillation of a millimetre at 35 Hz the velocity is ≫ v_th,
where the Coulomb force adds no damping per cycle that grows with the amplitude (its
describing-function damping 4·F_c/(π·ω·A) falls with A). The viscous friction σ and the pin
term stay in. ``with_friction=True`` linearises the model as it is.
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np


def oil_column(plant_params: dict | None = None, with_friction: bool = False) -> dict:
    """ω_h (rad/s), ζ_h and all eigenvalues of the plant linearised at its hold point."""
    import servo_reference.plant as sp

    known = sp.params_with()
    p = sp.params_with({k: v for k, v in dict(plant_params or {}).items() if k in known})
    if not with_friction:
        p = dict(p, F_c=0.0, F_s=0.0)
    eq = sp.equilibrium(p)
    y0, i_hold = eq["state"], eq["i_hold"]
    n = y0.size
    jac = np.zeros((n, n))
    for k in range(n):
        h = 1e-6 * sp.STATE_NOMINAL[k]
        yp, ym = y0.copy(), y0.copy()
        yp[k] += h
        ym[k] -= h
        jac[:, k] = (sp.derivatives(0.0, yp, i_hold, p) - sp.derivatives(0.0, ym, i_hold, p)) / (
            2 * h
        )
    return _least_damped(np.linalg.eigvals(jac))


def _least_damped(ev) -> dict:
    pairs = [z for z in ev if z.imag > 1e-9 * abs(z)]
    out = {"eigenvalues": np.asarray(ev), "omega_h": float("nan"), "zeta_h": float("nan")}
    if pairs:
        z = min(pairs, key=lambda z: -z.real / abs(z))
        out["omega_h"] = float(abs(z))
        out["zeta_h"] = float(-z.real / abs(z))
    return out


def oil_column_fmu(
    plant_params: dict | None, fmu: Path, cosim: Path, with_friction: bool = False
) -> dict:
    """As :func:`oil_column`, from the FMU's own directional derivatives: ``cosim linearize
    FMU --set ...`` with the parameters, the input at the hold current (of the reference
    model's equilibrium) and, unless ``with_friction``, F_c = F_s = 0."""
    import servo_reference.plant as sp

    known = sp.params_with()
    given = {k: v for k, v in dict(plant_params or {}).items() if k in known}
    p = sp.params_with(given)
    if not with_friction:
        given = dict(given, F_c=0.0, F_s=0.0)
        p = dict(p, F_c=0.0, F_s=0.0)
    i_hold = float(sp.equilibrium(p)["i_hold"])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "a.json"
        args = [str(cosim), "linearize", str(fmu), "--json", str(out)]
        for k, v in dict(given, i_v=i_hold).items():
            args += ["--set", f"{k}={float(v)!r}"]
        r = subprocess.run(args, capture_output=True, text=True, check=False)
        if r.returncode != 0:
            raise RuntimeError(f"cosim linearize failed: {r.stderr.strip()}")
        s = json.loads(out.read_text())
    return _least_damped([complex(m["re"], m["im"]) for m in s["eigenvalues"]])


def omega_bound(
    plant_params: dict | None, zeta: float, fmu: Path | None = None, cosim: Path | None = None
) -> float:
    """The largest omega of the law with K_v = 2·zeta·omega below 2·ζ_h·ω_h: ζ_h·ω_h/zeta,
    from the plant FMU's linearisation when ``fmu`` and ``cosim`` are given, else from the
    reference model's."""
    if fmu is not None and cosim is not None:
        m = oil_column_fmu(plant_params, fmu, cosim)
    else:
        m = oil_column(plant_params)
    return m["zeta_h"] * m["omega_h"] / zeta
