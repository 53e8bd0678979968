//! A deterministic fuzzer of an FMU's raw FMI 2.0 C API (shared by `tests/fuzz_api.rs` and
//! the libFuzzer target in `fuzz/`).
//!
//! It drives random sequences of every fmi2 function, with random and hostile arguments (null
//! pointers, empty and long arrays, unknown and mistyped value references, NaN/inf, zero and
//! negative steps, wrong communication points, foreign, freed and junk FMU states, corrupted
//! serialized states, dead instance pointers), in every state. It mirrors the co-simulation
//! state machine of FMI 2.0 §4.2.4 (written here from the standard's table) and asserts after
//! every call:
//! * the status is a valid `fmi2Status`; a call the table forbids in the current state, or
//!   whose arguments are certainly wrong, returns `fmi2Error`;
//! * every `fmi2Error` is logged under `logStatusError` with the instance name and the
//!   function name, every `fmi2Discard` under `logStatusDiscard` whenever that category is
//!   enabled (and never when it is not), an OK call logs no error, and no panic was caught;
//! * every Real read with OK is finite;
//! * at the end of each sequence, `fmi2Reset` and a legal run give bit-identical outputs to
//!   a fresh instance.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::BTreeMap;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use fmi_import::{ffi, Callbacks, Fmu, LogRecord};
use model_description::{Causality, ModelDescription, VariableKind};

pub mod exchange;

// ---- where the choices come from ------------------------------------------------------------

/// A stream of random words: a PRNG for the test suite, the fuzz input for libFuzzer.
pub trait Source {
    fn next_u64(&mut self) -> u64;
    /// True once a finite input is used up (the sequence then ends).
    fn exhausted(&self) -> bool {
        false
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, seedable, good enough to pick calls.
pub struct SplitMix64(pub u64);

impl Source for SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// The bytes of a libFuzzer input, 8 at a time (zeros once used up).
pub struct ByteSource<'a> {
    pub data: &'a [u8],
    pub pos: usize,
}

impl Source for ByteSource<'_> {
    fn next_u64(&mut self) -> u64 {
        let mut word = [0u8; 8];
        let end = (self.pos + 8).min(self.data.len());
        if self.pos < end {
            word[..end - self.pos].copy_from_slice(&self.data[self.pos..end]);
        }
        self.pos += 8;
        u64::from_le_bytes(word)
    }
    fn exhausted(&self) -> bool {
        self.pos >= self.data.len()
    }
}

struct Rng<'s>(&'s mut dyn Source);

impl Rng<'_> {
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.0.next_u64() % n as u64) as usize
        }
    }
    fn percent(&mut self, p: usize) -> bool {
        self.below(100) < p
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
    fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ---- the FMU under test ---------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
struct RealVar {
    vr: u32,
    min: f64,
    max: f64,
    start: f64,
    input: bool,
}

/// A smooth input signal for the legal run: (variable name, value at time t).
pub type Signal = (&'static str, fn(f64) -> f64);

/// A [`Signal`] with its input resolved to a value reference.
type VrSignal = (u32, fn(f64) -> f64);

/// What the fuzzer knows of one FMU: its functions, GUID and variables.
pub struct Target {
    f: ffi::Functions,
    guid: CString,
    uri: CString,
    reals: Vec<RealVar>,
    /// (vr, min, max) of Integers and Enumerations.
    ints: Vec<(u32, i32, i32)>,
    bools: Vec<u32>,
    all: Vec<u32>,
    unknown: Vec<u32>,
    outputs: Vec<u32>,
    bool_outputs: Vec<u32>,
    categories: Vec<CString>,
    can_interpolate: bool,
    /// The description declares `<ModelExchange>`: fmuType fmi2ModelExchange is valid.
    model_exchange: bool,
    /// `providesDirectionalDerivative` (and first-order output derivatives in co-simulation).
    directional: bool,
    /// `maxOutputDerivativeOrder` ≥ 1.
    output_derivatives: bool,
    inputs: Vec<VrSignal>,
    recipes: Vec<Vec<(u32, Value)>>,
}

/// A value to set by name in a recipe.
#[derive(Clone, Copy, Debug)]
pub enum Value {
    Real(f64),
    Integer(i32),
}

/// Settings (made in state instantiated) under which a later step fails with fmi2Discard.
pub type Recipe = &'static [(&'static str, Value)];

/// The recipes of this project's FMUs, by model identifier (as in tests/fmi_api.rs): a plant
/// with an absurd mechanism and full valve current, a controller asked for an unreachable tip
/// sine; a platform of 1e-300 kg under full current, a Stewart controller asked for a heave
/// sine of infinite acceleration (1e300 Hz).
pub fn recipes(model_identifier: &str) -> Vec<Recipe> {
    match model_identifier {
        "HydraulicServo" => vec![&[
            ("m_p", Value::Real(1e-300)),
            ("J_beam", Value::Real(0.0)),
            ("J_cyl", Value::Real(0.0)),
            ("m_load", Value::Real(0.0)),
            ("i_v", Value::Real(0.015)),
        ]],
        "JointSpaceController" => vec![&[
            ("reference", Value::Integer(5)),
            ("reference_space", Value::Integer(3)),
            ("x_start", Value::Real(0.0)),
            ("x_end", Value::Real(0.0)),
            ("t_start", Value::Real(0.0)),
            ("amplitude", Value::Real(10.0)),
        ]],
        "StewartPlatform" => vec![&[
            ("m_pl", Value::Real(1e-300)),
            ("i_v[1]", Value::Real(0.015)),
            ("i_v[2]", Value::Real(0.015)),
            ("i_v[3]", Value::Real(0.015)),
            ("i_v[4]", Value::Real(0.015)),
            ("i_v[5]", Value::Real(0.015)),
            ("i_v[6]", Value::Real(0.015)),
        ]],
        "StewartController" => vec![&[
            ("reference", Value::Integer(4)),
            ("amplitude_z", Value::Real(0.01)),
            ("t_start", Value::Real(0.05)),
            ("frequency", Value::Real(1e300)),
        ]],
        _ => vec![],
    }
}

impl Target {
    /// Reads the model description of a loaded `fmu`; `inputs` drive the legal run.
    pub fn new(fmu: &Fmu, inputs: &[Signal], recipes: &[Recipe]) -> Target {
        Target::from_parts(
            fmu.model_description(),
            *fmu.raw(),
            &fmu.resource_uri(),
            inputs,
            recipes,
        )
    }

    /// As [`Target::new`], from a model description and the functions that implement it (the
    /// libFuzzer targets link the FMU's code into the fuzzer instead of loading a library).
    pub fn from_parts(
        md: &ModelDescription,
        f: ffi::Functions,
        resource_uri: &str,
        inputs: &[Signal],
        recipes: &[Recipe],
    ) -> Target {
        let vr = |name: &str| match md.model_variables.iter().find(|v| v.name == name) {
            Some(v) => v.value_reference,
            None => panic!("{}: no variable {name}", md.model_name),
        };
        let mut t = Target {
            f,
            guid: CString::new(md.guid.clone()).unwrap(),
            uri: CString::new(resource_uri).unwrap(),
            reals: vec![],
            ints: vec![],
            bools: vec![],
            all: vec![],
            unknown: vec![],
            outputs: vec![],
            bool_outputs: vec![],
            categories: md
                .log_categories
                .iter()
                .map(|c| CString::new(c.name.clone()).unwrap())
                .collect(),
            can_interpolate: md
                .co_simulation
                .as_ref()
                .is_some_and(|c| c.can_interpolate_inputs),
            model_exchange: md.model_exchange.is_some(),
            directional: md
                .co_simulation
                .as_ref()
                .is_some_and(|c| c.provides_directional_derivative),
            output_derivatives: md
                .co_simulation
                .as_ref()
                .is_some_and(|c| c.max_output_derivative_order > 0),
            inputs: vec![],
            recipes: recipes
                .iter()
                .map(|r| r.iter().map(|(name, v)| (vr(name), *v)).collect())
                .collect(),
        };
        for v in &md.model_variables {
            t.all.push(v.value_reference);
            let output = v.causality == Causality::Output;
            match &v.kind {
                VariableKind::Real {
                    attributes, start, ..
                } => {
                    t.reals.push(RealVar {
                        vr: v.value_reference,
                        min: attributes.min.unwrap_or(f64::NEG_INFINITY),
                        max: attributes.max.unwrap_or(f64::INFINITY),
                        start: start.unwrap_or(0.0),
                        input: v.causality == Causality::Input,
                    });
                    if output {
                        t.outputs.push(v.value_reference);
                    }
                }
                VariableKind::Integer { min, max, .. }
                | VariableKind::Enumeration { min, max, .. } => t.ints.push((
                    v.value_reference,
                    min.unwrap_or(i32::MIN),
                    max.unwrap_or(i32::MAX),
                )),
                VariableKind::Boolean { .. } => {
                    t.bools.push(v.value_reference);
                    if output {
                        t.bool_outputs.push(v.value_reference);
                    }
                }
                VariableKind::String { .. } => {}
            }
        }
        let n = t.all.iter().max().map_or(0, |m| m + 1);
        t.unknown = vec![n, n + 1, n + 1000, 1 << 31, u32::MAX];
        t.inputs = inputs.iter().map(|(name, f)| (vr(name), *f)).collect();
        t
    }
}

