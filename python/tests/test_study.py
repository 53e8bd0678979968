"""Design studies (python/study, studies/README.md): small studies of a few cases and short
stop times.

- a study's rows equal single runs of the same cases through `cosim run`, to the bit;
- serial, 1-worker and 2-worker local clusters, and an external scheduler with a worker that
  has no checkout, give identical tables;
- a worker killed during a study: the study completes with every case; an interrupted study
  resumed with --resume gives the same table as an uninterrupted one;
- bad study files fail before any run naming the key; a refused parameter is a failed row.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import CONTROLLER_FMU, PLANT_FMU, PYTHON_DIR, REPO_ROOT, require_fmu
from study import runner, spec, worker

COSIM = REPO_ROOT / "target" / "release" / "cosim"
SCENARIO = REPO_ROOT / "scenarios" / "achieve3_compliant_10pi.toml"

SMALL = f"""
format = 1
scenario = "{SCENARIO}"
seed = 11
samples = 3
[experiment]
stop = 0.2
[[vary]]
name = "omega"
set = "controller.omega"
unit = "rad/s"
values = [8.0, 31.41592653589793]
[[vary]]
name = "mass"
set = ["plant.m_load"]
relative = true
distribution = "normal"
mean = 1.0
std = 0.1
[[vary]]
name = "beta"
set = ["plant.beta"]
distribution = "lognormal"
median = 1.4e9
sigma = 0.2
[metrics]
error = ["controller.e"]
current = ["controller.i_v"]
saturated = ["controller.saturated"]
pressure = ["plant.p_1", "plant.p_2"]
cavitating = ["plant.cavitating"]
oscillation_window = 0.1
"""


@pytest.fixture(scope="module")
def built():
    require_fmu(PLANT_FMU)
    require_fmu(CONTROLLER_FMU)
    if not COSIM.is_file():
        pytest.fail(f"{COSIM} missing: cargo build --release -p cosim", pytrace=False)
    return COSIM


def write(tmp_path: Path, text: str, name="s.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def csv_bytes(out: Path) -> bytes:
    return (out / "results.csv").read_bytes()


def test_rows_equal_single_cosim_runs_to_the_bit(built, tmp_path):
    study = spec.load(write(tmp_path, SMALL))
    assert study.n_cases == 6
    o = runner.run(study, tmp_path / "out", serial=True, progress=False)
    for i in (0, 4):
        scen = tmp_path / f"case{i}.toml"
        scen.write_text(spec.case_scenario(study, i))
        csv_path = tmp_path / f"case{i}.csv"
        subprocess.run(
            [str(built), "run", str(scen), "--out", str(csv_path), "--qualified-names"],
            check=True,
            capture_output=True,
        )
        with csv_path.open() as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(csv_path, delimiter=",", skiprows=1, dtype=float)
        # np.loadtxt parses with float(): exact for shortest round-trip strings.
        cols = {h: data[:, j] for j, h in enumerate(header)}
        single = worker.metrics(cols, study.metrics)
        row = o.table[i]
        for k, v in single.items():
            assert repr(v) == repr(row[k]), (i, k, v, row[k])
    # The trajectories themselves: one batch of the two cases against the CSV.
    bundle = runner.make_bundle(study, built, local=True)
    home = worker.materialize(bundle)
    cases = tmp_path / "cases.toml"
    cases.write_text(spec.cases_toml(study, [0, 4]))
    subprocess.run(
        [
            str(home / "cosim"),
            "batch",
            str(home / "base.toml"),
            "--cases",
            str(cases),
            "--out",
            str(tmp_path / "b"),
        ],
        check=True,
        capture_output=True,
    )
    raw = np.fromfile(tmp_path / "b.f64", dtype="<f8")
    lines = (tmp_path / "b.jsonl").read_text().splitlines()
    width = len(json.loads(lines[0])["columns"])
    for line, i in zip(lines[1:], (0, 4)):
        r = json.loads(line)
        block = raw[r["offset"] : r["offset"] + r["rows"] * width].reshape(r["rows"], width)
        data = np.loadtxt(tmp_path / f"case{i}.csv", delimiter=",", skiprows=1)
        assert block.tobytes() == data.tobytes(), f"case {i}"
    # Parquet holds the same table.
    import pyarrow.parquet as pq

    t = pq.read_table(tmp_path / "out" / "results.parquet")
    assert t.column("case").to_pylist() == list(range(6))
    assert [repr(x) for x in t.column("e_peak").to_pylist()] == [repr(r["e_peak"]) for r in o.table]
    assert t.schema.field("e_peak").metadata[b"unit"] == b"m"


def test_serial_one_and_two_workers_give_identical_tables(built, tmp_path):

    study = spec.load(write(tmp_path, SMALL))
    runner.run(study, tmp_path / "serial", serial=True, progress=False, batch_size=4)
    ref = csv_bytes(tmp_path / "serial")
    for n, size in ((1, 2), (2, 1)):
        o = runner.run(study, tmp_path / f"w{n}", workers=n, progress=False, batch_size=size)
        assert csv_bytes(tmp_path / f"w{n}") == ref, f"{n} workers"
        assert len(o.pids) <= n
    # Parquet too, byte for byte (Table.equals would call NaN unequal to itself).
    assert (tmp_path / "w2" / "results.parquet").read_bytes() == (
        tmp_path / "serial" / "results.parquet"
    ).read_bytes()


def test_external_scheduler_and_a_worker_without_the_checkout(built, tmp_path):
    """--scheduler: a scheduler and a worker started apart, the worker in another folder with
    no python/ on its path: the FMUs, cosim and the worker code come from the client."""
    study = spec.load(write(tmp_path, SMALL))
    runner.run(study, tmp_path / "serial", serial=True, progress=False)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    bindir = Path(sys.executable).parent
    sched_file = tmp_path / "scheduler.json"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    procs = [
        subprocess.Popen(
            [
                str(bindir / "dask"),
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(sched_file),
            ],
            cwd=elsewhere,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        for _ in range(200):
            if sched_file.is_file() and sched_file.stat().st_size > 0:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(
            subprocess.Popen(
                [
                    str(bindir / "dask"),
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--nworkers",
                    "1",
                    "--no-dashboard",
                ],
                cwd=elsewhere,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        )
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=60)
            path = client.run(lambda: __import__("sys").path)
            assert not any(str(PYTHON_DIR) == p for p in next(iter(path.values())))
        runner.run(study, tmp_path / "remote", scheduler=address, progress=False, batch_size=2)
        assert csv_bytes(tmp_path / "remote") == csv_bytes(tmp_path / "serial")
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@contextlib.contextmanager
def two_workers():
    """A client of an embedded cluster of two single-threaded worker processes."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def test_a_killed_worker_loses_no_case(built, tmp_path):
    text = SMALL.replace("samples = 3", "samples = 8").replace("stop = 0.2", "stop = 0.4")
    study = spec.load(write(tmp_path, text))
    runner.run(study, tmp_path / "serial", serial=True, progress=False)
    killed = []
    with two_workers() as client:

        def kill_one(outcome):
            if killed:
                return
            busy = [w for w, tasks in client.processing().items() if tasks]
            if not busy:
                return
            pids = client.run(os.getpid, workers=[busy[0]])
            pid = pids[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

        o = runner.run(
            study,
            tmp_path / "killed",
            progress=False,
            batch_size=1,
            on_batch=kill_one,
            client=client,
        )
    assert killed, "no worker was killed"
    assert len(o.table) == study.n_cases == 16
    assert not any(r["failed"] for r in o.table)
    assert csv_bytes(tmp_path / "killed") == csv_bytes(tmp_path / "serial")


def test_the_workers_keep_no_results_of_consumed_batches(built, tmp_path):
    """A study's workers hold no batch's rows once the runner has them: their memory does not
    grow with the cases (python/bench_study_memory.py measures it over 10,000)."""

    study = spec.load(write(tmp_path, SMALL.replace("samples = 3", "samples = 6")))
    held = []
    with two_workers() as client:

        def count(dask_worker):
            return len(dask_worker.data)

        o = runner.run(
            study,
            tmp_path / "out",
            progress=False,
            batch_size=1,
            client=client,
            on_batch=lambda _: held.append(sum(client.run(count).values())),
        )
        # The releases reach the workers asynchronously: wait for them, boundedly.
        deadline = time.monotonic() + 10
        while sum(client.run(count).values()) and time.monotonic() < deadline:
            time.sleep(0.05)
        left = sum(client.run(count).values())
    assert o.ran == study.n_cases == 12 and len(held) == 12
    # At the last batch every task had finished: only what was not yet released may remain
    # (keeping every result, the workers held all 12).
    assert held[-1] <= 2, held
    assert left == 0, f"the workers still hold {left} results"


def test_interrupted_study_resumes_to_the_same_table(built, tmp_path):
    text = SMALL.replace("samples = 3", "samples = 15")
    path = write(tmp_path, text)
    study = spec.load(path)
    runner.run(study, tmp_path / "whole", serial=True, progress=False)
    out = tmp_path / "cut"
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    cmd = [
        sys.executable,
        "-m",
        "study",
        "run",
        str(path),
        "--out",
        str(out),
        "--serial",
        "--batch-size",
        "1",
        "--no-progress",
        "--no-plots",
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    parts = out / "parts"
    deadline = time.time() + 60
    while time.time() < deadline and not (parts.is_dir() and len(list(parts.glob("*.json"))) >= 2):
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    n_parts = len(list(parts.glob("*.json")))
    assert 2 <= n_parts < study.n_cases, n_parts
    assert not (out / "results.csv").exists()
    again = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    assert again.returncode == 1 and "--resume" in again.stderr, again.stderr
    resumed = subprocess.run(
        [*cmd, "--resume"], env=env, capture_output=True, text=True, check=False
    )
    assert resumed.returncode == 0, resumed.stderr
    assert f"ran {study.n_cases - n_parts} now" in resumed.stderr, resumed.stderr
    assert csv_bytes(out) == csv_bytes(tmp_path / "whole")
    # A changed study is not resumed into the same folder.
    write(tmp_path, text.replace("seed = 11", "seed = 12"))
    bad = subprocess.run([*cmd, "--resume"], env=env, capture_output=True, text=True, check=False)
    assert bad.returncode == 1 and "another study" in bad.stderr, bad.stderr


BAD = [
    (
        'set = "controller.omega"',
        'set = "controller.omgea"',
        "vary[0] (omega).set",
        "unknown parameter",
    ),
    ('set = "controller.omega"', 'set = "ctrl.omega"', "vary[0] (omega).set", "no FMU instance"),
    ('set = "controller.omega"', 'set = "plant.x_p"', "vary[0] (omega).set", "not a parameter"),
    (
        'distribution = "normal"',
        'distribution = "gauss"',
        "vary[1] (mass).distribution",
        "unknown distribution",
    ),
    ("std = 0.1", "std = -0.1", "vary[1] (mass).distribution", "must be > 0"),
    ("std = 0.1", 'std = "wide"', "vary[1] (mass).std", "must be a number"),
    (
        "mean = 1.0\nstd = 0.1",
        "mean = 1.0\nstd = 0.1\nlow = 0.5",
        "vary[1] (mass).low",
        "not an argument of normal",
    ),
    ("values = [8.0, 31.41592653589793]", "values = []", "vary[0] (omega).values", "empty grid"),
    (
        "values = [8.0, 31.41592653589793]",
        'values = [8.0, "fast"]',
        "vary[0] (omega).values",
        "cannot set controller.omega (Real)",
    ),
    (
        "values = [8.0, 31.41592653589793]",
        "range = { start = 1, stop = 2, num = 0 }",
        "vary[0] (omega).range.num",
        "empty grid",
    ),
    ("seed = 11", "seed = 1.5", "seed", "must be an integer"),
    ("seed = 11", "", "seed", "random quantities need a seed"),
    ("format = 1", "format = 9", "format", "unsupported study format 9"),
    (
        'error = ["controller.e"]',
        'error = ["controller.err"]',
        "metrics.error",
        "unknown parameter",
    ),
    ("stop = 0.2", 'stop = 0.2\nstep = "x"', "experiment.step", "a number"),
    ("[metrics]", "[metrics]\nfoo = 1", "metrics.foo", "unknown key"),
]


@pytest.mark.parametrize("old,new,key,message", BAD, ids=[b[2] + ":" + b[3] for b in BAD])
def test_bad_study_files_fail_before_any_run_naming_the_key(
    built, tmp_path, old, new, key, message
):
    assert old in SMALL
    path = write(tmp_path, SMALL.replace(old, new, 1))
    with pytest.raises(spec.StudyError) as e:
        spec.load(path)
    assert f"{path}: {key}: " in str(e.value), str(e.value)
    assert message in str(e.value), str(e.value)


def test_bad_study_file_through_the_command(built, tmp_path):
    path = write(tmp_path, SMALL.replace('set = "controller.omega"', 'set = "controller.omgea"'))
    r = subprocess.run(
        [sys.executable, "-m", "study", "run", str(path), "--out", str(tmp_path / "o"), "--serial"],
        env=dict(os.environ, PYTHONPATH=str(PYTHON_DIR)),
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 1
    assert "vary[0] (omega).set: controller.omgea: unknown parameter" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()
    h = subprocess.run(
        [sys.executable, "-m", "study", "--help"],
        env=dict(os.environ, PYTHONPATH=str(PYTHON_DIR)),
        capture_output=True,
        text=True,
        check=False,
    )
    assert h.returncode == 0 and "study run" in h.stdout and "studies/README.md" in h.stdout
    h = subprocess.run(
        [sys.executable, "-m", "study", "run", "--help"],
        env=dict(os.environ, PYTHONPATH=str(PYTHON_DIR)),
        capture_output=True,
        text=True,
        check=False,
    )
    assert "--scheduler" in h.stdout and "--resume" in h.stdout


def test_a_refused_parameter_is_a_failed_row(built, tmp_path):
    text = SMALL.replace("""values = [8.0, 31.41592653589793]""", "values = [8.0, -5.0]")
    study = spec.load(write(tmp_path, text))
    o = runner.run(study, tmp_path / "out", serial=True, progress=False)
    assert len(o.table) == 6
    bad = [r for r in o.table if r["omega"] == -5.0]
    good = [r for r in o.table if r["omega"] == 8.0]
    assert len(bad) == 3 and all(r["failed"] and r["failure_stage"] == "setup" for r in bad)
    assert all("omega" in r["failure"] for r in bad), bad[0]["failure"]
    assert all(not r["failed"] and r["e_peak"] > 0 for r in good)
    rows = runner.read_table(tmp_path / "out" / "results.csv")
    assert [r["failed"] for r in rows] == [r["failed"] for r in o.table]


def test_cases_are_reproducible_from_the_file_and_the_index(built, tmp_path):
    study = spec.load(write(tmp_path, SMALL))
    rng = np.random.default_rng([11, 4])
    mass, beta = rng.normal(1.0, 0.1), 1.4e9 * np.exp(0.2 * rng.standard_normal())
    assert study.case(4) == {"omega": 31.41592653589793, "mass": mass, "beta": beta}
    assert study.overrides(4)[1] == ("plant.m_load", 60.0 * mass)
    assert [study.case(i)["omega"] for i in range(6)] == [8.0] * 3 + [31.41592653589793] * 3
