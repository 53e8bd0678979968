//! `fmi2Status` and `fmi2StatusKind` as Rust enums (FMI 2.0.x §2.1.3, §4.2.3).

use std::ffi::c_int;

use crate::ffi;

/// The status an FMI 2.0 function returned (§2.1.3). Codes outside the standard's six are
/// kept as [`Status::Unknown`] so a test can see exactly what the FMU returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A code that is not an `fmi2Status`.
    Unknown(c_int),
}

impl Status {
    /// The status for a raw `fmi2Status` code.
    pub fn from_raw(code: ffi::fmi2Status) -> Status {
        match code {
            ffi::fmi2OK => Status::Ok,
            ffi::fmi2Warning => Status::Warning,
            ffi::fmi2Discard => Status::Discard,
            ffi::fmi2Error => Status::Error,
            ffi::fmi2Fatal => Status::Fatal,
            ffi::fmi2Pending => Status::Pending,
            other => Status::Unknown(other.0),
        }
    }

    /// The raw `fmi2Status` code.
    pub fn to_raw(self) -> ffi::fmi2Status {
        match self {
            Status::Ok => ffi::fmi2OK,
            Status::Warning => ffi::fmi2Warning,
            Status::Discard => ffi::fmi2Discard,
            Status::Error => ffi::fmi2Error,
            Status::Fatal => ffi::fmi2Fatal,
            Status::Pending => ffi::fmi2Pending,
            Status::Unknown(code) => ffi::fmi2Status(code),
        }
    }

    /// `fmi2OK` or `fmi2Warning`: the call succeeded (§2.1.3).
    pub fn is_ok_or_warning(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }
}

/// What `fmi2Get*Status` is asked about (§4.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    /// `fmi2DoStepStatus`: status of the asynchronous `fmi2DoStep` (with `fmi2GetStatus`).
    DoStepStatus,
    /// `fmi2PendingStatus`: description of a pending step (with `fmi2GetStringStatus`).
    PendingStatus,
    /// `fmi2LastSuccessfulTime`: end time of the last successful step (`fmi2GetRealStatus`).
    LastSuccessfulTime,
    /// `fmi2Terminated`: whether the slave wants to end the simulation (`fmi2GetBooleanStatus`).
    Terminated,
}

impl StatusKind {
    /// The raw `fmi2StatusKind` code.
    pub fn to_raw(self) -> ffi::fmi2StatusKind {
        match self {
            StatusKind::DoStepStatus => ffi::fmi2DoStepStatus,
            StatusKind::PendingStatus => ffi::fmi2PendingStatus,
            StatusKind::LastSuccessfulTime => ffi::fmi2LastSuccessfulTime,
            StatusKind::Terminated => ffi::fmi2Terminated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_round_trip() {
        for code in -1..8 {
            let raw = ffi::fmi2Status(code);
            assert_eq!(Status::from_raw(raw).to_raw(), raw);
        }
        assert_eq!(Status::from_raw(ffi::fmi2Status(3)), Status::Error);
        assert_eq!(Status::from_raw(ffi::fmi2Status(6)), Status::Unknown(6));
        assert!(Status::Ok.is_ok_or_warning());
        assert!(Status::Warning.is_ok_or_warning());
        assert!(!Status::Discard.is_ok_or_warning());
        assert!(!Status::Unknown(0x100).is_ok_or_warning());
        assert_eq!(StatusKind::Terminated.to_raw(), 3);
    }
}