// ---- the state machine of FMI 2.0 §4.2.4 ----------------------------------------------------

/// The states a synchronous co-simulation slave can be in (never stepInProgress or fatal).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// The fmi2 functions, by what they do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const FUNCTIONS: [Call; 34] = [
    Call::GetTypesPlatform,
    Call::GetVersion,
    Call::SetDebugLogging,
    Call::Instantiate,
    Call::FreeInstance,
    Call::SetupExperiment,
    Call::EnterInitializationMode,
    Call::ExitInitializationMode,
    Call::Terminate,
    Call::Reset,
    Call::GetReal,
    Call::GetInteger,
    Call::GetBoolean,
    Call::GetString,
    Call::SetReal,
    Call::SetInteger,
    Call::SetBoolean,
    Call::SetString,
    Call::GetFMUstate,
    Call::SetFMUstate,
    Call::FreeFMUstate,
    Call::SerializedFMUstateSize,
    Call::SerializeFMUstate,
    Call::DeSerializeFMUstate,
    Call::GetDirectionalDerivative,
    Call::SetRealInputDerivatives,
    Call::GetRealOutputDerivatives,
    Call::DoStep,
    Call::CancelStep,
    Call::GetStatus,
    Call::GetRealStatus,
    Call::GetIntegerStatus,
    Call::GetBooleanStatus,
    Call::GetStringStatus,
];

impl Call {
    /// The C name (`fmi2` + the variant name), as the FMU names it in its messages.
    fn c_name(self) -> String {
        format!("fmi2{self:?}")
    }

    /// May this function be called in `p`? (FMI 2.0 §4.2.4, the co-simulation table.)
    fn allowed(self, p: Phase) -> bool {
        use Phase::*;
        match self {
            Call::SetupExperiment | Call::EnterInitializationMode => p == Instantiated,
            Call::ExitInitializationMode => p == InitializationMode,
            Call::Terminate => matches!(p, StepComplete | StepFailed),
            Call::GetReal
            | Call::GetInteger
            | Call::GetBoolean
            | Call::GetString
            | Call::GetDirectionalDerivative => p != Instantiated,
            Call::SetReal
            | Call::SetInteger
            | Call::SetBoolean
            | Call::SetString
            | Call::SetRealInputDerivatives => {
                matches!(p, Instantiated | InitializationMode | StepComplete)
            }
            Call::GetRealOutputDerivatives => {
                matches!(p, StepComplete | StepFailed | Terminated | Error)
            }
            Call::DoStep => p == StepComplete,
            Call::CancelStep => false, // only in stepInProgress, which a synchronous slave never is
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => matches!(p, StepComplete | StepFailed | Terminated),
            _ => true,
        }
    }
}

// ---- bookkeeping ----------------------------------------------------------------------------

/// The figures of a fuzz run.
#[derive(Debug, Default)]
pub struct Stats {
    pub sequences: u64,
    pub calls: u64,
    /// Calls by returned status: OK, Warning, Discard, Error, Fatal.
    pub by_status: [u64; 5],
    pub by_function: BTreeMap<String, u64>,
    /// Calls made on an instance in each state.
    pub by_phase: BTreeMap<String, u64>,
    pub instantiations: u64,
    pub refused_instantiations: u64,
    pub reset_checks: u64,
    pub reset_checks_after_error: u64,
    pub states_deserialized: u64,
}

impl Stats {
    /// Adds the figures of `other`.
    pub fn add(&mut self, other: &Stats) {
        self.sequences += other.sequences;
        self.calls += other.calls;
        for i in 0..5 {
            self.by_status[i] += other.by_status[i];
        }
        for (k, v) in &other.by_function {
            *self.by_function.entry(k.clone()).or_default() += v;
        }
        for (k, v) in &other.by_phase {
            *self.by_phase.entry(k.clone()).or_default() += v;
        }
        self.instantiations += other.instantiations;
        self.refused_instantiations += other.refused_instantiations;
        self.reset_checks += other.reset_checks;
        self.reset_checks_after_error += other.reset_checks_after_error;
        self.states_deserialized += other.states_deserialized;
    }
}

/// One live instance and what the fuzzer knows about it.
struct Slot {
    c: ffi::fmi2Component,
    /// Kept alive until after fmi2FreeInstance (the FMU holds the pointers).
    callbacks: Callbacks,
    functions: Box<ffi::fmi2CallbackFunctions>,
    _name_c: CString,
    name: String,
    /// False when the instance was given no logger function.
    can_log: bool,
    phase: Phase,
    states: Vec<(ffi::fmi2FMUstate, Phase)>,
    logging_on: bool,
    /// Enabled categories; `None` = all.
    enabled: Option<Vec<String>>,
    errored: bool,
    /// A recipe for a failing step was applied: step in large steps.
    recipe: bool,
}

impl Slot {
    fn discard_logged(&self) -> bool {
        self.logging_on
            && self
                .enabled
                .as_ref()
                .is_none_or(|e| e.iter().any(|c| c == "logStatusDiscard"))
    }
}

/// Where a call goes: a live slot, or a pointer that is not a live instance.
#[derive(Clone, Copy)]
struct To {
    slot: Option<usize>,
    c: ffi::fmi2Component,
}

/// A fuzzer for one FMU; [`Fuzzer::sequence`] runs one random sequence.
pub struct Fuzzer<'t> {
    t: &'t Target,
    slots: Vec<Slot>,
    dead_instances: Vec<usize>,
    dead_states: Vec<usize>,
    blobs: Vec<(Vec<u8>, Phase)>,
    reference: Vec<u64>,
    pub stats: Stats,
    /// The last calls, for the panic message.
    trail: Vec<String>,
    label: String,
    /// The arguments of the call being made, for the trail.
    args: String,
    /// Percentage of calls that follow the legal sequence in this sequence.
    progress: usize,
}

const ERROR: ffi::fmi2Status = ffi::fmi2Error;
const OK: ffi::fmi2Status = ffi::fmi2OK;
const DISCARD: ffi::fmi2Status = ffi::fmi2Discard;
const LEGAL_STEPS: usize = 12;
const LEGAL_H: f64 = 1e-3;
/// The calls of one legal run.
const LEGAL_CALLS: u64 = 3 + 4 * LEGAL_STEPS as u64 + 2;

impl<'t> Fuzzer<'t> {
    pub fn new(t: &'t Target) -> Fuzzer<'t> {
        let mut fz = Fuzzer {
            t,
            slots: vec![],
            dead_instances: vec![],
            dead_states: vec![],
            blobs: vec![],
            reference: vec![],
            stats: Stats::default(),
            trail: vec![],
            label: String::new(),
            progress: 25,
            args: String::new(),
        };
        // The reference: a legal run of a fresh instance.
        let callbacks = Callbacks::new();
        let name = CString::new("reference").unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (t.f.fmi2Instantiate)(
                name.as_ptr(),
                ffi::fmi2CoSimulation,
                t.guid.as_ptr(),
                t.uri.as_ptr(),
                callbacks.as_ptr(),
                ffi::fmi2False,
                ffi::fmi2True,
            )
        };
        assert!(!c.is_null(), "{:?}", callbacks.log());
        fz.reference = legal_run(t, c, &callbacks);
        fz.stats.calls += LEGAL_CALLS;
        // SAFETY: a live instance, freed once.
        unsafe { (t.f.fmi2FreeInstance)(c) };
        fz
    }

    /// One random sequence: instantiations, `max_calls` random calls at most, then a reset
    /// check of every live instance, then fmi2FreeInstance of all.
    pub fn sequence(&mut self, source: &mut dyn Source, label: &str, max_calls: usize) {
        self.label = label.to_owned();
        self.trail.clear();
        self.stats.sequences += 1;
        let mut rng = Rng(source);
        self.progress = rng.pick(&[15, 40, 70]);
        self.instantiate(&mut rng);
        let n = 1 + rng.below(max_calls.max(1));
        for _ in 0..n {
            if rng.0.exhausted() {
                break;
            }
            self.random_call(&mut rng);
        }
        for i in 0..self.slots.len() {
            self.reset_check(i);
        }
        while !self.slots.is_empty() {
            self.free_slot(0);
        }
        self.dead_instances.truncate(64);
        self.dead_states.truncate(256);
    }

