//! Every FMU's Model Exchange face through the C API (FMI 2.0 §3.2): the standard call
//! sequence with all ten ME functions, derivatives as a function of time, states and inputs
//! only (trial states out of order), and refused calls (wrong order, wrong sizes, NULL,
//! non-finite states, a co-simulation instance) as logged fmi2Error, never a crash.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{expect_error, open, start, Instance, Loaded, Status, Which};
use fmi_import::ffi::fmi2EventInfo;

/// An ME instance (logging on) after initialization, the event iteration and
/// fmi2EnterContinuousTimeMode.
fn continuous(fmu: &Loaded, name: &str) -> Instance {
    let inst = fmu.instantiate_model_exchange(name, false, true).unwrap();
    start(&inst);
    loop {
        let (status, info) = inst.new_discrete_states().unwrap();
        assert_eq!(status, Status::Ok, "{:?}", inst.log());
        if !info.new_discrete_states_needed {
            break;
        }
    }
    assert_eq!(inst.enter_continuous_time_mode().unwrap(), Status::Ok);
    inst
}

fn states(inst: &Instance) -> Vec<f64> {
    let mut x = vec![f64::NAN; inst.number_of_states()];
    assert_eq!(inst.get_continuous_states(&mut x).unwrap(), Status::Ok);
    x
}

fn derivatives(inst: &Instance) -> (Status, Vec<f64>) {
    let mut dx = vec![f64::NAN; inst.number_of_states()];
    let status = inst.get_derivatives(&mut dx).unwrap();
    (status, dx)
}

#[test]
fn the_standard_sequence_runs_every_model_exchange_function() {
    for which in Which::ALL {
        let fmu = open(which, "me-sequence");
        let inst = continuous(&fmu, "me");
        let n = inst.number_of_states();
        assert!(n > 0, "{which:?}");
        let x = states(&inst);
        assert!(x.iter().all(|v| v.is_finite()), "{which:?}: {x:?}");
        let mut nominal = vec![0.0; n];
        assert_eq!(
            inst.get_nominals_of_continuous_states(&mut nominal)
                .unwrap(),
            Status::Ok
        );
        assert!(nominal.iter().all(|v| *v > 0.0 && v.is_finite()));
        assert_eq!(inst.set_time(1e-3).unwrap(), Status::Ok);
        assert_eq!(inst.set_continuous_states(&x).unwrap(), Status::Ok);
        let (status, dx) = derivatives(&inst);
        assert_eq!(status, Status::Ok, "{which:?}: {:?}", inst.log());
        assert!(dx.iter().all(|v| v.is_finite()), "{which:?}: {dx:?}");
        let mut z = vec![f64::NAN; inst.number_of_event_indicators()];
        assert_eq!(inst.get_event_indicators(&mut z).unwrap(), Status::Ok);
        assert!(z.iter().all(|v| v.is_finite()), "{which:?}: {z:?}");
        let end = inst.completed_integrator_step(true).unwrap();
        assert_eq!(end.status, Status::Ok);
        assert!(!end.terminate_simulation);
        assert_eq!(inst.enter_event_mode().unwrap(), Status::Ok);
        let (status, _) = inst.new_discrete_states().unwrap();
        assert_eq!(status, Status::Ok);
        assert_eq!(inst.enter_continuous_time_mode().unwrap(), Status::Ok);
        assert_eq!(inst.terminate(), Status::Ok, "{which:?}: {:?}", inst.log());
    }
}

#[test]
fn derivatives_depend_on_time_states_and_inputs_only() {
    for which in Which::ALL {
        let fmu = open(which, "me-trial");
        let inst = continuous(&fmu, "me");
        let x1 = states(&inst);
        // A trial state: every state a little off, in the direction of its nominal.
        let mut nominal = vec![0.0; x1.len()];
        inst.get_nominals_of_continuous_states(&mut nominal)
            .unwrap();
        let x2: Vec<f64> = x1.iter().zip(&nominal).map(|(x, n)| x + 1e-3 * n).collect();
        inst.set_time(2e-3).unwrap();
        inst.set_continuous_states(&x1).unwrap();
        let (_, first) = derivatives(&inst);
        inst.set_time(5e-3).unwrap();
        inst.set_continuous_states(&x2).unwrap();
        let (status, _) = derivatives(&inst);
        assert!(matches!(status, Status::Ok | Status::Discard), "{which:?}");
        inst.set_time(2e-3).unwrap();
        inst.set_continuous_states(&x1).unwrap();
        let (_, again) = derivatives(&inst);
        assert_eq!(
            common::bits(&first),
            common::bits(&again),
            "{which:?}: the same point after a trial state gives other derivatives"
        );
    }
}

