//! Physics of the electrohydraulic servo systems (`plant.md`, `controller.md`, `stewart.md`),
//! in plain Rust with no FMI types: shared by the plant FMUs (which integrate it) and the
//! controller FMUs (which invert it with their own copy of the parameters).
//!
//! - [`actuator`]: the hydraulic actuator (servovalve bridge, hoses, chambers with entrained
//!   air, friction, end stops), one unit for every plant;
//! - [`mechanism`]: what the actuators drive, with its joint-space model: the 1-dof beam and
//!   the 6-dof Stewart–Gough platform;
//! - [`plant`]: the 1-dof servo, one actuator on the beam;
//! - [`platform`]: the Stewart platform, six actuators on the rigid platform;
//! - [`control`]: the joint-space law (generic over the number of actuators), the reference
//!   generator and the beam's task-space maps.

pub mod actuator;
pub mod control;
pub mod mechanism;
pub mod param_table;
pub mod params;
pub mod plant;
pub mod platform;

/// ∛ε: the relative increment of the central differences that the partial derivatives take
/// where a term is not worth differentiating by hand (truncation and rounding error balanced
/// near ε^⅔).
pub const CBRT_EPS: f64 = 6.055_454_452_393_343e-6;

pub use actuator::params::ActuatorParams;
pub use mechanism::beam::BeamParams;
pub use mechanism::stewart::PlatformParams;
pub use param_table::ParamSet;
pub use params::{PlantParams, StewartParams};
