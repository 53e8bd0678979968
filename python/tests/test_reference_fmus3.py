"""FMI 3.0 FMUs this project did not export through its master: the FMI 3.0 faces of the
reference-shaped C test FMUs (fmi-import/tests/c/reference: modelDescription3.xml and
fmu_base3.c, after the standard's Reference FMUs), built by the test-support crate's
`reference-fmu`, valid for fmpy's validate_fmu, and run by fmpy (FMU3Slave, FMU3Model with
CVode) and by cosim on the same grid: Co-Simulation alike to rounding, Model Exchange within
the integrators' tolerances, arrays (StateSpace) and every integer and float type (Feedthrough)
included.
"""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT

COSIM = REPO_ROOT / "target" / "release" / "cosim"
#: model: (stop time, communication step, recorded outputs as cosim names them)
CASES = {
    "Dahlquist": (5.0, 0.1, ["x"]),
    "BouncingBall": (3.0, 0.01, ["h", "v"]),
    "StateSpace": (5.0, 0.1, ["y[1]", "y[2]"]),
    "Feedthrough": (
        2.0,
        0.25,
        [
            "Float64_continuous_output",
            "Float32_continuous_output",
            "Int8_output",
            "UInt64_output",
            "Enumeration_output",
            "Boolean_output",
            "counter",
        ],
    ),
}
#: Feedthrough's inputs, set before initialization in both masters.
FEEDTHROUGH_STARTS = {
    "Float64_continuous_input": 2.5,
    "Float32_continuous_input": 0.1,
    "Int8_input": -5,
    "UInt64_input": 9,
    "Enumeration_input": 3,
    "Boolean_input": True,
}


@pytest.fixture(scope="module")
def archives(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("reference3")
    subprocess.run(
        [
            *("cargo", "run", "--quiet", "--release", "-p", "test-support"),
            *("--bin", "reference-fmu", "--", str(folder), *CASES),
        ],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
    )
    return folder


def cosim_run(folder: Path, model: str, interface: str) -> dict[str, np.ndarray]:
    if not COSIM.is_file():
        pytest.fail(f"{COSIM} not found: build it with cargo build --release -p cosim")
    stop, step, outputs = CASES[model]
    starts = FEEDTHROUGH_STARTS if model == "Feedthrough" else {}
    parameters = "".join(f"{k} = {str(v).lower()}\n" for k, v in starts.items())
    record = ", ".join(f'"m.{o}"' for o in outputs)
    scenario = folder / f"{model}_{interface}.toml"
    scenario.write_text(
        f"format = 2\n[experiment]\nstep = {step}\nstop = {stop}\n"
        f'[[fmu]]\nname = "m"\npath = "{model}3.fmu"\ninterface = "{interface}"\n'
        f"[fmu.parameters]\n{parameters}"
        f"[record]\noutputs = [{record}]\n"
    )
    out = folder / f"{model}_{interface}.csv"
    subprocess.run(
        [str(COSIM), "run", scenario.name, "--out", out.name, "--tolerance", "1e-10"],
        cwd=folder,
        check=True,
        capture_output=True,
    )
    with out.open() as f:
        rows = list(csv.reader(f))
    header = [h.removeprefix("m.") for h in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(header)}


def fmpy_run(folder: Path, model: str, interface: str) -> dict[str, np.ndarray]:
    stop, step, outputs = CASES[model]
    starts = FEEDTHROUGH_STARTS if model == "Feedthrough" else {}
    names = sorted({o.split("[")[0] for o in outputs})
    result = simulate_fmu(
        str(folder / f"{model}3.fmu"),
        fmi_type="CoSimulation" if interface == "cs" else "ModelExchange",
        stop_time=stop,
        output_interval=step,
        relative_tolerance=1e-10 if interface == "me" else None,
        start_values=starts,
        output=names,
    )
    t = result["time"]
    # fmpy records the instants before and after an event: keep the grid's rows, the last of
    # any repeated time (cosim records after an event).
    grid = np.arange(round(stop / step) + 1) * step
    rows = [np.flatnonzero(np.isclose(t, g, rtol=0, atol=1e-12))[-1] for g in grid]
    columns = {"time": t[rows]}
    for o in outputs:
        base, _, index = o.partition("[")
        values = np.asarray(result[base], dtype=float)
        columns[o] = values[rows, int(index[:-1]) - 1] if index else values[rows]
    return columns


@pytest.mark.parametrize("model", CASES)
def test_fmpy_finds_the_fmi3_faces_valid(archives, model):
    assert validate_fmu(str(archives / f"{model}3.fmu")) == []


@pytest.mark.parametrize("model", CASES)
def test_cosim_steps_fmi3_fmus_as_fmpy_does_to_rounding(archives, model):
    ours, theirs = cosim_run(archives, model, "cs"), fmpy_run(archives, model, "cs")
    np.testing.assert_allclose(ours["time"], theirs["time"], rtol=0, atol=1e-12)
    for name in CASES[model][2]:
        # The same FMU stepped over the same grid; the step sizes the two masters pass differ
        # in the last bit (cosim steps from grid point to grid point, fmpy by a fixed
        # interval), and these models' steps are exact functions of it.
        size = np.max(np.abs(theirs[name]))
        assert np.max(np.abs(ours[name] - theirs[name])) <= 1e-13 * size, name
    moving = [n for n in CASES[model][2] if np.ptp(ours[n]) > 0]
    assert moving, "something changes over the run"


@pytest.mark.parametrize("model", ["Dahlquist", "BouncingBall", "StateSpace"])
def test_cosim_integrates_fmi3_model_exchange_as_cvode_does(archives, model):
    ours, theirs = cosim_run(archives, model, "me"), fmpy_run(archives, model, "me")
    for name in CASES[model][2]:
        size = np.max(np.abs(theirs[name]))
        worst = np.max(np.abs(ours[name] - theirs[name]))
        # The ball's velocity jumps at each bounce: both locate the bounces to their event
        # tolerances, so compare it at the bounce's scale (g times a located time).
        bound = 5e-8 if name != "v" else 1e-6
        assert worst <= bound * size, f"{name}: {worst:.3g} of {size:.3g}"
