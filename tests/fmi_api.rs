//! The four packaged FMUs (`dist/HydraulicServo.fmu`, `dist/JointSpaceController.fmu`,
//! `dist/StewartPlatform.fmu`, `dist/StewartController.fmu`) through their FMI 2.0 C API:
//! every exported function, legal and illegal call sequences, bad arguments, logging, FMU
//! states, status queries, derivatives, the packaging and the model descriptions. The generic
//! FMI rules run on all four (`Which::ALL`); the 1-dof physics on the two 1-dof FMUs
//! (`Which::BOTH`), with Stewart analogues where they mean something. Expectations come from
//! the FMI 2.0 standard and from `plant.md` / `controller.md` / `stewart.md`, not from the
//! implementation.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeSet;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use common::*;
use fmi_import::{Callbacks, ImportError};
use model_description::{Causality, ModelDescription, Variability, VariableKind};

/// Outputs that can be compared bit for bit: every Real output, then every Boolean output
/// (as 0/1).
fn record(fmu: &Fmu, inst: &Instance) -> Vec<u64> {
    let mut out = bits(&get_all(inst, &real_outputs(fmu)));
    let booleans: Vec<u32> = fmu
        .model_description()
        .model_variables
        .iter()
        .filter(|v| {
            v.causality == Causality::Output && matches!(v.kind, VariableKind::Boolean { .. })
        })
        .map(|v| v.value_reference)
        .collect();
    let mut b = vec![false; booleans.len()];
    assert_eq!(inst.get_boolean(&booleans, &mut b).unwrap(), Status::Ok);
    out.extend(b.iter().map(|&x| u64::from(x)));
    out
}

/// Sets the inputs for time `t` (the smooth, non-trivial [`signals`]), steps over `h` and
/// records the outputs, `n` times. Returns the final time and the records.
fn drive(
    which: Which,
    fmu: &Fmu,
    inst: &Instance,
    t: f64,
    h: f64,
    n: usize,
) -> (f64, Vec<Vec<u64>>) {
    let inputs: Vec<VrSignal> = signals(which)
        .into_iter()
        .map(|(name, f)| (vr(fmu, name), f))
        .collect();
    let mut t = t;
    let mut records = Vec::with_capacity(n);
    for _ in 0..n {
        let (vrs, values): (Vec<u32>, Vec<f64>) = inputs.iter().map(|(vr, f)| (*vr, f(t))).unzip();
        assert_eq!(
            inst.set_real(&vrs, &values).unwrap(),
            Status::Ok,
            "{:?}",
            inst.log()
        );
        t = steps(inst, t, h, 1);
        records.push(record(fmu, inst));
    }
    (t, records)
}

/// `fmi2Instantiate` through the raw pointer with explicit arguments; frees what it returns.
/// Returns whether it returned non-NULL and what was logged.
fn raw_instantiate(
    fmu: &Fmu,
    name: Option<&str>,
    fmu_type: ffi::fmi2Type,
    guid: Option<&str>,
    with_callbacks: bool,
) -> (bool, Vec<LogRecord>) {
    let callbacks = Callbacks::new();
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    let uri = CString::new(fmu.resource_uri()).unwrap();
    let f = fmu.raw();
    // SAFETY: every pointer is null or a valid NUL-terminated string / callback struct that
    // outlives the instance, which is freed below.
    let c = unsafe {
        (f.fmi2Instantiate)(
            name.as_ref().map_or(null(), |n| n.as_ptr()),
            fmu_type,
            guid.as_ref().map_or(null(), |g| g.as_ptr()),
            uri.as_ptr(),
            if with_callbacks {
                callbacks.as_ptr()
            } else {
                null()
            },
            ffi::fmi2False,
            ffi::fmi2True,
        )
    };
    let made = !c.is_null();
    if made {
        // SAFETY: a component of this library, freed once.
        unsafe { (f.fmi2FreeInstance)(c) };
    }
    (made, callbacks.take_log())
}

fn failed_instantiation_log(result: Result<Instance, ImportError>) -> Vec<LogRecord> {
    match result {
        Err(ImportError::InstantiateFailed { log, .. }) => log,
        Err(other) => panic!("expected InstantiateFailed, got {other}"),
        Ok(_) => panic!("fmi2Instantiate must return NULL"),
    }
}

#[test]
fn types_platform_and_version() {
    for which in Which::ALL {
        let fmu = open(which, "version");
        assert_eq!(fmu.types_platform(), "default", "{which:?}");
        assert_eq!(fmu.version(), "2.0", "{which:?}");
    }
}

#[test]
fn instantiate_refuses_wrong_guid_model_exchange_missing_name_and_callbacks() {
    for which in Which::ALL {
        let fmu = open(which, "instantiate");
        let guid = fmu.model_description().guid.clone();

        let wrong = "{00000000-0000-0000-0000-000000000000}";
        let log = failed_instantiation_log(fmu.instantiate_with_guid("wrong", wrong, false, true));
        expect_logged(
            &log,
            Status::Error,
            "fmi2Instantiate",
            &["GUID", wrong, &guid],
        );
        assert_eq!(log[0].instance_name, "wrong");

        // The other FMU's GUID is refused too: the binary belongs to its own description.
        let other = open(which.other(), "instantiate-other");
        let other_guid = other.model_description().guid.clone();
        let log =
            failed_instantiation_log(fmu.instantiate_with_guid("other", &other_guid, false, true));
        expect_logged(
            &log,
            Status::Error,
            "fmi2Instantiate",
            &["GUID", &other_guid],
        );

        // fmuType ModelExchange: an instance where the description declares <ModelExchange>,
        // NULL with a reason where it does not.
        let (made, log) =
            raw_instantiate(&fmu, Some("me"), ffi::fmi2ModelExchange, Some(&guid), true);
        if fmu.model_description().model_exchange.is_some() {
            assert!(made, "{which:?}: fmuType ModelExchange refused: {log:?}");
        } else {
            assert!(!made, "{which:?}: fmuType ModelExchange must give NULL");
            expect_logged(
                &log,
                Status::Error,
                "fmi2Instantiate",
                &["fmuType", "co-simulation"],
            );
        }

        let (made, log) = raw_instantiate(&fmu, Some("bad type"), 7, Some(&guid), true);
        assert!(!made);
        expect_logged(&log, Status::Error, "fmi2Instantiate", &["fmuType 7"]);

        let log = failed_instantiation_log(fmu.instantiate("", false, true));
        expect_logged(&log, Status::Error, "fmi2Instantiate", &["instanceName"]);

        let (made, log) = raw_instantiate(&fmu, None, ffi::fmi2CoSimulation, Some(&guid), true);
        assert!(!made, "a null instanceName must give NULL");
        expect_logged(&log, Status::Error, "fmi2Instantiate", &["instanceName"]);

        let (made, log) = raw_instantiate(&fmu, Some("no guid"), ffi::fmi2CoSimulation, None, true);
        assert!(!made, "a null GUID must give NULL");
        expect_logged(&log, Status::Error, "fmi2Instantiate", &["GUID"]);

        let (made, _) = raw_instantiate(
            &fmu,
            Some("no callbacks"),
            ffi::fmi2CoSimulation,
            Some(&guid),
            false,
        );
        assert!(!made, "a null callback struct must give NULL");

        // The correct call still works after all the refusals.
        let (made, log) =
            raw_instantiate(&fmu, Some("good"), ffi::fmi2CoSimulation, Some(&guid), true);
        assert!(made, "{log:?}");
    }
}

#[test]
fn null_and_freed_instance_pointers_are_refused_without_a_crash() {
    for which in Which::ALL {
        let fmu = open(which, "dead");
        let inst = initialized(&fmu, "alive");
        let f = *fmu.raw();
        let callbacks = Callbacks::new();
        let name = CString::new("dead").unwrap();
        let guid = CString::new(fmu.model_description().guid.clone()).unwrap();
        let uri = CString::new(fmu.resource_uri()).unwrap();
        let output = [vr(&fmu, which.output())];
        let mut value = [0.0];
        // SAFETY: valid arguments for fmi2Instantiate; afterwards the freed and the NULL
        // component are passed on purpose: the FMU must recognise them without using them.
        unsafe {
            let c = (f.fmi2Instantiate)(
                name.as_ptr(),
                ffi::fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                callbacks.as_ptr(),
                ffi::fmi2False,
                ffi::fmi2True,
            );
            assert!(!c.is_null());
            (f.fmi2FreeInstance)(c);
            for dead in [c, null_mut()] {
                assert_eq!(
                    (f.fmi2SetupExperiment)(dead, 0, 0.0, 0.0, 0, 0.0),
                    ffi::fmi2Error
                );
                assert_eq!((f.fmi2DoStep)(dead, 0.0, 1e-3, 0), ffi::fmi2Error);
                assert_eq!(
                    (f.fmi2GetReal)(dead, output.as_ptr(), 1, value.as_mut_ptr()),
                    ffi::fmi2Error
                );
                assert_eq!((f.fmi2Reset)(dead), ffi::fmi2Error);
                let mut state: ffi::fmi2FMUstate = null_mut();
                assert_eq!((f.fmi2GetFMUstate)(dead, &mut state), ffi::fmi2Error);
                assert!(state.is_null());
                (f.fmi2FreeInstance)(dead); // a second free is ignored
            }
        }
        // The live instance of the same library is unaffected.
        steps(&inst, 0.0, 1e-3, 2);
        assert!(inst.log().iter().all(|r| r.status != Status::Error));
    }
}

#[test]
fn guid_of_the_model_description_is_what_the_binary_accepts_and_differs_between_fmus() {
    let fmus: Vec<Loaded> = Which::ALL.into_iter().map(|w| open(w, "guid")).collect();
    let guids: BTreeSet<&str> = fmus
        .iter()
        .map(|f| f.model_description().guid.as_str())
        .collect();
    assert_eq!(guids.len(), fmus.len(), "the GUIDs must differ: {guids:?}");
    for fmu in &fmus {
        let guid = &fmu.model_description().guid;
        assert!(!guid.is_empty());
        let inst = fmu
            .instantiate_with_guid("guid", guid, false, true)
            .unwrap();
        start(&inst);
        steps(&inst, 0.0, 1e-3, 1);
    }
}

#[test]
fn full_sequence_reset_and_rerun_is_bit_identical_to_a_fresh_instance() {
    for which in Which::ALL {
        let fmu = open(which, "sequence");
        let run = |inst: &Instance| -> Vec<Vec<u64>> {
            assert_eq!(
                inst.setup_experiment(Some(1e-6), 0.0, Some(1.0)),
                Status::Ok
            );
            assert_eq!(inst.enter_initialization_mode(), Status::Ok);
            // A parameter with initial = exact is settable in initialization mode.
            if which.is_plant() {
                set_ok(inst, vr(&fmu, "tolerance"), 1e-7);
            } else {
                set_ok(inst, vr(&fmu, "omega"), 8.0 * std::f64::consts::PI);
            }
            assert_eq!(
                inst.exit_initialization_mode(),
                Status::Ok,
                "{:?}",
                inst.log()
            );
            let mut records = vec![record(&fmu, inst)];
            let (t, more) = drive(which, &fmu, inst, 0.0, 4e-3, 40);
            records.extend(more);
            // Integer and Boolean access in the same run.
            if !which.is_plant() {
                let mut reference = [0];
                assert_eq!(
                    inst.get_integer(&[vr(&fmu, "reference")], &mut reference)
                        .unwrap(),
                    Status::Ok
                );
                // controller.md: external/hold/step/quintic/sine; stewart.md has no step.
                let quintic = if which.is_stewart() { 3 } else { 4 };
                assert_eq!(
                    reference,
                    [quintic],
                    "{which:?}: reference defaults to quintic"
                );
                let mut leak = [true];
                assert_eq!(
                    inst.get_boolean(&[vr(&fmu, "leakage_compensation")], &mut leak)
                        .unwrap(),
                    Status::Ok
                );
                assert_eq!(leak, [false]);
            }
            assert_eq!(
                inst.get_real_status(StatusKind::LastSuccessfulTime),
                (Status::Ok, t)
            );
            assert_eq!(inst.terminate(), Status::Ok);
            // Values stay readable after fmi2Terminate.
            assert_eq!(record(&fmu, inst), *records.last().unwrap());
            records
        };

        let a = fmu.instantiate("a", false, false).unwrap();
        let first = run(&a);
        let changed = first.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(
            changed > 30,
            "{which:?}: the outputs must evolve ({changed} changes)"
        );
        assert_eq!(a.reset(), Status::Ok);
        let again = run(&a);
        let b = fmu.instantiate("b", false, false).unwrap();
        let fresh = run(&b);
        assert_eq!(first, again, "{which:?}: a run after fmi2Reset differs");
        assert_eq!(first, fresh, "{which:?}: a fresh instance differs");
        assert!(a
            .log()
            .iter()
            .chain(b.log().iter())
            .all(|r| r.status != Status::Error));
        drop(a); // fmi2FreeInstance
        drop(b);
    }
}

#[test]
fn wrong_call_orders_return_error_and_enter_the_error_state() {
    for which in Which::ALL {
        let fmu = open(which, "order");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = fmu.instantiate("order", false, true).unwrap();
        // `_initialized`: whether the error came after initialization (the same rules apply).
        let then_error_state_and_recover = |inst: &Instance, _initialized: bool| {
            assert_error_state(inst, input, output);
            reset_and_start(inst);
            steps(inst, 0.0, 1e-3, 2);
            assert_eq!(inst.reset(), Status::Ok);
        };

        let s = inst.do_step(0.0, 1e-3, true);
        expect_error(
            &inst,
            s,
            "fmi2DoStep",
            &["illegal call sequence", "instantiated"],
        );
        then_error_state_and_recover(&inst, false);

        let mut v = [0.0];
        let s = inst.get_real(&[output], &mut v).unwrap();
        expect_error(
            &inst,
            s,
            "fmi2GetReal",
            &["illegal call sequence", "instantiated"],
        );
        then_error_state_and_recover(&inst, false);

        let s = inst.terminate();
        expect_error(
            &inst,
            s,
            "fmi2Terminate",
            &["illegal call sequence", "instantiated"],
        );
        then_error_state_and_recover(&inst, false);

        let s = inst.exit_initialization_mode();
        expect_error(
            &inst,
            s,
            "fmi2ExitInitializationMode",
            &["illegal call sequence", "instantiated"],
        );
        then_error_state_and_recover(&inst, false);

        start(&inst);
        let s = inst.exit_initialization_mode();
        expect_error(
            &inst,
            s,
            "fmi2ExitInitializationMode",
            &["illegal call sequence", "stepComplete"],
        );
        then_error_state_and_recover(&inst, true);

        assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        let s = inst.setup_experiment(None, 0.0, None);
        expect_error(
            &inst,
            s,
            "fmi2SetupExperiment",
            &["illegal call sequence", "initializationMode"],
        );
        then_error_state_and_recover(&inst, false);

        // A fixed parameter after initialization: refused with the variable's name.
        start(&inst);
        let a_1 = vr(&fmu, "A_1");
        let before = get(&inst, a_1);
        let s = set(&inst, a_1, 7e-4);
        expect_error(
            &inst,
            s,
            "fmi2SetReal",
            &["A_1", "cannot be set", "stepComplete"],
        );
        assert_eq!(
            get(&inst, a_1),
            before,
            "the refused value must not be stored"
        );
        then_error_state_and_recover(&inst, true);

        start(&inst);
        let s = inst.cancel_step();
        expect_error(
            &inst,
            s,
            "fmi2CancelStep",
            &["illegal call sequence", "stepComplete"],
        );
        then_error_state_and_recover(&inst, true);

        // Status queries are not allowed before initialization.
        let (s, _) = inst.get_real_status(StatusKind::LastSuccessfulTime);
        expect_error(&inst, s, "fmi2GetRealStatus", &["illegal call sequence"]);
        then_error_state_and_recover(&inst, false);

        // After fmi2Terminate only get, reset, free and FMU-state calls remain.
        start(&inst);
        assert_eq!(inst.terminate(), Status::Ok);
        let s = inst.do_step(0.0, 1e-3, true);
        expect_error(
            &inst,
            s,
            "fmi2DoStep",
            &["illegal call sequence", "terminated"],
        );
        then_error_state_and_recover(&inst, true);
    }
}

