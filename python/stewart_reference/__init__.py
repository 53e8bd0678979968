"""Independent numpy/scipy reference model of the electrohydraulic 6-dof Stewart-Gough platform.

Written from the contract (the platform's and the 1-dof servo's specification pages) without
looking at the Rust implementation, so that the platform FMU can be tested against it. Each of
the six legs is the servo's hydraulic actuator (valve bridge with leakage, R-I-C hoses,
chambers with entrained air, leakage, friction, end stops): the package
:mod:`hydraulic_actuator`, which the 1-dof reference model ``servo_reference`` uses too; the
platform is one rigid body.

Modules: :mod:`.params` (parameters), :mod:`.kinematics` (geometry, inverse/forward
kinematics, Jacobian, Euler angles, quaternions), :mod:`.hydraulics` (the actuator's functions
under the names the platform model uses), :mod:`.model` (state layout, right-hand side,
statics, ``simulate``), :mod:`.profiles` (current profile and run checks). The zero-order-hold
loop and the batched Radau integrator are :mod:`hydraulic_actuator`'s.
"""

from .hydraulics import (  # noqa: F401
    beta_eff,
    bridge_node,
    conductances,
    end_stop_force,
    friction,
    leg_equilibrium,
    orifice,
    port_pressures,
)
from .kinematics import (  # noqa: F401
    R_to_euler,
    base_joints,
    euler_acc_to_omega_dot,
    euler_rates_to_omega,
    euler_to_quat,
    euler_to_R,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    jdot_t,
    omega_to_euler_rates,
    platform_joints,
    quat_to_R,
    twist_from_pose_rates,
    z_home,
)
from .model import (  # noqa: F401
    LEG_STATE_NAMES,
    N_STATES,
    STATE_NAMES,
    STATE_NOMINAL,
    Plant,
    derivatives,
    derivatives_reference,
    equilibrium,
    fmu_columns,
    hydraulic_index,
    outputs,
    simulate,
    static_leg_forces,
)
from .params import DEFAULT_PARAMS, K1, params_with  # noqa: F401
from .profiles import check_run, leg_current_profile  # noqa: F401
