//! A safe wrapper around one FMI 2.0 co-simulation instance (FMI 2.0.x §2.1, §4.2).
//!
//! Every method maps to one FMI function. Slice lengths are checked before the call (a
//! mismatch is an [`ImportError::LengthMismatch`], never a call); the FMU's status is returned
//! as is, so calls in the wrong state are observable. For deliberately invalid calls use
//! [`Instance::raw`] with [`Instance::functions`].

use std::ffi::{c_char, CStr, CString};
use std::sync::Arc;

use crate::ffi::{self, fmi2Boolean, fmi2Component, fmi2FMUstate, Functions};
use crate::fmu::{c_text, Shared};
use crate::{Callbacks, Fmu, ImportError, LogRecord, Status, StatusKind};

/// The largest serialized FMU state [`Instance::serialize_fmu_state`] accepts (1 GiB).
pub const MAX_SERIALIZED_STATE: usize = 1 << 30;

/// Booleans converted to and from `fmi2Boolean` in a stack buffer by
/// [`Instance::get_boolean`] and [`Instance::set_boolean`]; more take one allocation.
pub const STACK_BOOLEANS: usize = 32;

fn boolean(value: bool) -> fmi2Boolean {
    if value {
        ffi::fmi2True
    } else {
        ffi::fmi2False
    }
}

pub(crate) fn same_len(
    function: &'static str,
    argument: &'static str,
    argument_len: usize,
    reference: &'static str,
    reference_len: usize,
) -> Result<(), ImportError> {
    if argument_len == reference_len {
        Ok(())
    } else {
        Err(ImportError::LengthMismatch {
            function,
            argument,
            argument_len,
            reference,
            reference_len,
        })
    }
}

fn c_string(argument: impl FnOnce() -> String, text: &str) -> Result<CString, ImportError> {
    CString::new(text).map_err(|_| ImportError::InteriorNul {
        argument: argument(),
    })
}

