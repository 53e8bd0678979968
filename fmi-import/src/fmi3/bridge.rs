//! FMI 2.0 functions, written in Rust, that drive an FMI 3.0 FMU: the `fmi2Component` they
//! take is a [`Bridge`] holding the `fmi3Instance`, the FMU's `fmi3*` functions and the
//! flattened view of its variables. Each call maps to the FMI 3.0 function of the same
//! meaning (§ of FMI 3.0 in the comments); an element set of an array sends the whole array
//! (FMI 3.0 sets arrays whole), completed from the values set before (or the start values).
//!
//! Every function catches panics (returning fmi2Error) and checks its pointers.

#![allow(non_upper_case_globals)]

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use super::flat::{Access, Element, Flat};
use super::{Exchange3, Functions3};
use crate::ffi::*;

const OK: fmi2Status = fmi2OK;

/// One FMI 3.0 instance seen as an FMI 2.0 component.
pub(crate) struct Bridge {
    f: Functions3,
    me: Option<Exchange3>,
    flat: Arc<Flat>,
    instance: *mut c_void,
    logger: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    name: CString,
    /// fmi2SetupExperiment's arguments, passed on by fmi3EnterInitializationMode.
    experiment: Cell<(bool, f64, f64, bool, f64)>,
    last_successful_time: Cell<f64>,
    terminated: Cell<bool>,
    /// The last values set of every Float64 array (an element set sends the whole array).
    arrays: RefCell<HashMap<u32, Vec<f64>>>,
    /// The hexadecimal text of the Binary values fmi2GetString returned last.
    texts: RefCell<Vec<CString>>,
}

impl Bridge {
    fn log(&self, status: fmi2Status, message: &str) {
        let Some(logger) = self.logger else {
            return;
        };
        let category = if status >= fmi2Error {
            c"logStatusError"
        } else {
            c"logStatusWarning"
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer's logger with "%s" and one string argument.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            )
        };
    }

    fn refuse(&self, function: &str, message: &str) -> fmi2Status {
        self.log(
            fmi2Error,
            &format!("{function} (FMI 3.0 bridge): {message}"),
        );
        fmi2Error
    }

    /// The elements of flattened value references, each of an accepted access.
    fn elements(
        &self,
        function: &str,
        vrs: &[u32],
        accept: impl Fn(Access) -> bool,
    ) -> Result<Vec<Element>, fmi2Status> {
        vrs.iter()
            .map(|vr| match self.flat.elements.get(*vr as usize) {
                Some(e) if accept(e.access) => Ok(*e),
                Some(e) => Err(self.refuse(
                    function,
                    &format!("value reference {vr} is a {:?} variable", e.access),
                )),
                None => {
                    Err(self.refuse(function, &format!("no variable has value reference {vr}")))
                }
            })
            .collect()
    }
}

/// The distinct FMI 3.0 variables of `elements`, in first-seen order, with their sizes.
fn variables(elements: &[Element]) -> (Vec<u32>, usize) {
    let mut vrs: Vec<u32> = Vec::new();
    let mut total = 0;
    for e in elements {
        if !vrs.contains(&e.vr3) {
            vrs.push(e.vr3);
            total += e.size;
        }
    }
    (vrs, total)
}

/// Offset of each FMI 3.0 variable's values in a call over `vrs`.
fn offsets(vrs: &[u32], elements: &[Element]) -> HashMap<u32, usize> {
    let mut at = 0;
    let mut out = HashMap::new();
    for vr in vrs {
        if let Some(e) = elements.iter().find(|e| e.vr3 == *vr) {
            out.insert(*vr, at);
            at += e.size;
        }
    }
    out
}

/// Runs `f` on the bridge behind `c`; a panic becomes fmi2Error.
unsafe fn with(c: fmi2Component, f: impl FnOnce(&Bridge) -> fmi2Status) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: `c` is a component `instantiate` made (the importer passes only its own).
    let bridge = unsafe { &*(c as *const Bridge) };
    catch_unwind(AssertUnwindSafe(|| f(bridge))).unwrap_or(fmi2Error)
}

unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: the importer passes `n` elements.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: as for `slice`.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

