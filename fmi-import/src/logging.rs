//! Per-instance capture of FMU log messages (FMI 2.0.x §2.1.5, `fmi2CallbackLogger`).
//!
//! [`Callbacks`] owns an `fmi2CallbackFunctions` whose `componentEnvironment` points to its own
//! log store, so every instance records its messages separately. The variadic logger itself
//! is C (`c/logger.c`): it formats the message and calls [`fmi_import_log_sink`] below.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::io::Write;
use std::sync::{Mutex, MutexGuard};

use crate::ffi;
use crate::Status;

/// Environment variable: when set to anything but `0` or empty at the time a [`Callbacks`] is
/// created, its log messages are also written to stderr.
pub const ECHO_ENV_VAR: &str = "FMI_IMPORT_ECHO_LOG";

/// One message the FMU passed to the logger callback.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub instance_name: String,
    pub status: Status,
    pub category: String,
    /// The printf-formatted message. A cut message ends with the marker
    /// `" [fmi-import: truncated, N of M bytes kept]"`.
    pub message: String,
}

/// The records of one instance. The C logger receives a pointer to it as
/// `componentEnvironment`.
#[derive(Debug)]
struct LogStore {
    records: Mutex<Vec<LogRecord>>,
    echo: bool,
}

impl LogStore {
    fn lock(&self) -> MutexGuard<'_, Vec<LogRecord>> {
        // A poisoned lock only means another thread panicked while pushing; the data is fine.
        self.records
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// The callback functions handed to `fmi2Instantiate`, together with the log store their
/// `componentEnvironment` points to.
///
/// Both live on the heap, so moving a `Callbacks` keeps [`Callbacks::as_ptr`] and the
/// environment pointer valid. Keep it alive until after `fmi2FreeInstance` of every instance
/// it was passed to (the FMU may keep the pointer, §2.1.5). [`crate::Instance`] does this for
/// you; use `Callbacks` directly only with the raw API.
#[derive(Debug)]
pub struct Callbacks {
    store: Box<LogStore>,
    functions: Box<ffi::fmi2CallbackFunctions>,
}

impl Default for Callbacks {
    fn default() -> Self {
        Self::new()
    }
}

impl Callbacks {
    /// The crate's logger, `calloc`/`free` memory callbacks, no `stepFinished` (this importer
    /// calls `fmi2DoStep` synchronously) and a fresh, empty log store.
    pub fn new() -> Callbacks {
        let echo = std::env::var_os(ECHO_ENV_VAR).is_some_and(|v| !v.is_empty() && v != "0");
        let store = Box::new(LogStore {
            records: Mutex::new(Vec::new()),
            echo,
        });
        let environment = (&*store as *const LogStore).cast_mut().cast::<c_void>();
        let functions = Box::new(ffi::fmi2CallbackFunctions {
            logger: Some(ffi::fmi_import_logger),
            allocateMemory: Some(ffi::fmi_import_allocate_memory),
            freeMemory: Some(ffi::fmi_import_free_memory),
            stepFinished: None,
            componentEnvironment: environment,
        });
        Callbacks { store, functions }
    }

    /// The pointer to pass as `functions` to `fmi2Instantiate`.
    pub fn as_ptr(&self) -> *const ffi::fmi2CallbackFunctions {
        &*self.functions
    }

    /// A copy of the callback struct (e.g. to build a deliberately broken one for a test).
    pub fn functions(&self) -> ffi::fmi2CallbackFunctions {
        *self.functions
    }

    /// The `componentEnvironment`: a pointer to this object's log store.
    pub fn component_environment(&self) -> ffi::fmi2ComponentEnvironment {
        self.functions.componentEnvironment
    }

    /// A copy of all records so far.
    pub fn log(&self) -> Vec<LogRecord> {
        self.store.lock().clone()
    }

    /// All records so far; the store is left empty.
    pub fn take_log(&self) -> Vec<LogRecord> {
        std::mem::take(&mut *self.store.lock())
    }
}

/// Flags set by the C shim (keep in sync with `c/logger.c`).
const NULL_MESSAGE: c_int = 1;
const FORMAT_ERROR: c_int = 2;

/// Text of a possibly null C string (`""` for null).
///
/// # Safety
/// `ptr` is null or points to a NUL-terminated string.
unsafe fn text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        // SAFETY: by the caller's contract.
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Called by the C logger with the formatted message; appends it to the log store `env`
/// points to. With a null `env` (a broken FMU) the message goes to stderr instead.
///
/// # Safety
/// `env` is null or a `componentEnvironment` of a live [`Callbacks`]; the strings are null or
/// NUL-terminated; `message` points to at least `length` bytes.
#[no_mangle]
unsafe extern "C" fn fmi_import_log_sink(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    length: usize,
    full_length: usize,
    flags: c_int,
) {
    let body = if message.is_null() {
        String::new()
    } else {
        // SAFETY: the shim passes `length` readable bytes.
        let bytes = unsafe { std::slice::from_raw_parts(message.cast::<u8>(), length) };
        String::from_utf8_lossy(bytes).into_owned()
    };
    let message = if flags & NULL_MESSAGE != 0 {
        "[fmi-import: the FMU passed a null message]".to_owned()
    } else if flags & FORMAT_ERROR != 0 {
        format!("[fmi-import: vsnprintf failed; unformatted message follows] {body}")
    } else if full_length > length {
        format!("{body} [fmi-import: truncated, {length} of {full_length} bytes kept]")
    } else {
        body
    };
    let record = LogRecord {
        // SAFETY: by this function's contract.
        instance_name: unsafe { text(instance_name) },
        status: Status::from_raw(ffi::fmi2Status(status)),
        // SAFETY: by this function's contract.
        category: unsafe { text(category) },
        message,
    };
    // SAFETY: a non-null `env` is the address of a live `LogStore` (see `Callbacks::new`).
    let store = unsafe { env.cast::<LogStore>().as_ref() };
    match store {
        Some(store) => {
            if store.echo {
                echo(&record);
            }
            store.lock().push(record);
        }
        None => echo(&record),
    }
}

fn echo(record: &LogRecord) {
    // Never panic inside a C callback: ignore a failing stderr.
    let _ = writeln!(
        std::io::stderr(),
        "[{:?}] {} ({}): {}",
        record.status,
        record.instance_name,
        record.category,
        record.message
    );
}
