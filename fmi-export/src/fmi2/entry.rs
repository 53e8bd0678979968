//! The C boundary: every `fmi2*` function as a generic `unsafe fn` over the model type.
//! Each one catches panics, checks the instance pointer against the live instances, checks
//! null pointers, and hands slices to [`Instance`]. The [`crate::export_fmu`] macro emits
//! the `#[no_mangle] extern "C"` stubs that call these; they are `pub` only because that
//! macro expands in the FMU crates.
//!
//! # Safety
//!
//! Every `pub unsafe fn` here relies on the FMI 2.0 caller contract, which a pointer check
//! cannot verify. The caller guarantees:
//!
//! * **Component** `c`: anything may be passed; null, freed or foreign pointers are refused
//!   with `fmi2Error` (a pointer is looked up among the live instances before it is used).
//!   No two calls on one instance run at the same time (different instances may be used
//!   from different threads).
//! * **Arrays** (`vr`, `value`, `order`, `categories`, serialized bytes): null, or valid
//!   for `n` (or `size`) elements, readable for inputs and writable for outputs, and not
//!   aliasing each other. With a length of 0 they are not read.
//! * **Strings** (`instanceName`, `GUID`, category names, string values): null, or
//!   NUL-terminated and readable up to the NUL.
//! * **Single out-pointers** (`value` of the status getters, `size`, `FMUstate*`): null, or
//!   valid for reading and writing one element. An `fmi2FMUstate` itself is checked against
//!   the states this instance handed out.
//! * **Callbacks** (`fmi2Instantiate`): `functions` is null or points to an
//!   `fmi2CallbackFunctions` whose `logger` is null or a function with the FMI signature,
//!   callable for the life of the instance.

use crate::ffi::*;
use crate::instance::{Instance, Interface, Snapshot};
use crate::logger::Logger;
use crate::machine::Call;
use crate::model::Model;
use crate::registry::Registry;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod exchange;
pub use exchange::*;

/// The live instances of every model in this library.
static LIVE: Registry = Registry::new();

/// Runs `f` on the instance behind `c`, or returns `fmi2Error` when `c` is not a live
/// instance. A panic inside is caught, logged and turned into `fmi2Error`.
unsafe fn with<M: Model>(
    c: fmi2Component,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() || !LIVE.contains(c as usize) {
        return fmi2Status::Error;
    }
    // SAFETY: `c` is a live instance created by `instantiate::<M>` (checked above); the
    // standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    guarded(inst, f)
}

/// Runs `f` on `inst`; a panic inside is caught, logged and turned into `fmi2Error`.
pub(crate) fn guarded<T: AsMut<Instance<M>>, M: Model>(
    inst: &mut T,
    f: impl FnOnce(&mut T) -> fmi2Status,
) -> fmi2Status {
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(status) => status,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            inst.as_mut().error(
                "internal error",
                &format!("a panic was caught at the FMI boundary: {what}"),
            )
        }
    }
}

/// A slice from a C array; `None` when `ptr` is null with `n > 0`.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: the caller passes `n` elements at `ptr` (FMI 2.0 calling convention).
        Some(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: as for `slice`.
        Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

pub(crate) unsafe fn string<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: FMI strings are NUL-terminated.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

pub(crate) fn null(inst: &mut Instance<impl Model>, function: &str, what: &str) -> fmi2Status {
    inst.error(function, &format!("{what} is a null pointer"))
}

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

/// `fmi2Instantiate`: checks the type, the GUID and the callbacks; NULL on refusal (logged
/// through the callback when there is one).
#[allow(non_upper_case_globals)] // fmi2Type's C names in the match
///
/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `instance_name` and `guid` are strings and `functions` the callbacks.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(|| {
        // SAFETY: a non-null `functions` points to the host's callback struct.
        let callbacks = if functions.is_null() {
            None
        } else {
            Some(unsafe { *functions })
        };
        let name = unsafe { string(instance_name) };
        let logger = Logger::new(
            callbacks.and_then(|c| c.logger),
            callbacks
                .map(|c| c.componentEnvironment)
                .unwrap_or(std::ptr::null_mut()),
            name.unwrap_or("?"),
            logging_on != fmi2False,
        );
        let refuse = |why: String| {
            logger.log(
                fmi2Status::Error,
                crate::logger::Category::Error as usize,
                "logStatusError",
                &format!("fmi2Instantiate: {why}"),
            );
            std::ptr::null_mut()
        };
        let info = M::info();
        if callbacks.is_none() {
            return std::ptr::null_mut();
        }
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return refuse("instanceName is null or empty".into());
        };
        let _ = name;
        let interface = match fmu_type {
            fmi2CoSimulation => Interface::CoSimulation,
            fmi2ModelExchange if info.model_exchange => Interface::ModelExchange,
            fmi2ModelExchange => {
                return refuse(format!(
                    "fmuType fmi2ModelExchange is not supported: {} is a co-simulation FMU only",
                    info.model_identifier
                ))
            }
            other => {
                return refuse(format!(
                    "fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        };
        let own = match crate::describe::guid(info) {
            Ok(g) => g,
            Err(e) => return refuse(format!("the model's declarations are inconsistent: {e}")),
        };
        match unsafe { string(guid) } {
            Some(g) if g == own => {}
            Some(g) => return refuse(format!("GUID {g} does not match this binary's {own}: the modelDescription.xml belongs to another build")),
            None => return refuse("GUID is null".into()),
        }
        let inst = Box::new(Instance::<M>::with_interface(logger, interface));
        let p = Box::into_raw(inst);
        LIVE.insert(p as usize);
        p as fmi2Component
    });
    made.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: frees the instance and every FMU state it handed out.
///
/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety). A second
/// free of `c` is refused like any pointer that is not live.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() || !LIVE.remove(c as usize) {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: `c` was live (now removed), created by Box::into_raw in `instantiate`.
        let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
        free_states(&inst);
        drop(inst);
    });
}

