//! What the libFuzzer targets share: the fuzz engines of `tests/fuzzer/mod.rs` (co-simulation)
//! and `tests/fuzzer/exchange.rs` (Model Exchange), included, not copied, fed with libFuzzer's
//! bytes through their `ByteSource`, and the FMI 2.0 function tables of the FMU that a target
//! links in.
//!
//! Each target links one FMU crate with its `fmi2*` symbols, so that the FMU's code is
//! compiled by cargo-fuzz with coverage instrumentation (a library loaded from `dist/` would
//! not be). The model description comes from the same declarations the packager uses.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../tests/common/mod.rs"]
pub mod common;
#[path = "../../tests/fuzzer/mod.rs"]
pub mod fuzzer;

use std::cell::RefCell;

pub use fmi_import::ffi;
use fuzzer::{ByteSource, Fuzzer, Target};
pub use libfuzzer_sys;

thread_local! {
    /// The engine, made on the first input. libFuzzer calls the target on one thread.
    static FUZZER: RefCell<Option<Fuzzer<'static>>> = const { RefCell::new(None) };
}

/// Runs one sequence of calls chosen by `data` on the FMU that `setup` describes (its
/// declarations and its linked functions; called once).
pub fn run(data: &[u8], setup: impl FnOnce() -> (&'static fmi_export::ModelInfo, ffi::Functions)) {
    FUZZER.with(|cell| {
        let mut cell = cell.borrow_mut();
        let fuzzer = cell.get_or_insert_with(|| {
            let (info, functions) = setup();
            let md = fmi_export::describe::model_description(info).unwrap();
            let which = match info.model_identifier {
                "HydraulicServo" => common::Which::Plant,
                _ => common::Which::Controller,
            };
            let target = Target::from_parts(
                &md,
                functions,
                "file:///nonexistent/resources",
                &common::signals(which),
                &fuzzer::recipes(info.model_identifier),
            );
            Fuzzer::new(Box::leak(Box::new(target)))
        });
        // Each input on its own: nothing from the inputs before it, so a crash replays.
        fuzzer.forget_earlier_sequences();
        let mut source = ByteSource { data, pos: 0 };
        fuzzer.sequence(&mut source, "libFuzzer input", max_calls());
    });
}

thread_local! {
    /// The Model Exchange engine, made on the first input.
    static EXCHANGE: RefCell<Option<fuzzer::exchange::Exchange<'static>>> =
        const { RefCell::new(None) };
}

/// Runs one Model Exchange sequence of calls chosen by `data` on the FMU that `setup`
/// describes (its declarations, its linked functions and its linked Model Exchange functions;
/// called once).
pub fn run_exchange(
    data: &[u8],
    setup: impl FnOnce() -> (
        &'static fmi_export::ModelInfo,
        ffi::Functions,
        ffi::ExchangeFunctions,
    ),
) {
    EXCHANGE.with(|cell| {
        let mut cell = cell.borrow_mut();
        let engine = cell.get_or_insert_with(|| {
            let (info, functions, exchange) = setup();
            let md = fmi_export::describe::model_description(info).unwrap();
            let (functions, exchange) = (
                Box::leak(Box::new(functions)),
                Box::leak(Box::new(exchange)),
            );
            fuzzer::exchange::Exchange::new(
                functions,
                exchange,
                &md,
                "file:///nonexistent/resources",
            )
        });
        let mut source = ByteSource { data, pos: 0 };
        engine.sequence(&mut source, "libFuzzer input", max_calls());
    });
}

/// `FUZZ_CALLS`, the most random calls per input (as in tests/fuzz_api.rs); 60 by default.
fn max_calls() -> usize {
    std::env::var("FUZZ_CALLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60)
}

/// The libFuzzer target of the FMU crate `$fmu` (linked into the calling binary with its
/// `fmi2*` symbols): one co-simulation sequence ([`run`]) per input.
#[macro_export]
macro_rules! target {
    ($fmu:ident) => {
        extern crate $fmu;
        $crate::libfuzzer_sys::fuzz_target!(|data: &[u8]| {
            $crate::run(data, || ($fmu::info(), $crate::linked_functions!()));
        });
    };
}

/// The Model Exchange libFuzzer target of the FMU crate `$fmu`: one sequence of
/// [`run_exchange`] per input.
#[macro_export]
macro_rules! exchange_target {
    ($fmu:ident) => {
        extern crate $fmu;
        $crate::libfuzzer_sys::fuzz_target!(|data: &[u8]| {
            $crate::run_exchange(data, || {
                (
                    $fmu::info(),
                    $crate::linked_functions!(),
                    $crate::linked_exchange_functions!(),
                )
            });
        });
    };
}

/// The [`ffi::ExchangeFunctions`] of the Model Exchange `fmi2*` symbols linked into the
/// calling binary (a macro, as [`linked_functions!`]).
#[macro_export]
macro_rules! linked_exchange_functions {
    () => {{
        use $crate::ffi::*;
        extern "C" {
            fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status;
            fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                n: usize,
            ) -> fmi2Status;
            fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status;
            fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status;
            fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status;
            fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_set_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status;
            fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, n: usize) -> fmi2Status;
            fn fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, n: usize) -> fmi2Status;
            fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status;
            fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                n: usize,
            ) -> fmi2Status;
        }
        ExchangeFunctions {
            fmi2SetTime,
            fmi2SetContinuousStates,
            fmi2EnterEventMode,
            fmi2NewDiscreteStates,
            fmi2EnterContinuousTimeMode,
            fmi2CompletedIntegratorStep,
            fmi2GetDerivatives,
            fmi2GetEventIndicators,
            fmi2GetContinuousStates,
            fmi2GetNominalsOfContinuousStates,
        }
    }};
}

