//! One FMU instance: the call-order checks, argument checks, value access, stepping and FMU
//! state, in safe Rust on slices. [`crate::entry`] turns the C calls into these methods.

use crate::bytes::{fnv1a64, ByteReader, ByteWriter};
use crate::decl::{Kind, Variable};
use crate::ffi::fmi2Status;
use crate::logger::{Category, Logger, CATEGORIES};
use crate::machine::{Call, Phase};
use crate::model::{Context, Model, OutputFailure};
use crate::store::Store;
use model_description::{Causality, Initial, Variability};
use std::collections::HashSet;
use std::ffi::CString;

mod exchange;
mod linear;

/// The serialized-state format: magic and version (bump on any layout change).
const STATE_MAGIC: &[u8; 4] = b"SFMU";
const STATE_VERSION: u32 = 4;

/// The interface an instance was instantiated for (`fmi2Type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    fn code(self) -> u32 {
        match self {
            Interface::ModelExchange => 0,
            Interface::CoSimulation => 1,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}

/// Everything an FMU state restores.
#[derive(Clone, Debug)]
pub struct Snapshot<M> {
    phase: Phase,
    time: f64,
    experiment: Experiment,
    last_successful_time: f64,
    dirty: bool,
    store: Store,
    model: M,
}

/// The arguments of `fmi2SetupExperiment`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub tolerance: Option<f64>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

/// An FMU instance of model `M`.
pub struct Instance<M: Model> {
    interface: Interface,
    pub(crate) logger: Logger,
    categories: Vec<&'static str>,
    pub(crate) phase: Phase,
    time: f64,
    experiment: Experiment,
    last_successful_time: f64,
    /// Inputs or parameters changed since the outputs were computed.
    dirty: bool,
    store: Store,
    model: M,
    /// FMU states handed out by this instance (their addresses), to refuse foreign pointers.
    pub(crate) states: HashSet<usize>,
    /// Strings returned by `fmi2GetString`, valid until the next call.
    pub(crate) string_buffer: Vec<CString>,
    /// The model before the step under way, to roll back to when it gives a non-finite Real
    /// (allocated once, then overwritten in place).
    spare_model: Option<M>,
    /// The continuous states, derivatives and Knowns of the variable table.
    pub(crate) structure: Structure,
    /// The store holds the model's continuous states (in continuous-time mode those last set
    /// by `fmi2SetContinuousStates`; in stepComplete those a step with outputs on demand
    /// reached), so reading them (and inputs, parameters) needs no recomputation of the
    /// outputs ([`Structure::held`]).
    pub(crate) states_in_store: bool,
    /// The continuous states, read from the model after a step with outputs on demand
    /// (allocated once).
    state_buffer: Vec<f64>,
    /// Made by an FMI 3.0 front end: messages name FMI 3.0's states.
    pub(crate) fmi3: bool,
    /// The FMI function under way when a front end calls several methods for one function
    /// (`fmi3EnterInitializationMode` is `fmi2SetupExperiment` and
    /// `fmi2EnterInitializationMode`): messages name it instead of the method's own.
    pub(crate) calling: Option<&'static str>,
}

/// The model's continuous-time structure, read from its variable table once per instance
/// (the table names each state by name: finding it per call is a search of the table).
pub(crate) struct Structure {
    /// Value references of the continuous states, in the order of their derivatives.
    pub(crate) states: Vec<usize>,
    /// Value references of the state derivatives, in table order.
    pub(crate) derivatives: Vec<usize>,
    /// Per value reference: a Known of the partial derivatives (a continuous state or a
    /// continuous Real input).
    pub(crate) known: Vec<bool>,
    /// Per value reference: an unknown of the partial derivatives (a Real output or a state
    /// derivative).
    pub(crate) unknown: Vec<bool>,
    /// Per value reference: its value in the store is current without the outputs being
    /// recomputed once the states are there: a continuous state, an input (what was set), a
    /// parameter or constant (fixed after initialization, calculated ones included).
    pub(crate) held: Vec<bool>,
}

impl Structure {
    fn of(info: &crate::ModelInfo) -> Self {
        use model_description::{Causality as C, Variability as V};
        let states: Vec<usize> = info.state_references().collect();
        let (mut known, mut unknown, mut held) = (Vec::new(), Vec::new(), Vec::new());
        for (vr, v) in info.variables.iter().enumerate() {
            let (real, state) = (matches!(v.kind, Kind::Real { .. }), states.contains(&vr));
            let input = v.causality == C::Input;
            known.push(state || (real && input && v.variability == V::Continuous));
            unknown.push(real && (v.causality == C::Output || v.derivative_of.is_some()));
            held.push(
                state || input || matches!(v.variability, V::Constant | V::Fixed | V::Tunable),
            );
        }
        Structure {
            derivatives: info.derivative_references().collect(),
            states,
            known,
            unknown,
            held,
        }
    }
}

