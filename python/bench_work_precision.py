"""Benchmark (figures, not a test): accuracy per cost of the plant FMU. For three open-loop
current profiles on the 1 ms grid (1 s each) the FMU runs at several tolerances and each run
is compared with the independent scipy plant model (servo_reference, Radau) at a tight
tolerance: the largest deviation of x_p, p_1 and p_2 over the grid, against the FMU's
integrator work (steps, rejected steps, from its solver_* variables) and the wall time of its
fmi2DoStep calls (through fmpy: each call's Python overhead, about a microsecond, included).

After each profile's table, its conditioning: the FMU at a tight tolerance from x_0 and from
x_0 + 1 nm, the largest difference of x_p and of the pressures between the two runs. It says how
far a global error of x_p of one nanometre, whatever its source, moves the pressures: no
integrator does better than its global x_p error times that factor.

The profiles: the Fig. 8 plant profile (the controller's i_v of the paper's closed loop,
scenarios/reference/fig8.csv, with its 60 kg load), a saturated retract (-20 mA from 0.10 m
into the end stop) and a ±15 mA 50 Hz bang-bang (the chambers drain to the air's few mbar
and fill again). The references are cached in target/work-precision/ (a bang-bang at 1e-10
takes scipy about two minutes).

    .venv/bin/python python/bench_work_precision.py [--fmu dist/HydraulicServo.fmu]
        [--tolerances 1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10] [--reference-rtol 1e-10]
        [--profiles fig8,retract,bang-bang] [--conditioning-tolerance 1e-10]
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import read_model_description

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

from harness import open_slave  # noqa: E402
from servo_reference import params_with, simulate  # noqa: E402

N = 1000
H = 1e-3
COUNTERS = ("solver_steps", "solver_rejected")
COMPARED = ("x_p", "p_1", "p_2")


def fig8_current() -> np.ndarray:
    """The controller's current of the Fig. 8 closed loop, one sample per step."""
    with open(REPO / "scenarios" / "reference" / "fig8.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["i_v"]) for r in rows[:N]])


def profiles() -> dict[str, tuple[np.ndarray, dict[str, float]]]:
    """Each profile's current samples and the plant parameters it runs with."""
    bang = np.array([15e-3 if (k // 10) % 2 == 0 else -15e-3 for k in range(N)])
    return {
        "fig8": (fig8_current(), {"m_load": 60.0, "x_0": 0.10}),
        "retract": (np.full(N, -20e-3), {}),
        "bang-bang": (bang, {}),
    }


def reference(name: str, u: np.ndarray, params: dict[str, float], rtol: float) -> dict:
    """The scipy model's x_p, p_1, p_2 on the grid, from the cache or computed."""
    cache = REPO / "target" / "work-precision" / f"{name}-{rtol:g}.npz"
    if cache.exists():
        with np.load(cache) as z:
            return {k: z[k] for k in COMPARED} | {"seconds": float(z["seconds"])}
    t = np.arange(N + 1) * H
    t0 = time.perf_counter()
    ref = simulate(u, t, params_with(params), rtol=rtol)
    seconds = time.perf_counter() - t0
    cache.parent.mkdir(parents=True, exist_ok=True)
    np.savez(cache, seconds=seconds, **{k: ref[k] for k in COMPARED})
    return {k: ref[k] for k in COMPARED} | {"seconds": seconds}


def fmu_run(fmu: Path, u: np.ndarray, params: dict[str, float], tol: float) -> dict:
    """The FMU at `tol` on the profile: the compared states, its counters, doStep time."""
    rec = {k: np.zeros(N + 1) for k in COMPARED}
    seconds = 0.0
    with open_slave(fmu, "plant") as plant:
        plant.set_many({**params, "tolerance": tol})
        plant.initialise(0.0, N * H)
        for k, v in zip(COMPARED, plant.get_reals(COMPARED)):
            rec[k][0] = v
        for n in range(N):
            plant.set("i_v", float(u[n]))
            t0 = time.perf_counter()
            plant.do_step(n * H, H)
            seconds += time.perf_counter() - t0
            for k, v in zip(COMPARED, plant.get_reals(COMPARED)):
                rec[k][n + 1] = v
        counts = plant.get_reals(COUNTERS)
    return rec | {"seconds": seconds, "steps": counts[0], "rejected": counts[1]}


def conditioning(
    fmu: Path, u: np.ndarray, params: dict[str, float], tol: float, base: dict | None
) -> str:
    """How far x_0 + 1 nm moves x_p and the pressures over the profile, at tolerance `tol`;
    `base` is the run from x_0 at `tol` when the table made it."""
    base = base or fmu_run(fmu, u, params, tol)
    if "x_0" in params:
        x_0 = params["x_0"]
    else:
        variables = read_model_description(str(fmu)).modelVariables
        x_0 = float(next(v.start for v in variables if v.name == "x_0"))
    moved = fmu_run(fmu, u, {**params, "x_0": x_0 + 1e-9}, tol)
    dx = np.max(np.abs(moved["x_p"] - base["x_p"])) * 1e9
    dp = max(np.max(np.abs(moved[k] - base[k])) for k in ("p_1", "p_2")) / 1e5
    return (
        f"conditioning (tolerance {tol:g}): x_0 + 1 nm moves x_p by up to {dx:.3g} nm "
        f"and p_1, p_2 by up to {dp:.3g} bar"
    )


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--fmu", type=Path, default=REPO / "dist" / "HydraulicServo.fmu")
    ap.add_argument("--tolerances", default="1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--reference-rtol", type=float, default=1e-10)
    ap.add_argument("--profiles", default="fig8,retract,bang-bang")
    ap.add_argument(
        "--conditioning-tolerance",
        type=float,
        default=1e-10,
        help="tolerance of the two runs from x_0 and x_0 + 1 nm (0: skip them)",
    )
    args = ap.parse_args()
    tolerances = [float(x) for x in args.tolerances.split(",")]
    chosen = profiles()
    for name in args.profiles.split(","):
        if name not in chosen:
            ap.error(f"unknown profile {name!r} (fig8, retract, bang-bang)")
        u, params = chosen[name]
        ref = reference(name, u, params, args.reference_rtol)
        print(
            f"\n{name}: 1 s on the 1 ms grid against scipy Radau at rtol "
            f"{args.reference_rtol:g} ({ref['seconds']:.1f} s to compute)"
        )
        print(
            f"{'tolerance':>10} {'x_p µm':>10} {'p_1 bar':>10} {'p_2 bar':>10} "
            f"{'steps':>7} {'rejected':>8} {'doStep ms':>10}"
        )
        runs = {}
        for tol in tolerances:
            r = runs[tol] = fmu_run(args.fmu, u, params, tol)
            dx = np.max(np.abs(r["x_p"] - ref["x_p"])) * 1e6
            d1, d2 = (np.max(np.abs(r[k] - ref[k])) / 1e5 for k in ("p_1", "p_2"))
            print(
                f"{tol:>10g} {dx:>10.2e} {d1:>10.2e} {d2:>10.2e} "
                f"{r['steps']:>7.0f} {r['rejected']:>8.0f} {r['seconds'] * 1e3:>10.2f}"
            )
        if args.conditioning_tolerance > 0:
            tol = args.conditioning_tolerance
            print(conditioning(args.fmu, u, params, tol, runs.get(tol)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