/// Forwards an FMI 3.0 message to the importer's FMI 2.0 logger.
unsafe extern "C" fn log3(
    env: *mut c_void,
    status: super::fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is the bridge passed at instantiation, alive until fmi3FreeInstance.
    let Some(bridge) = (unsafe { (env as *const Bridge).as_ref() }) else {
        return;
    };
    let Some(logger) = bridge.logger else {
        return;
    };
    let category = if category.is_null() {
        c"".as_ptr()
    } else {
        category
    };
    let message = if message.is_null() {
        c"".as_ptr()
    } else {
        message
    };
    // SAFETY: the importer's logger; the strings are the FMU's, valid during the call.
    unsafe {
        logger(
            bridge.environment,
            bridge.name.as_ptr(),
            status.into(),
            category,
            c"%s".as_ptr(),
            message,
        )
    };
}

/// fmi2Instantiate over fmi3InstantiateCoSimulation / fmi3InstantiateModelExchange (FMI 3.0
/// §2.3.1): a resource path instead of a URI, no event mode, no intermediate update.
///
/// # Safety
///
/// `name` and `token` are NUL-terminated; `callbacks` is a live
/// `fmi2CallbackFunctions` that outlives the instance.
pub(crate) unsafe fn instantiate(
    fmu: &crate::fmu::Fmi3,
    kind: fmi2Type,
    name: &CStr,
    token: &CStr,
    callbacks: *const fmi2CallbackFunctions,
    visible: bool,
    logging_on: bool,
) -> fmi2Component {
    let (f, me, flat) = (fmu.functions, fmu.exchange, Arc::clone(&fmu.flat));
    let Ok(resources) = CString::new(fmu.resource_path.as_str()) else {
        return std::ptr::null_mut();
    };
    // SAFETY: by the caller's contract.
    let callbacks = unsafe { *callbacks };
    let bridge = Box::new(Bridge {
        f,
        me,
        flat,
        instance: std::ptr::null_mut(),
        logger: callbacks.logger,
        environment: callbacks.componentEnvironment,
        name: name.to_owned(),
        experiment: Cell::new((false, 0.0, 0.0, false, 0.0)),
        last_successful_time: Cell::new(0.0),
        terminated: Cell::new(false),
        arrays: RefCell::new(HashMap::new()),
        texts: RefCell::new(Vec::new()),
    });
    let env = &*bridge as *const Bridge as *mut c_void;
    let instance = match (kind, me) {
        // SAFETY: FMI 3.0 signatures; the strings and the bridge outlive the instance.
        (fmi2CoSimulation, _) => unsafe {
            (f.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                u8::from(visible),
                u8::from(logging_on),
                0,
                0,
                std::ptr::null(),
                0,
                env,
                Some(log3),
                std::ptr::null(),
            )
        },
        (fmi2ModelExchange, Some(me)) => unsafe {
            (me.fmi3InstantiateModelExchange)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                u8::from(visible),
                u8::from(logging_on),
                env,
                Some(log3),
            )
        },
        _ => std::ptr::null_mut(),
    };
    if instance.is_null() {
        return std::ptr::null_mut();
    }
    let mut bridge = bridge;
    bridge.instance = instance;
    Box::into_raw(bridge) as fmi2Component
}

pub(crate) unsafe extern "C" fn free_instance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: made by Box::into_raw in `instantiate`, freed once by the importer.
        let bridge = unsafe { Box::from_raw(c as *mut Bridge) };
        // SAFETY: the FMU's own instance.
        unsafe { (bridge.f.fmi3FreeInstance)(bridge.instance) };
    });
}

pub(crate) unsafe extern "C" fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub(crate) unsafe extern "C" fn version() -> *const c_char {
    c"3.0".as_ptr()
}

unsafe extern "C" fn set_debug_logging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            (b.f.fmi3SetDebugLogging)(b.instance, u8::from(on != 0), n, categories).into()
        })
    }
}

unsafe extern "C" fn setup_experiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            b.experiment.set((
                tolerance_defined != 0,
                tolerance,
                start,
                stop_defined != 0,
                stop,
            ));
            b.last_successful_time.set(start);
            OK
        })
    }
}

unsafe extern "C" fn enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let (td, tol, start, sd, stop) = b.experiment.get();
            (b.f.fmi3EnterInitializationMode)(
                b.instance,
                u8::from(td),
                tol,
                start,
                u8::from(sd),
                stop,
            )
            .into()
        })
    }
}

macro_rules! plain {
    ($name:ident, $f:ident) => {
        unsafe extern "C" fn $name(c: fmi2Component) -> fmi2Status {
            unsafe { with(c, |b| (b.f.$f)(b.instance).into()) }
        }
    };
}
plain!(exit_initialization_mode, fmi3ExitInitializationMode);
plain!(terminate, fmi3Terminate);
plain!(reset, fmi3Reset);

