"""The hydraulics of every leg: the servo's actuator, :mod:`hydraulic_actuator.actuator`.

One leg is the servo of plant.md without its 1-dof mechanism: four-orifice servovalve bridge
with leakage, supply and return R-I-C hoses, two chambers with entrained air, cylinder leakage,
friction (without the beam-pin term: ``viscous`` = 0) and end stops. The actuator's functions
broadcast over numpy arrays, so that the six legs (and, in the integrator's finite-difference
Jacobian, many states at once) are computed in one go; the model calls them directly. This
module keeps the names the platform package has published: a leg's static equilibrium
carrying a force is :func:`leg_equilibrium`.
"""

from hydraulic_actuator.actuator import (  # noqa: F401
    P_ATM,
    beta_eff,
    bridge_node,
    chamber_capacitances,
    conductances,
    end_stop_force,
    friction,
    orifice,
    port_pressures,
)
from hydraulic_actuator.actuator import static_equilibrium as leg_equilibrium  # noqa: F401
