"""Closed-loop benchmark of the paper's Fig. 8 scenario: the Rust master with both FMUs,
beside the scipy plant (servo_reference, Radau with batched stages) coupled to the same
control law (the controller FMU, driven through fmpy), timed in the same run.

    .venv/bin/python python/bench_closed_loop.py [--rtol 1e-6] [--repeat 5]

Prints wall time per simulated second for both and their ratio. The Rust figure is the
whole `cosim run` process (unpacking, loading, 1000 steps, CSV), so it overstates the
Rust cost; `cargo run --release -p cosim --bin bench_closed_loop` gives the loop alone.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import open_slave
from hydraulic_actuator import BatchedRadau
from servo_reference import equilibrium, params_with
from servo_reference.plant import derivatives

REPO = Path(__file__).resolve().parents[1]
CONTROLLER = {
    "m_load": 60.0,
    "reference": "quintic",
    "x_start": 0.10,
    "x_end": 0.20,
    "t_start": 0.1,
    "duration": 0.5,
    "omega": 10 * math.pi,
    "zeta": 1.0,
}
STOP, STEP = 1.0, 1e-3


def fmu_atol(p: dict, rtol: float) -> np.ndarray:
    """The plant FMU's absolute tolerances (`hydraulic_servo::full_scales` times rtol): p_s
    for the pressures, 10 Q_N for the hose flows, Q_N/A_1 for v_p, the stroke for x_p. scipy
    is timed at the FMU's own tolerances (checked against the Rust bench in
    tests/test_bench_scipy.py)."""
    q_n = abs(p["Q_N"])
    scales = [abs(p["p_s"])] * 4 + [10.0 * q_n] * 2 + [q_n / abs(p["A_1"]), abs(p["stroke"])]
    return rtol * np.array(scales)


def scipy_closed_loop(rtol: float) -> tuple[float, float]:
    """Wall time of 1 s of the closed loop with the scipy plant; final x_p."""
    p = params_with(m_load=60.0)
    y = np.array(equilibrium(p, x_0=0.10)["state"], dtype=float)
    atol = fmu_atol(p, rtol)
    with open_slave(REPO / "dist" / "JointSpaceController.fmu", "controller") as ctrl:
        ctrl.set_many(CONTROLLER)
        ctrl.initialise(0.0, STOP)
        start = time.perf_counter()
        for k in range(int(round(STOP / STEP))):
            t = k * STEP
            ctrl.set("x_p", y[7])
            ctrl.set("v_p", y[6])
            i_v = ctrl.get("i_v")
            sol = solve_ivp(
                derivatives,
                (t, t + STEP),
                y,
                method=BatchedRadau,
                rtol=rtol,
                atol=atol,
                args=(i_v, p),
                vectorized=True,
            )
            y = sol.y[:, -1]
            ctrl.do_step(t, STEP)
        return time.perf_counter() - start, float(y[7])


def rust_closed_loop() -> float:
    exe = REPO / "target" / "release" / "cosim"
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run(
            [
                str(exe),
                "run",
                str(REPO / "scenarios" / "fig8.toml"),
                "--out",
                str(Path(tmp) / "f.csv"),
            ],
            check=True,
            capture_output=True,
        )
        return time.perf_counter() - start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    rust = min(rust_closed_loop() for _ in range(a.repeat))
    scipy, x_end = scipy_closed_loop(a.rtol)
    print(f"Rust master, both FMUs (whole process): {rust * 1e3:8.2f} ms per simulated second")
    print(
        f"scipy plant (Radau, batched stages, rtol {a.rtol:g}, the FMU's atol) + controller FMU: "
        f"{scipy * 1e3:8.1f} ms per simulated second (x_p(1 s) = {x_end:.6f} m)"
    )
    print(f"ratio scipy / Rust: {scipy / rust:.0f}x (aim: >= 1000x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