    /// Forgets what earlier sequences left behind (pointers of freed instances and states,
    /// serialized states), so that the next sequence depends on its input alone, as libFuzzer
    /// needs to replay one input.
    pub fn forget_earlier_sequences(&mut self) {
        self.dead_instances.clear();
        self.dead_states.clear();
        self.blobs.clear();
    }

    fn fail(&self, message: String) -> ! {
        let trail = self
            .trail
            .iter()
            .rev()
            .take(12)
            .rev()
            .cloned()
            .collect::<Vec<_>>()
            .join("\n  ");
        panic!("{}: {message}\nlast calls:\n  {trail}", self.label)
    }

    fn note(&mut self, text: String) {
        if self.trail.len() > 64 {
            self.trail.drain(..32);
        }
        self.trail.push(text);
    }

    // ---- checking a call --------------------------------------------------------------------

    /// The common checks after a call (see the module doc); moves a slot to the error state on
    /// fmi2Error. `certain`: the arguments are certainly wrong. `exact`: the status the
    /// standard prescribes here when the call is allowed and the arguments are fine.
    fn settle(
        &mut self,
        to: To,
        f: Call,
        status: ffi::fmi2Status,
        certain: bool,
        exact: Option<ffi::fmi2Status>,
    ) -> ffi::fmi2Status {
        self.stats.calls += 1;
        *self.stats.by_function.entry(f.c_name()).or_default() += 1;
        let phase = to.slot.map(|i| self.slots[i].phase);
        let args = std::mem::take(&mut self.args);
        self.note(format!(
            "{} on {:?} in {phase:?} {args} (wrong args: {certain}) -> {status}",
            f.c_name(),
            to.slot
        ));
        if !(0..=4).contains(&status.0) {
            self.fail(format!(
                "{} returned {status}, not an fmi2Status",
                f.c_name()
            ));
        }
        self.stats.by_status[status.0 as usize] += 1;
        let Some(i) = to.slot else {
            if status != ERROR {
                self.fail(format!(
                    "{} on a pointer that is no live instance returned {status}",
                    f.c_name()
                ));
            }
            return status;
        };
        let phase = phase.unwrap_or(Phase::Error);
        *self.stats.by_phase.entry(format!("{phase:?}")).or_default() += 1;
        if !f.allowed(phase) && status != ERROR {
            self.fail(format!(
                "{} is illegal in {phase:?} but returned {status}",
                f.c_name()
            ));
        }
        if f.allowed(phase) && certain && status != ERROR {
            self.fail(format!(
                "{} with wrong arguments returned {status}",
                f.c_name()
            ));
        }
        if let Some(e) = exact.filter(|_| f.allowed(phase) && !certain) {
            if status != e {
                self.fail(format!(
                    "{} returned {status}, the standard says {e}",
                    f.c_name()
                ));
            }
        }
        let s = &self.slots[i];
        let log = s.callbacks.take_log();
        let name = f.c_name();
        let problem = check_log(&log, s, &name, status);
        if let Some(problem) = problem {
            self.fail(problem);
        }
        if status == ERROR {
            let s = &mut self.slots[i];
            s.phase = Phase::Error;
            s.errored = true;
        }
        status
    }

    /// The target of a call: mostly a live instance, sometimes NULL or a freed instance.
    fn to(&mut self, rng: &mut Rng) -> To {
        let k = rng.below(100);
        if !self.slots.is_empty() && k < 94 {
            let i = rng.below(self.slots.len());
            return To {
                slot: Some(i),
                c: self.slots[i].c,
            };
        }
        let dead = rng.below(self.dead_instances.len().max(1));
        let live: Vec<usize> = self.slots.iter().map(|s| s.c as usize).collect();
        match self.dead_instances.get(dead) {
            Some(&p) if k.is_multiple_of(2) && !live.contains(&p) => To {
                slot: None,
                c: p as ffi::fmi2Component,
            },
            _ => To {
                slot: None,
                c: null_mut(),
            },
        }
    }

    // ---- choosing calls ---------------------------------------------------------------------

    fn random_call(&mut self, rng: &mut Rng) {
        // Some calls make progress through the legal sequence, so that every state is reached
        // and stays a while; the rest are any function at all.
        if rng.percent(self.progress) && !self.slots.is_empty() {
            let i = rng.below(self.slots.len());
            let to = To {
                slot: Some(i),
                c: self.slots[i].c,
            };
            let k = rng.below(100);
            return match self.slots[i].phase {
                Phase::Instantiated if k < 10 => self.recipe(rng, to),
                Phase::Instantiated if k < 25 => self.set_real(rng, to),
                Phase::Instantiated if k < 60 => self.setup_experiment(rng, to, true),
                Phase::Instantiated => self.simple(to, Call::EnterInitializationMode),
                Phase::InitializationMode if k < 25 => self.set_real(rng, to),
                Phase::InitializationMode => self.simple(to, Call::ExitInitializationMode),
                Phase::StepComplete if k < 20 => self.set_real(rng, to),
                Phase::StepComplete if k < 23 => self.simple(to, Call::Terminate),
                Phase::StepComplete if k < 30 => self.get_state_of(rng, to),
                Phase::StepComplete if k < 35 => self.check_all_reals(i),
                Phase::StepComplete => self.do_step(rng, to, true),
                Phase::StepFailed if k < 30 => self.simple(to, Call::Terminate),
                Phase::StepFailed if k < 50 => {
                    self.status_query_of(rng, to, Call::GetBooleanStatus)
                }
                _ if k < 60 => self.simple(to, Call::Reset),
                _ => self.set_state(rng, to),
            };
        }
        let f = rng.pick(&FUNCTIONS);
        match f {
            Call::GetTypesPlatform | Call::GetVersion => self.platform_and_version(f),
            Call::Instantiate => self.instantiate(rng),
            Call::FreeInstance => {
                let to = self.to(rng);
                match to.slot {
                    Some(i) if rng.percent(30) => self.free_slot(i),
                    Some(_) => {}
                    // SAFETY: NULL or a freed instance: the FMU must ignore it.
                    None => unsafe { (self.t.f.fmi2FreeInstance)(to.c) },
                }
            }
            Call::SetDebugLogging => self.set_debug_logging(rng),
            Call::SetupExperiment => {
                let to = self.to(rng);
                self.setup_experiment(rng, to, false)
            }
            Call::EnterInitializationMode
            | Call::ExitInitializationMode
            | Call::Terminate
            | Call::Reset
            | Call::CancelStep => {
                let to = self.to(rng);
                self.simple(to, f)
            }
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => {
                self.get(rng, f)
            }
            Call::SetReal => {
                let to = self.to(rng);
                self.set_real(rng, to)
            }
            Call::SetInteger | Call::SetBoolean | Call::SetString => self.set_other(rng, f),
            Call::GetFMUstate => self.get_state(rng),
            Call::SetFMUstate => {
                let to = self.to(rng);
                self.set_state(rng, to)
            }
            Call::FreeFMUstate => self.free_state(rng),
            Call::SerializedFMUstateSize | Call::SerializeFMUstate => self.serialize(rng, f),
            Call::DeSerializeFMUstate => self.deserialize(rng),
            Call::GetDirectionalDerivative | Call::GetRealOutputDerivatives => {
                self.derivatives(rng, f)
            }
            Call::SetRealInputDerivatives => self.input_derivatives(rng),
            Call::DoStep => {
                let to = self.to(rng);
                self.do_step(rng, to, false)
            }
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => self.status_query(rng, f),
        }
    }

    // ---- instances --------------------------------------------------------------------------

    fn platform_and_version(&mut self, f: Call) {
        // SAFETY: no arguments; the FMU returns static strings.
        let s = unsafe {
            std::ffi::CStr::from_ptr(if f == Call::GetTypesPlatform {
                (self.t.f.fmi2GetTypesPlatform)()
            } else {
                (self.t.f.fmi2GetVersion)()
            })
        };
        let want = if f == Call::GetTypesPlatform {
            "default"
        } else {
            "2.0"
        };
        assert_eq!(s.to_str(), Ok(want));
        self.stats.calls += 1;
        *self.stats.by_function.entry(f.c_name()).or_default() += 1;
    }

