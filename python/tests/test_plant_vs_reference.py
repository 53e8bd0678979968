"""The plant FMU, driven through fmpy's FMU2Slave with a zero-order-hold current, against the
independent reference model (scipy Radau at rtol 1e-10, converged to ~1e-5 Pa / 1e-14 m).

plant.md "Accuracy": at the default tolerance (1e-6) x_p stays within 1 um and p_1, p_2 within
0.01 bar of a solution computed at 1e-10, at every communication point. The current profile
(servo_reference.profiles) is checked for coverage and validity in test_reference_model."""

from __future__ import annotations

import numpy as np
import pytest

from harness import simulate_plant
from servo_reference import equilibrium, params_with, simulate
from servo_reference.profiles import low_pressure_profile, zoh_samples

X_TOL = 1e-6  # m
P_TOL = 1e3  # Pa (0.01 bar)


@pytest.fixture(scope="module")
def reference(plant_reference):
    _, eq, t, u, ref = plant_reference
    return eq, t, u, ref


@pytest.fixture(scope="module")
def fmu_run(plant_fmu, reference):
    _, t, u, _ = reference
    return simulate_plant(
        plant_fmu, t, u, outputs=("x_p", "v_p", "p_1", "p_2", "F_fr", "Q_s", "Q_T")
    )


def worst(name, got, want, t):
    err = np.abs(got - want)
    k = int(np.argmax(err))
    return (
        f"{name}: max error {err[k]:.3e} at t = {t[k]:.3f} s "
        f"(FMU {got[k]!r}, reference {want[k]!r})"
    )


def test_hold_current_and_initial_state(fmu_run, reference):
    eq, _, _, _ = reference
    assert fmu_run["i_hold"] == pytest.approx(eq["i_hold"], rel=1e-4, abs=1e-10), (
        f"i_hold: FMU {fmu_run['i_hold']!r} A, reference {eq['i_hold']!r} A"
    )
    assert fmu_run["x_p"][0] == pytest.approx(eq["x_0"], abs=1e-12)
    assert fmu_run["v_p"][0] == pytest.approx(0.0, abs=1e-12)
    assert fmu_run["p_1"][0] == pytest.approx(eq["p_1"], abs=10.0)
    assert fmu_run["p_2"][0] == pytest.approx(eq["p_2"], abs=10.0)


def test_trajectory_matches_the_reference(fmu_run, reference):
    _, t, _, ref = reference
    msgs = []
    for name, tol in (("x_p", X_TOL), ("p_1", P_TOL), ("p_2", P_TOL)):
        got, want = fmu_run[name], ref[name]
        assert got.shape == want.shape
        if not np.all(np.abs(got - want) < tol):
            msgs.append(worst(name, got, want, t) + f" > {tol:g}")
    assert not msgs, "\n".join(msgs)


def test_velocity_matches_the_reference(fmu_run, reference):
    # No bound in the spec for v_p; 1 mm/s is far looser than the x_p and p bounds imply.
    _, t, _, ref = reference
    got, want = fmu_run["v_p"], ref["v_p"]
    assert np.all(np.abs(got - want) < 1e-3), worst("v_p", got, want, t)


def test_hose_end_flows_and_friction_match_the_reference(fmu_run, reference):
    # Q_s, Q_T and F_fr (the measurements identification uses) from the reference's own
    # states and friction law. Bounds: the pressure bound through R (1000 Pa / R_11 is
    # 1.5e-6 m3/s; 1e-8 is far tighter) and, for F_fr, 1 N.
    _, t, _, ref = reference
    msgs = []
    for name, tol in (("Q_s", 1e-8), ("Q_T", 1e-8), ("F_fr", 1.0)):
        got, want = fmu_run[name], ref[name]
        if not np.all(np.abs(got - want) < tol):
            msgs.append(worst(name, got, want, t) + f" > {tol:g}")
    assert not msgs, "\n".join(msgs)


# ------------------------------------------------------------------------------------------
# At the edge: chambers drained to a few mbar, carried by the entrained air
# ------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def low_pressure(plant_fmu):
    p = params_with()
    eq = equilibrium(p)
    t, u = zoh_samples(low_pressure_profile(eq["i_hold"]), stop_time=0.4, step=1e-3)
    ref = simulate(u, t, p, rtol=1e-10)
    fmu = simulate_plant(plant_fmu, t, u, outputs=("x_p", "v_p", "p_1", "p_2"))
    return t, ref, fmu


def test_the_low_pressure_profile_drains_the_chambers_to_the_air(low_pressure):
    _, ref, _ = low_pressure
    low = np.minimum(ref["p_1"], ref["p_2"])
    assert low.min() < 0.01e5, low.min()  # a few mbar absolute
    assert np.sum(low < 1e5) > 100  # below 1 bar for over 100 points
    assert low.min() > 0.0  # and never below zero (the air law)
    assert 0.09 < ref["x_p"].min() and ref["x_p"].max() < 0.2


def test_low_pressure_trajectory_matches_the_reference(low_pressure):
    """plant.md "Accuracy" bounds (x_p 1 um, p 0.01 bar) where the air law dominates."""
    t, ref, fmu = low_pressure
    msgs = []
    for name, tol in (("x_p", X_TOL), ("p_1", P_TOL), ("p_2", P_TOL)):
        if not np.all(np.abs(fmu[name] - ref[name]) < tol):
            msgs.append(worst(name, fmu[name], ref[name], t) + f" > {tol:g}")
    assert not msgs, "\n".join(msgs)
