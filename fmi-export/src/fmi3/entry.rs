//! The FMI 3.0 C boundary: every `fmi3*` function as a generic `unsafe fn` over the model
//! type, as [`crate::entry`] is for FMI 2.0: panics caught, the instance pointer checked
//! against the live FMI 3.0 instances (an FMI 2.0 instance is not one), null pointers refused,
//! slices handed to [`Instance3`]. Every message names the FMI 3.0 function called.
//!
//! # Safety
//!
//! The FMI 3.0 caller contract, as in [`crate::entry#safety`]: arrays valid for the lengths
//! given (`nValueReferences`, `nValues`, …), strings NUL-terminated, out-pointers null or
//! valid for one element, no concurrent calls on one instance.

use super::ffi::*;
use super::instance::Instance3;
use super::layout::{Layout, Type3};
use crate::entry::{guarded, null, slice, slice_mut, string};
use crate::ffi::fmi2Status;
use crate::instance::Interface;
use crate::logger::{Callback, Logger};
use crate::machine::Call;
use crate::model::Model;
use crate::registry::Registry;
use std::ffi::{c_char, CStr};
use std::panic::catch_unwind;

/// The live FMI 3.0 instances (as `entry::LIVE` for FMI 2.0).
static LIVE3: Registry = Registry::new();

pub const VERSION3: &CStr = c"3.0";

pub fn get_version() -> *const c_char {
    VERSION3.as_ptr()
}

/// Runs `f` on the FMI 3.0 instance behind `c` with `function` named in its messages.
unsafe fn with3<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    f: impl FnOnce(&mut Instance3<M>) -> fmi2Status,
) -> fmi3Status {
    if c.is_null() || !LIVE3.contains(c as usize) {
        return fmi3Status::Error;
    }
    // SAFETY: `c` is a live instance made by `instantiate::<M>` (checked above).
    let inst = unsafe { &mut *(c as *mut Instance3<M>) };
    inst.inner.calling = Some(function);
    let status = guarded(inst, f);
    inst.inner.calling = None;
    status.into()
}

fn flag(b: fmi3Boolean) -> bool {
    b != FMI3_FALSE
}

/// Writes `value` through a checked out-pointer.
unsafe fn put<T>(p: *mut T, value: T) {
    // SAFETY: the callers check `p` for null first.
    unsafe { *p = value };
}

