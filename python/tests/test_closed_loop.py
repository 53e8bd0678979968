"""The closed loop coupled by fmpy (python/harness) against the Rust master (cosim) on the
same scenario. Both masters set the same inputs before each step; reading outputs has no side
effect on an FMU's trajectory, so the two must agree bit for bit."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO_ROOT
from harness import cosimulate

COSIM = REPO_ROOT / "target" / "release" / "cosim"

# The Fig. 8 scenario of scenarios/fig8.toml, restated for the fmpy master.
PLANT = {"m_load": 60.0, "x_0": 0.10}
CONTROLLER = {
    "m_load": 60.0,
    "reference": "quintic",
    "reference_space": "joint",
    "x_start": 0.10,
    "x_end": 0.20,
    "t_start": 0.1,
    "duration": 0.5,
    "omega": 10 * math.pi,
    "zeta": 1.0,
}
COLUMNS = ["x_p", "v_p", "p_1", "p_2", "x_ref", "v_ref", "e", "i_v", "F_cmd"]


def rust_master(tmp_path: Path) -> np.ndarray:
    if not COSIM.is_file():
        pytest.fail(
            f"{COSIM} not found: build it with cargo build --release -p cosim", pytrace=False
        )
    out = tmp_path / "fig8.csv"
    subprocess.run(
        [str(COSIM), "run", "scenarios/fig8.toml", "--out", str(out)],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
    )
    return np.genfromtxt(out, delimiter=",", names=True)


def test_fmpy_master_reproduces_the_rust_master(tmp_path, plant_fmu, controller_fmu):
    rust = rust_master(tmp_path)
    py = cosimulate(
        plant_fmu,
        controller_fmu,
        stop_time=1.0,
        step=1e-3,
        plant_params=PLANT,
        controller_params=CONTROLLER,
    )
    assert len(rust["time"]) == len(py["time"]) == 1001
    np.testing.assert_array_equal(rust["time"], py["time"])
    for name in COLUMNS:
        differ = np.nonzero(rust[name] != py[name])[0]
        assert differ.size == 0, (
            f"{name} differs between the masters at {differ.size} points, first at "
            f"t = {py['time'][differ[0]]} s: {rust[name][differ[0]]!r} vs {py[name][differ[0]]!r}"
        )
    # The loop really moved: the piston follows the quintic to 0.20 m.
    assert abs(py["x_p"][-1] - 0.20) < 1e-4
