"""The FMI 3.0 editions (dist/fmi3/<Name>.fmu) against the standard (fmpy's validate_fmu,
its FMU3Slave and FMU3Model) and against their FMI 2.0 archives: the same inputs give the same
trajectories to the bit in Co-Simulation and Model Exchange; the platform's legs are arrays;
directional and adjoint derivatives agree with each other and with central differences; wrong
array sizes, unknown value references, wrong types and calls out of order are refused with
fmi3Error and a logged reason.
"""

from __future__ import annotations

import ctypes
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from conftest import ALL_FMUS, DIST_DIR, PLANT_FMU, STEWART_PLANT_FMU, require_fmu
from harness import zoh_signal

NAMES = {key: path.name for key, path in ALL_FMUS.items()}
#: FMI 2.0 platform folders and the FMI 3.0 tuples of the same binaries.
FOLDERS = [
    ("linux64", "x86_64-linux"),
    ("win64", "x86_64-windows"),
    ("aarch64-linux", "aarch64-linux"),
]


def fmi3(key: str):
    return require_fmu(DIST_DIR / "fmi3" / NAMES[key])


class Log:
    """An fmi3LogMessageCallback that keeps the messages."""

    def __init__(self):
        self.messages: list[str] = []

    def __call__(self, env, status, category, message):
        self.messages.append(message.decode())

    def last(self) -> str:
        return self.messages[-1] if self.messages else ""


def open3(path, cls=FMU3Slave, log: Log | None = None, **instantiate):
    md = read_model_description(str(path))
    iface = md.coSimulation if cls is FMU3Slave else md.modelExchange
    fmu = cls(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=iface.modelIdentifier,
        instanceName="fmi3",
    )
    fmu.instantiate(logMessage=log or Log(), **instantiate)
    return md, fmu


@pytest.mark.parametrize("key", list(ALL_FMUS))
def test_archives_validate_and_keep_fmi2_value_references(key):
    path = fmi3(key)
    assert validate_fmu(str(path)) == []
    md3 = read_model_description(str(path))
    md2 = read_model_description(str(ALL_FMUS[key]))
    assert md3.fmiVersion == "3.0"
    with zipfile.ZipFile(path) as z3, zipfile.ZipFile(ALL_FMUS[key]) as z2:
        names = z3.namelist()
        for folder2, folder3 in FOLDERS:
            lib2 = [n for n in z2.namelist() if n.startswith(f"binaries/{folder2}/")]
            lib3 = [n for n in names if n.startswith(f"binaries/{folder3}/")]
            assert len(lib2) == len(lib3)
            for a, b in zip(lib2, lib3):
                assert z2.read(a) == z3.read(b), b  # one binary, both versions
    assert any(n.startswith("binaries/x86_64-linux/") for n in names), names
    assert not any(n.startswith("binaries/linux64/") for n in names)
    by2 = {v.name: v for v in md2.modelVariables}
    arrays = 0
    for v in md3.modelVariables:
        if v.name in by2:
            assert v.valueReference == by2[v.name].valueReference, v.name
            assert not v.dimensions
        elif v.name == "event_indicators":
            assert [int(d.start) for d in v.dimensions] == [md2.numberOfEventIndicators]
        elif v.dimensions:
            arrays += 1
            n = int(v.dimensions[0].start)
            first = by2[v.name + "[1]"] if "(" not in v.name else None
            if first is not None:
                assert v.valueReference == first.valueReference
                assert f"{v.name}[{n}]" in by2 and f"{v.name}[{n + 1}]" not in by2
        else:
            assert v.name == "time" and v.causality == "independent"
    assert md3.numberOfContinuousStates == md2.numberOfContinuousStates
    assert md3.numberOfEventIndicators == md2.numberOfEventIndicators
    if key.startswith("stewart"):
        assert arrays >= 3
    if key == "stewart_plant":
        iv = next(v for v in md3.modelVariables if v.name == "i_v")
        assert [int(d.start) for d in iv.dimensions] == [6]


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_plant_trajectories_identical_to_fmi2(fmi_type):
    t = np.linspace(0.0, 0.2, 201)
    u = np.where(t < 0.05, 4e-3, -4e-3)
    runs = [
        simulate_fmu(
            str(path),
            fmi_type=fmi_type,
            solver="CVode",
            relative_tolerance=1e-6,
            stop_time=0.2,
            output_interval=1e-3,
            input=zoh_signal("i_v", t, u),
            output=["x_p", "v_p", "p_1", "p_2"],
        )
        for path in (require_fmu(PLANT_FMU), fmi3("plant"))
    ]
    assert len(runs[0]) == len(runs[1])
    for name in ("time", "x_p", "v_p", "p_1", "p_2"):
        assert np.array_equal(runs[0][name], runs[1][name]), name
    assert abs(runs[1]["x_p"][-1] - runs[1]["x_p"][0]) > 1e-3  # it moved


