//! No heap allocation in the controller's cycle (set x_p, v_p; get i_v; fmi2DoStep) once
//! the instance is running: a counting global allocator, counting only on the thread under
//! test, around 100 consecutive cycles after a warm-up.

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use joint_space_controller::variables::V;
use joint_space_controller::JointSpaceController;

test_support::install_counting_allocator!();
use test_support::allocations_in;

mod support;

fn controller(reference: i32) -> Instance<JointSpaceController> {
    support::running(reference, 0.10)
}

/// 100 cycles from t = 0.1 s (inside the quintic move, or the sine) with feedback that
/// follows the reference output closely (no saturation episode, whose warning is formatted).
fn check(reference: i32) {
    let mut c = controller(reference);
    let h = 1e-3;
    let (inputs, outputs) = (
        [V::X_P as u32, V::V_P as u32],
        [V::I_V as u32, V::X_REF as u32, V::V_REF as u32],
    );
    let mut y = [0.0; 3];
    let mut sat = [false];
    let mut ok = true;
    let mut fb = [0.10, 0.0];
    let mut cycle = |c: &mut Instance<JointSpaceController>, k: usize, y: &mut [f64; 3]| {
        ok &= c.set_real(&inputs, &fb) == fmi2Status::OK;
        ok &= c.get_real(&outputs, y) == fmi2Status::OK;
        ok &= c.get_boolean(&[V::SATURATED as u32], &mut sat) == fmi2Status::OK;
        ok &= !sat[0];
        ok &= c.do_step(k as f64 * h, h) == fmi2Status::OK;
        fb = [y[1] - 1e-5, y[2]];
    };
    for k in 0..100 {
        cycle(&mut c, k, &mut y);
    }
    let n = allocations_in(|| {
        for k in 100..200 {
            cycle(&mut c, k, &mut y);
        }
    });
    assert!(ok, "a call failed or the law saturated");
    assert!(y[0].is_finite());
    assert_eq!(
        n, 0,
        "{n} allocations in 100 controller cycles (reference {reference})"
    );
}

#[test]
fn the_quintic_cycle_does_not_allocate() {
    check(4);
}

#[test]
fn the_sine_cycle_does_not_allocate() {
    check(5);
}
