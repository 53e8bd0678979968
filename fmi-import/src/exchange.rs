//! The Model Exchange calls of an [`Instance`] (FMI 2.0.x §3.2): time, continuous states,
//! derivatives, event indicators and the event-mode functions.
//!
//! As for the other calls, slice lengths are checked against the model description (the
//! number of `<Derivatives>` for states, `numberOfEventIndicators` for indicators) before the
//! FMU is called, and its status is returned as is. On a co-simulation instance every call
//! is [`ImportError::NotModelExchange`].

use crate::ffi::{self, fmi2EventInfo, ExchangeFunctions};
use crate::{ImportError, Instance, Status};

/// What `fmi2NewDiscreteStates` reports (`fmi2EventInfo`, §3.2.2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    /// Call `fmi2NewDiscreteStates` again (event iteration).
    pub new_discrete_states_needed: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The nominals of the continuous states changed.
    pub nominals_of_continuous_states_changed: bool,
    /// The continuous states changed (re-read them).
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// What `fmi2CompletedIntegratorStep` reports (§3.2.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepEnd {
    /// The call's status.
    pub status: Status,
    /// A step event: enter event mode now.
    pub enter_event_mode: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
}

impl Instance {
    fn me(&self) -> Result<&ExchangeFunctions, ImportError> {
        if !self.model_exchange {
            return Err(ImportError::NotModelExchange {
                model: self.name().to_owned(),
                reason: "the instance was instantiated for co-simulation".to_owned(),
            });
        }
        self.fmu_exchange()
    }

    /// The number of continuous states (the model description's `<Derivatives>`).
    pub fn number_of_states(&self) -> usize {
        self.model_description().model_structure.derivatives.len()
    }

    /// `numberOfEventIndicators` (0 when absent).
    pub fn number_of_event_indicators(&self) -> usize {
        self.model_description()
            .number_of_event_indicators
            .unwrap_or(0) as usize
    }

    fn states_len(&self, function: &'static str, len: usize) -> Result<(), ImportError> {
        crate::instance::same_len(function, "x", len, "states", self.number_of_states())
    }

    /// `fmi2SetTime` (§3.2.1).
    pub fn set_time(&self, time: f64) -> Result<Status, ImportError> {
        let f = self.me()?;
        // SAFETY: a plain value.
        Ok(Status::from_raw(unsafe {
            (f.fmi2SetTime)(self.raw(), time)
        }))
    }

    /// `fmi2SetContinuousStates` (§3.2.1); `x` has one value per state.
    pub fn set_continuous_states(&self, x: &[f64]) -> Result<Status, ImportError> {
        let f = self.me()?;
        self.states_len("fmi2SetContinuousStates", x.len())?;
        // SAFETY: `x` holds `x.len()` values.
        Ok(Status::from_raw(unsafe {
            (f.fmi2SetContinuousStates)(self.raw(), x.as_ptr(), x.len())
        }))
    }

    /// One of the four `fmi2Get*(c, values[], n)` calls into `values`, whose length must be
    /// `expected` (`reference` names it in the error).
    fn get_vector(
        &self,
        function: &'static str,
        call: ffi::fmi2GetRealVectorTYPE,
        values: &mut [f64],
        reference: &'static str,
        expected: usize,
    ) -> Result<Status, ImportError> {
        crate::instance::same_len(function, "values", values.len(), reference, expected)?;
        // SAFETY: `values` has room for `values.len()` values.
        Ok(Status::from_raw(unsafe {
            call(self.raw(), values.as_mut_ptr(), values.len())
        }))
    }

    /// `fmi2GetContinuousStates` (§3.2.2) into `x`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Result<Status, ImportError> {
        let f = self.me()?.fmi2GetContinuousStates;
        self.get_vector(
            "fmi2GetContinuousStates",
            f,
            x,
            "states",
            self.number_of_states(),
        )
    }

    /// `fmi2GetDerivatives` (§3.2.2) into `dx`.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> Result<Status, ImportError> {
        let f = self.me()?.fmi2GetDerivatives;
        self.get_vector(
            "fmi2GetDerivatives",
            f,
            dx,
            "states",
            self.number_of_states(),
        )
    }

    /// `fmi2GetNominalsOfContinuousStates` (§3.2.2) into `nominals`.
    pub fn get_nominals_of_continuous_states(
        &self,
        nominals: &mut [f64],
    ) -> Result<Status, ImportError> {
        let f = self.me()?.fmi2GetNominalsOfContinuousStates;
        let n = self.number_of_states();
        self.get_vector(
            "fmi2GetNominalsOfContinuousStates",
            f,
            nominals,
            "states",
            n,
        )
    }

    /// `fmi2GetEventIndicators` (§3.2.2) into `z` (one per `numberOfEventIndicators`).
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Result<Status, ImportError> {
        let f = self.me()?.fmi2GetEventIndicators;
        let n = self.number_of_event_indicators();
        self.get_vector("fmi2GetEventIndicators", f, z, "numberOfEventIndicators", n)
    }

    /// `fmi2EnterEventMode` (§3.2.2).
    pub fn enter_event_mode(&self) -> Result<Status, ImportError> {
        let f = self.me()?;
        // SAFETY: a live component.
        Ok(Status::from_raw(unsafe {
            (f.fmi2EnterEventMode)(self.raw())
        }))
    }

    /// `fmi2NewDiscreteStates` (§3.2.2): one step of the event iteration.
    pub fn new_discrete_states(&self) -> Result<(Status, EventInfo), ImportError> {
        let f = self.me()?;
        let mut raw = fmi2EventInfo::default();
        // SAFETY: a valid out-pointer.
        let status = Status::from_raw(unsafe { (f.fmi2NewDiscreteStates)(self.raw(), &mut raw) });
        let yes = |b: ffi::fmi2Boolean| b != ffi::fmi2False;
        let info = EventInfo {
            new_discrete_states_needed: yes(raw.newDiscreteStatesNeeded),
            terminate_simulation: yes(raw.terminateSimulation),
            nominals_of_continuous_states_changed: yes(raw.nominalsOfContinuousStatesChanged),
            values_of_continuous_states_changed: yes(raw.valuesOfContinuousStatesChanged),
            next_event_time: yes(raw.nextEventTimeDefined).then_some(raw.nextEventTime),
        };
        Ok((status, info))
    }

    /// `fmi2EnterContinuousTimeMode` (§3.2.2).
    pub fn enter_continuous_time_mode(&self) -> Result<Status, ImportError> {
        let f = self.me()?;
        // SAFETY: a live component.
        Ok(Status::from_raw(unsafe {
            (f.fmi2EnterContinuousTimeMode)(self.raw())
        }))
    }

    /// `fmi2CompletedIntegratorStep` (§3.2.2); `no_set_prior`:
    /// `noSetFMUStatePriorToCurrentPoint`.
    pub fn completed_integrator_step(&self, no_set_prior: bool) -> Result<StepEnd, ImportError> {
        let f = self.me()?;
        let (mut event, mut terminate) = (ffi::fmi2False, ffi::fmi2False);
        let no_set = if no_set_prior {
            ffi::fmi2True
        } else {
            ffi::fmi2False
        };
        // SAFETY: valid out-pointers.
        let status = Status::from_raw(unsafe {
            (f.fmi2CompletedIntegratorStep)(self.raw(), no_set, &mut event, &mut terminate)
        });
        Ok(StepEnd {
            status,
            enter_event_mode: event != ffi::fmi2False,
            terminate_simulation: terminate != ffi::fmi2False,
        })
    }
}
