"""The Stewart FMUs' partial derivatives (fmi2GetDirectionalDerivative, Model Exchange)
against Richardson-extrapolated central differences of fmi2GetDerivatives and fmi2GetReal,
at random moving states; and, for all four FMUs, the ModelStructure's dependencies against
the partial derivatives: a rate or output whose directional derivative along a Known is not
zero lists that Known, and a state derivative lists nothing it does not depend on.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, fmi2EventInfo

from conftest import (
    CONTROLLER_FMU,
    PLANT_FMU,
    STEWART_CONTROLLER_FMU,
    STEWART_PLANT_FMU,
    require_fmu,
)

LEGS = range(1, 7)


class Exchange:
    """An initialised ME instance (fmpy's FMU2Model) with its variables by name."""

    def __init__(self, path, integers=None, reals=None, name="partials"):
        self.md = read_model_description(path)
        self.fmu = FMU2Model(
            guid=self.md.guid,
            unzipDirectory=extract(path),
            modelIdentifier=self.md.modelExchange.modelIdentifier,
            instanceName=name,
        )
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.n = len(self.md.derivatives)
        f = self.fmu
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        for k, v in (integers or {}).items():
            f.setInteger([self.vr[k]], [v])
        f.enterInitializationMode()
        for k, v in (reals or {}).items():
            f.setReal([self.vr[k]], [v])
        f.exitInitializationMode()
        info = fmi2EventInfo()
        f.fmi2NewDiscreteStates(f.component, ctypes.byref(info))
        f.enterContinuousTimeMode()

    def states(self):
        x = (ctypes.c_double * self.n)()
        self.fmu.getContinuousStates(x, self.n)
        return np.array(x[:])

    def set_states(self, x):
        self.fmu.setContinuousStates((ctypes.c_double * self.n)(*x), self.n)

    def derivatives(self):
        dx = (ctypes.c_double * self.n)()
        self.fmu.getDerivatives(dx, self.n)
        return np.array(dx[:])

    def state_names(self):
        return [d.variable.derivative.name for d in self.md.derivatives]

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def columns_against_differences(m, knowns, x0, sizes, unknowns, evaluate, tol=1e-6):
    """Each Known's column of fmi2GetDirectionalDerivative against the Richardson-extrapolated
    central difference of `evaluate` (the unknowns at the Knowns' values), to `tol` of each
    entry's size (an entry below 1e-6 of the column's largest is measured against that) beyond
    the difference's own rounding (10·ε·|unknown|/h: a rate of 1e8 Pa/s differenced over a
    quaternion step of 1e-5 carries 2e-3 Pa/s of it); the worst relative error."""
    worst = 0.0
    for j, known in enumerate(knowns):
        h = 1e-3 * sizes[j]

        def central(h, j=j):
            up, down = x0.copy(), x0.copy()
            up[j] += h
            down[j] -= h
            return (evaluate(up) - evaluate(down)) / (2 * h)

        fd = (4 * central(h / 2) - central(h)) / 3
        rounding = 10 * np.finfo(float).eps * np.abs(evaluate(x0)) / h
        got = np.array(m.fmu.getDirectionalDerivative(unknowns, [m.vr[known]], [1.0]))
        scale = np.abs(fd) + 1e-6 * np.max(np.abs(fd)) + 1e-300
        err = np.maximum(np.abs(got - fd) - rounding, 0.0) / scale
        i = int(np.argmax(err))
        assert err[i] < tol, (known, i, got[i], fd[i])
        worst = max(worst, float(err[i]))
    return worst


def platform_point(m, rng, hold):
    """A moving state near the initial equilibrium and currents near the hold currents."""
    x = m.states()
    size = platform_sizes(m)
    names = m.state_names()
    x = x + 0.05 * size[: m.n] * rng.standard_normal(m.n)
    q = np.array([names.index(f"q[{i}]") for i in range(1, 5)])
    x[q] /= np.linalg.norm(x[q])  # on the sphere, as a run keeps it
    i_v = np.array(hold) + 2e-3 * rng.standard_normal(6)
    return np.r_[x, i_v]


def platform_sizes(m):
    """The Knowns' sizes: each state's scale of motion and 1 mA for the currents."""
    sizes = []
    for name in m.state_names():
        base = name.split("[")[0]
        sizes.append(
            {
                "p_1": 1e5,
                "p_2": 1e5,
                "p_C11": 1e5,
                "p_C12": 1e5,
                "Q_11": 1e-5,
                "Q_12": 1e-5,
                "r": 1e-2,
                "q": 1e-2,
            }.get(base, 0.1 if base.startswith("omega") else 0.05)
        )
    return np.array(sizes + [1e-3] * 6)


@pytest.fixture(scope="module")
def platform():
    m = Exchange(require_fmu(STEWART_PLANT_FMU), name="platform-partials")
    yield m
    m.free()


PLATFORM_OUTPUTS = ["x", "y", "z", "roll", "pitch", "yaw", "v_x", "omega_z"] + [
    f"{a}[{k}]" for a in ("x_p", "v_p", "p_1", "p_2", "F_leg") for k in LEGS
]


def test_platform_directional_derivatives_equal_central_differences(platform):
    m = platform
    f = m.fmu
    hold = f.getReal([m.vr[f"i_hold[{k}]"] for k in LEGS])
    states = m.state_names()
    knowns = states + [f"i_v[{k}]" for k in LEGS]
    unknowns = [m.vr[f"der({s})"] for s in states] + [m.vr[o] for o in PLATFORM_OUTPUTS]
    currents = [m.vr[f"i_v[{k}]"] for k in LEGS]

    def evaluate(values):
        f.setReal(currents, list(values[m.n :]))
        m.set_states(values[: m.n])
        return np.r_[m.derivatives(), f.getReal([m.vr[o] for o in PLATFORM_OUTPUTS])]

    rng = np.random.default_rng(11)
    for _ in range(3):
        x0 = platform_point(m, rng, hold)
        columns_against_differences(m, knowns, x0, platform_sizes(m), unknowns, evaluate)
        # A combination of Knowns is the same combination of columns.
        seeds = np.linspace(-1.0, 1.0, len(knowns)) * platform_sizes(m)
        evaluate(x0)
        ders = unknowns[: m.n]
        combined = f.getDirectionalDerivative(ders, [m.vr[k] for k in knowns], list(seeds))
        columns = np.array([f.getDirectionalDerivative(ders, [m.vr[k]], [1.0]) for k in knowns]).T
        np.testing.assert_allclose(combined, columns @ seeds, rtol=1e-10, atol=1e-6)


def controller_case(reference):
    """The Stewart controller with an external reference (task inputs near a moving pose) or
    the generator's quintic mid-move; legs measured near the reference."""
    if reference == "external":
        integers = {"reference": 1}
        task = {"x_des": 0.01, "z_des": -0.02, "roll_des": 0.03, "yaw_des": -0.02}
        task |= {"dx_des": 0.05, "dpitch_des": 0.1, "ddz_des": 0.5, "ddroll_des": -1.0}
    else:
        integers = {"reference": 3}
        task = {}
    return integers, task


TASK = [f"{p}{c}_des" for p in ("", "d", "dd") for c in ("x", "y", "z", "roll", "pitch", "yaw")]
CONTROLLER_OUTPUTS = [
    f"{a}[{k}]" for a in ("i_v", "F_cmd", "e", "x_ref", "pose_ref") for k in LEGS
] + ["x_est", "y_est", "z_est", "roll_est", "pitch_est", "yaw_est"]


@pytest.mark.parametrize("reference", ["external", "quintic"])
def test_stewart_controller_directional_derivatives_equal_central_differences(reference):
    integers, task = controller_case(reference)
    path = require_fmu(STEWART_CONTROLLER_FMU)
    m = Exchange(path, integers=integers, name=f"controller-{reference}")
    try:
        f = m.fmu
        assert m.md.modelExchange.providesDirectionalDerivative
        f.setTime(0.3)
        for name, v in task.items():
            f.setReal([m.vr[name]], [v])
        # Legs near the reference, moving.
        x_ref = np.array(f.getReal([m.vr[f"x_ref[{k}]"] for k in LEGS]))
        rng = np.random.default_rng(3)
        z = 1e-5 * rng.standard_normal(6)
        x_p = x_ref + 2e-3 * rng.standard_normal(6)
        v_p = 0.02 * rng.standard_normal(6)
        inputs = [f"x_p[{k}]" for k in LEGS] + [f"v_p[{k}]" for k in LEGS]
        knowns = [f"z[{k}]" for k in LEGS] + inputs
        values = np.r_[z, x_p, v_p]
        sizes = [1e-4] * 6 + [1e-2] * 6 + [0.05] * 6
        if reference == "external":
            knowns += TASK
            values = np.r_[values, [task.get(n, 0.0) for n in TASK]]
            sizes += [0.01] * 6 + [0.05] * 6 + [0.5] * 6
        unknowns = [m.vr[o] for o in CONTROLLER_OUTPUTS] + [m.vr[f"der(z[{k}])"] for k in LEGS]
        input_vrs = [m.vr[n] for n in knowns[6:]]

        def evaluate(v):
            m.set_states(v[:6])
            f.setReal(input_vrs, list(v[6:]))
            return np.r_[f.getReal(unknowns[:-6]), m.derivatives()]

        columns_against_differences(m, knowns, values, np.array(sizes), unknowns, evaluate)
        if reference == "quintic":
            # A generated reference depends on time alone.
            for name in TASK[:6]:
                d = f.getDirectionalDerivative([m.vr["x_ref[1]"]], [m.vr[name]], [1.0])
                assert d == [0.0], name
    finally:
        m.free()


def dependencies(md):
    """Unknown name → the names of its listed Knowns (None: every Known)."""
    names = [v.name for v in md.modelVariables]
    out = {}
    for u in md.outputs + md.derivatives:
        deps = u.dependencies
        out[u.variable.name] = None if deps is None else {d.name for d in deps}
    return names, out


FMUS = {
    "HydraulicServo": (PLANT_FMU, {}, {}),
    "JointSpaceController": (CONTROLLER_FMU, {"reference": 1}, {}),
    "StewartPlatform": (STEWART_PLANT_FMU, {}, {}),
    "StewartController": (STEWART_CONTROLLER_FMU, {"reference": 1}, {}),
}


@pytest.mark.parametrize("name", list(FMUS))
def test_listed_dependencies_hold_every_nonzero_partial_derivative(name):
    """At random moving points, every Known along which a Real output or a state derivative
    has a nonzero directional derivative is among its listed dependencies; and each state
    derivative's listed Knowns are exactly those with a nonzero partial at some point."""
    path, integers, reals = FMUS[name]
    m = Exchange(require_fmu(path), integers=integers, reals=reals, name=f"deps-{name}")
    try:
        f = m.fmu
        md = m.md
        _, deps = dependencies(md)
        states = m.state_names()
        inputs = [
            v.name
            for v in md.modelVariables
            if v.causality == "input" and v.type == "Real" and v.variability == "continuous"
        ]
        knowns = states + inputs
        unknowns = [
            u.variable.name for u in md.outputs + md.derivatives if u.variable.type == "Real"
        ]
        seen = {u: set() for u in unknowns}
        rng = np.random.default_rng(7)
        x0 = m.states()
        f.setTime(0.3)
        # A controller's legs measured at its reference (not saturated: the law's partials).
        for x_p in [i for i in inputs if i.startswith("x_p")]:
            x_ref = x_p.replace("x_p", "x_ref")
            f.setReal([m.vr[x_p]], f.getReal([m.vr[x_ref]]))
        u0 = np.array(f.getReal([m.vr[i] for i in inputs]))
        for _ in range(4):
            scale = np.maximum(np.abs(x0), 1e-4)
            m.set_states(x0 + 1e-2 * scale * rng.standard_normal(x0.size))
            f.setReal([m.vr[i] for i in inputs], list(u0 + 1e-3 * rng.standard_normal(u0.size)))
            for known in knowns:
                d = f.getDirectionalDerivative([m.vr[u] for u in unknowns], [m.vr[known]], [1.0])
                for u, value in zip(unknowns, d):
                    assert np.isfinite(value), (u, known)
                    if value != 0.0:
                        seen[u].add(known)
        for u in unknowns:
            listed = deps[u]
            assert listed is not None, f"{u}: dependencies not listed"
            missing = seen[u] - listed
            assert not missing, f"{name}: {u} depends on {sorted(missing)} (unlisted)"
        for d in md.derivatives:
            u = d.variable.name
            assert seen[u] == deps[u], (u, sorted(deps[u] - seen[u]))
    finally:
        m.free()


def test_a_tunable_parameter_changes_the_kept_partials_and_law():
    """The controllers keep their law and partial derivatives per point; a tunable parameter
    set in event mode (omega) makes the same time, state and inputs another point: the
    current and its partial derivative follow the new gain, as a fresh instance with that
    omega gives them."""
    path = require_fmu(CONTROLLER_FMU)

    def at_point(m):
        f = m.fmu
        f.setTime(0.3)
        m.set_states([2e-5])
        f.setReal([m.vr["x_p"], m.vr["v_p"]], [0.101, 0.01])
        i_v = f.getReal([m.vr["i_v"]])[0]
        d = f.getDirectionalDerivative([m.vr["i_v"]], [m.vr["x_p"]], [1.0])[0]
        return i_v, d

    m = Exchange(path, integers={"reference": 1}, name="tunable")
    fresh = Exchange(path, integers={"reference": 1}, reals={"omega": 20.0}, name="fresh")
    try:
        m.fmu.setReal([m.vr["x_des"]], [0.1])
        fresh.fmu.setReal([fresh.vr["x_des"]], [0.1])
        before = at_point(m)
        m.fmu.enterEventMode()
        m.fmu.setReal([m.vr["omega"]], [20.0])
        info = fmi2EventInfo()
        m.fmu.fmi2NewDiscreteStates(m.fmu.component, ctypes.byref(info))
        m.fmu.enterContinuousTimeMode()
        after = at_point(m)
        want = at_point(fresh)
        assert after != before
        assert after == want, (after, want)
    finally:
        m.free()
        fresh.free()