#[test]
fn null_pointers_unknown_and_mistyped_value_references_are_errors() {
    for which in Which::ALL {
        let fmu = open(which, "null");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let boolean = vr(&fmu, which.boolean());
        let inst = initialized(&fmu, "null");
        inst.take_log();
        let f = *inst.functions();
        let c = inst.raw();
        let check = |status: ffi::fmi2Status, function: &str, needles: &[&str]| {
            expect_error(&inst, Status::from_raw(status), function, needles);
            assert_error_state(&inst, input, output);
            reset_and_start(&inst);
        };
        let vrs = [output];
        let mut real = [0.0f64];
        let mut int = [0i32];
        let mut boolv = [0i32];
        let mut text: [ffi::fmi2String; 1] = [null()];
        // SAFETY (all raw calls below): deliberate null pointers; every non-null pointer is
        // valid for the element count passed with it.
        unsafe {
            check(
                (f.fmi2GetReal)(c, null(), 1, real.as_mut_ptr()),
                "fmi2GetReal",
                &["vr", "null pointer"],
            );
            check(
                (f.fmi2GetReal)(c, vrs.as_ptr(), 1, null_mut()),
                "fmi2GetReal",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetInteger)(c, null(), 1, int.as_mut_ptr()),
                "fmi2GetInteger",
                &["vr", "null pointer"],
            );
            check(
                (f.fmi2GetInteger)(c, vrs.as_ptr(), 1, null_mut()),
                "fmi2GetInteger",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetBoolean)(c, null(), 1, boolv.as_mut_ptr()),
                "fmi2GetBoolean",
                &["vr", "null pointer"],
            );
            check(
                (f.fmi2GetString)(c, vrs.as_ptr(), 1, null_mut()),
                "fmi2GetString",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetString)(c, null(), 1, text.as_mut_ptr()),
                "fmi2GetString",
                &["vr", "null pointer"],
            );
            let one = [0.5f64];
            let ins = [input];
            check(
                (f.fmi2SetReal)(c, null(), 1, one.as_ptr()),
                "fmi2SetReal",
                &["vr", "null pointer"],
            );
            check(
                (f.fmi2SetReal)(c, ins.as_ptr(), 1, null()),
                "fmi2SetReal",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2SetInteger)(c, ins.as_ptr(), 1, null()),
                "fmi2SetInteger",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2SetBoolean)(c, ins.as_ptr(), 1, null()),
                "fmi2SetBoolean",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2SetString)(c, ins.as_ptr(), 1, null()),
                "fmi2SetString",
                &["value", "null pointer"],
            );
            let null_string: [ffi::fmi2String; 1] = [null()];
            check(
                (f.fmi2SetString)(c, ins.as_ptr(), 1, null_string.as_ptr()),
                "fmi2SetString",
                &["null pointer"],
            );
            check(
                (f.fmi2SetDebugLogging)(c, ffi::fmi2True, 2, null()),
                "fmi2SetDebugLogging",
                &["categories", "null pointer"],
            );
            check(
                (f.fmi2SetDebugLogging)(c, ffi::fmi2True, 1, null_string.as_ptr()),
                "fmi2SetDebugLogging",
                &["category", "null pointer"],
            );
            check(
                (f.fmi2GetFMUstate)(c, null_mut()),
                "fmi2GetFMUstate",
                &["FMUstate", "null pointer"],
            );
            check(
                (f.fmi2SetFMUstate)(c, null_mut()),
                "fmi2SetFMUstate",
                &["FMUstate", "null pointer"],
            );
            check(
                (f.fmi2FreeFMUstate)(c, null_mut()),
                "fmi2FreeFMUstate",
                &["FMUstate", "null pointer"],
            );
            let mut size = 0usize;
            check(
                (f.fmi2SerializedFMUstateSize)(c, null_mut(), &mut size),
                "fmi2SerializedFMUstateSize",
                &["FMUstate", "null pointer"],
            );
            let mut state: ffi::fmi2FMUstate = null_mut();
            assert_eq!((f.fmi2GetFMUstate)(c, &mut state), ffi::fmi2OK);
            check(
                (f.fmi2SerializedFMUstateSize)(c, state, null_mut()),
                "fmi2SerializedFMUstateSize",
                &["size", "null pointer"],
            );
            assert_eq!(
                (f.fmi2SerializedFMUstateSize)(c, state, &mut size),
                ffi::fmi2OK
            );
            assert!(size > 16);
            check(
                (f.fmi2SerializeFMUstate)(c, state, null_mut(), size),
                "fmi2SerializeFMUstate",
                &["serializedState", "null pointer"],
            );
            let mut buffer = vec![0 as c_char; size];
            check(
                (f.fmi2SerializeFMUstate)(c, state, buffer.as_mut_ptr(), size - 1),
                "fmi2SerializeFMUstate",
                &["size"],
            );
            assert_eq!(
                (f.fmi2SerializeFMUstate)(c, state, buffer.as_mut_ptr(), size),
                ffi::fmi2OK
            );
            check(
                (f.fmi2DeSerializeFMUstate)(c, buffer.as_ptr(), size, null_mut()),
                "fmi2DeSerializeFMUstate",
                &["FMUstate", "null pointer"],
            );
            let mut restored: ffi::fmi2FMUstate = null_mut();
            check(
                (f.fmi2DeSerializeFMUstate)(c, null(), size, &mut restored),
                "fmi2DeSerializeFMUstate",
                &["serializedState", "null pointer"],
            );
            assert!(restored.is_null());
            // Freeing a NULL state is a no-op (the pointer to it is valid).
            assert_eq!((f.fmi2FreeFMUstate)(c, &mut restored), ffi::fmi2OK);
            assert_eq!((f.fmi2FreeFMUstate)(c, &mut state), ffi::fmi2OK);
            assert!(
                state.is_null(),
                "fmi2FreeFMUstate must set *FMUstate = NULL"
            );
            check(
                (f.fmi2GetStatus)(c, ffi::fmi2DoStepStatus, null_mut()),
                "fmi2GetStatus",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetRealStatus)(c, ffi::fmi2LastSuccessfulTime, null_mut()),
                "fmi2GetRealStatus",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetIntegerStatus)(c, ffi::fmi2DoStepStatus, null_mut()),
                "fmi2GetIntegerStatus",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetBooleanStatus)(c, ffi::fmi2Terminated, null_mut()),
                "fmi2GetBooleanStatus",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2GetStringStatus)(c, ffi::fmi2PendingStatus, null_mut()),
                "fmi2GetStringStatus",
                &["value", "null pointer"],
            );
            check(
                (f.fmi2SetRealInputDerivatives)(c, ins.as_ptr(), 1, null(), one.as_ptr()),
                "fmi2SetRealInputDerivatives",
                &["null pointer"],
            );

            // n = 0 with null arrays is a valid empty call.
            assert_eq!((f.fmi2GetReal)(c, null(), 0, null_mut()), ffi::fmi2OK);
            assert_eq!((f.fmi2SetReal)(c, null(), 0, null()), ffi::fmi2OK);
            assert_eq!((f.fmi2GetInteger)(c, null(), 0, null_mut()), ffi::fmi2OK);
            assert_eq!((f.fmi2SetBoolean)(c, null(), 0, null()), ffi::fmi2OK);
            assert_eq!(
                (f.fmi2SetDebugLogging)(c, ffi::fmi2True, 0, null()),
                ffi::fmi2OK
            );
        }

        // Unknown and mistyped value references.
        let s = inst.get_real(&[99_999], &mut real).unwrap();
        check(s.to_raw(), "fmi2GetReal", &["99999"]);
        let s = inst.set_real(&[99_999], &[1.0]).unwrap();
        check(s.to_raw(), "fmi2SetReal", &["99999"]);
        let name = which.output();
        let s = inst.get_integer(&[output], &mut int).unwrap();
        check(s.to_raw(), "fmi2GetInteger", &[name, "Real", "Integer"]);
        let mut b = [false];
        let s = inst.get_boolean(&[output], &mut b).unwrap();
        check(s.to_raw(), "fmi2GetBoolean", &[name, "Boolean"]);
        let s = inst.get_real(&[boolean], &mut real).unwrap();
        check(s.to_raw(), "fmi2GetReal", &["Boolean", "Real"]);
        let s = inst.set_integer(&[input], &[1]).unwrap();
        check(s.to_raw(), "fmi2SetInteger", &[which.input(), "Real"]);
        // A good value before a bad reference in one call is not stored either.
        let before = get(&inst, input);
        let s = inst
            .set_real(&[input, 99_999], &[before + 1e-3, 1.0])
            .unwrap();
        expect_error(&inst, s, "fmi2SetReal", &["99999"]);
        assert_eq!(get(&inst, input), before);
        reset_and_start(&inst);

        // n = 0 through the safe API.
        assert_eq!(inst.get_real(&[], &mut []).unwrap(), Status::Ok);
        assert_eq!(inst.set_real(&[], &[]).unwrap(), Status::Ok);
        assert_eq!(inst.get_boolean(&[], &mut []).unwrap(), Status::Ok);
        assert_eq!(inst.set_integer(&[], &[]).unwrap(), Status::Ok);
        steps(&inst, 0.0, 1e-3, 1);
    }
}

#[test]
fn non_finite_values_are_refused_and_leave_the_value_unchanged() {
    for which in Which::ALL {
        let fmu = open(which, "nonfinite");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = initialized(&fmu, "nonfinite");
        let value = which.input_value();
        set_ok(&inst, input, value);
        let good = inst.get_fmu_state().unwrap();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let s = set(&inst, input, bad);
            expect_error(&inst, s, "fmi2SetReal", &[which.input(), "not finite"]);
            assert_eq!(
                get(&inst, input).to_bits(),
                value.to_bits(),
                "readable in the error state, unchanged"
            );
            assert_error_state(&inst, input, output);
            assert_eq!(
                inst.set_fmu_state(&good).unwrap(),
                Status::Ok,
                "{:?}",
                inst.log()
            );
            assert_eq!(get(&inst, input).to_bits(), value.to_bits());
        }
        steps(&inst, 0.0, 1e-3, 2);
        drop(good);

        // Parameters in the instantiated state; a call with one bad value stores nothing.
        let (p, q) = match which {
            Which::Plant => ("x_0", "tolerance"),
            Which::StewartPlant => ("m_pl", "tolerance"),
            Which::Controller | Which::StewartController => ("omega", "zeta"),
        };
        let (p, q) = (vr(&fmu, p), vr(&fmu, q));
        assert_eq!(inst.reset(), Status::Ok);
        start(&inst);
        let (p0, q0) = (get(&inst, p), get(&inst, q));
        assert_eq!(inst.reset(), Status::Ok);
        inst.take_log();
        let s = inst.set_real(&[p, q], &[p0 * 1.1, f64::NAN]).unwrap();
        expect_error(&inst, s, "fmi2SetReal", &["not finite"]);
        reset_and_start(&inst);
        assert_eq!((get(&inst, p), get(&inst, q)), (p0, q0));
    }
}

/// Sets each `(parameter, out-of-range value)`: refused with a logged fmi2Error naming the
/// parameter, the instance in the error state (`input`/`output` refused), the value not
/// stored after a reset; then reset for the next case.
fn each_refused_by_name(
    fmu: &Fmu,
    inst: &Instance,
    (input, output): (u32, u32),
    cases: &[(&str, f64)],
) {
    for &(name, value) in cases {
        let v = vr(fmu, name);
        let s = set(inst, v, value);
        expect_error(inst, s, "fmi2SetReal", &[&format!("`{name}`")]);
        assert_error_state(inst, input, output);
        reset_and_start(inst);
        assert_ne!(
            get(inst, v),
            value,
            "{name}: the refused value must not be stored"
        );
        assert_eq!(inst.reset(), Status::Ok);
    }
}

#[test]
fn plant_parameters_outside_their_physical_range_are_refused_by_name() {
    let fmu = open(Which::Plant, "ranges");
    let (input, output) = (vr(&fmu, "i_v"), vr(&fmu, "x_p"));
    let inst = fmu.instantiate("ranges", false, true).unwrap();
    let cases = [
        ("A_1", -1.0),
        ("beta", 0.0),
        ("K_0", -1.0),
        ("stroke", 0.0),
        ("x_0", 0.5),
    ];
    each_refused_by_name(&fmu, &inst, (input, output), &cases);
    // In range they are accepted, and a valid x_0 moves the equilibrium.
    set_ok(&inst, vr(&fmu, "x_0"), 0.2);
    start(&inst);
    assert!((get(&inst, output) - 0.2).abs() < 1e-9);
    // Refused in initialization mode as well (parameters are settable there).
    assert_eq!(inst.reset(), Status::Ok);
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    let s = set(&inst, vr(&fmu, "beta"), -1e9);
    expect_error(&inst, s, "fmi2SetReal", &["`beta`"]);
}

#[test]
fn stewart_plant_parameters_outside_their_physical_range_are_refused_by_name() {
    let which = Which::StewartPlant;
    let fmu = open(which, "ranges");
    let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
    let inst = fmu.instantiate("ranges", false, true).unwrap();
    let cases = [
        ("A_1", -1.0),
        ("beta", 0.0),
        ("K_0", -1.0),
        ("stroke", 0.0),
        ("m_pl", 0.0),
        ("I_zz", -1.0),
        ("r_a", 0.0),
        ("l_0", -1.0),
        ("beta_a", 0.0),
        ("beta_b", 1.2),
    ];
    each_refused_by_name(&fmu, &inst, (input, output), &cases);
    // In range they are accepted, and a valid initial pose moves the equilibrium.
    set_ok(&inst, vr(&fmu, "z_0"), 0.05);
    set_ok(&inst, vr(&fmu, "roll_0"), 0.02);
    start(&inst);
    assert!((get(&inst, vr(&fmu, "z")) - 0.05).abs() < 1e-9);
    assert!((get(&inst, vr(&fmu, "roll")) - 0.02).abs() < 1e-9);
    assert!(get(&inst, output) > 0.15, "leg 1 is longer above home");
    // Refused in initialization mode as well (parameters are settable there).
    assert_eq!(inst.reset(), Status::Ok);
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    let s = set(&inst, vr(&fmu, "beta"), -1e9);
    expect_error(&inst, s, "fmi2SetReal", &["`beta`"]);
}

