"""Benchmark (figures, not a test): the memory of a Dask study's workers over many cases. The
1-dof Monte Carlo (studies/monte_carlo_fig8.toml) runs on an embedded local cluster; after
every batch each worker reports its resident set, and the largest resident set any of its
`cosim batch` processes reached; the table prints them at the start, at each tenth of the
cases and at the end, so a worker whose memory grows with the cases shows it.

    .venv/bin/python python/bench_study_memory.py [--cases N] [--workers W] [--batch-size B]
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

import psutil

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from study import runner, spec  # noqa: E402


def _probe() -> tuple[int, int]:
    """On a worker: its resident set (bytes) and its children's largest (ru_maxrss, KiB)."""
    rss = psutil.Process().memory_info().rss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    return rss, children


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch-size", type=int, default=50)
    args = ap.parse_args()
    from distributed import Client, LocalCluster

    study = spec.load(HERE.parent / "studies" / "monte_carlo_fig8.toml")
    study.samples = args.cases
    n = study.n_cases
    samples: list[tuple[int, dict]] = []
    with (
        LocalCluster(
            n_workers=args.workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
        tempfile.TemporaryDirectory() as tmp,
    ):
        samples.append((0, client.run(_probe)))
        step = max(1, n // 10)
        mark = [step]

        def on_batch(outcome):
            if outcome.ran >= mark[0] or outcome.ran == n:
                samples.append((outcome.ran, client.run(_probe)))
                mark[0] += step

        began = time.perf_counter()
        o = runner.run(
            study,
            Path(tmp) / "out",
            progress=False,
            batch_size=args.batch_size,
            client=client,
            on_batch=on_batch,
        )
        wall = time.perf_counter() - began
    print(
        f"{n} cases of {study.path.name} on {args.workers} Dask workers, batches of "
        f"{args.batch_size}: {wall:.1f} s, {o.failed} failed"
    )
    workers = sorted(samples[0][1])
    heads = "  ".join(f"worker {k + 1} RSS MB" for k in range(len(workers)))
    print(f"{'cases done':>10s}  {heads}")
    for done, probe in samples:
        cells = "  ".join(f"{probe[w][0] / 1e6:16.1f}" for w in workers)
        print(f"{done:10d}  {cells}")
    first, last = samples[0][1], samples[-1][1]
    for k, w in enumerate(workers):
        grew = (last[w][0] - first[w][0]) / 1e6
        after_first = samples[1][1][w][0] if len(samples) > 1 else first[w][0]
        print(
            f"worker {k + 1}: {grew:+.1f} MB from start to end, "
            f"{(last[w][0] - after_first) / 1e6:+.1f} MB after the first tenth; "
            f"its largest cosim batch process {last[w][1] / 1e6:.1f} MB"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
