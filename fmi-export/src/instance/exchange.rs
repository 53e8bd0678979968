//! The Model Exchange face of an instance (FMI 2.0 §3): time, continuous states, their
//! derivatives and nominals, event indicators and the event iteration, each call checked for
//! its state ([`Call`]), its array lengths and finite values before the model sees it.

use super::{Instance, Status};
use crate::decl::Kind;
use crate::ffi::fmi2Status;
use crate::machine::{Call, Phase};
use crate::model::{Context, DiscreteUpdate, Model, OutputFailure};

impl<M: Model> Instance<M> {
    /// A Model Exchange instance initialized from its start values and in continuous-time mode
    /// (the importer's first steps: fmi2SetupExperiment at 0, initialization, one event
    /// iteration), for tests, benchmarks and tools that link the crate directly; `Err` with
    /// the status of the first call that failed.
    pub fn continuous_time(logger: crate::logger::Logger) -> Result<Self, Status> {
        let mut inst = Self::with_interface(logger, super::Interface::ModelExchange);
        let ok = |s: Status| if s == fmi2Status::OK { Ok(()) } else { Err(s) };
        ok(inst.setup_experiment(None, 0.0, None))?;
        ok(inst.enter_initialization_mode())?;
        ok(inst.exit_initialization_mode())?;
        inst.new_discrete_states()?;
        ok(inst.enter_continuous_time_mode())?;
        Ok(inst)
    }

    /// An array argument of `n` elements where the model has `want`.
    fn check_length(
        &mut self,
        function: &str,
        what: &str,
        n: usize,
        want: usize,
    ) -> Result<(), Status> {
        if n == want {
            Ok(())
        } else {
            Err(self.error(
                function,
                &format!("{what}: {n} elements given, the model has {want}"),
            ))
        }
    }

    /// In initialization mode the initial state is computed first (from the values set).
    fn initial_state_ready(&mut self, function: &str) -> Result<(), Status> {
        if self.phase == Phase::InitializationMode {
            self.refresh(function)?;
        }
        Ok(())
    }

    /// `fmi2SetTime`: any finite time (an importer evaluates trial points and goes back after
    /// a rejected step).
    pub fn set_time(&mut self, time: f64) -> Status {
        const F: &str = "fmi2SetTime";
        if let Err(s) = self.guard(Call::SetTime, F) {
            return s;
        }
        if !time.is_finite() {
            return self.error(F, &format!("time = {time} is not finite"));
        }
        self.time = time;
        self.dirty = true;
        fmi2Status::OK
    }

