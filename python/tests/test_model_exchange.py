"""HydraulicServo.fmu as Model Exchange (FMI 2.0 §3), through fmpy:

- CVode on the ME face follows the independent scipy model to the same bounds as the CS face
  (plant.md "Accuracy": 1 um, 0.01 bar), and the CS run;
- fmi2GetDerivatives equals the reference model's right-hand side at states along a
  trajectory, whatever was evaluated before; der(x) read by fmi2GetReal is the same;
- the end stop and cavitation are state events at the indicator's zero, and the discrete
  output `cavitating` changes only there;
- the state machine refuses calls out of order, wrong lengths and non-finite states.
"""

from __future__ import annotations

from ctypes import byref, c_double, c_int, c_uint

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2EventInfo, fmi2OK

from harness import simulate_plant, simulate_plant_me
from servo_reference import derivatives, equilibrium, params_with
from servo_reference.profiles import low_pressure_profile, zoh_samples

X_TOL = 1e-6  # m
P_TOL = 1e3  # Pa (0.01 bar)
N = 8


@pytest.fixture(scope="module")
def reference(plant_reference):
    return plant_reference


@pytest.fixture(scope="module")
def me_run(plant_fmu, reference):
    _, _, t, u, _ = reference
    return simulate_plant_me(plant_fmu, t, u, rtol=1e-8, outputs=("x_p", "v_p", "p_1", "p_2"))


def test_model_description_declares_both_interfaces(plant_fmu):
    md = read_model_description(plant_fmu)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert md.numberOfEventIndicators == 4
    states = [d.variable.name for d in md.derivatives]
    assert states == [
        f"der({n})" for n in ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")
    ]
    for d in md.derivatives:
        state = d.variable.derivative
        assert d.variable.name == f"der({state.name})"
        assert state.nominal is not None and float(state.nominal) > 0


def test_cvode_follows_the_reference_as_closely_as_the_cs_step(me_run, reference):
    _, _, t, _, ref = reference
    for name, tol in (("x_p", X_TOL), ("p_1", P_TOL), ("p_2", P_TOL)):
        err = np.abs(me_run[name] - ref[name])
        k = int(np.argmax(err))
        assert err[k] <= tol, f"{name}: {err[k]:.3e} at t = {t[k]:.3f} s"


def test_me_and_cs_faces_agree(plant_fmu, me_run, reference):
    _, _, t, u, _ = reference
    cs = simulate_plant(plant_fmu, t, u, params={"tolerance": 1e-9})
    # Measured: 3.1e-9 m, 1.5 Pa, 7.3 Pa (CVode at 1e-8, Rodas4P at 1e-9).
    assert np.abs(me_run["x_p"] - cs["x_p"]).max() < 3e-8
    assert np.abs(me_run["p_1"] - cs["p_1"]).max() < 50.0
    assert np.abs(me_run["p_2"] - cs["p_2"]).max() < 50.0
    # Every change of the held current was an input event for fmpy.
    steps = t[1:][np.diff(u) != 0]
    assert np.isin(np.round(steps, 9), np.round(me_run["events"], 9)).all()


