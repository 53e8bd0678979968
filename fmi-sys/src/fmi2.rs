//! The FMI 2.0 C API as Rust types (FMI 2.0.x §2.1.2 `fmi2TypesPlatform.h`, §2.1.3
//! `fmi2FunctionTypes.h`): the one declaration the exporter and the importer share.
//!
//! C enums are plain `c_int` aliases with constants, never Rust enums: an FMU (or a host) may
//! pass any integer, and a Rust enum holding an undeclared value would be undefined behaviour.
//! `fmi2Status` is a transparent newtype with the standard's codes as associated constants
//! (`fmi2Status::OK`, and the C names `fmi2OK` …), so code can match on them and compare
//! them (OK < Warning < Discard < Error < Fatal) whatever integer arrives.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// An FMU instance (§2.1.2).
pub type fmi2Component = *mut c_void;
/// The importer's pointer handed back in every callback (§2.1.2).
pub type fmi2ComponentEnvironment = *mut c_void;
/// A copy of the internal FMU state (§2.1.8).
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status` (§2.1.3).
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi2Status(pub c_int);

#[allow(non_upper_case_globals)]
impl fmi2Status {
    pub const OK: fmi2Status = fmi2Status(0);
    pub const Warning: fmi2Status = fmi2Status(1);
    pub const Discard: fmi2Status = fmi2Status(2);
    pub const Error: fmi2Status = fmi2Status(3);
    pub const Fatal: fmi2Status = fmi2Status(4);
    pub const Pending: fmi2Status = fmi2Status(5);

    /// The standard's name of the code (`"OK"`, …), or `None` for another integer.
    pub fn name(self) -> Option<&'static str> {
        ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
            .get(usize::try_from(self.0).ok()?)
            .copied()
    }
}

impl std::fmt::Debug for fmi2Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.name() {
            Some(name) => f.write_str(name),
            None => write!(f, "fmi2Status({})", self.0),
        }
    }
}

/// The integer code, as C prints it.
impl std::fmt::Display for fmi2Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

pub const fmi2OK: fmi2Status = fmi2Status::OK;
pub const fmi2Warning: fmi2Status = fmi2Status::Warning;
pub const fmi2Discard: fmi2Status = fmi2Status::Discard;
pub const fmi2Error: fmi2Status = fmi2Status::Error;
pub const fmi2Fatal: fmi2Status = fmi2Status::Fatal;
pub const fmi2Pending: fmi2Status = fmi2Status::Pending;

/// `fmi2Type` (§2.1.5).
pub type fmi2Type = c_int;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` (§4.2.3).
pub type fmi2StatusKind = c_int;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: printf-style, hence variadic (§2.1.5).
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// `fmi2CallbackFunctions` (§2.1.5). The FMU may keep the pointer to this struct for the whole
/// life of the instance.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// Function types (§2.1.4–§2.1.9, §4.2).
pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2SetDebugLoggingTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(fmi2Component);
pub type fmi2SetupExperimentTYPE = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
pub type fmi2EnterInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2ExitInitializationModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2TerminateTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2ResetTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2Get{Type}TYPE` and `fmi2Set{Type}TYPE` (§2.1.7): a component, value references, their
/// count and the values.
macro_rules! getter_setter_types {
    ($($get:ident, $set:ident: $t:ty;)*) => {
        $(
            pub type $get = unsafe extern "C" fn(
                fmi2Component,
                *const fmi2ValueReference,
                usize,
                *mut $t,
            ) -> fmi2Status;
            pub type $set = unsafe extern "C" fn(
                fmi2Component,
                *const fmi2ValueReference,
                usize,
                *const $t,
            ) -> fmi2Status;
        )*
    };
}

getter_setter_types! {
    fmi2GetRealTYPE, fmi2SetRealTYPE: fmi2Real;
    fmi2GetIntegerTYPE, fmi2SetIntegerTYPE: fmi2Integer;
    fmi2GetBooleanTYPE, fmi2SetBooleanTYPE: fmi2Boolean;
    fmi2GetStringTYPE, fmi2SetStringTYPE: fmi2String;
}
pub type fmi2GetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
pub type fmi2FreeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SerializedFMUstateSizeTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type fmi2SerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
pub type fmi2DeSerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;
pub type fmi2SetRealInputDerivativesTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *const fmi2Real,
) -> fmi2Status;
pub type fmi2GetRealOutputDerivativesTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *mut fmi2Real,
) -> fmi2Status;
pub type fmi2DoStepTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
pub type fmi2CancelStepTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2GetStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
pub type fmi2GetRealStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
pub type fmi2GetIntegerStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
pub type fmi2GetBooleanStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
pub type fmi2GetStringStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;

/// `fmi2EventInfo` (§3.2.2): what `fmi2NewDiscreteStates` reports.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

// Model Exchange (§3.2.3, fmi2FunctionTypes.h).
pub type fmi2SetTimeTYPE = unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status;
pub type fmi2SetContinuousStatesTYPE =
    unsafe extern "C" fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status;
pub type fmi2EnterEventModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2NewDiscreteStatesTYPE =
    unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
pub type fmi2EnterContinuousTimeModeTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2CompletedIntegratorStepTYPE = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    *mut fmi2Boolean,
    *mut fmi2Boolean,
) -> fmi2Status;
pub type fmi2GetRealVectorTYPE =
    unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;

/// The `binaries/<platform>` folder name and library suffix for this build target (§2.3).
/// FMI 2.0's names (`linux64`, `win64`, ...) stand for x86 processors; for other platforms
/// FMI 2.0.4/2.0.5 refer to the FMI 3.0 platform tuples, hence `aarch64-linux` and
/// `aarch64-darwin`.
pub const PLATFORM: (&str, &str) = if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    ("aarch64-linux", "so")
} else if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    ("linux64", "so")
} else if cfg!(target_os = "linux") {
    ("linux32", "so")
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    ("aarch64-darwin", "dylib")
} else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
    ("darwin64", "dylib")
} else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
    ("win64", "dll")
} else if cfg!(target_os = "windows") {
    ("win32", "dll")
} else {
    ("unsupported", "so")
};
