"""Parameters of the Stewart-Gough platform reference model (SI units, angles in rad).

The names are those of the contract: the platform's geometry and inertia, the leg parameters
of the 1-dof servo's hydraulics (one set shared by all six legs; the 1-dof beam mechanism's
parameters are not part of it) and the initial pose as a displacement from home.
"""

from __future__ import annotations

import math
from typing import Mapping

#: Geometry and inertia of the platform.
GEOMETRY_DEFAULTS: dict[str, float] = {
    "r_a": 0.80,                     # m, base joint circle radius
    "r_b": 0.50,                     # m, platform joint circle radius
    "beta_a": math.radians(12.0),    # rad, half-separation of a base joint pair
    "beta_b": math.radians(12.0),    # rad, half-separation of a platform joint pair
    "h_c": 0.10,                     # m, centre of mass above the platform joint plane
    "l_0": 1.00,                     # m, joint-to-joint leg length at x_k = 0
    "m_pl": 250.0,                   # kg, platform with payload and rods
    "I_xx": 25.0,                    # kg m^2, principal inertia about the centre of mass
    "I_yy": 25.0,
    "I_zz": 40.0,
}

#: Hydraulic, valve, friction and end-stop parameters of every leg.
LEG_DEFAULTS: dict[str, float] = {
    "p_s": 110e5,          # Pa, supply pressure (absolute)
    "p_T": 1e5,            # Pa, tank pressure
    "A_1": 6.41e-4,        # m^2, cap-side piston area
    "A_2": 2.56e-4,        # m^2, rod-side annulus area
    "stroke": 0.30,        # m
    "V_01": 2e-5,          # m^3, dead volume of chamber 1
    "V_02": 2e-5,          # m^3, dead volume of chamber 2
    "beta": 1.4e9,         # Pa, bulk modulus of air-free oil
    "air_fraction": 1e-4,  # 1, entrained air volume fraction at p_atm
    "p_cavitation": 0.3e5, # Pa, threshold of the cavitation flag
    "C_pin": 1e-13,        # m^3/(s Pa), cylinder (piston) leakage
    "R_11": 6.57e8,        # N s/m^5, supply hose resistance
    "R_12": 6.57e8,        # N s/m^5, return hose resistance
    "I_11": 3.75e7,        # kg/m^4, supply hose inertance
    "I_12": 3.75e7,        # kg/m^4, return hose inertance
    "C_11": 1.072e-12,     # m^5/N, supply hose capacitance
    "C_12": 1.072e-12,     # m^5/N, return hose capacitance
    "Q_N": 38e-3 / 60.0,   # m^3/s, rated flow (38 l/min)
    "dp_N": 35e5,          # Pa, rated pressure drop per land
    "i_N": 0.015,          # A, rated current (the current is clamped to +-i_N)
    "K_0": 1.0e-9,         # m^3/(s sqrt(Pa)), leakage conductance of a closed orifice
    "dp_reg": 1e4,         # Pa, regularisation of the orifice law
    "F_c": 50.0,           # N, Coulomb friction
    "F_s": 80.0,           # N, static friction
    "v_s": 0.01,           # m/s, Stribeck velocity
    "sigma": 300.0,        # N s/m, viscous friction
    "v_th": 1e-3,          # m/s, tanh smoothing velocity
    "k_stop": 1e8,         # N/m, end-stop stiffness
    "c_stop": 1e5,         # N s/m, end-stop damping
    "g": 9.81,             # m/s^2
}

#: Initial pose: displacement from home (m, rad).
POSE_DEFAULTS: dict[str, float] = {
    "x_0": 0.0, "y_0": 0.0, "z_0": 0.0, "roll_0": 0.0, "pitch_0": 0.0, "yaw_0": 0.0,
}

DEFAULT_PARAMS: dict[str, float] = {**GEOMETRY_DEFAULTS, **LEG_DEFAULTS, **POSE_DEFAULTS}

#: Atmospheric pressure of the entrained-air law, Pa.
P_ATM = 1.01325e5
#: Pressure floor of the entrained-air law (a guard only), Pa.
P_FLOOR = 1.0


def params_with(params: Mapping[str, float] | None = None, **overrides: float) -> dict[str, float]:
    """The defaults updated by ``params`` and then ``overrides``; unknown names raise KeyError."""
    p = dict(DEFAULT_PARAMS)
    for source in (params or {}), overrides:
        for name, value in source.items():
            if name not in DEFAULT_PARAMS:
                raise KeyError(f"unknown Stewart platform parameter {name!r}")
            p[name] = float(value)
    return p


def K1(p: Mapping[str, float]) -> float:
    """Servovalve gain K_1 = Q_N / (i_N sqrt(dp_N)), m^3/(s A sqrt(Pa))."""
    return p["Q_N"] / (p["i_N"] * math.sqrt(p["dp_N"]))
