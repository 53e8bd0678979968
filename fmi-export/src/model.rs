//! What a model author writes: the [`Model`] trait. The export layer does the rest.

use crate::bytes::{ByteReader, ByteWriter};
use crate::decl::ModelInfo;
use crate::ffi::fmi2Status;
use crate::instance::Interface;
use crate::logger::{Category, Logger};
use crate::store::Store;

/// A co-simulation model: its static description, its initialisation, its step and its
/// state. All values live in the [`Store`]; the model keeps whatever else it needs
/// (continuous state, integrator, caches) in `self`.
pub trait Model: Clone + Send + Sized + 'static {
    /// The identity, capabilities and variable table.
    fn info() -> &'static ModelInfo;

    /// The model at `fmi2Instantiate` and `fmi2Reset`, from the start values in `store`.
    fn new(store: &Store) -> Self;

    /// Called after [`Model::new`] with the interface the instance serves (the default
    /// ignores it). A model whose discrete outputs follow its inputs at every communication
    /// point in co-simulation holds them between events in Model Exchange.
    fn use_interface(&mut self, _interface: Interface) {}

    /// Range rules for a Real about to be set at value reference `vr` (beyond the declared
    /// min/max, which the export layer checks). `Err` names the variable and the rule.
    fn check_real(&self, _store: &Store, _vr: usize, _value: f64) -> Result<(), String> {
        Ok(())
    }

    /// Range rules for an Integer or Enumeration about to be set.
    fn check_integer(&self, _store: &Store, _vr: usize, _value: i32) -> Result<(), String> {
        Ok(())
    }

    /// Computes the initial state, calculated parameters and outputs from the parameters
    /// in `store` (initialization mode, whenever a value changed, and at its exit).
    fn initialize(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        start_time: f64,
    ) -> Result<(), String>;

    /// Writes the outputs for the current state and inputs into `store`; `Err` (with the
    /// reason) when they cannot be computed: the instance then refuses the call that needed
    /// them ([`OutputFailure::Refused`], e.g. an unreachable reference) or discards it
    /// ([`OutputFailure::Discard`], e.g. an iteration that did not converge), and keeps its
    /// values either way. The outputs are a function of the model and the values: computing
    /// them changes neither the model nor any value but the outputs.
    fn update_outputs(&self, store: &mut Store, time: f64) -> Result<(), OutputFailure>;

    /// Advances from `t` to `t + h` with the inputs in `store`. On failure the model is left
    /// at the last time it reached, which the error reports.
    fn do_step(
        &mut self,
        store: &mut Store,
        ctx: &Context,
        t: f64,
        h: f64,
    ) -> Result<(), StepFailure>;

    /// `true`: after a successful [`Model::do_step`] the outputs at `t + h` are computed when
    /// first needed (a get, or a set in stepComplete), not at the end of the step. For a
    /// model whose `do_step` has checked what could make them fail there, and whose
    /// importer usually changes its inputs before reading its outputs. The default, `false`:
    /// computed at the end of the step, which fails when they cannot be.
    fn outputs_on_demand(&self) -> bool {
        false
    }

    /// `true`: a set of inputs in stepComplete stores them and the outputs follow when first
    /// needed, as in the other states (parameters are computed at once whatever this
    /// says). For a model whose outputs cannot fail for inputs that pass its checks
    /// ([`Model::check_real`] and the declared bounds): a master sets the inputs before the
    /// step, which does not need the outputs. The default, `false`: computed at once, and a
    /// set that would make them fail is refused, the instance left as it was.
    fn inputs_on_demand(&self) -> bool {
        false
    }

    /// Appends the model's own state (beyond the store) to a serialized FMU state.
    fn write_state(&self, w: &mut ByteWriter);

    /// A copy of `self` with the state read back from [`Model::write_state`]'s bytes.
    fn read_state(&self, store: &Store, r: &mut ByteReader) -> Result<Self, String>;

    // ---- Model Exchange (FMI 2.0 §3), for models with `ModelInfo::model_exchange` ---------
    //
    // The continuous states are the variables the `der(...)` declarations name
    // ([`ModelInfo::state_references`]), in that order; the instance checks every length,
    // every value for finiteness and the call order before it calls these.

    /// Writes the continuous states into `x`.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Takes finite continuous states from the importer's integrator (trial states included).
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// The state derivatives at the current states, the inputs in `store` and `time`: a
    /// function of those alone, whatever was evaluated before. `Err(Discard)` for a state
    /// outside the model's domain (the importer then tries a smaller step).
    fn derivatives(
        &self,
        _store: &Store,
        _time: f64,
        _dx: &mut [f64],
    ) -> Result<(), OutputFailure> {
        Err(OutputFailure::Refused(
            "this model has no Model Exchange face".into(),
        ))
    }

    /// The event indicators (`ModelInfo::event_indicators` of them): a state event where one
    /// changes sign.
    fn event_indicators(
        &self,
        _store: &Store,
        _time: f64,
        _z: &mut [f64],
    ) -> Result<(), OutputFailure> {
        Ok(())
    }

    /// `Σ_j ∂unknown_i/∂known_j · seed_j` into `out[i]` (fmi2GetDirectionalDerivative) at the
    /// current values, for models with `ModelInfo::directional_derivatives`. `unknowns` are
    /// value references of Real outputs or state derivatives, `knowns` of continuous states or
    /// Real inputs (the instance checks both and the lengths).
    fn directional_derivative(
        &self,
        _store: &Store,
        _time: f64,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), OutputFailure> {
        Err(OutputFailure::Refused(
            "directional derivatives are not provided (providesDirectionalDerivative = false)"
                .into(),
        ))
    }

    /// `fmi2CompletedIntegratorStep`: the importer's integrator accepted a step at the current
    /// states. A model may refresh here what warm-starts its internal iterations (their
    /// results do not change: they converge to the same values from any start).
    fn completed_integrator_step(&mut self, _store: &Store, _time: f64) {}

    /// Event mode (`fmi2NewDiscreteStates`): the discrete states from the continuous states,
    /// inputs and time; what changed and the next time event.
    fn update_discrete_states(
        &mut self,
        _store: &mut Store,
        _ctx: &Context,
        _time: f64,
    ) -> Result<DiscreteUpdate, String> {
        Ok(DiscreteUpdate::default())
    }
}

