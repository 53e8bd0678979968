"""The Stewart platform reference model (python/stewart_reference) against the published
reference values of its contract and against independent calculations: finite differences,
an identity of the rigid-body equations, closed-form limits, a second composition of the same
equations, a bracketed scalar port solve, the 1-dof servo's reference model (whose actuator,
python/hydraulic_actuator, the legs share) and convergence in the tolerance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import doc_tables
import stewart_reference as sr
from stewart_reference import hydraulics as hyd
from stewart_reference import kinematics as kin
from stewart_reference.model import N_STATES, Plant

P = sr.params_with()
PLANT = Plant.of(P)
EQ = sr.equilibrium(PLANT)

#: The contract's reference values (defaults, home pose).
SPEC_Z_HOME = 1.139093  # m
SPEC_COND_J = 4.42
SPEC_LEG_FORCE = 452.378  # N
SPEC_P_1_BAR = 36.722
SPEC_P_2_BAR = 74.278
SPEC_I_HOLD_MA = -0.02798


def half_unit(printed: str) -> float:
    """Half a unit in the last printed digit of a number written as ``printed``."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** (-decimals)


def random_reachable_poses(n: int, seed: int, margin: float = 0.005) -> np.ndarray:
    """n random poses (displacement from home) whose legs are all inside the stroke."""
    rng = np.random.default_rng(seed)
    span = np.array([0.08, 0.08, 0.10, math.radians(8), math.radians(8), math.radians(10)])
    poses = []
    while len(poses) < n:
        pose = rng.uniform(-1.0, 1.0, 6) * span
        x = sr.inverse_kinematics(pose, P)["x"]
        if np.all(x > margin) and np.all(x < P["stroke"] - margin):
            poses.append(pose)
    return np.array(poses)


def random_states(n: int, seed: int):
    """Random states around the equilibrium (some legs beyond the stroke) and currents."""
    rng = np.random.default_rng(seed)
    for j in range(n):
        y = EQ["state"].copy()
        y[0:3] += rng.normal(0.0, 0.02, 3)
        if j % 4 == 0:
            y[2] += 0.2  # legs beyond the end of the stroke
        y[3:7] = 1.01 * (y[3:7] + rng.normal(0.0, 0.05, 4))  # not normalised on purpose
        y[7:13] = rng.normal(0.0, 0.2, 6)
        y[13:] *= 1.0 + rng.normal(0.0, 0.2, 36)
        i_v = rng.normal(0.0, 3e-3, 6) * (1e-3 if j % 3 == 0 else 1.0)  # some near null
        yield y, i_v


# ------------------------------------------------------------------------------------------
# Parameters, geometry
# ------------------------------------------------------------------------------------------


def test_parameters_and_unknown_names():
    for name in (
        "r_a",
        "r_b",
        "beta_a",
        "beta_b",
        "h_c",
        "l_0",
        "m_pl",
        "I_xx",
        "I_yy",
        "I_zz",
        "air_fraction",
        "p_cavitation",
        "x_0",
        "yaw_0",
        "k_stop",
        "g",
    ):
        assert name in sr.DEFAULT_PARAMS
    for name in ("r_1", "L_0", "J_beam", "m_load", "b_pin", "beam_moment"):
        assert name not in sr.DEFAULT_PARAMS  # the 1-dof mechanism's
    assert P["beta_a"] == pytest.approx(math.radians(12.0), rel=1e-15)
    with pytest.raises(KeyError):
        sr.params_with(r_base=1.0)
    assert sr.params_with(m_pl=300)["m_pl"] == 300.0


def test_leg_defaults_agree_with_the_1dof_reference_model():
    from servo_reference import DEFAULT_PARAMS as SERVO

    shared = set(SERVO) & set(sr.DEFAULT_PARAMS) - {"x_0"}  # x_0 is the platform's here
    assert len(shared) >= 25
    for name in shared:
        assert sr.DEFAULT_PARAMS[name] == pytest.approx(SERVO[name], rel=1e-12), name
    assert sr.K1(P) == pytest.approx(2.25687e-5, rel=5e-6)  # plant.md


