//! The running controller the tests start from.

use fmi_export::ffi::fmi2Status;
use fmi_export::instance::Instance;
use fmi_export::logger::Logger;
use joint_space_controller::variables::V;
use joint_space_controller::JointSpaceController;

/// A controller with generator `reference` (the enumeration's value), out of
/// initialization with the piston measured at rest at `x_p`.
pub fn running(reference: i32, x_p: f64) -> Instance<JointSpaceController> {
    let mut c = Instance::<JointSpaceController>::new(Logger::new(
        None,
        std::ptr::null_mut(),
        "test",
        false,
    ));
    assert_eq!(
        c.set_integer(&[V::REFERENCE as u32], &[reference]),
        fmi2Status::OK
    );
    assert_eq!(c.setup_experiment(None, 0.0, None), fmi2Status::OK);
    assert_eq!(c.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(
        c.set_real(&[V::X_P as u32, V::V_P as u32], &[x_p, 0.0]),
        fmi2Status::OK
    );
    assert_eq!(c.exit_initialization_mode(), fmi2Status::OK);
    c
}