/// Frees every FMU state `inst` handed out.
pub(crate) fn free_states<M: Model>(inst: &Instance<M>) {
    for s in &inst.states {
        // SAFETY: every registered state came from Box::into_raw of a Snapshot<M>.
        drop(unsafe { Box::from_raw(*s as *mut Snapshot<M>) });
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `categories` is an array of `n` strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetDebugLogging";
        let Some(raw) = (unsafe { slice(categories, n) }) else {
            return null(inst, F, "categories");
        };
        let mut names = Vec::with_capacity(n);
        for p in raw {
            match unsafe { string(*p) } {
                Some(s) => names.push(s.to_owned()),
                None => return null(inst, F, "a category name"),
            }
        }
        inst.set_debug_logging(on != fmi2False, &names)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if inst.tracing() {
            inst.trace(&format!("fmi2SetupExperiment(toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time})"));
        }
        let tol = (tolerance_defined != fmi2False).then_some(tolerance);
        let stop = (stop_time_defined != fmi2False).then_some(stop_time);
        inst.setup_experiment(tol, start_time, stop)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.enter_initialization_mode())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.exit_initialization_mode())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.terminate())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.reset())
}

macro_rules! getter {
    ($name:ident, $method:ident, $fname:literal, $cty:ty, $rty:ty, $to_c:expr) => {
        /// # Safety
        ///
        /// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
        /// `vr` and `value` are arrays of `n`.
        pub unsafe fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            with::<M>(c, |inst| {
                let Some(vrs) = (unsafe { slice(vr, n) }) else {
                    return null(inst, $fname, "vr");
                };
                let Some(out) = (unsafe { slice_mut(value, n) }) else {
                    return null(inst, $fname, "value");
                };
                let mut tmp: Vec<$rty> = vec![Default::default(); n];
                let status = inst.$method(vrs, &mut tmp);
                if status == fmi2Status::OK {
                    for (o, v) in out.iter_mut().zip(tmp) {
                        *o = $to_c(v);
                    }
                }
                status
            })
        }
    };
}

getter!(
    get_integer,
    get_integer,
    "fmi2GetInteger",
    fmi2Integer,
    i32,
    |v| v
);
getter!(
    get_boolean,
    get_boolean,
    "fmi2GetBoolean",
    fmi2Boolean,
    bool,
    |v: bool| v as fmi2Boolean
);

