//! The FMI export layer shared by the FMUs: FMI 2.0 and FMI 3.0 ([`fmi3`]) in one binary,
//! co-simulation, and Model Exchange for the models that declare it (`ModelInfo::model_exchange`).
//!
//! One model, two front ends: the model's side ([`decl`] the variable table, [`Model`], the
//! [`store`], [`instance::Instance`] with the state machine and FMU states, [`machine`]) is
//! written once; [`fmi2`] and [`fmi3`] each add a version's C entry points, model
//! description and archive documentation over it, so a new version adds a front end and
//! touches no model. Three layers per front end, as in the reference implementations:
//! [`export_fmu!`] (and [`export_fmi3!`]) emit one-line `extern "C"` stubs; [`entry`] (and
//! [`fmi3::entry`]) turn raw pointers into checked slices, catch panics and refuse dead
//! instance pointers; the instance calls the model. A model author writes only a variable
//! table and a [`Model`].

pub mod bytes;
pub mod decl;
pub mod doc;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod logger;
pub mod machine;
pub mod model;
pub mod partials;
mod registry;
pub mod store;
pub mod units;

// The FMI 2.0 front end's modules, by the paths the FMU crates and the FMI 3.0 front end use.
pub use fmi2::{describe, entry, ffi};

pub use decl::{BaseType, DefaultExperiment, EnumerationType, Kind, ModelInfo, Variable};
pub use model::{Context, DiscreteUpdate, Model, OutputFailure, StepFailure};
pub use model_description::{Causality, Initial, Variability};
pub use store::Store;