#[test]
fn stewart_controller_parameters_outside_their_range_are_refused_by_name() {
    let which = Which::StewartController;
    let fmu = open(which, "ranges");
    let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
    let inst = fmu.instantiate("ranges", false, true).unwrap();
    for (name, value, tunable) in [
        ("omega", 0.0, true),
        ("zeta", -1.0, true),
        ("i_max", 0.0, true),
        ("duration", 0.0, false),
        ("m_pl", -1.0, false),
        ("r_b", 0.0, false),
        ("frequency", -1.0, false),
    ] {
        let v = vr(&fmu, name);
        let s = set(&inst, v, value);
        expect_error(&inst, s, "fmi2SetReal", &[name]);
        assert_error_state(&inst, input, output);
        reset_and_start(&inst);
        assert_ne!(get(&inst, v), value);
        // After initialization: refused as out of range (tunable) or as fixed, and the output
        // does not change.
        let i_v = get(&inst, output);
        let s = set(&inst, v, value);
        let why = if tunable { name } else { "cannot be set" };
        expect_error(&inst, s, "fmi2SetReal", &[name, why]);
        assert_eq!(get(&inst, output), i_v);
        assert_eq!(inst.reset(), Status::Ok);
    }
    // TaskReference has the items 1..4 (external, hold, quintic, sine).
    let reference = vr(&fmu, "reference");
    for bad in [9, 5, 0, -1] {
        let s = inst.set_integer(&[reference], &[bad]).unwrap();
        expect_error(&inst, s, "fmi2SetInteger", &["reference", &bad.to_string()]);
        assert_error_state(&inst, input, output);
        assert_eq!(inst.reset(), Status::Ok);
    }
    for (name, good) in [("reference", 4), ("flow_velocity", 1)] {
        assert_eq!(
            inst.set_integer(&[vr(&fmu, name)], &[good]).unwrap(),
            Status::Ok,
            "{name}"
        );
    }
    let s = inst
        .set_integer(&[vr(&fmu, "flow_velocity")], &[3])
        .unwrap();
    expect_error(&inst, s, "fmi2SetInteger", &["flow_velocity", "3"]);
}

#[test]
fn controller_parameters_outside_their_range_are_refused_by_name() {
    let fmu = open(Which::Controller, "ranges");
    let (input, output) = (vr(&fmu, "x_p"), vr(&fmu, "i_v"));
    let inst = fmu.instantiate("ranges", false, true).unwrap();
    let cases: [(&str, f64); 4] = [
        ("omega", 0.0),
        ("zeta", -1.0),
        ("i_max", 0.0),
        ("duration", 0.0),
    ];
    for (name, value) in cases {
        let v = vr(&fmu, name);
        let s = set(&inst, v, value);
        expect_error(&inst, s, "fmi2SetReal", &[name]);
        assert_error_state(&inst, input, output);
        reset_and_start(&inst);
        assert_ne!(get(&inst, v), value);
        // Tunable: also refused after initialization, and the output does not change.
        let i_v = get(&inst, output);
        let s = set(&inst, v, value);
        expect_error(&inst, s, "fmi2SetReal", &[name]);
        assert_eq!(get(&inst, output), i_v);
        assert_eq!(inst.reset(), Status::Ok);
    }
    let reference = vr(&fmu, "reference");
    for bad in [9, 0, -1] {
        let s = inst.set_integer(&[reference], &[bad]).unwrap();
        expect_error(&inst, s, "fmi2SetInteger", &["reference", &bad.to_string()]);
        assert_error_state(&inst, input, output);
        assert_eq!(inst.reset(), Status::Ok);
    }
    for (name, good) in [
        ("reference", 5),
        ("flow_velocity", 1),
        ("reference_space", 3),
    ] {
        assert_eq!(
            inst.set_integer(&[vr(&fmu, name)], &[good]).unwrap(),
            Status::Ok,
            "{name}"
        );
    }
    let s = inst
        .set_integer(&[vr(&fmu, "reference_space")], &[4])
        .unwrap();
    expect_error(&inst, s, "fmi2SetInteger", &["reference_space", "4"]);
}

#[test]
fn do_step_arguments_and_stop_time_are_checked() {
    for which in Which::ALL {
        let fmu = open(which, "dostep");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = initialized(&fmu, "dostep");
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let s = inst.do_step(0.0, h, true);
            expect_error(&inst, s, "fmi2DoStep", &["communicationStepSize"]);
            assert_error_state(&inst, input, output);
            reset_and_start(&inst);
        }
        let s = inst.do_step(f64::NAN, 1e-3, true);
        expect_error(&inst, s, "fmi2DoStep", &["currentCommunicationPoint"]);
        reset_and_start(&inst);

        let t = steps(&inst, 0.0, 1e-3, 3);
        for wrong in [0.0, t + 1e-3, t - 1e-4] {
            let s = inst.do_step(wrong, 1e-3, true);
            expect_error(
                &inst,
                s,
                "fmi2DoStep",
                &["currentCommunicationPoint", "not the FMU's time"],
            );
            assert_error_state(&inst, input, output);
            reset_and_start(&inst);
            steps(&inst, 0.0, 1e-3, 3);
        }

        // Stop time: stepping up to it is fine, past it is an error.
        assert_eq!(inst.reset(), Status::Ok);
        start_with(&inst, Some(0.01));
        let t = steps(&inst, 0.0, 5e-3, 2);
        let s = inst.do_step(t, 1e-3, true);
        expect_error(&inst, s, "fmi2DoStep", &["stopTime"]);
        assert_error_state(&inst, input, output);
        assert_eq!(inst.reset(), Status::Ok);
        start_with(&inst, Some(0.01));
        let s = inst.do_step(0.0, 0.02, true);
        expect_error(&inst, s, "fmi2DoStep", &["stopTime"]);

        // fmi2SetupExperiment checks its own arguments.
        assert_eq!(inst.reset(), Status::Ok);
        let s = inst.setup_experiment(None, 1.0, Some(0.5));
        expect_error(&inst, s, "fmi2SetupExperiment", &["stopTime"]);
        assert_eq!(inst.reset(), Status::Ok);
        let s = inst.setup_experiment(Some(-1.0), 0.0, None);
        expect_error(&inst, s, "fmi2SetupExperiment", &["tolerance"]);
        assert_eq!(inst.reset(), Status::Ok);
        let s = inst.setup_experiment(None, f64::INFINITY, None);
        expect_error(&inst, s, "fmi2SetupExperiment", &["startTime"]);

        // A non-zero start time shifts the FMU's time.
        assert_eq!(inst.reset(), Status::Ok);
        assert_eq!(inst.setup_experiment(None, 2.5, None), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
        let s = inst.do_step(0.0, 1e-3, true);
        expect_error(&inst, s, "fmi2DoStep", &["not the FMU's time"]);
        assert_eq!(inst.reset(), Status::Ok);
        assert_eq!(inst.setup_experiment(None, 2.5, None), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
        let t = steps(&inst, 2.5, 1e-3, 2);
        assert_eq!(
            inst.get_real_status(StatusKind::LastSuccessfulTime),
            (Status::Ok, t)
        );
    }
}

/// Drives `inst` (in stepComplete at t = 0) so that the model logs a warning in the next
/// steps: plant cavitation at full valve opening (every leg of the platform), controller
/// saturation for a large error (every leg fully retracted, 150 mm from the home reference).
fn provoke_warning(which: Which, fmu: &Fmu, inst: &Instance) {
    let all = |name: &str| -> Vec<u32> {
        if which.is_stewart() {
            (1..=6).map(|k| vr(fmu, &format!("{name}[{k}]"))).collect()
        } else {
            vec![vr(fmu, name)]
        }
    };
    if which.is_plant() {
        let i_v = all("i_v");
        assert_eq!(
            inst.set_real(&i_v, &vec![0.015; i_v.len()]).unwrap(),
            Status::Ok
        );
        steps(inst, 0.0, 0.01, 4);
    } else {
        let x_p = all("x_p");
        assert_eq!(
            inst.set_real(&x_p, &vec![0.0; x_p.len()]).unwrap(),
            Status::Ok
        );
        steps(inst, 0.0, 1e-3, 2);
    }
}

fn warnings(log: &[LogRecord]) -> usize {
    log.iter().filter(|r| r.status == Status::Warning).count()
}

fn traces(log: &[LogRecord]) -> usize {
    log.iter().filter(|r| r.category == "logCalls").count()
}

#[test]
fn debug_logging_categories_filter_what_reaches_the_logger() {
    for which in Which::ALL {
        let fmu = open(which, "logging");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let categories: Vec<String> = fmu
            .model_description()
            .log_categories
            .iter()
            .map(|c| c.name.clone())
            .collect();
        for needed in [
            "logEvents",
            "logStatusWarning",
            "logStatusError",
            "logCalls",
        ] {
            assert!(
                categories.iter().any(|c| c == needed),
                "{which:?} declares no {needed}"
            );
        }

        // Logging on at instantiation: the warning arrives, filed under logStatusWarning.
        let loud = initialized(&fmu, "loud");
        provoke_warning(which, &fmu, &loud);
        let log = loud.take_log();
        assert!(warnings(&log) > 0, "{which:?}: no warning logged: {log:#?}");
        assert!(log
            .iter()
            .filter(|r| r.status == Status::Warning)
            .all(|r| r.category == "logStatusWarning"));
        assert!(
            traces(&log) > 0,
            "loggingOn = true enables every category, logCalls too"
        );

        // Unknown category: error naming it, and the error state.
        let s = loud.set_debug_logging(true, &["logNoSuchThing"]).unwrap();
        expect_error(
            &loud,
            s,
            "fmi2SetDebugLogging",
            &["logNoSuchThing", "unknown"],
        );
        assert_error_state(&loud, input, output);
        reset_and_start(&loud);
        for c in &categories {
            assert_eq!(
                loud.set_debug_logging(true, &[c.as_str()]).unwrap(),
                Status::Ok,
                "{c}"
            );
        }
        // Everything off: no warning, no trace.
        assert_eq!(loud.reset(), Status::Ok);
        start(&loud);
        assert_eq!(loud.set_debug_logging(false, &[]).unwrap(), Status::Ok);
        loud.take_log();
        provoke_warning(which, &fmu, &loud);
        let log = loud.take_log();
        assert_eq!((warnings(&log), traces(&log)), (0, 0), "{log:#?}");

        // Logging off at instantiation: the warning is not logged, an error is.
        let quiet = fmu.instantiate("quiet", false, false).unwrap();
        start(&quiet);
        provoke_warning(which, &fmu, &quiet);
        let log = quiet.take_log();
        assert!(
            log.is_empty(),
            "{which:?}: loggingOn = false must suppress {log:#?}"
        );
        let s = quiet.do_step(1.0, 0.0, true);
        expect_error(&quiet, s, "fmi2DoStep", &["communicationStepSize"]);

        // Only logCalls: doStep calls are traced with their arguments, nothing else is logged
        // (FMI 2.0 §2.1.5: with nCategories > 0 only the listed categories are output).
        let calls = fmu.instantiate("calls", false, false).unwrap();
        assert_eq!(
            calls.set_debug_logging(true, &["logCalls"]).unwrap(),
            Status::Ok
        );
        start(&calls);
        calls.take_log();
        provoke_warning(which, &fmu, &calls);
        let log = calls.take_log();
        assert!(
            log.iter().any(|r| r.category == "logCalls"
                && r.status == Status::Ok
                && r.message.contains("fmi2DoStep")
                && r.message.contains("currentCommunicationPoint=0")),
            "{which:?}: doStep not traced: {log:#?}"
        );
        assert_eq!(
            warnings(&log),
            0,
            "{which:?}: only logCalls was enabled: {log:#?}"
        );
        assert_eq!(
            calls.set_debug_logging(false, &["logCalls"]).unwrap(),
            Status::Ok
        );
        steps(&calls, get_time(&calls), 1e-3, 1);
        assert_eq!(traces(&calls.take_log()), 0, "logCalls was switched off");

        // Only logStatusWarning: the warning, but no traces.
        let warn = fmu.instantiate("warn", false, false).unwrap();
        assert_eq!(
            warn.set_debug_logging(true, &["logStatusWarning"]).unwrap(),
            Status::Ok
        );
        start(&warn);
        provoke_warning(which, &fmu, &warn);
        let log = warn.take_log();
        assert!(warnings(&log) > 0, "{which:?}: {log:#?}");
        assert_eq!(
            traces(&log),
            0,
            "{which:?}: only logStatusWarning was enabled: {log:#?}"
        );
    }
}

fn get_time(inst: &Instance) -> f64 {
    let (s, t) = inst.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    t
}

#[test]
fn percent_signs_in_names_and_messages_arrive_verbatim() {
    for which in Which::ALL {
        let fmu = open(which, "percent");
        let name = "%s%d%n%x%%";
        let inst = initialized(&fmu, name);
        steps(&inst, 0.0, 1e-3, 1);
        let s = inst.set_debug_logging(true, &["%s%n%p"]).unwrap();
        let log = inst.take_log();
        assert_eq!(s, Status::Error);
        assert!(!log.is_empty());
        assert!(log.iter().all(|r| r.instance_name == name), "{log:#?}");
        expect_logged(&log, Status::Error, "fmi2SetDebugLogging", &["\"%s%n%p\""]);

        // User text in a GUID comes back verbatim too.
        let guid = "{%s%s%s%n-%d}";
        let log = failed_instantiation_log(fmu.instantiate_with_guid("%n%n", guid, false, true));
        expect_logged(&log, Status::Error, "fmi2Instantiate", &[guid]);
        assert_eq!(log[0].instance_name, "%n%n");
    }
}

#[test]
fn fmu_state_get_and_set_continue_bit_for_bit() {
    for which in Which::ALL {
        let fmu = open(which, "state");
        let inst = initialized(&fmu, "state");
        let inputs: Vec<u32> = signals(which)
            .iter()
            .map(|(name, _)| vr(&fmu, name))
            .collect();
        let initial = record(&fmu, &inst);
        let (t, _) = drive(which, &fmu, &inst, 0.0, 0.01, 30);
        let saved = inst.get_fmu_state().unwrap();
        let saved_inputs = bits(&get_all(&inst, &inputs));
        let (t_end, first) = drive(which, &fmu, &inst, t, 0.01, 30);
        assert!((t_end - 0.6).abs() < 1e-9);
        assert_eq!(inst.set_fmu_state(&saved).unwrap(), Status::Ok);
        assert_eq!(
            get_time(&inst),
            t,
            "{which:?}: the time is part of the state"
        );
        assert_eq!(
            bits(&get_all(&inst, &inputs)),
            saved_inputs,
            "{which:?}: inputs are part of the state"
        );
        let (t_again, second) = drive(which, &fmu, &inst, t, 0.01, 30);
        assert_eq!(t_again, t_end);
        assert_eq!(
            first, second,
            "{which:?}: restoring an FMU state must continue bit for bit"
        );
        // And once more, from the same state (it is not consumed by fmi2SetFMUstate).
        assert_eq!(inst.set_fmu_state(&saved).unwrap(), Status::Ok);
        let (_, third) = drive(which, &fmu, &inst, t, 0.01, 30);
        assert_eq!(first, third, "{which:?}");
        assert_ne!(
            record(&fmu, &inst),
            initial,
            "{which:?}: the outputs did not move"
        );
        if which == Which::Plant {
            let x_p = get(&inst, vr(&fmu, "x_p"));
            assert!(x_p > 0.11, "the piston moved: {x_p}");
        }
        assert!(
            inst.log().iter().all(|r| r.status != Status::Error),
            "{which:?}"
        );
        assert_eq!(inst.free_fmu_state(saved).unwrap(), Status::Ok);
    }
}

#[test]
fn serialized_states_continue_bit_for_bit_in_any_instance() {
    for which in Which::ALL {
        let fmu = open(which, "serialize");
        let inst = initialized(&fmu, "serialize");
        let (t, _) = drive(which, &fmu, &inst, 0.0, 0.01, 15);
        let state = inst.get_fmu_state().unwrap();
        let bytes = inst.serialize_fmu_state(&state).unwrap();
        drop(state);
        let (_, first) = drive(which, &fmu, &inst, t, 0.01, 15);

        let restored = inst.deserialize_fmu_state(&bytes).unwrap();
        assert_eq!(
            inst.serialize_fmu_state(&restored).unwrap(),
            bytes,
            "round trip"
        );
        assert_eq!(inst.set_fmu_state(&restored).unwrap(), Status::Ok);
        let (_, second) = drive(which, &fmu, &inst, t, 0.01, 15);
        assert_eq!(first, second, "{which:?}: after deserialize");

        // Another instance, and another copy of the library, continue identically.
        let other = fmu.instantiate("other", false, true).unwrap();
        let state = other.deserialize_fmu_state(&bytes).unwrap();
        assert_eq!(other.set_fmu_state(&state).unwrap(), Status::Ok);
        let (_, third) = drive(which, &fmu, &other, t, 0.01, 15);
        assert_eq!(first, third, "{which:?}: in another instance");
        let copy = open(which, "serialize-copy");
        let far = copy.instantiate("far", false, true).unwrap();
        let state = far.deserialize_fmu_state(&bytes).unwrap();
        assert_eq!(far.set_fmu_state(&state).unwrap(), Status::Ok);
        let (_, fourth) = drive(which, &copy, &far, t, 0.01, 15);
        assert_eq!(first, fourth, "{which:?}: in another copy of the library");
    }
}

#[test]
fn corrupted_serialized_states_are_refused_and_the_instance_recovers() {
    for which in Which::ALL {
        let fmu = open(which, "corrupt");
        let inst = initialized(&fmu, "corrupt");
        let outputs = real_outputs(&fmu);
        let (t, _) = drive(which, &fmu, &inst, 0.0, 0.01, 10);
        let good = inst.get_fmu_state().unwrap();
        let bytes = inst.serialize_fmu_state(&good).unwrap();
        assert_eq!(&bytes[..4], b"SFMU");
        let now = get_all(&inst, &outputs);
        let (_, expected) = drive(which, &fmu, &inst, t, 0.01, 5);
        assert_eq!(inst.set_fmu_state(&good).unwrap(), Status::Ok);

        let foreign = {
            let other = open(which.other(), "corrupt-other");
            let o = initialized(&other, "other");
            let s = o.get_fmu_state().unwrap();
            o.serialize_fmu_state(&s).unwrap()
        };
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 0x10;
        // The next format version, which this build cannot read.
        let next = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) + 1;
        let next_format = format!("format {next}");
        let mut version = bytes.clone();
        version[4..8].copy_from_slice(&next.to_le_bytes());
        reseal(&mut version);
        let mut magic = bytes.clone();
        magic[0] = b'X';
        let cases: [(&str, &[u8], &[&str]); 6] = [
            ("truncated", &bytes[..bytes.len() - 1], &["checksum"]),
            ("short", &bytes[..12], &["not a serialized state"]),
            ("flipped", &flipped, &["checksum"]),
            (
                "version",
                &version,
                &[next_format.as_str(), "not supported"],
            ),
            ("magic", &magic, &["magic"]),
            (
                "other FMU",
                &foreign,
                &["belongs to", which.other().identifier()],
            ),
        ];
        for (label, bad, needles) in cases {
            match inst.deserialize_fmu_state(bad) {
                Err(ImportError::CallFailed {
                    status: Status::Error,
                    ..
                }) => {}
                Err(e) => panic!("{which:?} {label}: {e}"),
                Ok(_) => panic!("{which:?} {label}: a corrupted state was accepted"),
            }
            let log = inst.take_log();
            expect_logged(&log, Status::Error, "fmi2DeSerializeFMUstate", needles);
            assert_eq!(
                bits(&get_all(&inst, &outputs)),
                bits(&now),
                "{label}: the state changed"
            );
            assert_error_state(&inst, vr(&fmu, which.input()), outputs[0]);
            assert_eq!(
                inst.set_fmu_state(&good).unwrap(),
                Status::Ok,
                "{label}: recovery"
            );
        }
        let (_, after) = drive(which, &fmu, &inst, t, 0.01, 5);
        assert_eq!(
            after, expected,
            "{which:?}: continues as if nothing happened"
        );
    }
}

