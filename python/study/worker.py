"""What runs on a worker: one batch of cases through ``cosim batch``, and the metrics of each
case from its trajectory.

This module needs only the standard library and numpy, and is sent to Dask workers by value
(cloudpickle), together with a *bundle* of the files a batch needs (the ``cosim`` binary,
the FMUs, the base scenario): a worker needs no checkout, no build and no shared file system,
only the pinned Python packages (studies/README.md, "On an existing cluster").
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

# ------------------------------------------------------------------------------------------
# Metrics (units SI; definitions in studies/README.md, "Metrics")
# ------------------------------------------------------------------------------------------

NAN = float("nan")


def _settling_time(t: np.ndarray, e: np.ndarray, band: float) -> float:
    """The time after which ``e`` (≥ 0) stays ≤ band, interpolated between the last sample
    above the band and the next; ``t[0]`` if it never leaves it, NaN if the last is above."""
    above = np.flatnonzero(e > band)
    if above.size == 0:
        return float(t[0])
    k = int(above[-1])
    if k + 1 >= e.size:
        return NAN
    a, b = float(e[k]), float(e[k + 1])
    s = (a - band) / (a - b) if a > b else 0.0
    return float(t[k] + min(max(s, 0.0), 1.0) * (t[k + 1] - t[k]))


def _oscillation(t: np.ndarray, x: np.ndarray) -> tuple[float, float, float, int]:
    """Half peak-to-peak amplitude, mean-crossing frequency (NaN with < 3 crossings), the
    amplitude ratio of the window's second half to its first, and the crossing count."""
    if x.size < 4:
        return 0.0, NAN, NAN, 0
    d = x - x.mean()
    amp = 0.5 * float(d.max() - d.min())
    neg = d < 0
    k = np.flatnonzero(neg[1:] != neg[:-1])
    if k.size >= 3:
        a, b = d[k], d[k + 1]
        s = np.where(a != b, a / (a - b), 0.0)
        c = t[k] + s * (t[k + 1] - t[k])
        freq = float((c.size - 1) / (2.0 * (c[-1] - c[0]))) if c[-1] > c[0] else NAN
    else:
        freq = NAN
    h = x.size // 2
    first, second = np.ptp(x[:h]), np.ptp(x[h:])
    ratio = float(second / first) if first > 0 else NAN
    return amp, freq, ratio, int(k.size)


def metrics(columns: dict[str, np.ndarray], spec: dict) -> dict:
    """The metrics of one successful run; ``columns`` by qualified name, ``time`` included."""
    t = columns["time"]
    errs = np.vstack([columns[r] for r in spec["error"]])
    abs_e = np.abs(errs).max(axis=0)
    e_peak = float(abs_e.max())
    out = {
        "e_peak": e_peak,
        "e_rms": float(math.sqrt(float(np.mean(errs * errs)))),
        "e_end": float(abs_e[-1]),
        "t_settle": _settling_time(t, abs_e, spec["settling_band"] * e_peak),
    }
    window = t >= t[-1] - spec["oscillation_window"] - 1e-12
    best = (0.0, NAN, NAN, 0)
    for row in errs:
        o = _oscillation(t[window], row[window])
        if o[0] > best[0] or best[3] == 0:
            best = o
    amp, freq, ratio, crossings = best
    out["oscillating"] = bool(
        amp >= spec["oscillation_threshold"] and crossings >= 4 and ratio >= 0.5
    )
    out["osc_amplitude"] = amp
    out["osc_frequency"] = freq

    def stack(role):
        refs = spec.get(role) or []
        return np.vstack([columns[r] for r in refs]) if refs else None

    cur = stack("current")
    out["i_peak"] = float(np.abs(cur).max()) if cur is not None else NAN
    sat = stack("saturated")
    out["saturated_fraction"] = float(np.mean(sat.max(axis=0) > 0.5)) if sat is not None else NAN
    p = stack("pressure")
    out["p_min"] = float(p.min()) if p is not None else NAN
    out["p_max"] = float(p.max()) if p is not None else NAN
    cav = stack("cavitating")
    if cav is not None:
        flags = cav.max(axis=0) > 0.5
        out["cavitation"] = bool(flags.any())
        out["cavitation_fraction"] = float(flags.mean())
    else:
        out["cavitation"], out["cavitation_fraction"] = None, NAN
    out.update(failed=False, failure_stage="", t_failure=NAN, failure="")
    return out


def failed_row(stage: str, message: str, t_failure=None) -> dict:
    row = {
        k: NAN
        for k in (
            "e_peak",
            "e_rms",
            "e_end",
            "t_settle",
            "osc_amplitude",
            "osc_frequency",
            "i_peak",
            "saturated_fraction",
            "p_min",
            "p_max",
            "cavitation_fraction",
        )
    }
    row.update(
        oscillating=None,
        cavitation=None,
        failed=True,
        failure_stage=stage,
        t_failure=NAN if t_failure is None else float(t_failure),
        failure=message,
    )
    return row


# ------------------------------------------------------------------------------------------
# The bundle and one batch
# ------------------------------------------------------------------------------------------