/// `fmi2GetReal` writes straight into the host's array (no temporary), as it is called
/// every step.
///
/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2GetReal";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null(inst, F, "value");
        };
        inst.get_real(vrs, out)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2GetString";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(out) = (unsafe { slice_mut(value, n) }) else {
            return null(inst, F, "value");
        };
        match inst.get_string(vrs) {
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
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetReal";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(values) = (unsafe { slice(value, n) }) else {
            return null(inst, F, "value");
        };
        if inst.tracing() {
            inst.trace(&format!("fmi2SetReal(vr={vrs:?}, value={values:?})"));
        }
        inst.set_real(vrs, values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetInteger";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(values) = (unsafe { slice(value, n) }) else {
            return null(inst, F, "value");
        };
        inst.set_integer(vrs, values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetBoolean";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(values) = (unsafe { slice(value, n) }) else {
            return null(inst, F, "value");
        };
        let values: Vec<bool> = values.iter().map(|v| *v != fmi2False).collect();
        inst.set_boolean(vrs, &values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr` and
/// `value` are arrays of `n`, and each `value` a string.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetString";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(raw) = (unsafe { slice(value, n) }) else {
            return null(inst, F, "value");
        };
        let mut values = Vec::with_capacity(n);
        for p in raw {
            match unsafe { string(*p) } {
                Some(s) => values.push(s),
                None => return inst.error(F, "a string is a null pointer or not UTF-8"),
            }
        }
        inst.set_string(vrs, &values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr`,
/// `order` and `value` are arrays of `n`.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *const f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2SetRealInputDerivatives";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(orders) = (unsafe { slice(order, n) }) else {
            return null(inst, F, "order");
        };
        let Some(values) = (unsafe { slice(value, n) }) else {
            return null(inst, F, "value");
        };
        inst.set_real_input_derivatives(vrs, orders, values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `vr`,
/// `order` and `value` are arrays of `n`.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *mut f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2GetRealOutputDerivatives";
        let Some(vrs) = (unsafe { slice(vr, n) }) else {
            return null(inst, F, "vr");
        };
        let Some(orders) = (unsafe { slice(order, n) }) else {
            return null(inst, F, "order");
        };
        let Some(values) = (unsafe { slice_mut(value, n) }) else {
            return null(inst, F, "value");
        };
        inst.get_real_output_derivatives(vrs, orders, values)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `unknown` and `dv_unknown` are arrays of `n_unknown`, `known` and `dv_known` of `n_known`.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2GetDirectionalDerivative";
        let Some(unknowns) = (unsafe { slice(unknown, n_unknown) }) else {
            return null(inst, F, "vUnknown_ref");
        };
        let Some(knowns) = (unsafe { slice(known, n_known) }) else {
            return null(inst, F, "vKnown_ref");
        };
        let Some(seed) = (unsafe { slice(dv_known, n_known) }) else {
            return null(inst, F, "dvKnown");
        };
        let Some(out) = (unsafe { slice_mut(dv_unknown, n_unknown) }) else {
            return null(inst, F, "dvUnknown");
        };
        inst.get_directional_derivative(unknowns, knowns, seed, out)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if inst.tracing() {
            inst.trace(&format!(
                "fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})"
            ));
        }
        inst.do_step(t, h)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.cancel_step())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `value`
/// is an out-pointer.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if value.is_null() {
            return null(inst, "fmi2GetStatus", "value");
        }
        inst.other_status("fmi2GetStatus", kind)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `value`
/// is an out-pointer.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut f64,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if value.is_null() {
            return null(inst, "fmi2GetRealStatus", "value");
        }
        match inst.real_status(kind) {
            Ok(v) => {
                unsafe { *value = v };
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `value`
/// is an out-pointer.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if value.is_null() {
            return null(inst, "fmi2GetIntegerStatus", "value");
        }
        inst.other_status("fmi2GetIntegerStatus", kind)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `value`
/// is an out-pointer.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if value.is_null() {
            return null(inst, "fmi2GetBooleanStatus", "value");
        }
        match inst.boolean_status(kind) {
            Ok(v) => {
                unsafe { *value = v as fmi2Boolean };
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `value`
/// is an out-pointer.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if value.is_null() {
            return null(inst, "fmi2GetStringStatus", "value");
        }
        inst.other_status("fmi2GetStringStatus", kind)
    })
}

/// Stores `snapshot` in `*state`: a new allocation when `*state` is NULL, else in place
/// (FMI 2.0 §2.1.8); a pointer this instance did not hand out is refused.
fn store_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: *mut fmi2FMUstate,
    snapshot: Snapshot<M>,
) -> fmi2Status {
    // SAFETY: `state` was checked non-null by the caller.
    let current = unsafe { *state };
    if current.is_null() {
        let p = Box::into_raw(Box::new(snapshot));
        inst.states.insert(p as usize);
        unsafe { *state = p as fmi2FMUstate };
        fmi2Status::OK
    } else if inst.states.contains(&(current as usize)) {
        // SAFETY: registered pointers are live Box<Snapshot<M>> allocations.
        unsafe { *(current as *mut Snapshot<M>) = snapshot };
        fmi2Status::OK
    } else {
        inst.error(
            function,
            "*FMUstate is neither NULL nor a state of this instance",
        )
    }
}

fn own_state<'a, M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: fmi2FMUstate,
) -> Result<&'a Snapshot<M>, fmi2Status> {
    if state.is_null() {
        return Err(null(inst, function, "FMUstate"));
    }
    if !inst.states.contains(&(state as usize)) {
        return Err(inst.error(
            function,
            "FMUstate is not a state of this instance (or was freed)",
        ));
    }
    // SAFETY: registered pointers are live Box<Snapshot<M>> allocations.
    Ok(unsafe { &*(state as *const Snapshot<M>) })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `state`