    fn instantiate(&mut self, rng: &mut Rng) {
        if self.slots.len() >= 3 {
            return self.free_slot(rng.below(self.slots.len()));
        }
        let variant = rng.below(100);
        let n = self.stats.instantiations;
        let name = if rng.percent(10) {
            format!("fz%s%n%d-{n}")
        } else {
            format!("fz-{n}")
        };
        let name_c = match variant {
            84..=85 => CString::new("").unwrap(),
            86..=87 => CString::from_vec_with_nul(b"\xff\xfe\0".to_vec()).unwrap(),
            _ => CString::new(name.clone()).unwrap(),
        };
        let wrong_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let guid: *const c_char = match variant {
            77..=79 => wrong_guid.as_ptr(),
            80..=81 => null(),
            _ => self.t.guid.as_ptr(),
        };
        let fmu_type = match variant {
            88..=89 => ffi::fmi2ModelExchange,
            90..=91 => rng.pick(&[2, -1, 99, i32::MIN]),
            _ => ffi::fmi2CoSimulation,
        };
        let callbacks = Callbacks::new();
        let mut functions = Box::new(callbacks.functions());
        if (70..=73).contains(&variant) {
            functions.logger = None;
        }
        let functions_ptr: *const ffi::fmi2CallbackFunctions = if (92..=93).contains(&variant) {
            null()
        } else {
            &*functions
        };
        let uri = if (74..=76).contains(&variant) {
            null()
        } else {
            self.t.uri.as_ptr()
        };
        let logging_on = rng.pick(&[0, 1, 1, 2]);
        let name_ptr = if (82..=83).contains(&variant) {
            null()
        } else {
            name_c.as_ptr()
        };
        // SAFETY: every pointer is NULL or valid; the callbacks outlive the instance.
        let c = unsafe {
            (self.t.f.fmi2Instantiate)(
                name_ptr,
                fmu_type,
                guid,
                uri,
                functions_ptr,
                rng.pick(&[0, 1]),
                logging_on,
            )
        };
        self.stats.calls += 1;
        *self
            .stats
            .by_function
            .entry(Call::Instantiate.c_name())
            .or_default() += 1;
        let model_exchange = (88..=89).contains(&variant);
        let valid = !(77..=93).contains(&variant) || (model_exchange && self.t.model_exchange);
        self.note(format!("fmi2Instantiate variant {variant} -> {c:?}"));
        let log = callbacks.take_log();
        if c.is_null() {
            if valid {
                self.fail(format!("a valid fmi2Instantiate returned NULL: {log:?}"));
            }
            self.stats.refused_instantiations += 1;
            let logged = log.iter().any(|r| {
                r.status == fmi_import::Status::Error
                    && r.category == "logStatusError"
                    && r.message.contains("fmi2Instantiate")
            });
            if !functions_ptr.is_null() && !logged {
                self.fail(format!(
                    "a refused fmi2Instantiate (variant {variant}) logged nothing: {log:?}"
                ));
            }
            return;
        }
        if !valid {
            self.fail(format!(
                "fmi2Instantiate variant {variant} must return NULL"
            ));
        }
        if log.iter().any(|r| r.status != fmi_import::Status::Ok) {
            self.fail(format!("a valid fmi2Instantiate logged {log:?}"));
        }
        if model_exchange {
            // A Model Exchange instance: made and freed (the call sequences below are those of
            // co-simulation; Model Exchange sequences are not fuzzed yet).
            // SAFETY: a live component of this library, freed once.
            unsafe { (self.t.f.fmi2FreeInstance)(c) };
            return;
        }
        self.stats.instantiations += 1;
        self.slots.push(Slot {
            c,
            callbacks,
            can_log: functions.logger.is_some(),
            functions,
            _name_c: name_c,
            name,
            phase: Phase::Instantiated,
            states: vec![],
            logging_on: logging_on != 0,
            enabled: None,
            errored: false,
            recipe: false,
        });
    }

    fn free_slot(&mut self, i: usize) {
        let s = self.slots.remove(i);
        // SAFETY: a live instance, freed once; it frees its states too.
        unsafe { (self.t.f.fmi2FreeInstance)(s.c) };
        self.stats.calls += 1;
        *self
            .stats
            .by_function
            .entry(Call::FreeInstance.c_name())
            .or_default() += 1;
        self.note(format!("fmi2FreeInstance of slot {i}"));
        self.dead_instances.insert(0, s.c as usize);
        for (p, _) in &s.states {
            self.dead_states.insert(0, *p as usize);
        }
        drop(s);
    }

    /// fmi2Reset, then the legal run; its outputs must equal a fresh instance's.
    fn reset_check(&mut self, i: usize) {
        let to = To {
            slot: Some(i),
            c: self.slots[i].c,
        };
        // SAFETY: a live instance.
        let s = unsafe { (self.t.f.fmi2Reset)(to.c) };
        self.settle(to, Call::Reset, s, false, Some(OK));
        self.slots[i].phase = Phase::Instantiated;
        let run = legal_run(self.t, to.c, &self.slots[i].callbacks);
        self.stats.calls += LEGAL_CALLS;
        if run != self.reference {
            self.fail("after fmi2Reset the legal run differs from a fresh instance's".into());
        }
        self.slots[i].callbacks.take_log();
        self.slots[i].phase = Phase::StepComplete;
        self.stats.reset_checks += 1;
        if std::mem::take(&mut self.slots[i].errored) {
            self.stats.reset_checks_after_error += 1;
        }
    }

    fn simple(&mut self, to: To, f: Call) {
        let fs = &self.t.f;
        let call = match f {
            Call::EnterInitializationMode => fs.fmi2EnterInitializationMode,
            Call::ExitInitializationMode => fs.fmi2ExitInitializationMode,
            Call::Terminate => fs.fmi2Terminate,
            Call::Reset => fs.fmi2Reset,
            _ => fs.fmi2CancelStep,
        };
        // SAFETY: the FMU must check `c` (live, NULL or freed) before using it.
        let status = unsafe { call(to.c) };
        let exact = match f {
            Call::CancelStep => Some(ERROR),
            Call::Reset | Call::Terminate | Call::EnterInitializationMode => Some(OK),
            _ => None, // exit may fail when the parameters are inconsistent
        };
        if self.settle(to, f, status, false, exact) == OK {
            let next = match f {
                Call::EnterInitializationMode => Phase::InitializationMode,
                Call::ExitInitializationMode => Phase::StepComplete,
                Call::Terminate => Phase::Terminated,
                _ => Phase::Instantiated,
            };
            if let Some(i) = to.slot {
                self.slots[i].phase = next;
            }
        }
    }

    fn set_debug_logging(&mut self, rng: &mut Rng) {
        let to = self.to(rng);
        let on = rng.pick(&[0, 1, 1, 3]);
        let n = rng.pick(&[0, 0, 1, 1, 2, 3]);
        let unknown = CString::new("logNoSuchCategory").unwrap();
        let mut certain = false;
        let mut names = vec![];
        let mut ptrs: Vec<*const c_char> = (0..n)
            .map(|_| match rng.below(20) {
                0 => {
                    certain = true;
                    null()
                }
                1 => {
                    certain = true;
                    unknown.as_ptr()
                }
                _ => {
                    let k = rng.below(self.t.categories.len());
                    names.push(self.t.categories[k].to_str().unwrap().to_owned());
                    self.t.categories[k].as_ptr()
                }
            })
            .collect();
        let array = if n > 0 && rng.percent(5) {
            certain = true;
            null()
        } else {
            ptrs.as_mut_ptr() as *const _
        };
        // SAFETY: `array` is NULL or holds `n` entries, each NULL or a valid string.
        let status = unsafe { (self.t.f.fmi2SetDebugLogging)(to.c, on, n, array) };
        if self.settle(to, Call::SetDebugLogging, status, certain, Some(OK)) == OK {
            if let Some(i) = to.slot {
                let s = &mut self.slots[i];
                let on = on != 0;
                if n == 0 {
                    s.logging_on = on;
                    s.enabled = if on { None } else { Some(vec![]) };
                } else if on {
                    s.logging_on = true;
                    s.enabled = Some(names);
                } else {
                    let all: Vec<String> = self
                        .t
                        .categories
                        .iter()
                        .map(|c| c.to_str().unwrap().to_owned())
                        .collect();
                    let was = s.enabled.take().unwrap_or(all);
                    s.enabled = Some(was.into_iter().filter(|c| !names.contains(c)).collect());
                }
            }
        }
    }

