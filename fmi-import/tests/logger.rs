//! The C logger shim, called directly from Rust as the variadic C function it is.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ffi::{c_char, c_int, CString};

use fmi_import::ffi::{self, fmi_import_logger, MAX_LOG_MESSAGE};
use fmi_import::{Callbacks, LogRecord, Status};

fn c(text: &str) -> CString {
    CString::new(text).unwrap()
}

#[test]
fn formats_printf_style_into_the_right_store() {
    let first = Callbacks::new();
    let second = Callbacks::new();
    let (name, category) = (c("inst1"), c("logStatusWarning"));
    let (format, key) = (c("%s=%d, %.2f, 100%%"), c("x"));
    // SAFETY: the environment is a live store; the arguments match the format.
    unsafe {
        fmi_import_logger(
            first.component_environment(),
            name.as_ptr(),
            ffi::fmi2Warning,
            category.as_ptr(),
            format.as_ptr(),
            key.as_ptr(),
            5 as c_int,
            2.5f64,
        );
    }
    let name2 = c("inst2");
    let plain = c("done: 100%% of %u steps");
    // Through the struct's function pointer, as an FMU calls it.
    let logger = second.functions().logger.unwrap();
    // SAFETY: as above.
    unsafe {
        logger(
            second.component_environment(),
            name2.as_ptr(),
            ffi::fmi2OK,
            category.as_ptr(),
            plain.as_ptr(),
            7u32,
        );
    }
    assert_eq!(
        first.log(),
        [LogRecord {
            instance_name: "inst1".into(),
            status: Status::Warning,
            category: "logStatusWarning".into(),
            message: "x=5, 2.50, 100%".into(),
        }]
    );
    let records = second.take_log();
    assert_eq!(records.len(), 1);
    assert_eq!(records[0].instance_name, "inst2");
    assert_eq!(records[0].status, Status::Ok);
    assert_eq!(records[0].message, "done: 100% of 7 steps");
    assert!(second.log().is_empty(), "take_log empties the store");
    assert_eq!(first.log().len(), 1, "log() does not");
}

#[test]
fn long_messages_arrive_whole() {
    let store = Callbacks::new();
    let long: String = (0..10_000)
        .map(|i| char::from(b'a' + (i % 26) as u8))
        .collect();
    let (long_c, format, empty) = (c(&long), c("<%s>"), c(""));
    // SAFETY: a live store; one string argument for one %s.
    unsafe {
        fmi_import_logger(
            store.component_environment(),
            empty.as_ptr(),
            ffi::fmi2OK,
            empty.as_ptr(),
            format.as_ptr(),
            long_c.as_ptr(),
        );
    }
    let log = store.log();
    assert_eq!(log[0].message.len(), 10_002);
    assert_eq!(log[0].message, format!("<{long}>"));
}

#[test]
fn messages_above_the_limit_are_truncated_and_marked() {
    let store = Callbacks::new();
    let huge = c(&"z".repeat(MAX_LOG_MESSAGE + 500));
    let (format, name) = (c("%s!"), c("big"));
    // SAFETY: a live store; one string argument for one %s.
    unsafe {
        fmi_import_logger(
            store.component_environment(),
            name.as_ptr(),
            ffi::fmi2Error,
            name.as_ptr(),
            format.as_ptr(),
            huge.as_ptr(),
        );
    }
    let message = &store.log()[0].message;
    let full = MAX_LOG_MESSAGE + 501;
    let marker = format!(" [fmi-import: truncated, {MAX_LOG_MESSAGE} of {full} bytes kept]");
    assert!(
        message.ends_with(&marker),
        "{}",
        &message[message.len() - 80..]
    );
    assert_eq!(message.len(), MAX_LOG_MESSAGE + marker.len());
    assert!(message[..MAX_LOG_MESSAGE].bytes().all(|b| b == b'z'));
}

#[test]
fn null_strings_and_status_codes_are_recorded() {
    let store = Callbacks::new();
    // SAFETY: a live store; null strings are allowed by the shim.
    unsafe {
        fmi_import_logger(
            store.component_environment(),
            std::ptr::null(),
            fmi_import::ffi::fmi2Status(42),
            std::ptr::null(),
            std::ptr::null::<c_char>(),
        );
    }
    let r = &store.log()[0];
    assert_eq!((r.instance_name.as_str(), r.category.as_str()), ("", ""));
    assert_eq!(r.status, Status::Unknown(42));
    assert!(r.message.contains("null message"), "{}", r.message);
    // A null environment must not crash (the message goes to stderr).
    let text = c("lost");
    // SAFETY: null environment is handled by the sink.
    unsafe {
        fmi_import_logger(
            std::ptr::null_mut(),
            text.as_ptr(),
            ffi::fmi2OK,
            text.as_ptr(),
            text.as_ptr(),
        );
    }
    assert_eq!(store.log().len(), 1);
}

#[test]
fn invalid_utf8_is_replaced_not_dropped() {
    let store = Callbacks::new();
    let format = CString::new(vec![b'o', b'k', 0xff, b'!']).unwrap();
    let name = c("n");
    // SAFETY: a live store; no conversions in the format.
    unsafe {
        fmi_import_logger(
            store.component_environment(),
            name.as_ptr(),
            ffi::fmi2OK,
            name.as_ptr(),
            format.as_ptr(),
        );
    }
    assert_eq!(store.log()[0].message, "ok\u{fffd}!");
}

#[test]
fn the_callback_struct_is_complete() {
    let callbacks = Callbacks::new();
    let f = callbacks.functions();
    assert!(f.logger.is_some() && f.allocateMemory.is_some() && f.freeMemory.is_some());
    assert!(f.stepFinished.is_none());
    assert_eq!(f.componentEnvironment, callbacks.component_environment());
    assert_eq!(callbacks.as_ptr(), callbacks.as_ptr(), "stable address");
    let moved = callbacks;
    assert_eq!(
        moved.functions().componentEnvironment,
        f.componentEnvironment,
        "moving keeps the environment"
    );
    // allocateMemory zeroes, as FMI 2.0 requires.
    // SAFETY: calloc/free pair.
    unsafe {
        let p = (f.allocateMemory.unwrap())(16, 8).cast::<u8>();
        assert!(!p.is_null());
        assert!(std::slice::from_raw_parts(p, 128).iter().all(|&b| b == 0));
        (f.freeMemory.unwrap())(p.cast());
    }
}