/// Reads the FMI 3.0 variables of `elements` with `get` (values of type `T`), then picks each
/// element, converted by `to`.
fn read<T: Copy + Default, U>(
    b: &Bridge,
    elements: &[Element],
    out: &mut [U],
    get: impl Fn(&[u32], &mut [T]) -> fmi2Status,
    to: impl Fn(T) -> Option<U>,
) -> fmi2Status {
    let (vrs, total) = variables(elements);
    let mut values = vec![T::default(); total];
    let status = get(&vrs, &mut values);
    if status > fmi2Warning {
        return status;
    }
    let at = offsets(&vrs, elements);
    for (e, o) in elements.iter().zip(out.iter_mut()) {
        match to(values[at[&e.vr3] + e.index]) {
            Some(v) => *o = v,
            None => {
                return b.refuse(
                    "fmi2Get",
                    "a value is outside the range of an FMI 2.0 Integer",
                )
            }
        }
    }
    status
}

/// Writes the FMI 3.0 variables of `elements`: scalars from `values`, arrays completed from
/// `current` (the values set before, or the start values).
fn write<T: Copy, V: Copy>(
    elements: &[Element],
    values: &[V],
    current: impl Fn(u32, usize) -> Vec<T>,
    from: impl Fn(V) -> T,
    set: impl Fn(&[u32], &[T]) -> fmi2Status,
) -> (fmi2Status, Vec<(u32, Vec<T>)>) {
    let (vrs, _) = variables(elements);
    let mut whole: Vec<(u32, Vec<T>)> = vrs
        .iter()
        .map(|vr| {
            let size = elements.iter().find(|e| e.vr3 == *vr).map_or(1, |e| e.size);
            (*vr, current(*vr, size))
        })
        .collect();
    for (e, v) in elements.iter().zip(values) {
        if let Some((_, w)) = whole.iter_mut().find(|(vr, _)| *vr == e.vr3) {
            if let Some(slot) = w.get_mut(e.index) {
                *slot = from(*v);
            }
        }
    }
    let flat: Vec<T> = whole.iter().flat_map(|(_, w)| w.iter().copied()).collect();
    (set(&vrs, &flat), whole)
}

unsafe extern "C" fn get_real(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let vrs = slice(vr, n);
            let out = slice_mut(value, n);
            let Ok(elements) = b.elements("fmi2GetReal", vrs, |a| {
                matches!(a, Access::Float64 | Access::Float32)
            }) else {
                return fmi2Error;
            };
            if elements.iter().all(|e| e.access == Access::Float64) {
                read(
                    b,
                    &elements,
                    out,
                    |v, x: &mut [f64]| {
                        (b.f.fmi3GetFloat64)(
                            b.instance,
                            v.as_ptr(),
                            v.len(),
                            x.as_mut_ptr(),
                            x.len(),
                        )
                        .into()
                    },
                    Some,
                )
            } else {
                // Float32 and Float64 together: one call per element.
                for (e, o) in elements.iter().zip(out.iter_mut()) {
                    let mut s = vec![0.0f64; e.size];
                    let status = if e.access == Access::Float64 {
                        (b.f.fmi3GetFloat64)(b.instance, &e.vr3, 1, s.as_mut_ptr(), e.size).into()
                    } else {
                        let mut f = vec![0.0f32; e.size];
                        let status =
                            (b.f.fmi3GetFloat32)(b.instance, &e.vr3, 1, f.as_mut_ptr(), e.size)
                                .into();
                        for (d, x) in s.iter_mut().zip(f) {
                            *d = f64::from(x);
                        }
                        status
                    };
                    if status > fmi2Warning {
                        return status;
                    }
                    *o = s[e.index];
                }
                OK
            }
        })
    }
}

