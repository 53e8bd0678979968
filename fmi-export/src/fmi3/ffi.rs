//! The FMI 3.0 C types (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`).
#![allow(non_camel_case_types)]

use crate::ffi::fmi2Status;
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

/// `fmi3Status`: the same codes as `fmi2Status` without `fmi2Pending`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum fmi3Status {
    OK = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

impl From<fmi2Status> for fmi3Status {
    fn from(s: fmi2Status) -> Self {
        match s {
            fmi2Status::OK => fmi3Status::OK,
            fmi2Status::Warning => fmi3Status::Warning,
            fmi2Status::Discard => fmi3Status::Discard,
            fmi2Status::Error => fmi3Status::Error,
            // Nothing here is asynchronous: a pending status would be a bug, and fatal.
            fmi2Status::Fatal | fmi2Status::Pending => fmi3Status::Fatal,
        }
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