#[test]
fn calls_out_of_order_are_refused_with_a_logged_error() {
    for which in Which::ALL {
        let fmu = open(which, "me-order");
        let x = {
            let inst = continuous(&fmu, "probe");
            states(&inst)
        };
        // Event mode (after initialization): no states set, no integrator step completed.
        let inst = fmu
            .instantiate_model_exchange("event", false, true)
            .unwrap();
        start(&inst);
        let status = inst.set_continuous_states(&x).unwrap();
        expect_error(
            &inst,
            status,
            "fmi2SetContinuousStates",
            &["illegal call sequence"],
        );
        let inst = fmu
            .instantiate_model_exchange("event2", false, true)
            .unwrap();
        start(&inst);
        let status = inst.completed_integrator_step(true).unwrap().status;
        expect_error(
            &inst,
            status,
            "fmi2CompletedIntegratorStep",
            &["illegal call sequence"],
        );
        // Continuous-time mode: no event iteration, no co-simulation step.
        let inst = continuous(&fmu, "ct");
        let status = inst.new_discrete_states().unwrap().0;
        expect_error(
            &inst,
            status,
            "fmi2NewDiscreteStates",
            &["illegal call sequence"],
        );
        let inst = continuous(&fmu, "ct2");
        let status = inst.do_step(0.0, 1e-3, true);
        expect_error(&inst, status, "fmi2DoStep", &["illegal call sequence"]);
        // Before initialization: no time.
        let inst = fmu
            .instantiate_model_exchange("fresh", false, true)
            .unwrap();
        let status = inst.set_time(0.0).unwrap();
        expect_error(&inst, status, "fmi2SetTime", &["illegal call sequence"]);
        // A co-simulation instance has no ME face: the raw call is refused, not run.
        let cs = fmu.instantiate("cs", false, true).unwrap();
        start(&cs);
        let me = fmu.exchange_functions().unwrap();
        // SAFETY: a live component of this library.
        let status = Status::from_raw(unsafe { (me.fmi2SetTime)(cs.raw(), 0.0) });
        expect_error(&cs, status, "fmi2SetTime", &[]);
    }
}

#[test]
fn wrong_sizes_null_pointers_and_non_finite_states_are_refused() {
    for which in Which::ALL {
        let fmu = open(which, "me-args");
        let me = *fmu.exchange_functions().unwrap();
        let n = continuous(&fmu, "probe").number_of_states();

        let inst = continuous(&fmu, "size");
        let mut buffer = vec![0.0; n + 1];
        // SAFETY: the buffer holds n + 1 values; the FMU must refuse the count.
        let status = Status::from_raw(unsafe {
            (me.fmi2GetDerivatives)(inst.raw(), buffer.as_mut_ptr(), n + 1)
        });
        expect_error(&inst, status, "fmi2GetDerivatives", &[]);

        let inst = continuous(&fmu, "null");
        // SAFETY: NULL with a nonzero count: the FMU must refuse it before reading.
        let status = Status::from_raw(unsafe {
            (me.fmi2SetContinuousStates)(inst.raw(), std::ptr::null(), n)
        });
        expect_error(&inst, status, "fmi2SetContinuousStates", &[]);

        let inst = continuous(&fmu, "info");
        assert_eq!(inst.enter_event_mode().unwrap(), Status::Ok);
        // SAFETY: a NULL event info must be refused.
        let status = Status::from_raw(unsafe {
            (me.fmi2NewDiscreteStates)(inst.raw(), std::ptr::null_mut::<fmi2EventInfo>())
        });
        expect_error(&inst, status, "fmi2NewDiscreteStates", &[]);

        let inst = continuous(&fmu, "nan");
        let mut x = states(&inst);
        x[0] = f64::NAN;
        let status = inst.set_continuous_states(&x).unwrap();
        assert!(
            matches!(status, Status::Error | Status::Discard),
            "{which:?}: a NaN state gave {status:?}"
        );
        assert!(
            !inst.take_log().is_empty(),
            "{which:?}: refused without a message"
        );
        // Whatever it said, no NaN went into the state.
        if status == Status::Discard {
            assert!(states(&inst).iter().all(|v| v.is_finite()));
        }
    }
}