def _platform_run(path, version: int, steps: int = 200, h: float = 1e-3):
    """The platform driven by per-leg sinusoidal currents: x_p of every leg and the pose."""
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    cls = FMU2Slave if version == 2 else FMU3Slave
    fmu = cls(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="platform",
    )
    fmu.instantiate()
    pose = [vr[n] for n in ("x", "y", "z", "roll", "pitch", "yaw")]
    if version == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        legs = [vr[f"i_v[{k}]"] for k in range(1, 7)]
        x_p = [vr[f"x_p[{k}]"] for k in range(1, 7)]

        def setter(values):
            fmu.setReal(legs, values)

        def getter():
            return list(fmu.getReal(x_p)) + list(fmu.getReal(pose))
    else:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()

        def setter(values):
            fmu.setFloat64([vr["i_v"]], values)

        def getter():
            return list(fmu.getFloat64([vr["x_p"]], 6)) + list(fmu.getFloat64(pose))

    rows = []
    for n in range(steps):
        t = n * h
        setter([2e-3 * np.sin(2 * np.pi * (k + 1) * t) for k in range(6)])
        fmu.doStep(t, h)
        rows.append(getter())
    fmu.terminate()
    fmu.freeInstance()
    return np.array(rows)


def test_platform_cosimulation_identical_to_fmi2():
    a = _platform_run(require_fmu(STEWART_PLANT_FMU), 2)
    b = _platform_run(fmi3("stewart_plant"), 3)
    assert np.array_equal(a, b)
    assert np.ptp(a[:, 2]) > 1e-5  # the legs moved


def _model_at_motion(log=None):
    """The platform as an FMU3Model in continuous-time mode at a moving state: initialised,
    its velocities perturbed."""
    md, fmu = open3(fmi3("stewart_plant"), FMU3Model, log=log)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    n = md.numberOfContinuousStates
    x = (ctypes.c_double * n)()
    fmu.getContinuousStates(x, n)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    rng = np.random.default_rng(3)
    x = np.array(x[:])
    names = []  # one per element of the state vector
    for d in md.derivatives:
        state = d.variable.derivative
        size = int(np.prod([int(k.start) for k in state.dimensions])) if state.dimensions else 1
        names += [state.name] * size
    assert len(names) == n
    for i, name in enumerate(names):
        if name in ("v_x", "v_y", "v_z"):
            x[i] += rng.uniform(-0.02, 0.02)
    fmu.setContinuousStates((ctypes.c_double * n)(*x), n)
    fmu.setFloat64([vr["i_v"]], list(rng.uniform(-3e-3, 3e-3, 6)))
    return md, fmu, vr, x


def test_directional_and_adjoint_derivatives_agree_and_match_differences():
    md, fmu, vr, x = _model_at_motion()
    n = len(x)
    der_vrs = [d.variable.valueReference for d in md.derivatives]
    state_vrs = [d.variable.derivative.valueReference for d in md.derivatives]
    unknowns = [*der_vrs, vr["F_leg"]]
    knowns = [*state_vrs, vr["i_v"]]
    n_unknown = n + 6
    n_known = n + 6
    rng = np.random.default_rng(11)
    w = rng.normal(size=n_known)
    v = rng.normal(size=n_unknown)
    jw = np.array(fmu.getDirectionalDerivative(unknowns, knowns, list(w), n_unknown))
    jtv = np.array(fmu.getAdjointDerivative(unknowns, knowns, list(v), n_known))
    lhs, rhs = v @ jw, jtv @ w
    assert abs(lhs - rhs) <= 1e-10 * (np.abs(v) @ np.abs(jw) + 1.0), (lhs, rhs)

    # Columns of the state Jacobian against central differences of the derivatives.
    def rates(xs):
        fmu.setContinuousStates((ctypes.c_double * n)(*xs), n)
        dx = (ctypes.c_double * n)()
        fmu.getContinuousStateDerivatives(dx, n)
        return np.array(dx[:])

    nominals = (ctypes.c_double * n)()
    fmu.getNominalsOfContinuousStates(nominals, n)
    for j in rng.choice(n, 8, replace=False):
        seed = np.zeros(n_known)
        seed[j] = 1.0
        column = np.array(fmu.getDirectionalDerivative(unknowns, knowns, list(seed), n_unknown))[:n]
        step = 1e-4 * nominals[j]
        up, down = x.copy(), x.copy()
        up[j] += step
        down[j] -= step
        diff = (rates(up) - rates(down)) / (2 * step)
        fmu.setContinuousStates((ctypes.c_double * n)(*x), n)
        scale = np.max(np.abs(column)) + 1e-30
        assert np.max(np.abs(diff - column)) <= 1e-4 * scale, (
            j,
            np.max(np.abs(diff - column)) / scale,
        )
    fmu.terminate()
    fmu.freeInstance()