def test_defaults_match_the_parameter_tables_of_stewart_md():
    """The shipped docs: the platform's tables of docs/stewart.md and the actuator groups of
    docs/plant.md (each leg is that actuator) hold the reference model's defaults."""
    platform = doc_tables.defaults(
        doc_tables.parameter_rows("stewart.md"),
        ("Platform geometry and inertia", "Initial pose and integrator"),
    )
    legs = doc_tables.defaults(doc_tables.parameter_rows("plant.md"), doc_tables.ACTUATOR_GROUPS)
    assert not set(platform) & set(legs), set(platform) & set(legs)
    table = {**platform, **legs}
    fmu_only = {"tolerance", "fixed_steps"}  # the FMU's integrator settings
    assert set(table) - fmu_only == set(sr.DEFAULT_PARAMS), set(table) - fmu_only ^ set(
        sr.DEFAULT_PARAMS
    )
    for name, value in sr.DEFAULT_PARAMS.items():
        _, row = table[name]
        assert doc_tables.rounds_to(row.default, value), (
            f"{row.where}: {name} = {row.default}, the model has {value!r}"
        )


def test_joint_layout_and_home_pose():
    a = sr.base_joints(P)
    b = sr.platform_joints(P)
    ang_a = np.degrees(np.arctan2(a[:, 1], a[:, 0])) % 360
    ang_b = np.degrees(np.arctan2(b[:, 1], b[:, 0])) % 360
    np.testing.assert_allclose(ang_a, np.array([-12, 12, 108, 132, 228, 252]) % 360, atol=1e-12)
    np.testing.assert_allclose(ang_b, [312, 48, 72, 168, 192, 288], atol=1e-12)
    np.testing.assert_allclose(np.hypot(a[:, 0], a[:, 1]), P["r_a"], rtol=1e-15)
    np.testing.assert_allclose(np.hypot(b[:, 0], b[:, 1]), P["r_b"], rtol=1e-15)
    np.testing.assert_array_equal(a[:, 2], 0.0)
    np.testing.assert_array_equal(b[:, 2], -P["h_c"])
    assert abs(sr.z_home(P) - SPEC_Z_HOME) <= half_unit("1.139093")
    ik = sr.inverse_kinematics(np.zeros(6), P)
    np.testing.assert_allclose(ik["x"], P["stroke"] / 2, atol=1e-15)
    np.testing.assert_allclose(ik["pos"], [0.0, 0.0, sr.z_home(P)], atol=0)


def test_rotation_conventions():
    rng = np.random.default_rng(3)
    for _ in range(50):
        rpy = rng.uniform(-1.2, 1.2, 3)
        R = sr.euler_to_R(*rpy)
        np.testing.assert_allclose(R, kin.rot_z(rpy[2]) @ kin.rot_y(rpy[1]) @ kin.rot_x(rpy[0]))
        np.testing.assert_allclose(sr.quat_to_R(sr.euler_to_quat(*rpy)), R, atol=1e-15)
        np.testing.assert_allclose(sr.R_to_euler(R), rpy, atol=1e-14)
        # the quaternion rotates vectors as q (x) (0, v) (x) q*
        q = sr.euler_to_quat(*rpy)
        v = rng.normal(size=3)
        qc = q * np.array([1, -1, -1, -1])
        rotated = kin.quat_multiply(kin.quat_multiply(q, np.concatenate([[0], v])), qc)
        np.testing.assert_allclose(rotated[1:], R @ v, atol=1e-14)


# ------------------------------------------------------------------------------------------
# Kinematics
# ------------------------------------------------------------------------------------------