/// is an out-pointer.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        get_fmu_state_on(inst, "fmi2GetFMUstate", state)
    })
}

/// The body of `fmi2GetFMUstate` for either version's front end (`function`: the name in messages).
///
/// # Safety
///
/// As for `get_fmu_state`.
pub(crate) unsafe fn get_fmu_state_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::GetFmuState, function) {
        return s;
    }
    if state.is_null() {
        return null(inst, function, "FMUstate");
    }
    let snapshot = inst.snapshot();
    store_state(inst, function, state, snapshot)
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        set_fmu_state_on(inst, "fmi2SetFMUstate", state)
    })
}

/// The body of `fmi2SetFMUstate` for either version's front end (`function`: the function's name).
///
/// # Safety
///
/// As for `set_fmu_state`.
pub(crate) unsafe fn set_fmu_state_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: fmi2FMUstate,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::SetFmuState, function) {
        return s;
    }
    match own_state(inst, function, state) {
        Ok(s) => {
            let s = s.clone();
            inst.restore(&s);
            fmi2Status::OK
        }
        Err(s) => s,
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `state`
/// is an out-pointer.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        free_fmu_state_on(inst, "fmi2FreeFMUstate", state)
    })
}

/// The body of `fmi2FreeFMUstate` for either version's front end (`function`: the function's name).
///
/// # Safety
///
/// As for `free_fmu_state`.
pub(crate) unsafe fn free_fmu_state_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::FreeFmuState, function) {
        return s;
    }
    if state.is_null() {
        return null(inst, function, "FMUstate");
    }
    let p = unsafe { *state };
    if p.is_null() {
        return fmi2Status::OK;
    }
    if !inst.states.remove(&(p as usize)) {
        return inst.error(
            function,
            "FMUstate is not a state of this instance (or was freed)",
        );
    }
    // SAFETY: it was registered, so it is a Box<Snapshot<M>> we allocated.
    drop(unsafe { Box::from_raw(p as *mut Snapshot<M>) });
    unsafe { *state = std::ptr::null_mut() };
    fmi2Status::OK
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `size`
/// is an out-pointer.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        serialized_fmu_state_size_on(inst, "fmi2SerializedFMUstateSize", state, size)
    })
}

/// The body of `fmi2SerializedFMUstateSize` for either version's front end (`function`: the function's name).
///
/// # Safety
///
/// As for `serialized_fmu_state_size`.
pub(crate) unsafe fn serialized_fmu_state_size_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::SerializeFmuState, function) {
        return s;
    }
    if size.is_null() {
        return null(inst, function, "size");
    }
    match own_state(inst, function, state) {
        Ok(s) => {
            let n = inst.serialize(s).len();
            unsafe { *size = n };
            fmi2Status::OK
        }
        Err(s) => s,
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `bytes`
/// is an array of `size`.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        serialize_fmu_state_on(inst, "fmi2SerializeFMUstate", state, bytes, size)
    })
}

/// The body of `fmi2SerializeFMUstate` for either version's front end (`function`: the function's name).
///
/// # Safety
///
/// As for `serialize_fmu_state`.
pub(crate) unsafe fn serialize_fmu_state_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::SerializeFmuState, function) {
        return s;
    }
    let data = match own_state(inst, function, state) {
        Ok(s) => inst.serialize(s),
        Err(s) => return s,
    };
    if size < data.len() {
        return inst.error(
            function,
            &format!(
                "size {size} is smaller than the serialized state ({} bytes)",
                data.len()
            ),
        );
    }
    let Some(out) = (unsafe { slice_mut(bytes as *mut u8, data.len()) }) else {
        return null(inst, function, "serializedState");
    };
    out.copy_from_slice(&data);
    fmi2Status::OK
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `bytes`
/// is an array of `size` and `state` an out-pointer.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with::<M>(c, |inst| unsafe {
        deserialize_fmu_state_on(inst, "fmi2DeSerializeFMUstate", bytes, size, state)
    })
}

/// The body of `fmi2DeSerializeFMUstate` for either version's front end (`function`: the function's name).
///
/// # Safety
///
/// As for `deserialize_fmu_state`.
pub(crate) unsafe fn deserialize_fmu_state_on<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    if let Err(s) = inst.guard(Call::SerializeFmuState, function) {
        return s;
    }
    if state.is_null() {
        return null(inst, function, "FMUstate");
    }
    let Some(data) = (unsafe { slice(bytes as *const u8, size) }) else {
        return null(inst, function, "serializedState");
    };
    match inst.deserialize(data) {
        Ok(snapshot) => store_state(inst, function, state, snapshot),
        Err(message) => inst.error(function, &message),
    }
}