unsafe extern "C" fn set_real(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let vrs = slice(vr, n);
            let values = slice(value, n);
            let Ok(elements) = b.elements("fmi2SetReal", vrs, |a| {
                matches!(a, Access::Float64 | Access::Float32)
            }) else {
                return fmi2Error;
            };
            // Float32 scalars one by one (fmi3SetFloat32), the Float64 elements together.
            let (mut doubles, mut double_values) = (Vec::new(), Vec::new());
            for (e, v) in elements.iter().zip(values) {
                if e.access == Access::Float64 {
                    doubles.push(*e);
                    double_values.push(*v);
                    continue;
                }
                if e.size != 1 {
                    return b.refuse(
                        "fmi2SetReal",
                        "elements of Float32 arrays cannot be set one by one",
                    );
                }
                let x = *v as f32;
                let status = (b.f.fmi3SetFloat32)(b.instance, &e.vr3, 1, &x, 1).into();
                if status > fmi2Warning {
                    return status;
                }
            }
            if doubles.is_empty() {
                return OK;
            }
            let (elements, values) = (doubles, double_values.as_slice());
            let (status, whole) = {
                let arrays = b.arrays.borrow();
                write(
                    &elements,
                    values,
                    |vr, size| {
                        arrays
                            .get(&vr)
                            .or_else(|| b.flat.starts.get(&vr))
                            .cloned()
                            .unwrap_or_else(|| vec![0.0; size])
                    },
                    |v| v,
                    |v, x| {
                        (b.f.fmi3SetFloat64)(b.instance, v.as_ptr(), v.len(), x.as_ptr(), x.len())
                            .into()
                    },
                )
            };
            if status <= fmi2Warning {
                let mut arrays = b.arrays.borrow_mut();
                for (vr, w) in whole {
                    if w.len() > 1 {
                        arrays.insert(vr, w);
                    }
                }
            }
            status
        })
    }
}

/// The integer-like accesses (Integer and Enumeration in FMI 2.0).
fn integer(a: Access) -> bool {
    matches!(a, Access::Int32 | Access::Integer(_) | Access::Enumeration)
}

/// Reads one integer-like FMI 3.0 variable whole, as `i128`.
fn read_integers(b: &Bridge, e: &Element) -> Result<Vec<i128>, fmi2Status> {
    macro_rules! get {
        ($f:ident, $t:ty) => {{
            let mut v = vec![<$t>::default(); e.size];
            // SAFETY: `v` holds the variable's `size` values.
            let s = unsafe { (b.f.$f)(b.instance, &e.vr3, 1, v.as_mut_ptr(), e.size).into() };
            (s, v.into_iter().map(i128::from).collect::<Vec<i128>>())
        }};
    }
    use model_description::fmi3::IntType as T;
    let (status, values) = match e.access {
        Access::Int32 => get!(fmi3GetInt32, i32),
        Access::Enumeration | Access::Integer(T::Int64) => get!(fmi3GetInt64, i64),
        Access::Integer(T::Int8) => get!(fmi3GetInt8, i8),
        Access::Integer(T::UInt8) => get!(fmi3GetUInt8, u8),
        Access::Integer(T::Int16) => get!(fmi3GetInt16, i16),
        Access::Integer(T::UInt16) => get!(fmi3GetUInt16, u16),
        Access::Integer(T::UInt32) => get!(fmi3GetUInt32, u32),
        Access::Integer(T::UInt64) => get!(fmi3GetUInt64, u64),
        _ => return Err(fmi2Error),
    };
    if status > fmi2Warning {
        return Err(status);
    }
    Ok(values)
}

/// Writes one integer-like FMI 3.0 variable whole.
fn write_integers(b: &Bridge, e: &Element, values: &[i128]) -> fmi2Status {
    macro_rules! set {
        ($f:ident, $t:ty) => {{
            let mut v: Vec<$t> = Vec::with_capacity(values.len());
            for x in values {
                match <$t>::try_from(*x) {
                    Ok(x) => v.push(x),
                    Err(_) => {
                        return b.refuse(
                            "fmi2SetInteger",
                            &format!("{x} is outside the variable's type"),
                        )
                    }
                }
            }
            // SAFETY: `v` holds the variable's values.
            unsafe { (b.f.$f)(b.instance, &e.vr3, 1, v.as_ptr(), v.len()).into() }
        }};
    }
    use model_description::fmi3::IntType as T;
    match e.access {
        Access::Int32 => set!(fmi3SetInt32, i32),
        Access::Enumeration | Access::Integer(T::Int64) => set!(fmi3SetInt64, i64),
        Access::Integer(T::Int8) => set!(fmi3SetInt8, i8),
        Access::Integer(T::UInt8) => set!(fmi3SetUInt8, u8),
        Access::Integer(T::Int16) => set!(fmi3SetInt16, i16),
        Access::Integer(T::UInt16) => set!(fmi3SetUInt16, u16),
        Access::Integer(T::UInt32) => set!(fmi3SetUInt32, u32),
        Access::Integer(T::UInt64) => set!(fmi3SetUInt64, u64),
        _ => fmi2Error,
    }
}

unsafe extern "C" fn get_integer(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *mut i32,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2GetInteger", slice(vr, n), integer) else {
                return fmi2Error;
            };
            for (e, o) in elements.iter().zip(slice_mut(value, n)) {
                match read_integers(b, e) {
                    Ok(v) => match i32::try_from(v[e.index]) {
                        Ok(x) => *o = x,
                        Err(_) => {
                            return b.refuse(
                                "fmi2GetInteger",
                                "the value does not fit an FMI 2.0 Integer",
                            )
                        }
                    },
                    Err(s) => return s,
                }
            }
            OK
        })
    }
}