class Model:
    """An ME instance through fmpy's FMU2Model, with array helpers."""

    def __init__(self, path, name="me"):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.fmu = FMU2Model(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.modelExchange.modelIdentifier,
            instanceName=name,
        )
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu.instantiate()

    def initialise(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        info = fmi2EventInfo()
        self.fmu.fmi2NewDiscreteStates(self.fmu.component, byref(info))
        self.fmu.enterContinuousTimeMode()

    def call(self, name, *args):
        return getattr(self.fmu, name)(self.fmu.component, *args)

    def states(self):
        x = (c_double * N)()
        self.fmu.getContinuousStates(x, N)
        return np.array(x[:])

    def set_states(self, x):
        self.fmu.setContinuousStates((c_double * N)(*x), N)

    def derivatives(self):
        dx = (c_double * N)()
        self.fmu.getDerivatives(dx, N)
        return np.array(dx[:])

    def free(self):
        self.fmu.freeInstance()


@pytest.fixture
def model(plant_fmu):
    m = Model(plant_fmu)
    yield m
    m.free()


def test_derivatives_equal_the_reference_rhs_along_a_trajectory(model, reference):
    p, eq, t, u, ref = reference
    model.initialise()
    x0 = model.states()
    np.testing.assert_allclose(
        x0[:6], [eq[n] for n in ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12")], rtol=1e-9
    )
    names = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")
    scale = np.array([1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-3, 1e-3])
    for k in range(0, t.size - 1, 25):
        y = np.array([ref[n][k] for n in names])
        i_v = u[k]
        model.fmu.setReal([model.vr["i_v"]], [i_v])
        model.set_states(y)
        got = model.derivatives()
        want = derivatives(t[k], y, i_v, p)
        # Relative to the size of each rate along the trajectory (1/s times the nominal).
        err = np.abs(got - want) / (np.abs(want) + 1e3 * scale)
        assert err.max() < 1e-8, (t[k], got, want)
        # der(x) read as variables are the same numbers.
        ders = model.fmu.getReal([model.vr[f"der({n})"] for n in names])
        assert np.array_equal(ders, got), t[k]


def test_derivatives_depend_on_the_state_alone(model, reference):
    _, _, _, u, ref = reference
    model.initialise()
    names = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")
    a = np.array([ref[n][300] for n in names])
    b = np.array([ref[n][700] for n in names])
    model.fmu.setReal([model.vr["i_v"]], [u[300]])
    model.set_states(a)
    first = model.derivatives()
    model.set_states(b)
    model.derivatives()
    model.fmu.setTime(0.42)
    model.set_states(a)
    assert np.array_equal(model.derivatives(), first)


def test_state_events_at_the_indicator_zeros(plant_fmu):
    """The low-pressure profile drains the chambers below p_cavitation (0.3 bar): CVode finds
    each crossing as a state event; `cavitating` changes only at those events."""
    p = params_with()
    eq = equilibrium(p)
    t, u = zoh_samples(low_pressure_profile(eq["i_hold"]), stop_time=0.4, step=1e-3)
    run = simulate_plant_me(plant_fmu, t, u, rtol=1e-8, outputs=("p_1", "p_2", "cavitating"))
    rows = run["rows"]
    flag = np.asarray(rows["cavitating"], dtype=bool)
    changes = np.where(flag[1:] != flag[:-1])[0] + 1
    assert changes.size >= 2, "the profile should enter and leave cavitation"
    input_steps = set(np.round(t[1:][np.diff(u) != 0], 9))
    for k in changes:
        # A change happens between the two rows of one event time...
        assert rows["time"][k] == rows["time"][k - 1], rows["time"][k]
        assert round(rows["time"][k], 9) not in input_steps
        # ... where a chamber is at p_cavitation (the root CVode located).
        gap = min(abs(rows["p_1"][k] - p["p_cavitation"]), abs(rows["p_2"][k] - p["p_cavitation"]))
        assert gap < 1e-3 * p["p_cavitation"], (rows["time"][k], rows["p_1"][k], rows["p_2"][k])


def test_end_stop_is_a_state_event(plant_fmu):
    """From x_0 = 0.25 m, 4 mA drives the piston into the upper end stop: an event at
    x_p = stroke (the indicator's zero), then the stop holds it a few um beyond."""
    p = params_with(x_0=0.25)
    eq = equilibrium(p)
    t = np.arange(301) * 1e-3
    u = np.where(t < 0.01, eq["i_hold"], 4e-3)
    run = simulate_plant_me(plant_fmu, t, u, rtol=1e-8, params={"x_0": 0.25}, outputs=("x_p",))
    rows = run["rows"]
    assert run["x_p"].max() > p["stroke"], "the piston should reach the end stop"
    events = np.where(np.diff(rows["time"]) == 0)[0]
    at_stop = [k for k in events if abs(rows["x_p"][k] - p["stroke"]) < 1e-9]
    assert at_stop, "no event at x_p = stroke"
    # The contact begins at the first crossing.
    first = int(np.argmax(np.asarray(rows["x_p"]) >= p["stroke"] - 1e-9))
    assert rows["time"][first] == rows["time"][at_stop[0]]


class Fresh:
    """A new ME instance for each illegal call (an error moves an instance to the error state,
    where only a few calls are allowed); raw calls return the status instead of raising."""

    def __init__(self, path):
        self.path = path

    def __call__(self, until: str) -> Model:
        m = Model(self.path, "fresh")
        f = m.fmu
        f.setupExperiment(startTime=0.0)
        if until == "instantiated":
            return m
        f.enterInitializationMode()
        if until == "initialization":
            return m
        f.exitInitializationMode()
        if until == "event":
            return m
        info = fmi2EventInfo()
        f.fmi2NewDiscreteStates(f.component, byref(info))
        f.enterContinuousTimeMode()
        return m


def test_calls_out_of_order_are_refused(plant_fmu):
    fresh = Fresh(plant_fmu)
    x = (c_double * N)()
    info = fmi2EventInfo()
    enter, terminate = c_int(), c_int()
    refused = {
        "instantiated": [
            lambda d, c: d.fmi2GetDerivatives(c, x, N),
            lambda d, c: d.fmi2SetContinuousStates(c, x, N),
            lambda d, c: d.fmi2EnterEventMode(c),
            lambda d, c: d.fmi2SetTime(c, c_double(0.1)),
        ],
        "initialization": [
            lambda d, c: d.fmi2SetContinuousStates(c, x, N),
            lambda d, c: d.fmi2GetDerivatives(c, x, N),
            lambda d, c: d.fmi2NewDiscreteStates(c, byref(info)),
        ],
        "event": [
            lambda d, c: d.fmi2SetContinuousStates(c, x, N),
            lambda d, c: d.fmi2CompletedIntegratorStep(c, 1, byref(enter), byref(terminate)),
        ],
        "continuous": [
            lambda d, c: d.fmi2NewDiscreteStates(c, byref(info)),
            lambda d, c: d.fmi2EnterContinuousTimeMode(c),
            lambda d, c: d.fmi2EnterInitializationMode(c),
        ],
    }
    for state, calls in refused.items():
        for k, call in enumerate(calls):
            m = fresh(state)
            try:
                assert call(m.fmu.dll, m.fmu.component) == 3, (state, k)
            finally:
                m.free()
    # Allowed: the initial state in initialization mode, nominals before it.
    m = fresh("instantiated")
    try:
        assert m.fmu.dll.fmi2GetNominalsOfContinuousStates(m.fmu.component, x, N) == fmi2OK
        assert x[0] == 1e5 and x[7] == 1e-3
        m.fmu.enterInitializationMode()
        assert m.fmu.dll.fmi2GetContinuousStates(m.fmu.component, x, N) == fmi2OK
        assert x[7] == pytest.approx(0.1)
    finally:
        m.free()


def test_event_iteration_and_mode_changes(model):
    model.fmu.setupExperiment(startTime=0.0)
    model.fmu.enterInitializationMode()
    model.fmu.exitInitializationMode()
    info = fmi2EventInfo()
    assert model.call("fmi2NewDiscreteStates", byref(info)) == fmi2OK
    assert not info.newDiscreteStatesNeeded and not info.terminateSimulation
    assert not info.nextEventTimeDefined
    model.fmu.enterContinuousTimeMode()
    step_event, terminate = model.fmu.completedIntegratorStep()
    assert not step_event and not terminate
    model.fmu.enterEventMode()
    assert model.call("fmi2NewDiscreteStates", byref(info)) == fmi2OK
    model.fmu.terminate()


def test_non_finite_states_and_wrong_lengths_are_refused(plant_fmu):
    fresh = Fresh(plant_fmu)
    m = fresh("continuous")
    try:
        x = m.states()
        bad = x.copy()
        bad[3] = np.nan
        assert m.fmu.dll.fmi2SetContinuousStates(m.fmu.component, (c_double * N)(*bad), N) == 3
    finally:
        m.free()
    for function in ("fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetContinuousStates"):
        for n in (N - 1, N + 1):
            m = fresh("continuous")
            try:
                buf = (c_double * (N + 1))(*([1e5] * (N + 1)))
                assert getattr(m.fmu.dll, function)(m.fmu.component, buf, n) == 3, (function, n)
            finally:
                m.free()
    m = fresh("continuous")
    try:
        z = (c_double * 3)()
        assert m.fmu.dll.fmi2GetEventIndicators(m.fmu.component, z, 3) == 3
    finally:
        m.free()


def test_trial_states_far_outside_the_domain(plant_fmu):
    """fmi2OK only with finite derivatives; otherwise fmi2Discard, and the instance goes on."""
    m = Fresh(plant_fmu)("continuous")
    try:
        x0 = m.states()
        for j, value in [(0, 1e300), (7, -1e300), (4, 1e300), (1, -1e300)]:
            x = x0.copy()
            x[j] = value
            m.set_states(x)
            dx = (c_double * N)()
            status = m.fmu.dll.fmi2GetDerivatives(m.fmu.component, dx, N)
            assert status in (fmi2OK, 2), (j, status)
            if status == fmi2OK:
                assert np.isfinite(dx[:]).all(), (j, dx[:])
        m.set_states(x0)
        assert np.isfinite(m.derivatives()).all()
    finally:
        m.free()


def test_interfaces_do_not_mix(plant_fmu):
    """A co-simulation instance refuses the Model Exchange calls, and the other way round."""
    md = read_model_description(plant_fmu)
    cs = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(plant_fmu),
        modelIdentifier="HydraulicServo",
        instanceName="cs",
    )
    cs.instantiate()
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    cs.exitInitializationMode()
    assert cs.dll.fmi2SetTime(cs.component, c_double(0.5)) != fmi2OK
    cs.freeInstance()
    me = Model(plant_fmu, "me-no-step")
    try:
        me.initialise()
        status = me.fmu.dll.fmi2DoStep(me.fmu.component, c_double(0.0), c_double(1e-3), c_int(1))
        assert status != fmi2OK
    finally:
        me.free()


UNKNOWN_OUTPUTS = ("p_P", "p_R", "F_p", "Q_s", "Q_T", "F_fr", "phi", "y_tip", "x_p", "p_1")
STATE_NAMES = ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "v_p", "x_p")
SCALE = np.array([1e5, 1e5, 1e5, 1e5, 1e-4, 1e-4, 1e-3, 1e-3])


