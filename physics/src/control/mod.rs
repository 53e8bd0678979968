//! The joint-space controllers' physics (`controller.md`, `stewart.md`): the reference
//! generator, the beam's task-space maps and the model-based control law of the paper's
//! section III and IV.D (generic over the number of actuators), free of FMI types.

pub mod kinematics;
pub mod law;
pub mod reference;

pub use crate::mechanism::JointTrajectory;
pub use kinematics::{joint_from_beam_angle, to_joint, Space};
pub use law::{
    advance_integral, valve_current, FlowVelocity, Gains, Inversion, JointSpaceLaw, LawOutput,
    LawPartials, LawSettings, WRT_A_REF, WRT_Q, WRT_QD, WRT_V_REF, WRT_X_REF, WRT_Z,
};
pub use reference::{
    corners, evaluate as evaluate_reference, next_corner, Profile, ReferenceParams, Trajectory,
};