    /// `fmi2SetContinuousStates`: `x` in the order of the derivatives, all finite (a
    /// non-finite one is refused by name and nothing is taken).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const F: &str = "fmi2SetContinuousStates";
        if let Err(s) = self.guard(Call::SetContinuousStates, F) {
            return s;
        }
        if let Err(s) = self.check_length(F, "x", x.len(), self.structure.states.len()) {
            return s;
        }
        let states = self.structure.states.iter();
        if let Some((&vr, value)) = states.zip(x).find(|(_, v)| !v.is_finite()) {
            let name = M::info().variables[vr].name;
            return self.error(F, &format!("{name} = {value} is not finite"));
        }
        self.model.set_continuous_states(x);
        for (&vr, &value) in self.structure.states.iter().zip(x) {
            self.store.set_real(vr, value);
        }
        self.states_in_store = true;
        self.dirty = true;
        fmi2Status::OK
    }

    /// `fmi2GetDerivatives` at the instance's time, states and inputs. A state outside the
    /// model's domain, or one where a derivative is not finite, is an `fmi2Discard` with the
    /// reason logged (the importer reduces its step).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        const F: &str = "fmi2GetDerivatives";
        if let Err(s) = self.guard(Call::GetDerivatives, F) {
            return s;
        }
        let n = self.structure.states.len();
        if let Err(s) = self.check_length(F, "derivatives", dx.len(), n) {
            return s;
        }
        match self.model.derivatives(&self.store, self.time, dx) {
            Ok(()) => {}
            Err(OutputFailure::Discard(why)) => return self.discard(F, &why),
            Err(OutputFailure::Refused(why)) => return self.error(F, &why),
        }
        let derivatives = self.structure.derivatives.iter();
        if let Some((&vr, value)) = derivatives.zip(dx.iter()).find(|(_, d)| !d.is_finite()) {
            let name = M::info().variables[vr].name;
            let why = format!(
                "{name} = {value} at t = {}: the state is outside the model's domain",
                self.time
            );
            return self.discard(F, &why);
        }
        fmi2Status::OK
    }

    /// `fmi2GetEventIndicators` (in initialization mode: at the initial state).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        const F: &str = "fmi2GetEventIndicators";
        if let Err(s) = self.guard(Call::GetEventIndicators, F) {
            return s;
        }
        if let Err(s) = self.check_length(F, "eventIndicators", z.len(), M::info().event_indicators)
        {
            return s;
        }
        if let Err(s) = self.initial_state_ready(F) {
            return s;
        }
        match self.model.event_indicators(&self.store, self.time, z) {
            Ok(()) if z.iter().all(|v| v.is_finite()) => fmi2Status::OK,
            Ok(()) => self.discard(
                F,
                &format!("an event indicator is not finite at t = {}", self.time),
            ),
            Err(OutputFailure::Discard(why)) => self.discard(F, &why),
            Err(OutputFailure::Refused(why)) => self.error(F, &why),
        }
    }

    /// `fmi2GetContinuousStates` (in initialization mode: the initial state).
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        const F: &str = "fmi2GetContinuousStates";
        if let Err(s) = self.guard(Call::GetContinuousStates, F) {
            return s;
        }
        if let Err(s) = self.check_length(F, "x", x.len(), self.structure.states.len()) {
            return s;
        }
        if let Err(s) = self.initial_state_ready(F) {
            return s;
        }
        self.model.continuous_states(x);
        fmi2Status::OK
    }

    /// `fmi2GetNominalsOfContinuousStates`: the `nominal` attributes of the states (1 where
    /// none is declared, as the standard's default).
    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Status {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        if let Err(s) = self.guard(Call::GetNominalsOfContinuousStates, F) {
            return s;
        }
        let info = M::info();
        if let Err(s) =
            self.check_length(F, "x_nominal", nominals.len(), self.structure.states.len())
        {
            return s;
        }
        for (&vr, out) in self.structure.states.iter().zip(nominals.iter_mut()) {
            *out = match info.variables[vr].kind {
                Kind::Real {
                    nominal: Some(n), ..
                } => n,
                _ => 1.0,
            };
        }
        fmi2Status::OK
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterEventMode, "fmi2EnterEventMode") {
            return s;
        }
        self.phase = Phase::EventMode;
        fmi2Status::OK
    }

    /// `fmi2NewDiscreteStates`: one step of the event iteration; the model's discrete states
    /// follow the continuous ones. The model's updates converge in one call
    /// (`newDiscreteStatesNeeded` false), and it never asks to terminate.
    pub fn new_discrete_states(&mut self) -> Result<DiscreteUpdate, Status> {
        const F: &str = "fmi2NewDiscreteStates";
        self.guard(Call::NewDiscreteStates, F)?;
        let ctx = Context {
            logger: &self.logger,
            categories: &self.categories,
            tolerance: self.experiment.tolerance,
        };
        let result = self
            .model
            .update_discrete_states(&mut self.store, &ctx, self.time);
        self.dirty = true;
        result.map_err(|why| self.error(F, &why))
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.guard(Call::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode") {
            return s;
        }
        self.phase = Phase::ContinuousTimeMode;
        self.states_in_store = false;
        fmi2Status::OK
    }

    /// `fmi2CompletedIntegratorStep`: `(enterEventMode, terminateSimulation)`; the models have
    /// no step events (`completedIntegratorStepNotNeeded`), so both are false. The model hears
    /// of the accepted step ([`Model::completed_integrator_step`]).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.guard(Call::CompletedIntegratorStep, "fmi2CompletedIntegratorStep")?;
        self.model.completed_integrator_step(&self.store, self.time);
        Ok((false, false))
    }
}