#[test]
fn fmu_state_pointer_misuse_is_an_error_not_a_crash() {
    for which in Which::ALL {
        let fmu = open(which, "misuse");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let a = initialized(&fmu, "a");
        let b = initialized(&fmu, "b");
        let f = *a.functions();
        // SAFETY (all raw calls below): the pointers passed are either states these instances
        // handed out, a freed or foreign state (which the FMU must recognise without
        // dereferencing) or valid out-pointers.
        unsafe {
            let mut state: ffi::fmi2FMUstate = null_mut();
            assert_eq!((f.fmi2GetFMUstate)(a.raw(), &mut state), ffi::fmi2OK);
            assert!(!state.is_null());
            let dangling = state;

            // A state of instance a is foreign to instance b.
            let s = Status::from_raw((f.fmi2SetFMUstate)(b.raw(), state));
            expect_error(&b, s, "fmi2SetFMUstate", &["not a state of this instance"]);
            assert_error_state(&b, input, output);
            reset_and_start(&b);
            let mut copy = state;
            let s = Status::from_raw((f.fmi2FreeFMUstate)(b.raw(), &mut copy));
            expect_error(&b, s, "fmi2FreeFMUstate", &["not a state of this instance"]);
            reset_and_start(&b);
            let mut size = 0usize;
            let s = Status::from_raw((f.fmi2SerializedFMUstateSize)(b.raw(), state, &mut size));
            expect_error(
                &b,
                s,
                "fmi2SerializedFMUstateSize",
                &["not a state of this instance"],
            );
            reset_and_start(&b);
            // fmi2GetFMUstate into *FMUstate = a foreign state must not overwrite it.
            let mut into = state;
            let s = Status::from_raw((f.fmi2GetFMUstate)(b.raw(), &mut into));
            expect_error(
                &b,
                s,
                "fmi2GetFMUstate",
                &["neither NULL nor a state of this instance"],
            );
            reset_and_start(&b);
            // An address that was never a state.
            let mut junk = [0u64; 8];
            let s = Status::from_raw((f.fmi2SetFMUstate)(b.raw(), junk.as_mut_ptr().cast()));
            expect_error(&b, s, "fmi2SetFMUstate", &["not a state of this instance"]);
            reset_and_start(&b);

            // a's state is still intact and usable by a.
            assert_eq!((f.fmi2SetFMUstate)(a.raw(), state), ffi::fmi2OK);
            assert_eq!((f.fmi2FreeFMUstate)(a.raw(), &mut state), ffi::fmi2OK);
            assert!(state.is_null());

            // Freed twice, or used after free.
            let mut again = dangling;
            let s = Status::from_raw((f.fmi2FreeFMUstate)(a.raw(), &mut again));
            expect_error(
                &a,
                s,
                "fmi2FreeFMUstate",
                &["not a state of this instance (or was freed)"],
            );
            assert_error_state(&a, input, output);
            reset_and_start(&a);
            let s = Status::from_raw((f.fmi2SetFMUstate)(a.raw(), dangling));
            expect_error(&a, s, "fmi2SetFMUstate", &["was freed"]);
            reset_and_start(&a);
        }

        // fmi2GetFMUstate into an existing state overwrites it in place.
        let t1 = steps(&a, 0.0, 1e-3, 2);
        let mut state = a.get_fmu_state().unwrap();
        let pointer = state.raw();
        let t2 = steps(&a, t1, 1e-3, 3);
        let at_t2 = record(&fmu, &a);
        assert_eq!(a.update_fmu_state(&mut state).unwrap(), Status::Ok);
        assert_eq!(state.raw(), pointer, "overwritten in place");
        steps(&a, t2, 1e-3, 3);
        assert_eq!(a.set_fmu_state(&state).unwrap(), Status::Ok);
        assert_eq!(get_time(&a), t2);
        assert_eq!(record(&fmu, &a), at_t2);
        steps(&a, t2, 1e-3, 1);
        // The importer refuses to pass a state to the wrong instance before any FMU call.
        assert!(matches!(
            b.set_fmu_state(&state),
            Err(ImportError::ForeignFmuState { .. })
        ));
    }
}

#[test]
fn status_queries_report_the_last_successful_time_and_discard_the_rest() {
    for which in Which::ALL {
        let fmu = open(which, "status");
        let inst = initialized(&fmu, "status");
        let t = steps(&inst, 0.0, 2e-3, 3);
        inst.take_log();
        assert_eq!(
            inst.get_real_status(StatusKind::LastSuccessfulTime),
            (Status::Ok, t)
        );
        assert_eq!(
            inst.get_boolean_status(StatusKind::Terminated),
            (Status::Ok, false)
        );
        assert_eq!(inst.get_status(StatusKind::DoStepStatus).0, Status::Discard);
        assert_eq!(
            inst.get_integer_status(StatusKind::DoStepStatus).0,
            Status::Discard
        );
        assert_eq!(
            inst.get_string_status(StatusKind::PendingStatus),
            (Status::Discard, None)
        );
        assert_eq!(
            inst.get_real_status(StatusKind::Terminated).0,
            Status::Discard
        );
        assert_eq!(
            inst.get_boolean_status(StatusKind::LastSuccessfulTime).0,
            Status::Discard
        );
        let log = inst.take_log();
        for function in [
            "fmi2GetStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetStringStatus",
        ] {
            expect_logged(&log, Status::Discard, function, &["not available"]);
        }
        assert!(log.iter().all(|r| r.status != Status::Error), "{log:#?}");
        // Discard is not an error: stepping continues.
        let t = steps(&inst, t, 2e-3, 1);
        assert_eq!(
            inst.get_real_status(StatusKind::LastSuccessfulTime),
            (Status::Ok, t)
        );
    }
}

/// Asserts the Discard of a failed step and what the standard allows afterwards.
fn check_failed_step(which: Which, fmu: &Fmu, inst: &Instance, t: f64, h: f64) {
    let s = inst.do_step(t, h, true);
    let log = inst.take_log();
    assert_eq!(s, Status::Discard, "{which:?}: {log:#?}");
    expect_logged(
        &log,
        Status::Discard,
        "fmi2DoStep",
        &["last successful time"],
    );
    let (s, reached) = inst.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    assert!(
        (t..t + h).contains(&reached),
        "{which:?}: LastSuccessfulTime {reached} outside [{t}, {})",
        t + h
    );
    assert_eq!(
        inst.get_boolean_status(StatusKind::Terminated),
        (Status::Ok, true)
    );
    assert_eq!(inst.get_status(StatusKind::DoStepStatus).0, Status::Discard);
    // Outputs stay readable in stepFailed; another step is illegal, terminate is allowed.
    get_all(inst, &real_outputs(fmu));
    let failed = inst.get_fmu_state().unwrap();
    let s = inst.do_step(reached, h, true);
    expect_error(
        inst,
        s,
        "fmi2DoStep",
        &["illegal call sequence", "stepFailed"],
    );
    assert_eq!(inst.set_fmu_state(&failed).unwrap(), Status::Ok);
    assert_eq!(
        inst.get_boolean_status(StatusKind::Terminated),
        (Status::Ok, true)
    );
    assert_eq!(inst.terminate(), Status::Ok, "{:?}", inst.log());
    assert_eq!(inst.reset(), Status::Ok);
}

#[test]
fn failed_steps_return_discard_with_last_successful_time_and_terminated() {
    // Plant: an absurd mechanism (piston mass 1e-300 kg, no inertias) makes the derivative
    // overflow within the step.
    let fmu = open(Which::Plant, "discard");
    let inst = fmu.instantiate("discard", false, true).unwrap();
    for (name, value) in [
        ("m_p", 1e-300),
        ("J_beam", 0.0),
        ("J_cyl", 0.0),
        ("m_load", 0.0),
    ] {
        set_ok(&inst, vr(&fmu, name), value);
    }
    start(&inst);
    set_ok(&inst, vr(&fmu, "i_v"), 0.015);
    inst.take_log();
    check_failed_step(Which::Plant, &fmu, &inst, 0.0, 1.0);

    // Controller: a sine in tip space whose amplitude leaves the reachable range (|y| > r_3):
    // y = 10·sin(2π·t) is 1.25 m at t = 0.02 s and 1.82 m at 0.03 s, so the third 10 ms step
    // is discarded (its end point has no outputs).
    let fmu = open(Which::Controller, "discard");
    let inst = fmu.instantiate("discard", false, true).unwrap();
    assert_eq!(
        inst.set_integer(
            &[vr(&fmu, "reference"), vr(&fmu, "reference_space")],
            &[5, 3]
        )
        .unwrap(),
        Status::Ok
    );
    for (name, value) in [
        ("x_start", 0.0),
        ("x_end", 0.0),
        ("t_start", 0.0),
        ("amplitude", 10.0),
    ] {
        set_ok(&inst, vr(&fmu, name), value);
    }
    start(&inst);
    let t = steps(&inst, 0.0, 0.01, 2);
    inst.take_log();
    check_failed_step(Which::Controller, &fmu, &inst, t, 0.01);

    // Stewart platform: a platform of 1e-300 kg under full current on every leg.
    let which = Which::StewartPlant;
    let fmu = open(which, "discard");
    let inst = fmu.instantiate("discard", false, true).unwrap();
    set_ok(&inst, vr(&fmu, "m_pl"), 1e-300);
    start(&inst);
    let i_v: Vec<u32> = (1..=6).map(|k| vr(&fmu, &format!("i_v[{k}]"))).collect();
    assert_eq!(inst.set_real(&i_v, &[0.015; 6]).unwrap(), Status::Ok);
    inst.take_log();
    check_failed_step(which, &fmu, &inst, 0.0, 1.0);

    // Stewart controller: a heave sine of 10 mm (well inside the workspace) at 1e300 Hz from
    // t_start = 25 ms: its acceleration is infinite, so the third 10 ms step (its end point
    // has no finite outputs) is discarded.
    let which = Which::StewartController;
    let fmu = open(which, "discard");
    let inst = fmu.instantiate("discard", false, true).unwrap();
    assert_eq!(
        inst.set_integer(&[vr(&fmu, "reference")], &[4]).unwrap(),
        Status::Ok
    );
    for (name, value) in [
        ("amplitude_z", 0.01),
        ("t_start", 0.025),
        ("frequency", 1e300),
    ] {
        set_ok(&inst, vr(&fmu, name), value);
    }
    start(&inst);
    let t = steps(&inst, 0.0, 0.01, 2);
    inst.take_log();
    check_failed_step(which, &fmu, &inst, t, 0.01);
}