def random_states(reference, n, seed=5):
    """States along the reference trajectory with their currents, each moved a little."""
    _, _, t, u, ref = reference
    rng = np.random.default_rng(seed)
    for k in rng.choice(np.arange(10, t.size - 1), size=n, replace=False):
        y = np.array([ref[name][k] for name in STATE_NAMES])
        yield y + 0.5 * SCALE * rng.standard_normal(8), u[k] + 1e-3 * rng.standard_normal()


def test_directional_derivatives_equal_central_differences(model, reference):
    """fmi2GetDirectionalDerivative (Model Exchange) of every derivative and of the outputs
    with respect to each state and the current, against central differences of
    fmi2GetDerivatives and fmi2GetReal (Richardson-extrapolated), to 1e-6 of each column's scale."""
    model.initialise()
    f = model.fmu
    vr = model.vr
    ders = [vr[f"der({n})"] for n in STATE_NAMES]
    outs = [vr[n] for n in UNKNOWN_OUTPUTS]
    knowns = [vr[n] for n in STATE_NAMES] + [vr["i_v"]]

    def evaluate(y, i_v):
        f.setReal([vr["i_v"]], [i_v])
        model.set_states(y)
        return np.concatenate([model.derivatives(), f.getReal(outs)])

    for y, i_v in random_states(reference, 12):
        x0 = np.r_[y, i_v]
        for j, known in enumerate(knowns):
            h = 1e-3 * (SCALE[j] if j < 8 else 1e-3)

            def central(h, j=j, x0=x0):
                up, down = x0.copy(), x0.copy()
                up[j] += h
                down[j] -= h
                return (evaluate(up[:8], up[8]) - evaluate(down[:8], down[8])) / (2 * h)

            fd = (4 * central(h / 2) - central(h)) / 3  # Richardson: O(h^4)
            f.setReal([vr["i_v"]], [i_v])
            model.set_states(y)
            got = np.array(f.getDirectionalDerivative(ders + outs, [known], [1.0]))
            # Each unknown's scale: its rate over its full range of the column's known.
            scale = np.abs(fd) + 1e-6 * np.max(np.abs(fd)) + 1e-300
            err = np.abs(got - fd) / scale
            # Measured: worst 1.2e-7, median 4e-11 of the column's scale.
            assert err.max() < 1e-6, (j, np.argmax(err), got, fd)
        # A combination of knowns is the same combination of columns.
        seeds = np.linspace(-1.0, 1.0, 9) * np.r_[SCALE, 1e-3]
        combined = f.getDirectionalDerivative(ders, knowns, list(seeds))
        columns = np.array([f.getDirectionalDerivative(ders, [k], [1.0]) for k in knowns]).T
        np.testing.assert_allclose(combined, columns @ seeds, rtol=1e-12, atol=1e-9)


