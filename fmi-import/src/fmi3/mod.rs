//! FMI 3.0 FMUs behind the FMI 2.0 API of this crate: an FMI 3.0 archive is read
//! ([`model_description::fmi3::read`]), seen as an FMI 2.0 description whose arrays are
//! flattened into their elements ([`flat`]: `x[1]` … `x[n]`, the FMI 2.0 structured names),
//! and its `fmi3*` functions are driven through a table of FMI 2.0 functions written in Rust
//! ([`bridge`]), so [`crate::Instance`] and every master built on it run FMI 2.0 and FMI 3.0
//! FMUs alike.
//!
//! Supported: Co-Simulation (without event mode) and Model Exchange; Float64, Float32, every
//! integer type, Boolean, String, Binary and Enumeration variables, scalars and arrays of
//! fixed size (or sized by a structural parameter's start); FMU states; directional
//! derivatives. A Binary variable is a String of hexadecimal digits in the flattened view
//! (declared type [`BINARY_TYPE`]). Clock variables are left out of it (listed in
//! [`flat::Flat::omitted`]); Scheduled Execution and clocks are not supported.
#![allow(non_camel_case_types, non_snake_case)]

pub(crate) mod bridge;
pub(crate) mod flat;

pub use flat::{from_hex, is_binary, BINARY_TYPE};

pub use fmi_sys::fmi3::*;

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
    fmi3GetBinary: GetBinary,
    fmi3SetBinary: SetBinary,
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
