"""The Stewart platform FMUs through fmpy: the plant against the independent scipy model
(stewart_reference) on a current profile that moves every leg both ways, and the closed loop
of the fmpy harness against the Rust master (cosim) on scenarios/stewart_combined.toml.

stewart.md "Plant", "Accuracy": legs within 1 um and 0.01 bar, pose within 1 um and 1 urad
of a tight-tolerance solution, at the FMU's default tolerance."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

import stewart_reference as sr
from conftest import REPO_ROOT
from harness import cosimulate_connected

COSIM = REPO_ROOT / "target" / "release" / "cosim"
LEGS = range(1, 7)
POSE = ("x", "y", "z", "roll", "pitch", "yaw")
X_TOL, P_TOL, ANGLE_TOL = 1e-6, 1e3, 1e-6  # m, Pa, rad


@pytest.fixture(scope="module")
def open_loop(stewart_plant_fmu):
    """0.5 s of the reference model's leg profile through the FMU (ZOH) and the model."""
    p = sr.params_with()
    eq = sr.equilibrium(p)
    t = np.arange(501) * 1e-3
    u = sr.leg_current_profile(t, eq["i_hold"])
    ref = sr.fmu_columns(sr.simulate(u, t, p, rtol=1e-8))
    record = list(POSE)
    record += [f"{n}[{k}]" for n in ("x_p", "p_1", "p_2", "i_hold") for k in LEGS]
    fmu = _drive(stewart_plant_fmu, t, u, record)
    return t, u, ref, fmu, eq


def _drive(path, t, u, record):
    """The plant alone: at each t_k set i_v[k] = u[k] and step (the harness's FMU2Slave)."""
    from harness import open_slave

    with open_slave(path, "platform") as plant:
        plant.initialise(t[0], t[-1])
        rec = {name: np.zeros(t.size) for name in record}
        vrs = [plant.var(n).valueReference for n in record]
        inputs = [plant.var(f"i_v[{k}]").valueReference for k in LEGS]
        for j in range(t.size):
            for name, v in zip(record, plant.fmu.getReal(vrs)):
                rec[name][j] = v
            if j + 1 < t.size:
                plant.fmu.setReal(inputs, list(u[j]))
                plant.do_step(t[j], t[j + 1] - t[j])
    return rec


def test_the_profile_moves_every_leg_both_ways(open_loop):
    _, _, ref, _, _ = open_loop
    for k in LEGS:
        v = ref[f"v_p[{k}]"]
        assert np.max(v) > 0.02 and np.min(v) < -0.02, (
            f"leg {k}: v_p within {np.min(v)}..{np.max(v)} m/s"
        )
        x = ref[f"x_p[{k}]"]
        assert np.max(x) - np.min(x) > 5e-3, f"leg {k}: x_p within {np.min(x)}..{np.max(x)} m"


def test_hold_currents_match_the_reference(open_loop):
    _, _, _, fmu, eq = open_loop
    for k in LEGS:
        assert fmu[f"i_hold[{k}]"][0] == pytest.approx(eq["i_hold"][k - 1], rel=1e-6, abs=1e-12)


def test_plant_matches_the_independent_model(open_loop):
    t, _, ref, fmu, _ = open_loop
    bounds = [(f"x_p[{k}]", X_TOL) for k in LEGS] + [
        (f"p_{i}[{k}]", P_TOL) for i in (1, 2) for k in LEGS
    ]
    bounds += [(c, X_TOL) for c in POSE[:3]] + [(c, ANGLE_TOL) for c in POSE[3:]]
    worst = []
    for name, tol in bounds:
        err = np.abs(fmu[name] - ref[name])
        k = int(np.argmax(err))
        worst.append((err[k] / tol, name, err[k], t[k]))
    worst.sort(reverse=True)
    print("worst relative to bound:", [(n, f"{e:.2e}") for _, n, e, _ in worst[:4]])
    assert worst[0][0] < 1.0, f"{worst[0][1]}: {worst[0][2]:.3e} at t = {worst[0][3]} s"


def test_fmpy_simulates_the_platform_alone(stewart_plant_fmu):
    # fmpy's own master with no inputs set: i_v = 0, a little above the (negative) hold
    # currents, so the platform drifts up slowly and stays in one piece.
    r = simulate_fmu(
        str(stewart_plant_fmu),
        stop_time=0.2,
        output_interval=1e-3,
        output=["z", "x_p[1]", "cavitating"],
    )
    assert r["z"][-1] > 0.0 and r["z"][-1] < 1e-3
    assert not r["cavitating"].any()


# --- closed loop ------------------------------------------------------------------------------

CONTROLLER = {
    "reference": "quintic",
    "x_end": 0.05,
    "z_end": 0.10,
    "pitch_end": math.radians(5.0),
    "t_start": 0.1,
    "duration": 0.5,
    "omega": 10 * math.pi,
}
CONNECTIONS = (
    [f"plant.x_p[{k}] -> controller.x_p[{k}]" for k in LEGS]
    + [f"plant.v_p[{k}] -> controller.v_p[{k}]" for k in LEGS]
    + [f"controller.i_v[{k}] -> plant.i_v[{k}]" for k in LEGS]
)
COLUMNS = (
    [f"plant.{c}" for c in POSE]
    + [f"controller.e[{k}]" for k in LEGS]
    + [f"controller.i_v[{k}]" for k in LEGS]
    + [f"plant.p_1[{k}]" for k in LEGS]
)


def test_fmpy_master_reproduces_the_rust_master(
    tmp_path, stewart_plant_fmu, stewart_controller_fmu
):
    if not COSIM.is_file():
        pytest.fail(
            f"{COSIM} not found: build it with cargo build --release -p cosim", pytrace=False
        )
    out = tmp_path / "stewart.csv"
    subprocess.run(
        [
            str(COSIM),
            "run",
            "scenarios/stewart_combined.toml",
            "--out",
            str(out),
            "--qualified-names",
        ],
        cwd=REPO_ROOT,
        check=True,
        capture_output=True,
    )
    rust = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    py = cosimulate_connected(
        {"plant": stewart_plant_fmu, "controller": stewart_controller_fmu},
        CONNECTIONS,
        COLUMNS,
        stop_time=1.0,
        step=1e-3,
        params={"controller": CONTROLLER},
    )
    np.testing.assert_array_equal(rust["time"], py["time"])
    for name in COLUMNS:
        differ = np.nonzero(rust[name] != py[name])[0]
        assert differ.size == 0, (
            f"{name} differs at {differ.size} points, first at t = {py['time'][differ[0]]} s: "
            f"{rust[name][differ[0]]!r} vs {py[name][differ[0]]!r}"
        )
    assert (
        abs(py["plant.z"][-1] - 0.10) < 1e-5 and abs(py["plant.pitch"][-1] - math.radians(5)) < 1e-5
    )