def materialize(bundle: dict) -> Path:
    """The folder holding the bundle's files on this machine: ``bundle["dir"]`` for a local
    bundle, else written once per machine into the temporary folder (named by the digest)."""
    if bundle.get("dir"):
        return Path(bundle["dir"])
    base = Path(tempfile.gettempdir()) / f"servo-study-{bundle['digest'][:20]}"
    if (base / "ready").is_file():
        return base
    tmp = Path(tempfile.mkdtemp(prefix=base.name + "-", dir=base.parent))
    for name, data in bundle["files"].items():
        (tmp / name).write_bytes(data)
    (tmp / "cosim").chmod(0o755)
    (tmp / "base.toml").write_text(bundle["scenario"])
    (tmp / "ready").write_text("")
    try:
        os.rename(tmp, base)
    except OSError:  # another worker process was first
        shutil.rmtree(tmp, ignore_errors=True)
    return base


def _read_batch(prefix: Path):
    """The header and the per-case lines written so far (a last partial line is dropped)."""
    index = prefix.with_name(prefix.name + ".jsonl")
    if not index.is_file():
        return None, []
    lines = index.read_text().split("\n")
    records = []
    for line in lines[1:]:
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            break
    try:
        header = json.loads(lines[0])
    except json.JSONDecodeError:
        header = None
    return header, records


def run_batch(bundle: dict, cases_text: str, ids: list[int], spec: dict) -> dict:
    """Runs the cases (``cases_text``: the cases file of ``ids``, in order) with ``cosim batch``
    and returns ``{"rows": {id: metrics row}, "cosim_wall": s, "wall": s, "host": pid}``.

    A case whose parameters are refused or whose run fails is a failed row. If ``cosim``
    itself dies (a crash inside an FMU), the case it was running is a failed row and the
    remaining ones are run again in a new process."""
    began = time.perf_counter()
    home = materialize(bundle)
    rows: dict[int, dict] = {}
    cosim_wall = 0.0
    with tempfile.TemporaryDirectory(prefix="servo-batch-") as work:
        work = Path(work)
        todo = list(ids)
        text = cases_text
        attempt = 0
        while todo:
            attempt += 1
            cases = work / f"cases{attempt}.toml"
            cases.write_text(text)
            prefix = work / f"out{attempt}"
            proc = subprocess.run(
                [
                    str(home / "cosim"),
                    "batch",
                    str(home / "base.toml"),
                    "--cases",
                    str(cases),
                    "--out",
                    str(prefix),
                ],
                capture_output=True,
                text=True,
                check=False,
            )
            header, records = _read_batch(prefix)
            if header is None:
                raise RuntimeError(
                    f"cosim batch failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}"
                )
            names = header["columns"]
            width = len(names)
            data = np.fromfile(prefix.with_name(prefix.name + ".f64"), dtype="<f8")
            for r in records:
                cosim_wall += r.get("wall") or 0.0
                if r["ok"]:
                    block = data[r["offset"] : r["offset"] + r["rows"] * width]
                    block = block.reshape(r["rows"], width)
                    cols = {n: block[:, j] for j, n in enumerate(names)}
                    rows[r["id"]] = metrics(cols, spec)
                else:
                    rows[r["id"]] = failed_row(r["stage"], r["error"], r.get("time"))
            done = {r["id"] for r in records}
            rest = [i for i in todo if i not in done]
            if not rest:
                break
            # The process ended before these cases: the first one took it down.
            crashed = rest[0]
            how = (
                f"signal {-proc.returncode}"
                if proc.returncode < 0
                else f"exit code {proc.returncode}"
            )
            rows[crashed] = failed_row(
                "crash",
                f"cosim batch died ({how}) while running this case: {proc.stderr.strip()[-500:]}",
            )
            todo = rest[1:]
            text = _subset(cases_text, todo)
    return {
        "rows": rows,
        "cosim_wall": cosim_wall,
        "wall": time.perf_counter() - began,
        "pid": os.getpid(),
    }


def _subset(cases_text: str, ids: list[int]) -> str:
    """The cases file with only the ``[[case]]`` tables of ``ids``."""
    head, *tables = cases_text.split("\n[[case]]\n")
    keep = [t for t in tables if int(t.split("\n", 1)[0].split("=", 1)[1]) in set(ids)]
    return "\n[[case]]\n".join([head, *keep]) + ("" if keep else "\n")


# ------------------------------------------------------------------------------------------
# On a Dask worker
# ------------------------------------------------------------------------------------------


def remote_batch(ref: dict, cases_text: str, ids: list[int], spec: dict) -> dict:
    """A task: :func:`run_batch` on the bundle that :func:`files_plugin` wrote on this worker."""
    folder = Path(tempfile.gettempdir()) / f"servo-study-{ref['digest'][:20]}"
    if not (folder / "ready").is_file():
        raise RuntimeError(f"the study's files are missing on this worker ({folder})")
    return run_batch({"digest": ref["digest"], "dir": str(folder)}, cases_text, ids, spec)


def task_function():
    """:func:`remote_batch` as a function Dask cannot pickle by reference: distributed first
    tries plain pickle on a task graph, which would name ``study.worker.remote_batch`` and need
    the module on the scheduler and the workers; as a function "of ``__main__``" it goes by
    value (cloudpickle), with the helpers of this module it calls (registered by value)."""
    import types

    f = types.FunctionType(
        remote_batch.__code__,
        remote_batch.__globals__,
        "remote_batch",
        remote_batch.__defaults__,
        remote_batch.__closure__,
    )
    f.__module__ = "__main__"
    f.__qualname__ = "remote_batch_by_value"
    return f


def files_plugin(bundle: dict):
    """A worker plugin that writes the bundle's files on every worker that joins the cluster,
    including one the nanny restarts after a crash."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class StudyFiles(WorkerPlugin):
        def __init__(self, bundle):
            self.bundle = bundle

        def setup(self, worker=None):
            materialize(self.bundle)

    return StudyFiles(bundle)
