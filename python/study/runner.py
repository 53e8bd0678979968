"""Running a study: batches of cases, serially or on Dask, results per batch as they arrive,
resume, the final table (CSV and Parquet).

Execution. The cases are cut into batches; each batch is one task that runs its cases with
``cosim batch`` (the Rust master: each FMU loaded once per batch, a fresh instance per case)
and returns one metrics row per case. ``serial`` runs the batches one after the other in this
process; otherwise they are Dask futures on an embedded ``LocalCluster`` (one single-threaded
worker process per core) or on the cluster at ``scheduler``. The files a batch needs (the
``cosim`` binary, the FMUs, the base scenario) go to every worker once, through a worker
plugin (so a worker that joins or is restarted gets them too); the worker module goes by value.
A batch whose worker dies is run again elsewhere by the scheduler; a batch that raises is
retried ``retries`` times.

Nothing lost. Every finished batch is written at once to ``OUT/parts/`` (atomically); with
``resume`` a study reads the parts, checks they belong to the same study (the digest of the
study file, the scenario and the FMUs) and runs only the cases that are missing. Each case's
row depends only on the study file and its index, so the table is the same, bit for bit,
however the cases were batched, scheduled, interrupted and resumed.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import spec as specmod
from . import worker


def _checkout() -> Path | None:
    """The servo-fmus checkout this package runs from (an editable install, or PYTHONPATH set
    to its python/ folder); None when the package is installed elsewhere."""
    root = Path(__file__).resolve().parents[2]
    return (
        root if (root / "Cargo.toml").is_file() and (root / "python" / "study").is_dir() else None
    )


REPO = _checkout()


class RunError(RuntimeError):
    pass


def find_cosim(explicit: str | None = None) -> Path:
    """The ``cosim`` binary: ``explicit``, ``$COSIM``, the checkout's release build, or
    ``cosim`` on the PATH."""
    build = REPO / "target" / "release" / "cosim" if REPO else None
    for candidate in (explicit, os.environ.get("COSIM"), build, shutil.which("cosim")):
        if candidate and Path(candidate).is_file():
            return Path(candidate).resolve()
    raise RunError(
        "the cosim binary was not found: build it with `cargo build --release -p "
        "cosim` (target/release/cosim), or give --cosim PATH or $COSIM"
    )


def base_scenario_text(study: specmod.Study) -> str:
    """The base scenario as the bundle holds it: FMU paths are bare file names beside it."""
    text = specmod.case_scenario(study, None, fmu_dir=Path("."))
    return text


def make_bundle(study: specmod.Study, cosim: Path, local: bool) -> dict:
    """What a worker needs: the cosim binary, the FMUs and the base scenario. ``local``: the
    files stay where they are (serial runs) — otherwise their bytes travel."""
    files = {"cosim": cosim.read_bytes()}
    for name in study.fmus:
        files[study.fmus[name].name] = study.fmus[name].read_bytes()
    scenario = base_scenario_text(study)
    h = hashlib.sha256(scenario.encode())
    for name in sorted(files):
        h.update(name.encode())
        h.update(files[name])
    digest = h.hexdigest()
    bundle = {"digest": digest, "scenario": scenario, "files": files}
    if local:
        folder = worker.materialize(bundle)
        return {"digest": digest, "dir": str(folder)}
    return bundle


@dataclass
class Outcome:
    """What a run did."""

    table: list[dict]
    out: Path
    ran: int = 0  # cases run now (not read from parts)
    failed: int = 0
    wall: float = 0.0  # s, the execution (after set-up)
    cosim_wall: float = 0.0  # s, summed over cases, as cosim measured them
    batches: int = 0
    pids: set = field(default_factory=set)


def _columns(study: specmod.Study) -> list[str]:
    return ["case", *(q.name for q in study.quantities), *specmod.METRIC_COLUMNS]


def _manifest(study: specmod.Study) -> dict:
    return {"study": str(study.path), "digest": study.digest(), "cases": study.n_cases}


def _read_parts(parts: Path) -> dict[int, dict]:
    rows: dict[int, dict] = {}
    for p in sorted(parts.glob("*.json")):
        for k, row in json.loads(p.read_text()).items():
            rows[int(k)] = row
    return rows


def _write_part(parts: Path, ids: list[int], rows: dict[int, dict]):
    name = f"{min(ids):07d}-{max(ids):07d}-{len(ids)}.json"
    tmp = parts / (name + ".tmp")
    tmp.write_text(json.dumps({str(i): rows[i] for i in ids}))
    os.replace(tmp, parts / name)


def _batches(ids: list[int], size: int) -> list[list[int]]:
    return [ids[k : k + size] for k in range(0, len(ids), size)]


def run(
    study: specmod.Study,
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    resume: bool = False,
    fresh: bool = False,
    batch_size: int | None = None,
    cosim: str | None = None,
    progress: bool = True,
    on_batch=None,
    client=None,
) -> Outcome:
    """Runs ``study`` into folder ``out`` (``parts/``, ``results.csv``, ``results.parquet``)."""
    out = Path(out)
    parts = out / "parts"
    manifest = _manifest(study)
    if parts.is_dir() and any(parts.glob("*.json")):
        old = (
            json.loads((out / "manifest.json").read_text())
            if (out / "manifest.json").is_file()
            else {}
        )
        if fresh:
            shutil.rmtree(parts)
        elif not resume:
            raise RunError(
                f"{out} holds results of an earlier run: --resume to go on with it, "
                f"--fresh to start again"
            )
        elif old.get("digest") != manifest["digest"]:
            raise RunError(
                f"{out}: the results there are of another study or of changed "
                f"files (study, scenario or FMUs): cannot --resume; use --fresh"
            )
    parts.mkdir(parents=True, exist_ok=True)
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    rows = _read_parts(parts)
    todo = [i for i in range(study.n_cases) if i not in rows]
    n_workers = workers or os.cpu_count() or 1
    size = batch_size or study.batch_size or max(1, min(50, math.ceil(len(todo) / (4 * n_workers))))
    batches = _batches(todo, size)
    outcome = Outcome(table=[], out=out)
    binary = find_cosim(cosim)
    spec = study.metrics

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=study.n_cases,
            initial=study.n_cases - len(todo),
            unit="case",
            desc=study.path.stem,
            file=sys.stderr,
            dynamic_ncols=True,
            smoothing=0.1,
        )
    failed_before = sum(1 for r in rows.values() if r.get("failed"))

    def done(ids, result):
        got = result["rows"]
        for i in ids:
            rows[i] = got[i]
        _write_part(parts, ids, rows)
        outcome.ran += len(ids)
        outcome.failed += sum(1 for i in ids if got[i]["failed"])
        outcome.cosim_wall += result["cosim_wall"]
        outcome.batches += 1
        outcome.pids.add(result["pid"])
        if bar is not None:
            bar.set_postfix(failed=failed_before + outcome.failed, refresh=False)
            bar.update(len(ids))
        if on_batch is not None:
            on_batch(outcome)

    try:
        if serial:
            bundle = make_bundle(study, binary, local=True)
            began = time.perf_counter()
            for ids in batches:
                done(ids, worker.run_batch(bundle, specmod.cases_toml(study, ids), ids, spec))
            outcome.wall = time.perf_counter() - began
        elif batches:
            outcome.wall = _run_dask(
                study, batches, binary, spec, done, scheduler, n_workers, client
            )
    finally:
        if bar is not None:
            bar.close()

    outcome.table = assemble(study, rows)
    write_table(study, outcome.table, out)
    return outcome


def _run_dask(study, batches, binary, spec, done, scheduler, n_workers, client) -> float:
    import cloudpickle
    from distributed import Client, LocalCluster, as_completed

    cloudpickle.register_pickle_by_value(worker)
    bundle = make_bundle(study, binary, local=False)
    own = []
    try:
        if client is None:
            if scheduler:
                client = Client(scheduler)
            else:
                cluster = LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
                own.append(cluster)
                client = Client(cluster)
            own.insert(0, client)
        client.register_plugin(
            worker.files_plugin(bundle), name=f"servo-study-{bundle['digest'][:20]}"
        )
        ref = {"digest": bundle["digest"]}
        began = time.perf_counter()
        task = worker.task_function()
        futures = {}
        for ids in batches:
            f = client.submit(
                task,
                ref,
                specmod.cases_toml(study, ids),
                ids,
                spec,
                retries=study.retries,
                pure=False,
                key=f"batch-{bundle['digest'][:10]}-{ids[0]}-{len(ids)}",
            )
            futures[f] = ids
        for f in as_completed(futures):
            # Consumed results are released at once: the workers keep no batch's rows, so
            # their memory stays flat however many cases a study has.
            ids = futures.pop(f)
            result = f.result()
            f.release()
            done(ids, result)
        return time.perf_counter() - began
    finally:
        for thing in own:
            thing.close()


# ------------------------------------------------------------------------------------------
# The table
# ------------------------------------------------------------------------------------------


def assemble(study: specmod.Study, rows: dict[int, dict]) -> list[dict]:
    """One row per case, in case order: the index, the quantities' values, the metrics."""
    table = []
    for i in range(study.n_cases):
        if i not in rows:
            continue
        row = {"case": i, **study.case(i)}
        row.update({k: rows[i].get(k) for k in specmod.METRIC_COLUMNS})
        table.append(row)
    return table


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_table(study: specmod.Study, table: list[dict], out: Path):
    """``results.csv`` (floats in shortest round-trip form, empty cells for no value) and
    ``results.parquet`` (units in the schema's field metadata)."""
    cols = _columns(study)
    with (out / "results.csv.tmp").open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for row in table:
            w.writerow([_cell(row[c]) for c in cols])
    os.replace(out / "results.csv.tmp", out / "results.csv")

    import pyarrow as pa
    import pyarrow.parquet as pq

    units = {q.name: q.unit for q in study.quantities} | dict(specmod.METRIC_COLUMNS)
    types = {
        "case": pa.int64(),
        "oscillating": pa.bool_(),
        "cavitation": pa.bool_(),
        "failed": pa.bool_(),
        "failure_stage": pa.string(),
        "failure": pa.string(),
    }
    fields, arrays = [], []
    for c in cols:
        values = [row[c] for row in table]
        ty = types.get(c)
        if ty is None:
            if values and all(isinstance(v, str) for v in values):
                ty = pa.string()
            elif values and all(isinstance(v, bool) for v in values):
                ty = pa.bool_()
            elif values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
                ty = pa.int64()
            else:
                ty = pa.float64()
                values = [float("nan") if v is None else float(v) for v in values]
        fields.append(pa.field(c, ty, metadata={"unit": units.get(c, "")}))
        arrays.append(pa.array(values, type=ty))
    schema = pa.schema(
        fields, metadata={"study": study.path.name, "description": study.description}
    )
    pq.write_table(pa.Table.from_arrays(arrays, schema=schema), out / "results.parquet.tmp")
    os.replace(out / "results.parquet.tmp", out / "results.parquet")


def read_table(path: Path) -> list[dict]:
    """``results.csv`` back as rows of typed values."""
    with Path(path).open(newline="") as f:
        reader = csv.DictReader(f)
        table = []
        for row in reader:
            parsed = {}
            for k, v in row.items():
                if v == "":
                    parsed[k] = None
                elif v in ("true", "false"):
                    parsed[k] = v == "true"
                else:
                    try:
                        parsed[k] = int(v)
                    except ValueError:
                        try:
                            parsed[k] = float(v)
                        except ValueError:
                            parsed[k] = v
            table.append(parsed)
    return table
