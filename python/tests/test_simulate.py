"""Both FMUs run under fmpy.simulate_fmu for their default experiment; the plant's interface
carries the spec's names, causalities, units and display units."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from servo_reference import DEFAULT_PARAMS, params_with, simulate

# plant.md "Interface": variable -> (unit, display unit)
PLANT_UNITS = {
    "i_v": ("A", "mA"),
    "x_p": ("m", "mm"),
    "p_1": ("Pa", "bar"),
    "p_2": ("Pa", "bar"),
    "p_C11": ("Pa", "bar"),
    "p_C12": ("Pa", "bar"),
    "p_P": ("Pa", "bar"),
    "p_R": ("Pa", "bar"),
    "Q_11": ("m3/s", "l/min"),
    "Q_12": ("m3/s", "l/min"),
    "Q_s": ("m3/s", "l/min"),
    "Q_T": ("m3/s", "l/min"),
    "phi": ("rad", "deg"),
    "y_tip": ("m", "mm"),
    "i_hold": ("A", "mA"),
    # parameters of the same quantities
    "p_s": ("Pa", "bar"),
    "p_T": ("Pa", "bar"),
    "Q_N": ("m3/s", "l/min"),
    "i_N": ("A", "mA"),
    "x_0": ("m", "mm"),
    "stroke": ("m", "mm"),
}
# FMI 2.0 display value = factor * value + offset
DISPLAY_FACTORS = {"mA": 1e3, "mm": 1e3, "bar": 1e-5, "l/min": 6e4, "deg": 180 / math.pi}
PLANT_OUTPUTS = [
    "x_p",
    "v_p",
    "p_1",
    "p_2",
    "p_C11",
    "p_C12",
    "Q_11",
    "Q_12",
    "Q_s",
    "Q_T",
    "p_P",
    "p_R",
    "F_p",
    "F_fr",
    "phi",
    "y_tip",
    "cavitating",
]
CONTROLLER_OUTPUTS = ["i_v", "x_ref", "v_ref", "a_ref", "e", "F_cmd", "saturated"]


def default_experiment(md):
    de = md.defaultExperiment
    assert de is not None, "no DefaultExperiment in modelDescription.xml"
    return float(de.startTime or 0.0), float(de.stopTime), float(de.stepSize)


def check_run(path, expected_outputs):
    md = read_model_description(str(path))
    start, stop, step = default_experiment(md)
    assert (start, stop, step) == pytest.approx((0.0, 1.0, 1e-3))
    result = simulate_fmu(str(path))
    names = result.dtype.names
    for name in expected_outputs:
        assert name in names, f"output {name} not recorded; have {names}"
    t = result["time"]
    assert t[0] == pytest.approx(0.0) and t[-1] == pytest.approx(1.0)
    assert len(t) == pytest.approx(1001, abs=1)
    for name in names:
        if result[name].dtype.kind == "f":
            assert np.all(np.isfinite(result[name])), f"{name} is not finite"
    return md, result


def test_plant_default_experiment(plant_fmu):
    md, r = check_run(plant_fmu, PLANT_OUTPUTS)
    # i_v keeps its start value 0: a constant current next to the hold current. The piston
    # must not run off; compare with the reference model on the same grid.
    i_v = next(v for v in md.modelVariables if v.name == "i_v")
    assert float(i_v.start) == 0.0
    ref = simulate(np.zeros(len(r["time"])), r["time"], params_with(), rtol=1e-10)
    assert np.max(np.abs(r["x_p"] - ref["x_p"])) < 1e-6
    assert np.max(np.abs(r["p_1"] - ref["p_1"])) < 1e3
    assert np.max(np.abs(r["p_2"] - ref["p_2"])) < 1e3
    assert not r["cavitating"].any()


def test_controller_default_experiment(controller_fmu):
    md, r = check_run(controller_fmu, CONTROLLER_OUTPUTS)
    i_max = float(next(v for v in md.modelVariables if v.name == "i_max").start)
    assert np.all(np.abs(r["i_v"]) <= i_max * (1 + 1e-12))
    # the default reference is the quintic 0.10 -> 0.20 m from 0.1 s over 0.5 s
    s = np.clip((r["time"] - 0.1) / 0.5, 0, 1)
    x_ref = 0.10 + 0.10 * (10 * s**3 - 15 * s**4 + 6 * s**5)
    np.testing.assert_allclose(r["x_ref"], x_ref, rtol=0, atol=1e-10)


def test_plant_interface(plant_fmu):
    md = read_model_description(str(plant_fmu))
    vars_ = {v.name: v for v in md.modelVariables}
    causality = {name: vars_[name].causality for name in vars_}
    assert causality.get("i_v") == "input"
    for name in PLANT_OUTPUTS:
        assert causality.get(name) == "output", name
    for name in ("K_1", "i_hold"):
        assert causality.get(name) == "calculatedParameter", name
    for name, default in DEFAULT_PARAMS.items():
        assert causality.get(name) == "parameter", name
        assert float(vars_[name].start) == pytest.approx(default, rel=1e-4), name
    assert float(vars_["tolerance"].start) == pytest.approx(1e-6)
    units = {u.name: u for u in md.unitDefinitions}
    for name, (unit, display) in PLANT_UNITS.items():
        v = vars_[name]
        declared = v.declaredType
        got_unit = v.unit or (declared.unit if declared else None)
        got_display = v.displayUnit or (declared.displayUnit if declared else None)
        assert (got_unit, got_display) == (unit, display), name
        assert unit in units, f"unit {unit} not in UnitDefinitions"
        du = {d.name: d for d in units[unit].displayUnits}
        assert display in du, f"display unit {display} not defined for {unit}"
        assert du[display].factor == pytest.approx(DISPLAY_FACTORS[display], rel=1e-9), display
        assert du[display].offset == 0.0
