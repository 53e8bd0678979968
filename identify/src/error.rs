//! Every way identification can refuse its data, as one error type whose message names the
//! cause (the column, the row, the parameter, the number that is out of range).

use std::fmt;

/// Why an identification was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The file could not be read or written.
    Io { path: String, reason: String },
    /// The CSV file is malformed (ragged row, empty or duplicate column name, invalid UTF-8,
    /// a quoting error); `line` is 1-based, `column` the header's name where one cell is at fault.
    Csv {
        file: String,
        line: usize,
        column: Option<String>,
        reason: String,
    },
    /// A required column is absent; `available` lists the header's columns.
    MissingColumn {
        file: String,
        name: String,
        accepted: Vec<String>,
        available: Vec<String>,
    },
    /// A column's unit is not one this quantity accepts.
    UnknownUnit {
        file: String,
        column: String,
        unit: String,
        accepted: Vec<&'static str>,
    },
    /// A numeric column has no unit in its header.
    NoUnit {
        file: String,
        column: String,
        example: String,
    },
    /// A cell is not a number.
    NotANumber {
        file: String,
        column: String,
        line: usize,
        text: String,
    },
    /// A cell is NaN or infinite.
    NotFinite {
        file: String,
        column: String,
        line: usize,
    },
    /// A cell holds none of the words its column accepts (e.g. the valve's `path`).
    BadCell {
        file: String,
        column: String,
        line: usize,
        reason: String,
    },
    /// Fewer samples than the method needs.
    TooFewSamples {
        what: String,
        got: usize,
        needed: usize,
    },
    /// A column that must vary is constant, so the named parameter is not determined.
    ConstantColumn { column: String, parameter: String },
    /// The regression matrix is (nearly) rank deficient.
    IllConditioned {
        problem: String,
        condition: f64,
        limit: f64,
        weakest: String,
    },
    /// The time column is not uniformly sampled (needed by the differentiator).
    NonUniformTime { row: usize, dt: f64, dt_mean: f64 },
    /// A command-line or data value is not acceptable.
    Invalid(String),
    /// The nonlinear fit did not converge.
    NoConvergence { problem: String, iterations: usize },
    /// A figure could not be drawn (plotters or the font refused).
    Plot { path: String, reason: String },
}

impl Error {
    /// The measurement file an error points into, for errors that name it themselves (the
    /// command prefixes the file to every other error).
    pub fn file(&self) -> Option<&str> {
        match self {
            Error::Csv { file, .. }
            | Error::MissingColumn { file, .. }
            | Error::UnknownUnit { file, .. }
            | Error::NoUnit { file, .. }
            | Error::NotANumber { file, .. }
            | Error::NotFinite { file, .. }
            | Error::BadCell { file, .. } => Some(file),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, reason } => write!(f, "{path}: {reason}"),
            // `FILE:LINE: ...`, the form compilers and grep use, so editors jump to the row.
            Error::Csv { file, line, column: Some(column), reason } => {
                write!(f, "{file}:{line}: column `{column}`: {reason}")
            }
            Error::Csv { file, line, column: None, reason } => write!(f, "{file}:{line}: {reason}"),
            Error::MissingColumn { file, name, accepted, available } => write!(
                f,
                "{file}: missing column `{name}` (accepted names: {}; the file has: {})",
                accepted.join(", "),
                available.join(", ")
            ),
            Error::UnknownUnit { file, column, unit, accepted } => write!(
                f,
                "{file}: column `{column}`: unknown unit `[{unit}]` (accepted: {})",
                accepted.join(", ")
            ),
            Error::NoUnit { file, column, example } => write!(
                f,
                "{file}: column `{column}` states no unit: write the header as `{column} [{example}]`"
            ),
            Error::NotANumber { file, column, line, text } => {
                write!(f, "{file}:{line}: column `{column}`: `{text}` is not a number")
            }
            Error::NotFinite { file, column, line } => {
                write!(f, "{file}:{line}: column `{column}`: NaN or infinite value")
            }
            Error::BadCell { file, column, line, reason } => {
                write!(f, "{file}:{line}: column `{column}`: {reason}")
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
            Error::Plot { path, reason } => write!(f, "{path}: cannot draw the figure: {reason}"),
        }
    }
}

impl std::error::Error for Error {}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