/// What the rollback copy holds when the outputs are computed.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Saved {
    /// Nothing yet: the values are saved first.
    Nothing,
    /// The values (a set: the model is unchanged, [`Model::update_outputs`] takes `&self`).
    Values,
    /// The model and the values (a step).
    ModelAndValues,
}

/// The result of a call: the status to return (already logged when not OK).
pub type Status = fmi2Status;

impl<M: Model> Instance<M> {
    /// A freshly instantiated co-simulation FMU.
    pub fn new(logger: Logger) -> Self {
        Self::with_interface(logger, Interface::CoSimulation)
    }

    /// A freshly instantiated FMU of the given interface.
    pub fn with_interface(logger: Logger, interface: Interface) -> Self {
        let info = M::info();
        let store = Store::new(info.variables);
        let mut model = M::new(&store);
        model.use_interface(interface);
        let categories = CATEGORIES
            .iter()
            .chain(info.log_categories)
            .map(|c| c.0)
            .collect();
        Instance {
            interface,
            logger,
            categories,
            phase: Phase::Instantiated,
            time: 0.0,
            experiment: Experiment {
                tolerance: None,
                start_time: 0.0,
                stop_time: None,
            },
            last_successful_time: 0.0,
            dirty: true,
            store,
            model,
            states: HashSet::new(),
            string_buffer: Vec::new(),
            spare_model: None,
            structure: Structure::of(info),
            states_in_store: false,
            state_buffer: Vec::new(),
            fmi3: false,
            calling: None,
        }
    }

    /// True when `phase` is a state of this instance's interface.
    fn interface_has(&self, phase: Phase) -> bool {
        let model_exchange = matches!(phase, Phase::EventMode | Phase::ContinuousTimeMode);
        let co_simulation = matches!(
            phase,
            Phase::StepComplete | Phase::StepInProgress | Phase::StepFailed | Phase::StepCanceled
        );
        match self.interface {
            Interface::ModelExchange => !co_simulation,
            Interface::CoSimulation => !model_exchange,
        }
    }