#[test]
fn directional_and_output_derivatives_are_not_provided() {
    for which in Which::ALL {
        let fmu = open(which, "derivatives");
        let cs = fmu.co_simulation().clone();
        if cs.max_output_derivative_order > 0 {
            continue; // plant_directional_and_output_derivatives
        }
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = initialized(&fmu, "derivatives");
        if !cs.provides_directional_derivative {
            let mut dz = [0.0];
            let s = inst
                .get_directional_derivative(&[output], &[input], &[1.0], &mut dz)
                .unwrap();
            expect_error(&inst, s, "fmi2GetDirectionalDerivative", &["not provided"]);
            assert_error_state(&inst, input, output);
        }
        reset_and_start(&inst);
        steps(&inst, 0.0, 1e-3, 1);
        let mut dy = [0.0];
        let s = inst
            .get_real_output_derivatives(&[output], &[1], &mut dy)
            .unwrap();
        expect_error(&inst, s, "fmi2GetRealOutputDerivatives", &["not provided"]);
        assert_error_state(&inst, input, output);
    }
}

/// The plant's partial derivatives in co-simulation: x_p's rate is the output v_p (to
/// rounding), x_p does not depend on i_v directly (its directional derivative is exactly 0),
/// p_P does; a parameter is no Known, in any state the call is refused by name.
#[test]
fn plant_directional_and_output_derivatives() {
    let fmu = open(Which::Plant, "derivatives");
    let cs = fmu.co_simulation().clone();
    assert!(cs.provides_directional_derivative);
    assert_eq!(cs.max_output_derivative_order, 1);
    let (i_v, x_p, v_p, p_pp) = (
        vr(&fmu, "i_v"),
        vr(&fmu, "x_p"),
        vr(&fmu, "v_p"),
        vr(&fmu, "p_P"),
    );
    let inst = initialized(&fmu, "derivatives");
    assert_eq!(inst.set_real(&[i_v], &[4e-3]).unwrap(), Status::Ok);
    steps(&inst, 0.0, 1e-3, 20);
    let mut rate = [0.0];
    let s = inst
        .get_real_output_derivatives(&[x_p], &[1], &mut rate)
        .unwrap();
    assert_eq!(s, Status::Ok);
    let mut v = [0.0];
    assert_eq!(inst.get_real(&[v_p], &mut v).unwrap(), Status::Ok);
    assert!(v[0] > 1e-3, "the piston should be moving: {v:?}");
    assert!(
        (rate[0] - v[0]).abs() <= 1e-15 * v[0].abs(),
        "{rate:?} vs {v:?}"
    );
    let mut d = [0.0, 0.0];
    let s = inst
        .get_directional_derivative(&[x_p, p_pp], &[i_v], &[1.0], &mut d)
        .unwrap();
    assert_eq!(s, Status::Ok);
    assert_eq!(d[0], 0.0);
    assert!(d[1].is_finite() && d[1] != 0.0, "{d:?}");
    let beta = vr(&fmu, "beta");
    let s = inst
        .get_directional_derivative(&[x_p], &[beta], &[1.0], &mut d[..1])
        .unwrap();
    expect_error(
        &inst,
        s,
        "fmi2GetDirectionalDerivative",
        &["beta", "neither a continuous state nor an input"],
    );
    reset_and_start(&inst);
    steps(&inst, 0.0, 1e-3, 1);
    let s = inst
        .get_real_output_derivatives(&[x_p], &[2], &mut rate)
        .unwrap();
    expect_error(
        &inst,
        s,
        "fmi2GetRealOutputDerivatives",
        &["order 2", "maxOutputDerivativeOrder = 1"],
    );
}

#[test]
fn plant_input_derivatives_ramp_the_current_within_a_step() {
    let fmu = open(Which::Plant, "ramp");
    let (i_v, x_p) = (vr(&fmu, "i_v"), vr(&fmu, "x_p"));
    assert!(fmu.co_simulation().can_interpolate_inputs);
    let slope = 0.02; // A/s: 2 mA after 0.1 s
    let h = 0.1;

    let ramped = initialized(&fmu, "ramped");
    let i_hold = get(&ramped, vr(&fmu, "i_hold"));
    let x_0 = get(&ramped, x_p);
    set_ok(&ramped, i_v, i_hold);
    assert_eq!(
        ramped
            .set_real_input_derivatives(&[i_v], &[1], &[slope])
            .unwrap(),
        Status::Ok
    );
    steps(&ramped, 0.0, h, 1);
    let x_ramped = get(&ramped, x_p);

    let held = initialized(&fmu, "held");
    set_ok(&held, i_v, i_hold);
    steps(&held, 0.0, h, 1);
    let x_held = get(&held, x_p);
    assert!(
        (x_held - x_0).abs() < 1e-6,
        "the hold current keeps the piston: {x_held} vs {x_0}"
    );
    assert!(
        x_ramped - x_held > 1e-3,
        "the ramp must move the piston: {x_ramped} vs {x_held}"
    );

    // By hand: 1 ms steps with the current at each step's midpoint.
    let by_hand = initialized(&fmu, "by hand");
    let n = 100;
    let mut t = 0.0;
    for _ in 0..n {
        set_ok(&by_hand, i_v, i_hold + slope * (t + 0.5 * h / n as f64));
        t = steps(&by_hand, t, h / n as f64, 1);
    }
    let x_hand = get(&by_hand, x_p);
    let moved = x_ramped - x_0;
    assert!(
        (x_ramped - x_hand).abs() < 0.02 * moved,
        "ramp {x_ramped} vs by hand {x_hand} (moved {moved})"
    );

    // Refused: a non-input, an unsupported order, a non-finite slope.
    let inst = initialized(&fmu, "refused");
    for (target, order, value, needles) in [
        (x_p, 1, 1.0, &["x_p", "not an input"][..]),
        (vr(&fmu, "x_0"), 1, 1.0, &["x_0", "not an input"][..]),
        (i_v, 2, 1.0, &["order 2"][..]),
        (i_v, 0, 1.0, &["order 0"][..]),
        (i_v, 1, f64::NAN, &["not finite"][..]),
    ] {
        let s = inst
            .set_real_input_derivatives(&[target], &[order], &[value])
            .unwrap();
        expect_error(&inst, s, "fmi2SetRealInputDerivatives", needles);
        assert_error_state(&inst, i_v, x_p);
        reset_and_start(&inst);
    }
}

#[test]
fn stewart_plant_input_derivatives_ramp_the_currents_within_a_step() {
    let fmu = open(Which::StewartPlant, "ramp");
    assert!(fmu.co_simulation().can_interpolate_inputs);
    let i_v: Vec<u32> = (1..=6).map(|k| vr(&fmu, &format!("i_v[{k}]"))).collect();
    let i_hold: Vec<u32> = (1..=6).map(|k| vr(&fmu, &format!("i_hold[{k}]"))).collect();
    let (z, x_p) = (vr(&fmu, "z"), vr(&fmu, "x_p[1]"));
    let slope = 0.02; // A/s on every leg: 2 mA after 0.1 s, the platform rises
    let h = 0.1;

    let ramped = initialized(&fmu, "ramped");
    let hold = get_all(&ramped, &i_hold);
    assert_eq!(ramped.set_real(&i_v, &hold).unwrap(), Status::Ok);
    assert_eq!(
        ramped
            .set_real_input_derivatives(&i_v, &[1; 6], &[slope; 6])
            .unwrap(),
        Status::Ok
    );
    steps(&ramped, 0.0, h, 1);
    let z_ramped = get(&ramped, z);

    let held = initialized(&fmu, "held");
    assert_eq!(held.set_real(&i_v, &hold).unwrap(), Status::Ok);
    steps(&held, 0.0, h, 1);
    let z_held = get(&held, z);
    assert!(
        z_held.abs() < 1e-6,
        "the hold currents keep the platform at home: z = {z_held}"
    );
    assert!(
        z_ramped - z_held > 1e-3,
        "the ramp must lift the platform: {z_ramped} vs {z_held}"
    );

    // By hand: 1 ms steps with the currents at each step's midpoint.
    let by_hand = initialized(&fmu, "by hand");
    let n = 100;
    let mut t = 0.0;
    for _ in 0..n {
        let now: Vec<f64> = hold
            .iter()
            .map(|i| i + slope * (t + 0.5 * h / n as f64))
            .collect();
        assert_eq!(by_hand.set_real(&i_v, &now).unwrap(), Status::Ok);
        t = steps(&by_hand, t, h / n as f64, 1);
    }
    let z_hand = get(&by_hand, z);
    assert!(
        (z_ramped - z_hand).abs() < 0.02 * z_ramped,
        "ramp {z_ramped} vs by hand {z_hand}"
    );

    // Refused: a non-input, an unsupported order, a non-finite slope.
    let inst = initialized(&fmu, "refused");
    for (target, order, value, needles) in [
        (x_p, 1, 1.0, &["x_p[1]", "not an input"][..]),
        (vr(&fmu, "z_0"), 1, 1.0, &["z_0", "not an input"][..]),
        (i_v[5], 2, 1.0, &["i_v[6]", "order 2"][..]),
        (i_v[0], 0, 1.0, &["order 0"][..]),
        (i_v[2], 1, f64::NAN, &["i_v[3]", "not finite"][..]),
    ] {
        let s = inst
            .set_real_input_derivatives(&[target], &[order], &[value])
            .unwrap();
        expect_error(&inst, s, "fmi2SetRealInputDerivatives", needles);
        assert_error_state(&inst, i_v[0], x_p);
        reset_and_start(&inst);
    }
}

#[test]
fn controllers_cannot_interpolate_inputs() {
    for which in [Which::Controller, Which::StewartController] {
        let fmu = open(which, "interpolate");
        assert!(!fmu.co_simulation().can_interpolate_inputs);
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = initialized(&fmu, "interpolate");
        let s = inst
            .set_real_input_derivatives(&[input], &[1], &[0.1])
            .unwrap();
        expect_error(
            &inst,
            s,
            "fmi2SetRealInputDerivatives",
            &["canInterpolateInputs"],
        );
        assert_error_state(&inst, input, output);
    }
}

#[test]
fn controller_feeds_inputs_through_and_takes_tunable_parameters_at_once() {
    let fmu = open(Which::Controller, "feedthrough");
    let md = fmu.model_description();
    let index = |name: &str| {
        md.model_variables
            .iter()
            .position(|v| v.name == name)
            .unwrap() as u32
            + 1
    };
    let i_v_unknown = md
        .model_structure
        .outputs
        .iter()
        .find(|u| u.index == index("i_v"))
        .unwrap();
    let deps = i_v_unknown.dependencies.clone().unwrap_or_default();
    assert!(
        deps.contains(&index("x_p")) && deps.contains(&index("v_p")),
        "{deps:?}"
    );

    let (x_p, v_p, i_v, e) = (
        vr(&fmu, "x_p"),
        vr(&fmu, "v_p"),
        vr(&fmu, "i_v"),
        vr(&fmu, "e"),
    );
    let inst = initialized(&fmu, "feedthrough");
    let current = |x: f64, v: f64| {
        assert_eq!(inst.set_real(&[x_p, v_p], &[x, v]).unwrap(), Status::Ok);
        get(&inst, i_v)
    };
    // The reference is x_start = 0.10 m at rest until t_start.
    let at_ref = current(0.100, 0.0);
    let one_mm = current(0.099, 0.0);
    assert!((get(&inst, e) - 0.001).abs() < 1e-12, "e = x_ref - x_p");
    let two_mm = current(0.098, 0.0);
    assert!(at_ref.abs() < 1e-5, "no error, no current: {at_ref}");
    assert!(
        0.0 < one_mm && one_mm < two_mm,
        "{at_ref} {one_mm} {two_mm}"
    );
    let ratio = two_mm / one_mm;
    assert!(
        (1.7..2.3).contains(&ratio),
        "about proportional to the error: {ratio}"
    );
    let behind = current(0.101, 0.0);
    assert!(behind < 0.0, "a negative error retracts: {behind}");
    let moving = current(0.098, -0.01);
    assert_ne!(moving, two_mm, "v_p feeds through too");
    // No step was made: the time is still 0.
    assert_eq!(get_time(&inst), 0.0);

    // omega is tunable: half the frequency, half the velocity gain K_v = 2·zeta·omega.
    let omega = vr(&fmu, "omega");
    set_ok(&inst, omega, 5.0 * std::f64::consts::PI);
    let slower = current(0.098, 0.0);
    let ratio = slower / two_mm;
    assert!((0.4..0.6).contains(&ratio), "omega halved: {ratio}");
    steps(&inst, 0.0, 1e-3, 2);

    // A model parameter is fixed: refused after initialization.
    let s = set(&inst, vr(&fmu, "A_1"), 7e-4);
    expect_error(&inst, s, "fmi2SetReal", &["A_1", "cannot be set"]);
}