def test_forward_of_inverse_kinematics_is_the_identity_at_1000_random_poses():
    poses = random_reachable_poses(1000, seed=11)
    worst_pose = worst_res = 0.0
    for pose in poses:
        x = sr.inverse_kinematics(pose, P)["x"]
        found, info = sr.forward_kinematics(x, P)  # warm start: home
        worst_pose = max(worst_pose, float(np.max(np.abs(found - pose))))
        worst_res = max(worst_res, info["residual"])
    assert worst_res <= 1e-12
    assert worst_pose <= 1e-12, worst_pose  # m and rad


def test_forward_kinematics_warm_start_and_failure():
    pose = np.array([0.03, -0.02, 0.05, 0.05, -0.04, 0.1])
    x = sr.inverse_kinematics(pose, P)["x"]
    cold = sr.forward_kinematics(x, P)[1]["iterations"]
    warm = sr.forward_kinematics(x, P, guess=pose + 1e-6)[1]["iterations"]
    assert warm < cold
    with pytest.raises(RuntimeError):
        sr.forward_kinematics(np.full(6, -0.9), P)  # 0.1 m legs cannot span the joints


def _moved(pose, twist, tau):
    """Absolute position and R after moving for tau with the constant twist (v, omega)."""
    pos, R = kin.pose_to_frame(pose, P)
    return pos + tau * twist[:3], kin.rotation_vector_to_R(tau * twist[3:]) @ R


def test_jacobian_against_finite_differences_of_leg_lengths():
    rng = np.random.default_rng(5)
    for pose in random_reachable_poses(20, seed=7):
        twist = rng.normal(0.0, 1.0, 6)
        J = sr.jacobian(pose, P)
        h = 1e-5

        def lengths(tau):
            pos, R = _moved(pose, twist, tau)
            return kin.legs_of_frame(pos, R, P)["l"]

        d1 = lambda s: (lengths(s) - lengths(-s)) / (2 * s)  # noqa: E731
        fd = (4 * d1(h / 2) - d1(h)) / 3  # Richardson, O(h^4)
        np.testing.assert_allclose(J @ twist, fd, rtol=0, atol=1e-9 * np.abs(fd).max())


def test_jdot_t_against_finite_differences_along_a_motion():
    rng = np.random.default_rng(6)
    for pose in random_reachable_poses(20, seed=8):
        twist = rng.normal(0.0, 1.0, 6)

        def J_t(tau):
            pos, R = _moved(pose, twist, tau)
            return kin.jacobian_of_legs(kin.legs_of_frame(pos, R, P)) @ twist

        def lengths(tau):
            pos, R = _moved(pose, twist, tau)
            return kin.legs_of_frame(pos, R, P)["l"]

        h = 1e-4
        d1 = lambda s: (J_t(s) - J_t(-s)) / (2 * s)  # noqa: E731
        fd = (4 * d1(h / 2) - d1(h)) / 3
        jdt = sr.jdot_t(pose, twist, P)
        np.testing.assert_allclose(jdt, fd, rtol=0, atol=1e-8 * np.abs(fd).max())
        # the same as the second derivative of the leg lengths (t is constant: x_dd = J_dot t)
        h2 = 1e-3
        d2 = lambda s: (lengths(s) - 2 * lengths(0) + lengths(-s)) / (s * s)  # noqa: E731
        fd2 = (4 * d2(h2 / 2) - d2(h2)) / 3
        np.testing.assert_allclose(jdt, fd2, rtol=0, atol=1e-6 * np.abs(fd2).max())


