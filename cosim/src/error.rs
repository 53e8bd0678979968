//! The error type of every fallible operation of this crate.

use std::fmt;
use std::io;
use std::path::PathBuf;

use fmi_import::{ImportError, Status};

/// Why opening, configuring or running a co-simulation failed. Every variant names what it
/// is about: the FMU (as `slave (archive)`), the variable, the scenario line, the time.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// The importer failed (malformed or unsafe archive, missing binary, instantiation...).
    Import {
        fmu: String,
        context: String,
        source: Box<ImportError>,
    },
    /// A file-system operation failed.
    Io { context: String, source: io::Error },
    /// No slave of this name in the co-simulation.
    UnknownSlave { name: String, known: Vec<String> },
    /// The FMU has no variable of this name.
    UnknownVariable {
        fmu: String,
        variable: String,
        context: String,
    },
    /// A variable cannot be used the way it is asked to be (wrong type, wrong causality,
    /// unknown enumeration item...).
    Variable {
        fmu: String,
        variable: String,
        message: String,
    },
    /// An FMI call returned a status other than OK/Warning.
    Fmu {
        fmu: String,
        /// The call, with its arguments, e.g. `fmi2DoStep(t = 0.25, h = 0.001)`.
        call: String,
        status: Status,
        /// The master's time when the call was made (`None`: before the run).
        time: Option<f64>,
        /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`, when the FMU answered it.
        last_successful_time: Option<f64>,
        /// What the FMU logged during the call (or, if it logged nothing then, its last
        /// messages).
        messages: Vec<String>,
    },
    /// The experiment (start, step, stop) is not usable.
    Experiment { message: String },
    /// A scenario file is malformed; `line` and `column` are 1-based (0: not known, e.g.
    /// the file as a whole).
    Scenario {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A scenario's FMU, parameter, connection or recorded variable could not be applied (the
    /// wrapped error), at this line and column.
    ScenarioLine {
        path: PathBuf,
        line: usize,
        column: usize,
        source: Box<Error>,
    },
    /// The FMUs cannot be coupled as asked (an algebraic loop, a bad instance name...).
    Coupling { message: String },
    /// A CSV file is malformed; `line` is 1-based.
    Csv {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// `path: `, `path:line: ` or `path:line:column: `.
fn line_prefix(
    f: &mut fmt::Formatter<'_>,
    path: &std::path::Path,
    line: usize,
    column: usize,
) -> fmt::Result {
    match (line, column) {
        (0, _) => write!(f, "{}: ", path.display()),
        (_, 0) => write!(f, "{}:{line}: ", path.display()),
        _ => write!(f, "{}:{line}:{column}: ", path.display()),
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Import {
                fmu,
                context,
                source,
            } => write!(f, "FMU {fmu}: {context}: {source}"),
            Error::Io { context, source } => write!(f, "{context}: {source}"),
            Error::UnknownSlave { name, known } => write!(
                f,
                "no FMU named {name:?} in the co-simulation (known: {})",
                known.join(", ")
            ),
            Error::UnknownVariable {
                fmu,
                variable,
                context,
            } => {
                write!(f, "FMU {fmu} has no variable named {variable:?}")?;
                if !context.is_empty() {
                    write!(f, " ({context})")?;
                }
                Ok(())
            }
            Error::Variable {
                fmu,
                variable,
                message,
            } => {
                write!(f, "FMU {fmu}, variable {variable:?}: {message}")
            }
            Error::Fmu {
                fmu,
                call,
                status,
                time,
                last_successful_time,
                messages,
            } => {
                write!(f, "FMU {fmu}: {call} returned {status:?}")?;
                if let Some(t) = time {
                    write!(f, " at t = {t} s")?;
                }
                match (last_successful_time, time) {
                    (Some(t), _) => write!(f, "; last successful time {t} s")?,
                    (None, Some(_)) => {
                        write!(f, "; the FMU did not report its last successful time")?
                    }
                    (None, None) => {}
                }
                if messages.is_empty() {
                    write!(f, "; the FMU logged no message")
                } else {
                    write!(f, "; FMU message: {}", messages.join(" | "))
                }
            }
            Error::Experiment { message } => write!(f, "invalid experiment: {message}"),
            Error::Scenario {
                path,
                line,
                column,
                message,
            } => {
                line_prefix(f, path, *line, *column)?;
                write!(f, "{message}")
            }
            Error::ScenarioLine {
                path,
                line,
                column,
                source,
            } => {
                line_prefix(f, path, *line, *column)?;
                write!(f, "{source}")
            }
            Error::Coupling { message } => write!(f, "{message}"),
            Error::Csv {
                path,
                line,
                message,
            } => {
                line_prefix(f, path, *line, 0)?;
                write!(f, "{message}")
            }
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Import { source, .. } => Some(source.as_ref()),
            Error::Io { source, .. } => Some(source),
            Error::ScenarioLine { source, .. } => Some(source.as_ref()),
            _ => None,
        }
    }
}

/// An [`Error::Io`] with a lazily built context.
pub(crate) fn io_error(context: impl FnOnce() -> String) -> impl FnOnce(io::Error) -> Error {
    move |source| Error::Io {
        context: context(),
        source,
    }
}
