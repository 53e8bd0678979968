"""Benchmark (figures, not a test): cases per second of the 1-dof Monte Carlo study
(studies/monte_carlo_fig8.toml, the Fig. 8 quintic, 1 s at 1 ms) run serially in one process,
on an embedded local Dask cluster with 1 and with 2 workers, in the same run; the Dask path's
overhead per case against the direct runs; and, for scale, a `cosim run` process per case.

    .venv/bin/python python/bench_study.py [--cases N] [--batch-size B]

"direct" is the Rust master's own time per case (what `cosim batch` measures around each
case: instantiation, parameters, the run, the recording); "serial" adds the metrics in Python
and the batch process; the Dask columns add scheduling, transfer and the worker processes.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from study import runner, spec  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cases", type=int, default=400)
    ap.add_argument("--batch-size", type=int, default=50)
    ap.add_argument("--single", type=int, default=20, help="cases run as one `cosim run` each")
    args = ap.parse_args()
    study = spec.load(HERE.parent / "studies" / "monte_carlo_fig8.toml")
    study.samples = args.cases
    n = study.n_cases
    print(
        f"{n} cases of {study.path.name}, batches of {args.batch_size}, {os.cpu_count()} cores "
        f"(shared with whatever else runs)"
    )
    results = {}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for label, kw in (
            ("serial (one process)", dict(serial=True)),
            ("Dask, 1 worker", dict(workers=1)),
            ("Dask, 2 workers", dict(workers=2)),
        ):
            began = time.perf_counter()
            o = runner.run(
                study,
                tmp / label.replace(" ", "_").replace(",", ""),
                progress=False,
                batch_size=args.batch_size,
                **kw,
            )
            total = time.perf_counter() - began
            results[label] = (o.wall, total, o.cosim_wall)
            tables[label] = (o.out / "results.csv").read_bytes()
        # A process per case, for scale.
        cosim = runner.find_cosim()
        k = min(args.single, n)
        began = time.perf_counter()
        for i in range(k):
            scen = tmp / f"case{i}.toml"
            scen.write_text(spec.case_scenario(study, i))
            subprocess.run(
                [str(cosim), "run", str(scen), "--out", str(tmp / "c.csv")],
                check=True,
                capture_output=True,
            )
        per_process = (time.perf_counter() - began) / k

    same = len(set(tables.values())) == 1
    direct = results["serial (one process)"][2] / n
    print(
        f"\n{'':24s} {'cases/s':>9s} {'ms/case':>8s} {'overhead/case':>14s}   (wall incl. set-up)"
    )
    print(f"{'direct (cosim, per case)':24s} {1 / direct:9.1f} {1e3 * direct:8.2f} {'—':>14s}")
    for label, (wall, total, cw) in results.items():
        workers = 2 if "2 workers" in label else 1
        per = wall / n
        over = per * workers - cw / n
        print(
            f"{label:24s} {n / wall:9.1f} {1e3 * per:8.2f} {1e3 * over:11.2f} ms   ({total:.1f} s)"
        )
    print(
        f"{'cosim run per case':24s} {1 / per_process:9.1f} {1e3 * per_process:8.2f} "
        f"{1e3 * (per_process - direct):11.2f} ms   (process, unpacking, CSV; {k} cases)"
    )
    s1 = results["Dask, 1 worker"][0]
    s2 = results["Dask, 2 workers"][0]
    print(
        f"\nDask 1 worker against direct: {100 * (s1 / (direct * n) - 1):+.1f} % per case; "
        f"against serial: {100 * (s1 / results['serial (one process)'][0] - 1):+.1f} %"
    )
    print(f"scaling 1 -> 2 workers: {s1 / s2:.2f}x")
    print(f"tables identical (serial, 1 worker, 2 workers): {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