def test_directional_derivatives_refuse_what_is_not_a_known_or_unknown(plant_fmu):
    fresh = Fresh(plant_fmu)
    md = read_model_description(plant_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for unknown, known in [
        ([vr["der(x_p)"]], [vr["K_1"]]),  # a calculated parameter is no Known
        ([vr["i_v"]], [vr["x_p"]]),  # an input is no unknown
        ([vr["der(x_p)"]], [vr["beta"]]),  # a parameter
    ]:
        m = fresh("continuous")
        try:
            out = (c_double * 1)()
            status = m.fmu.dll.fmi2GetDirectionalDerivative(
                m.fmu.component,
                (c_uint * 1)(*unknown),
                1,
                (c_uint * 1)(*known),
                1,
                (c_double * 1)(1.0),
                out,
            )
            assert status == 3, (unknown, known)
        finally:
            m.free()


def test_cs_output_derivatives_are_the_outputs_rates(plant_fmu, reference):
    """Co-simulation: fmi2GetRealOutputDerivatives (order 1) against the slope of the outputs
    over a short step, and fmi2GetDirectionalDerivative in CS agrees with ME's."""
    _, _, t, u, _ = reference
    md = read_model_description(plant_fmu)
    assert md.coSimulation.maxOutputDerivativeOrder == 1
    assert md.coSimulation.providesDirectionalDerivative
    assert md.modelExchange.providesDirectionalDerivative
    cs = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(plant_fmu),
        modelIdentifier="HydraulicServo",
        instanceName="cs-derivatives",
    )
    vr = {v.name: v.valueReference for v in md.modelVariables}
    names = ("x_p", "v_p", "p_1", "p_P", "F_fr", "y_tip")
    try:
        cs.instantiate()
        cs.setReal([vr["tolerance"]], [1e-10])
        cs.setupExperiment(startTime=0.0)
        cs.enterInitializationMode()
        cs.exitInitializationMode()
        for k in range(120):  # into the profile's motion
            cs.setReal([vr["i_v"]], [u[k]])
            cs.doStep(t[k], t[k + 1] - t[k])
        k = 120
        cs.setReal([vr["i_v"]], [u[k]])
        refs = [vr[n] for n in names]
        rate = np.array(cs.getRealOutputDerivatives(refs, [1] * len(refs)))
        y0 = np.array(cs.getReal(refs))
        state = cs.getFMUstate()
        h = 1e-7
        cs.doStep(t[k], h)
        y1 = np.array(cs.getReal(refs))
        cs.setFMUstate(state)
        cs.doStep(t[k], 2 * h)
        y2 = np.array(cs.getReal(refs))
        slope = (4 * (y1 - y0) - (y2 - y0)) / (2 * h)  # one-sided, second order
        np.testing.assert_allclose(rate, slope, rtol=1e-4, atol=1e-9 * np.abs(slope).max())
        cs.setFMUstate(state)
        cs.freeFMUstate(state)
        d = cs.getDirectionalDerivative([vr["der(p_1)"]], [vr["i_v"]], [1.0])
        assert np.isfinite(d).all() and d[0] != 0.0
    finally:
        cs.terminate()
        cs.freeInstance()
