//! The FMI 3.0 C types (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`): the data types, the
//! callbacks and the function types, shared by the exporter and the importer. As for FMI 2.0
//! ([`crate::fmi2`]), enums are integers and `fmi3Status` a transparent newtype.

use crate::fmi2::fmi2Status;
use std::ffi::{c_char, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C's `bool`, read as a byte: any nonzero byte a host passes is true (a Rust `bool` with
/// another bit pattern would be undefined behaviour); written as 0 or 1.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C's `bool`, as [`fmi3Boolean`].
pub type fmi3Clock = u8;

pub const FMI3_TRUE: fmi3Boolean = 1;
pub const FMI3_FALSE: fmi3Boolean = 0;

/// `fmi3Status`: the codes of `fmi2Status` without `fmi2Pending`.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi3Status(pub i32);

#[allow(non_upper_case_globals)]
impl fmi3Status {
    pub const OK: fmi3Status = fmi3Status(0);
    pub const Warning: fmi3Status = fmi3Status(1);
    pub const Discard: fmi3Status = fmi3Status(2);
    pub const Error: fmi3Status = fmi3Status(3);
    pub const Fatal: fmi3Status = fmi3Status(4);
}

impl From<fmi2Status> for fmi3Status {
    /// The same code; FMI 2.0's `fmi2Pending` (and any other integer) has no FMI 3.0
    /// counterpart and becomes fmi3Fatal.
    fn from(s: fmi2Status) -> Self {
        if (0..=4).contains(&s.0) {
            fmi3Status(s.0)
        } else {
            fmi3Status::Fatal
        }
    }
}

impl From<fmi3Status> for fmi2Status {
    fn from(s: fmi3Status) -> Self {
        fmi2Status(s.0)
    }
}

/// `fmi3DependencyKind`, as a raw integer.
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier`, as a raw integer.
pub type fmi3IntervalQualifier = i32;

/// `fmi3LogMessageCallback`.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate` is false).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not supported).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback`, `fmi3UnlockPreemptionCallback`.
pub type fmi3PreemptionCallback = Option<unsafe extern "C" fn()>;

// ---- function types (fmi3FunctionTypes.h), as the importer's tables hold them -------------

type Vr = *const fmi3ValueReference;
type Env = fmi3InstanceEnvironment;

macro_rules! getter_setter_types {
    ($($get:ident, $set:ident: $t:ty;)*) => {
        $(
            pub type $get = unsafe extern "C" fn(fmi3Instance, Vr, usize, *mut $t, usize) -> fmi3Status;
            pub type $set = unsafe extern "C" fn(fmi3Instance, Vr, usize, *const $t, usize) -> fmi3Status;
        )*
    };
}

getter_setter_types! {
    GetF64, SetF64: f64;
    GetF32, SetF32: f32;
    GetI8, SetI8: i8;
    GetU8, SetU8: u8;
    GetI16, SetI16: i16;
    GetU16, SetU16: u16;
    GetI32, SetI32: i32;
    GetU32, SetU32: u32;
    GetI64, SetI64: i64;
    GetU64, SetU64: u64;
    GetString, SetString: *const c_char;
}

pub type GetBinary =
    unsafe extern "C" fn(fmi3Instance, Vr, usize, *mut usize, *mut fmi3Binary, usize) -> fmi3Status;
pub type SetBinary = unsafe extern "C" fn(
    fmi3Instance,
    Vr,
    usize,
    *const usize,
    *const fmi3Binary,
    usize,
) -> fmi3Status;
pub type InstantiateME = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    fmi3Boolean,
    fmi3Boolean,
    Env,
    fmi3LogMessageCallback,
) -> fmi3Instance;
pub type InstantiateCS = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    Vr,
    usize,
    Env,
    fmi3LogMessageCallback,
    *const c_void,
) -> fmi3Instance;
pub type Plain = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
pub type FreeInstance = unsafe extern "C" fn(fmi3Instance);
pub type GetVersion = unsafe extern "C" fn() -> *const c_char;
pub type SetDebugLogging =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const *const c_char) -> fmi3Status;
pub type EnterInitializationMode =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status;
pub type StatePtr = unsafe extern "C" fn(fmi3Instance, *mut *mut c_void) -> fmi3Status;
pub type StateSet = unsafe extern "C" fn(fmi3Instance, *mut c_void) -> fmi3Status;
pub type StateSize = unsafe extern "C" fn(fmi3Instance, *mut c_void, *mut usize) -> fmi3Status;
pub type Serialize = unsafe extern "C" fn(fmi3Instance, *mut c_void, *mut u8, usize) -> fmi3Status;
pub type Deserialize =
    unsafe extern "C" fn(fmi3Instance, *const u8, usize, *mut *mut c_void) -> fmi3Status;
pub type Derivative = unsafe extern "C" fn(
    fmi3Instance,
    Vr,
    usize,
    Vr,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> fmi3Status;
pub type OutputDerivatives =
    unsafe extern "C" fn(fmi3Instance, Vr, usize, *const i32, *mut f64, usize) -> fmi3Status;
pub type DoStep = unsafe extern "C" fn(
    fmi3Instance,
    f64,
    f64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut f64,
) -> fmi3Status;
pub type UpdateDiscreteStates = unsafe extern "C" fn(
    fmi3Instance,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut f64,
) -> fmi3Status;
pub type CompletedIntegratorStep = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
) -> fmi3Status;
pub type SetTime = unsafe extern "C" fn(fmi3Instance, f64) -> fmi3Status;
pub type SetVector = unsafe extern "C" fn(fmi3Instance, *const f64, usize) -> fmi3Status;
pub type GetVector = unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi3Status;

/// FMI 3.0's platform tuple for this build target (FMI 3.0 §2.5.1.1): the `binaries/` folder.
pub const PLATFORM: &str = if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    "aarch64-linux"
} else if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    "x86_64-linux"
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    "aarch64-darwin"
} else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
    "x86_64-darwin"
} else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    "x86_64-windows"
} else {
    "unsupported"
};