#[test]
fn plant_starts_in_static_equilibrium_with_its_calculated_parameters() {
    let fmu = open(Which::Plant, "equilibrium");
    let inst = initialized(&fmu, "equilibrium");
    let g = |name: &str| get(&inst, vr(&fmu, name));
    let k_1 = g("K_1");
    let expected = g("Q_N") / (g("i_N") * g("dp_N").sqrt());
    assert!(
        (k_1 - expected).abs() <= 1e-12 * expected,
        "K_1 = {k_1}, Q_N/(i_N sqrt(dp_N)) = {expected}"
    );
    assert!(
        (k_1 - 2.25687e-5).abs() < 1e-9,
        "plant.md: K_1 = 2.25687e-5, got {k_1}"
    );
    let i_hold = g("i_hold");
    assert!(
        (i_hold + 0.017e-3).abs() < 0.003e-3,
        "plant.md: i_hold ≈ -0.017 mA, got {i_hold}"
    );
    assert_eq!(g("v_p"), 0.0);
    assert_eq!(g("x_p"), g("x_0"));
    assert!((g("p_1") - 43.2e5).abs() < 0.1e5, "p_1 = {}", g("p_1"));
    assert!((g("p_2") - 67.8e5).abs() < 0.1e5, "p_2 = {}", g("p_2"));
    // Force balance F_p = G(x_0) (plant.md reference table at x_p = 0.10: G = 1035.9732 N).
    assert!((g("F_p") - 1035.9732).abs() < 0.01, "F_p = {}", g("F_p"));
    let phi = g("phi");
    assert!(
        (phi.to_degrees() + 2.7619).abs() < 1e-3,
        "phi = {} deg",
        phi.to_degrees()
    );
    assert!((g("y_tip") - g("r_3") * phi.sin()).abs() < 1e-12);
    assert!((g("Q_11") - g("Q_12")).abs() < 1e-12);
    // At rest the hoses carry the leakage flow through their resistances, and F_fr(0) = 0.
    assert!((g("Q_s") - (g("p_s") - g("p_C11")) / g("R_11")).abs() < 1e-15);
    assert!((g("Q_T") - (g("p_C12") - g("p_T")) / g("R_12")).abs() < 1e-15);
    assert!(
        (g("Q_s") - g("Q_11")).abs() < 1e-12 * g("Q_11").abs().max(1e-6),
        "Q_s = {}, Q_11 = {}",
        g("Q_s"),
        g("Q_11")
    );
    assert_eq!(g("F_fr"), 0.0);

    set_ok(&inst, vr(&fmu, "i_v"), i_hold);
    let x_0 = g("x_p");
    let mut t = 0.0;
    for _ in 0..20 {
        t = steps(&inst, t, 0.01, 1);
        assert!(
            (g("x_p") - x_0).abs() < 1e-6,
            "drifted at t = {t}: {}",
            g("x_p") - x_0
        );
    }
    assert!(g("v_p").abs() < 1e-5);
}

#[test]
fn no_fmu_has_string_variables() {
    for which in Which::ALL {
        let fmu = open(which, "strings");
        assert!(fmu
            .model_description()
            .model_variables
            .iter()
            .all(|v| !matches!(v.kind, VariableKind::String { .. })));
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let inst = initialized(&fmu, "strings");
        let mut text = vec![String::new()];
        let s = inst.get_string(&[99_999], &mut text).unwrap();
        expect_error(&inst, s, "fmi2GetString", &["99999"]);
        assert_error_state(&inst, input, output);
        reset_and_start(&inst);
        let s = inst.get_string(&[output], &mut text).unwrap();
        expect_error(&inst, s, "fmi2GetString", &["not a String"]);
        reset_and_start(&inst);
        let s = inst.set_string(&[99_999], &["x"]).unwrap();
        expect_error(&inst, s, "fmi2SetString", &["99999"]);
        assert_error_state(&inst, input, output);
        reset_and_start(&inst);
        let s = inst.set_string(&[input], &["x"]).unwrap();
        expect_error(&inst, s, "fmi2SetString", &["not a String"]);
        reset_and_start(&inst);
        assert_eq!(inst.get_string(&[], &mut []).unwrap(), Status::Ok);
        assert_eq!(inst.set_string(&[], &[]).unwrap(), Status::Ok);
        steps(&inst, 0.0, 1e-3, 1);
    }
}

#[test]
fn every_fmi2_function_is_exported_and_answers() {
    for which in Which::ALL {
        let fmu = open(which, "every");
        let (input, output) = (vr(&fmu, which.input()), vr(&fmu, which.output()));
        let mut called: BTreeSet<&str> = BTreeSet::new();
        let mut call = |name: &'static str, got: Status, want: Status| {
            assert_eq!(got, want, "{which:?}: {name}");
            called.insert(name);
        };
        call("fmi2GetTypesPlatform", Status::Ok, Status::Ok);
        assert_eq!(fmu.types_platform(), "default");
        call("fmi2GetVersion", Status::Ok, Status::Ok);
        assert_eq!(fmu.version(), "2.0");
        let inst = fmu.instantiate("every", false, false).unwrap();
        call("fmi2Instantiate", Status::Ok, Status::Ok);
        call(
            "fmi2SetDebugLogging",
            inst.set_debug_logging(true, &["logEvents"]).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2SetupExperiment",
            inst.setup_experiment(Some(1e-6), 0.0, Some(1.0)),
            Status::Ok,
        );
        call(
            "fmi2EnterInitializationMode",
            inst.enter_initialization_mode(),
            Status::Ok,
        );
        call(
            "fmi2ExitInitializationMode",
            inst.exit_initialization_mode(),
            Status::Ok,
        );
        let mut r = [0.0];
        call(
            "fmi2GetReal",
            inst.get_real(&[output], &mut r).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2GetInteger",
            inst.get_integer(&[], &mut []).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2GetBoolean",
            inst.get_boolean(&[], &mut []).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2GetString",
            inst.get_string(&[], &mut []).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2SetReal",
            inst.set_real(&[input], &[if which.is_plant() { 1e-4 } else { 0.15 }])
                .unwrap(),
            Status::Ok,
        );
        call(
            "fmi2SetInteger",
            inst.set_integer(&[], &[]).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2SetBoolean",
            inst.set_boolean(&[], &[]).unwrap(),
            Status::Ok,
        );
        call(
            "fmi2SetString",
            inst.set_string(&[], &[]).unwrap(),
            Status::Ok,
        );
        let want = if fmu.co_simulation().can_interpolate_inputs {
            Status::Ok
        } else {
            Status::Error
        };
        call(
            "fmi2SetRealInputDerivatives",
            inst.set_real_input_derivatives(&[input], &[1], &[0.0])
                .unwrap(),
            want,
        );
        if want == Status::Error {
            reset_and_start(&inst);
        }
        call("fmi2DoStep", inst.do_step(0.0, 1e-3, false), Status::Ok);
        call(
            "fmi2GetStatus",
            inst.get_status(StatusKind::DoStepStatus).0,
            Status::Discard,
        );
        call(
            "fmi2GetRealStatus",
            inst.get_real_status(StatusKind::LastSuccessfulTime).0,
            Status::Ok,
        );
        call(
            "fmi2GetIntegerStatus",
            inst.get_integer_status(StatusKind::DoStepStatus).0,
            Status::Discard,
        );
        call(
            "fmi2GetBooleanStatus",
            inst.get_boolean_status(StatusKind::Terminated).0,
            Status::Ok,
        );
        call(
            "fmi2GetStringStatus",
            inst.get_string_status(StatusKind::PendingStatus).0,
            Status::Discard,
        );
        let state = inst.get_fmu_state().unwrap();
        call("fmi2GetFMUstate", Status::Ok, Status::Ok);
        call(
            "fmi2SetFMUstate",
            inst.set_fmu_state(&state).unwrap(),
            Status::Ok,
        );
        let bytes = inst.serialize_fmu_state(&state).unwrap();
        call("fmi2SerializedFMUstateSize", Status::Ok, Status::Ok);
        call("fmi2SerializeFMUstate", Status::Ok, Status::Ok);
        let copy = inst.deserialize_fmu_state(&bytes).unwrap();
        call("fmi2DeSerializeFMUstate", Status::Ok, Status::Ok);
        call(
            "fmi2FreeFMUstate",
            inst.free_fmu_state(copy).unwrap(),
            Status::Ok,
        );
        let mut dz = [0.0];
        let cs = fmu.co_simulation();
        let status_of = |yes: bool| if yes { Status::Ok } else { Status::Error };
        let provided = status_of(cs.provides_directional_derivative);
        let output_derivatives = status_of(cs.max_output_derivative_order > 0);
        call(
            "fmi2GetDirectionalDerivative",
            inst.get_directional_derivative(&[output], &[input], &[1.0], &mut dz)
                .unwrap(),
            provided,
        );
        assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
        let mut dy = [0.0];
        call(
            "fmi2GetRealOutputDerivatives",
            inst.get_real_output_derivatives(&[output], &[1], &mut dy)
                .unwrap(),
            output_derivatives,
        );
        assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
        call("fmi2CancelStep", inst.cancel_step(), Status::Error);
        assert_eq!(inst.set_fmu_state(&state).unwrap(), Status::Ok);
        call("fmi2Terminate", inst.terminate(), Status::Ok);
        call("fmi2Reset", inst.reset(), Status::Ok);
        drop(state);
        drop(inst);
        call("fmi2FreeInstance", Status::Ok, Status::Ok);
        let all: BTreeSet<&str> = ffi::FUNCTION_NAMES.iter().copied().collect();
        assert_eq!(called, all, "{which:?}");
    }
}

#[test]
fn packaging_is_reproducible_and_archives_hold_exactly_their_files() {
    let out = [TempDir::new("package-a"), TempDir::new("package-b")];
    for dir in &out {
        let result = std::process::Command::new(env!("CARGO_BIN_EXE_package-fmus"))
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
    }
    for which in Which::ALL {
        let id = which.identifier();
        let name = format!("{id}.fmu");
        let a = std::fs::read(out[0].path().join(&name)).unwrap();
        let b = std::fs::read(out[1].path().join(&name)).unwrap();
        assert!(a == b, "{name}: two packaging runs differ");
        let dist = std::fs::read(which.archive()).unwrap();
        assert!(
            a == dist,
            "{name}: differs from dist/ (re-run scripts/build-fmus.sh)"
        );

        // The FMI 3.0 edition: reproducible too, the same binary and icon under FMI 3.0's
        // names.
        let a3 = std::fs::read(out[0].path().join("fmi3").join(&name)).unwrap();
        let b3 = std::fs::read(out[1].path().join("fmi3").join(&name)).unwrap();
        assert!(a3 == b3, "fmi3/{name}: two packaging runs differ");
        let mut zip3 = zip::ZipArchive::new(std::io::Cursor::new(a3)).unwrap();
        let mut names3: Vec<String> = zip3.file_names().map(|n| n.unwrap().into_owned()).collect();
        names3.sort();
        let mut expected3 = vec![
            "documentation/index.html".to_owned(),
            "modelDescription.xml".to_owned(),
            format!("binaries/x86_64-linux/{id}.so"),
            "terminalsAndIcons/icon.png".to_owned(),
        ];
        expected3.sort();
        assert_eq!(names3, expected3);

        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
        let mut names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
        names.sort();
        let so = format!("binaries/linux64/{id}.so");
        let mut expected = vec![
            "documentation/index.html".to_owned(),
            "modelDescription.xml".to_owned(),
            "model.png".to_owned(),
            so.clone(),
        ];
        expected.sort();
        assert_eq!(names, expected);
        let read = |zip: &mut zip::ZipArchive<std::io::Cursor<Vec<u8>>>, entry: &str| {
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut zip.by_name(entry).unwrap(), &mut bytes).unwrap();
            bytes
        };
        let icon = read(&mut zip, "model.png");
        assert_eq!(
            &icon[..8],
            b"\x89PNG\r\n\x1a\n",
            "{id}: model.png is not a PNG"
        );
        // IHDR: 256 × 256.
        assert_eq!(&icon[16..24], &[0, 0, 1, 0, 0, 0, 1, 0], "{id}: icon size");
        assert_eq!(
            icon,
            read(&mut zip3, "terminalsAndIcons/icon.png"),
            "{id}: icons differ"
        );
        assert_eq!(
            read(&mut zip, &so),
            read(&mut zip3, &format!("binaries/x86_64-linux/{id}.so")),
            "{id}: the FMI 3.0 archive holds another binary"
        );
        // The FMI 3.0 archive's page documents the FMI 3.0 variables: each with its value
        // reference, an array with its size.
        let html3 = String::from_utf8(read(&mut zip3, "documentation/index.html")).unwrap();
        let md3 = model_description::fmi3::read::from_xml(
            &String::from_utf8(read(&mut zip3, "modelDescription.xml")).unwrap(),
        )
        .unwrap();
        assert!(html3.contains("FMI 3.0, "), "{id}");
        for v in &md3.model_variables {
            let size = v.dimensions.first().map_or(String::new(), u64::to_string);
            let row = format!(
                "<tr><td><code>{}</code></td><td>{}</td>",
                v.name
                    .replace('&', "&amp;")
                    .replace('<', "&lt;")
                    .replace('>', "&gt;"),
                v.value_reference
            );
            let line = html3
                .lines()
                .find(|l| l.starts_with(&row))
                .unwrap_or_else(|| panic!("{id}: the FMI 3.0 page does not list {}", v.name));
            assert!(line.contains(&format!("<td>{size}</td>")), "{id}: {line}");
        }

        let mut html = String::new();
        std::io::Read::read_to_string(
            &mut zip.by_name("documentation/index.html").unwrap(),
            &mut html,
        )
        .unwrap();
        let mut xml = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml)
            .unwrap();
        let md = model_description::read::from_xml(&xml).unwrap();
        for v in &md.model_variables {
            let line = html
                .lines()
                .find(|l| l.contains(&format!("<tr><td><code>{}</code></td>", v.name)))
                .unwrap_or_else(|| panic!("{id}: index.html does not list {}", v.name));
            if let VariableKind::Real { attributes, .. } = &v.kind {
                if let Some(unit) = &attributes.unit {
                    assert!(
                        line.contains(&format!(">{unit}<")),
                        "{id}: {} without its unit {unit}: {line}",
                        v.name
                    );
                }
            }
        }
    }
}

/// The actuator's parameters (plant.md), a leg of both mechanisms: name and default.
const LEG_PARAMETERS: [(&str, f64); 30] = [
    ("p_s", 110e5),
    ("p_T", 1e5),
    ("A_1", 6.41e-4),
    ("A_2", 2.56e-4),
    ("stroke", 0.30),
    ("V_01", 2e-5),
    ("V_02", 2e-5),
    ("beta", 1.4e9),
    ("air_fraction", 1e-4),
    ("p_cavitation", 0.3e5),
    ("C_pin", 1e-13),
    ("R_11", 6.57e8),
    ("R_12", 6.57e8),
    ("I_11", 3.75e7),
    ("I_12", 3.75e7),
    ("C_11", 1.072e-12),
    ("C_12", 1.072e-12),
    ("Q_N", 6.3333e-4),
    ("dp_N", 35e5),
    ("i_N", 0.015),
    ("K_0", 1.0e-9),
    ("dp_reg", 1e4),
    ("F_c", 50.0),
    ("F_s", 80.0),
    ("v_s", 0.01),
    ("sigma", 300.0),
    ("v_th", 1e-3),
    ("k_stop", 1e8),
    ("c_stop", 1e5),
    ("g", 9.81),
];

