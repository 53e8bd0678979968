"""The independent reference model against plant.md's own numbers and against independent
calculations (finite differences, closed-form limits, a separate steady-state solve)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

import doc_tables
from servo_reference import (
    DEFAULT_PARAMS,
    K1,
    conductances,
    derivatives,
    end_stop_force,
    equilibrium,
    friction,
    mechanism,
    orifice,
    params_with,
    port_pressures,
    simulate,
)
from servo_reference.profiles import comparison_profile, zoh_samples

P = params_with()

# plant.md, "Reference values with the default parameters":
# x_p, phi (deg), phi' (rad/m), theta (deg), theta' (rad/m), M (kg), G (N), V/v_p^2 (kg/m)
SPEC_TABLE = [
    (0.00, -8.3663, 0.993138, 92.3662, -0.491644, 190.7163, 1053.6390, -182.5989),
    (0.10, -2.7619, 0.967218, 90.4463, -0.205462, 169.7111, 1035.9732, -52.4342),
    (0.15, 0.0000, 0.961538, 90.0000, -0.109890, 165.9696, 1031.0876, -24.6070),
    (0.30, 8.2467, 0.960928, 89.9514, 0.080133, 165.4203, 1019.7775, 14.2399),
]


def central_diff(f, x, h):
    """Richardson-extrapolated central differences: (first, second) derivative, O(h^4)."""
    d1 = lambda s: (f(x + s) - f(x - s)) / (2 * s)  # noqa: E731
    d2 = lambda s: (f(x + s) - 2 * f(x) + f(x - s)) / (s * s)  # noqa: E731
    return (4 * d1(h / 2) - d1(h)) / 3, (4 * d2(h / 2) - d2(h)) / 3


# ------------------------------------------------------------------------------------------
# Parameters
# ------------------------------------------------------------------------------------------

#: Parameters of the plant FMU that are settings of its integrator, not of the model.
FMU_ONLY = {"tolerance", "fixed_steps"}


def test_defaults_match_the_parameter_table_of_plant_md():
    """docs/plant.md (shipped) lists the model's parameters with the reference model's defaults."""
    table = doc_tables.defaults(doc_tables.parameter_rows("plant.md"))
    assert set(table) - FMU_ONLY == set(DEFAULT_PARAMS), set(table) - FMU_ONLY ^ set(DEFAULT_PARAMS)
    for name, value in DEFAULT_PARAMS.items():
        _shown, row = table[name]
        assert doc_tables.rounds_to(row.default, value), (
            f"{row.where}: {name} = {row.default}, the model has {value!r}"
        )
    assert table["tolerance"][0] == 1e-6
    assert table["fixed_steps"][0] == 0


def test_the_plant_md_check_can_fail():
    assert doc_tables.rounds_to("6.3333e-4", DEFAULT_PARAMS["Q_N"])
    assert not doc_tables.rounds_to("6.3334e-4", DEFAULT_PARAMS["Q_N"])
    assert not doc_tables.rounds_to("0", 1e-300) and doc_tables.rounds_to("0", 0.0)
    assert doc_tables.rounds_to("110e5", DEFAULT_PARAMS["p_s"])
    assert not doc_tables.rounds_to("111e5", DEFAULT_PARAMS["p_s"])


def test_unknown_parameter_names_are_rejected():
    with pytest.raises(KeyError):
        params_with(p_supply=1e7)


# ------------------------------------------------------------------------------------------
# Valve
# ------------------------------------------------------------------------------------------


def test_valve_gain_K1():
    assert K1(P) == pytest.approx(2.25687e-5, rel=2e-6)
    # and its definition: rated flow at rated current and rated drop per land
    assert K1(P) * P["i_N"] * math.sqrt(P["dp_N"]) == pytest.approx(38e-3 / 60, rel=1e-12)


def test_conductance_table_and_clamp():
    k1, k0, iN = K1(P), P["K_0"], P["i_N"]
    assert conductances(5e-3, P) == pytest.approx((k1 * 5e-3 + k0, k0, k1 * 5e-3 + k0, k0))
    assert conductances(-5e-3, P) == pytest.approx((k0, k1 * 5e-3 + k0, k0, k1 * 5e-3 + k0))
    assert conductances(0.0, P) == pytest.approx((k0, k0, k0, k0))
    assert conductances(20e-3, P) == pytest.approx(conductances(iN, P))  # clamp at +i_N
    assert conductances(-1.0, P) == pytest.approx(conductances(-iN, P))  # and at -i_N


def test_orifice_law():
    r = P["dp_reg"]
    for dp in (1e2, 3e4, 5e6):
        assert orifice(-dp, P) == -orifice(dp, P)  # odd
    assert orifice(1e9, P) == pytest.approx(math.sqrt(1e9), rel=1e-9)  # -> sqrt far from 0
    h = 1e-3
    assert (orifice(h, P) - orifice(-h, P)) / (2 * h) == pytest.approx(1 / math.sqrt(r), rel=1e-9)
    assert orifice(r, P) == pytest.approx(r / (2 * r * r) ** 0.25, rel=1e-15)


@pytest.mark.parametrize("i_v", [8e-3, -6e-3, 0.0, 20e-3, -1e-6])
@pytest.mark.parametrize("flows", [(2e-4, 2e-4), (-5e-5, 1e-4), (1e-7, -3e-8), (3e-4, -2e-4)])
def test_port_pressures_solve_the_port_equations(i_v, flows):
    p_1, p_2 = 40e5, 75e5
    Q_11, Q_12 = flows
    p_P, p_R = port_pressures(p_1, p_2, Q_11, Q_12, i_v, P)
    k_PA, k_PB, k_BT, k_AT = conductances(i_v, P)
    res_P = k_PA * orifice(p_P - p_1, P) + k_PB * orifice(p_P - p_2, P) - Q_11
    res_T = k_AT * orifice(p_1 - p_R, P) + k_BT * orifice(p_2 - p_R, P) - Q_12
    scale = max(abs(Q_11), abs(Q_12), 1e-9)
    assert abs(res_P) <= 1e-11 * scale + 1e-16
    assert abs(res_T) <= 1e-11 * scale + 1e-16


def test_port_pressure_is_the_papers_series_orifice_without_leakage():
    """K_0 = 0, i > 0, dp_reg -> 0: p_P = p_1 + C_R1 Q_11 |Q_11|, C_R1 = (K_1 i)^-2 (eq. 17e)."""
    p = params_with(K_0=0.0, dp_reg=1e-3)
    i, p_1, p_2 = 7e-3, 30e5, 20e5
    C_R1 = (K1(p) * i) ** -2
    for Q in (1e-4, 2.5e-4, -1e-4):
        p_P, p_R = port_pressures(p_1, p_2, Q, Q, i, p)
        assert p_P == pytest.approx(p_1 + C_R1 * Q * abs(Q), rel=1e-9)
        assert p_R == pytest.approx(p_2 - C_R1 * Q * abs(Q), rel=1e-9)  # B -> T


# ------------------------------------------------------------------------------------------
# Mechanism
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("row", SPEC_TABLE, ids=[f"x={r[0]}" for r in SPEC_TABLE])
def test_mechanism_against_the_spec_table(row):
    x, phi, dphi, theta, dtheta, M, G, V = row
    m = mechanism(x, P)
    assert math.degrees(m["phi"]) == pytest.approx(phi, abs=1e-4)
    assert m["dphi"] == pytest.approx(dphi, abs=1e-6)
    assert math.degrees(m["theta"]) == pytest.approx(theta, abs=1e-4)
    assert m["dtheta"] == pytest.approx(dtheta, abs=1e-6)
    assert m["M"] == pytest.approx(M, abs=1e-4)
    assert m["G"] == pytest.approx(G, abs=1e-4)
    # The table's V/v^2 is off in its last digit at both ends of the stroke: -182.5989 and
    # 14.2399 where the analytic values are -182.59865 and 14.239848, which
    # test_V_is_half_dM_dx confirms by Richardson extrapolation of M (1.4e-6 and 3.6e-6
    # relative; the table was probably made by finite differences). Hence a relative bound.
    assert m["V_over_v2"] == pytest.approx(V, rel=5e-6)


def test_kinematics_closes_the_cylinder_loop():
    (r1, r2, L0, stroke) = (P["r_1"], P["r_2"], P["L_0"], P["stroke"])
    b = np.array([r1, -r2 - (L0 + stroke / 2)])
    c = np.array([r1, -r2])
    for x in np.linspace(0.0, stroke, 7):
        m = mechanism(x, P)
        R = np.array(
            [[math.cos(m["phi"]), -math.sin(m["phi"])], [math.sin(m["phi"]), math.cos(m["phi"])]]
        )
        d = R @ c - b
        assert np.hypot(*d) == pytest.approx(L0 + x, rel=1e-13)
        assert m["theta"] == pytest.approx(math.atan2(d[1], d[0]), abs=1e-14)


@pytest.mark.parametrize("x", [0.0, 0.05, 0.12, 0.15, 0.22, 0.30])
def test_mechanism_derivatives_against_finite_differences(x):
    m = mechanism(x, P)
    dphi, ddphi = central_diff(lambda s: mechanism(s, P)["phi"], x, 1e-3)
    dth, ddth = central_diff(lambda s: mechanism(s, P)["theta"], x, 1e-3)
    assert m["dphi"] == pytest.approx(dphi, rel=1e-8)
    assert m["ddphi"] == pytest.approx(ddphi, rel=1e-6, abs=1e-6)
    assert m["dtheta"] == pytest.approx(dth, rel=1e-8)
    assert m["ddtheta"] == pytest.approx(ddth, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("x", [0.0, 0.1, 0.15, 0.3])
def test_V_is_half_dM_dx(x):
    dM, _ = central_diff(lambda s: mechanism(s, P)["M"], x, 1e-3)
    assert mechanism(x, P)["V_over_v2"] == pytest.approx(0.5 * dM, rel=1e-8)


def test_G_is_the_gradient_of_the_potential_energy():
    """G = dU/dx_p with U = g[(beam_moment + m_load r_3) sin phi + cyl_moment sin theta]."""
    p = params_with(cyl_moment=3.0)

    def U(x):
        m = mechanism(x, p)
        return p["g"] * (
            (p["beam_moment"] + p["m_load"] * p["r_3"]) * math.sin(m["phi"])
            + p["cyl_moment"] * math.sin(m["theta"])
        )

    for x in (0.02, 0.15, 0.28):
        assert mechanism(x, p)["G"] == pytest.approx(central_diff(U, x, 1e-3)[0], rel=1e-9)


def test_friction_and_end_stops():
    dphi = mechanism(0.15, P)["dphi"]
    assert friction(0.0, dphi, P) == 0.0
    assert friction(-0.2, dphi, P) == pytest.approx(-friction(0.2, dphi, P))
    # Near v_th the Stribeck peak shows (F_s = 80 N), far out Coulomb + viscous
    assert friction(5e-3, dphi, P) > 70.0
    assert friction(1.0, dphi, P) == pytest.approx(50 + 300 + P["b_pin"] * dphi**2, rel=1e-9)
    assert end_stop_force(0.15, 5.0, P) == 0.0
    assert end_stop_force(-1e-3, 0.0, P) == pytest.approx(1e5)  # pushes back out
    assert end_stop_force(0.301, 0.0, P) == pytest.approx(-1e5)  # pushes back in
    assert end_stop_force(-1e-3, 2.0, P) == 0.0  # leaving: no pull


# ------------------------------------------------------------------------------------------
# Initialisation
# ------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def eq():
    return equilibrium(P)


def test_equilibrium_matches_the_spec(eq):
    assert eq["p_1"] / 1e5 == pytest.approx(43.2, abs=0.05)
    assert eq["p_2"] / 1e5 == pytest.approx(67.8, abs=0.05)
    assert eq["i_hold"] * 1e3 == pytest.approx(-0.017, abs=5e-4)
    # force balance with the spec table's G(0.10) (independent of the reference's mechanism)
    assert P["A_1"] * eq["p_1"] - P["A_2"] * eq["p_2"] == pytest.approx(1035.9732, abs=1e-3)
    # the hoses carry the leakage flow only
    assert eq["p_C11"] == pytest.approx(P["p_s"] - P["R_11"] * eq["Q"], rel=1e-14)
    assert eq["p_C12"] == pytest.approx(P["p_T"] + P["R_12"] * eq["Q"], rel=1e-14)
    assert 0 < eq["Q"] < 1e-5
    assert eq["Q_11"] == pytest.approx(eq["Q_12"], rel=1e-9)


def test_equilibrium_is_stationary(eq):
    dy = derivatives(0.0, eq["state"], eq["i_hold"], P)
    # scales: a pressure moves ~1e9 Pa/s per l/min of imbalance; 1e-3 Pa/s is stationary
    assert np.all(np.abs(dy[:4]) < 1e-3), dy
    assert np.all(np.abs(dy[4:6]) < 1e-12), dy
    assert abs(dy[6]) < 1e-10 and dy[7] == 0.0, dy
    # and stays put when integrated, whereas 0.1 mA more or less drives it off at once
    t = np.linspace(0, 0.2, 21)
    held = simulate(np.full(t.size, eq["i_hold"]), t, P, rtol=1e-9)
    assert np.max(np.abs(held["x_p"] - eq["x_0"])) < 1e-9
    assert np.max(np.abs(held["p_1"] - eq["p_1"])) < 1.0
    assert np.max(np.abs(held["p_2"] - eq["p_2"])) < 1.0
    up = simulate(np.full(t.size, eq["i_hold"] + 1e-4), t, P, rtol=1e-8)
    down = simulate(np.full(t.size, eq["i_hold"] - 1e-4), t, P, rtol=1e-8)
    assert up["x_p"][-1] - eq["x_0"] > 1e-4
    assert down["x_p"][-1] - eq["x_0"] < -1e-4


def test_equilibrium_elsewhere_in_the_stroke():
    p = params_with(x_0=0.25)
    e = equilibrium(p)
    G = mechanism(0.25, p)["G"]
    assert p["A_1"] * e["p_1"] - p["A_2"] * e["p_2"] == pytest.approx(G, abs=1e-6)
    dy = derivatives(0.0, e["state"], e["i_hold"], p)
    assert np.all(np.abs(dy[:4]) < 1e-3) and abs(dy[6]) < 1e-10, dy


# ------------------------------------------------------------------------------------------
# Dynamics
# ------------------------------------------------------------------------------------------


def quasi_steady_velocity(i, x, p):
    """Independent algebraic solve: constant velocity v at position x and current i > 0
    (all pressures and flows steady, hoses static, no acceleration)."""
    k_PA, k_PB, k_BT, k_AT = conductances(i, p)
    m = mechanism(x, p)
    s = lambda d: orifice(d, p)  # noqa: E731

    def res(z):
        p1, p2, pP, pR = z[:4] * 1e5
        v = z[4]
        Q11 = (p["p_s"] - pP) / p["R_11"]
        Q12 = (pR - p["p_T"]) / p["R_12"]
        leak = p["C_pin"] * (p1 - p2)
        return [
            (k_PA * s(pP - p1) + k_PB * s(pP - p2) - Q11) * 1e6,
            (k_AT * s(p1 - pR) + k_BT * s(p2 - pR) - Q12) * 1e6,
            (k_PA * s(pP - p1) - k_AT * s(p1 - pR) - leak - p["A_1"] * v) * 1e6,
            (k_PB * s(pP - p2) - k_BT * s(p2 - pR) + leak + p["A_2"] * v) * 1e6,
            (
                p["A_1"] * p1
                - p["A_2"] * p2
                - m["G"]
                - friction(v, m["dphi"], p)
                - m["V_over_v2"] * v * v
            )
            / 100,
        ]

    z = fsolve(res, [40, 15, 109, 2, 0.3], xtol=1e-13)
    assert np.max(np.abs(res(z))) < 1e-6
    return z[4]


def test_constant_current_reaches_the_independent_steady_velocity(eq):
    # Gravity G(x) varies slowly with x, so the motion is quasi-steady after the transient.
    t = np.linspace(0, 0.12, 121)
    r = simulate(np.full(t.size, 3e-3), t, P, rtol=1e-9)
    v_qs = quasi_steady_velocity(3e-3, r["x_p"][-1], P)
    assert 0.1 < v_qs < 1.0
    assert r["v_p"][-1] == pytest.approx(v_qs, rel=2e-3)


def test_zero_order_hold_semantics():
    t = np.linspace(0, 0.03, 31)
    step = lambda tk: 0.0 if tk < 0.01 - 1e-12 else 2e-3  # noqa: E731
    u = np.array([step(tk) for tk in t])
    base = simulate(u, t, P, rtol=1e-8)
    same = simulate(step, t, P, rtol=1e-8)
    np.testing.assert_array_equal(base["x_p"], same["x_p"])
    # the last sample is never applied; a changed sample k acts only after t_k
    last = u.copy()
    last[-1] = -1e-2
    np.testing.assert_array_equal(simulate(last, t, P, rtol=1e-8)["p_1"], base["p_1"])
    k = 20
    mid = u.copy()
    mid[k] = -1e-2
    r = simulate(mid, t, P, rtol=1e-8)
    np.testing.assert_array_equal(r["p_1"][: k + 1], base["p_1"][: k + 1])
    assert abs(r["p_1"][k + 1] - base["p_1"][k + 1]) > 1e3


def test_the_fmu_comparison_profile_stays_valid(eq):
    """The current profile of test_plant_vs_reference visits both signs, null and saturation,
    and keeps the piston inside 0.02-0.28 m without cavitation."""
    t, u = zoh_samples(comparison_profile(eq["i_hold"]))
    assert u.max() > P["i_N"] and u.min() < -P["i_N"]
    assert np.any(u == 0.0) and np.any(np.isclose(u, eq["i_hold"]))
    r = simulate(u, t, P, rtol=1e-6)
    assert 0.02 < r["x_p"].min() and r["x_p"].max() < 0.28
    assert r["x_p"].max() - r["x_p"].min() > 0.1
    assert r["v_p"].max() > 0.5 and r["v_p"].min() < -0.5
    assert not r["cavitating"].any()
    assert r["p_1"].max() < 200e5 and r["p_2"].max() < 200e5


def test_beta_eff_follows_plant_md():
    from servo_reference import beta_eff

    # alpha = 0: the paper's constant beta, at any pressure.
    dry = params_with(air_fraction=0.0)
    for pr in (-100e5, 0.0, 1e5, 300e5):
        assert beta_eff(pr, dry) == dry["beta"]
    # With air: about beta at supply pressure, about p itself far below alpha*p_atm.
    wet = params_with(air_fraction=1e-2)
    assert beta_eff(110e5, wet) == pytest.approx(
        wet["beta"] / (1 + 1e-2 * 1.01325e5 * wet["beta"] / 110e5**2), rel=1e-3
    )
    for pr in (1.0, 3.0, 10.0):
        assert beta_eff(pr, wet) == pytest.approx(pr, rel=2 * pr / (1e-2 * 1.01325e5))
    # Guarded below p_floor = 1 Pa.
    assert beta_eff(-5.0, wet) == beta_eff(1.0, wet)
