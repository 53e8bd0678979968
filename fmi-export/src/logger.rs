//! Logging through the host's `fmi2CallbackLogger` (FMI 2.0 §2.1.5) or `fmi3LogMessageCallback`
//! (FMI 3.0 §2.3.5), with the category filter of `fmi2SetDebugLogging`/`fmi3SetDebugLogging`.

use crate::ffi::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status};
use crate::fmi3::ffi::fmi3LogMessageCallback;
use std::ffi::{c_char, CString};

/// The host's callback, of the version the instance was made with.
#[derive(Clone, Copy, Debug)]
pub enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

impl Callback {
    fn is_some(&self) -> bool {
        match self {
            Callback::Fmi2(c) => c.is_some(),
            Callback::Fmi3(c) => c.is_some(),
        }
    }
}

/// Log categories every FMU of this project declares (`<LogCategories>`), in order.
pub const CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Events of the model: cavitation, saturation, end stops",
    ),
    ("logStatusWarning", "Calls that return or log fmi2Warning"),
    ("logStatusDiscard", "Calls that return fmi2Discard"),
    (
        "logStatusError",
        "Calls that return fmi2Error (always logged)",
    ),
    (
        "logStatusFatal",
        "Calls that return fmi2Fatal (always logged)",
    ),
    (
        "logCalls",
        "Every call of an fmi2 function with its arguments",
    ),
];

/// Index of a category in [`CATEGORIES`] (model categories follow them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Calls = 5,
}

impl Category {
    /// The category a message of `status` is filed under.
    pub fn of_status(status: fmi2Status) -> Category {
        match status {
            fmi2Status::Warning => Category::Warning,
            fmi2Status::Discard => Category::Discard,
            fmi2Status::Error => Category::Error,
            fmi2Status::Fatal => Category::Fatal,
            _ => Category::Events,
        }
    }
}

/// The host's logger, the instance name it is told and the enabled categories.
#[derive(Clone, Debug)]
pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    logging_on: bool,
    enabled: u64,
}

// The environment pointer is the host's; the FMU only passes it back.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger for one instance; `logging_on` is `fmi2Instantiate`'s argument.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Self::with_callback(
            Callback::Fmi2(callback),
            environment,
            instance_name,
            logging_on,
        )
    }

    /// A logger calling back through either version's function.
    pub fn with_callback(
        callback: Callback,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        let instance_name = CString::new(instance_name.replace('\0', "")).unwrap_or_default();
        Logger {
            callback,
            environment,
            instance_name,
            logging_on,
            enabled: u64::MAX,
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, switch all on or off; on with categories:
    /// only the listed ones are output from now on (FMI 2.0 §2.1.5: "If loggingOn = fmi2True
    /// and nCategories > 0, then only debug messages according to the categories argument
    /// shall be output"); off with categories: switch the listed ones off. Returns the first
    /// unknown category name, if any (nothing changed then).
    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[String],
        known: &[&str],
    ) -> Result<(), String> {
        if categories.is_empty() {
            self.logging_on = on;
            self.enabled = if on { u64::MAX } else { 0 };
            return Ok(());
        }
        let mut mask = 0u64;
        for name in categories {
            match known.iter().position(|k| k == name) {
                Some(i) if i < 64 => mask |= 1 << i,
                _ => return Err(name.clone()),
            }
        }
        if on {
            self.logging_on = true;
            self.enabled = mask;
        } else {
            self.enabled &= !mask;
        }
        Ok(())
    }

    /// True when a message of this category reaches the host.
    pub fn enabled(&self, status: fmi2Status, category: usize) -> bool {
        if matches!(status, fmi2Status::Error | fmi2Status::Fatal) {
            return true;
        }
        self.logging_on && category < 64 && self.enabled & (1 << category) != 0
    }

    /// Sends `message` to the host (as the argument of a `"%s"` format).
    pub fn log(&self, status: fmi2Status, category: usize, category_name: &str, message: &str) {
        if !self.callback.is_some() || !self.enabled(status, category) {
            return;
        }
        let category = CString::new(category_name.replace('\0', "")).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host gave this callback for this instance; every pointer we pass is a
        // valid NUL-terminated string that outlives the call.
        match self.callback {
            Callback::Fmi2(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr() as *const c_char,
                    message.as_ptr(),
                );
            },
            Callback::Fmi3(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    crate::fmi3::ffi::fmi3Status::from(status),
                    category.as_ptr(),
                    message.as_ptr(),
                );
            },
            _ => {}
        }
    }

    /// Like [`Logger::log`], but formats `message` only when it reaches the host, so a
    /// model can log from its step without allocating when nobody listens.
    pub fn log_fmt(
        &self,
        status: fmi2Status,
        category: usize,
        category_name: &str,
        message: std::fmt::Arguments<'_>,
    ) {
        if self.callback.is_some() && self.enabled(status, category) {
            self.log(status, category, category_name, &message.to_string());
        }
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }
}