def test_euler_rates_and_angular_velocity():
    rng = np.random.default_rng(9)
    for _ in range(20):
        rpy = rng.uniform(-0.8, 0.8, 3)
        rates = rng.normal(size=3)
        accs = rng.normal(size=3)
        omega = sr.euler_rates_to_omega(rpy, rates)
        h = 1e-6
        Rdot = (sr.euler_to_R(*(rpy + h * rates)) - sr.euler_to_R(*(rpy - h * rates))) / (2 * h)
        W = Rdot @ sr.euler_to_R(*rpy).T  # [omega]x
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], omega, atol=1e-8)
        np.testing.assert_allclose(sr.omega_to_euler_rates(rpy, omega), rates, atol=1e-12)

        def om(tau):
            return sr.euler_rates_to_omega(
                rpy + tau * rates + 0.5 * tau**2 * accs, rates + tau * accs
            )

        fd = (om(h) - om(-h)) / (2 * h)
        np.testing.assert_allclose(sr.euler_acc_to_omega_dot(rpy, rates, accs), fd, atol=1e-7)
        # pose rates -> twist -> leg rates, against the leg lengths along the pose path
        pose = np.concatenate([rng.normal(0, 0.02, 3), 0.1 * rpy])
        prates = rng.normal(size=6)
        t = sr.twist_from_pose_rates(pose, prates)
        x = lambda s: sr.inverse_kinematics(pose + s * prates, P)["x"]  # noqa: E731
        np.testing.assert_allclose(sr.jacobian(pose, P) @ t, (x(h) - x(-h)) / (2 * h), atol=1e-8)


# ------------------------------------------------------------------------------------------
# Statics
# ------------------------------------------------------------------------------------------


def test_statics_reference_values_of_the_contract():
    assert abs(EQ["cond_J"] - SPEC_COND_J) <= half_unit("4.42")  # 2-norm condition
    np.testing.assert_allclose(EQ["F_leg"], SPEC_LEG_FORCE, rtol=0, atol=half_unit("452.378"))
    np.testing.assert_allclose(EQ["p_1"] / 1e5, SPEC_P_1_BAR, rtol=0, atol=half_unit("36.722"))
    np.testing.assert_allclose(EQ["p_2"] / 1e5, SPEC_P_2_BAR, rtol=0, atol=half_unit("74.278"))
    np.testing.assert_allclose(
        EQ["i_hold"] * 1e3, SPEC_I_HOLD_MA, rtol=0, atol=half_unit("0.02798")
    )
    # the wrench balance itself, and every leg's force balance
    J = EQ["J"]
    np.testing.assert_allclose(J.T @ EQ["F_leg"], [0, 0, P["m_pl"] * P["g"], 0, 0, 0], atol=1e-10)
    np.testing.assert_allclose(P["A_1"] * EQ["p_1"] - P["A_2"] * EQ["p_2"], EQ["F_leg"], rtol=1e-12)


def test_leg_equilibrium_agrees_with_the_1dof_reference_model():
    """The leg equilibrium with the 1-dof mechanism's gravity term in place of the leg force
    is the 1-dof plant's initial state (plant.md: x_0 = 0.10 m -> 43.2 bar, 67.8 bar, -0.017 mA)."""
    import servo_reference as servo

    ref = servo.equilibrium(servo.params_with(), x_0=0.10)
    mine = sr.leg_equilibrium(ref["G"], P)
    assert mine["p_1"] / 1e5 == pytest.approx(43.2, abs=0.05)
    assert mine["p_2"] / 1e5 == pytest.approx(67.8, abs=0.05)
    assert mine["i_hold"] * 1e3 == pytest.approx(-0.017, abs=0.0005)
    for name in ("p_1", "p_2", "p_C11", "p_C12", "Q_11", "Q_12", "i_hold"):
        assert mine[name] == pytest.approx(ref[name], rel=1e-7, abs=1e-15), name