    fn setup_experiment(&mut self, rng: &mut Rng, to: To, legal: bool) {
        let start = if legal {
            0.0
        } else {
            rng.pick(&[0.0, 0.0, 0.0, 1.5, -3.0, f64::NAN, f64::INFINITY])
        };
        let tol_defined = rng.pick(&[0, 1]);
        let tolerance = if legal {
            1e-6
        } else {
            rng.pick(&[1e-6, 1e-4, 0.0, -1.0, f64::NAN, f64::INFINITY])
        };
        let stop_defined = rng.pick(&[0, 0, 1]);
        let stop = if legal {
            start + 10.0
        } else {
            rng.pick(&[
                start + 10.0,
                start + 0.01,
                start - 1.0,
                f64::NAN,
                f64::INFINITY,
            ])
        };
        let certain = !start.is_finite()
            || (tol_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0))
            || (stop_defined != 0 && (stop.is_nan() || stop < start));
        // SAFETY: plain values.
        let status = unsafe {
            (self.t.f.fmi2SetupExperiment)(to.c, tol_defined, tolerance, start, stop_defined, stop)
        };
        self.settle(to, Call::SetupExperiment, status, certain, Some(OK));
    }

    // ---- values -----------------------------------------------------------------------------

    /// Value references for a call on variables of `pool`: empty, one, a few or many, now and
    /// then unknown or of another type (which makes the call certainly wrong).
    fn vrs(&self, rng: &mut Rng, pool: &[u32]) -> (Vec<u32>, bool) {
        let n = match rng.below(20) {
            0 | 1 => 0,
            2..=11 => 1,
            12..=18 => 2 + rng.below(4),
            _ => 20 + rng.below(280),
        };
        let mut wrong = false;
        let vrs = (0..n)
            .map(|_| match rng.below(100) {
                0..=91 if !pool.is_empty() => rng.pick(pool),
                92..=95 => {
                    wrong = true;
                    rng.pick(&self.t.unknown)
                }
                _ => {
                    let v = rng.pick(&self.t.all);
                    wrong |= !pool.contains(&v);
                    v
                }
            })
            .collect();
        (vrs, wrong)
    }

    fn get(&mut self, rng: &mut Rng, f: Call) {
        let to = self.to(rng);
        let reals: Vec<u32> = self.t.reals.iter().map(|r| r.vr).collect();
        let ints: Vec<u32> = self.t.ints.iter().map(|i| i.0).collect();
        let pool: &[u32] = match f {
            Call::GetReal => &reals,
            Call::GetInteger => &ints,
            Call::GetBoolean => &self.t.bools,
            _ => &[],
        };
        let (vrs, mut wrong) = self.vrs(rng, pool);
        let n = vrs.len();
        let null_vr = n > 0 && rng.percent(4);
        let null_value = n > 0 && rng.percent(4);
        wrong |= null_vr || null_value;
        let vr_ptr = if null_vr { null() } else { vrs.as_ptr() };
        let mut real = vec![f64::NAN; n];
        let mut int = vec![0i32; n];
        let mut strings = vec![null::<c_char>(); n];
        let fs = &self.t.f;
        // SAFETY: every array is NULL or has `n` elements.
        let status = unsafe {
            match f {
                Call::GetReal => (fs.fmi2GetReal)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value {
                        null_mut()
                    } else {
                        real.as_mut_ptr()
                    },
                ),
                Call::GetInteger => (fs.fmi2GetInteger)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value {
                        null_mut()
                    } else {
                        int.as_mut_ptr()
                    },
                ),
                Call::GetBoolean => (fs.fmi2GetBoolean)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value {
                        null_mut()
                    } else {
                        int.as_mut_ptr()
                    },
                ),
                _ => (fs.fmi2GetString)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value {
                        null_mut()
                    } else {
                        strings.as_mut_ptr()
                    },
                ),
            }
        };
        let exact = to.slot.and_then(|i| get_status(self.slots[i].phase));
        if self.settle(to, f, status, wrong, exact) == OK && f == Call::GetReal {
            if let Some(k) = real.iter().position(|x| !x.is_finite()) {
                self.fail(format!(
                    "fmi2GetReal returned {} for value reference {}",
                    real[k], vrs[k]
                ));
            }
        }
        // Every Real after any call that changed something must be finite too.
        if let Some(i) = to.slot.filter(|_| f != Call::GetReal && rng.percent(30)) {
            self.check_all_reals(i);
        }
    }

    /// Reads every Real of slot `i` (when the state allows it) and asserts they are finite.
    fn check_all_reals(&mut self, i: usize) {
        if !Call::GetReal.allowed(self.slots[i].phase) {
            return;
        }
        let to = To {
            slot: Some(i),
            c: self.slots[i].c,
        };
        let vrs: Vec<u32> = self.t.reals.iter().map(|r| r.vr).collect();
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of the length passed.
        let status =
            unsafe { (self.t.f.fmi2GetReal)(to.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        let exact = get_status(self.slots[i].phase);
        if self.settle(to, Call::GetReal, status, false, exact) == OK {
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                self.fail(format!(
                    "variable with value reference {} is {}",
                    vrs[k], values[k]
                ));
            }
        }
    }

    /// A value for Real `v`: mostly plausible, sometimes at or beyond its bounds, or not
    /// finite. The flag says the value is certainly refused.
    fn real_value(rng: &mut Rng, v: &RealVar) -> (f64, bool) {
        let clamp = |x: f64| x.max(v.min).min(v.max);
        match rng.below(100) {
            0..=49 => {
                let x = if v.start != 0.0 {
                    v.start * (0.8 + 0.4 * rng.unit())
                } else {
                    1e-3 * (rng.unit() - 0.5)
                };
                (clamp(x), false)
            }
            50..=64 => (v.start, false),
            65..=74 if v.min.is_finite() && v.max.is_finite() => {
                (v.min + rng.unit() * (v.max - v.min), false)
            }
            75..=79 if v.min.is_finite() => (v.min, false),
            80..=84 if v.max.is_finite() => (v.max, false),
            85..=92 => (
                rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
                true,
            ),
            93..=96 if v.min.is_finite() => (v.min - 1.0 - v.min.abs(), true),
            97..=99 if v.max.is_finite() => (v.max + 1.0 + v.max.abs(), true),
            _ => (
                clamp(rng.pick(&[0.0, -0.0, 5e-324, 1e-300, -1e300, 1e300])),
                false,
            ),
        }
    }

    fn set_real(&mut self, rng: &mut Rng, to: To) {
        let reals: Vec<u32> = self.t.reals.iter().map(|r| r.vr).collect();
        let (vrs, mut wrong) = self.vrs(rng, &reals);
        let values: Vec<f64> = vrs
            .iter()
            .map(|vr| match self.t.reals.iter().find(|r| r.vr == *vr) {
                Some(v) => {
                    let (x, bad) = Self::real_value(rng, v);
                    wrong |= bad;
                    x
                }
                None => rng.unit(),
            })
            .collect();
        let n = vrs.len();
        let null_vr = n > 0 && rng.percent(3);
        let null_value = n > 0 && rng.percent(3);
        wrong |= null_vr || null_value;
        // SAFETY: arrays are NULL or of length `n`.
        let status = unsafe {
            (self.t.f.fmi2SetReal)(
                to.c,
                if null_vr { null() } else { vrs.as_ptr() },
                n,
                if null_value { null() } else { values.as_ptr() },
            )
        };
        self.args = format!("vr {:?} = {:?}", &vrs[..n.min(8)], &values[..n.min(8)]);
        self.settle(to, Call::SetReal, status, wrong, None);
        if let Some(i) = to.slot.filter(|_| rng.percent(50)) {
            self.check_all_reals(i);
        }
    }

    /// Applies one of the target's recipes (each setting as its own call).
    fn recipe(&mut self, rng: &mut Rng, to: To) {
        if self.t.recipes.is_empty() {
            return;
        }
        let recipe = self.t.recipes[rng.below(self.t.recipes.len())].clone();
        for (vr, value) in recipe {
            // SAFETY: arrays of length 1.
            let (f, status) = unsafe {
                match value {
                    Value::Real(x) => (Call::SetReal, (self.t.f.fmi2SetReal)(to.c, &vr, 1, &x)),
                    Value::Integer(x) => (
                        Call::SetInteger,
                        (self.t.f.fmi2SetInteger)(to.c, &vr, 1, &x),
                    ),
                }
            };
            if self.settle(to, f, status, false, None) != OK {
                return;
            }
        }
        if let Some(i) = to.slot {
            self.slots[i].recipe = true;
        }
    }

    fn set_other(&mut self, rng: &mut Rng, f: Call) {
        let to = self.to(rng);
        let ints: Vec<u32> = self.t.ints.iter().map(|i| i.0).collect();
        let pool: &[u32] = match f {
            Call::SetInteger => &ints,
            Call::SetBoolean => &self.t.bools,
            _ => &[],
        };
        let (vrs, mut wrong) = self.vrs(rng, pool);
        let n = vrs.len();
        let ints: Vec<i32> = vrs
            .iter()
            .map(|vr| {
                let (lo, hi) = self
                    .t
                    .ints
                    .iter()
                    .find(|i| i.0 == *vr)
                    .map_or((0, 1), |i| (i.1, i.2));
                match rng.below(10) {
                    0 if lo > i32::MIN => {
                        wrong |= f == Call::SetInteger;
                        lo - 1
                    }
                    1 if hi < i32::MAX => {
                        wrong |= f == Call::SetInteger;
                        hi + 1
                    }
                    2 => rng.pick(&[2, -1, i32::MIN]).clamp(lo, hi),
                    _ => lo
                        .max(0)
                        .min(hi)
                        .saturating_add(rng.below(2) as i32)
                        .min(hi),
                }
            })
            .collect();
        let text = CString::new("text").unwrap();
        let bad_utf8 = CString::from_vec_with_nul(b"\xc3\x28\0".to_vec()).unwrap();
        let strings: Vec<*const c_char> = (0..n)
            .map(|_| rng.pick(&[text.as_ptr(), null(), bad_utf8.as_ptr()]))
            .collect();
        let null_vr = n > 0 && rng.percent(3);
        let null_value = n > 0 && rng.percent(3);
        wrong |= null_vr || null_value;
        let vr_ptr = if null_vr { null() } else { vrs.as_ptr() };
        let fs = &self.t.f;
        // SAFETY: arrays are NULL or of length `n`; strings NULL or NUL-terminated.
        let status = unsafe {
            match f {
                Call::SetInteger => (fs.fmi2SetInteger)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value { null() } else { ints.as_ptr() },
                ),
                Call::SetBoolean => (fs.fmi2SetBoolean)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value { null() } else { ints.as_ptr() },
                ),
                _ => (fs.fmi2SetString)(
                    to.c,
                    vr_ptr,
                    n,
                    if null_value { null() } else { strings.as_ptr() },
                ),
            }
        };
        self.args = format!("vr {:?} = {:?}", &vrs[..n.min(8)], &ints[..n.min(8)]);
        self.settle(to, f, status, wrong, None);
    }

    // ---- stepping ---------------------------------------------------------------------------

    /// The FMU's time through fmi2GetRealStatus(fmi2LastSuccessfulTime), when in stepComplete.
    fn time(&mut self, to: To) -> Option<f64> {
        let i = to.slot?;
        if self.slots[i].phase != Phase::StepComplete {
            return None;
        }
        let mut t = f64::NAN;
        // SAFETY: a valid out-pointer.
        let s = unsafe { (self.t.f.fmi2GetRealStatus)(to.c, ffi::fmi2LastSuccessfulTime, &mut t) };
        self.settle(to, Call::GetRealStatus, s, false, Some(OK));
        if !t.is_finite() {
            self.fail(format!("fmi2LastSuccessfulTime is {t}"));
        }
        Some(t)
    }

    fn do_step(&mut self, rng: &mut Rng, to: To, legal: bool) {
        let now = self.time(to);
        let recipe = to.slot.is_some_and(|i| self.slots[i].recipe);
        let h = if legal && recipe {
            rng.pick(&[0.1, 1.0])
        } else if legal {
            rng.pick(&[1e-4, 5e-4, 1e-3, 1e-3, 2e-3, 2e-3, 5e-3, 5e-3, 0.02, 0.1])
        } else {
            rng.pick(&[
                1e-4,
                1e-3,
                1e-3,
                1e-2,
                1e-12,
                0.1,
                0.0,
                -0.0,
                -1e-3,
                f64::NAN,
                f64::INFINITY,
                f64::MIN_POSITIVE,
            ])
        };
        let base = now.unwrap_or(0.0);
        let t = match rng.below(if legal { 1 } else { 10 }) {
            0..=6 => base,
            7 => base + 0.5,
            8 => base - 1e-3,
            _ => rng.pick(&[f64::NAN, f64::INFINITY, -1e300]),
        };
        let mut wrong = !(t.is_finite() && h.is_finite() && h > 0.0);
        if let Some(now) = now {
            wrong |= (t - now).abs() > 1e-9 * now.abs().max(h).max(1e-9);
        }
        // SAFETY: plain values.
        let status = unsafe { (self.t.f.fmi2DoStep)(to.c, t, h, rng.pick(&[0, 1, 7])) };
        self.args = format!("t {t} h {h}");
        let status = self.settle(to, Call::DoStep, status, wrong, None);
        if let Some(i) = to.slot {
            match status {
                OK => self.slots[i].phase = Phase::StepComplete,
                DISCARD => self.slots[i].phase = Phase::StepFailed,
                _ => {}
            }
            if rng.percent(50) {
                self.check_all_reals(i);
            }
        }
    }

    fn status_query(&mut self, rng: &mut Rng, f: Call) {
        let to = self.to(rng);
        self.status_query_of(rng, to, f)
    }

    fn status_query_of(&mut self, rng: &mut Rng, to: To, f: Call) {
        let kind = rng.pick(&[0, 1, 2, 3, 2, 3, 7, -1]);
        let null_value = rng.percent(5);
        let fs = &self.t.f;
        let (mut status_v, mut real_v, mut int_v, mut str_v) =
            (ffi::fmi2Status(-1), f64::NAN, -1, null::<c_char>());
        // SAFETY: out-pointers are NULL or valid.
        let status = unsafe {
            match f {
                Call::GetStatus => (fs.fmi2GetStatus)(
                    to.c,
                    kind,
                    if null_value {
                        null_mut()
                    } else {
                        &mut status_v
                    },
                ),
                Call::GetRealStatus => (fs.fmi2GetRealStatus)(
                    to.c,
                    kind,
                    if null_value { null_mut() } else { &mut real_v },
                ),
                Call::GetIntegerStatus => (fs.fmi2GetIntegerStatus)(
                    to.c,
                    kind,
                    if null_value { null_mut() } else { &mut int_v },
                ),
                Call::GetBooleanStatus => (fs.fmi2GetBooleanStatus)(
                    to.c,
                    kind,
                    if null_value { null_mut() } else { &mut int_v },
                ),
                _ => (fs.fmi2GetStringStatus)(
                    to.c,
                    kind,
                    if null_value { null_mut() } else { &mut str_v },
                ),
            }
        };
        // Steps are synchronous: only fmi2LastSuccessfulTime (Real) and fmi2Terminated
        // (Boolean) are available (§4.2.3), the rest is fmi2Discard.
        let exact = match (f, kind) {
            (Call::GetRealStatus, ffi::fmi2LastSuccessfulTime)
            | (Call::GetBooleanStatus, ffi::fmi2Terminated) => OK,
            _ => DISCARD,
        };
        let phase = to.slot.map(|i| self.slots[i].phase);
        if self.settle(to, f, status, null_value, Some(exact)) == OK {
            if f == Call::GetRealStatus && !real_v.is_finite() {
                self.fail(format!("fmi2LastSuccessfulTime = {real_v}"));
            }
            if f == Call::GetBooleanStatus && (int_v != 0) != (phase == Some(Phase::StepFailed)) {
                self.fail(format!("fmi2Terminated = {int_v} in {phase:?}"));
            }
        }
    }

    fn derivatives(&mut self, rng: &mut Rng, f: Call) {
        let to = self.to(rng);
        let (vrs, _) = self.vrs(rng, &self.t.all.clone());
        let n = vrs.len();
        let known = vec![1.0; n];
        let mut out = vec![0.0; n];
        let orders = vec![1; n];
        let null_arrays = rng.percent(30);
        let p = |v: &Vec<u32>| if null_arrays { null() } else { v.as_ptr() };
        // SAFETY: arrays are NULL or of length `n`.
        let status = unsafe {
            if f == Call::GetDirectionalDerivative {
                (self.t.f.fmi2GetDirectionalDerivative)(
                    to.c,
                    p(&vrs),
                    n,
                    p(&vrs),
                    n,
                    known.as_ptr(),
                    out.as_mut_ptr(),
                )
            } else {
                (self.t.f.fmi2GetRealOutputDerivatives)(
                    to.c,
                    p(&vrs),
                    n,
                    orders.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        };
        let provided = if f == Call::GetDirectionalDerivative {
            self.t.directional
        } else {
            self.t.output_derivatives
        };
        if !provided {
            // Not provided (providesDirectionalDerivative = false, or
            // maxOutputDerivativeOrder = 0).
            self.settle(to, f, status, false, Some(ERROR));
            return;
        }
        // Provided: random variables are mostly not unknowns and knowns (refused), null arrays
        // of a non-zero length always are; what is answered is finite.
        let certain = null_arrays && n > 0;
        if self.settle(to, f, status, certain, None) == OK && !out.iter().all(|v| v.is_finite()) {
            self.fail(format!("{} returned OK with {out:?}", f.c_name()));
        }
    }

    fn input_derivatives(&mut self, rng: &mut Rng) {
        let to = self.to(rng);
        let inputs: Vec<u32> = self
            .t
            .reals
            .iter()
            .filter(|r| r.input)
            .map(|r| r.vr)
            .collect();
        let (vrs, mut wrong) = self.vrs(rng, &inputs);
        let n = vrs.len();
        let orders: Vec<i32> = (0..n)
            .map(|_| {
                let o = rng.pick(&[1, 1, 1, 1, 0, 2, -1]);
                wrong |= o != 1;
                o
            })
            .collect();
        let values: Vec<f64> = (0..n)
            .map(|_| {
                let v = rng.pick(&[0.0, 1e-3, -0.5, 10.0, f64::NAN, f64::INFINITY]);
                wrong |= !v.is_finite();
                v
            })
            .collect();
        let null_any = n > 0 && rng.percent(5);
        wrong |= null_any;
        // SAFETY: arrays are NULL or of length `n`.
        let status = unsafe {
            (self.t.f.fmi2SetRealInputDerivatives)(
                to.c,
                vrs.as_ptr(),
                n,
                if null_any { null() } else { orders.as_ptr() },
                values.as_ptr(),
            )
        };
        let exact = if self.t.can_interpolate {
            Some(OK)
        } else {
            Some(ERROR)
        };
        self.settle(to, Call::SetRealInputDerivatives, status, wrong, exact);
    }

    // ---- FMU states -------------------------------------------------------------------------

    /// A state pointer for slot `i`: mostly one of its own, else NULL, another instance's, a
    /// freed one or junk. The flag says it is certainly not a state of slot `i`.
    fn state_for(
        &self,
        rng: &mut Rng,
        i: Option<usize>,
        junk: &mut [u64; 4],
    ) -> (ffi::fmi2FMUstate, bool) {
        let own = i.map_or(&[][..], |i| &self.slots[i].states[..]);
        let live: Vec<usize> = self
            .slots
            .iter()
            .flat_map(|s| s.states.iter().map(|p| p.0 as usize))
            .collect();
        match rng.below(100) {
            0..=74 if !own.is_empty() => (own[rng.below(own.len())].0, false),
            75..=79 => (null_mut(), true),
            80..=87 => {
                let foreign: Vec<usize> = self
                    .slots
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| Some(*k) != i)
                    .flat_map(|(_, s)| s.states.iter().map(|p| p.0 as usize))
                    .collect();
                match foreign.get(rng.below(foreign.len().max(1))) {
                    Some(&p) => (p as ffi::fmi2FMUstate, true),
                    None => (null_mut(), true),
                }
            }
            88..=95 => match self
                .dead_states
                .get(rng.below(self.dead_states.len().max(1)))
            {
                Some(&p) if !live.contains(&p) => (p as ffi::fmi2FMUstate, true),
                _ => (junk.as_mut_ptr().cast(), true),
            },
            _ => (junk.as_mut_ptr().cast(), true),
        }
    }

    fn get_state(&mut self, rng: &mut Rng) {
        let to = self.to(rng);
        self.get_state_of(rng, to)
    }

    fn get_state_of(&mut self, rng: &mut Rng, to: To) {
        let mut junk = [0u64; 4];
        // Into a fresh NULL pointer, or overwriting a state (own, or certainly wrong).
        let (mut state, mut wrong) = if rng.percent(60) {
            (null_mut(), false)
        } else {
            self.state_for(rng, to.slot, &mut junk)
        };
        if state.is_null() {
            wrong = false;
        }
        let before = state;
        let null_out = rng.percent(4);
        // SAFETY: the out-pointer is NULL or valid; *state is NULL or a pointer the FMU must
        // recognise without dereferencing.
        let status = unsafe {
            (self.t.f.fmi2GetFMUstate)(to.c, if null_out { null_mut() } else { &mut state })
        };
        let status = self.settle(to, Call::GetFMUstate, status, wrong || null_out, Some(OK));
        if status != OK && state != before {
            self.fail("a refused fmi2GetFMUstate changed *FMUstate".into());
        }
        if let (OK, Some(i)) = (status, to.slot) {
            let phase = self.slots[i].phase;
            let s = &mut self.slots[i];
            if before.is_null() {
                if state.is_null() {
                    self.fail("fmi2GetFMUstate returned OK and a NULL state".into());
                }
                s.states.push((state, phase));
            } else {
                if state != before {
                    self.fail("fmi2GetFMUstate did not overwrite the state in place".into());
                }
                s.states
                    .iter_mut()
                    .filter(|p| p.0 == state)
                    .for_each(|p| p.1 = phase);
            }
        }
    }

    /// Half the time, first takes a state of an instance that has none.
    fn have_state(&mut self, rng: &mut Rng, to: To) {
        if let Some(i) = to.slot {
            if self.slots[i].states.is_empty() && rng.percent(50) {
                self.get_state_of(rng, to);
            }
        }
    }

    fn set_state(&mut self, rng: &mut Rng, to: To) {
        self.have_state(rng, to);
        let mut junk = [0u64; 4];
        let (state, wrong) = self.state_for(rng, to.slot, &mut junk);
        // SAFETY: `state` is a pointer the FMU must check before dereferencing.
        let status = unsafe { (self.t.f.fmi2SetFMUstate)(to.c, state) };
        if let (OK, Some(i)) = (
            self.settle(to, Call::SetFMUstate, status, wrong, Some(OK)),
            to.slot,
        ) {
            let phase = self.slots[i]
                .states
                .iter()
                .find(|p| p.0 == state)
                .map(|p| p.1);
            match phase {
                Some(p) => self.slots[i].phase = p,
                None => self.fail("fmi2SetFMUstate accepted a state it did not hand out".into()),
            }
        }
    }

    fn free_state(&mut self, rng: &mut Rng) {
        let to = self.to(rng);
        let mut junk = [0u64; 4];
        let (mut state, wrong) = if rng.percent(5) {
            (null_mut(), false)
        } else {
            self.state_for(rng, to.slot, &mut junk)
        };
        let wrong = wrong && !state.is_null();
        let null_out = rng.percent(4);
        let before = state;
        // SAFETY: as for fmi2SetFMUstate; the out-pointer is NULL or valid.
        let status = unsafe {
            (self.t.f.fmi2FreeFMUstate)(to.c, if null_out { null_mut() } else { &mut state })
        };
        let status = self.settle(to, Call::FreeFMUstate, status, wrong || null_out, Some(OK));
        if let (OK, Some(i)) = (status, to.slot) {
            if !state.is_null() {
                self.fail("fmi2FreeFMUstate did not set *FMUstate to NULL".into());
            }
            if !before.is_null() {
                self.slots[i].states.retain(|p| p.0 != before);
                self.dead_states.insert(0, before as usize);
            }
        }
    }

    fn serialize(&mut self, rng: &mut Rng, f: Call) {
        let to = self.to(rng);
        self.have_state(rng, to);
        let mut junk = [0u64; 4];
        let (state, wrong) = self.state_for(rng, to.slot, &mut junk);
        let mut size = usize::MAX;
        let null_size = f == Call::SerializedFMUstateSize && rng.percent(5);
        // SAFETY: `state` is checked by the FMU; the out-pointer is NULL or valid.
        let status = unsafe {
            (self.t.f.fmi2SerializedFMUstateSize)(
                to.c,
                state,
                if null_size { null_mut() } else { &mut size },
            )
        };
        let status = self.settle(
            to,
            Call::SerializedFMUstateSize,
            status,
            wrong || null_size,
            Some(OK),
        );
        if f == Call::SerializedFMUstateSize || status != OK {
            return;
        }
        let i = to.slot.unwrap();
        let (room, short) = match rng.below(10) {
            0 => (size.saturating_sub(1 + rng.below(size.max(1))), true),
            1 => (size + 1 + rng.below(64), false),
            _ => (size, false),
        };
        let mut bytes = vec![0x5au8; room.max(1)];
        let null_bytes = rng.percent(4);
        // SAFETY: `bytes` has at least `room` bytes, or is NULL.
        let status = unsafe {
            (self.t.f.fmi2SerializeFMUstate)(
                to.c,
                state,
                if null_bytes {
                    null_mut()
                } else {
                    bytes.as_mut_ptr().cast()
                },
                room,
            )
        };
        if self.settle(
            to,
            Call::SerializeFMUstate,
            status,
            short || null_bytes,
            Some(OK),
        ) == OK
        {
            if &bytes[..4] != b"SFMU" || bytes[size..room].iter().any(|b| *b != 0x5a) {
                self.fail("fmi2SerializeFMUstate wrote a bad header or beyond its size".into());
            }
            bytes.truncate(size);
            let phase = self.slots[i]
                .states
                .iter()
                .find(|p| p.0 == state)
                .map_or(Phase::Error, |p| p.1);
            if self.blobs.len() < 16 {
                self.blobs.push((bytes, phase));
            } else {
                let k = rng.below(16);
                self.blobs[k] = (bytes, phase);
            }
        }
    }

    fn deserialize(&mut self, rng: &mut Rng) {
        let to = self.to(rng);
        let blob =
            (!self.blobs.is_empty()).then(|| self.blobs[rng.below(self.blobs.len())].clone());
        let (bytes, wrong, phase) = match (rng.below(100), blob) {
            (0..=54, Some((b, p))) => (b, false, Some(p)),
            (55..=64, Some((mut b, _))) => {
                let k = rng.below(b.len());
                b[k] ^= 1 << rng.below(8);
                (b, true, None)
            }
            (65..=72, Some((b, _))) => {
                let k = rng.below(b.len());
                (b[..k].to_vec(), true, None)
            }
            (73..=76, Some((mut b, _))) => {
                b.push(rng.below(256) as u8);
                (b, true, None)
            }
            (77..=84, Some((mut b, _))) => {
                // A flipped byte under a recomputed checksum: parsed, maybe accepted.
                let k = rng.below(b.len() - 8);
                b[k] = rng.below(256) as u8;
                reseal(&mut b);
                (b, false, None)
            }
            (85..=89, _) => (vec![], true, None),
            _ => {
                let mut b: Vec<u8> = (0..rng.below(300)).map(|_| rng.below(256) as u8).collect();
                if rng.percent(50) && b.len() >= 8 {
                    b[..4].copy_from_slice(b"SFMU");
                    reseal(&mut b);
                }
                (b, true, None)
            }
        };
        let mut junk = [0u64; 4];
        let (mut state, mut wrong_out) = if rng.percent(70) {
            (null_mut(), false)
        } else {
            self.state_for(rng, to.slot, &mut junk)
        };
        if state.is_null() {
            wrong_out = false;
        }
        let before = state;
        let null_bytes = !bytes.is_empty() && rng.percent(3);
        let null_out = rng.percent(3);
        // SAFETY: `bytes` holds `len` bytes or is NULL; the out-pointer is NULL or valid.
        let status = unsafe {
            (self.t.f.fmi2DeSerializeFMUstate)(
                to.c,
                if null_bytes || bytes.is_empty() {
                    null()
                } else {
                    bytes.as_ptr().cast()
                },
                bytes.len(),
                if null_out { null_mut() } else { &mut state },
            )
        };
        let certain = wrong || wrong_out || null_bytes || null_out;
        let exact = phase.map(|_| OK);
        let phase = phase.or_else(|| blob_phase(&bytes));
        let status = self.settle(to, Call::DeSerializeFMUstate, status, certain, exact);
        if status != OK && state != before {
            self.fail("a refused fmi2DeSerializeFMUstate changed *FMUstate".into());
        }
        if let (OK, Some(i)) = (status, to.slot) {
            self.stats.states_deserialized += 1;
            let Some(phase) = phase else {
                // A crafted state in a phase a synchronous slave is never in: free it.
                let mut p = state;
                // SAFETY: a state this instance just handed out.
                let s = unsafe { (self.t.f.fmi2FreeFMUstate)(to.c, &mut p) };
                self.settle(to, Call::FreeFMUstate, s, false, Some(OK));
                return;
            };
            let s = &mut self.slots[i];
            if before.is_null() {
                s.states.push((state, phase));
            } else {
                s.states
                    .iter_mut()
                    .filter(|p| p.0 == state)
                    .for_each(|p| p.1 = phase);
            }
        }
    }
}

