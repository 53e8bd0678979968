//! The FMI 2.0 C API of a loaded FMU: the function-pointer tables (the C types are
//! [`fmi_sys::fmi2`]'s, shared with the exporter, re-exported here).
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::c_void;

pub use fmi_sys::fmi2::*;

/// Declares a function table and its loader from one list, so the field set and the resolved
/// symbol names can never drift apart.
macro_rules! functions {
    ($(#[$doc:meta])* $table:ident, $names:ident; $($name:ident: $ty:ty,)*) => {
        $(#[$doc])*
        ///
        /// Calling them is `unsafe` and unchecked on purpose: tests use them to make
        /// deliberately wrong calls. The pointers are valid only while the [`crate::Fmu`]
        /// (or an [`crate::Instance`] of it) that handed them out is alive.
        #[derive(Clone, Copy, Debug)]
        pub struct $table {
            $(pub $name: $ty,)*
        }

        #[doc = concat!("The exported names of all functions in [`", stringify!($table), "`], in declaration order.")]
        pub const $names: &[&str] = &[$(stringify!($name),)*];

        impl $table {
            /// Resolves every function by name; the error names the first missing symbol.
            ///
            /// # Safety
            /// `library` must be an FMI 2.0 binary whose exported symbols of these names
            /// have the FMI 2.0 signatures.
            pub(crate) unsafe fn load(
                library: &libloading::Library,
            ) -> Result<$table, (&'static str, libloading::Error)> {
                Ok($table {
                    $($name: unsafe {
                        *library
                            .get::<$ty>(stringify!($name))
                            .map_err(|e| (stringify!($name), e))?
                    },)*
                })
            }
        }
    };
}

functions! {
    /// The FMI 2.0 functions common to both interfaces and those of co-simulation, as raw
    /// `extern "C"` pointers.
    Functions, FUNCTION_NAMES;
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2Instantiate: fmi2InstantiateTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
}

functions! {
    /// The ten FMI 2.0 Model Exchange functions (§3.2), resolved when the model description
    /// declares `<ModelExchange>`.
    ExchangeFunctions, EXCHANGE_FUNCTION_NAMES;
    fmi2SetTime: fmi2SetTimeTYPE,
    fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
    fmi2EnterEventMode: fmi2EnterEventModeTYPE,
    fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
    fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
    fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
    fmi2GetDerivatives: fmi2GetRealVectorTYPE,
    fmi2GetEventIndicators: fmi2GetRealVectorTYPE,
    fmi2GetContinuousStates: fmi2GetRealVectorTYPE,
    fmi2GetNominalsOfContinuousStates: fmi2GetRealVectorTYPE,
}

// The C shim (c/logger.c, compiled by build.rs).
extern "C" {
    /// The `fmi2CallbackLogger` of this crate: formats `message` printf-style with
    /// `vsnprintf` and appends a [`crate::LogRecord`] to the log store that
    /// `componentEnvironment` points to (see [`crate::Callbacks`]); with a null environment
    /// the message is written to stderr.
    ///
    /// Messages longer than [`MAX_LOG_MESSAGE`] bytes are cut and marked as truncated.
    pub fn fmi_import_logger(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    /// `allocateMemory`: `calloc` (zero-initialised, as §2.1.5 requires).
    pub fn fmi_import_allocate_memory(nobj: usize, size: usize) -> *mut c_void;
    /// `freeMemory`: `free`.
    pub fn fmi_import_free_memory(obj: *mut c_void);
    /// The formatted-message limit of the C shim, in bytes (without the terminating NUL).
    #[cfg(test)]
    fn fmi_import_max_log_message() -> usize;
}

/// The longest formatted log message kept whole, in bytes (must match
/// `FMI_IMPORT_MAX_LOG_MESSAGE` in `c/logger.c`; a test checks it). Longer messages are cut
/// to this length and marked as truncated.
pub const MAX_LOG_MESSAGE: usize = 1 << 20;

#[cfg(test)]
mod tests {
    #[test]
    fn c_and_rust_agree_on_the_message_limit() {
        // SAFETY: no arguments, no side effects.
        assert_eq!(
            unsafe { super::fmi_import_max_log_message() },
            super::MAX_LOG_MESSAGE
        );
    }

    #[test]
    fn all_co_simulation_functions_are_listed() {
        assert_eq!(super::FUNCTION_NAMES.len(), 34);
        assert!(super::FUNCTION_NAMES.contains(&"fmi2GetStringStatus"));
        assert_eq!(super::EXCHANGE_FUNCTION_NAMES.len(), 10);
    }
}
