//! The FMI 3.0 front end: the same models as the FMI 2.0 one ([`crate::entry`],
//! [`crate::describe`]), seen through FMI 3.0's variables ([`layout`]: arrays, `time`, the
//! event indicators), its model description ([`describe`]), its C API ([`entry`],
//! [`export_fmi3!`](crate::export_fmi3)) and its instance ([`instance`]). A model is written
//! once ([`crate::Model`]); both versions' entry points live in one binary.

pub mod describe;
pub mod entry;
pub mod ffi;
pub mod instance;
pub mod layout;

/// Emits the FMI 3.0 C API (every function of `fmi3Functions.h`) for the model type
/// `$model`; [`export_fmu!`](crate::export_fmu) invokes it beside the FMI 2.0 API.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[cfg(feature = "export")]
        mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::c_char;
            use $crate::fmi3::entry as e;
            use $crate::fmi3::entry::StateArray;
            use $crate::fmi3::ffi::*;
            use $crate::fmi3::layout::Type3;
            use $crate::machine::Call;
            type M = $model;
            type Vr = *const fmi3ValueReference;
            const NO_CLOCKS: &str = "this FMU has no clocks";

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                e::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cat: *const fmi3String) -> fmi3Status {
                e::set_debug_logging::<M>(c, on, n, cat)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: fmi3Boolean,
                logging: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                e::instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: fmi3Boolean,
                logging: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                required: Vr,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                e::instantiate_co_simulation::<M>(
                    name, token, res, visible, logging, event_mode_used, early_return_allowed,
                    required, n_required, env, log, update,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                _logging: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock: fmi3ClockUpdateCallback,
                _lock: fmi3PreemptionCallback,
                _unlock: fmi3PreemptionCallback,
            ) -> fmi3Instance {
                e::instantiate_scheduled_execution::<M>(name, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                e::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: fmi3Instance, td: fmi3Boolean, tol: f64, t0: f64, sd: fmi3Boolean, t1: f64) -> fmi3Status {
                e::enter_initialization_mode::<M>(c, td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                e::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                e::enter_event_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                e::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                e::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: Vr, nvr: usize, v: *mut f64, n: usize) -> fmi3Status {
                e::get_float64::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: Vr, nvr: usize, v: *const f64, n: usize) -> fmi3Status {
                e::set_float64::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: Vr, nvr: usize, v: *mut i32, n: usize) -> fmi3Status {
                e::get_integer::<M, i32>(c, "fmi3GetInt32", Type3::Int32, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: Vr, nvr: usize, v: *const i32, n: usize) -> fmi3Status {
                e::set_integer::<M, i32>(c, "fmi3SetInt32", Type3::Int32, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(c: fmi3Instance, vr: Vr, nvr: usize, v: *mut i64, n: usize) -> fmi3Status {
                e::get_integer::<M, i64>(c, "fmi3GetInt64", Type3::Enumeration, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(c: fmi3Instance, vr: Vr, nvr: usize, v: *const i64, n: usize) -> fmi3Status {
                e::set_integer::<M, i64>(c, "fmi3SetInt64", Type3::Enumeration, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(c: fmi3Instance, vr: Vr, nvr: usize, v: *mut fmi3Boolean, n: usize) -> fmi3Status {
                e::get_boolean::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(c: fmi3Instance, vr: Vr, nvr: usize, v: *const fmi3Boolean, n: usize) -> fmi3Status {
                e::set_boolean::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(c: fmi3Instance, vr: Vr, nvr: usize, v: *mut fmi3String, n: usize) -> fmi3Status {
                e::get_string::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(c: fmi3Instance, vr: Vr, nvr: usize, v: *const fmi3String, n: usize) -> fmi3Status {
                e::set_string::<M>(c, vr, nvr, v, n)
            }
            $crate::export_fmi3!(@none Float32, fmi3GetFloat32, fmi3SetFloat32, f32);
            $crate::export_fmi3!(@none Int8, fmi3GetInt8, fmi3SetInt8, i8);
            $crate::export_fmi3!(@none UInt8, fmi3GetUInt8, fmi3SetUInt8, u8);
            $crate::export_fmi3!(@none Int16, fmi3GetInt16, fmi3SetInt16, i16);
            $crate::export_fmi3!(@none UInt16, fmi3GetUInt16, fmi3SetUInt16, u16);
            $crate::export_fmi3!(@none UInt32, fmi3GetUInt32, fmi3SetUInt32, u32);
            $crate::export_fmi3!(@none UInt64, fmi3GetUInt64, fmi3SetUInt64, u64);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: Vr, nvr: usize, _sizes: *mut usize, _v: *mut fmi3Binary, _n: usize) -> fmi3Status {
                e::no_such_type::<M>(c, "fmi3GetBinary", Call::Get, vr, nvr, "Binary")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: Vr, nvr: usize, _sizes: *const usize, _v: *const fmi3Binary, _n: usize) -> fmi3Status {
                e::no_such_type::<M>(c, "fmi3SetBinary", Call::Set, vr, nvr, "Binary")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: Vr, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status {
                e::no_such_type::<M>(c, "fmi3GetClock", Call::Get, vr, nvr, "Clock")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: Vr, nvr: usize, _v: *const fmi3Clock) -> fmi3Status {
                e::no_such_type::<M>(c, "fmi3SetClock", Call::Set, vr, nvr, "Clock")
            }
            $crate::export_fmi3!(@refuse fmi3GetNumberOfVariableDependencies(_vr: fmi3ValueReference, _n: *mut usize), "per-element dependencies are not provided (providesPerElementDependencies = false): the ModelStructure lists each variable's");
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element: *mut usize,
                _independents: *mut fmi3ValueReference,
                _independent_elements: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                e::unsupported::<M>(c, "fmi3GetVariableDependencies", "per-element dependencies are not provided (providesPerElementDependencies = false): the ModelStructure lists each variable's")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                e::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                e::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                e::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
                e::serialized_fmu_state_size::<M>(c, s, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: fmi3Instance, s: fmi3FMUState, b: *mut fmi3Byte, size: usize) -> fmi3Status {
                e::serialize_fmu_state::<M>(c, s, b, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: fmi3Instance, b: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status {
                e::deserialize_fmu_state::<M>(c, b, size, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                unknowns: Vr,
                n_unknowns: usize,
                knowns: Vr,
                n_knowns: usize,
                seed: *const f64,
                n_seed: usize,
                sensitivity: *mut f64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                e::partial_derivative::<M>(c, false, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                unknowns: Vr,
                n_unknowns: usize,
                knowns: Vr,
                n_knowns: usize,
                seed: *const f64,
                n_seed: usize,
                sensitivity: *mut f64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                e::partial_derivative::<M>(c, true, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity)
            }
            $crate::export_fmi3!(@refuse fmi3EnterConfigurationMode(), "this FMU has no structural parameters");
            $crate::export_fmi3!(@refuse fmi3ExitConfigurationMode(), "this FMU has no structural parameters");
            $crate::export_fmi3!(@refuse fmi3GetIntervalDecimal(_vr: Vr, _n: usize, _i: *mut f64, _q: *mut fmi3IntervalQualifier), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3GetIntervalFraction(_vr: Vr, _n: usize, _i: *mut u64, _r: *mut u64, _q: *mut fmi3IntervalQualifier), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3GetShiftDecimal(_vr: Vr, _n: usize, _s: *mut f64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3GetShiftFraction(_vr: Vr, _n: usize, _s: *mut u64, _r: *mut u64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3SetIntervalDecimal(_vr: Vr, _n: usize, _i: *const f64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3SetIntervalFraction(_vr: Vr, _n: usize, _i: *const u64, _r: *const u64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3SetShiftDecimal(_vr: Vr, _n: usize, _s: *const f64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3SetShiftFraction(_vr: Vr, _n: usize, _s: *const u64, _r: *const u64), NO_CLOCKS);
            $crate::export_fmi3!(@refuse fmi3EvaluateDiscreteStates(), "not provided (providesEvaluateDiscreteStates = false)");
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                need: *mut fmi3Boolean,
                term: *mut fmi3Boolean,
                nominals: *mut fmi3Boolean,
                values: *mut fmi3Boolean,
                defined: *mut fmi3Boolean,
                next: *mut f64,
            ) -> fmi3Status {
                e::update_discrete_states::<M>(c, need, term, nominals, values, defined, next)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                e::enter_continuous_time_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, no_prior: fmi3Boolean, event: *mut fmi3Boolean, term: *mut fmi3Boolean) -> fmi3Status {
                e::completed_integrator_step::<M>(c, no_prior, event, term)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: f64) -> fmi3Status {
                e::set_time::<M>(c, t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const f64, n: usize) -> fmi3Status {
                e::set_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut f64, n: usize) -> fmi3Status {
                e::get_state_array::<M>(c, StateArray::Derivatives, dx, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut f64, n: usize) -> fmi3Status {
                e::get_state_array::<M>(c, StateArray::EventIndicators, z, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut f64, n: usize) -> fmi3Status {
                e::get_state_array::<M>(c, StateArray::States, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut f64, n: usize) -> fmi3Status {
                e::get_state_array::<M>(c, StateArray::Nominals, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                e::get_number_of::<M>(c, false, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                e::get_number_of::<M>(c, true, n)
            }
            $crate::export_fmi3!(@refuse fmi3EnterStepMode(), "this FMU has no event mode in Co-Simulation (hasEventMode = false): it is in Step Mode from fmi3ExitInitializationMode on");
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, vr: Vr, nvr: usize, orders: *const i32, v: *mut f64, n: usize) -> fmi3Status {
                e::get_output_derivatives::<M>(c, vr, nvr, orders, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: f64,
                h: f64,
                no_prior: fmi3Boolean,
                event: *mut fmi3Boolean,
                term: *mut fmi3Boolean,
                early: *mut fmi3Boolean,
                last: *mut f64,
            ) -> fmi3Status {
                e::do_step::<M>(c, t, h, no_prior, event, term, early, last)
            }
            $crate::export_fmi3!(@refuse fmi3ActivateModelPartition(_clock: fmi3ValueReference, _t: f64), "Scheduled Execution is not supported");
        }
    };
    (@refuse $name:ident ($($arg:ident: $t:ty),*), $why:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi3Instance, $($arg: $t),*) -> fmi3Status {
            e::unsupported::<M>(c, stringify!($name), $why)
        }
    };
    (@none $ty:ident, $get:ident, $set:ident, $rust:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: fmi3Instance, vr: Vr, nvr: usize, _v: *mut $rust, _n: usize) -> fmi3Status {
            e::no_such_type::<M>(c, stringify!($get), Call::Get, vr, nvr, stringify!($ty))
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: fmi3Instance, vr: Vr, nvr: usize, _v: *const $rust, _n: usize) -> fmi3Status {
            e::no_such_type::<M>(c, stringify!($set), Call::Set, vr, nvr, stringify!($ty))
        }
    };
}