/// Setup, initialization and `LEGAL_STEPS` steps with the input signals; returns the bits
/// of every Real and Boolean output after initialization and after each step.
fn legal_run(target: &Target, c: ffi::fmi2Component, callbacks: &Callbacks) -> Vec<u64> {
    let f = &target.f;
    let mut out = vec![];
    let must = |s: ffi::fmi2Status, what: &str| {
        assert_eq!(s, OK, "legal run: {what}: {:?}", callbacks.log())
    };
    // SAFETY: `c` is a live instance; every array has the length passed.
    unsafe {
        must(
            (f.fmi2SetupExperiment)(c, ffi::fmi2False, 0.0, 0.0, ffi::fmi2False, 0.0),
            "setup",
        );
        must((f.fmi2EnterInitializationMode)(c), "enter");
        must((f.fmi2ExitInitializationMode)(c), "exit");
        let mut t = 0.0;
        for k in 0..=LEGAL_STEPS {
            let mut reals = vec![f64::NAN; target.outputs.len()];
            must(
                (f.fmi2GetReal)(c, target.outputs.as_ptr(), reals.len(), reals.as_mut_ptr()),
                "get",
            );
            assert!(
                reals.iter().all(|x| x.is_finite()),
                "legal run: non-finite output {reals:?}"
            );
            let mut bools = vec![0; target.bool_outputs.len()];
            must(
                (f.fmi2GetBoolean)(
                    c,
                    target.bool_outputs.as_ptr(),
                    bools.len(),
                    bools.as_mut_ptr(),
                ),
                "get",
            );
            out.extend(reals.iter().map(|x| x.to_bits()));
            out.extend(bools.iter().map(|&b| b as u64));
            if k == LEGAL_STEPS {
                break;
            }
            let (vrs, values): (Vec<u32>, Vec<f64>) =
                target.inputs.iter().map(|(vr, s)| (*vr, s(t))).unzip();
            must(
                (f.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()),
                "set",
            );
            must((f.fmi2DoStep)(c, t, LEGAL_H, ffi::fmi2True), "step");
            t += LEGAL_H;
        }
    }
    out
}

