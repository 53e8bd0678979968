//! The Model Exchange half of the fuzz engine (shared by `tests/fuzz_exchange.rs` and the
//! libFuzzer targets `*_exchange` in `fuzz/`): random sequences of the ten ME functions and the
//! common ones an ME instance meets (setup, initialization, termination, `fmi2DoStep`,
//! `fmi2GetReal`, `fmi2GetDirectionalDerivative`), in legal and illegal orders, with trial
//! states (near, far, non-finite), times, wrong sizes and NULL pointers, and event
//! iterations. It mirrors the Model Exchange state table of FMI 2.0 §3.2.3 and asserts after
//! every call that the status is valid, that it is `fmi2Error` whenever the table or certainly
//! wrong arguments demand it (logged with the instance's and the function's name), and that
//! no value read with OK is NaN or inf; after each sequence, `fmi2Reset` plus a legal run
//! reproduces a fresh instance bit for bit.

use std::ffi::CString;

use super::Source;
use fmi_import::ffi::{self, fmi2Component, fmi2EventInfo, ExchangeFunctions, Functions};
use fmi_import::{Callbacks, LogRecord, Status};
use model_description::{Causality, ModelDescription, Variability, VariableKind};

/// The states of a Model Exchange instance (never fatal).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    Event,
    Continuous,
    Terminated,
    Error,
}

/// The calls of a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Call {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    SetTime,
    SetContinuousStates,
    GetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetNominalsOfContinuousStates,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    Terminate,
    DoStep,
    GetReal,
    GetDirectionalDerivative,
}

const CALLS: [Call; 17] = [
    Call::SetupExperiment,
    Call::EnterInitializationMode,
    Call::ExitInitializationMode,
    Call::SetTime,
    Call::SetContinuousStates,
    Call::GetContinuousStates,
    Call::GetDerivatives,
    Call::GetEventIndicators,
    Call::GetNominalsOfContinuousStates,
    Call::EnterEventMode,
    Call::NewDiscreteStates,
    Call::EnterContinuousTimeMode,
    Call::CompletedIntegratorStep,
    Call::Terminate,
    Call::DoStep,
    Call::GetReal,
    Call::GetDirectionalDerivative,
];

impl Call {
    /// May it be called in `p` (FMI 2.0 §3.2.3, the Model Exchange table)?
    fn allowed(self, p: Phase) -> bool {
        use Phase::*;
        match self {
            Call::SetupExperiment | Call::EnterInitializationMode => p == Instantiated,
            Call::ExitInitializationMode => p == Initialization,
            Call::SetTime | Call::EnterEventMode => matches!(p, Event | Continuous),
            Call::SetContinuousStates | Call::CompletedIntegratorStep => p == Continuous,
            Call::GetDerivatives => matches!(p, Event | Continuous | Terminated | Error),
            Call::GetContinuousStates | Call::GetEventIndicators => {
                matches!(p, Initialization | Event | Continuous | Terminated | Error)
            }
            Call::GetNominalsOfContinuousStates => {
                matches!(p, Instantiated | Event | Continuous | Terminated | Error)
            }
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => p == Event,
            Call::Terminate => matches!(p, Event | Continuous),
            Call::DoStep => false,
            Call::GetReal => p != Instantiated,
            Call::GetDirectionalDerivative => {
                matches!(p, Initialization | Event | Continuous | Terminated | Error)
            }
        }
    }
}

struct Instance {
    c: fmi2Component,
    callbacks: Callbacks,
    _name: CString,
    name: String,
    phase: Phase,
}

pub struct Exchange<'a> {
    f: &'a Functions,
    me: &'a ExchangeFunctions,
    guid: CString,
    uri: CString,
    nx: usize,
    nz: usize,
    outputs: Vec<u32>,
    /// The unknowns of the partial derivatives (state derivatives, Real outputs) and their
    /// Knowns (states, continuous Real inputs); `directional`: the FMU provides them.
    unknowns: Vec<u32>,
    knowns: Vec<u32>,
    /// A Real that is neither (a parameter), or none.
    not_known: Option<u32>,
    directional: bool,
    reference: Vec<u64>,
    pub calls: u64,
    pub by_status: [u64; 5],
}