/// What an event-mode update ([`Model::update_discrete_states`]) tells the importer
/// (`fmi2EventInfo`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscreteUpdate {
    /// The continuous states jumped (the importer reads them again).
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if one is scheduled.
    pub next_event_time: Option<f64>,
}

/// Why [`Model::update_outputs`] could not compute the outputs.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputFailure {
    /// The values are outside what the model accepts: the call is refused with fmi2Error
    /// (the error state).
    Refused(String),
    /// A computation inside the model failed at these values, an iteration that did not
    /// converge or a function outside its domain (FMI 2.0 section 2.1.3, fmi2Discard): the
    /// call returns fmi2Discard with a logged reason, the values stay as they were and the
    /// instance stays usable.
    Discard(String),
}

impl From<String> for OutputFailure {
    fn from(message: String) -> Self {
        OutputFailure::Refused(message)
    }
}

impl std::fmt::Display for OutputFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputFailure::Refused(m) | OutputFailure::Discard(m) => f.write_str(m),
        }
    }
}

/// A step that could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFailure {
    /// The last time the model reached (its state is valid there).
    pub t_reached: f64,
    pub message: String,
}

/// What a model may do during a call: log through the host's callback.
pub struct Context<'a> {
    pub(crate) logger: &'a Logger,
    pub(crate) categories: &'a [&'static str],
    pub(crate) tolerance: Option<f64>,
}

impl Context<'_> {
    /// The relative tolerance the master gave in fmi2SetupExperiment, if it defined one
    /// (positive and finite: the instance refuses others).
    pub fn experiment_tolerance(&self) -> Option<f64> {
        self.tolerance
    }

    /// The relative tolerance of a model's own integrator: its parameter `parameter`,
    /// tightened to the master's fmi2SetupExperiment tolerance when that is given and smaller
    /// (never below 1e-12). A master's looser tolerance does not loosen the model: the
    /// parameter is its accuracy contract.
    pub fn tolerance_in_use(&self, parameter: f64) -> f64 {
        match self.tolerance {
            Some(t) if t < parameter => t.max(1e-12),
            _ => parameter,
        }
    }

    /// Logs a model event (category `logEvents`), e.g. the end of cavitation; the message
    /// is formatted only when the category is enabled (`format_args!`).
    pub fn event(&self, status: fmi2Status, message: std::fmt::Arguments<'_>) {
        let category = Category::Events as usize;
        self.logger
            .log_fmt(status, category, self.name(category), message);
    }

    /// Logs a warning under `logStatusWarning`, formatted only when it reaches the host.
    pub fn warning(&self, message: std::fmt::Arguments<'_>) {
        let category = Category::Warning as usize;
        self.logger
            .log_fmt(fmi2Status::Warning, category, self.name(category), message);
    }
}

impl Context<'_> {
    fn name(&self, category: usize) -> &'static str {
        self.categories
            .get(category)
            .copied()
            .unwrap_or("logEvents")
    }
}
