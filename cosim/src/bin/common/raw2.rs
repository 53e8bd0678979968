//! FMI 2.0 instances made through an FMU's raw functions, for the benchmarks that time or
//! weigh the FMU alone (no importer wrapper in between).

use std::ffi::{CStr, CString};

use fmi_import::ffi::{fmi2Component, fmi2OK, fmi2Status};
use fmi_import::{Callbacks, Fmu};

/// `Ok` for fmi2OK, else the call and its status.
pub fn ok(s: impl Into<fmi2Status>, what: &str) -> Result<(), String> {
    let s = s.into();
    if s == fmi2OK {
        Ok(())
    } else {
        Err(format!("{what} returned {s:?}"))
    }
}

/// An instance of `fmu` named `name`, initialised: in continuous-time mode for Model
/// Exchange (`me`), ready for its first `fmi2DoStep` otherwise. `cb` must outlive it.
pub fn initialised(
    fmu: &Fmu,
    cb: &Callbacks,
    name: &CStr,
    me: bool,
) -> Result<fmi2Component, String> {
    let f = fmu.raw();
    let guid = CString::new(fmu.model_description().guid.clone()).map_err(|e| e.to_string())?;
    let uri = CString::new(fmu.resource_uri()).map_err(|e| e.to_string())?;
    // SAFETY: FMI 2.0 calls with valid strings and callbacks that outlive the instance.
    unsafe {
        let c = (f.fmi2Instantiate)(
            name.as_ptr(),
            i32::from(!me),
            guid.as_ptr(),
            uri.as_ptr(),
            cb.as_ptr(),
            0,
            0,
        );
        if c.is_null() {
            return Err("fmi2Instantiate failed".into());
        }
        ok(
            (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment",
        )?;
        ok(
            (f.fmi2EnterInitializationMode)(c),
            "fmi2EnterInitializationMode",
        )?;
        ok(
            (f.fmi2ExitInitializationMode)(c),
            "fmi2ExitInitializationMode",
        )?;
        if me {
            let x = fmu.exchange_functions().map_err(|e| e.to_string())?;
            let mut info = fmi_import::ffi::fmi2EventInfo::default();
            ok(
                (x.fmi2NewDiscreteStates)(c, &mut info),
                "fmi2NewDiscreteStates",
            )?;
            ok(
                (x.fmi2EnterContinuousTimeMode)(c),
                "fmi2EnterContinuousTimeMode",
            )?;
        }
        Ok(c)
    }
}