def _bracketed_node(Q, ka, pa, kb, pb, r):
    """The root of ka s(x - pa) + kb s(x - pb) = Q by brentq on a bracket (for |d| >= r,
    s(d) >= sqrt(|d|)/2^(1/4), so |x - node| >= sqrt(2) (Q/k)^2 carries the flow): a solve
    independent of the Newton iteration under test."""

    def f(x):
        da, db = x - pa, x - pb
        return ka * da / (da * da + r * r) ** 0.25 + kb * db / (db * db + r * r) ** 0.25 - Q

    delta = 2.0 * max(r, math.sqrt(2.0) * (Q / (ka + kb)) ** 2) + 1.0
    return brentq(
        f,
        min(pa, pb) - delta,
        max(pa, pb) + delta,
        xtol=1e-9,
        rtol=4.0 * np.finfo(float).eps,
        maxiter=500,
    )


def test_port_pressures_agree_with_a_bracketed_scalar_solve():
    """The vectorised port solve (Newton from the square-root law's closed-form root, shared
    with the 1-dof model) against brentq one element at a time, over pressures below zero to
    above supply, flows over four decades and currents from null to beyond saturation."""
    rng = np.random.default_rng(2)
    n = 300
    p1 = rng.uniform(-2e5, 115e5, n)
    p2 = rng.uniform(-2e5, 115e5, n)
    Q11 = rng.normal(0, 1e-4, n) * rng.choice([1, 1e-2, 1e-4], n)
    Q12 = rng.normal(0, 1e-4, n) * rng.choice([1, 1e-2, 1e-4], n)
    iv = rng.uniform(-0.02, 0.02, n) * rng.choice([1, 1e-3, 1e-6, 0], n)
    r = P["dp_reg"]
    pP, pR = sr.port_pressures(p1, p2, Q11, Q12, iv, P)
    for k in range(n):
        k_PA, k_PB, k_BT, k_AT = (float(c) for c in hyd.conductances(iv[k], P))
        a = _bracketed_node(Q11[k], k_PA, p1[k], k_PB, p2[k], r)
        b = _bracketed_node(-Q12[k], k_AT, p1[k], k_BT, p2[k], r)  # s is odd
        assert pP[k] == pytest.approx(a, rel=1e-12, abs=1e-6)
        assert pR[k] == pytest.approx(b, rel=1e-12, abs=1e-6)
    # one leg at a time gives what the batch gives
    for k in range(0, n, 37):
        one = sr.port_pressures(p1[k], p2[k], Q11[k], Q12[k], iv[k], P)
        assert one[0] == pytest.approx(pP[k], rel=1e-15, abs=1e-8)
        assert one[1] == pytest.approx(pR[k], rel=1e-15, abs=1e-8)
    # the residuals of the port equations are at round-off
    k_PA, k_PB, k_BT, k_AT = hyd.conductances(iv, P)
    res = k_PA * hyd.orifice(pP - p1, r) + k_PB * hyd.orifice(pP - p2, r) - Q11
    flow_scale = np.abs(Q11) + (k_PA + k_PB) * np.sqrt(np.abs(pP - p1) + np.abs(pP - p2) + r)
    assert np.max(np.abs(res) / flow_scale) < 1e-13


def test_initial_pose_outside_the_workspace_is_refused():
    with pytest.raises(ValueError, match="leg"):
        sr.equilibrium(sr.params_with(z_0=0.2))
    with pytest.raises(ValueError, match="stroke"):
        sr.equilibrium(sr.params_with(x_0=0.4))  # legs 3 and 6 beyond the stroke


# ------------------------------------------------------------------------------------------
# Right-hand side
# ------------------------------------------------------------------------------------------


def test_fused_rhs_equals_the_plain_composition_of_the_equations():
    for y, i_v in random_states(40, seed=4):
        fast = sr.derivatives(0.0, y, i_v, PLANT)
        plain = sr.derivatives_reference(y, i_v, PLANT)
        scale = np.abs(plain) + 1e-9 * np.abs(plain).max()
        assert np.max(np.abs(fast - plain) / scale) < 1e-11
    # a batch gives the columns' derivatives
    ys = np.column_stack([y for y, _ in random_states(5, seed=1)])
    i_v = np.full(6, 1e-3)
    batch = sr.derivatives(0.0, ys, i_v, PLANT)
    for j in range(ys.shape[1]):
        np.testing.assert_allclose(
            batch[:, j], sr.derivatives(0.0, ys[:, j], i_v, PLANT), rtol=1e-13, atol=1e-300
        )