unsafe extern "C" fn set_integer(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *const i32,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2SetInteger", slice(vr, n), integer) else {
                return fmi2Error;
            };
            for (e, v) in elements.iter().zip(slice(value, n)) {
                let mut whole = if e.size == 1 {
                    vec![0]
                } else {
                    match read_integers(b, e) {
                        Ok(w) => w,
                        Err(s) => return s,
                    }
                };
                whole[e.index] = i128::from(*v);
                let status = write_integers(b, e, &whole);
                if status > fmi2Warning {
                    return status;
                }
            }
            OK
        })
    }
}

unsafe extern "C" fn get_boolean(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2GetBoolean", slice(vr, n), |a| a == Access::Boolean)
            else {
                return fmi2Error;
            };
            read(
                b,
                &elements,
                slice_mut(value, n),
                |v, x: &mut [u8]| {
                    (b.f.fmi3GetBoolean)(b.instance, v.as_ptr(), v.len(), x.as_mut_ptr(), x.len())
                        .into()
                },
                |x| Some(fmi2Boolean::from(x != 0)),
            )
        })
    }
}

unsafe extern "C" fn set_boolean(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2SetBoolean", slice(vr, n), |a| a == Access::Boolean)
            else {
                return fmi2Error;
            };
            if elements.iter().any(|e| e.size != 1) {
                return b.refuse(
                    "fmi2SetBoolean",
                    "elements of Boolean arrays cannot be set one by one",
                );
            }
            let bytes: Vec<u8> = slice(value, n).iter().map(|v| u8::from(*v != 0)).collect();
            let vrs: Vec<u32> = elements.iter().map(|e| e.vr3).collect();
            (b.f.fmi3SetBoolean)(
                b.instance,
                vrs.as_ptr(),
                vrs.len(),
                bytes.as_ptr(),
                bytes.len(),
            )
            .into()
        })
    }
}

/// String and Binary elements (FMI 3.0 §2.2.6.1: fmi3GetString, fmi3GetBinary); a Binary
/// value is returned as hexadecimal text the bridge keeps until the next call.
unsafe extern "C" fn get_string(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2GetString", slice(vr, n), |a| {
                matches!(a, Access::String | Access::Binary)
            }) else {
                return fmi2Error;
            };
            if n > 0 && value.is_null() {
                return b.refuse("fmi2GetString", "NULL value array");
            }
            let mut texts = b.texts.borrow_mut();
            texts.clear();
            let out = slice_mut(value, n);
            for (e, o) in elements.iter().zip(out.iter_mut()) {
                if e.access == Access::Binary {
                    let mut sizes = vec![0usize; e.size];
                    let mut values = vec![std::ptr::null::<u8>(); e.size];
                    let status: fmi2Status = (b.f.fmi3GetBinary)(
                        b.instance,
                        &e.vr3,
                        1,
                        sizes.as_mut_ptr(),
                        values.as_mut_ptr(),
                        e.size,
                    )
                    .into();
                    if status > fmi2Warning {
                        return status;
                    }
                    let bytes = slice(values[e.index], sizes[e.index]);
                    let text = CString::new(super::flat::to_hex(bytes)).unwrap_or_default();
                    *o = text.as_ptr();
                    texts.push(text);
                    continue;
                }
                let mut v = vec![std::ptr::null::<c_char>(); e.size];
                let status =
                    (b.f.fmi3GetString)(b.instance, &e.vr3, 1, v.as_mut_ptr(), e.size).into();
                if status > fmi2Warning {
                    return status;
                }
                *o = v[e.index];
            }
            OK
        })
    }
}

