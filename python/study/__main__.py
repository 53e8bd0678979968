"""The ``study`` command (the console script of the servo-fmus package: ``.venv/bin/study``
after scripts/venv.sh, or ``study`` after ``pip install ./python``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import plots, runner
from . import spec as specmod

DESCRIPTION = """\
Design studies of the servo and Stewart scenarios: many runs of one scenario with varied
plant and controller parameters (grids and random draws), run in batches by the Rust
master (`cosim batch`) on Dask, with metrics per run, a table (CSV, Parquet) and pictures.
Format and commands: studies/README.md.
"""

EPILOG = """\
examples:
  study run studies/stability_map.toml                 # embedded local cluster, all cores
  study run studies/stability_map.toml --workers 1
  study run studies/monte_carlo_fig8.toml --scheduler tcp://10.0.0.5:8786
  study run studies/monte_carlo_fig8.toml --resume     # after an interruption
  study run studies/stability_map.toml --serial        # no Dask: one process
  study check studies/stewart_payload.toml             # read and check, run nothing
  study scenario studies/monte_carlo_fig8.toml --case 17 --out case17.toml
                                                       # then: cosim run case17.toml
  study plot studies/stability_map.toml                # the pictures again
exit codes: 0 done (failed cases are rows, not errors), 1 a bad study or a failed run,
2 usage.
"""


def _out(study: specmod.Study, given: str | None) -> Path:
    if given:
        return Path(given)
    return (runner.REPO or Path.cwd()) / "results" / "studies" / study.path.stem


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="study",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a study (default: an embedded local Dask cluster)")
    r.add_argument("study", help="the study file (TOML, studies/README.md)")
    r.add_argument(
        "--out",
        help="results folder (default results/studies/<study name>/ in the checkout, "
        "else in the current folder)",
    )
    where = r.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the existing Dask cluster at ADDRESS (tcp://host:8786)",
    )
    where.add_argument(
        "--serial",
        action="store_true",
        help="no Dask: run the batches one after the other in this process",
    )
    r.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the local cluster (default: the cores)",
    )
    r.add_argument(
        "--batch-size",
        type=int,
        metavar="N",
        help="cases per task (default: the study's [run] batch_size, else about a "
        "quarter of the cases per worker, at most 50)",
    )
    again = r.add_mutually_exclusive_group()
    again.add_argument(
        "--resume",
        action="store_true",
        help="go on with the results in --out: run only the missing cases",
    )
    again.add_argument(
        "--fresh", action="store_true", help="discard the results in --out and start again"
    )
    r.add_argument(
        "--cosim",
        metavar="PATH",
        help="the cosim binary (default: $COSIM, else the checkout's target/release/cosim, "
        "else cosim on the PATH)",
    )
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--no-plots", action="store_true", help="only the table")
    c = sub.add_parser("check", help="read and check a study file; print its cases")
    c.add_argument("study")
    s = sub.add_parser("scenario", help="one case as a standalone scenario file for cosim run")
    s.add_argument("study")
    s.add_argument("--case", type=int, required=True, metavar="INDEX")
    s.add_argument("--out", help="file to write (default: stdout)")
    p = sub.add_parser("plot", help="draw the study's pictures from its results")
    p.add_argument("study")
    p.add_argument(
        "--out",
        help="results folder (default results/studies/<study name>/ in the checkout, "
        "else in the current folder)",
    )
    args = ap.parse_args(argv)

    try:
        study = specmod.load(args.study)
        if args.command == "check":
            print(f"{study.path}: {specmod.describe(study)}")
            for i in range(min(3, study.n_cases)):
                print(f"  case {i}: " + ", ".join(f"{k} = {v!r}" for k, v in study.overrides(i)))
            return 0
        if args.command == "scenario":
            text = specmod.case_scenario(study, args.case)
            if args.out:
                Path(args.out).write_text(text)
            else:
                sys.stdout.write(text)
            return 0
        out = _out(study, args.out)
        if args.command == "plot":
            table = runner.read_table(out / "results.csv")
            for f in plots.draw(study, table, out):
                print(f"study: wrote {f}")
            return 0
        if args.workers is not None and args.workers < 1:
            ap.error("--workers must be ≥ 1")
        print(f"study: {specmod.describe(study)}", file=sys.stderr)
        o = runner.run(
            study,
            out,
            scheduler=args.scheduler,
            workers=args.workers,
            serial=args.serial,
            resume=args.resume,
            fresh=args.fresh,
            batch_size=args.batch_size,
            cosim=args.cosim,
            progress=not args.no_progress,
        )
        failed = sum(1 for row in o.table if row["failed"])
        rate = o.ran / o.wall if o.wall > 0 else float("nan")
        print(
            f"study: {len(o.table)} cases ({failed} failed); ran {o.ran} now in {o.wall:.1f} s "
            f"({rate:.1f} cases/s); wrote {out / 'results.csv'} and {out / 'results.parquet'}",
            file=sys.stderr,
        )
        if not args.no_plots:
            for f in plots.draw(study, o.table, out):
                print(f"study: wrote {f}", file=sys.stderr)
        return 0
    except (specmod.StudyError, runner.RunError) as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            "study: interrupted: the finished batches are kept; go on with --resume",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    sys.exit(main())