/// The status of a well-formed get in `phase`, where it is certain: in initialization mode
/// a get computes the initial state, and in the error state the outputs of values that were
/// never accepted by an initialization, either of which may fail.
fn get_status(phase: Phase) -> Option<ffi::fmi2Status> {
    (!matches!(phase, Phase::InitializationMode | Phase::Error)).then_some(OK)
}

/// What is wrong with the log of a call that returned `status` on slot `s`, if anything.
fn check_log(
    log: &[LogRecord],
    s: &Slot,
    function: &str,
    status: ffi::fmi2Status,
) -> Option<String> {
    use fmi_import::Status;
    if let Some(r) = log.iter().find(|r| r.instance_name != s.name) {
        return Some(format!(
            "a record names instance {:?}, not {:?}",
            r.instance_name, s.name
        ));
    }
    if let Some(r) = log.iter().find(|r| r.message.contains("panic")) {
        return Some(format!("a panic was caught: {r:?}"));
    }
    let has = |st: Status, category: &str| {
        log.iter()
            .any(|r| r.status == st && r.category == category && r.message.contains(function))
    };
    match status {
        ERROR if s.can_log && !has(Status::Error, "logStatusError") => Some(format!(
            "{function} returned fmi2Error without logging it: {log:?}"
        )),
        DISCARD if s.can_log && s.discard_logged() && !has(Status::Discard, "logStatusDiscard") => {
            Some(format!(
                "{function} returned fmi2Discard without logging it: {log:?}"
            ))
        }
        DISCARD if !s.discard_logged() && log.iter().any(|r| r.status == Status::Discard) => Some(
            format!("{function} logged a Discard with logStatusDiscard off: {log:?}"),
        ),
        OK if log.iter().any(|r| r.status == Status::Error) => Some(format!(
            "{function} returned OK but logged an error: {log:?}"
        )),
        _ => None,
    }
}

/// The phase code in a serialized state ("SFMU", version, identifier, GUID, interface code,
/// phase code: the header of `fmi-export`'s serialized states since format 4), as a phase of
/// [`Phase`].
fn blob_phase(b: &[u8]) -> Option<Phase> {
    let u64_at = |k: usize| Some(u64::from_le_bytes(b.get(k..k + 8)?.try_into().ok()?) as usize);
    let id: usize = 8;
    let guid = id.checked_add(8)?.checked_add(u64_at(id)?)?;
    let interface = guid.checked_add(8)?.checked_add(u64_at(guid)?)?;
    let code = interface.checked_add(4)?;
    let code = u32::from_le_bytes(b.get(code..code.checked_add(4)?)?.try_into().ok()?);
    match code {
        1 => Some(Phase::Instantiated),
        2 => Some(Phase::InitializationMode),
        4 => Some(Phase::StepComplete),
        16 => Some(Phase::StepFailed),
        64 => Some(Phase::Terminated),
        128 => Some(Phase::Error),
        _ => None,
    }
}

/// FNV-1a 64 of the body, written as the last 8 bytes (little endian).
fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in &bytes[..n] {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    bytes[n..].copy_from_slice(&h.to_le_bytes());
}