/// String and Binary scalars (fmi3SetString, fmi3SetBinary); a Binary value is given as
/// hexadecimal text.
unsafe extern "C" fn set_string(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2SetString", slice(vr, n), |a| {
                matches!(a, Access::String | Access::Binary)
            }) else {
                return fmi2Error;
            };
            if elements.iter().any(|e| e.size != 1) {
                return b.refuse(
                    "fmi2SetString",
                    "elements of String and Binary arrays cannot be set one by one",
                );
            }
            if n > 0 && value.is_null() {
                return b.refuse("fmi2SetString", "NULL value array");
            }
            let values = slice(value, n);
            let (mut strings, mut string_vrs) = (Vec::new(), Vec::new());
            let (mut bytes, mut binary_vrs) = (Vec::new(), Vec::new());
            for ((e, v), flat_vr) in elements.iter().zip(values).zip(slice(vr, n)) {
                if e.access == Access::String {
                    strings.push(*v);
                    string_vrs.push(e.vr3);
                    continue;
                }
                let text = if v.is_null() {
                    None
                } else {
                    CStr::from_ptr(*v).to_str().ok()
                };
                let Some(b2) = text.and_then(super::flat::from_hex) else {
                    return b.refuse(
                        "fmi2SetString",
                        &format!(
                            "value reference {flat_vr} is a Binary variable: its value must be \
                             hexadecimal digits, two per byte"
                        ),
                    );
                };
                bytes.push(b2);
                binary_vrs.push(e.vr3);
            }
            if !strings.is_empty() {
                let status: fmi2Status = (b.f.fmi3SetString)(
                    b.instance,
                    string_vrs.as_ptr(),
                    string_vrs.len(),
                    strings.as_ptr(),
                    strings.len(),
                )
                .into();
                if status > fmi2Warning || bytes.is_empty() {
                    return status;
                }
            }
            let sizes: Vec<usize> = bytes.iter().map(Vec::len).collect();
            let pointers: Vec<*const u8> = bytes.iter().map(|v| v.as_ptr()).collect();
            (b.f.fmi3SetBinary)(
                b.instance,
                binary_vrs.as_ptr(),
                binary_vrs.len(),
                sizes.as_ptr(),
                pointers.as_ptr(),
                pointers.len(),
            )
            .into()
        })
    }
}

unsafe extern "C" fn get_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { with(c, |b| (b.f.fmi3GetFMUState)(b.instance, s).into()) }
}

unsafe extern "C" fn set_fmu_state(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with(c, |b| {
            // The array values set before belong to the state left behind.
            b.arrays.borrow_mut().clear();
            (b.f.fmi3SetFMUState)(b.instance, s).into()
        })
    }
}

unsafe extern "C" fn free_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { with(c, |b| (b.f.fmi3FreeFMUState)(b.instance, s).into()) }
}

unsafe extern "C" fn serialized_size(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            (b.f.fmi3SerializedFMUStateSize)(b.instance, s, size).into()
        })
    }
}

unsafe extern "C" fn serialize(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            (b.f.fmi3SerializeFMUState)(b.instance, s, bytes.cast(), size).into()
        })
    }
}

unsafe extern "C" fn deserialize(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            (b.f.fmi3DeserializeFMUState)(b.instance, bytes.cast(), size, s).into()
        })
    }
}

/// fmi2GetDirectionalDerivative over fmi3GetDirectionalDerivative: the Knowns' variables
/// seeded whole (zero but the elements given), the unknowns' variables read whole.
unsafe extern "C" fn directional_derivative(
    c: fmi2Component,
    unknown: *const u32,
    n_unknown: usize,
    known: *const u32,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let real = |a| a == Access::Float64;
            let function = "fmi2GetDirectionalDerivative";
            let (Ok(u), Ok(k)) = (
                b.elements(function, slice(unknown, n_unknown), real),
                b.elements(function, slice(known, n_known), real),
            ) else {
                return fmi2Error;
            };
            let (kv, nk) = variables(&k);
            let (uv, nu) = variables(&u);
            let mut seed = vec![0.0; nk];
            let kat = offsets(&kv, &k);
            for (e, s) in k.iter().zip(slice(dv_known, n_known)) {
                seed[kat[&e.vr3] + e.index] += *s;
            }
            let mut sens = vec![0.0; nu];
            let status = (b.f.fmi3GetDirectionalDerivative)(
                b.instance,
                uv.as_ptr(),
                uv.len(),
                kv.as_ptr(),
                kv.len(),
                seed.as_ptr(),
                nk,
                sens.as_mut_ptr(),
                nu,
            )
            .into();
            if status <= fmi2Warning {
                let uat = offsets(&uv, &u);
                for (e, o) in u.iter().zip(slice_mut(dv_unknown, n_unknown)) {
                    *o = sens[uat[&e.vr3] + e.index];
                }
            }
            status
        })
    }
}

unsafe extern "C" fn set_real_input_derivatives(
    c: fmi2Component,
    _vr: *const u32,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            b.refuse(
                "fmi2SetRealInputDerivatives",
                "FMI 3.0 Co-Simulation has no input derivatives",
            )
        })
    }
}

