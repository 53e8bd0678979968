"""JointSpaceController.fmu as Model Exchange, through fmpy's CVode: the error integral is the
exact integral of e, the quintic's corners are time events at their exact times, saturation
is a state event at |i| = i_max, and `saturated` changes only at events."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import CONTROLLER_FMU, require_fmu

X_P = 0.1  # the piston held at the quintic's start
T_START, DURATION, X_END, I_MAX = 0.1, 0.5, 0.2, 0.015


def quintic_integral(t):
    """∫_0^t (x_ref − x_start) dt of the default quintic, in closed form."""
    dx = X_END - X_P
    s = np.clip((t - T_START) / DURATION, 0.0, 1.0)
    inside = dx * DURATION * (2.5 * s**4 - 3.0 * s**5 + s**6)
    after = dx * np.maximum(t - T_START - DURATION, 0.0)
    return inside + after


@pytest.fixture(scope="module")
def run():
    fmu = require_fmu(CONTROLLER_FMU)
    return simulate_fmu(
        str(fmu),
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=1.0,
        output_interval=1e-3,
        relative_tolerance=1e-9,
        start_values={"x_p": X_P},
        output=["z", "e", "i_v", "saturated"],
    )


def test_one_state_and_three_indicators():
    md = read_model_description(require_fmu(CONTROLLER_FMU))
    assert md.modelExchange is not None
    assert [d.variable.name for d in md.derivatives] == ["der(z)"]
    assert md.derivatives[0].variable.derivative.name == "z"
    assert md.numberOfEventIndicators == 3


def test_the_integral_is_exact(run):
    z, t = np.asarray(run["z"]), np.asarray(run["time"])
    np.testing.assert_allclose(z, quintic_integral(t), rtol=0, atol=1e-8)
    # The error itself is the reference minus the held piston.
    assert run["e"][-1] == pytest.approx(X_END - X_P, abs=1e-15)


def test_the_quintics_corners_are_time_events(run):
    t = np.asarray(run["time"])
    events = t[np.r_[np.diff(t) == 0, False]]
    for corner in (T_START, T_START + DURATION):
        assert np.any(np.isclose(events, corner, rtol=0, atol=1e-12)), (corner, events)


def test_saturation_is_a_state_event(run):
    t = np.asarray(run["time"])
    flag = np.asarray(run["saturated"], dtype=bool)
    i_v = np.asarray(run["i_v"])
    changes = np.where(flag[1:] != flag[:-1])[0] + 1
    assert changes.size >= 1, "the held piston should drive the current into its limit"
    for k in changes:
        assert t[k] == t[k - 1], f"saturated changed at {t[k]} outside an event"
    # The first change: the current reaches the clamp there.
    k = changes[0]
    assert abs(abs(i_v[k]) - I_MAX) < 1e-9 * I_MAX, (t[k], i_v[k])
    assert flag[-1] and abs(i_v[-1]) == pytest.approx(I_MAX)


def test_stewart_controller_integrals_and_corners():
    """StewartController.fmu as Model Exchange: six states z[k] with ż_k = e_k (against the
    trapezoidal integral of the e[k] CVode reports), 18 indicators, a 20 mm heave quintic whose
    start and end are time events."""
    from conftest import STEWART_CONTROLLER_FMU

    fmu = str(require_fmu(STEWART_CONTROLLER_FMU))
    md = read_model_description(fmu)
    assert [d.variable.name for d in md.derivatives] == [f"der(z[{k}])" for k in range(1, 7)]
    assert md.numberOfEventIndicators == 18
    legs = range(1, 7)
    cs = simulate_fmu(
        fmu, stop_time=0.002, output_interval=1e-3, output=[f"x_ref[{k}]" for k in legs]
    )
    start = {f"x_p[{k}]": float(cs[f"x_ref[{k}]"][0]) for k in legs}  # the legs at home
    run = simulate_fmu(
        fmu,
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=1.0,
        output_interval=1e-4,
        relative_tolerance=1e-9,
        start_values={**start, "z_end": 0.02},
        output=[f"z[{k}]" for k in legs] + [f"e[{k}]" for k in legs],
    )
    t = np.asarray(run["time"])
    events = t[np.r_[np.diff(t) == 0, False]]
    for corner in (T_START, T_START + DURATION):
        assert np.any(np.isclose(events, corner, rtol=0, atol=1e-12)), (corner, events)
    keep = np.r_[np.diff(t) > 0, True]
    for k in legs:
        e, tt = np.asarray(run[f"e[{k}]"])[keep], t[keep]
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(tt))])
        z = np.asarray(run[f"z[{k}]"])[keep]
        assert z[-1] > 1e-3, "the legs lag the heave: the integrals grow"
        np.testing.assert_allclose(z, integral, rtol=0, atol=1e-9)


CONTROLLER_UNKNOWNS = ("i_v", "x_ref", "v_ref", "a_ref", "e", "F_cmd", "der(z)")
CONTROLLER_KNOWNS = ("z", "x_p", "v_p", "x_des", "v_des", "a_des")
KNOWN_SIZE = {"z": 1e-4, "x_p": 0.1, "v_p": 0.01, "x_des": 0.1, "v_des": 0.01, "a_des": 1.0}


@pytest.mark.parametrize(
    "case",
    [
        # The quintic, mid-move, both flow velocities (enumeration items 1, 2).
        {"reference": 4, "flow_velocity": 2, "t": 0.3, "x_p": 0.13, "v_p": 0.15},
        {"reference": 4, "flow_velocity": 1, "t": 0.3, "x_p": 0.13, "v_p": 0.15},
        # The external reference (joint space, whatever reference_space says).
        {"reference": 1, "x_des": 0.15, "v_des": 0.1, "a_des": 0.5, "x_p": 0.149, "v_p": 0.09},
        {
            "reference": 1,
            "reference_space": 2,
            "x_des": 0.1,
            "v_des": 0.2,
            "a_des": 1.0,
            "x_p": 0.13,
            "v_p": 0.05,
        },
    ],
)
def test_controller_directional_derivatives_equal_central_differences(case):
    """fmi2GetDirectionalDerivative of every Real output and der(z) with respect to z and each
    input, against Richardson-extrapolated central differences of fmi2GetReal, to 1e-6 of
    each column's scale."""
    import ctypes

    from fmpy import extract
    from fmpy.fmi2 import FMU2Model

    path = require_fmu(CONTROLLER_FMU)
    md = read_model_description(path)
    assert md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.maxOutputDerivativeOrder == 0  # outputs depend on time explicitly
    vr = {v.name: v.valueReference for v in md.modelVariables}
    f = FMU2Model(
        guid=md.guid,
        unzipDirectory=extract(path),
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="dd",
    )
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    for name in ("reference", "flow_velocity", "reference_space"):
        if name in case:
            f.setInteger([vr[name]], [case[name]])
    f.enterInitializationMode()
    f.setReal([vr["x_p"]], [0.1])
    f.exitInitializationMode()
    while f.newDiscreteStates()[0]:
        pass
    f.enterContinuousTimeMode()
    f.setTime(case.get("t", 0.2))
    x0 = {
        "z": 2e-5,
        "x_p": case["x_p"],
        "v_p": case["v_p"],
        "x_des": case.get("x_des", 0.0),
        "v_des": case.get("v_des", 0.0),
        "a_des": case.get("a_des", 0.0),
    }
    unknowns = [vr[n] for n in CONTROLLER_UNKNOWNS]

    def at(values):
        f.setContinuousStates((ctypes.c_double * 1)(values["z"]), 1)
        f.setReal(
            [vr[n] for n in CONTROLLER_KNOWNS[1:]], [values[n] for n in CONTROLLER_KNOWNS[1:]]
        )
        return np.array(f.getReal(unknowns))

    for known in CONTROLLER_KNOWNS:

        def central(h, known=known):
            up, down = dict(x0), dict(x0)
            up[known] += h
            down[known] -= h
            return (at(up) - at(down)) / (2 * h)

        h = 1e-4 * max(abs(x0[known]), KNOWN_SIZE[known])
        fd = (4 * central(h / 2) - central(h)) / 3
        at(x0)
        got = np.array(f.getDirectionalDerivative(unknowns, [vr[known]], [1.0]))
        scale = np.abs(fd) + 1e-6 * np.max(np.abs(fd)) + 1e-300
        err = np.abs(got - fd) / scale
        assert err.max() < 1e-6, (known, CONTROLLER_UNKNOWNS[int(np.argmax(err))], got, fd)
    f.terminate()
    f.freeInstance()
