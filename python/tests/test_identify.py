"""The `identify` command's output goes straight into fmpy: friction measured on a plant FMU
with non-default friction is identified, and the JSON it writes, given verbatim as fmpy's
``start_values``, makes the FMU reproduce the measurement (issue 6, item 4)."""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import REPO_ROOT

# The "rig": the plant with friction unlike the defaults (F_c 50, F_s 80, v_s 0.01, sigma 300).
RIG = {"F_c": 90.0, "F_s": 160.0, "v_s": 0.02, "sigma": 700.0}
OUTPUTS = ["x_p", "v_p", "F_fr"]


def identify_binary():
    """target/release/identify (built by `cargo test --release --workspace`), else a build."""
    path = REPO_ROOT / "target" / "release" / "identify"
    if not path.is_file():
        subprocess.run(
            ["cargo", "build", "--quiet", "--release", "-p", "identify"], cwd=REPO_ROOT, check=True
        )
    return path


def run_rig(plant_fmu, start_values):
    """1 s of a ±3 mA sine around the hold current, through fmpy's own simulate_fmu."""
    t = np.linspace(0.0, 1.0, 1001)
    i_v = -1.67e-5 + 3e-3 * np.sin(2 * np.pi * 3.0 * t)
    signal = np.array(list(zip(t, i_v)), dtype=[("time", float), ("i_v", float)])
    return simulate_fmu(
        str(plant_fmu),
        stop_time=1.0,
        output_interval=1e-3,
        input=signal,
        start_values=start_values,
        output=OUTPUTS,
    )


def test_identified_json_is_valid_start_values_and_reproduces_the_rig(plant_fmu, tmp_path):
    measured = run_rig(plant_fmu, RIG)
    assert np.ptp(measured["v_p"]) > 0.05, "the profile must sweep the velocity"
    csv = tmp_path / "friction.csv"
    rows = ["v [m/s],F [N],x_p [m]"] + [
        f"{float(v)!r},{float(f)!r},{float(x)!r}"
        for v, f, x in zip(measured["v_p"], measured["F_fr"], measured["x_p"])
    ]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "est"
    done = subprocess.run(
        [str(identify_binary()), "friction", str(csv), "--out", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ},
        check=False,
    )
    assert done.returncode == 0, done.stderr
    estimates = json.loads((out / "friction.json").read_text())
    for name, truth in RIG.items():
        assert estimates[name] == pytest.approx(truth, rel=0.01), name

    # Verbatim into fmpy: every key is a plant parameter name, every value SI.
    again = run_rig(plant_fmu, estimates)
    defaults = run_rig(plant_fmu, {})
    err = np.max(np.abs(again["x_p"] - measured["x_p"]))
    err_defaults = np.max(np.abs(defaults["x_p"] - measured["x_p"]))
    print(
        f"x_p: identified {err:.2e} m, defaults {err_defaults:.2e} m, "
        f"range {np.ptp(measured['x_p']):.3e} m"
    )
    assert err < 1e-3 * np.ptp(measured["x_p"]), (err, np.ptp(measured["x_p"]))
    assert err < 0.01 * err_defaults, (err, err_defaults)