impl Fmu {
    /// `fmi2Instantiate` (§2.1.5) as a co-simulation slave with the model description's GUID
    /// and [`Fmu::resource_uri`]. Messages logged during instantiation are kept.
    pub fn instantiate(
        &self,
        instance_name: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, ImportError> {
        let guid = self.shared.model_description.guid.clone();
        self.instantiate_with_guid(instance_name, &guid, visible, logging_on)
    }

    /// [`Fmu::instantiate`] with an explicit GUID (e.g. a wrong one, to test the FMU's check).
    /// A NULL result is [`ImportError::InstantiateFailed`] carrying the captured log.
    pub fn instantiate_with_guid(
        &self,
        instance_name: &str,
        guid: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, ImportError> {
        self.instantiate_as(
            ffi::fmi2CoSimulation,
            instance_name,
            guid,
            visible,
            logging_on,
        )
    }

    /// `fmi2Instantiate` (§2.1.5) as a Model Exchange instance (§3.2) with the model
    /// description's GUID; [`ImportError::NotModelExchange`] when the FMU offers none
    /// ([`Fmu::exchange_functions`]).
    pub fn instantiate_model_exchange(
        &self,
        instance_name: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, ImportError> {
        self.exchange_functions()?;
        let guid = self.shared.model_description.guid.clone();
        self.instantiate_as(
            ffi::fmi2ModelExchange,
            instance_name,
            &guid,
            visible,
            logging_on,
        )
    }

    fn instantiate_as(
        &self,
        kind: ffi::fmi2Type,
        instance_name: &str,
        guid: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, ImportError> {
        let c_name = c_string(|| "instance name".to_owned(), instance_name)?;
        let c_guid = c_string(|| "GUID".to_owned(), guid)?;
        let c_uri = c_string(|| "resource URI".to_owned(), &self.shared.resource_uri)?;
        let callbacks = Callbacks::new();
        let component = match &self.shared.fmi3 {
            // SAFETY: as below; the bridge keeps the callbacks' pointers, which outlive it.
            Some(f3) => unsafe {
                crate::fmi3::bridge::instantiate(
                    f3,
                    kind,
                    &c_name,
                    &c_guid,
                    callbacks.as_ptr(),
                    visible,
                    logging_on,
                )
            },
            // SAFETY: all strings are NUL-terminated; `callbacks` (and the store its
            // environment points to) is moved into the instance and outlives
            // fmi2FreeInstance.
            None => unsafe {
                (self.shared.functions.fmi2Instantiate)(
                    c_name.as_ptr(),
                    kind,
                    c_guid.as_ptr(),
                    c_uri.as_ptr(),
                    callbacks.as_ptr(),
                    boolean(visible),
                    boolean(logging_on),
                )
            },
        };
        if component.is_null() {
            return Err(ImportError::InstantiateFailed {
                instance_name: instance_name.to_owned(),
                guid: guid.to_owned(),
                log: callbacks.take_log(),
            });
        }
        Ok(Instance {
            component,
            callbacks,
            _arguments: [c_name, c_guid, c_uri],
            name: instance_name.to_owned(),
            model_exchange: kind == ffi::fmi2ModelExchange,
            shared: Arc::clone(&self.shared),
        })
    }
}

/// One instantiated FMU (a co-simulation slave, or a Model Exchange instance: see
/// [`Fmu::instantiate_model_exchange`]); `fmi2FreeInstance` is called on drop.
///
/// Not `Send`/`Sync`: FMI 2.0 does not require an FMU to be thread-safe.
pub struct Instance {
    component: fmi2Component,
    /// Passed to fmi2Instantiate; the FMU may keep the pointer until fmi2FreeInstance.
    callbacks: Callbacks,
    /// The strings passed to fmi2Instantiate, kept in case the FMU holds on to them.
    _arguments: [CString; 3],
    name: String,
    /// Instantiated as `fmi2ModelExchange`.
    pub(crate) model_exchange: bool,
    /// Keeps the shared library loaded; dropped after the fields above.
    shared: Arc<Shared>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("component", &self.component)
            .finish_non_exhaustive()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `component` came from fmi2Instantiate of this library and is freed once.
        unsafe { (self.shared.functions.fmi2FreeInstance)(self.component) }
    }
}

impl Instance {
    pub(crate) fn f(&self) -> &Functions {
        &self.shared.functions
    }

    /// The model description of the FMU this is an instance of.
    pub fn model_description(&self) -> &model_description::ModelDescription {
        &self.shared.model_description
    }

    /// Whether this is a Model Exchange instance.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    pub(crate) fn fmu_exchange(&self) -> Result<&ffi::ExchangeFunctions, ImportError> {
        self.shared.exchange_functions()
    }

    /// The `fmi2Component` for raw calls. It stays owned by this `Instance`.
    pub fn raw(&self) -> fmi2Component {
        self.component
    }

    /// The FMU's raw function pointers (same as [`Fmu::raw`]).
    pub fn functions(&self) -> &Functions {
        &self.shared.functions
    }

    /// The callbacks passed to `fmi2Instantiate` (its `componentEnvironment` is this
    /// instance's log store).
    pub fn callbacks(&self) -> &Callbacks {
        &self.callbacks
    }

    /// The instance name passed to `fmi2Instantiate`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU this instance belongs to.
    pub fn fmu(&self) -> Fmu {
        Fmu {
            shared: Arc::clone(&self.shared),
        }
    }

    /// A copy of every message the FMU logged for this instance so far.
    pub fn log(&self) -> Vec<LogRecord> {
        self.callbacks.log()
    }

    /// Every message logged so far; the store is emptied.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.callbacks.take_log()
    }

    /// `fmi2SetDebugLogging` (§2.1.5); an empty `categories` enables/disables all.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<Status, ImportError> {
        let owned = categories
            .iter()
            .map(|c| c_string(|| format!("log category {c:?}"), c))
            .collect::<Result<Vec<_>, _>>()?;
        let pointers: Vec<ffi::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `pointers` holds `len` valid strings that outlive the call.
        let status = unsafe {
            (self.f().fmi2SetDebugLogging)(
                self.component,
                boolean(on),
                pointers.len(),
                pointers.as_ptr(),
            )
        };
        Ok(Status::from_raw(status))
    }

