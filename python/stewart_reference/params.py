"""Parameters of the Stewart-Gough platform reference model (SI units, angles in rad).

The names are those of the contract: the platform's geometry and inertia, the leg parameters
of the 1-dof servo's hydraulic actuator (``hydraulic_actuator.ACTUATOR_DEFAULTS``, one set
shared by all six legs; the 1-dof beam mechanism's parameters are not part of it), gravity and
the initial pose as a displacement from home.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from hydraulic_actuator.actuator import ACTUATOR_DEFAULTS, K1  # noqa: F401  (K1 re-exported)
from hydraulic_actuator.simulation import merged_params

#: Geometry and inertia of the platform.
GEOMETRY_DEFAULTS: dict[str, float] = {
    "r_a": 0.80,  # m, base joint circle radius
    "r_b": 0.50,  # m, platform joint circle radius
    "beta_a": math.radians(12.0),  # rad, half-separation of a base joint pair
    "beta_b": math.radians(12.0),  # rad, half-separation of a platform joint pair
    "h_c": 0.10,  # m, centre of mass above the platform joint plane
    "l_0": 1.00,  # m, joint-to-joint leg length at x_k = 0
    "m_pl": 250.0,  # kg, platform with payload and rods
    "I_xx": 25.0,  # kg m^2, principal inertia about the centre of mass
    "I_yy": 25.0,
    "I_zz": 40.0,
}

#: Initial pose: displacement from home (m, rad).
POSE_DEFAULTS: dict[str, float] = {
    "x_0": 0.0,
    "y_0": 0.0,
    "z_0": 0.0,
    "roll_0": 0.0,
    "pitch_0": 0.0,
    "yaw_0": 0.0,
}

#: All parameters: the platform's, the legs' (each leg is the servo's actuator, one parameter
#: set for all six), gravity (m/s^2) and the initial pose.
DEFAULT_PARAMS: dict[str, float] = {
    **GEOMETRY_DEFAULTS,
    **ACTUATOR_DEFAULTS,
    "g": 9.81,
    **POSE_DEFAULTS,
}


def params_with(params: Mapping[str, float] | None = None, **overrides: float) -> dict[str, float]:
    """The defaults updated by ``params`` and then ``overrides``; unknown names raise KeyError."""
    return merged_params(DEFAULT_PARAMS, params, overrides, "Stewart platform")