unsafe extern "C" fn get_real_output_derivatives(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    order: *const fmi2Integer,
    value: *mut f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let Ok(elements) = b.elements("fmi2GetRealOutputDerivatives", slice(vr, n), |a| {
                a == Access::Float64
            }) else {
                return fmi2Error;
            };
            let orders = slice(order, n);
            for ((e, o), out) in elements.iter().zip(orders).zip(slice_mut(value, n)) {
                let mut v = vec![0.0; e.size];
                let status = (b.f.fmi3GetOutputDerivatives)(
                    b.instance,
                    &e.vr3,
                    1,
                    o,
                    v.as_mut_ptr(),
                    e.size,
                )
                .into();
                if status > fmi2Warning {
                    return status;
                }
                *out = v[e.index];
            }
            OK
        })
    }
}

unsafe extern "C" fn do_step(
    c: fmi2Component,
    t: f64,
    h: f64,
    no_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let (mut event, mut term, mut early, mut last) = (0u8, 0u8, 0u8, t);
            let status = (b.f.fmi3DoStep)(
                b.instance,
                t,
                h,
                u8::from(no_prior != 0),
                &mut event,
                &mut term,
                &mut early,
                &mut last,
            )
            .into();
            b.last_successful_time
                .set(if status <= fmi2Warning && early == 0 {
                    t + h
                } else {
                    last
                });
            b.terminated.set(term != 0);
            if status <= fmi2Warning && (early != 0 || event != 0) {
                return b.refuse("fmi2DoStep", "the FMU returned early or asks for event handling, which an FMI 2.0 master cannot do");
            }
            status
        })
    }
}

unsafe extern "C" fn cancel_step(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |b| {
            b.refuse("fmi2CancelStep", "FMI 3.0 steps are synchronous")
        })
    }
}

/// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: nothing asynchronous to report.
unsafe extern "C" fn no_status<T>(c: fmi2Component, _k: fmi2StatusKind, _v: *mut T) -> fmi2Status {
    unsafe { with(c, |_| fmi2Discard) }
}

unsafe extern "C" fn get_real_status(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut f64,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            if k != fmi2LastSuccessfulTime || v.is_null() {
                return fmi2Discard;
            }
            *v = b.last_successful_time.get();
            OK
        })
    }
}

unsafe extern "C" fn get_boolean_status(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            if k != fmi2Terminated || v.is_null() {
                return fmi2Discard;
            }
            *v = fmi2Boolean::from(b.terminated.get());
            OK
        })
    }
}

/// The FMI 2.0 function table over FMI 3.0 (fmi2Instantiate is [`instantiate`], called by
/// the importer directly: the table's entry refuses).
pub(crate) fn functions() -> Functions {
    unsafe extern "C" fn no_instantiate(
        _: fmi2String,
        _: fmi2Type,
        _: fmi2String,
        _: fmi2String,
        _: *const fmi2CallbackFunctions,
        _: fmi2Boolean,
        _: fmi2Boolean,
    ) -> fmi2Component {
        std::ptr::null_mut()
    }
    Functions {
        fmi2GetTypesPlatform: types_platform,
        fmi2GetVersion: version,
        fmi2SetDebugLogging: set_debug_logging,
        fmi2Instantiate: no_instantiate,
        fmi2FreeInstance: free_instance,
        fmi2SetupExperiment: setup_experiment,
        fmi2EnterInitializationMode: enter_initialization_mode,
        fmi2ExitInitializationMode: exit_initialization_mode,
        fmi2Terminate: terminate,
        fmi2Reset: reset,
        fmi2GetReal: get_real,
        fmi2GetInteger: get_integer,
        fmi2GetBoolean: get_boolean,
        fmi2GetString: get_string,
        fmi2SetReal: set_real,
        fmi2SetInteger: set_integer,
        fmi2SetBoolean: set_boolean,
        fmi2SetString: set_string,
        fmi2GetFMUstate: get_fmu_state,
        fmi2SetFMUstate: set_fmu_state,
        fmi2FreeFMUstate: free_fmu_state,
        fmi2SerializedFMUstateSize: serialized_size,
        fmi2SerializeFMUstate: serialize,
        fmi2DeSerializeFMUstate: deserialize,
        fmi2GetDirectionalDerivative: directional_derivative,
        fmi2SetRealInputDerivatives: set_real_input_derivatives,
        fmi2GetRealOutputDerivatives: get_real_output_derivatives,
        fmi2DoStep: do_step,
        fmi2CancelStep: cancel_step,
        fmi2GetStatus: no_status::<fmi2Status>,
        fmi2GetRealStatus: get_real_status,
        fmi2GetIntegerStatus: no_status::<fmi2Integer>,
        fmi2GetBooleanStatus: get_boolean_status,
        fmi2GetStringStatus: no_status::<fmi2String>,
    }
}

