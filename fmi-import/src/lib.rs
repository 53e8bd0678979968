//! A small, safe importer for FMI 2.0 co-simulation and Model Exchange FMUs (FMI 2.0.x,
//! chapters 2 to 4), and for FMI 3.0 FMUs through the same API (their arrays flattened into
//! elements, their functions bridged: `fmi3`).
//!
//! * [`unpack`]: extract an `.fmu` archive without letting it write outside the destination
//!   or exhaust the disk.
//! * [`Fmu`]: parse `modelDescription.xml`, load `binaries/linux64/<modelIdentifier>.so` and
//!   resolve every FMI 2.0 co-simulation function ([`ffi::Functions`], also reachable raw for
//!   deliberate misuse in tests). Liberal: a model description is refused only for breaches
//!   of the FMI 2.0 rules that make running it unsafe ([`Severity::Refuse`]); the others
//!   are kept as [`Fmu::warnings`].
//! * [`Instance`]: a safe wrapper over one `fmi2Component` that frees it on drop, checks
//!   slice lengths and returns every FMI status as a [`Status`].
//! * Logging: the variadic `fmi2CallbackLogger` is a small C shim (`c/logger.c`) that formats
//!   each message and hands it to the instance's own log store ([`Instance::log`]).
//!
//! ```no_run
//! # fn main() -> Result<(), fmi_import::ImportError> {
//! use fmi_import::{Fmu, Status};
//! let fmu = Fmu::open("HydraulicServo.fmu".as_ref(), "/tmp/servo".as_ref())?;
//! let (vr, _) = fmu.value_reference("y")?;
//! let slave = fmu.instantiate("plant", false, true)?;
//! assert_eq!(slave.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
//! slave.enter_initialization_mode();
//! slave.exit_initialization_mode();
//! slave.do_step(0.0, 1e-3, true);
//! let mut y = [0.0];
//! slave.get_real(&[vr], &mut y)?;
//! # Ok(()) }
//! ```

pub mod error;
mod exchange;
#[macro_use]
pub mod ffi;
pub mod fmi3;
mod fmu;
mod instance;
mod logging;
mod status;
mod unpack;

pub use error::ImportError;
pub use exchange::{EventInfo, StepEnd};
pub use fmu::{description_view, file_uri, Fmu, PLATFORM, PLATFORM3};
pub use instance::{FmuState, Instance, MAX_SERIALIZED_STATE};
pub use logging::{Callbacks, LogRecord, ECHO_ENV_VAR};
pub use model_description::validate::{Problem, Severity};
pub use model_description::{ModelDescription, ScalarVariable};
pub use status::{Status, StatusKind};
pub use unpack::{unpack, unpack_with_limits, Limits};
