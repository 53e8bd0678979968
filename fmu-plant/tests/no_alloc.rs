//! No heap allocation inside fmi2DoStep (nor in the set-input / get-output calls of a
//! master's cycle) once the instance is running: a counting global allocator, counting only
//! on the thread under test, around 100 consecutive calls after a warm-up. Checked both on
//! `Instance<HydraulicServo>` and through the C boundary (`fmi_export::entry`), which adds
//! the live-instance check and the panic guard.

use fmi_export::entry;
use fmi_export::ffi::{fmi2CallbackFunctions, fmi2CoSimulation, fmi2False, fmi2Status};
use fmi_export::instance::Instance;
use hydraulic_servo::variables::V;
use hydraulic_servo::HydraulicServo;
use std::ffi::CString;

test_support::install_counting_allocator!();
use test_support::allocations_in;

mod support;

/// A current that moves through both signs and null, so the step sizes change; gentle
/// enough not to cavitate (the cavitation warning formats a message, by design).
fn current(t: f64) -> f64 {
    1e-3 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
}

fn running_instance() -> Instance<HydraulicServo> {
    support::initialised(None, None, &[])
}

#[test]
fn do_step_does_not_allocate() {
    let mut inst = running_instance();
    let h = 1e-3;
    let vr = [V::I_V as u32];
    for k in 0..20 {
        assert_eq!(inst.set_real(&vr, &[current(k as f64 * h)]), fmi2Status::OK);
        assert_eq!(inst.do_step(k as f64 * h, h), fmi2Status::OK);
    }
    // 100 doSteps alone (the current is held).
    let mut statuses = [fmi2Status::Error; 100];
    let n = allocations_in(|| {
        for (j, s) in statuses.iter_mut().enumerate() {
            *s = inst.do_step((20 + j) as f64 * h, h);
        }
    });
    assert!(statuses.iter().all(|s| *s == fmi2Status::OK));
    assert_eq!(n, 0, "{n} allocations in 100 doStep calls");
}

#[test]
fn a_master_cycle_does_not_allocate() {
    let mut inst = running_instance();
    let h = 1e-3;
    let vr = [V::I_V as u32];
    let out = [
        V::X_P as u32,
        V::V_P as u32,
        V::P_1 as u32,
        V::P_2 as u32,
        V::P_P as u32,
        V::F_P as u32,
    ];
    let mut y = [0.0; 6];
    let mut ok = true;
    let mut cycle = |inst: &mut Instance<HydraulicServo>, k: usize, y: &mut [f64; 6]| {
        let t = k as f64 * h;
        ok &= inst.set_real(&vr, &[current(t)]) == fmi2Status::OK;
        // Every other step with an input derivative.
        if k & 1 == 0 {
            let slope = (current(t + h) - current(t)) / h;
            ok &= inst.set_real_input_derivatives(&vr, &[1], &[slope]) == fmi2Status::OK;
        }
        ok &= inst.do_step(t, h) == fmi2Status::OK;
        ok &= inst.get_real(&out, y) == fmi2Status::OK;
        let mut cav = [false];
        ok &= inst.get_boolean(&[V::CAVITATING as u32], &mut cav) == fmi2Status::OK;
        ok &= !cav[0];
    };
    for k in 0..20 {
        cycle(&mut inst, k, &mut y);
    }
    let n = allocations_in(|| {
        for k in 20..120 {
            cycle(&mut inst, k, &mut y);
        }
    });
    assert!(ok, "a call failed or the plant cavitated");
    assert!(y.iter().all(|v| v.is_finite()));
    assert_eq!(n, 0, "{n} allocations in 100 set/doStep/get cycles");
}

#[test]
fn the_c_boundary_does_not_allocate() {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = CString::new(fmi_export::describe::guid(hydraulic_servo::info()).expect("guid"))
        .expect("cstr");
    let name = c"no_alloc";
    // SAFETY: valid NUL-terminated strings and callback struct, used as the FMI standard says.
    unsafe {
        let c = entry::instantiate::<HydraulicServo>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null(), "fmi2Instantiate refused");
        assert_eq!(
            entry::setup_experiment::<HydraulicServo>(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2Status::OK
        );
        assert_eq!(
            entry::enter_initialization_mode::<HydraulicServo>(c),
            fmi2Status::OK
        );
        assert_eq!(
            entry::exit_initialization_mode::<HydraulicServo>(c),
            fmi2Status::OK
        );
        let h = 1e-3;
        let vr = [V::I_V as u32];
        let out = [V::X_P as u32, V::P_1 as u32, V::P_2 as u32];
        let mut y = [0.0; 3];
        let mut ok = true;
        let mut cycle = |k: usize, y: &mut [f64; 3]| {
            let t = k as f64 * h;
            let u = [current(t)];
            ok &=
                entry::set_real::<HydraulicServo>(c, vr.as_ptr(), 1, u.as_ptr()) == fmi2Status::OK;
            ok &= entry::do_step::<HydraulicServo>(c, t, h, fmi2False) == fmi2Status::OK;
            ok &= entry::get_real::<HydraulicServo>(c, out.as_ptr(), 3, y.as_mut_ptr())
                == fmi2Status::OK;
        };
        for k in 0..20 {
            cycle(k, &mut y);
        }
        let n = allocations_in(|| {
            for k in 20..120 {
                cycle(k, &mut y);
            }
        });
        entry::free_instance::<HydraulicServo>(c);
        assert!(ok, "a call failed");
        assert_eq!(
            n, 0,
            "{n} allocations in 100 cycles through the C functions"
        );
    }
}
