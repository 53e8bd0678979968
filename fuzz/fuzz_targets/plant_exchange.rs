//! libFuzzer target: HydraulicServo's Model Exchange face through its C API, driven by the engine of
//! tests/fuzzer/exchange.rs.
#![no_main]

// Links the FMU's fmi2* symbols into this binary.
extern crate hydraulic_servo;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    servo_fuzz::run_exchange(data, || {
        (
            hydraulic_servo::info(),
            servo_fuzz::linked_functions!(),
            servo_fuzz::linked_exchange_functions!(),
        )
    });
});
