//! libFuzzer target: HydraulicServo's Model Exchange face through its C API, driven by the engine of
//! tests/fuzzer/exchange.rs (the FMU crate linked in with its fmi2* symbols).
#![no_main]

servo_fuzz::exchange_target!(hydraulic_servo);