@pytest.mark.parametrize("pose", [np.zeros(6), np.array([0.03, -0.02, 0.04, 0.05, -0.03, 0.08])])
def test_equilibrium_is_stationary(pose):
    p = sr.params_with(**dict(zip(("x_0", "y_0", "z_0", "roll_0", "pitch_0", "yaw_0"), pose)))
    plant = Plant.of(p)
    eq = sr.equilibrium(plant)
    dy = sr.derivatives(0.0, eq["state"], eq["i_hold"], plant)
    g = p["g"]
    assert np.max(np.abs(dy[0:7])) == 0.0  # v = 0, omega = 0
    assert np.max(np.abs(dy[7:10])) < 1e-12 * g  # m/s^2
    assert np.max(np.abs(dy[10:13])) < 1e-12 * g  # rad/s^2 (lever ~ 1 m)
    H = dy[13:].reshape(6, 6)
    # pressure rates as flows (times the capacitance), against the leakage flow through them
    C_1, C_2 = hyd.chamber_capacitances(eq["x_p"], eq["p_1"], eq["p_2"], p)
    Q = eq["Q"]
    assert np.max(np.abs(H[:, 0] * C_1) / Q) < 1e-12
    assert np.max(np.abs(H[:, 1] * C_2) / Q) < 1e-12
    assert np.max(np.abs(H[:, 2] * p["C_11"]) / Q) < 1e-12
    assert np.max(np.abs(H[:, 3] * p["C_12"]) / Q) < 1e-12
    assert np.max(np.abs(H[:, 4] * p["I_11"])) < 1e-12 * p["p_s"]  # pressure drops, Pa
    assert np.max(np.abs(H[:, 5] * p["I_12"])) < 1e-12 * p["p_s"]
    # and a simulation at the hold currents stays there
    t = np.linspace(0.0, 0.02, 11)
    res = sr.simulate(eq["i_hold"], t, plant, rtol=1e-9)
    for name, value in zip(("x", "y", "z", "roll", "pitch", "yaw"), pose):
        assert np.max(np.abs(res[name] - value)) < 1e-11, name
    assert np.max(np.abs(res["p_1"] - eq["p_1"])) < 1e-3  # Pa


def test_beta_eff_limits():
    beta = P["beta"]
    p = np.array([-1e5, 0.0, 1.0, 1e3, 1e5, 1e7])
    np.testing.assert_array_equal(sr.beta_eff(p, beta, 0.0), beta)  # alpha = 0: exactly beta
    a = 1e-4 * hyd.P_ATM
    for pk in (1e-2, 1e-4, 1e-6):  # below the (guard) floor
        ratio = sr.beta_eff(pk, beta, 1e-4, p_floor=0.0) / pk
        assert abs(ratio - 1.0) < 2.0 * pk / a
    # the floor holds the law at p_floor; high pressure recovers beta; monotone in p
    assert sr.beta_eff(-5.0, beta, 1e-4) == sr.beta_eff(1.0, beta, 1e-4)
    assert sr.beta_eff(1e8, beta, 1e-4) == pytest.approx(beta, rel=2e-3)
    grid = np.logspace(0, 8, 400)
    assert np.all(np.diff(sr.beta_eff(grid, beta, 1e-4)) > 0)
    # closed form at one point
    pk = 2e5
    want = beta * (1 + a / pk) / (1 + a * beta / pk**2)
    assert sr.beta_eff(pk, beta, 1e-4) == pytest.approx(want, rel=1e-15)


