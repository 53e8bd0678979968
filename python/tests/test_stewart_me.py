"""StewartPlatform.fmu as Model Exchange, through fmpy's CVode:

- the ME face follows the CS face (run at a tight tolerance) on the legs' current profile;
- the attitude quaternion's norm stays within 1e-8 of 1 over 10 s at rtol 1e-6 (the
  norm-restoring term of stewart.md "Model Exchange of StewartPlatform.fmu");
- 49 states in the physics' order, 24 event indicators.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import stewart_reference as sr
from conftest import STEWART_PLANT_FMU, require_fmu
from harness import open_slave, zoh_signal

LEGS = range(1, 7)


@pytest.fixture(scope="module")
def fmu() -> str:
    return str(require_fmu(STEWART_PLANT_FMU))


@pytest.fixture(scope="module")
def hold(fmu) -> list[float]:
    cs = simulate_fmu(
        fmu, stop_time=0.001, output_interval=1e-3, output=[f"i_hold[{k}]" for k in LEGS]
    )
    return [float(cs[f"i_hold[{k}]"][0]) for k in LEGS]


def currents(t: np.ndarray, hold: list[float]) -> np.ndarray:
    """fmpy's input table: the legs' sine currents about their hold currents, held over each
    grid step (every change an input event, as the CS master holds them)."""
    return zoh_signal([f"i_v[{k}]" for k in LEGS], t, sr.leg_current_profile(t, hold))


def test_states_and_indicators(fmu):
    md = read_model_description(fmu)
    names = [d.variable.derivative.name for d in md.derivatives]
    legs = [f"{s}[{k}]" for k in LEGS for s in ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12")]
    body = ["r[1]", "r[2]", "r[3]", "q[1]", "q[2]", "q[3]", "q[4]"]
    body += ["v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z"]
    assert names == legs + body
    assert md.numberOfEventIndicators == 24
    for d in md.derivatives:
        assert d.dependencies, d.variable.name  # listed: every rate has its Knowns


def test_me_follows_the_cs_step(fmu, hold):
    stop, dt = 0.3, 1e-3
    t = np.arange(int(round(stop / dt)) + 1) * dt
    sig = currents(t, hold)
    out = ["z", "roll", "x_p[1]", "x_p[4]", "p_1[1]", "p_2[4]"]
    me = simulate_fmu(
        fmu,
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=stop,
        output_interval=dt,
        relative_tolerance=1e-8,
        input=sig,
        output=out,
    )
    # The same held currents in CS, at a tight tolerance.
    u = sr.leg_current_profile(t, hold)
    cs = simulate_plant_leg_currents(fmu, t, u, out)
    grid = np.r_[np.diff(me["time"]) > 0, True]  # the last row of each time (after events)
    m = me[grid]
    assert m.size == t.size
    # Measured: 7e-12 m, 2e-10 rad, 7e-11 m; 0.07 Pa (CVode at 1e-8, Rodas4P at 1e-9).
    for name, tol in (("z", 1e-8), ("roll", 1e-8), ("x_p[1]", 1e-8), ("x_p[4]", 1e-8)):
        err = np.abs(m[name] - cs[name]).max()
        assert err < tol, f"{name}: {err:.3e}"
    for name in ("p_1[1]", "p_2[4]"):
        err = np.abs(m[name] - cs[name]).max()
        assert err < 50.0, f"{name}: {err:.3e} Pa"


def simulate_plant_leg_currents(fmu, t, u, out):
    """The platform in CS (tolerance 1e-9), currents u[k] set at t_k, stepped to t_k+1."""
    rec = {name: np.zeros(t.size) for name in out}
    with open_slave(fmu, "platform") as s:
        s.set_many({"tolerance": 1e-9})
        s.initialise(t[0], t[-1])
        vrs = [s.var(f"i_v[{k}]").valueReference for k in LEGS]
        outs = [s.var(n).valueReference for n in out]
        for k in range(t.size):
            s.fmu.setReal(vrs, list(u[k]))
            for name, v in zip(out, s.fmu.getReal(outs)):
                rec[name][k] = v
            if k + 1 < t.size:
                s.do_step(t[k], t[k + 1] - t[k])
    return rec


def test_the_quaternion_keeps_its_norm_over_ten_seconds(fmu, hold):
    stop, dt = 10.0, 1e-2
    t = np.arange(int(round(stop / dt)) + 1) * dt
    run = simulate_fmu(
        fmu,
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=stop,
        output_interval=dt,
        relative_tolerance=1e-6,
        input=currents(t, hold),
        output=["q[1]", "q[2]", "q[3]", "q[4]", "roll", "pitch"],
    )
    q = np.stack([np.asarray(run[f"q[{i}]"]) for i in range(1, 5)])
    drift = np.abs(np.sqrt((q**2).sum(axis=0)) - 1.0).max()
    assert drift < 1e-8, drift
    # The platform turns (the test is not of a platform at rest).
    assert np.ptp(run["roll"]) > 0.01 and np.ptp(run["pitch"]) > 0.01