// ---- Model Exchange ---------------------------------------------------------------------------

fn exchange(b: &Bridge, function: &str) -> Result<Exchange3, fmi2Status> {
    b.me.ok_or_else(|| b.refuse(function, "the FMU has no Model Exchange interface"))
}

unsafe extern "C" fn set_time(c: fmi2Component, t: f64) -> fmi2Status {
    unsafe {
        with(c, |b| {
            exchange(b, "fmi2SetTime")
                .map_or_else(|s| s, |me| (me.fmi3SetTime)(b.instance, t).into())
        })
    }
}

unsafe extern "C" fn set_continuous_states(
    c: fmi2Component,
    x: *const f64,
    n: usize,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            exchange(b, "fmi2SetContinuousStates").map_or_else(
                |s| s,
                |me| (me.fmi3SetContinuousStates)(b.instance, x, n).into(),
            )
        })
    }
}

unsafe extern "C" fn enter_event_mode(c: fmi2Component) -> fmi2Status {
    unsafe { with(c, |b| (b.f.fmi3EnterEventMode)(b.instance).into()) }
}

unsafe extern "C" fn new_discrete_states(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        with(c, |b| {
            if info.is_null() {
                return b.refuse("fmi2NewDiscreteStates", "eventInfo is null");
            }
            let (mut need, mut term, mut nominals, mut values, mut defined, mut next) =
                (0u8, 0u8, 0u8, 0u8, 0u8, 0.0);
            let status = (b.f.fmi3UpdateDiscreteStates)(
                b.instance,
                &mut need,
                &mut term,
                &mut nominals,
                &mut values,
                &mut defined,
                &mut next,
            )
            .into();
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: need.into(),
                terminateSimulation: term.into(),
                nominalsOfContinuousStatesChanged: nominals.into(),
                valuesOfContinuousStatesChanged: values.into(),
                nextEventTimeDefined: defined.into(),
                nextEventTime: next,
            };
            status
        })
    }
}

unsafe extern "C" fn enter_continuous_time_mode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |b| {
            exchange(b, "fmi2EnterContinuousTimeMode").map_or_else(
                |s| s,
                |me| (me.fmi3EnterContinuousTimeMode)(b.instance).into(),
            )
        })
    }
}

unsafe extern "C" fn completed_integrator_step(
    c: fmi2Component,
    no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |b| {
            let me = match exchange(b, "fmi2CompletedIntegratorStep") {
                Ok(me) => me,
                Err(s) => return s,
            };
            let (mut event, mut term) = (0u8, 0u8);
            let status = (me.fmi3CompletedIntegratorStep)(
                b.instance,
                u8::from(no_prior != 0),
                &mut event,
                &mut term,
            )
            .into();
            if !enter_event_mode.is_null() {
                *enter_event_mode = event.into();
            }
            if !terminate.is_null() {
                *terminate = term.into();
            }
            status
        })
    }
}

macro_rules! vector {
    ($name:ident, $f:ident) => {
        unsafe extern "C" fn $name(c: fmi2Component, x: *mut f64, n: usize) -> fmi2Status {
            unsafe {
                with(c, |b| {
                    exchange(b, stringify!($f))
                        .map_or_else(|s| s, |me| (me.$f)(b.instance, x, n).into())
                })
            }
        }
    };
}
vector!(get_derivatives, fmi3GetContinuousStateDerivatives);
vector!(get_event_indicators, fmi3GetEventIndicators);
vector!(get_continuous_states, fmi3GetContinuousStates);
vector!(get_nominals, fmi3GetNominalsOfContinuousStates);

/// The FMI 2.0 Model Exchange table over FMI 3.0.
pub(crate) fn exchange_functions() -> ExchangeFunctions {
    ExchangeFunctions {
        fmi2SetTime: set_time,
        fmi2SetContinuousStates: set_continuous_states,
        fmi2EnterEventMode: enter_event_mode,
        fmi2NewDiscreteStates: new_discrete_states,
        fmi2EnterContinuousTimeMode: enter_continuous_time_mode,
        fmi2CompletedIntegratorStep: completed_integrator_step,
        fmi2GetDerivatives: get_derivatives,
        fmi2GetEventIndicators: get_event_indicators,
        fmi2GetContinuousStates: get_continuous_states,
        fmi2GetNominalsOfContinuousStates: get_nominals,
    }
}