def test_friction_and_end_stops():
    v = np.linspace(-0.2, 0.2, 41)
    F = sr.friction(v, P)
    np.testing.assert_allclose(F, -sr.friction(-v, P), atol=1e-12)
    assert sr.friction(0.0, P) == 0.0
    assert sr.friction(0.1, P) == pytest.approx(50 + 30 * math.exp(-100) + 300 * 0.1, rel=1e-12)
    s = P["stroke"]
    assert sr.end_stop_force(0.1, 1.0, P) == 0.0
    assert sr.end_stop_force(-1e-3, 0.0, P) == pytest.approx(1e5)
    assert sr.end_stop_force(s + 1e-3, 0.0, P) == pytest.approx(-1e5)
    assert sr.end_stop_force(-1e-3, 2.0, P) == 0.0  # leaving fast: no pull
    assert sr.end_stop_force(-1e-3, 2e-3, P) == pytest.approx(1e5 - 200)
    assert sr.end_stop_force(s + 1e-3, 0.5e-3, P) == pytest.approx(-(1e5 + 50))


# ------------------------------------------------------------------------------------------
# Simulation
# ------------------------------------------------------------------------------------------


def _energy(res, p):
    """Kinetic plus potential energy of the platform at each grid point."""
    E = np.empty(len(res["time"]))
    I_b = np.diag([p["I_xx"], p["I_yy"], p["I_zz"]])
    for j, y in enumerate(res["state"]):
        R = sr.quat_to_R(y[3:7])
        w = y[10:13]
        E[j] = (
            0.5 * p["m_pl"] * y[7:10] @ y[7:10]
            + 0.5 * w @ (R @ I_b @ R.T) @ w
            + p["m_pl"] * p["g"] * y[2]
        )
    return E


def test_power_balance_and_quaternion_norm_along_a_run():
    """d/dt (kinetic + potential energy) = sum f_k x_dot_k: pointwise from the right-hand side,
    and integrated (Simpson) along a simulated run with ZOH currents."""
    dt, sub, n_steps = 1e-3, 10, 40
    t = np.round(np.arange(n_steps * sub + 1) * (dt / sub), 12)
    u = sr.leg_current_profile(
        t[::sub], EQ["i_hold"], amplitude=3e-3, frequency=5.0, t_start=0.0, ramp=0.005
    )
    u = np.repeat(u[:-1], sub, axis=0)  # held over each 1 ms
    res = sr.simulate(u, t, PLANT, rtol=1e-9)
    power = np.sum(res["F_leg"] * res["v_p"], axis=1)
    # pointwise: dE/dt from the derivatives
    for j in range(0, len(t), 20):
        y = res["state"][j]
        dy = sr.derivatives(0.0, y, u[min(j, len(u) - 1)], PLANT)
        R = sr.quat_to_R(y[3:7])
        I_w = R @ np.diag([P["I_xx"], P["I_yy"], P["I_zz"]]) @ R.T
        w = y[10:13]
        dE = P["m_pl"] * y[7:10] @ dy[7:10] + w @ I_w @ dy[10:13] + P["m_pl"] * P["g"] * y[9]
        assert dE == pytest.approx(power[j], abs=1e-10 * (np.abs(power).max() + 1.0))
    # integrated: composite Simpson over each constant-current interval
    E = _energy(res, P)
    work = [0.0]
    for k in range(n_steps):
        seg = power[k * sub : (k + 1) * sub + 1]
        h = dt / sub
        work.append(
            work[-1] + h / 3 * (seg[0] + seg[-1] + 4 * seg[1:-1:2].sum() + 2 * seg[2:-1:2].sum())
        )
    work = np.array(work)
    dE = E[::sub] - E[0]
    scale = np.sum(np.abs(power)) * dt / sub
    assert scale > 1.0  # the run does work (J)
    assert np.max(np.abs(dE - work)) < 1e-6 * scale, np.max(np.abs(dE - work)) / scale
    # the integrated quaternion keeps its norm
    assert np.max(np.abs(res["q_norm"] - 1.0)) < 1e-10