    /// The interface this instance was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The variable table.
    fn variables() -> &'static [Variable] {
        M::info().variables
    }

    /// The model's current values (for tests and tools linking the crate directly).
    pub fn store(&self) -> &Store {
        &self.store
    }

    /// The current phase of the state machine.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The instance's time (the communication point reached, or Model Exchange's time).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The end of the last completed step (`fmi2LastSuccessfulTime`).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// The event indicators read as values (FMI 3.0 names them by a variable): in every
    /// state a getter is allowed in, from the current values.
    pub fn event_indicator_values(&mut self, function: &str, z: &mut [f64]) -> Status {
        if let Err(s) = self.before_get(function, true) {
            return s;
        }
        match self.model.event_indicators(&self.store, self.time, z) {
            Ok(()) => fmi2Status::OK,
            Err(OutputFailure::Discard(why)) => self.discard(function, &why),
            Err(OutputFailure::Refused(why)) => self.error(function, &why),
        }
    }

    /// True when calls are traced (`logCalls`), so callers can skip formatting otherwise.
    pub fn tracing(&self) -> bool {
        self.logger
            .enabled(fmi2Status::OK, Category::Calls as usize)
    }

    /// Logs a call trace under `logCalls`.
    pub fn trace(&self, message: &str) {
        let c = Category::Calls as usize;
        self.logger
            .log(fmi2Status::OK, c, self.categories[c], message);
    }

    /// Logs `message` for `function`, moves to the error state (FMI 2.0 §4.2.4) and returns
    /// `fmi2Error`.
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        if self.phase != Phase::Fatal {
            self.phase = Phase::Error;
        }
        let function = self.calling.unwrap_or(function);
        let c = Category::Error as usize;
        self.logger.log(
            fmi2Status::Error,
            c,
            self.categories[c],
            &format!("{function}: {message}"),
        );
        fmi2Status::Error
    }

    /// Starts the record to roll back to: the store's journal ([`Store::begin_journal`]) and,
    /// with `model`, a copy of the model (in place after the first time).
    fn save_spare(&mut self, model: bool) {
        if model {
            match &mut self.spare_model {
                Some(m) => m.clone_from(&self.model),
                None => self.spare_model = Some(self.model.clone()),
            }
        }
        self.store.begin_journal();
    }

    /// Back to the values, and with `model` the model, of the last [`Instance::save_spare`].
    fn restore_spare(&mut self, model: bool) {
        if model {
            if let Some(m) = &mut self.spare_model {
                std::mem::swap(&mut self.model, m);
            }
        }
        self.store.roll_back();
    }

    /// Computes the outputs in place; when the model cannot, or a Real it wrote is then not
    /// finite, rolls back to what was saved before (here, when `saved` is [`Saved::Nothing`])
    /// and returns why (`name = value`). Either way the record is closed.
    fn update_outputs_or_roll_back(
        &mut self,
        time: f64,
        saved: Saved,
    ) -> Result<(), OutputFailure> {
        if saved == Saved::Nothing {
            self.save_spare(false);
        }
        let result = self.model.update_outputs(&mut self.store, time);
        self.finite_or_roll_back(result, saved)
    }

    /// `result`, or why a Real written since the record began is not finite; on failure
    /// rolls back to the record ([`Instance::restore_spare`]). Either way the record is
    /// closed.
    fn finite_or_roll_back(
        &mut self,
        result: Result<(), OutputFailure>,
        saved: Saved,
    ) -> Result<(), OutputFailure> {
        // Every Real of the store is finite outside a computation (sets, steps, initialization
        // and restored states check it), so the values written since the record began are the
        // ones to check.
        let result = result.and_then(|()| match self.store.first_non_finite_written() {
            Some(vr) => Err(OutputFailure::Refused(named::<M>(&self.store, vr))),
            None => Ok(()),
        });
        match result {
            Ok(()) => self.store.commit(),
            Err(_) => self.restore_spare(saved == Saved::ModelAndValues),
        }
        result
    }

    /// Logs `message` under `logStatusDiscard` and returns `fmi2Discard` (the phase is the
    /// caller's business).
    fn discard(&self, function: &str, message: &str) -> Status {
        let function = self.calling.unwrap_or(function);
        let c = Category::Discard as usize;
        self.logger.log(
            fmi2Status::Discard,
            c,
            self.categories[c],
            &format!("{function}: {message}"),
        );
        fmi2Status::Discard
    }

    /// The call-order guard at the top of every entry point.
    pub fn guard(&mut self, call: Call, function: &str) -> Result<(), Status> {
        if call.allowed_in(self.phase) {
            Ok(())
        } else {
            let phase = if self.fmi3 {
                self.phase.name3()
            } else {
                self.phase.name()
            };
            Err(self.error(
                function,
                &format!("illegal call sequence: not allowed in state {phase}"),
            ))
        }
    }

    // ---- setup, initialization, termination ------------------------------------------

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        if let Err(s) = self.guard(Call::SetDebugLogging, "fmi2SetDebugLogging") {
            return s;
        }
        let known = self.categories.clone();
        match self.logger.set_debug_logging(on, categories, &known) {
            Ok(()) => fmi2Status::OK,
            Err(name) => self.error(
                "fmi2SetDebugLogging",
                &format!(
                    "unknown log category \"{name}\" (known: {})",
                    known.join(", ")
                ),
            ),
        }
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.guard(Call::SetupExperiment, F) {
            return s;
        }
        if !start_time.is_finite() {
            return self.error(F, &format!("startTime = {start_time} is not finite"));
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.error(F, &format!("tolerance = {tol} must be positive and finite"));
            }
        }
        if let Some(stop) = stop_time {
            if stop.is_nan() || stop < start_time {
                return self.error(
                    F,
                    &format!("stopTime = {stop} is before startTime = {start_time}"),
                );
            }
        }
        self.experiment = Experiment {
            tolerance,
            start_time,
            stop_time,
        };
        self.time = start_time;
        self.last_successful_time = start_time;
        fmi2Status::OK
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterInitializationMode, "fmi2EnterInitializationMode") {
            return s;
        }
        self.phase = Phase::InitializationMode;
        self.dirty = true;
        fmi2Status::OK
    }

    /// `fmi2ExitInitializationMode`: the model computes its initial state.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.guard(Call::ExitInitializationMode, F) {
            return s;
        }
        if let Err(s) = self.refresh(F) {
            return s;
        }
        self.states_in_store = false;
        self.phase = match self.interface {
            Interface::CoSimulation => Phase::StepComplete,
            // FMI 2.0 §3.2.3: initialization is left into event mode.
            Interface::ModelExchange => Phase::EventMode,
        };
        self.time = self.experiment.start_time;
        self.last_successful_time = self.time;
        fmi2Status::OK
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Terminate, "fmi2Terminate") {
            return s;
        }
        self.phase = Phase::Terminated;
        fmi2Status::OK
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate` (logging settings and FMU
    /// states handed out stay).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.guard(Call::Reset, "fmi2Reset") {
            return s;
        }
        self.store = Store::new(Self::variables());
        self.model = M::new(&self.store);
        self.model.use_interface(self.interface);
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        self.experiment = Experiment {
            tolerance: None,
            start_time: 0.0,
            stop_time: None,
        };
        self.last_successful_time = 0.0;
        self.dirty = true;
        self.states_in_store = false;
        fmi2Status::OK
    }

    /// Recomputes what depends on changed values: the initial state in initialization mode,
    /// the outputs afterwards.
    fn refresh(&mut self, function: &str) -> Result<(), Status> {
        // In the error state the getters serve debugging (FMI 2.0 section 4.2.4): they read the
        // values held, as they were when the error happened, and compute nothing.
        if !self.dirty || self.phase == Phase::Error {
            return Ok(());
        }
        if self.phase == Phase::InitializationMode {
            let mut model = self.model.clone();
            let mut store = self.store.clone();
            let result = {
                let ctx = Context {
                    logger: &self.logger,
                    categories: &self.categories,
                    tolerance: self.experiment.tolerance,
                };
                model.initialize(&mut store, &ctx, self.experiment.start_time)
            };
            if let (Ok(()), Some(what)) = (&result, non_finite::<M>(&store)) {
                let why = format!("the parameters give {what} at initialization: they are outside the range the model can compute");
                return Err(self.error(function, &why));
            }
            match result {
                Ok(()) => {
                    self.model = model;
                    self.store = store;
                }
                Err(message) => return Err(self.error(function, &message)),
            }
        } else {
            match self.update_outputs_or_roll_back(self.time, Saved::Nothing) {
                Ok(()) => {}
                Err(OutputFailure::Discard(why)) => {
                    return Err(
                        self.discard(function, &format!("the outputs cannot be computed: {why}"))
                    )
                }
                Err(OutputFailure::Refused(problem)) => {
                    let why = format!("the inputs and parameters give {problem}: they are outside the range the model can compute");
                    return Err(self.error(function, &why));
                }
            }
        }
        self.dirty = false;
        Ok(())
    }

    // ---- get and set ------------------------------------------------------------------

    /// Checks that `vr` exists and has base type `want`.
    fn variable(
        &mut self,
        function: &str,
        vr: u32,
        want: crate::decl::BaseType,
    ) -> Result<&'static Variable, Status> {
        match Self::variables().get(vr as usize) {
            Some(v) if v.base_type() == want => Ok(v),
            Some(v) => Err(self.error(
                function,
                &format!(
                    "value reference {vr} is {} ({:?}), not a {want:?}",
                    v.name,
                    v.base_type()
                ),
            )),
            None => Err(self.error(function, &format!("no variable has value reference {vr}"))),
        }
    }

    /// May `v` be set in the current phase (FMI 2.0 §4.2.4 table, fmi2SetXXX row)?
    fn settable(&self, v: &Variable) -> bool {
        let not_constant = v.variability != Variability::Constant;
        let input = v.causality == Causality::Input;
        match self.phase {
            Phase::Instantiated => {
                not_constant
                    && (input || matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
            }
            Phase::InitializationMode => {
                not_constant && (input || v.initial == Some(Initial::Exact))
            }
            Phase::StepComplete | Phase::EventMode => {
                input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            }
            // Between events only continuous-time Real inputs change (FMI 2.0 §3.2.3).
            Phase::ContinuousTimeMode => {
                input
                    && v.variability == Variability::Continuous
                    && matches!(v.kind, Kind::Real { .. })
            }
            _ => false,
        }
    }

    fn check_settable(&mut self, function: &str, v: &Variable) -> Result<(), Status> {
        if self.settable(v) {
            return Ok(());
        }
        let why = format!(
            "{} ({:?}, {:?}) cannot be set in state {}",
            v.name,
            v.causality,
            v.variability,
            self.phase.name()
        );
        Err(self.error(function, &why))
    }

    /// The getters' guard, with the outputs recomputed first when `refresh` ([`Self::refresh`]).
    fn before_get(&mut self, function: &str, refresh: bool) -> Result<(), Status> {
        self.guard(Call::Get, function)?;
        self.string_buffer.clear();
        if refresh {
            self.refresh(function)
        } else {
            Ok(())
        }
    }

    /// The getters' common part: guard, lazy refresh, then each value reference checked for
    /// its base type and read with `read`.
    fn get<T>(
        &mut self,
        function: &str,
        want: crate::decl::BaseType,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&Store, usize) -> T,
    ) -> Status {
        let held = matches!(self.phase, Phase::ContinuousTimeMode | Phase::StepComplete)
            && self.states_in_store
            && vrs
                .iter()
                .all(|&vr| self.structure.held.get(vr as usize) == Some(&true));
        if let Err(s) = self.before_get(function, !held) {
            return s;
        }
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            if let Err(s) = self.variable(function, *vr, want) {
                return s;
            }
            *out = read(&self.store, *vr as usize);
        }
        fmi2Status::OK
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.get(
            "fmi2GetReal",
            crate::decl::BaseType::Real,
            vrs,
            values,
            Store::real,
        )
    }

    /// `fmi2GetInteger` (Integers and Enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get(
            "fmi2GetInteger",
            crate::decl::BaseType::Integer,
            vrs,
            values,
            Store::integer,
        )
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Status {
        self.get(
            "fmi2GetBoolean",
            crate::decl::BaseType::Boolean,
            vrs,
            values,
            Store::boolean,
        )
    }

    /// `fmi2GetString`: the strings stay valid until the next call on this instance.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&[CString], Status> {
        const F: &str = "fmi2GetString";
        self.before_get(F, true)?;
        for vr in vrs {
            self.variable(F, *vr, crate::decl::BaseType::String)?;
            let s = CString::new(self.store.string(*vr as usize)).unwrap_or_default();
            self.string_buffer.push(s);
        }
        Ok(&self.string_buffer)
    }

    /// Checks every (vr, value) pair before any is stored, so a refused call changes nothing.
    fn check_all<T: Copy>(
        &mut self,
        function: &str,
        want: crate::decl::BaseType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Self, &Variable, usize, T) -> Result<(), String>,
    ) -> Result<(), Status> {
        self.guard(Call::Set, function)?;
        for (vr, value) in vrs.iter().zip(values) {
            let v = self.variable(function, *vr, want)?;
            self.check_settable(function, v)?;
            if let Err(message) = check(self, v, *vr as usize, *value) {
                return Err(self.error(function, &message));
            }
        }
        Ok(())
    }

    /// Stores checked values with `set`. In stepComplete the outputs follow at once (unless the
    /// values are inputs of a model that computes them on demand: [`Model::inputs_on_demand`]),
    /// and values that would make a Real non-finite are refused by name (the instance is left
    /// as before).
    fn store_values<T: std::fmt::Display>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut Store),
    ) -> Status {
        let parameters = vrs.iter().any(|&vr| {
            Self::variables()
                .get(vr as usize)
                .is_some_and(|v| v.causality == Causality::Parameter)
        });
        let set = |store: &mut Store| {
            set(store);
            if parameters {
                store.parameters_changed();
            }
        };
        if self.phase != Phase::StepComplete || (!parameters && self.model.inputs_on_demand()) {
            set(&mut self.store);
            self.dirty = true;
            return fmi2Status::OK;
        }
        self.save_spare(false);
        set(&mut self.store);
        if let Err(failure) = self.update_outputs_or_roll_back(self.time, Saved::Values) {
            let variables = Self::variables();
            let what: Vec<String> = vrs
                .iter()
                .zip(values)
                .map(|(vr, v)| {
                    format!(
                        "{} = {v}",
                        variables.get(*vr as usize).map_or("?", |v| v.name)
                    )
                })
                .collect();
            let what = what.join(", ");
            return match failure {
                // The values are refused, the instance stays in stepComplete as it was.
                OutputFailure::Discard(why) => {
                    self.discard(function, &format!("{what} not taken: {why}"))
                }
                OutputFailure::Refused(problem) => self.error(
                    function,
                    &format!("{what} gives {problem}: outside the range the model can compute"),
                ),
            };
        }
        self.dirty = false;
        fmi2Status::OK
    }

    /// `fmi2SetReal`: finite values within the declared bounds and the model's rules.
    /// Setting an input clears the slope given by `fmi2SetRealInputDerivatives`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let checked = self.check_all(
            "fmi2SetReal",
            crate::decl::BaseType::Real,
            vrs,
            values,
            |me, v, vr, x| {
                check_real_bounds(v, x)?;
                me.model.check_real(&me.store, vr, x)
            },
        );
        if let Err(s) = checked {
            return s;
        }
        self.store_values("fmi2SetReal", vrs, values, |store| {
            for (vr, value) in vrs.iter().zip(values) {
                store.set_real(*vr as usize, *value);
                store.set_slope(*vr as usize, 0.0);
            }
        })
    }

    /// `fmi2SetInteger` (Integers and Enumerations: an Enumeration takes one of its items).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let checked = self.check_all(
            "fmi2SetInteger",
            crate::decl::BaseType::Integer,
            vrs,
            values,
            |me, v, vr, x| {
                check_integer_bounds::<M>(v, x)?;
                me.model.check_integer(&me.store, vr, x)
            },
        );
        if let Err(s) = checked {
            return s;
        }
        self.store_values("fmi2SetInteger", vrs, values, |store| {
            for (vr, value) in vrs.iter().zip(values) {
                store.set_integer(*vr as usize, *value);
            }
        })
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        let checked = self.check_all(
            "fmi2SetBoolean",
            crate::decl::BaseType::Boolean,
            vrs,
            values,
            |_, _, _, _| Ok(()),
        );
        if let Err(s) = checked {
            return s;
        }
        self.store_values("fmi2SetBoolean", vrs, values, |store| {
            for (vr, value) in vrs.iter().zip(values) {
                store.set_boolean(*vr as usize, *value);
            }
        })
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        let checked = self.check_all(
            "fmi2SetString",
            crate::decl::BaseType::String,
            vrs,
            values,
            |_, _, _, _| Ok(()),
        );
        if let Err(s) = checked {
            return s;
        }
        self.store_values("fmi2SetString", vrs, values, |store| {
            for (vr, value) in vrs.iter().zip(values) {
                store.set_string(*vr as usize, value);
            }
        })
    }

    /// `fmi2SetRealInputDerivatives`: first-order slopes of Real inputs for the next steps
    /// (`canInterpolateInputs`); the input then follows `u + slope·(t − t_set)`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        if let Err(s) = self.guard(Call::SetRealInputDerivatives, F) {
            return s;
        }
        if !M::info().can_interpolate_inputs {
            return self.error(
                F,
                "this FMU cannot interpolate inputs (canInterpolateInputs = false)",
            );
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let v = match self.variable(F, *vr, crate::decl::BaseType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Input {
                return self.error(F, &format!("{} is not an input", v.name));
            }
            if *order != 1 {
                return self.error(
                    F,
                    &format!(
                        "{}: derivative order {order} is not supported (only 1)",
                        v.name
                    ),
                );
            }
            if !value.is_finite() {
                return self.error(F, &format!("{}: derivative {value} is not finite", v.name));
            }
        }
        for (vr, value) in vrs.iter().zip(values) {
            self.store.set_slope(*vr as usize, *value);
        }
        fmi2Status::OK
    }

    // ---- stepping ------------------------------------------------------------------------

    /// `fmi2DoStep` from `t` (which must be the instance's time) over `h > 0`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.guard(Call::DoStep, F) {
            return s;
        }
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return self.error(F, &format!("currentCommunicationPoint = {t}, communicationStepSize = {h}: the step must be finite and positive"));
        }
        let slack = 1e-9 * self.time.abs().max(h).max(1e-9);
        if (t - self.time).abs() > slack {
            let now = self.time;
            return self.error(
                F,
                &format!("currentCommunicationPoint = {t} is not the FMU's time {now}"),
            );
        }
        if let Some(stop) = self.experiment.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(h) {
                return self.error(
                    F,
                    &format!("a step to {} goes past stopTime = {stop}", t + h),
                );
            }
        }
        self.states_in_store = false;
        self.save_spare(true);
        let result = {
            let ctx = Context {
                logger: &self.logger,
                categories: &self.categories,
                tolerance: self.experiment.tolerance,
            };
            self.model.do_step(&mut self.store, &ctx, t, h)
        };
        self.dirty = true;
        match result {
            Ok(()) => {
                // Inputs with a slope hold their extrapolated value (only Real inputs have one:
                // fmi2SetRealInputDerivatives and deserialization refuse the others).
                self.store.advance_slopes(h);
                // A step that leaves a Real non-finite failed: rolled back to t.
                let on_demand = self.model.outputs_on_demand();
                let mut states_stored = false;
                let outputs = if on_demand {
                    states_stored = self.store_states();
                    self.finite_or_roll_back(Ok(()), Saved::ModelAndValues)
                } else {
                    self.update_outputs_or_roll_back(t + h, Saved::ModelAndValues)
                };
                if let Err(problem) = outputs {
                    self.phase = Phase::StepFailed;
                    self.last_successful_time = t;
                    let why = format!("the step to {} gives {problem}: the inputs or parameters are outside the range the model can compute (last successful time {t})", t + h);
                    return self.discard(F, &why);
                }
                self.dirty = on_demand;
                self.states_in_store = states_stored;
                self.time = t + h;
                self.last_successful_time = self.time;
                fmi2Status::OK
            }
            Err(failure) => {
                // The step ends where the model stopped, with what it wrote.
                self.store.commit();
                self.time = failure.t_reached;
                self.last_successful_time = failure.t_reached;
                self.phase = Phase::StepFailed;
                let message = format!(
                    "{} (last successful time {})",
                    failure.message, failure.t_reached
                );
                self.discard(F, &message)
            }
        }
    }

    /// Writes the model's continuous states into their variables (for a model with Model
    /// Exchange, whose [`Model::continuous_states`] gives them), so that after a step with
    /// outputs on demand a get of states, inputs and parameters alone evaluates nothing.
    /// `false` for a model without them.
    fn store_states(&mut self) -> bool {
        if !M::info().model_exchange {
            return false;
        }
        self.state_buffer.resize(self.structure.states.len(), 0.0);
        self.model.continuous_states(&mut self.state_buffer);
        for (&vr, &x) in self.structure.states.iter().zip(&self.state_buffer) {
            self.store.set_real(vr, x);
        }
        true
    }

    /// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel.
    pub fn cancel_step(&mut self) -> Status {
        const F: &str = "fmi2CancelStep";
        if let Err(s) = self.guard(Call::CancelStep, F) {
            return s;
        }
        self.error(F, "no asynchronous step is in progress")
    }

    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` only.
    pub fn real_status(&mut self, kind: i32) -> Result<f64, Status> {
        const F: &str = "fmi2GetRealStatus";
        self.guard(Call::GetStatus, F)?;
        if kind == crate::ffi::fmi2LastSuccessfulTime {
            Ok(self.last_successful_time)
        } else {
            Err(self.discard(F, &format!("status kind {kind} is not available as a Real")))
        }
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` (true after a step failed).
    pub fn boolean_status(&mut self, kind: i32) -> Result<bool, Status> {
        const F: &str = "fmi2GetBooleanStatus";
        self.guard(Call::GetStatus, F)?;
        if kind == crate::ffi::fmi2Terminated {
            Ok(self.phase == Phase::StepFailed)
        } else {
            Err(self.discard(
                F,
                &format!("status kind {kind} is not available as a Boolean"),
            ))
        }
    }

    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: nothing asynchronous
    /// to report, so `fmi2Discard` (FMI 2.0 §4.2.3).
    pub fn other_status(&mut self, function: &str, kind: i32) -> Status {
        if let Err(s) = self.guard(Call::GetStatus, function) {
            return s;
        }
        self.discard(
            function,
            &format!("status kind {kind} is not available (steps are synchronous)"),
        )
    }

    // ---- FMU state ------------------------------------------------------------------------

    /// A copy of everything an FMU state holds.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            phase: self.phase,
            time: self.time,
            experiment: self.experiment,
            last_successful_time: self.last_successful_time,
            dirty: self.dirty,
            store: self.store.clone(),
            model: self.model.clone(),
        }
    }

    /// Restores a snapshot.
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.states_in_store = false;
        self.phase = s.phase;
        self.time = s.time;
        self.experiment = s.experiment;
        self.last_successful_time = s.last_successful_time;
        self.dirty = s.dirty;
        self.store = s.store.clone();
        self.model = s.model.clone();
    }

    /// The versioned byte form of a snapshot, ending in a checksum.
    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        let info = M::info();
        let mut w = ByteWriter::default();
        w.bytes.extend_from_slice(STATE_MAGIC);
        w.u32(STATE_VERSION);
        w.str(info.model_identifier);
        w.str(&crate::describe::guid(info).unwrap_or_default());
        w.u32(self.interface.code());
        w.u32(s.phase.code());
        w.f64(s.time);
        w.f64(s.experiment.tolerance.unwrap_or(f64::NAN));
        w.f64(s.experiment.start_time);
        w.f64(s.experiment.stop_time.unwrap_or(f64::NAN));
        w.f64(s.last_successful_time);
        w.bool(s.dirty);
        s.store.write(&mut w);
        let mut m = ByteWriter::default();
        s.model.write_state(&mut m);
        w.u64(m.bytes.len() as u64);
        w.bytes.extend_from_slice(&m.bytes);
        let sum = fnv1a64(&w.bytes, 0);
        w.u64(sum);
        w.bytes
    }

    /// Parses bytes written by [`Instance::serialize`]; refuses anything else.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        let info = M::info();
        if bytes.len() < 16 || &bytes[..4] != STATE_MAGIC {
            return Err("not a serialized state of this FMU (bad magic)".into());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut sum_bytes = [0u8; 8];
        sum_bytes.copy_from_slice(sum);
        if fnv1a64(body, 0) != u64::from_le_bytes(sum_bytes) {
            return Err("the serialized state is corrupted (checksum mismatch)".into());
        }
        let mut r = ByteReader::new(&body[4..]);
        let version = r.u32()?;
        if version != STATE_VERSION {
            return Err(format!("serialized state format {version} is not supported (this FMU writes {STATE_VERSION})"));
        }
        let id = r.str()?;
        let guid = r.str()?;
        let own = crate::describe::guid(info).unwrap_or_default();
        if id != info.model_identifier || guid != own {
            return Err(format!(
                "the state belongs to {id} {guid}, not to {} {own}",
                info.model_identifier
            ));
        }
        let interface = r.u32()?;
        if interface != self.interface.code() {
            return Err(format!(
                "the state was taken from an instance of the other interface, not {}",
                self.interface.name()
            ));
        }
        let code = r.u32()?;
        let phase = Phase::from_code(code)
            .filter(|p| self.interface_has(*p))
            .ok_or_else(|| format!("invalid state code {code}"))?;
        let time = r.f64()?;
        let tolerance = Some(r.f64()?).filter(|t| !t.is_nan());
        let start_time = r.f64()?;
        let stop_time = Some(r.f64()?).filter(|t| !t.is_nan());
        let last_successful_time = r.f64()?;
        let dirty = r.bool()?;
        if !(time.is_finite() && start_time.is_finite() && last_successful_time.is_finite()) {
            return Err("the serialized state holds a non-finite time".into());
        }
        let store = self.store.read(&mut r)?;
        if let Some(what) = non_finite::<M>(&store) {
            return Err(format!(
                "the serialized state holds {what}, which is not finite"
            ));
        }
        if let Some(v) = Self::variables()
            .iter()
            .enumerate()
            .find(|(vr, _)| !store.slope(*vr).is_finite())
        {
            return Err(format!(
                "the serialized state holds a non-finite derivative of {}",
                v.1.name
            ));
        }
        // Only Real inputs have a slope (fmi2SetRealInputDerivatives refuses the others, and
        // every step moves the values that have one).
        let is_real_input =
            |v: &Variable| v.causality == Causality::Input && matches!(v.kind, Kind::Real { .. });
        if let Some((_, v)) = Self::variables()
            .iter()
            .enumerate()
            .find(|(vr, v)| store.slope(*vr) != 0.0 && !is_real_input(v))
        {
            return Err(format!(
                "the serialized state holds a derivative of {}, which is not a Real input",
                v.name
            ));
        }
        let len =
            usize::try_from(r.u64()?).map_err(|_| "model state length overflows".to_owned())?;
        if len != r.remaining() {
            return Err(format!(
                "model state length {len} does not match the {} bytes left",
                r.remaining()
            ));
        }
        let model = self.model.read_state(&store, &mut r)?;
        if r.remaining() != 0 {
            return Err(format!(
                "{} unread bytes after the model state",
                r.remaining()
            ));
        }
        let experiment = Experiment {
            tolerance,
            start_time,
            stop_time,
        };
        Ok(Snapshot {
            phase,
            time,
            experiment,
            last_successful_time,
            dirty,
            store,
            model,
        })
    }
}

/// The first Real of `store` that is not finite, as `name = value`.
fn non_finite<M: Model>(store: &Store) -> Option<String> {
    store
        .first_non_finite_real()
        .map(|vr| named::<M>(store, vr))
}

/// `name = value` of the Real at `vr`.
fn named<M: Model>(store: &Store, vr: usize) -> String {
    let name = M::info().variables.get(vr).map_or("?", |v| v.name);
    format!("{name} = {}", store.real(vr))
}

/// Finite and within the declared min/max.
fn check_real_bounds(v: &Variable, x: f64) -> Result<(), String> {
    if !x.is_finite() {
        return Err(format!("{} = {x} is not finite", v.name));
    }
    if let Kind::Real { min, max, .. } = v.kind {
        if let Some(min) = min {
            if x < min {
                return Err(format!("{} = {x} is below its minimum {min}", v.name));
            }
        }
        if let Some(max) = max {
            if x > max {
                return Err(format!("{} = {x} is above its maximum {max}", v.name));
            }
        }
    }
    Ok(())
}

/// Within the declared bounds; an Enumeration takes one of its items.
fn check_integer_bounds<M: Model>(v: &Variable, x: i32) -> Result<(), String> {
    match v.kind {
        Kind::Integer { min, max, .. }
            if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) =>
        {
            return Err(format!("{} = {x} is out of its range", v.name));
        }
        Kind::Enumeration { declared_type, .. } => {
            let items = M::info()
                .enumerations
                .iter()
                .find(|e| e.name == declared_type)
                .map(|e| e.items.len());
            let n = items.unwrap_or(0) as i32;
            if x < 1 || x > n {
                return Err(format!(
                    "{} = {x} is not an item of {declared_type} (1..={n})",
                    v.name
                ));
            }
        }
        _ => {}
    }
    Ok(())
}

impl<M: Model> AsMut<Instance<M>> for Instance<M> {
    fn as_mut(&mut self) -> &mut Instance<M> {
        self
    }
}