/// The common part of the three instantiate functions: the logger, the name and token
/// checks; `Err` has been logged.
unsafe fn instance<M: Model>(
    function: &str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> Result<Instance3<M>, ()> {
    let name = unsafe { string(instance_name) };
    let logger = Logger::with_callback(
        Callback::Fmi3(log),
        environment,
        name.unwrap_or("?"),
        flag(logging_on),
    );
    let refuse = |why: String| {
        logger.log(
            fmi2Status::Error,
            crate::logger::Category::Error as usize,
            "logStatusError",
            &format!("{function}: {why}"),
        );
        Err(())
    };
    let info = M::info();
    if name.is_none_or(|n| n.trim().is_empty()) {
        return refuse("instanceName is null or blank".into());
    }
    if interface == Interface::ModelExchange && !info.model_exchange {
        return refuse(format!(
            "{} is a co-simulation FMU only",
            info.model_identifier
        ));
    }
    let own = match super::describe::instantiation_token(info) {
        Ok(t) => t,
        Err(e) => return refuse(format!("the model's declarations are inconsistent: {e}")),
    };
    match unsafe { string(token) } {
        Some(t) if t == own => {}
        Some(t) => return refuse(format!("instantiationToken {t} does not match this binary's {own}: the modelDescription.xml belongs to another build")),
        None => return refuse("instantiationToken is null".into()),
    }
    let layout = match Layout::of(info) {
        Ok(l) => l,
        Err(e) => return refuse(e),
    };
    Ok(Instance3::new(logger, interface, layout))
}

fn register<M: Model>(inst: Instance3<M>) -> fmi3Instance {
    let p = Box::into_raw(Box::new(inst));
    LIVE3.insert(p as usize);
    p as fmi3Instance
}

/// `fmi3InstantiateModelExchange`; NULL on refusal (logged).
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn instantiate_model_exchange<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateModelExchange";
    catch_unwind(|| {
        let made = unsafe {
            instance::<M>(
                F,
                Interface::ModelExchange,
                instance_name,
                token,
                logging_on,
                environment,
                log,
            )
        };
        made.map_or(std::ptr::null_mut(), register)
    })
    .unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateCoSimulation`: without event mode (`hasEventMode` is false, so
/// `eventModeUsed` must be false, FMI 3.0 §4.3.1) and without intermediate update (no
/// required intermediate variables); `earlyReturnAllowed` is accepted (the FMU never
/// returns early). NULL on refusal (logged).
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    catch_unwind(|| {
        let made = unsafe {
            instance::<M>(
                F,
                Interface::CoSimulation,
                instance_name,
                token,
                logging_on,
                environment,
                log,
            )
        };
        let Ok(inst) = made else {
            return std::ptr::null_mut();
        };
        let why = if flag(event_mode_used) {
            Some("eventModeUsed = true, but this FMU has no event mode in Co-Simulation (hasEventMode = false): it never has events to report")
        } else if n_required > 0 {
            Some("requiredIntermediateVariables given, but this FMU provides no intermediate update (providesIntermediateUpdate = false)")
        } else {
            None
        };
        match why {
            Some(why) => {
                inst.inner.logger.log(
                    fmi2Status::Error,
                    crate::logger::Category::Error as usize,
                    "logStatusError",
                    &format!("{F}: {why}"),
                );
                std::ptr::null_mut()
            }
            None => register(inst),
        }
    })
    .unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateScheduledExecution`: not supported (logged, NULL).
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(|| {
        let name = unsafe { string(instance_name) }.unwrap_or("?");
        Logger::with_callback(Callback::Fmi3(log), environment, name, true).log(
            fmi2Status::Error,
            crate::logger::Category::Error as usize,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: Scheduled Execution is not supported by this FMU (it declares Model Exchange and Co-Simulation)",
        );
    });
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`: the instance and every FMU state it handed out.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    if c.is_null() || !LIVE3.remove(c as usize) {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: `c` was live (now removed), made by Box::into_raw in `register`.
        let inst = unsafe { Box::from_raw(c as *mut Instance3<M>) };
        crate::entry::free_states(&inst.inner);
        drop(inst);
    });
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    with3::<M>(c, "fmi3SetDebugLogging", |i| {
        let inst = &mut i.inner;
        let Some(raw) = (unsafe { slice(categories, n) }) else {
            return null(inst, "", "categories");
        };
        let mut names = Vec::with_capacity(n);
        for p in raw {
            match unsafe { string(*p) } {
                Some(s) => names.push(s.to_owned()),
                None => return null(inst, "", "a category name"),
            }
        }
        inst.set_debug_logging(flag(on), &names)
    })
}

/// `fmi3EnterInitializationMode`: FMI 2.0's fmi2SetupExperiment and
/// fmi2EnterInitializationMode in one.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi3Boolean,
    stop_time: f64,
) -> fmi3Status {
    with3::<M>(c, "fmi3EnterInitializationMode", |i| {
        let inst = &mut i.inner;
        if let Err(s) = inst.guard(Call::EnterInitializationMode, "") {
            return s;
        }
        let tol = flag(tolerance_defined).then_some(tolerance);
        let stop = flag(stop_time_defined).then_some(stop_time);
        match inst.setup_experiment(tol, start_time, stop) {
            fmi2Status::OK => inst.enter_initialization_mode(),
            s => s,
        }
    })
}

macro_rules! simple {
    ($(#[$doc:meta])* $name:ident, $fname:literal, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        ///
        /// The FMI 3.0 caller contract ([module documentation](self)).
        pub unsafe fn $name<M: Model>(c: fmi3Instance) -> fmi3Status {
            with3::<M>(c, $fname, |i| i.inner.$method())
        }
    };
}

simple!(
    exit_initialization_mode,
    "fmi3ExitInitializationMode",
    exit_initialization_mode
);
simple!(enter_event_mode, "fmi3EnterEventMode", enter_event_mode);
simple!(terminate, "fmi3Terminate", terminate);
simple!(reset, "fmi3Reset", reset);
simple!(
    enter_continuous_time_mode,
    "fmi3EnterContinuousTimeMode",
    enter_continuous_time_mode
);

/// A function this FMU does not provide: fmi3Error with the reason.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn unsupported<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    why: &'static str,
) -> fmi3Status {
    with3::<M>(c, function, |i| i.error(function, why))
}

/// Checked slices of a get or set: value references and values.
macro_rules! arrays {
    ($inst:expr, $vr:expr, $nvr:expr, $values:expr, $n:expr, $slice:ident) => {{
        let Some(vrs) = (unsafe { slice($vr, $nvr) }) else {
            return null(&mut $inst.inner, "", "valueReferences");
        };
        let Some(values) = (unsafe { $slice($values, $n) }) else {
            return null(&mut $inst.inner, "", "values");
        };
        (vrs, values)
    }};
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut f64,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3GetFloat64", |i| {
        let (vrs, values) = arrays!(i, vr, nvr, values, n, slice_mut);
        i.get_float64("fmi3GetFloat64", vrs, values)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const f64,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SetFloat64", |i| {
        let (vrs, values) = arrays!(i, vr, nvr, values, n, slice);
        if i.inner.tracing() {
            i.inner.trace(&format!(
                "fmi3SetFloat64(valueReferences={vrs:?}, values={values:?})"
            ));
        }
        i.set_float64("fmi3SetFloat64", vrs, values)
    })
}

/// `fmi3GetInt32` (Integer variables) or `fmi3GetInt64` (Enumerations), by `ty`.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_integer<M: Model, T: Copy + TryFrom<i32> + Default>(
    c: fmi3Instance,
    function: &'static str,
    ty: Type3,
    vr: *const u32,
    nvr: usize,
    values: *mut T,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, function, |i| {
        let (vrs, out) = arrays!(i, vr, nvr, values, n, slice_mut);
        let mut tmp = vec![0i32; n];
        let status = i.get_integer(function, ty, vrs, &mut tmp);
        if status == fmi2Status::OK {
            for (o, v) in out.iter_mut().zip(tmp) {
                *o = T::try_from(v).unwrap_or_default();
            }
        }
        status
    })
}

/// `fmi3SetInt32` or `fmi3SetInt64` (a value beyond the 32 bits the model keeps is refused).
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_integer<M: Model, T: Copy + Into<i64>>(
    c: fmi3Instance,
    function: &'static str,
    ty: Type3,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, function, |i| {
        let (vrs, values) = arrays!(i, vr, nvr, values, n, slice);
        let mut tmp = Vec::with_capacity(n);
        for v in values {
            let v: i64 = (*v).into();
            match i32::try_from(v) {
                Ok(v) => tmp.push(v),
                Err(_) => return i.error(function, &format!("value {v} is out of range")),
            }
        }
        i.set_integer(function, ty, vrs, &tmp)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut fmi3Boolean,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3GetBoolean", |i| {
        let (vrs, out) = arrays!(i, vr, nvr, values, n, slice_mut);
        let mut tmp = vec![false; n];
        let status = i.get_boolean("fmi3GetBoolean", vrs, &mut tmp);
        if status == fmi2Status::OK {
            for (o, v) in out.iter_mut().zip(tmp) {
                *o = u8::from(v);
            }
        }
        status
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const fmi3Boolean,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SetBoolean", |i| {
        let (vrs, values) = arrays!(i, vr, nvr, values, n, slice);
        let values: Vec<bool> = values.iter().map(|b| flag(*b)).collect();
        i.set_boolean("fmi3SetBoolean", vrs, &values)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_string<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut fmi3String,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3GetString", |i| {
        let (vrs, out) = arrays!(i, vr, nvr, values, n, slice_mut);
        match i.get_string("fmi3GetString", vrs, n) {
            Ok(strings) => {
                for (o, s) in out.iter_mut().zip(strings) {
                    *o = s.as_ptr();
                }
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const fmi3String,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SetString", |i| {
        let (vrs, raw) = arrays!(i, vr, nvr, values, n, slice);
        let mut strings = Vec::with_capacity(n);
        for p in raw {
            match unsafe { string(*p) } {
                Some(s) => strings.push(s),
                None => return i.error("", "a string is a null pointer or not UTF-8"),
            }
        }
        i.set_string("fmi3SetString", vrs, &strings)
    })
}

/// A get or set of a type no variable has.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn no_such_type<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    call: Call,
    vr: *const u32,
    nvr: usize,
    type_name: &'static str,
) -> fmi3Status {
    with3::<M>(c, function, |i| {
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(&mut i.inner, "", "valueReferences");
        };
        i.no_such_type(function, call, vrs, type_name)
    })
}

// ---- FMU state: FMI 2.0's bodies ------------------------------------------------------------

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    with3::<M>(c, "fmi3GetFMUState", |i| unsafe {
        crate::entry::get_fmu_state_on(&mut i.inner, "", state)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    with3::<M>(c, "fmi3SetFMUState", |i| unsafe {
        crate::entry::set_fmu_state_on(&mut i.inner, "", state)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    with3::<M>(c, "fmi3FreeFMUState", |i| unsafe {
        crate::entry::free_fmu_state_on(&mut i.inner, "", state)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SerializedFMUStateSize", |i| unsafe {
        crate::entry::serialized_fmu_state_size_on(&mut i.inner, "", state, size)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SerializeFMUState", |i| unsafe {
        crate::entry::serialize_fmu_state_on(&mut i.inner, "", state, bytes as *mut c_char, size)
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    with3::<M>(c, "fmi3DeserializeFMUState", |i| unsafe {
        crate::entry::deserialize_fmu_state_on(
            &mut i.inner,
            "",
            bytes as *const c_char,
            size,
            state,
        )
    })
}

// ---- partial derivatives ----------------------------------------------------------------

/// `fmi3GetDirectionalDerivative` (`adjoint` false) or `fmi3GetAdjointDerivative`.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
#[allow(clippy::too_many_arguments)]
pub unsafe fn partial_derivative<M: Model>(
    c: fmi3Instance,
    adjoint: bool,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    let function = if adjoint {
        "fmi3GetAdjointDerivative"
    } else {
        "fmi3GetDirectionalDerivative"
    };
    with3::<M>(c, function, |i| {
        let inst = &mut i.inner;
        let Some(unknowns) = (unsafe { slice(unknowns, n_unknowns) }) else {
            return null(inst, "", "unknowns");
        };
        let Some(knowns) = (unsafe { slice(knowns, n_knowns) }) else {
            return null(inst, "", "knowns");
        };
        let Some(seed) = (unsafe { slice(seed, n_seed) }) else {
            return null(inst, "", "seed");
        };
        let Some(out) = (unsafe { slice_mut(sensitivity, n_sensitivity) }) else {
            return null(inst, "", "sensitivity");
        };
        if adjoint {
            i.adjoint(function, unknowns, knowns, seed, out)
        } else {
            i.directional(function, unknowns, knowns, seed, out)
        }
    })
}

// ---- events -----------------------------------------------------------------------------

/// `fmi3UpdateDiscreteStates`: the event iteration converges in one call and never asks to
/// terminate.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    need_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_time_defined: *mut fmi3Boolean,
    next_time: *mut f64,
) -> fmi3Status {
    with3::<M>(c, "fmi3UpdateDiscreteStates", |i| {
        let inst = &mut i.inner;
        for (p, what) in [
            (need_update, "discreteStatesNeedUpdate"),
            (terminate, "terminateSimulation"),
            (nominals_changed, "nominalsOfContinuousStatesChanged"),
            (values_changed, "valuesOfContinuousStatesChanged"),
            (next_time_defined, "nextEventTimeDefined"),
        ] {
            if p.is_null() {
                return null(inst, "", what);
            }
        }
        if next_time.is_null() {
            return null(inst, "", "nextEventTime");
        }
        match inst.new_discrete_states() {
            Ok(update) => {
                unsafe {
                    put(need_update, FMI3_FALSE);
                    put(terminate, FMI3_FALSE);
                    put(nominals_changed, FMI3_FALSE);
                    put(
                        values_changed,
                        u8::from(update.values_of_continuous_states_changed),
                    );
                    put(
                        next_time_defined,
                        u8::from(update.next_event_time.is_some()),
                    );
                    put(next_time, update.next_event_time.unwrap_or(0.0));
                }
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

// ---- Model Exchange ---------------------------------------------------------------------

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    with3::<M>(c, "fmi3CompletedIntegratorStep", |i| {
        let inst = &mut i.inner;
        if enter_event_mode.is_null() {
            return null(inst, "", "enterEventMode");
        }
        if terminate.is_null() {
            return null(inst, "", "terminateSimulation");
        }
        match inst.completed_integrator_step() {
            Ok((event, stop)) => {
                unsafe {
                    put(enter_event_mode, u8::from(event));
                    put(terminate, u8::from(stop));
                }
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_time<M: Model>(c: fmi3Instance, time: f64) -> fmi3Status {
    with3::<M>(c, "fmi3SetTime", |i| i.inner.set_time(time))
}

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi3Instance,
    x: *const f64,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3SetContinuousStates", |i| {
        let Some(x) = (unsafe { slice(x, n) }) else {
            return null(&mut i.inner, "", "continuousStates");
        };
        i.set_continuous_states(x)
    })
}

/// The four getters of a state-sized (or indicator-sized) array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateArray {
    States,
    Derivatives,
    Nominals,
    EventIndicators,
}

/// `fmi3GetContinuousStates`, `fmi3GetContinuousStateDerivatives`,
/// `fmi3GetNominalsOfContinuousStates`, `fmi3GetEventIndicators`.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_state_array<M: Model>(
    c: fmi3Instance,
    which: StateArray,
    out: *mut f64,
    n: usize,
) -> fmi3Status {
    let function = match which {
        StateArray::States => "fmi3GetContinuousStates",
        StateArray::Derivatives => "fmi3GetContinuousStateDerivatives",
        StateArray::Nominals => "fmi3GetNominalsOfContinuousStates",
        StateArray::EventIndicators => "fmi3GetEventIndicators",
    };
    with3::<M>(c, function, |i| {
        let Some(out) = (unsafe { slice_mut(out, n) }) else {
            return null(&mut i.inner, "", "the array");
        };
        match which {
            StateArray::States => i.get_continuous_states(out),
            StateArray::Derivatives => i.get_derivatives(out),
            StateArray::Nominals => i.get_nominals(out),
            StateArray::EventIndicators => i.inner.get_event_indicators(out),
        }
    })
}

/// `fmi3GetNumberOfContinuousStates` (`states`) or `fmi3GetNumberOfEventIndicators`.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_number_of<M: Model>(c: fmi3Instance, states: bool, n: *mut usize) -> fmi3Status {
    let function = if states {
        "fmi3GetNumberOfContinuousStates"
    } else {
        "fmi3GetNumberOfEventIndicators"
    };
    with3::<M>(c, function, |i| {
        if n.is_null() {
            return null(&mut i.inner, "", "the count");
        }
        let info = M::info();
        let count = if states {
            info.state_references().count()
        } else {
            info.event_indicators
        };
        unsafe { put(n, count) };
        fmi2Status::OK
    })
}

// ---- Co-Simulation ----------------------------------------------------------------------

/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
pub unsafe fn get_output_derivatives<M: Model>(
    c: fmi3Instance,
    vr: *const u32,
    nvr: usize,
    orders: *const i32,
    values: *mut f64,
    n: usize,
) -> fmi3Status {
    with3::<M>(c, "fmi3GetOutputDerivatives", |i| {
        let (vrs, values) = arrays!(i, vr, nvr, values, n, slice_mut);
        let Some(orders) = (unsafe { slice(orders, nvr) }) else {
            return null(&mut i.inner, "", "orders");
        };
        i.output_derivatives("fmi3GetOutputDerivatives", vrs, orders, values)
    })
}

/// `fmi3DoStep`: never an event (no event mode) nor an early return.
///
/// # Safety
///
/// The FMI 3.0 caller contract ([module documentation](self)).
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: f64,
    h: f64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut f64,
) -> fmi3Status {
    with3::<M>(c, "fmi3DoStep", |i| {
        for (p, what) in [
            (event_handling_needed, "eventHandlingNeeded"),
            (terminate, "terminateSimulation"),
            (early_return, "earlyReturn"),
        ] {
            if p.is_null() {
                return null(&mut i.inner, "", what);
            }
        }
        if last_successful_time.is_null() {
            return null(&mut i.inner, "", "lastSuccessfulTime");
        }
        if i.inner.tracing() {
            i.inner.trace(&format!(
                "fmi3DoStep(currentCommunicationPoint={t}, communicationStepSize={h})"
            ));
        }
        let (status, failed, last) = i.do_step(t, h);
        unsafe {
            put(event_handling_needed, FMI3_FALSE);
            put(terminate, u8::from(failed));
            put(early_return, FMI3_FALSE);
            put(last_successful_time, last);
        }
        status
    })
}
