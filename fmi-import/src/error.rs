//! The error type of every fallible operation of this crate.

use std::fmt;
use std::io;
use std::path::PathBuf;

use crate::{LogRecord, Status};

/// Why unpacking, loading or calling an FMU failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum ImportError {
    /// A file-system operation failed; `context` says which and on what path.
    Io { context: String, source: io::Error },
    /// The archive is not a readable zip file, or one of its entries cannot be read.
    Zip {
        archive: PathBuf,
        source: zip::result::ZipError,
    },
    /// An archive entry would be written outside the destination or is not a plain file or
    /// directory (absolute path, `..`, symlink, ...).
    UnsafeEntry { entry: String, reason: String },
    /// An entry declares or produces more bytes than allowed per entry.
    EntryTooLarge {
        entry: String,
        size: u64,
        limit: u64,
        declared: bool,
    },
    /// The entries together declare or produce more bytes than allowed per archive.
    ArchiveTooLarge {
        entry: String,
        limit: u64,
        declared: bool,
    },
    /// The archive has more entries than allowed.
    TooManyEntries {
        archive: PathBuf,
        count: usize,
        limit: usize,
    },
    /// `modelDescription.xml` cannot be parsed.
    ModelDescription { path: PathBuf, message: String },
    /// The model description is not an FMI 2.0 one.
    UnsupportedFmiVersion { path: PathBuf, fmi_version: String },
    /// The model description has no `<CoSimulation>` element.
    NotCoSimulation { path: PathBuf },
    /// A Model Exchange call or instance on an FMU whose model description declares no
    /// `<ModelExchange>` in the binary that was loaded.
    NotModelExchange { model: String, reason: String },
    /// The `modelIdentifier` cannot be used as a file name.
    InvalidModelIdentifier { model_identifier: String },
    /// The shared library for this platform is not in the FMU.
    MissingBinary { path: PathBuf },
    /// The shared library exists but cannot be loaded.
    LoadLibrary {
        path: PathBuf,
        source: libloading::Error,
    },
    /// The shared library lacks an FMI 2.0 function.
    MissingSymbol {
        path: PathBuf,
        symbol: &'static str,
        source: libloading::Error,
    },
    /// No variable of this name in the model description.
    UnknownVariable { name: String },
    /// Two slices passed to one call differ in length.
    LengthMismatch {
        function: &'static str,
        argument: &'static str,
        argument_len: usize,
        reference: &'static str,
        reference_len: usize,
    },
    /// A string argument contains a NUL byte and cannot be passed to C.
    InteriorNul { argument: String },
    /// `fmi2Instantiate` returned NULL; `log` holds what the FMU logged meanwhile.
    InstantiateFailed {
        instance_name: String,
        guid: String,
        log: Vec<LogRecord>,
    },
    /// A call that must hand back a value (e.g. an FMU state) did not return OK or Warning.
    CallFailed {
        function: &'static str,
        status: Status,
    },
    /// The FMU reported success but left a returned pointer null.
    NullPointer {
        function: &'static str,
        what: String,
    },
    /// An FMU state was passed to an instance other than the one it came from.
    ForeignFmuState { function: &'static str },
    /// The FMU reports a serialized state size above the importer's limit.
    SerializedStateTooLarge { size: usize, limit: usize },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ImportError::*;
        match self {
            Io { context, source } => write!(f, "{context}: {source}"),
            Zip { archive, source } => {
                write!(f, "cannot read FMU archive {}: {source}", archive.display())
            }
            UnsafeEntry { entry, reason } => {
                write!(f, "refusing archive entry {entry:?}: {reason}")
            }
            EntryTooLarge { entry, size, limit, declared } => {
                let how = if *declared { "declares" } else { "decompresses to more than" };
                write!(f, "refusing archive entry {entry:?}: it {how} {size} bytes, the limit per entry is {limit}")
            }
            ArchiveTooLarge { entry, limit, declared } => {
                let how = if *declared { "declared" } else { "decompressed" };
                write!(f, "refusing archive entry {entry:?}: the {how} total size of the archive exceeds the limit of {limit} bytes")
            }
            TooManyEntries { archive, count, limit } => write!(
                f,
                "refusing FMU archive {}: it has {count} entries, the limit is {limit}",
                archive.display()
            ),
            ModelDescription { path, message } => {
                write!(f, "invalid model description {}: {message}", path.display())
            }
            UnsupportedFmiVersion { path, fmi_version } => write!(
                f,
                "{}: fmiVersion is {fmi_version:?}, this importer supports FMI 2.0 only",
                path.display()
            ),
            NotCoSimulation { path } => write!(
                f,
                "{}: no <CoSimulation> element, this importer supports co-simulation FMUs only",
                path.display()
            ),
            NotModelExchange { model, reason } => {
                write!(f, "{model}: Model Exchange is not available: {reason}")
            }
            InvalidModelIdentifier { model_identifier } => write!(
                f,
                "modelIdentifier {model_identifier:?} is not usable as a file name"
            ),
            MissingBinary { path } => {
                write!(f, "the FMU has no binary for this platform: {} does not exist", path.display())
            }
            LoadLibrary { path, source } => {
                write!(f, "cannot load shared library {}: {source}", path.display())
            }
            MissingSymbol { path, symbol, source } => write!(
                f,
                "shared library {} does not export the FMI 2.0 function {symbol}: {source}",
                path.display()
            ),
            UnknownVariable { name } => {
                write!(f, "the model description has no variable named {name:?}")
            }
            LengthMismatch { function, argument, argument_len, reference, reference_len } => write!(
                f,
                "{function}: `{argument}` has {argument_len} elements but `{reference}` has {reference_len}"
            ),
            InteriorNul { argument } => {
                write!(f, "{argument} contains a NUL byte and cannot be passed to C")
            }
            InstantiateFailed { instance_name, guid, log } => {
                write!(f, "fmi2Instantiate returned NULL for instance {instance_name:?} (GUID {guid:?})")?;
                if log.is_empty() {
                    write!(f, "; the FMU logged nothing")
                } else {
                    write!(f, "; FMU log:")?;
                    for r in log {
                        write!(f, "\n  [{:?}] {}: {}", r.status, r.category, r.message)?;
                    }
                    Ok(())
                }
            }
            CallFailed { function, status } => write!(f, "{function} returned {status:?}"),
            NullPointer { function, what } => {
                write!(f, "{function} returned OK but left {what} null")
            }
            ForeignFmuState { function } => write!(
                f,
                "{function}: the FMU state belongs to another instance"
            ),
            SerializedStateTooLarge { size, limit } => write!(
                f,
                "fmi2SerializedFMUstateSize reports {size} bytes, more than the limit of {limit}"
            ),
        }
    }
}

impl std::error::Error for ImportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ImportError::Io { source, .. } => Some(source),
            ImportError::Zip { source, .. } => Some(source),
            ImportError::LoadLibrary { source, .. } => Some(source),
            ImportError::MissingSymbol { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// An [`ImportError::Io`] with a context built lazily.
pub(crate) fn io_error(context: impl FnOnce() -> String) -> impl FnOnce(io::Error) -> ImportError {
    move |source| ImportError::Io {
        context: context(),
        source,
    }
}
