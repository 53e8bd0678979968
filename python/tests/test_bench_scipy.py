"""The scipy baseline of the plant benchmark runs at the tolerances it is given: the Rust bench
passes the FMU's own rtol and per-state atol, so the two integrate to the same accuracy
contract."""

from __future__ import annotations

import argparse
import subprocess

import numpy as np
import pytest

import bench_closed_loop
import bench_scipy
from conftest import REPO_ROOT
from servo_reference import params_with


def test_atol_vector_is_used_and_changes_the_work():
    tight = bench_scipy.bench(1e-6, [1e-3] * 4 + [1e-12] * 2 + [1e-9] * 2, stop_time=0.1)
    loose = bench_scipy.bench(1e-6, [1e3] * 4 + [1e-7] * 2 + [1e-4] * 2, stop_time=0.1)
    assert tight["atol"][4] == 1e-12 and loose["atol"][0] == 1e3
    assert tight["nfev"] > loose["nfev"], (tight["nfev"], loose["nfev"])
    # Both integrate the same trajectory, to their tolerances.
    assert abs(tight["x_p_end"] - loose["x_p_end"]) < 1e-4


@pytest.mark.parametrize(
    "text", ["1,2,3", "1,1,1,1,1,1,1,0", "1,1,1,1,1,1,1,nan", "1,1,1,1,1,1,1,inf"]
)
def test_bad_atol_is_refused(text):
    with pytest.raises(argparse.ArgumentTypeError):
        bench_scipy._atol_vector(text)


def test_closed_loop_bench_uses_the_fmu_tolerances():
    """bench_closed_loop's copy of the FMU's atol rule equals what the Rust bench prints."""
    # cargo run: rebuilt when stale, wherever CARGO_TARGET_DIR puts it (built already by the
    # Rust tests, so this is quick).
    out = subprocess.run(
        [
            "cargo",
            "run",
            "--quiet",
            "--release",
            "-p",
            "hydraulic-servo",
            "--example",
            "bench_plant",
            "--",
            "--print-atol",
        ],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    rust = np.array([float(v) for v in out.strip().split(",")])
    assert rust.shape == (8,)
    np.testing.assert_allclose(bench_closed_loop.fmu_atol(params_with(), 1e-6), rust, rtol=1e-15)
