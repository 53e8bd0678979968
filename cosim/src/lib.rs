//! `cosim`: a fixed-step co-simulation master for any number of FMI 2.0 co-simulation
//! FMUs, built on `fmi-import`; its scenarios run `HydraulicServo.fmu` with
//! `JointSpaceController.fmu` and `StewartPlatform.fmu` with `StewartController.fmu`.
//!
//! * [`Slave`]: an FMU unpacked into a temporary folder it owns (removed on drop), loaded
//!   and instantiated, with variables looked up by name and parameters set from a [`Value`]
//!   (enumerations by item name).
//! * [`CoSimulation`]: slaves plus [`Connection`]s (exchanged at every communication point
//!   in stages along direct feedthrough; [`default_coupling`] is the servo loop) and a
//!   record list; its [`run`](CoSimulation::run) is the fixed-step master loop documented
//!   in [`master`].
//! * [`System`]: what to run, independent of the file it came from (components with their
//!   FMU and parameters, connections, record list, experiment, each with its file
//!   location); [`Scenario`] is a [`System`] read from a TOML scenario file ([`scenario`],
//!   `scenarios/README.md`); [`ssp`] reads SSP 1.0 archives (`.ssp`) into the same
//!   [`System`] and writes a [`System`] as one ([`ssp::export`]).
//! * [`Table`]: recorded columns and their CSV form; [`check`]: regression comparison
//!   against a reference CSV; [`analysis`]: peak, settling time, dominant frequency.
//!
//! Column names: `time`, then for every recorded variable its plain name (`x_p`) when no
//! other recorded variable has the same name, else the qualified name (`plant.x_p`)
//! ([`NameStyle::PlainWhenUnambiguous`], the default); [`NameStyle::Qualified`] always
//! qualifies. Values are SI.
//!
//! ```no_run
//! # fn main() -> Result<(), cosim::Error> {
//! use cosim::{CoSimulation, Experiment, RunOptions, Slave, Value, VarRef};
//! let plant = Slave::open("plant", "dist/HydraulicServo.fmu".as_ref())?;
//! let controller = Slave::open("controller", "dist/JointSpaceController.fmu".as_ref())?;
//! controller.set("reference", &Value::Enum("quintic".into()))?;
//! let record = [VarRef::new("plant", "x_p"), VarRef::new("controller", "e")];
//! let sim = CoSimulation::new(vec![plant, controller], &cosim::default_coupling(), &record)?;
//! let result = sim.run(&Experiment { start: 0.0, step: 1e-3, stop: 1.0 }, &RunOptions::default())?;
//! let e = result.recording.require("e")?;
//! println!("peak |e| = {} m", cosim::analysis::peak_abs(e));
//! # Ok(()) }
//! ```

pub mod analysis;
pub mod batch;
pub mod check;
pub mod error;
pub mod linearize;
pub mod master;
pub mod scenario;
pub mod slave;
pub mod ssp;
pub mod system;
pub mod table;
mod value;

pub use error::{Error, Result};
pub use master::{
    default_coupling, CoSimulation, Connection, Experiment, LogEntry, NameStyle, Progress,
    Recording, RunOptions, RunResult, RunStats, SlaveTiming, Timing, VarRef, CONTROLLER, PLANT,
};
pub use system::{
    Component, Connector, ConnectorKind, Located, Location, Parameter, System, Unpacked,
};

/// A [`System`] read from a scenario file ([`System::load`]; the format:
/// `scenarios/README.md`).
pub type Scenario = System;
pub use slave::{Interface, LoadedFmu, Slave, TempDir, VarType, Variable};
pub use table::Table;
pub use value::Value;
