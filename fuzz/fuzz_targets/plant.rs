//! libFuzzer target: HydraulicServo's C API, driven by the engine of tests/fuzzer/mod.rs.
#![no_main]

// Links the plant's fmi2* symbols into this binary.
extern crate hydraulic_servo;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    servo_fuzz::run(data, || {
        (hydraulic_servo::info(), servo_fuzz::linked_functions!())
    });
});
