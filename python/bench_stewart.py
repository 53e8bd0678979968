"""Closed-loop benchmark of the Stewart platform's combined motion (stewart.md "What it must
achieve" 2): the scipy plant (stewart_reference, Radau with batched stages, at the platform
FMU's own tolerances) coupled to the same control law (StewartController.fmu, driven through
fmpy), 1 s at a 1 ms communication step.

    .venv/bin/python python/bench_stewart.py [--rtol 1e-6] [--json]

Prints the wall time per simulated second (with --json one line for cosim's bench_stewart,
which times the Rust loop in the same run and prints the ratio).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))

import stewart_reference as sr
from harness import open_slave
from hydraulic_actuator import BatchedRadau

REPO = Path(__file__).resolve().parents[1]
CONTROLLER = {
    "reference": "quintic",
    "x_end": 0.05,
    "z_end": 0.10,
    "pitch_end": math.radians(5.0),
    "t_start": 0.1,
    "duration": 0.5,
    "omega": 10 * math.pi,
}
STOP, STEP = 1.0, 1e-3


def fmu_atol(p: dict, rtol: float) -> np.ndarray:
    """The platform FMU's absolute tolerances (`stewart_platform::full_scales` times rtol) in
    the reference model's state order (body first, then the legs): the stroke for the
    position, 0.1 for the quaternion, Q_N/A_1 for the velocity, that over r_b for the angular
    velocity; p_s for the pressures and 10 Q_N for the hose flows of each leg."""
    speed = abs(p["Q_N"]) / abs(p["A_1"])
    body = [abs(p["stroke"])] * 3 + [0.1] * 4 + [speed] * 3 + [speed / abs(p["r_b"])] * 3
    leg = [abs(p["p_s"])] * 4 + [10.0 * abs(p["Q_N"])] * 2
    return rtol * np.array(body + leg * 6)


def scipy_closed_loop(rtol: float) -> tuple[float, float]:
    """Wall time of 1 s of the loop with the scipy plant; the final heave."""
    p = sr.params_with()
    plant = sr.Plant.of(p)
    y = np.array(sr.equilibrium(p)["state"], dtype=float)
    atol = fmu_atol(p, rtol)
    with open_slave(REPO / "dist" / "StewartController.fmu", "controller") as ctrl:
        ctrl.set_many(CONTROLLER)
        ctrl.initialise(0.0, STOP)
        x_names = [f"x_p[{k}]" for k in range(1, 7)]
        v_names = [f"v_p[{k}]" for k in range(1, 7)]
        i_vrs = [ctrl.var(f"i_v[{k}]").valueReference for k in range(1, 7)]
        in_vrs = [ctrl.var(n).valueReference for n in x_names + v_names]
        start = time.perf_counter()
        for k in range(int(round(STOP / STEP))):
            t = k * STEP
            out = sr.outputs(y, np.zeros(6), plant)
            ctrl.fmu.setReal(in_vrs, list(out["x_p"]) + list(out["v_p"]))
            i_v = ctrl.fmu.getReal(i_vrs)
            sol = solve_ivp(
                sr.derivatives,
                (t, t + STEP),
                y,
                method=BatchedRadau,
                rtol=rtol,
                atol=atol,
                args=(i_v, plant),
                vectorized=True,
            )
            y = sol.y[:, -1]
            ctrl.do_step(t, STEP)
        wall = time.perf_counter() - start
        return wall, float(sr.outputs(y, np.zeros(6), plant)["z"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    wall, z_end = scipy_closed_loop(a.rtol)
    if a.json:
        print(json.dumps({"wall_per_simulated_s": wall / STOP, "z_end": z_end}))
    else:
        print(
            f"scipy platform (Radau, batched stages, rtol {a.rtol:g}, the FMU's atol) "
            "+ StewartController.fmu: "
            f"{wall * 1e3 / STOP:.0f} ms per simulated second (z(1 s) = {z_end:.6f} m)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
