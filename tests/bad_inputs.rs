//! Hostile values for every settable variable of the four FMUs, at every stage: instantiated,
//! initialization mode, stepComplete and terminated. NaN, ±inf, just beyond the declared
//! bounds, ±1e300, 1e-300, zero and the negated start value. Proves that a refused value is
//! fmi2Error with a message naming the variable (after fmi2Terminate: an illegal call), or in
//! stepComplete a logged fmi2Discard naming it after which the run goes on, and
//! that whatever is accepted leads, through initialization and steps, only to finite Reals or
//! to a logged fmi2Error / fmi2Discard: never a NaN or infinity in any Real read with OK.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::*;
use model_description::{Causality, ScalarVariable, Variability, VariableKind};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
}

const STAGES: [Stage; 4] = [
    Stage::Instantiated,
    Stage::InitializationMode,
    Stage::StepComplete,
    Stage::Terminated,
];

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    refused: usize,
    discarded: usize,
    accepted: usize,
    failed_later: usize,
}

/// Hostile Real values for `v`.
fn real_values(v: &ScalarVariable) -> Vec<f64> {
    let VariableKind::Real {
        attributes, start, ..
    } = &v.kind
    else {
        return vec![];
    };
    let mut out = vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        1e-300,
        0.0,
    ];
    if let Some(min) = attributes.min {
        out.push(min - 1e-9 * min.abs().max(1.0));
    }
    if let Some(max) = attributes.max {
        out.push(max + 1e-9 * max.abs().max(1.0));
    }
    if let Some(s) = start.filter(|s| *s != 0.0) {
        out.push(-s);
    }
    out
}

fn real_reads(fmu: &Fmu) -> Vec<u32> {
    fmu.model_description()
        .model_variables
        .iter()
        .filter(|v| matches!(v.kind, VariableKind::Real { .. }))
        .map(|v| v.value_reference)
        .collect()
}

/// Reads every Real: OK with all finite, or a logged fmi2Error. Returns whether it was OK.
fn reads_finite(inst: &Instance, reals: &[u32], context: &str) -> bool {
    let mut values = vec![f64::NAN; reals.len()];
    match inst.get_real(reals, &mut values).unwrap() {
        Status::Ok => {
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                panic!(
                    "{context}: value reference {} reads {} with fmi2OK",
                    reals[k], values[k]
                );
            }
            true
        }
        Status::Error => {
            expect_logged(&inst.take_log(), Status::Error, "fmi2GetReal", &[]);
            false
        }
        other => panic!("{context}: fmi2GetReal returned {other:?}"),
    }
}

/// A non-OK `status` must be a logged fmi2Error or fmi2Discard of `function`.
fn logged_failure(inst: &Instance, status: Status, function: &str, context: &str) {
    assert!(
        matches!(status, Status::Error | Status::Discard),
        "{context}: {function} returned {status:?}"
    );
    expect_logged(&inst.take_log(), status, function, &[]);
}

/// A C API call to make later, with its function name.
type NamedCall<'a> = (&'static str, Box<dyn Fn() -> Status + 'a>);

/// After an accepted value: through initialization (if not done) and five steps, reading every
/// Real after each call. Returns whether something failed (logged) on the way.
fn carry_on(
    which: Which,
    fmu: &Fmu,
    inst: &Instance,
    stage: Stage,
    reals: &[u32],
    context: &str,
) -> bool {
    let mut calls: Vec<NamedCall> = vec![];
    if stage == Stage::Instantiated {
        calls.push((
            "fmi2SetupExperiment",
            Box::new(|| inst.setup_experiment(None, 0.0, None)),
        ));
        calls.push((
            "fmi2EnterInitializationMode",
            Box::new(|| inst.enter_initialization_mode()),
        ));
    }
    if matches!(stage, Stage::Instantiated | Stage::InitializationMode) {
        calls.push((
            "fmi2ExitInitializationMode",
            Box::new(|| inst.exit_initialization_mode()),
        ));
    }
    for (function, call) in calls {
        let s = call();
        if s != Status::Ok {
            logged_failure(inst, s, function, context);
            return true;
        }
        if stage != Stage::Instantiated && !reads_finite(inst, reals, context) {
            return true;
        }
    }
    let mut t = inst.get_real_status(StatusKind::LastSuccessfulTime).1;
    let inputs: Vec<VrSignal> = signals(which)
        .into_iter()
        .map(|(n, f)| (vr(fmu, n), f))
        .collect();
    for _ in 0..5 {
        let s = inst.do_step(t, 1e-3, true);
        if s != Status::Ok {
            logged_failure(inst, s, "fmi2DoStep", context);
            return true;
        }
        t += 1e-3;
        if !reads_finite(inst, reals, context) {
            return true;
        }
        let (vrs, values): (Vec<u32>, Vec<f64>) = inputs.iter().map(|(vr, f)| (*vr, f(t))).unzip();
        let s = inst.set_real(&vrs, &values).unwrap();
        if s != Status::Ok {
            logged_failure(inst, s, "fmi2SetReal", context);
            return true;
        }
    }
    false
}