/// A random number below `n` from `s`.
fn below(s: &mut dyn Source, n: usize) -> usize {
    (s.next_u64() % n.max(1) as u64) as usize
}

impl Exchange<'_> {
    fn instantiate(&self, name: &str) -> Instance {
        let callbacks = Callbacks::new();
        let name_c = CString::new(name).unwrap();
        // SAFETY: valid strings; the callbacks outlive the instance.
        let c = unsafe {
            (self.f.fmi2Instantiate)(
                name_c.as_ptr(),
                ffi::fmi2ModelExchange,
                self.guid.as_ptr(),
                self.uri.as_ptr(),
                callbacks.as_ptr(),
                ffi::fmi2False,
                ffi::fmi2True,
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate(ME) failed: {:?}",
            callbacks.log()
        );
        Instance {
            c,
            callbacks,
            _name: name_c,
            name: name.to_owned(),
            phase: Phase::Instantiated,
        }
    }

    /// The checks after every call; the instance's phase after it.
    fn settle(
        &mut self,
        inst: &mut Instance,
        call: Call,
        status: ffi::fmi2Status,
        wrong: bool,
        next: Phase,
    ) {
        self.calls += 1;
        assert!((0..=4).contains(&status.0), "{call:?} returned {status}");
        self.by_status[status.0 as usize] += 1;
        let log: Vec<LogRecord> = inst.callbacks.take_log();
        let legal = call.allowed(inst.phase);
        if !legal || wrong {
            assert_eq!(
                status,
                ffi::fmi2Error,
                "{call:?} in {:?} (wrong arguments: {wrong}) returned {status}",
                inst.phase
            );
        }
        if let Some(r) = log.iter().find(|r| r.instance_name != inst.name) {
            panic!("a record names {:?}, not {:?}", r.instance_name, inst.name);
        }
        let c_name = format!("fmi2{call:?}");
        if status == ffi::fmi2Error {
            assert!(
                log.iter()
                    .any(|r| r.status == Status::Error && r.message.contains(&c_name)),
                "{c_name} returned fmi2Error without naming itself in the log: {log:?}"
            );
            inst.phase = Phase::Error;
        } else if status == ffi::fmi2OK && legal {
            inst.phase = next;
        }
    }

    /// One random call on `inst`.
    fn call(&mut self, s: &mut dyn Source, inst: &mut Instance) {
        // Mostly the legal next call, else anything.
        let call = if below(s, 100) < 80 {
            self.legal_next(s, inst.phase)
        } else {
            CALLS[below(s, CALLS.len())]
        };
        let c = inst.c;
        let (f, me) = (self.f, self.me);
        let mut buffer = vec![f64::NAN; self.nx.max(self.nz) + 2];
        // A length: mostly right, sometimes one too many or too few.
        let len = |right: usize, s: &mut dyn Source| match below(s, 20) {
            0 => (right + 1, true),
            1 if right > 0 => (right - 1, true),
            _ => (right, false),
        };
        let phase = inst.phase;
        match call {
            Call::SetupExperiment => {
                // SAFETY: plain values.
                let st = unsafe { (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) };
                self.settle(inst, call, st, false, phase);
            }
            Call::EnterInitializationMode => {
                // SAFETY: a live instance.
                let st = unsafe { (f.fmi2EnterInitializationMode)(c) };
                self.settle(inst, call, st, false, Phase::Initialization);
            }
            Call::ExitInitializationMode => {
                // SAFETY: a live instance.
                let st = unsafe { (f.fmi2ExitInitializationMode)(c) };
                self.settle(inst, call, st, false, Phase::Event);
            }
            Call::SetTime => {
                let t = [0.0, 1e-3, 0.37, 2.5, -1.0, f64::NAN][below(s, 6)];
                // SAFETY: a plain value.
                let st = unsafe { (me.fmi2SetTime)(c, t) };
                self.settle(inst, call, st, !t.is_finite(), phase);
            }
            Call::SetContinuousStates => {
                let (n, wrong_len) = len(self.nx, s);
                let mut x = vec![0.0; n];
                let good = self.legal_states(c, &mut x);
                let kind = below(s, 10);
                if good && n > 0 {
                    let k = below(s, n);
                    match kind {
                        0 => x[k] = f64::NAN,
                        1 => x[k] = f64::INFINITY,
                        2 => x[k] *= 1.0 + 1e-3,
                        3 => x[k] = -x[k] * 1e6,
                        _ => {}
                    }
                }
                let null = below(s, 20) == 0 && n > 0;
                let ptr = if null { std::ptr::null() } else { x.as_ptr() };
                // SAFETY: `x` holds `n` values, or NULL (refused).
                let st = unsafe { (me.fmi2SetContinuousStates)(c, ptr, n) };
                let non_finite = x.iter().any(|v| !v.is_finite());
                self.settle(inst, call, st, wrong_len || null || non_finite, phase);
            }
            Call::GetContinuousStates
            | Call::GetDerivatives
            | Call::GetEventIndicators
            | Call::GetNominalsOfContinuousStates => {
                let (fun, right) = match call {
                    Call::GetContinuousStates => (me.fmi2GetContinuousStates, self.nx),
                    Call::GetDerivatives => (me.fmi2GetDerivatives, self.nx),
                    Call::GetEventIndicators => (me.fmi2GetEventIndicators, self.nz),
                    _ => (me.fmi2GetNominalsOfContinuousStates, self.nx),
                };
                let (n, wrong_len) = len(right, s);
                let null = below(s, 20) == 0 && n > 0;
                let ptr = if null {
                    std::ptr::null_mut()
                } else {
                    buffer.as_mut_ptr()
                };
                // SAFETY: `buffer` has room for `n` values, or NULL (refused).
                let st = unsafe { fun(c, ptr, n) };
                self.settle(inst, call, st, wrong_len || null, phase);
                if st == ffi::fmi2OK {
                    assert!(
                        buffer[..n].iter().all(|v| v.is_finite()),
                        "{call:?} returned OK with {:?}",
                        &buffer[..n]
                    );
                }
            }
            Call::EnterEventMode => {
                // SAFETY: a live instance.
                let st = unsafe { (me.fmi2EnterEventMode)(c) };
                self.settle(inst, call, st, false, Phase::Event);
            }
            Call::NewDiscreteStates => {
                let mut info = fmi2EventInfo::default();
                let null = below(s, 20) == 0;
                let ptr: *mut fmi2EventInfo = if null {
                    std::ptr::null_mut()
                } else {
                    &mut info
                };
                // SAFETY: a valid out-pointer, or NULL (refused).
                let st = unsafe { (me.fmi2NewDiscreteStates)(c, ptr) };
                self.settle(inst, call, st, null, phase);
                if st == ffi::fmi2OK && info.nextEventTimeDefined != 0 {
                    assert!(info.nextEventTime.is_finite());
                }
            }
            Call::EnterContinuousTimeMode => {
                // SAFETY: a live instance.
                let st = unsafe { (me.fmi2EnterContinuousTimeMode)(c) };
                self.settle(inst, call, st, false, Phase::Continuous);
            }
            Call::CompletedIntegratorStep => {
                let (mut event, mut terminate) = (0, 0);
                let null = below(s, 20) == 0;
                let pe: *mut i32 = if null {
                    std::ptr::null_mut()
                } else {
                    &mut event
                };
                // SAFETY: valid out-pointers, or NULL (refused).
                let st = unsafe { (me.fmi2CompletedIntegratorStep)(c, 1, pe, &mut terminate) };
                self.settle(inst, call, st, null, phase);
            }
            Call::Terminate => {
                // SAFETY: a live instance.
                let st = unsafe { (f.fmi2Terminate)(c) };
                self.settle(inst, call, st, false, Phase::Terminated);
            }
            Call::DoStep => {
                // SAFETY: plain values.
                let st = unsafe { (f.fmi2DoStep)(c, 0.0, 1e-3, 1) };
                self.settle(inst, call, st, false, phase);
            }
            Call::GetReal => {
                let mut v = vec![f64::NAN; self.outputs.len()];
                // SAFETY: arrays of the length passed.
                let st =
                    unsafe { (f.fmi2GetReal)(c, self.outputs.as_ptr(), v.len(), v.as_mut_ptr()) };
                self.settle(inst, call, st, false, phase);
                if st == ffi::fmi2OK {
                    assert!(v.iter().all(|x| x.is_finite()), "outputs {v:?}");
                }
            }
            Call::GetDirectionalDerivative => {
                let pick = |pool: &[u32], s: &mut dyn Source| -> Vec<u32> {
                    let n = 1 + below(s, pool.len().clamp(1, 6));
                    (0..n).map(|_| pool[below(s, pool.len())]).collect()
                };
                if self.unknowns.is_empty() || self.knowns.is_empty() {
                    return;
                }
                let unknowns = pick(&self.unknowns, s);
                let mut knowns = pick(&self.knowns, s);
                let foreign = match self.not_known {
                    Some(vr) if below(s, 10) == 0 => {
                        knowns[0] = vr;
                        true
                    }
                    _ => false,
                };
                let seed: Vec<f64> = knowns
                    .iter()
                    .map(|_| [1.0, -0.5, 1e-3, 0.0][below(s, 4)])
                    .collect();
                let mut out = vec![f64::NAN; unknowns.len()];
                // SAFETY: arrays of the lengths passed.
                let st = unsafe {
                    (f.fmi2GetDirectionalDerivative)(
                        c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                self.settle(inst, call, st, foreign || !self.directional, phase);
                if st == ffi::fmi2OK {
                    assert!(out.iter().all(|v| v.is_finite()), "partials {out:?}");
                }
            }
        }
    }

    /// The call that moves a legal sequence on from `p` (with trial states and event
    /// iterations on the way).
    fn legal_next(&self, s: &mut dyn Source, p: Phase) -> Call {
        let k = below(s, 100);
        match p {
            Phase::Instantiated if k < 40 => Call::SetupExperiment,
            Phase::Instantiated => Call::EnterInitializationMode,
            Phase::Initialization => Call::ExitInitializationMode,
            Phase::Event if k < 60 => Call::NewDiscreteStates,
            Phase::Event if k < 95 => Call::EnterContinuousTimeMode,
            Phase::Event => Call::Terminate,
            Phase::Continuous => [
                Call::SetTime,
                Call::SetContinuousStates,
                Call::GetDerivatives,
                Call::GetEventIndicators,
                Call::CompletedIntegratorStep,
                Call::EnterEventMode,
                Call::GetReal,
                Call::GetDirectionalDerivative,
            ][k % 8],
            Phase::Terminated | Phase::Error => Call::GetDerivatives,
        }
    }

    /// The instance's current states into `x` when it can give them (the trial states are
    /// taken near them); false otherwise.
    fn legal_states(&self, c: fmi2Component, x: &mut [f64]) -> bool {
        if x.len() != self.nx {
            return false;
        }
        // SAFETY: `x` holds nx values; a refused call leaves it as it was.
        let st = unsafe { (self.me.fmi2GetContinuousStates)(c, x.as_mut_ptr(), x.len()) };
        st == ffi::fmi2OK
    }

    /// The legal run from instantiated: initialization, the event iteration, then 12 explicit
    /// Euler steps of 0.1 µs (small enough for the stiffest pole), 1 ms apart in time; the
    /// bits of states, derivatives and indicators at each.
    fn legal_run(&self, c: fmi2Component, log: &Callbacks) -> Vec<u64> {
        let (f, me) = (self.f, self.me);
        let must = |st: ffi::fmi2Status, what: &str| {
            assert_eq!(st, ffi::fmi2OK, "{what}: {:?}", log.log())
        };
        let mut out = Vec::new();
        // SAFETY: a live instance; every array has the length passed.
        unsafe {
            must((f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
            must((f.fmi2EnterInitializationMode)(c), "enter");
            must((f.fmi2ExitInitializationMode)(c), "exit");
            let mut info = fmi2EventInfo::default();
            loop {
                must(
                    (me.fmi2NewDiscreteStates)(c, &mut info),
                    "new discrete states",
                );
                if info.newDiscreteStatesNeeded == 0 {
                    break;
                }
            }
            must((me.fmi2EnterContinuousTimeMode)(c), "continuous time");
            let (mut x, mut dx, mut z) =
                (vec![0.0; self.nx], vec![0.0; self.nx], vec![0.0; self.nz]);
            must(
                (me.fmi2GetContinuousStates)(c, x.as_mut_ptr(), self.nx),
                "states",
            );
            for k in 0..12 {
                must((me.fmi2SetTime)(c, f64::from(k) * 1e-3), "time");
                must(
                    (me.fmi2SetContinuousStates)(c, x.as_ptr(), self.nx),
                    "set states",
                );
                must(
                    (me.fmi2GetDerivatives)(c, dx.as_mut_ptr(), self.nx),
                    "derivatives",
                );
                must(
                    (me.fmi2GetEventIndicators)(c, z.as_mut_ptr(), self.nz),
                    "indicators",
                );
                let (mut event, mut terminate) = (0, 0);
                must(
                    (me.fmi2CompletedIntegratorStep)(c, 1, &mut event, &mut terminate),
                    "completed",
                );
                out.extend(x.iter().chain(&dx).chain(&z).map(|v| v.to_bits()));
                for (xi, di) in x.iter_mut().zip(&dx) {
                    *xi += 1e-7 * di;
                }
            }
        }
        out
    }
}

impl<'a> Exchange<'a> {
    /// The engine for the FMU with these functions and description (`uri` its resources);
    /// runs the reference legal run on a fresh instance.
    pub fn new(
        f: &'a Functions,
        me: &'a ExchangeFunctions,
        md: &ModelDescription,
        uri: &str,
    ) -> Exchange<'a> {
        let real =
            |v: &&model_description::ScalarVariable| matches!(v.kind, VariableKind::Real { .. });
        let outputs: Vec<u32> = md
            .model_variables
            .iter()
            .filter(real)
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        let vr_of = |index: u32| md.model_variables[index as usize - 1].value_reference;
        let derivatives = md
            .model_structure
            .derivatives
            .iter()
            .map(|u| vr_of(u.index));
        let states = md.model_structure.derivatives.iter().filter_map(|u| {
            match md.model_variables[u.index as usize - 1].kind {
                VariableKind::Real {
                    derivative: Some(s),
                    ..
                } => Some(vr_of(s)),
                _ => None,
            }
        });
        let inputs = md
            .model_variables
            .iter()
            .filter(real)
            .filter(|v| v.causality == Causality::Input && v.variability == Variability::Continuous)
            .map(|v| v.value_reference);
        let not_known = md
            .model_variables
            .iter()
            .filter(real)
            .find(|v| v.causality == Causality::Parameter)
            .map(|v| v.value_reference);
        let directional = md
            .model_exchange
            .as_ref()
            .is_some_and(|m| m.provides_directional_derivative);
        let mut engine = Exchange {
            f,
            me,
            guid: CString::new(md.guid.clone()).unwrap(),
            uri: CString::new(uri).unwrap(),
            nx: md.model_structure.derivatives.len(),
            nz: md.number_of_event_indicators.unwrap_or(0) as usize,
            unknowns: derivatives.chain(outputs.iter().copied()).collect(),
            knowns: states.chain(inputs).collect(),
            outputs,
            not_known,
            directional,
            reference: Vec::new(),
            calls: 0,
            by_status: [0; 5],
        };
        let fresh = engine.instantiate("reference");
        engine.reference = engine.legal_run(fresh.c, &fresh.callbacks);
        // SAFETY: a live instance, freed once.
        unsafe { (engine.f.fmi2FreeInstance)(fresh.c) };
        engine
    }

    /// One sequence of at most `max_calls` calls chosen by `s` on a new instance named
    /// `label`, then fmi2Reset and the legal run, which must equal a fresh instance's.
    pub fn sequence(&mut self, s: &mut dyn Source, label: &str, max_calls: usize) {
        let mut inst = self.instantiate(label);
        for _ in 0..1 + below(s, max_calls.max(1)) {
            if s.exhausted() {
                break;
            }
            self.call(s, &mut inst);
        }
        // SAFETY: a live instance.
        let st = unsafe { (self.f.fmi2Reset)(inst.c) };
        assert_eq!(st, ffi::fmi2OK, "{label}: fmi2Reset from {:?}", inst.phase);
        inst.callbacks.take_log();
        let run = self.legal_run(inst.c, &inst.callbacks);
        assert!(
            run == self.reference,
            "{label}: after fmi2Reset the legal run differs from a fresh instance's"
        );
        // SAFETY: a live instance, freed once.
        unsafe { (self.f.fmi2FreeInstance)(inst.c) };
    }
}
