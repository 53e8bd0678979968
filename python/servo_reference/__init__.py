"""Independent numpy/scipy reference implementation of the hydraulic servo plant.

It follows /work/shared/spec/plant.md (the contract) and is written without looking at
the Rust code, so that the FMU can be checked against it. The hydraulic actuator (valve,
hoses, chambers, friction, end stops, equilibrium) is the package :mod:`hydraulic_actuator`,
which the Stewart platform's reference model shares; :mod:`.plant` adds the 1-dof beam
mechanism and re-exports the actuator's functions named here.
"""

from .plant import (  # noqa: F401
    DEFAULT_PARAMS,
    K1,
    STATE_NAMES,
    beta_eff,
    clamp_current,
    conductances,
    derivatives,
    end_stop_force,
    equilibrium,
    friction,
    initial_state,
    mechanism,
    orifice,
    outputs,
    params_with,
    port_pressures,
    simulate,
)