def test_tolerance_convergence_and_the_batched_integrator():
    t = np.round(np.arange(0, 0.031, 1e-3), 12)
    u = sr.leg_current_profile(t, EQ["i_hold"], t_start=0.0, ramp=0.01, frequency=3.0)
    tight = sr.simulate(u, t, PLANT, rtol=1e-10)
    loose = sr.simulate(u, t, PLANT, rtol=1e-7)
    assert np.max(np.abs(tight["x_p"] - loose["x_p"])) < 1e-10  # m
    for name in ("p_1", "p_2"):
        assert np.max(np.abs(tight[name] - loose[name])) < 0.1  # Pa (1e-6 bar)
    assert np.max(np.abs(tight["roll"] - loose["roll"])) < 1e-10
    assert np.max(np.abs(tight["x_p"][-1] - tight["x_p"][0])) > 1e-3  # it moved
    # scipy's own Radau takes the same steps (the batched stages change only the call pattern)
    plain = sr.simulate(u[:11], t[:11], PLANT, rtol=1e-7, method="scipy-Radau")
    batched = sr.simulate(u[:11], t[:11], PLANT, rtol=1e-7)
    diff = np.abs(batched["state"] - plain["state"]).max(axis=0)
    assert np.all(diff <= 1e-12 * np.abs(plain["state"]).max(axis=0) + 1e-300)
    assert batched["nlu"] == plain["nlu"]


def test_zoh_input_forms():
    t = np.round(np.arange(0, 0.006, 1e-3), 12)
    u = sr.leg_current_profile(t, EQ["i_hold"], t_start=0.0, ramp=0.002)
    a = sr.simulate(u, t, PLANT, rtol=1e-7)
    b = sr.simulate(u[:-1], t, PLANT, rtol=1e-7)
    c = sr.simulate(lambda tk: u[int(round(tk * 1e3))], t, PLANT, rtol=1e-7)
    np.testing.assert_array_equal(a["state"], b["state"])
    np.testing.assert_array_equal(a["state"], c["state"])
    with pytest.raises(ValueError):
        sr.simulate(u[:-2], t, PLANT)
    cols = sr.fmu_columns(a)
    assert {
        "x",
        "yaw",
        "omega_z",
        "x_p[1]",
        "v_p[6]",
        "p_1[3]",
        "p_2[4]",
        "F_leg[5]",
        "i_v[2]",
        "cavitating",
    } <= set(cols)
    assert a["state"].shape == (t.size, N_STATES)


def test_comparison_profile_moves_every_leg_both_ways_and_stays_physical():
    t = np.round(np.arange(0, 0.401, 1e-3), 12)
    u = sr.leg_current_profile(t, EQ["i_hold"])
    assert np.all(np.abs(u - EQ["i_hold"]) <= 2e-3 + 1e-15)
    res = sr.simulate(u[:-1], t, PLANT, rtol=1e-8)
    violations, summary = sr.check_run(res, P)
    print(
        f"\n0.4 s profile, rtol 1e-8: {res['wall_time']:.1f} s wall, nfev {res['nfev']}, "
        f"summary {summary}"
    )
    assert violations == []
    assert not res["cavitating"].any()
    assert summary["x_p_range"][1] - summary["x_p_range"][0] > 0.03
    # outputs agree with the state (pose from the normalised quaternion, legs from IK)
    j = len(t) // 2
    pose = [res[n][j] for n in ("x", "y", "z", "roll", "pitch", "yaw")]
    np.testing.assert_allclose(sr.inverse_kinematics(pose, P)["x"], res["x_p"][j], atol=1e-14)
    found, _ = sr.forward_kinematics(res["x_p"][j], P)
    np.testing.assert_allclose(found, pose, atol=1e-12)
    # and a check that can fail does fail
    tight, _ = sr.check_run(res, P, margin=0.14)
    assert any("stroke" in w for w in tight)