/// The 1-dof beam mechanism's parameters (plant.md): name and default.
const BEAM_DEFAULTS: [(&str, f64); 11] = [
    ("r_1", 1.04),
    ("r_2", 0.08),
    ("r_3", 1.64),
    ("L_0", 0.55),
    ("J_beam", 11.93),
    ("J_cyl", 61.15),
    ("m_load", 60.0),
    ("m_p", 5.0),
    ("beam_moment", 10.91),
    ("cyl_moment", 0.0),
    ("b_pin", 1.44e-7),
];

/// The plant.md parameter table: the actuator's and the beam's.
fn plant_parameters() -> impl Iterator<Item = (&'static str, f64)> {
    LEG_PARAMETERS.into_iter().chain(BEAM_DEFAULTS)
}

fn read_md(loaded: &Loaded) -> ModelDescription {
    let xml = std::fs::read_to_string(loaded.dir.path().join("modelDescription.xml")).unwrap();
    model_description::read::from_xml(&xml).unwrap()
}

fn real_start(md: &ModelDescription, name: &str) -> Option<f64> {
    md.model_variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| match &v.kind {
            VariableKind::Real { start, .. } => *start,
            _ => None,
        })
}

/// Asserts `name` exists with this causality, unit and display unit, and that the display
/// unit converts with `factor` (display = factor · value).
fn check_variable(
    md: &ModelDescription,
    name: &str,
    causality: Causality,
    unit: &str,
    display: Option<(&str, f64)>,
) {
    let id = md
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .unwrap_or_default();
    let v = md
        .model_variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{id}: no {name}"));
    assert_eq!(v.causality, causality, "{id}: {name}");
    let VariableKind::Real { attributes, .. } = &v.kind else {
        panic!("{id}: {name} is not a Real")
    };
    assert_eq!(attributes.unit.as_deref(), Some(unit), "{id}: {name}");
    assert_eq!(
        attributes.display_unit.as_deref(),
        display.map(|d| d.0),
        "{id}: {name}"
    );
    let u = md
        .unit(unit)
        .unwrap_or_else(|| panic!("{id}: unit {unit} is not defined"));
    if let Some((du, factor)) = display {
        let d = u
            .display_units
            .iter()
            .find(|d| d.name == du)
            .unwrap_or_else(|| panic!("{id}: {unit} has no {du}"));
        assert!(
            (d.factor - factor).abs() <= 1e-12 * factor,
            "{id}: {du} factor {}",
            d.factor
        );
        assert_eq!(d.offset, 0.0);
    }
}

#[test]
fn model_descriptions_validate_and_match_the_interface_of_the_spec() {
    let plant = open(Which::Plant, "md");
    let controller = open(Which::Controller, "md");
    let (mp, mc) = (read_md(&plant), read_md(&controller));
    for md in [&mp, &mc] {
        let problems = model_description::validate::validate(md);
        assert!(problems.is_empty(), "{}: {problems:#?}", md.model_name);
        assert_eq!(md.fmi_version, "2.0");
        let cs = md.co_simulation.as_ref().unwrap();
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(
            !cs.can_run_asynchronuously,
            "fmi2CancelStep is never allowed"
        );
        assert!(!cs.can_be_instantiated_only_once_per_process && !cs.needs_execution_tool);
    }
    assert_eq!(
        mp.co_simulation.as_ref().unwrap().model_identifier,
        "HydraulicServo"
    );
    assert_eq!(
        mc.co_simulation.as_ref().unwrap().model_identifier,
        "JointSpaceController"
    );

    for (name, default) in plant_parameters() {
        for md in [&mp, &mc] {
            let v = md.model_variables.iter().find(|v| v.name == name);
            let v = v.unwrap_or_else(|| panic!("{}: no parameter {name}", md.model_name));
            assert_eq!(
                v.causality,
                Causality::Parameter,
                "{}: {name}",
                md.model_name
            );
            assert_eq!(
                v.variability,
                Variability::Fixed,
                "{}: {name}",
                md.model_name
            );
        }
        let (sp, sc) = (
            real_start(&mp, name).unwrap(),
            real_start(&mc, name).unwrap(),
        );
        assert_eq!(
            sp.to_bits(),
            sc.to_bits(),
            "{name}: plant {sp}, controller {sc}"
        );
        assert!(
            (sp - default).abs() <= 1e-4 * default.abs(),
            "{name}: {sp}, plant.md {default}"
        );
    }
    // x_0 is the plant's initial condition (plant.md table); the controller has no use for it.
    assert_eq!(real_start(&mp, "x_0"), Some(0.10));

    let (bar, mm, lmin, ma, deg) = (1e-5, 1e3, 6e4, 1e3, 180.0 / std::f64::consts::PI);
    use Causality::{CalculatedParameter as Calc, Input, Output, Parameter};
    check_variable(&mp, "i_v", Input, "A", Some(("mA", ma)));
    for p in ["p_1", "p_2", "p_C11", "p_C12", "p_P", "p_R"] {
        check_variable(&mp, p, Output, "Pa", Some(("bar", bar)));
    }
    check_variable(&mp, "x_p", Output, "m", Some(("mm", mm)));
    check_variable(&mp, "y_tip", Output, "m", Some(("mm", mm)));
    check_variable(&mp, "v_p", Output, "m/s", Some(("mm/s", mm)));
    check_variable(&mp, "Q_11", Output, "m3/s", Some(("l/min", lmin)));
    check_variable(&mp, "Q_12", Output, "m3/s", Some(("l/min", lmin)));
    check_variable(&mp, "Q_s", Output, "m3/s", Some(("l/min", lmin)));
    check_variable(&mp, "Q_T", Output, "m3/s", Some(("l/min", lmin)));
    check_variable(&mp, "F_fr", Output, "N", None);
    check_variable(&mp, "F_p", Output, "N", None);
    check_variable(&mp, "phi", Output, "rad", Some(("deg", deg)));
    check_variable(&mp, "i_hold", Calc, "A", Some(("mA", ma)));
    check_variable(&mp, "p_s", Parameter, "Pa", Some(("bar", bar)));
    check_variable(&mp, "Q_N", Parameter, "m3/s", Some(("l/min", lmin)));
    check_variable(&mp, "i_N", Parameter, "A", Some(("mA", ma)));
    check_variable(&mp, "x_0", Parameter, "m", Some(("mm", mm)));
    let k_1 = mp.model_variables.iter().find(|v| v.name == "K_1").unwrap();
    assert_eq!(k_1.causality, Calc);
    let cavitating = mp
        .model_variables
        .iter()
        .find(|v| v.name == "cavitating")
        .unwrap();
    assert!(
        cavitating.causality == Output && matches!(cavitating.kind, VariableKind::Boolean { .. })
    );

    for (name, unit, display) in [
        ("x_p", "m", "mm"),
        ("x_des", "m", "mm"),
        ("v_p", "m/s", "mm/s"),
        ("v_des", "m/s", "mm/s"),
    ] {
        check_variable(&mc, name, Input, unit, Some((display, mm)));
    }
    check_variable(&mc, "a_des", Input, "m/s2", None);
    check_variable(&mc, "i_v", Output, "A", Some(("mA", ma)));
    check_variable(&mc, "x_ref", Output, "m", Some(("mm", mm)));
    check_variable(&mc, "e", Output, "m", Some(("mm", mm)));
    check_variable(&mc, "v_ref", Output, "m/s", Some(("mm/s", mm)));
    check_variable(&mc, "a_ref", Output, "m/s2", None);
    check_variable(&mc, "F_cmd", Output, "N", None);
    check_variable(&mc, "i_max", Parameter, "A", Some(("mA", ma)));
    check_variable(&mc, "omega", Parameter, "rad/s", None);
    let saturated = mc
        .model_variables
        .iter()
        .find(|v| v.name == "saturated")
        .unwrap();
    assert!(
        saturated.causality == Output && matches!(saturated.kind, VariableKind::Boolean { .. })
    );

    // controller.md defaults; gains and reference parameters are tunable.
    let pi = std::f64::consts::PI;
    for (name, default) in [
        ("omega", 10.0 * pi),
        ("zeta", 1.0),
        ("i_max", 0.015),
        ("x_start", 0.10),
        ("x_end", 0.20),
        ("t_start", 0.1),
        ("duration", 0.5),
        ("amplitude", 0.05),
        ("frequency", 1.0),
    ] {
        let v = mc.model_variables.iter().find(|v| v.name == name).unwrap();
        assert_eq!(
            (v.causality, v.variability),
            (Parameter, Variability::Tunable),
            "{name}"
        );
        assert!(
            (real_start(&mc, name).unwrap() - default).abs() < 1e-12,
            "{name}"
        );
    }
    for (name, declared, start) in [
        ("flow_velocity", "FlowVelocity", 2),
        ("reference", "Reference", 4),
        ("reference_space", "ReferenceSpace", 1),
    ] {
        let v = mc.model_variables.iter().find(|v| v.name == name).unwrap();
        assert_eq!(
            (v.causality, v.variability),
            (Parameter, Variability::Tunable),
            "{name}"
        );
        let VariableKind::Enumeration {
            declared_type,
            start: s,
            ..
        } = &v.kind
        else {
            panic!("{name}")
        };
        assert_eq!(
            (declared_type.as_str(), *s),
            (declared, Some(start)),
            "{name}"
        );
    }
    let items = |ty: &str| -> Vec<String> {
        match &mc.simple_type(ty).unwrap().kind {
            model_description::SimpleTypeKind::Enumeration { items, .. } => items
                .iter()
                .map(|i| format!("{}={}", i.value, i.name))
                .collect(),
            other => panic!("{ty}: {other:?}"),
        }
    };
    assert_eq!(
        items("Reference"),
        ["1=external", "2=hold", "3=step", "4=quintic", "5=sine"]
    );
    assert_eq!(items("ReferenceSpace"), ["1=joint", "2=beam", "3=tip"]);
    assert_eq!(items("FlowVelocity"), ["1=measured", "2=corrected"]);
}

/// The Stewart platform's geometry and rigid body (stewart.md): name and default.
const PLATFORM_DEFAULTS: [(&str, f64); 10] = [
    ("r_a", 0.80),
    ("r_b", 0.50),
    ("beta_a", 12.0 * std::f64::consts::PI / 180.0),
    ("beta_b", 12.0 * std::f64::consts::PI / 180.0),
    ("h_c", 0.10),
    ("l_0", 1.00),
    ("m_pl", 250.0),
    ("I_xx", 25.0),
    ("I_yy", 25.0),
    ("I_zz", 40.0),
];

/// The Stewart FMUs' parameters (stewart.md): the actuator's of plant.md without the 1-dof
/// mechanism's, then the geometry and the rigid body.
fn stewart_parameters() -> impl Iterator<Item = (&'static str, f64)> {
    LEG_PARAMETERS.into_iter().chain(PLATFORM_DEFAULTS)
}

/// `name[1]` … `name[6]`.
fn legs(name: &str) -> Vec<String> {
    (1..=6).map(|k| format!("{name}[{k}]")).collect()
}

fn variable<'a>(md: &'a ModelDescription, name: &str) -> &'a model_description::ScalarVariable {
    md.model_variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{}: no {name}", md.model_name))
}

/// The unit and display unit of a Real (`None` for a non-Real).
fn units(v: &model_description::ScalarVariable) -> Option<(Option<String>, Option<String>)> {
    match &v.kind {
        VariableKind::Real { attributes, .. } => {
            Some((attributes.unit.clone(), attributes.display_unit.clone()))
        }
        _ => None,
    }
}