def _refused(call, log: Log, *fragments):
    with pytest.raises(FMICallException):
        call()
    for f in fragments:
        assert f in log.last(), (f, log.messages)


def test_bad_calls_are_refused_with_a_reason():
    log = Log()
    md, fmu = open3(fmi3("stewart_plant"), log=log)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    # Out of order: a step before initialization.
    _refused(lambda: fmu.doStep(0.0, 1e-3), log, "fmi3DoStep", "Instantiated")
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    # An array read with the wrong number of values, a wrong type, an unknown reference.
    _refused(
        lambda: fmu.getFloat64([vr["x_p"]], 5), log, "fmi3GetFloat64", "nValues = 5", "6 values"
    )
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    _refused(lambda: fmu.getInt32([vr["x_p"]], 6), log, "fmi3GetInt32", "x_p", "Float64")
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    _refused(lambda: fmu.getFloat32([vr["x_p"]]), log, "fmi3GetFloat32", "no Float32")
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    _refused(lambda: fmu.setFloat64([99999], [0.0]), log, "no variable has value reference 99999")
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    # A non-finite current is refused by name; time cannot be set.
    _refused(
        lambda: fmu.setFloat64([vr["i_v"]], [0.0, 0, 0, float("nan"), 0, 0]),
        log,
        "i_v[4]",
        "not finite",
    )
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    _refused(lambda: fmu.setFloat64([vr["time"]], [1.0]), log, "time")
    fmu.freeInstance()
    # Event mode is not offered in Co-Simulation: instantiating with it is refused.
    log = Log()
    md = read_model_description(str(fmi3("plant")))
    slave = FMU3Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmi3("plant"))),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="events",
    )
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate(eventModeUsed=True, logMessage=log)
    assert "eventModeUsed" in log.last()


def test_time_and_event_indicators_read_as_variables():
    md, fmu, vr, _ = _model_at_motion()
    fmu.setTime(0.25)
    assert fmu.getFloat64([vr["time"]]) == [0.25]
    nz = md.numberOfEventIndicators
    z = (ctypes.c_double * nz)()
    fmu.getEventIndicators(z, nz)
    assert list(fmu.getFloat64([vr["event_indicators"]], nz)) == list(z)
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_state_round_trip_through_serialization():
    md, fmu = open3(fmi3("plant"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.setFloat64([vr["i_v"]], [5e-3])
    fmu.doStep(0.0, 0.01)
    state = fmu.getFMUState()
    blob = fmu.serializeFMUState(state)
    fmu.doStep(0.01, 0.01)
    after = fmu.getFloat64([vr["x_p"], vr["p_1"]])
    fmu.setFMUState(fmu.deserializeFMUState(blob))
    fmu.doStep(0.01, 0.01)
    assert fmu.getFloat64([vr["x_p"], vr["p_1"]]) == after
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("key", ["controller", "stewart_controller"])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_controllers_identical_to_fmi2(key, fmi_type):
    """Each controller from its own reference with its inputs at their start values: every
    output element the same to the bit in both versions."""
    runs = [
        simulate_fmu(
            str(path),
            fmi_type=fmi_type,
            solver="CVode",
            stop_time=0.3,
            output_interval=1e-3,
        )
        for path in (require_fmu(ALL_FMUS[key]), fmi3(key))
    ]
    flat3 = {}
    for name in runs[1].dtype.names:
        column = np.asarray(runs[1][name])
        if column.ndim == 1:
            flat3[name] = column
        else:
            for k in range(column.shape[1]):
                flat3[f"{name}[{k + 1}]"] = column[:, k]
    compared = 0
    for name in runs[0].dtype.names:
        assert np.array_equal(runs[0][name], flat3[name]), name
        compared += 1
    assert compared > 3


def test_platform_model_exchange_agrees_with_fmi2_under_cvode():
    """The platform's 49 states as FMI 3.0 orders them (array by array) against FMI 2.0's
    (leg by leg): CVode's sums run in another order, so the runs agree to its tolerance, not
    to the bit (2e-12 m of a 1.2e-4 m settling, where this was written)."""
    runs = [
        simulate_fmu(
            str(path),
            fmi_type="ModelExchange",
            solver="CVode",
            relative_tolerance=1e-8,
            stop_time=0.05,
            output_interval=1e-3,
            output=["z", "roll"],
        )
        for path in (require_fmu(STEWART_PLANT_FMU), fmi3("stewart_plant"))
    ]
    assert len(runs[0]) == len(runs[1])
    scale = np.max(np.abs(runs[0]["z"]))
    assert scale > 1e-5  # it settles under its load
    assert np.max(np.abs(runs[0]["z"] - runs[1]["z"])) <= 1e-6 * scale