    /// `fmi2SetupExperiment` (§2.1.6); `None` means "not defined".
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: plain values.
        let status = unsafe {
            (self.f().fmi2SetupExperiment)(
                self.component,
                boolean(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                boolean(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        Status::from_raw(status)
    }

    /// `fmi2EnterInitializationMode` (§2.1.6).
    pub fn enter_initialization_mode(&self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.f().fmi2EnterInitializationMode)(self.component) })
    }

    /// `fmi2ExitInitializationMode` (§2.1.6).
    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.f().fmi2ExitInitializationMode)(self.component) })
    }

    /// `fmi2Terminate` (§2.1.6).
    pub fn terminate(&self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.f().fmi2Terminate)(self.component) })
    }

    /// `fmi2Reset` (§2.1.6).
    pub fn reset(&self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.f().fmi2Reset)(self.component) })
    }

    /// `fmi2GetReal` (§2.1.7): `values[i]` receives the value of `vrs[i]`.
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Result<Status, ImportError> {
        same_len("fmi2GetReal", "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2GetReal)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2GetInteger` (§2.1.7).
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Result<Status, ImportError> {
        same_len("fmi2GetInteger", "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2GetInteger)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2GetBoolean` (§2.1.7); any non-zero `fmi2Boolean` reads as `true`. Up to
    /// [`STACK_BOOLEANS`] values go through a buffer on the stack (no allocation).
    pub fn get_boolean(&self, vrs: &[u32], values: &mut [bool]) -> Result<Status, ImportError> {
        same_len("fmi2GetBoolean", "values", values.len(), "vrs", vrs.len())?;
        let mut stack = [ffi::fmi2False; STACK_BOOLEANS];
        let mut heap = Vec::new();
        let raw: &mut [fmi2Boolean] = if values.len() <= STACK_BOOLEANS {
            &mut stack[..values.len()]
        } else {
            heap.resize(values.len(), ffi::fmi2False);
            &mut heap
        };
        for (r, &v) in raw.iter_mut().zip(values.iter()) {
            *r = boolean(v);
        }
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2GetBoolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        };
        for (value, &r) in values.iter_mut().zip(raw.iter()) {
            *value = r != ffi::fmi2False;
        }
        Ok(Status::from_raw(s))
    }

    /// `fmi2GetString` (§2.1.7). The strings are copied right away (the FMU owns them only
    /// until its next call). On a status other than OK/Warning `values` is left unchanged;
    /// a null string with OK/Warning is [`ImportError::NullPointer`].
    pub fn get_string(&self, vrs: &[u32], values: &mut [String]) -> Result<Status, ImportError> {
        same_len("fmi2GetString", "values", values.len(), "vrs", vrs.len())?;
        let mut raw: Vec<ffi::fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2GetString)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        };
        let status = Status::from_raw(s);
        if status.is_ok_or_warning() {
            if let Some(i) = raw.iter().position(|p| p.is_null()) {
                return Err(ImportError::NullPointer {
                    function: "fmi2GetString",
                    what: format!("the string of value reference {}", vrs[i]),
                });
            }
            for (value, p) in values.iter_mut().zip(raw) {
                // SAFETY: non-null, NUL-terminated and valid until the next FMU call.
                *value = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
            }
        }
        Ok(status)
    }

    /// `fmi2SetReal` (§2.1.7).
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Result<Status, ImportError> {
        same_len("fmi2SetReal", "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2SetReal)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2SetInteger` (§2.1.7).
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Result<Status, ImportError> {
        same_len("fmi2SetInteger", "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2SetInteger)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2SetBoolean` (§2.1.7), passing `fmi2True`/`fmi2False` (up to
    /// [`STACK_BOOLEANS`] values without allocating).
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> Result<Status, ImportError> {
        same_len("fmi2SetBoolean", "values", values.len(), "vrs", vrs.len())?;
        let mut stack = [ffi::fmi2False; STACK_BOOLEANS];
        let heap: Vec<fmi2Boolean>;
        let raw: &[fmi2Boolean] = if values.len() <= STACK_BOOLEANS {
            for (r, &v) in stack.iter_mut().zip(values) {
                *r = boolean(v);
            }
            &stack[..values.len()]
        } else {
            heap = values.iter().map(|&v| boolean(v)).collect();
            &heap
        };
        // SAFETY: both arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2SetBoolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_ptr())
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2SetString` (§2.1.7).
    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> Result<Status, ImportError> {
        same_len("fmi2SetString", "values", values.len(), "vrs", vrs.len())?;
        let owned = values
            .iter()
            .zip(vrs)
            .map(|(v, vr)| c_string(|| format!("the string for value reference {vr}"), v))
            .collect::<Result<Vec<_>, _>>()?;
        let raw: Vec<ffi::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: both arrays have `vrs.len()` elements; the strings outlive the call.
        let s = unsafe {
            (self.f().fmi2SetString)(self.component, vrs.as_ptr(), vrs.len(), raw.as_ptr())
        };
        Ok(Status::from_raw(s))
    }

    fn own_state(&self, state: &FmuState<'_>, function: &'static str) -> Result<(), ImportError> {
        if std::ptr::eq(state.instance, self) {
            Ok(())
        } else {
            Err(ImportError::ForeignFmuState { function })
        }
    }

    /// `fmi2GetFMUstate` into a new state (§2.1.8). Not OK/Warning is
    /// [`ImportError::CallFailed`].
    pub fn get_fmu_state(&self) -> Result<FmuState<'_>, ImportError> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `state` is a valid out-pointer holding NULL (= allocate a new state).
        let s = Status::from_raw(unsafe { (self.f().fmi2GetFMUstate)(self.component, &mut state) });
        self.new_state("fmi2GetFMUstate", s, state)
    }

    fn new_state(
        &self,
        function: &'static str,
        status: Status,
        state: fmi2FMUstate,
    ) -> Result<FmuState<'_>, ImportError> {
        // Own whatever the FMU returned, so it is freed even on failure.
        let state = FmuState {
            instance: self,
            state,
        };
        if !status.is_ok_or_warning() {
            return Err(ImportError::CallFailed { function, status });
        }
        if state.state.is_null() {
            return Err(ImportError::NullPointer {
                function,
                what: "the FMU state".to_owned(),
            });
        }
        Ok(state)
    }

    /// `fmi2GetFMUstate` overwriting an existing state of this instance (§2.1.8).
    pub fn update_fmu_state(&self, state: &mut FmuState<'_>) -> Result<Status, ImportError> {
        self.own_state(state, "fmi2GetFMUstate")?;
        // SAFETY: `state.state` is a live state of this instance.
        let s = unsafe { (self.f().fmi2GetFMUstate)(self.component, &mut state.state) };
        Ok(Status::from_raw(s))
    }

    /// `fmi2SetFMUstate` (§2.1.8).
    pub fn set_fmu_state(&self, state: &FmuState<'_>) -> Result<Status, ImportError> {
        self.own_state(state, "fmi2SetFMUstate")?;
        // SAFETY: a live state of this instance.
        Ok(Status::from_raw(unsafe {
            (self.f().fmi2SetFMUstate)(self.component, state.state)
        }))
    }

    /// `fmi2FreeFMUstate` (§2.1.8), returning its status (dropping a state also frees it).
    pub fn free_fmu_state(&self, state: FmuState<'_>) -> Result<Status, ImportError> {
        self.own_state(&state, "fmi2FreeFMUstate")?;
        let mut state = state;
        let mut raw = std::mem::replace(&mut state.state, std::ptr::null_mut());
        // SAFETY: a live state of this instance, freed once (the handle now holds NULL).
        Ok(Status::from_raw(unsafe {
            (self.f().fmi2FreeFMUstate)(self.component, &mut raw)
        }))
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate` (§2.1.8).
    pub fn serialize_fmu_state(&self, state: &FmuState<'_>) -> Result<Vec<u8>, ImportError> {
        self.own_state(state, "fmi2SerializeFMUstate")?;
        let mut size = 0usize;
        // SAFETY: a live state of this instance and a valid out-pointer.
        let s = Status::from_raw(unsafe {
            (self.f().fmi2SerializedFMUstateSize)(self.component, state.state, &mut size)
        });
        if !s.is_ok_or_warning() {
            return Err(ImportError::CallFailed {
                function: "fmi2SerializedFMUstateSize",
                status: s,
            });
        }
        if size > MAX_SERIALIZED_STATE {
            return Err(ImportError::SerializedStateTooLarge {
                size,
                limit: MAX_SERIALIZED_STATE,
            });
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has `size` writable bytes.
        let s = Status::from_raw(unsafe {
            (self.f().fmi2SerializeFMUstate)(
                self.component,
                state.state,
                bytes.as_mut_ptr().cast::<c_char>(),
                size,
            )
        });
        if !s.is_ok_or_warning() {
            return Err(ImportError::CallFailed {
                function: "fmi2SerializeFMUstate",
                status: s,
            });
        }
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state (§2.1.8).
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<FmuState<'_>, ImportError> {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` has `len` readable bytes; `state` is a valid out-pointer.
        let s = Status::from_raw(unsafe {
            (self.f().fmi2DeSerializeFMUstate)(
                self.component,
                bytes.as_ptr().cast::<c_char>(),
                bytes.len(),
                &mut state,
            )
        });
        self.new_state("fmi2DeSerializeFMUstate", s, state)
    }

    /// `fmi2GetDirectionalDerivative` (§2.1.9): `dv_unknown = J · dv_known` for the unknowns
    /// `unknowns` and knowns `knowns`.
    pub fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<Status, ImportError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        same_len(F, "dv_known", dv_known.len(), "knowns", knowns.len())?;
        same_len(
            F,
            "dv_unknown",
            dv_unknown.len(),
            "unknowns",
            unknowns.len(),
        )?;
        // SAFETY: every array has the length passed with it.
        let s = unsafe {
            (self.f().fmi2GetDirectionalDerivative)(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2SetRealInputDerivatives` (§4.2.1): `values[i]` is derivative `orders[i]` of input
    /// `vrs[i]`.
    pub fn set_real_input_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, ImportError> {
        const F: &str = "fmi2SetRealInputDerivatives";
        same_len(F, "orders", orders.len(), "vrs", vrs.len())?;
        same_len(F, "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: all arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2SetRealInputDerivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2GetRealOutputDerivatives` (§4.2.1).
    pub fn get_real_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<Status, ImportError> {
        const F: &str = "fmi2GetRealOutputDerivatives";
        same_len(F, "orders", orders.len(), "vrs", vrs.len())?;
        same_len(F, "values", values.len(), "vrs", vrs.len())?;
        // SAFETY: all arrays have `vrs.len()` elements.
        let s = unsafe {
            (self.f().fmi2GetRealOutputDerivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        };
        Ok(Status::from_raw(s))
    }

    /// `fmi2DoStep` (§4.2.2) from `current_time` over `step`.
    /// `no_set_prior`: `noSetFMUStatePriorToCurrentPoint`.
    pub fn do_step(&self, current_time: f64, step: f64, no_set_prior: bool) -> Status {
        // SAFETY: plain values.
        Status::from_raw(unsafe {
            (self.f().fmi2DoStep)(self.component, current_time, step, boolean(no_set_prior))
        })
    }

    /// `fmi2CancelStep` (§4.2.2).
    pub fn cancel_step(&self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.f().fmi2CancelStep)(self.component) })
    }

    /// `fmi2GetStatus` (§4.2.3): (call status, value). The value is meaningful only if the
    /// call status is OK/Warning; otherwise it is `Status::Unknown(-1)` unless the FMU wrote it.
    pub fn get_status(&self, kind: StatusKind) -> (Status, Status) {
        let mut value = ffi::fmi2Status(-1);
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().fmi2GetStatus)(self.component, kind.to_raw(), &mut value) };
        (Status::from_raw(s), Status::from_raw(value))
    }

    /// `fmi2GetRealStatus` (§4.2.3), e.g. [`StatusKind::LastSuccessfulTime`]. The value is NaN
    /// unless the FMU wrote it.
    pub fn get_real_status(&self, kind: StatusKind) -> (Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.f().fmi2GetRealStatus)(self.component, kind.to_raw(), &mut value) };
        (Status::from_raw(s), value)
    }

    /// `fmi2GetIntegerStatus` (§4.2.3). The value is 0 unless the FMU wrote it.
    pub fn get_integer_status(&self, kind: StatusKind) -> (Status, i32) {
        let mut value = 0;
        // SAFETY: a valid out-pointer.
        let s =
            unsafe { (self.f().fmi2GetIntegerStatus)(self.component, kind.to_raw(), &mut value) };
        (Status::from_raw(s), value)
    }

    /// `fmi2GetBooleanStatus` (§4.2.3), e.g. [`StatusKind::Terminated`]. The value is `false`
    /// unless the FMU wrote it.
    pub fn get_boolean_status(&self, kind: StatusKind) -> (Status, bool) {
        let mut value = ffi::fmi2False;
        // SAFETY: a valid out-pointer.
        let s =
            unsafe { (self.f().fmi2GetBooleanStatus)(self.component, kind.to_raw(), &mut value) };
        (Status::from_raw(s), value != ffi::fmi2False)
    }

    /// `fmi2GetStringStatus` (§4.2.3), e.g. [`StatusKind::PendingStatus`]. The value is `None`
    /// if the call status is not OK/Warning or the FMU returned NULL.
    pub fn get_string_status(&self, kind: StatusKind) -> (Status, Option<String>) {
        let mut value: ffi::fmi2String = std::ptr::null();
        // SAFETY: a valid out-pointer.
        let s = Status::from_raw(unsafe {
            (self.f().fmi2GetStringStatus)(self.component, kind.to_raw(), &mut value)
        });
        let text = (s.is_ok_or_warning() && !value.is_null())
            // SAFETY: non-null and NUL-terminated.
            .then(|| unsafe { c_text(value) });
        (s, text)
    }
}

/// An FMU state of one [`Instance`] (§2.1.8), freed with `fmi2FreeFMUstate` on drop. It
/// borrows its instance, so it cannot outlive it; passing it to another instance is an
/// [`ImportError::ForeignFmuState`].
pub struct FmuState<'a> {
    instance: &'a Instance,
    state: fmi2FMUstate,
}

impl FmuState<'_> {
    /// The raw `fmi2FMUstate`; it stays owned by this handle.
    pub fn raw(&self) -> fmi2FMUstate {
        self.state
    }
}

impl std::fmt::Debug for FmuState<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuState")
            .field("instance", &self.instance.name)
            .field("state", &self.state)
            .finish()
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        if !self.state.is_null() {
            // SAFETY: a live state of a live instance (the borrow guarantees it), freed once.
            unsafe {
                (self.instance.f().fmi2FreeFMUstate)(self.instance.component, &mut self.state)
            };
        }
    }
}
