"""Time the scipy reference model (Radau) over 1 s of the plant test current profile.

    python python/bench_scipy.py                 # human-readable, rtol 1e-10 and 1e-6
    python python/bench_scipy.py --json          # one JSON line: {"results": [...]}
    python python/bench_scipy.py --rtol 1e-6 --json
    python python/bench_scipy.py --rtol 1e-6 --atol 11,11,11,11,6.3e-9,6.3e-9,9.9e-7,3e-7 --json

``bench(rtol)`` returns a dict; a Rust bench can run this script with ``--json`` through a
subprocess and parse its single line of standard output.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from servo_reference import equilibrium, params_with, simulate
from servo_reference.profiles import comparison_profile, zoh_samples

STOP_TIME = 1.0
STEP = 1e-3


def bench(
    rtol: float, atol: list[float] | None = None, stop_time: float = STOP_TIME, step: float = STEP
) -> dict:
    """Simulate the comparison profile with the reference model; wall time and solver counts.

    ``atol``: absolute tolerance per state (plant.md order); default ``rtol * STATE_NOMINAL``.
    """
    p = params_with()
    i_hold = equilibrium(p)["i_hold"]
    t, u = zoh_samples(comparison_profile(i_hold), stop_time=stop_time, step=step)
    t0 = time.perf_counter()
    r = simulate(u, t, p, rtol=rtol, atol=atol)
    wall = time.perf_counter() - t0
    return {
        "solver": "scipy.integrate.solve_ivp Radau",
        "rtol": rtol,
        "atol": list(atol) if atol is not None else None,
        "stop_time": stop_time,
        "step": step,
        "communication_steps": int(t.size - 1),
        "wall_s": wall,
        "wall_per_simulated_s": wall / stop_time,
        "nfev": int(r["nfev"]),
        "njev": int(r["njev"]),
        "nlu": int(r["nlu"]),
        "x_p_end": float(r["x_p"][-1]),
    }


def _atol_vector(text: str) -> list[float]:
    """Eight comma-separated positive finite numbers."""
    values = [float(v) for v in text.split(",")]
    if len(values) != 8 or not all(v > 0.0 and v < float("inf") for v in values):
        raise argparse.ArgumentTypeError(f"need 8 positive finite numbers, got {text!r}")
    return values


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--rtol",
        type=float,
        action="append",
        help="relative tolerance (repeatable; default: 1e-10 and 1e-6)",
    )
    ap.add_argument(
        "--atol",
        type=_atol_vector,
        default=None,
        help="absolute tolerance per state, 8 comma-separated numbers in plant.md order, "
        "for every --rtol given (default: rtol times the reference's nominal magnitudes)",
    )
    ap.add_argument("--json", action="store_true", help="print one JSON line and nothing else")
    args = ap.parse_args(argv)
    results = [bench(rtol, args.atol) for rtol in (args.rtol or [1e-10, 1e-6])]
    if args.json:
        print(json.dumps({"results": results}))
    else:
        for r in results:
            print(
                f"Radau rtol {r['rtol']:g}: {r['wall_per_simulated_s']:.2f} s wall per simulated "
                f"second, nfev {r['nfev']}, njev {r['njev']}, nlu {r['nlu']} "
                f"({r['communication_steps']} steps of {r['step'] * 1e3:g} ms)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
