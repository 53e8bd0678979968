"""The electrohydraulic servo's hydraulic actuator, shared by both scipy reference models.

Written from plant.md (the servo's contract) without looking at the Rust code. The 1-dof
servo (``servo_reference``: one actuator driving the beam mechanism) and the Stewart platform
(``stewart_reference``: six actuators as legs) both build on it, as the product's two plants
share one actuator unit.

Modules: :mod:`.actuator` (parameters and physics: valve bridge, port pressures, chambers with
entrained air, hoses, friction, end stops, the six hydraulic rates, static equilibrium for a
force), :mod:`.simulation` (checked parameter dicts, zero-order-hold inputs, the integration
restarted at every communication point) and :mod:`.integrator` (scipy's Radau with batched
stage evaluations, which both vectorised right-hand sides use).
"""

from .actuator import (  # noqa: F401
    ACTUATOR_DEFAULTS,
    K1,
    P_ATM,
    P_FLOOR,
    beta_eff,
    bridge_node,
    bridge_node_flows,
    chamber_capacitances,
    clamp_current,
    conductances,
    end_stop_force,
    friction,
    orifice,
    orifice_slope,
    port_conductances,
    port_pressures,
    rates,
    sqrt_law_node,
    static_equilibrium,
)
from .integrator import BatchedRadau  # noqa: F401
from .simulation import merged_params, zoh_inputs, zoh_integrate  # noqa: F401