/// Brings a reset instance to `stage`.
fn reach(inst: &Instance, stage: Stage) {
    assert_eq!(inst.reset(), Status::Ok);
    if stage == Stage::Instantiated {
        return;
    }
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    if stage == Stage::InitializationMode {
        return;
    }
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    steps(inst, 0.0, 1e-3, 3);
    if stage == Stage::Terminated {
        assert_eq!(inst.terminate(), Status::Ok);
    }
}

/// Sets `value` (a Real or an Integer) on `v` at `stage` and checks what follows.
fn try_value(
    which: Which,
    fmu: &Fmu,
    inst: &Instance,
    v: &ScalarVariable,
    stage: Stage,
    value: Result<f64, i32>,
    tally: &mut Tally,
) {
    let reals = real_reads(fmu);
    reach(inst, stage);
    inst.take_log();
    let context = format!("{which:?} {} = {value:?} in {stage:?}", v.name);
    let (function, status) = match value {
        Ok(x) => (
            "fmi2SetReal",
            inst.set_real(&[v.value_reference], &[x]).unwrap(),
        ),
        Err(n) => (
            "fmi2SetInteger",
            inst.set_integer(&[v.value_reference], &[n]).unwrap(),
        ),
    };
    tally.cases += 1;
    match status {
        Status::Ok => {
            assert_ne!(
                stage,
                Stage::Terminated,
                "{context}: accepted after fmi2Terminate"
            );
            tally.accepted += 1;
            if carry_on(which, fmu, inst, stage, &reals, &context) {
                tally.failed_later += 1;
            }
        }
        Status::Error => {
            tally.refused += 1;
            let needle = if stage == Stage::Terminated {
                "illegal call sequence"
            } else {
                v.name.as_str()
            };
            expect_error(inst, status, function, &[needle]);
            // The instance is in the error state; the values read are still finite.
            reads_finite(inst, &reals, &context);
        }
        // A value whose outputs a computation of the model cannot reach (the Stewart
        // controller's forward kinematics): not taken, logged, and the run goes on.
        Status::Discard => {
            assert_eq!(
                stage,
                Stage::StepComplete,
                "{context}: a discard outside stepComplete"
            );
            tally.discarded += 1;
            expect_logged(
                &inst.take_log(),
                Status::Discard,
                function,
                &[v.name.as_str()],
            );
            reads_finite(inst, &reals, &context);
            let t = get_real_status_time(inst);
            assert_eq!(
                inst.do_step(t, 1e-3, true),
                Status::Ok,
                "{context}: no step after the discard: {:?}",
                inst.take_log()
            );
        }
        other => panic!("{context}: {function} returned {other:?}"),
    }
}

/// The FMU's last successful time.
fn get_real_status_time(inst: &Instance) -> f64 {
    let (s, t) = inst.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(s, Status::Ok);
    t
}

fn settable(v: &ScalarVariable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input)
        && v.variability != Variability::Constant
}

#[test]
fn hostile_values_at_every_stage_are_refused_by_name_or_stay_finite() {
    for which in Which::ALL {
        let fmu = open(which, "bad-inputs");
        let inst = fmu.instantiate("bad", false, true).unwrap();
        let mut tally = Tally::default();
        let variables: Vec<ScalarVariable> = fmu
            .model_description()
            .model_variables
            .iter()
            .filter(|v| settable(v))
            .cloned()
            .collect();
        for v in &variables {
            for stage in STAGES {
                match &v.kind {
                    VariableKind::Real { .. } => {
                        for x in real_values(v) {
                            try_value(which, &fmu, &inst, v, stage, Ok(x), &mut tally);
                        }
                    }
                    VariableKind::Integer { .. } | VariableKind::Enumeration { .. } => {
                        for n in [0, -1, 99, i32::MIN, i32::MAX] {
                            try_value(which, &fmu, &inst, v, stage, Err(n), &mut tally);
                        }
                    }
                    _ => {}
                }
            }
        }
        println!(
            "{which:?}: {} variables, {} cases: {} refused by name, {} discarded, {} accepted ({} of them failed later with a logged error or discard)",
            variables.len(),
            tally.cases,
            tally.refused,
            tally.discarded,
            tally.accepted,
            tally.failed_later
        );
        assert!(tally.refused > 0 && tally.accepted > 0, "{tally:?}");
    }
}
