//! The outputs after fmi2DoStep are those at the step's end, t + h, whether they are read
//! at once or after the same inputs are set again (the controller computes them on demand:
//! `Model::outputs_on_demand`).

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use joint_space_controller::variables::V;
use joint_space_controller::JointSpaceController;

mod support;

/// A controller on the default quintic (0.10 → 0.20 m from t = 0.1 s over 0.5 s, joint
/// space) with the piston held at `x_p`.
fn controller(x_p: f64) -> Instance<JointSpaceController> {
    support::running(4, x_p)
}

/// The minimum-jerk move, independently: x(t) = x_0 + Δ·(10s³ − 15s⁴ + 6s⁵), s = (t − t_0)/T.
fn quintic(t: f64) -> f64 {
    let s = ((t - 0.1) / 0.5).clamp(0.0, 1.0);
    0.10 + 0.10 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

#[test]
fn outputs_read_after_a_step_are_those_at_its_end() {
    let x_p = 0.12;
    let (mut read_at_once, mut set_again) = (controller(x_p), controller(x_p));
    let outputs = [V::X_REF as u32, V::E as u32, V::I_V as u32, V::Z as u32];
    let h = 0.01;
    for k in 0..70 {
        let t = k as f64 * h;
        for c in [&mut read_at_once, &mut set_again] {
            assert_eq!(c.do_step(t, h), fmi2Status::OK);
        }
        // The same inputs again: in stepComplete a set computes the outputs at once.
        let inputs = [V::X_P as u32, V::V_P as u32];
        assert_eq!(set_again.set_real(&inputs, &[x_p, 0.0]), fmi2Status::OK);
        let (mut y, mut y_set) = ([0.0; 4], [0.0; 4]);
        assert_eq!(read_at_once.get_real(&outputs, &mut y), fmi2Status::OK);
        assert_eq!(set_again.get_real(&outputs, &mut y_set), fmi2Status::OK);
        let x_ref = quintic(t + h);
        assert!(
            (y[0] - x_ref).abs() < 1e-12,
            "t = {}: x_ref {} against {x_ref}",
            t + h,
            y[0]
        );
        assert!(
            (y[1] - (x_ref - x_p)).abs() < 1e-12,
            "t = {}: e = {}",
            t + h,
            y[1]
        );
        assert_eq!(
            y.map(f64::to_bits),
            y_set.map(f64::to_bits),
            "t = {}",
            t + h
        );
    }
}
