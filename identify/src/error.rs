//! Every way identification can refuse its data, as one error type whose message names the
//! cause (the column, the row, the parameter, the number that is out of range).

use std::fmt;

/// Why an identification was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The file could not be read or written.
    Io { path: String, reason: String },
    /// The CSV text is malformed (ragged row, empty header, duplicate column).
    Csv { line: usize, reason: String },
    /// A required column is absent; `available` lists the header's columns.
    MissingColumn { name: String, accepted: Vec<String>, available: Vec<String> },
    /// A column's unit is not one this quantity accepts.
    UnknownUnit { column: String, unit: String, accepted: Vec<&'static str> },
    /// A numeric column has no unit in its header.
    NoUnit { column: String, example: String },
    /// A cell is not a number.
    NotANumber { column: String, line: usize, text: String },
    /// A cell is NaN or infinite.
    NotFinite { column: String, line: usize },
    /// Fewer samples than the method needs.
    TooFewSamples { what: String, got: usize, needed: usize },
    /// A column that must vary is constant, so the named parameter is not determined.
    ConstantColumn { column: String, parameter: String },
    /// The regression matrix is (nearly) rank deficient.
    IllConditioned { problem: String, condition: f64, limit: f64, weakest: String },
    /// The time column is not uniformly sampled (needed by the differentiator).
    NonUniformTime { row: usize, dt: f64, dt_mean: f64 },
    /// A command-line or data value is not acceptable.
    Invalid(String),
    /// The nonlinear fit did not converge.
    NoConvergence { problem: String, iterations: usize },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, reason } => write!(f, "{path}: {reason}"),
            Error::Csv { line, reason } => write!(f, "CSV line {line}: {reason}"),
            Error::MissingColumn { name, accepted, available } => write!(
                f,
                "missing column `{name}` (accepted names: {}; the file has: {})",
                accepted.join(", "),
                available.join(", ")
            ),
            Error::UnknownUnit { column, unit, accepted } => write!(
                f,
                "column `{column}`: unknown unit `[{unit}]` (accepted: {})",
                accepted.join(", ")
            ),
            Error::NoUnit { column, example } => write!(
                f,
                "column `{column}` states no unit: write the header as `{column} [{example}]`"
            ),
            Error::NotANumber { column, line, text } => {
                write!(f, "column `{column}`, line {line}: `{text}` is not a number")
            }
            Error::NotFinite { column, line } => {
                write!(f, "column `{column}`, line {line}: NaN or infinite value")
            }
            Error::TooFewSamples { what, got, needed } => {
                write!(f, "too few samples for {what}: {got}, need at least {needed}")
            }
            Error::ConstantColumn { column, parameter } => write!(
                f,
                "column `{column}` is constant: it does not determine {parameter}"
            ),
            Error::IllConditioned { problem, condition, limit, weakest } => write!(
                f,
                "ill-conditioned {problem} problem: condition number {condition:.3e} exceeds \
                 {limit:.1e}; the data do not determine {weakest}"
            ),
            Error::NonUniformTime { row, dt, dt_mean } => write!(
                f,
                "time column not uniformly sampled at data row {row}: step {dt:.6e} s, mean step \
                 {dt_mean:.6e} s (the differentiator needs a constant sample time)"
            ),
            Error::Invalid(msg) => write!(f, "{msg}"),
            Error::NoConvergence { problem, iterations } => {
                write!(f, "{problem} fit did not converge in {iterations} iterations")
            }
        }
    }
}

impl std::error::Error for Error {}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
