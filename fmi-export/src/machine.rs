//! The state machines of FMI 2.0, co-simulation (§4.2.4, Fig. 10) and Model Exchange
//! (§3.2.3, Fig. 6): which function may be called in which state. One bit per state, one
//! mask per function; an instance is in the states of its own interface only, so a function
//! of the other interface is refused by the same masks.

/// The states of a co-simulation slave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
    /// Model Exchange: discrete states may change (after initialization, at events).
    EventMode = 1 << 9,
    /// Model Exchange: between events, relations frozen, the importer integrates.
    ContinuousTimeMode = 1 << 10,
}

impl Phase {
    /// The code stored in a serialized FMU state.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The phase of a serialized code; `None` for codes no state can be saved in.
    pub fn from_code(code: u32) -> Option<Phase> {
        use Phase::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            EventMode,
            ContinuousTimeMode,
        ]
        .into_iter()
        .find(|p| p.code() == code)
    }

    /// The name FMI 3.0 uses (§3.2, §4.2: Step Mode, Step Discarded).
    pub fn name3(self) -> &'static str {
        match self {
            Phase::StepComplete => "Step Mode",
            Phase::StepFailed => "Step Discarded",
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "Initialization Mode",
            Phase::Terminated => "Terminated",
            Phase::EventMode => "Event Mode",
            Phase::ContinuousTimeMode => "Continuous-Time Mode",
            other => other.name(),
        }
    }

    /// The name the standard uses.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepInProgress => "stepInProgress",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
            Phase::EventMode => "eventMode",
            Phase::ContinuousTimeMode => "continuousTimeMode",
        }
    }
}

const I: u32 = Phase::Instantiated as u32;
const IM: u32 = Phase::InitializationMode as u32;
const SC: u32 = Phase::StepComplete as u32;
const SIP: u32 = Phase::StepInProgress as u32;
const SF: u32 = Phase::StepFailed as u32;
const SCL: u32 = Phase::StepCanceled as u32;
const T: u32 = Phase::Terminated as u32;
const E: u32 = Phase::Error as u32;
const EM: u32 = Phase::EventMode as u32;
const CTM: u32 = Phase::ContinuousTimeMode as u32;

/// The functions whose call is guarded, with the states that allow them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    FreeInstance,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
}

impl Call {
    /// The states in which the standard allows this call.
    pub fn allowed(self) -> u32 {
        match self {
            Call::SetDebugLogging => I | IM | EM | CTM | SC | SIP | SF | SCL | T | E,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => IM,
            Call::Terminate => EM | CTM | SC | SF,
            Call::Reset => I | IM | EM | CTM | SC | SF | SCL | T | E,
            // Freeing must always be possible, or a host could not release a broken instance.
            Call::FreeInstance => u32::MAX,
            Call::Get | Call::GetDirectionalDerivative => IM | EM | CTM | SC | SF | SCL | T | E,
            // Which variables may be set in which state: Instance::settable.
            Call::Set => I | IM | EM | CTM | SC,
            Call::SetRealInputDerivatives => I | IM | SC,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializeFmuState => I | IM | EM | CTM | SC | SF | SCL | T | E,
            Call::GetRealOutputDerivatives => SC | SF | SCL | T | E,
            Call::DoStep => SC,
            Call::CancelStep => SIP,
            Call::GetStatus => SC | SIP | SF | T,
            Call::SetTime => EM | CTM,
            Call::SetContinuousStates => CTM,
            Call::GetDerivatives => EM | CTM | T | E,
            Call::GetEventIndicators | Call::GetContinuousStates => IM | EM | CTM | T | E,
            Call::GetNominalsOfContinuousStates => I | EM | CTM | T | E,
            Call::EnterEventMode => EM | CTM,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EM,
            Call::CompletedIntegratorStep => CTM,
        }
    }

    /// True when `phase` allows this call.
    pub fn allowed_in(self, phase: Phase) -> bool {
        self.allowed() & phase as u32 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(Call::DoStep.allowed_in(Phase::StepComplete));
        for p in [
            Phase::Instantiated,
            Phase::InitializationMode,
            Phase::StepFailed,
            Phase::Terminated,
            Phase::Error,
        ] {
            assert!(!Call::DoStep.allowed_in(p), "doStep in {}", p.name());
        }
    }

    #[test]
    fn only_free_instance_in_fatal() {
        for c in [
            Call::Reset,
            Call::Get,
            Call::Set,
            Call::SetFmuState,
            Call::DoStep,
        ] {
            assert!(!c.allowed_in(Phase::Fatal));
        }
        assert!(Call::FreeInstance.allowed_in(Phase::Fatal));
    }

    #[test]
    fn error_state_allows_recovery_calls_only() {
        assert!(Call::Reset.allowed_in(Phase::Error));
        assert!(Call::SetFmuState.allowed_in(Phase::Error));
        assert!(Call::Get.allowed_in(Phase::Error));
        assert!(!Call::Set.allowed_in(Phase::Error));
        assert!(!Call::ExitInitializationMode.allowed_in(Phase::Error));
    }

    #[test]
    fn model_exchange_calls_follow_figure_6() {
        // States are set only between events; the event iteration only in event mode.
        assert!(Call::SetContinuousStates.allowed_in(Phase::ContinuousTimeMode));
        assert!(!Call::SetContinuousStates.allowed_in(Phase::EventMode));
        assert!(Call::NewDiscreteStates.allowed_in(Phase::EventMode));
        assert!(!Call::NewDiscreteStates.allowed_in(Phase::ContinuousTimeMode));
        assert!(!Call::CompletedIntegratorStep.allowed_in(Phase::EventMode));
        assert!(!Call::GetDerivatives.allowed_in(Phase::InitializationMode));
        assert!(Call::GetContinuousStates.allowed_in(Phase::InitializationMode));
        assert!(Call::GetNominalsOfContinuousStates.allowed_in(Phase::Instantiated));
        // No Model Exchange call in a co-simulation state, no step in a Model Exchange one.
        for c in [
            Call::SetTime,
            Call::SetContinuousStates,
            Call::GetDerivatives,
            Call::EnterEventMode,
            Call::NewDiscreteStates,
            Call::EnterContinuousTimeMode,
            Call::CompletedIntegratorStep,
        ] {
            assert!(!c.allowed_in(Phase::StepComplete), "{c:?} in stepComplete");
        }
        for p in [Phase::EventMode, Phase::ContinuousTimeMode] {
            assert!(!Call::DoStep.allowed_in(p));
            assert!(!Call::SetRealInputDerivatives.allowed_in(p));
            assert!(!Call::GetRealOutputDerivatives.allowed_in(p));
            assert!(!Call::GetStatus.allowed_in(p));
        }
    }

    #[test]
    fn codes_round_trip() {
        for p in [Phase::Instantiated, Phase::StepComplete, Phase::Error] {
            assert_eq!(Phase::from_code(p.code()), Some(p));
        }
        assert_eq!(Phase::from_code(Phase::Fatal.code()), None);
        assert_eq!(Phase::from_code(3), None);
    }
}
