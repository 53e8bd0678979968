//! The 1-dof servo's parameters (`plant.md` "Parameters"): the actuator's and the beam
//! mechanism's, under the spec's names; and the Stewart platform's. The error that refuses a
//! value is [`ParamError`] of the parameter tables ([`crate::param_table`]).
//!
//! The controller carries its own copy of this struct (its model of the plant).

use crate::actuator::params::{ActuatorParams, ACTUATOR_FIELDS};
use crate::mechanism::beam::{BeamParams, BEAM_FIELDS};
use crate::mechanism::stewart::{PlatformParams, PLATFORM_FIELDS};
pub use crate::param_table::ParamError;

/// Every physical parameter of `plant.md`: the cylinder's hydraulic actuator and the beam.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantParams {
    /// Valve, hoses, chambers, friction, end stops.
    pub actuator: ActuatorParams,
    /// The 1-dof beam mechanism of Fig. 3 and gravity.
    pub beam: BeamParams,
}

crate::two_part_params!(PlantParams {
    actuator: ACTUATOR_FIELDS,
    beam: BEAM_FIELDS
});

/// Every physical parameter of the Stewart platform (`stewart.md` "Plant"): the legs'
/// actuator (one set for all six) and the platform.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StewartParams {
    /// Each leg's valve, hoses, chambers, friction, end stops.
    pub actuator: ActuatorParams,
    /// Geometry, mass, inertia and gravity.
    pub platform: PlatformParams,
}

crate::two_part_params!(StewartParams {
    actuator: ACTUATOR_FIELDS,
    platform: PLATFORM_FIELDS
});

impl StewartParams {
    /// The actuator's rules, then the platform's (which needs the stroke).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.actuator.validate()?;
        self.platform.validate(self.actuator.stroke)
    }
}

impl PlantParams {
    /// Valve gain `K_1 = Q_N/(i_N·√dp_N)` (eq. 5), m³/(s·A·√Pa).
    pub fn k_1(&self) -> f64 {
        self.actuator.k_1()
    }

    /// The actuator's rules, then the beam's (which needs the stroke to assemble).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.actuator.validate()?;
        self.beam.validate(self.actuator.stroke)
    }

    /// Checks an initial piston position: finite and within `[0, stroke]` (`plant.md`
    /// "Initialisation").
    pub fn validate_x0(&self, x_0: f64) -> Result<(), ParamError> {
        self.actuator.validate_position("x_0", x_0)
    }
}
