//! FMI 3.0 FMUs behind the FMI 2.0 API of this crate: an FMI 3.0 archive is read
//! ([`model_description::fmi3::read`]), seen as an FMI 2.0 description whose arrays are
//! flattened into their elements ([`flat`]: `x[1]` … `x[n]`, the FMI 2.0 structured names),
//! and its `fmi3*` functions are driven through a table of FMI 2.0 functions written in Rust
//! ([`bridge`]), so [`crate::Instance`] and every master built on it run FMI 2.0 and FMI 3.0
//! FMUs alike.
//!
//! Supported: Co-Simulation (without event mode) and Model Exchange; Float64, Float32, every
//! integer type, Boolean, String and Enumeration variables, scalars and arrays of fixed size
//! (or sized by a structural parameter's start); FMU states; directional derivatives.
//! Binary and Clock variables are left out of the flattened view (listed in
//! [`flat::Flat::omitted`]); Scheduled Execution and clocks are not supported.
#![allow(non_camel_case_types, non_snake_case)]

pub(crate) mod bridge;
pub(crate) mod flat;

use std::ffi::{c_char, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3Status = i32;
pub type fmi3Boolean = u8;
type Vr = *const u32;
type Env = *mut c_void;

/// `fmi3LogMessageCallback`.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Env, fmi3Status, *const c_char, *const c_char)>;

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

functions! {
    /// The FMI 3.0 functions this crate calls, common and Co-Simulation.
    Functions3, FUNCTION3_NAMES;
    fmi3GetVersion: GetVersion,
    fmi3SetDebugLogging: SetDebugLogging,
    fmi3InstantiateCoSimulation: InstantiateCS,
    fmi3FreeInstance: FreeInstance,
    fmi3EnterInitializationMode: EnterInitializationMode,
    fmi3ExitInitializationMode: Plain,
    fmi3Terminate: Plain,
    fmi3Reset: Plain,
    fmi3GetFloat64: GetF64,
    fmi3SetFloat64: SetF64,
    fmi3GetFloat32: GetF32,
    fmi3SetFloat32: SetF32,
    fmi3GetInt8: GetI8,
    fmi3SetInt8: SetI8,
    fmi3GetUInt8: GetU8,
    fmi3SetUInt8: SetU8,
    fmi3GetInt16: GetI16,
    fmi3SetInt16: SetI16,
    fmi3GetUInt16: GetU16,
    fmi3SetUInt16: SetU16,
    fmi3GetInt32: GetI32,
    fmi3SetInt32: SetI32,
    fmi3GetUInt32: GetU32,
    fmi3SetUInt32: SetU32,
    fmi3GetInt64: GetI64,
    fmi3SetInt64: SetI64,
    fmi3GetUInt64: GetU64,
    fmi3SetUInt64: SetU64,
    fmi3GetBoolean: GetU8,
    fmi3SetBoolean: SetU8,
    fmi3GetString: GetString,
    fmi3SetString: SetString,
    fmi3GetFMUState: StatePtr,
    fmi3SetFMUState: StateSet,
    fmi3FreeFMUState: StatePtr,
    fmi3SerializedFMUStateSize: StateSize,
    fmi3SerializeFMUState: Serialize,
    fmi3DeserializeFMUState: Deserialize,
    fmi3GetDirectionalDerivative: Derivative,
    fmi3GetOutputDerivatives: OutputDerivatives,
    fmi3DoStep: DoStep,
    fmi3EnterEventMode: Plain,
    fmi3UpdateDiscreteStates: UpdateDiscreteStates,
}

functions! {
    /// The FMI 3.0 Model Exchange functions.
    Exchange3, EXCHANGE3_NAMES;
    fmi3InstantiateModelExchange: InstantiateME,
    fmi3EnterContinuousTimeMode: Plain,
    fmi3CompletedIntegratorStep: CompletedIntegratorStep,
    fmi3SetTime: SetTime,
    fmi3SetContinuousStates: SetVector,
    fmi3GetContinuousStateDerivatives: GetVector,
    fmi3GetEventIndicators: GetVector,
    fmi3GetContinuousStates: GetVector,
    fmi3GetNominalsOfContinuousStates: GetVector,
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_tables_list_every_function_the_bridge_calls() {
        assert_eq!(super::FUNCTION3_NAMES.len(), 43);
        assert_eq!(super::EXCHANGE3_NAMES.len(), 9);
        assert!(super::FUNCTION3_NAMES.contains(&"fmi3DoStep"));
    }
}
