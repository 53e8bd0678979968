//! The joint-space controller's physics (`controller.md`): the reference generator, the
//! inverse kinematics of the mechanism and the model-based control law of the paper's
//! section III and IV.D, free of FMI types.

pub mod kinematics;
pub mod law;
pub mod reference;

pub use kinematics::{joint_from_beam_angle, to_joint, Space};
pub use law::{
    advance_integral, valve_current, FlowVelocity, Gains, Inversion, JointSpaceLaw, LawOutput,
};
pub use reference::{evaluate as evaluate_reference, Profile, ReferenceParams, Trajectory};