/// The [`ffi::Functions`] of the `fmi2*` symbols linked into the calling binary. A macro, so
/// that the references are made by the target that links the FMU crate.
#[macro_export]
macro_rules! linked_functions {
    () => {{
        use std::ffi::c_char;
        use $crate::ffi::*;
        extern "C" {
            fn fmi2GetTypesPlatform() -> *const c_char;
            fn fmi2GetVersion() -> *const c_char;
            fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cat: *const fmi2String,
            ) -> fmi2Status;
            fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component;
            fn fmi2FreeInstance(c: fmi2Component);
            fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: fmi2Real,
                t0: fmi2Real,
                sd: fmi2Boolean,
                t1: fmi2Real,
            ) -> fmi2Status;
            fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
            fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
            fn fmi2Terminate(c: fmi2Component) -> fmi2Status;
            fn fmi2Reset(c: fmi2Component) -> fmi2Status;
            fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status;
            fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status;
            fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status;
            fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status;
            fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status;
            fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status;
            fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status;
            fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status;
            fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
            fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status;
            fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status;
            fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status;
            fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status;
            fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status;
            fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const fmi2ValueReference,
                nu: usize,
                z: *const fmi2ValueReference,
                nz: usize,
                dv: *const fmi2Real,
                dz: *mut fmi2Real,
            ) -> fmi2Status;
            fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *const fmi2Real,
            ) -> fmi2Status;
            fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *mut fmi2Real,
            ) -> fmi2Status;
            fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status;
            fn fmi2CancelStep(c: fmi2Component) -> fmi2Status;
            fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status)
                -> fmi2Status;
            fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status;
            fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status;
            fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status;
            fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status;
        }
        Functions {
            fmi2GetTypesPlatform,
            fmi2GetVersion,
            fmi2SetDebugLogging,
            fmi2Instantiate,
            fmi2FreeInstance,
            fmi2SetupExperiment,
            fmi2EnterInitializationMode,
            fmi2ExitInitializationMode,
            fmi2Terminate,
            fmi2Reset,
            fmi2GetReal,
            fmi2GetInteger,
            fmi2GetBoolean,
            fmi2GetString,
            fmi2SetReal,
            fmi2SetInteger,
            fmi2SetBoolean,
            fmi2SetString,
            fmi2GetFMUstate,
            fmi2SetFMUstate,
            fmi2FreeFMUstate,
            fmi2SerializedFMUstateSize,
            fmi2SerializeFMUstate,
            fmi2DeSerializeFMUstate,
            fmi2GetDirectionalDerivative,
            fmi2SetRealInputDerivatives,
            fmi2GetRealOutputDerivatives,
            fmi2DoStep,
            fmi2CancelStep,
            fmi2GetStatus,
            fmi2GetRealStatus,
            fmi2GetIntegerStatus,
            fmi2GetBooleanStatus,
            fmi2GetStringStatus,
        }
    }};
}
