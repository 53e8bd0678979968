//! libFuzzer target: JointSpaceController's C API, driven by the engine of
//! tests/fuzzer/mod.rs.
#![no_main]

// Links the controller's fmi2* symbols into this binary.
extern crate joint_space_controller;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    servo_fuzz::run(data, || {
        (
            joint_space_controller::info(),
            servo_fuzz::linked_functions!(),
        )
    });
});
