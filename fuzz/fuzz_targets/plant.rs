//! libFuzzer target: HydraulicServo's co-simulation face through its C API, driven by the engine of
//! tests/fuzzer/mod.rs (the FMU crate linked in with its fmi2* symbols).
#![no_main]

servo_fuzz::target!(hydraulic_servo);
