//! The Model Exchange entry points (FMI 2.0 §3.2): pointers checked as in the parent module,
//! then the instance's [`Instance`] methods of its Model Exchange face.

use super::{null, slice, slice_mut, with};
use crate::ffi::*;
use crate::instance::Instance;
use crate::model::Model;

/// A model-exchange array call: `ptr` must be valid for `n` (a null pointer is refused unless
/// `n` is 0), then `f` runs on the slice.
unsafe fn with_out<M: Model>(
    c: fmi2Component,
    function: &'static str,
    what: &'static str,
    ptr: *mut f64,
    n: usize,
    f: impl FnOnce(&mut Instance<M>, &mut [f64]) -> fmi2Status,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if inst.tracing() {
            inst.trace(&format!("{function}(n = {n})"));
        }
        let Some(out) = (unsafe { slice_mut(ptr, n) }) else {
            return null(inst, function, what);
        };
        f(inst, out)
    })
}

/// Writes `value` through a non-null out-pointer.
unsafe fn put(ptr: *mut fmi2Boolean, value: bool) {
    if !ptr.is_null() {
        unsafe { *ptr = if value { fmi2True } else { fmi2False } };
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn set_time<M: Model>(c: fmi2Component, time: f64) -> fmi2Status {
    with::<M>(c, |inst| inst.set_time(time))
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `x` is an
/// array of `nx`.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const f64,
    nx: usize,
) -> fmi2Status {
    with::<M>(c, |inst| {
        let Some(x) = (unsafe { slice(x, nx) }) else {
            return null(inst, "fmi2SetContinuousStates", "x");
        };
        inst.set_continuous_states(x)
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `derivatives` is an array of `nx`.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    derivatives: *mut f64,
    nx: usize,
) -> fmi2Status {
    let f = "fmi2GetDerivatives";
    unsafe {
        with_out::<M>(c, f, "derivatives", derivatives, nx, |i, d| {
            i.get_derivatives(d)
        })
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `indicators` is an array of `ni`.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    indicators: *mut f64,
    ni: usize,
) -> fmi2Status {
    let f = "fmi2GetEventIndicators";
    unsafe {
        with_out::<M>(c, f, "eventIndicators", indicators, ni, |i, z| {
            i.get_event_indicators(z)
        })
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety); `x` is an
/// array of `nx`.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    let f = "fmi2GetContinuousStates";
    unsafe { with_out::<M>(c, f, "x", x, nx, |i, x| i.get_continuous_states(x)) }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `x_nominal` is an array of `nx`.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut f64,
    nx: usize,
) -> fmi2Status {
    let f = "fmi2GetNominalsOfContinuousStates";
    unsafe {
        with_out::<M>(c, f, "x_nominal", x_nominal, nx, |i, x| {
            i.get_nominals_of_continuous_states(x)
        })
    }
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.enter_event_mode())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `info` is an out-pointer to an `fmi2EventInfo`.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    with::<M>(c, |inst| {
        if info.is_null() {
            return null(inst, "fmi2NewDiscreteStates", "fmi2eventInfo");
        }
        match inst.new_discrete_states() {
            Ok(update) => {
                let b = |v: bool| if v { fmi2True } else { fmi2False };
                // SAFETY: non-null, and valid for one fmi2EventInfo by the caller contract.
                unsafe {
                    *info = fmi2EventInfo {
                        newDiscreteStatesNeeded: fmi2False,
                        terminateSimulation: fmi2False,
                        nominalsOfContinuousStatesChanged: fmi2False,
                        valuesOfContinuousStatesChanged: b(
                            update.values_of_continuous_states_changed
                        ),
                        nextEventTimeDefined: b(update.next_event_time.is_some()),
                        nextEventTime: update.next_event_time.unwrap_or(0.0),
                    }
                };
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety).
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, |inst| inst.enter_continuous_time_mode())
}

/// # Safety
///
/// The FMI 2.0 caller contract in the [module documentation](crate::entry#safety);
/// `enter_event_mode` and `terminate_simulation` are out-pointers.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, |inst| {
        const F: &str = "fmi2CompletedIntegratorStep";
        if enter_event_mode.is_null() {
            return null(inst, F, "enterEventMode");
        }
        if terminate_simulation.is_null() {
            return null(inst, F, "terminateSimulation");
        }
        match inst.completed_integrator_step() {
            Ok((event, terminate)) => {
                unsafe {
                    put(enter_event_mode, event);
                    put(terminate_simulation, terminate);
                }
                fmi2Status::OK
            }
            Err(s) => s,
        }
    })
}