#[test]
fn stewart_model_descriptions_validate_and_match_the_interface_of_stewart_md() {
    let plant = open(Which::StewartPlant, "md");
    let controller = open(Which::StewartController, "md");
    let (mp, mc) = (read_md(&plant), read_md(&controller));
    for (md, id) in [(&mp, "StewartPlatform"), (&mc, "StewartController")] {
        let problems = model_description::validate::validate(md);
        assert!(problems.is_empty(), "{id}: {problems:#?}");
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, id);
        assert_eq!(
            md.variable_naming_convention.as_deref(),
            Some("structured"),
            "{id}"
        );
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, id);
        assert!(
            cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state,
            "{id}"
        );
        assert!(cs.can_handle_variable_communication_step_size, "{id}");
        assert!(
            !cs.can_run_asynchronuously,
            "{id}: fmi2CancelStep is never allowed"
        );
        assert!(
            !cs.can_be_instantiated_only_once_per_process && !cs.needs_execution_tool,
            "{id}"
        );
        // Structured names: every array element is `name[k]`, all elements present: k = 1…6
        // for the legs' arrays, 1…3 for the position r and 1…4 for the quaternion q of the
        // platform's rigid body; `der(name[k])` is the derivative of such an element.
        for v in md.model_variables.iter().filter(|v| v.name.contains('[')) {
            let inner = v
                .name
                .strip_prefix("der(")
                .and_then(|n| n.strip_suffix(')'));
            let (base, rest) = inner.unwrap_or(&v.name).split_once('[').unwrap();
            let k: usize = rest
                .strip_suffix(']')
                .and_then(|k| k.parse().ok())
                .unwrap_or_else(|| panic!("{id}: {}", v.name));
            let len = match (id, base) {
                ("StewartPlatform", "r") => 3,
                ("StewartPlatform", "q") => 4,
                _ => 6,
            };
            assert!((1..=len).contains(&k), "{id}: {}", v.name);
            for j in 1..=len {
                let other = format!("{base}[{j}]");
                match inner {
                    Some(_) => variable(md, &format!("der({other})")),
                    None => variable(md, &other),
                };
            }
        }
        // The 1-dof mechanism's parameters are not the platform's.
        for (name, _) in BEAM_DEFAULTS {
            assert!(
                md.model_variables.iter().all(|v| v.name != name),
                "{id} declares the 1-dof {name}"
            );
        }
    }
    assert!(mp.co_simulation.as_ref().unwrap().can_interpolate_inputs);
    assert!(!mc.co_simulation.as_ref().unwrap().can_interpolate_inputs);

    // The same parameter set in both, with the spec's defaults, identical starts and units.
    for (name, default) in stewart_parameters() {
        let (vp, vc) = (variable(&mp, name), variable(&mc, name));
        for v in [vp, vc] {
            assert_eq!(
                (v.causality, v.variability),
                (Causality::Parameter, Variability::Fixed),
                "{name}"
            );
        }
        let (sp, sc) = (
            real_start(&mp, name).unwrap(),
            real_start(&mc, name).unwrap(),
        );
        assert_eq!(
            sp.to_bits(),
            sc.to_bits(),
            "{name}: plant {sp}, controller {sc}"
        );
        assert!(
            (sp - default).abs() <= 1e-4 * default.abs(),
            "{name}: {sp}, stewart.md {default}"
        );
        assert_eq!(units(vp), units(vc), "{name}: units differ");
        assert!(units(vp).unwrap().0.is_some(), "{name} has no unit");
    }
    let (twelve, deg) = (12.0f64.to_radians(), 180.0 / std::f64::consts::PI);
    assert!((real_start(&mp, "beta_a").unwrap() - twelve).abs() < 1e-15);
    // Nothing else is a model parameter: the plant adds the initial pose and its tolerance,
    // the controller its gains (tunable) and its reference.
    let fixed_reals = |md: &ModelDescription| -> BTreeSet<String> {
        md.model_variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter && v.variability == Variability::Fixed)
            .filter(|v| matches!(v.kind, VariableKind::Real { .. }))
            .map(|v| v.name.clone())
            .collect()
    };
    let expected: BTreeSet<String> = stewart_parameters().map(|(n, _)| n.to_string()).collect();
    let pose_0: BTreeSet<String> = [
        "x_0",
        "y_0",
        "z_0",
        "roll_0",
        "pitch_0",
        "yaw_0",
        "tolerance",
    ]
    .iter()
    .map(|n| n.to_string())
    .collect();
    assert_eq!(
        fixed_reals(&mp),
        &expected | &pose_0,
        "StewartPlatform parameters"
    );
    let coordinates = ["x", "y", "z", "roll", "pitch", "yaw"];
    let mut reference: BTreeSet<String> = ["t_start", "duration", "frequency"]
        .iter()
        .map(|n| n.to_string())
        .collect();
    for c in coordinates {
        reference.extend([
            format!("{c}_start"),
            format!("{c}_end"),
            format!("amplitude_{c}"),
        ]);
    }
    assert_eq!(
        fixed_reals(&mc),
        &expected | &reference,
        "StewartController parameters"
    );

    let (bar, mm, ma) = (1e-5, 1e3, 1e3);
    use Causality::{CalculatedParameter as Calc, Input, Output, Parameter};
    // Plant.
    for k in 1..=6 {
        check_variable(&mp, &format!("i_v[{k}]"), Input, "A", Some(("mA", ma)));
        check_variable(&mp, &format!("x_p[{k}]"), Output, "m", Some(("mm", mm)));
        check_variable(&mp, &format!("v_p[{k}]"), Output, "m/s", Some(("mm/s", mm)));
        check_variable(&mp, &format!("p_1[{k}]"), Output, "Pa", Some(("bar", bar)));
        check_variable(&mp, &format!("p_2[{k}]"), Output, "Pa", Some(("bar", bar)));
        check_variable(&mp, &format!("i_hold[{k}]"), Calc, "A", Some(("mA", ma)));
        let f = variable(&mp, &format!("F_leg[{k}]"));
        assert_eq!(
            (f.causality, units(f).unwrap().0.as_deref()),
            (Output, Some("N")),
            "F_leg[{k}]"
        );
        assert_eq!(real_start(&mp, &format!("i_v[{k}]")), Some(0.0));
    }
    check_variable(&mp, "z_home", Calc, "m", Some(("mm", mm)));
    for c in ["x", "y", "z"] {
        check_variable(&mp, c, Output, "m", Some(("mm", mm)));
        check_variable(&mp, &format!("v_{c}"), Output, "m/s", Some(("mm/s", mm)));
        check_variable(
            &mp,
            &format!("omega_{c}"),
            Output,
            "rad/s",
            Some(("deg/s", deg)),
        );
        check_variable(&mp, &format!("{c}_0"), Parameter, "m", Some(("mm", mm)));
        assert_eq!(real_start(&mp, &format!("{c}_0")), Some(0.0), "{c}_0: home");
    }
    for a in ["roll", "pitch", "yaw"] {
        check_variable(&mp, a, Output, "rad", Some(("deg", deg)));
        check_variable(&mp, &format!("{a}_0"), Parameter, "rad", Some(("deg", deg)));
        assert_eq!(real_start(&mp, &format!("{a}_0")), Some(0.0), "{a}_0: home");
    }
    for (name, unit, display) in [
        ("p_s", "Pa", ("bar", bar)),
        ("i_N", "A", ("mA", ma)),
        ("Q_N", "m3/s", ("l/min", 6e4)),
        ("stroke", "m", ("mm", mm)),
        ("r_a", "m", ("mm", mm)),
        ("l_0", "m", ("mm", mm)),
        ("beta_a", "rad", ("deg", deg)),
    ] {
        check_variable(&mp, name, Parameter, unit, Some(display));
        check_variable(&mc, name, Parameter, unit, Some(display));
    }
    for (name, unit) in [
        ("m_pl", "kg"),
        ("I_xx", "kg.m2"),
        ("I_zz", "kg.m2"),
        ("g", "m/s2"),
    ] {
        assert_eq!(
            units(variable(&mp, name)).unwrap().0.as_deref(),
            Some(unit),
            "{name}"
        );
    }
    let cavitating = variable(&mp, "cavitating");
    assert!(
        cavitating.causality == Output && matches!(cavitating.kind, VariableKind::Boolean { .. })
    );
    assert_eq!(variable(&mp, "K_1").causality, Calc);

    // Controller.
    for k in 1..=6 {
        check_variable(&mc, &format!("x_p[{k}]"), Input, "m", Some(("mm", mm)));
        check_variable(&mc, &format!("v_p[{k}]"), Input, "m/s", Some(("mm/s", mm)));
        check_variable(&mc, &format!("i_v[{k}]"), Output, "A", Some(("mA", ma)));
        check_variable(&mc, &format!("e[{k}]"), Output, "m", Some(("mm", mm)));
        check_variable(&mc, &format!("x_ref[{k}]"), Output, "m", Some(("mm", mm)));
        let f = variable(&mc, &format!("F_cmd[{k}]"));
        assert_eq!(
            (f.causality, units(f).unwrap().0.as_deref()),
            (Output, Some("N")),
            "F_cmd[{k}]"
        );
    }
    for c in ["x", "y", "z"] {
        check_variable(&mc, &format!("{c}_des"), Input, "m", Some(("mm", mm)));
        check_variable(&mc, &format!("d{c}_des"), Input, "m/s", Some(("mm/s", mm)));
        check_variable(&mc, &format!("{c}_est"), Output, "m", Some(("mm", mm)));
        check_variable(&mc, &format!("{c}_start"), Parameter, "m", Some(("mm", mm)));
        check_variable(&mc, &format!("{c}_end"), Parameter, "m", Some(("mm", mm)));
    }
    for a in ["roll", "pitch", "yaw"] {
        check_variable(&mc, &format!("{a}_des"), Input, "rad", Some(("deg", deg)));
        check_variable(
            &mc,
            &format!("d{a}_des"),
            Input,
            "rad/s",
            Some(("deg/s", deg)),
        );
        check_variable(&mc, &format!("{a}_est"), Output, "rad", Some(("deg", deg)));
        check_variable(
            &mc,
            &format!("{a}_start"),
            Parameter,
            "rad",
            Some(("deg", deg)),
        );
        check_variable(
            &mc,
            &format!("{a}_end"),
            Parameter,
            "rad",
            Some(("deg", deg)),
        );
    }
    check_variable(&mc, "i_max", Parameter, "A", Some(("mA", ma)));
    check_variable(&mc, "omega", Parameter, "rad/s", None);
    let saturated = variable(&mc, "saturated");
    assert!(
        saturated.causality == Output && matches!(saturated.kind, VariableKind::Boolean { .. })
    );
    // controller.md gains (tunable) and stewart.md reference defaults (home, 0.1 s, 0.5 s, 1 Hz).
    let pi = std::f64::consts::PI;
    for (name, default, variability) in [
        ("omega", 10.0 * pi, Variability::Tunable),
        ("zeta", 1.0, Variability::Tunable),
        ("i_max", 0.015, Variability::Tunable),
        ("t_start", 0.1, Variability::Fixed),
        ("duration", 0.5, Variability::Fixed),
        ("frequency", 1.0, Variability::Fixed),
        ("x_start", 0.0, Variability::Fixed),
        ("yaw_end", 0.0, Variability::Fixed),
        ("amplitude_z", 0.0, Variability::Fixed),
    ] {
        let v = variable(&mc, name);
        assert_eq!(
            (v.causality, v.variability),
            (Parameter, variability),
            "{name}"
        );
        assert!(
            (real_start(&mc, name).unwrap() - default).abs() < 1e-12,
            "{name}"
        );
    }
    for (name, declared, start) in [
        ("flow_velocity", "FlowVelocity", 2),
        ("reference", "TaskReference", 3),
    ] {
        let VariableKind::Enumeration {
            declared_type,
            start: s,
            ..
        } = &variable(&mc, name).kind
        else {
            panic!("{name}")
        };
        assert_eq!(
            (declared_type.as_str(), *s),
            (declared, Some(start)),
            "{name}"
        );
    }
    let items = |ty: &str| -> Vec<String> {
        match &mc.simple_type(ty).unwrap().kind {
            model_description::SimpleTypeKind::Enumeration { items, .. } => items
                .iter()
                .map(|i| format!("{}={}", i.value, i.name))
                .collect(),
            other => panic!("{ty}: {other:?}"),
        }
    };
    assert_eq!(
        items("TaskReference"),
        ["1=external", "2=hold", "3=quintic", "4=sine"]
    );
    assert_eq!(items("FlowVelocity"), ["1=measured", "2=corrected"]);
    // The controller's i_v[k] feed through from every measured leg (ModelStructure).
    let index = |name: &str| {
        mc.model_variables
            .iter()
            .position(|v| v.name == name)
            .unwrap() as u32
            + 1
    };
    for k in 1..=6 {
        let unknown = mc
            .model_structure
            .outputs
            .iter()
            .find(|u| u.index == index(&format!("i_v[{k}]")))
            .unwrap();
        let deps = unknown.dependencies.clone().unwrap_or_default();
        for j in 1..=6 {
            for input in [format!("x_p[{j}]"), format!("v_p[{j}]")] {
                assert!(
                    deps.contains(&index(&input)),
                    "i_v[{k}] must depend on {input}: {deps:?}"
                );
            }
        }
    }
}

/// The inputs that `name`'s InitialUnknown depends on (its dependencies that are inputs).
fn initial_input_dependencies(md: &ModelDescription, name: &str) -> Vec<String> {
    let index = md
        .model_variables
        .iter()
        .position(|v| v.name == name)
        .unwrap() as u32
        + 1;
    let unknown = md
        .model_structure
        .initial_unknowns
        .iter()
        .find(|u| u.index == index);
    let deps = unknown
        .unwrap_or_else(|| panic!("{name} is no InitialUnknown"))
        .dependencies
        .as_ref();
    let deps = deps.unwrap_or_else(|| panic!("{name}: dependencies unlisted (every Known)"));
    deps.iter()
        .map(|&d| &md.model_variables[d as usize - 1])
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.name.clone())
        .collect()
}

/// plant.md "Initialisation": the initial state is the equilibrium at x_0, computed from the
/// parameters alone, so the closed loop (plant x_p, v_p → controller, controller i_v → plant)
/// has no algebraic loop at initialisation; ModelStructure/InitialUnknowns must say so.
#[test]
fn initial_unknowns_list_their_real_dependencies_and_the_closed_loop_has_no_initial_loop() {
    let (plant, controller) = (
        open(Which::Plant, "init-deps"),
        open(Which::Controller, "init-deps"),
    );
    let (mp, mc) = (read_md(&plant), read_md(&controller));
    for md in [&mp, &mc] {
        assert!(
            md.model_structure
                .initial_unknowns
                .iter()
                .all(|u| u.dependencies.is_some()),
            "{}",
            md.model_name
        );
    }
    for state in [
        "x_p",
        "v_p",
        "p_1",
        "p_2",
        "Q_11",
        "phi",
        "y_tip",
        "cavitating",
    ] {
        assert!(
            initial_input_dependencies(&mp, state).is_empty(),
            "plant {state}"
        );
    }
    // The port pressures do read the current at initialisation (direct feedthrough).
    assert_eq!(initial_input_dependencies(&mp, "p_P"), ["i_v"]);
    let i_v = initial_input_dependencies(&mc, "i_v");
    assert!(
        i_v.contains(&"x_p".to_owned()) && i_v.contains(&"v_p".to_owned()),
        "{i_v:?}"
    );
    // The parameters are Knowns: x_0 is among the dependencies of the initial x_p.
    let x_p = mp
        .model_variables
        .iter()
        .position(|v| v.name == "x_p")
        .unwrap() as u32
        + 1;
    let x_0 = mp
        .model_variables
        .iter()
        .position(|v| v.name == "x_0")
        .unwrap() as u32
        + 1;
    let u = mp
        .model_structure
        .initial_unknowns
        .iter()
        .find(|u| u.index == x_p)
        .unwrap();
    assert!(u.dependencies.as_ref().unwrap().contains(&x_0));
    // The loop: controller.i_v needs plant.x_p and plant.v_p, which need no input.
    for feedback in ["x_p", "v_p"] {
        assert!(!initial_input_dependencies(&mp, feedback).contains(&"i_v".to_owned()));
    }
}

/// The same for the Stewart pair: the platform's initial state is the equilibrium at the
/// initial pose, from the parameters alone, so plant x_p[k], v_p[k] → controller, controller
/// i_v[k] → plant has no algebraic loop at initialisation.
#[test]
fn stewart_initial_unknowns_list_their_real_dependencies_and_the_closed_loop_has_no_initial_loop() {
    let (plant, controller) = (
        open(Which::StewartPlant, "init-deps"),
        open(Which::StewartController, "init-deps"),
    );
    let (mp, mc) = (read_md(&plant), read_md(&controller));
    for md in [&mp, &mc] {
        assert!(
            md.model_structure
                .initial_unknowns
                .iter()
                .all(|u| u.dependencies.is_some()),
            "{}",
            md.model_name
        );
    }
    let mut states: Vec<String> = [
        "x", "y", "z", "roll", "pitch", "yaw", "v_x", "omega_z", "z_home",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for array in ["x_p", "v_p", "p_1", "p_2", "F_leg", "i_hold"] {
        states.extend(legs(array));
    }
    for state in &states {
        assert!(
            initial_input_dependencies(&mp, state).is_empty(),
            "StewartPlatform {state}"
        );
    }
    // The initial pose is among the Knowns of the initial x_p[k].
    let index = |md: &ModelDescription, name: &str| {
        md.model_variables
            .iter()
            .position(|v| v.name == name)
            .unwrap() as u32
            + 1
    };
    for k in 1..=6 {
        let u = mp
            .model_structure
            .initial_unknowns
            .iter()
            .find(|u| u.index == index(&mp, &format!("x_p[{k}]")))
            .unwrap();
        let deps = u.dependencies.as_ref().unwrap();
        for p in ["x_0", "z_0", "yaw_0", "l_0"] {
            assert!(
                deps.contains(&index(&mp, p)),
                "x_p[{k}] at initialisation must depend on {p}"
            );
        }
        let i_v = initial_input_dependencies(&mc, &format!("i_v[{k}]"));
        for j in 1..=6 {
            assert!(
                i_v.contains(&format!("x_p[{j}]")) && i_v.contains(&format!("v_p[{j}]")),
                "i_v[{k}]: {i_v:?}"
            );
        }
    }
}
