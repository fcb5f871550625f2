//! The FMI 2.0 Co-Simulation call-sequence state machine (FMI 2.0.4,
//! section 4.2.4) and the one table of the states each function may be
//! called in.

use std::fmt;

use crate::model::Phase;

/// The states of a co-simulation slave the layer tracks. `StepInProgress`
/// is absent: fmi2DoStep never returns fmi2Pending.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum LayerState {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
}

impl LayerState {
    pub const fn bit(self) -> u16 {
        1 << (self as u8)
    }

    /// The code stored in a serialized FMU state.
    pub const fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<LayerState> {
        use LayerState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }

    /// The phase of a state of normal operation; `None` for StepFailed,
    /// StepCanceled, Error and Fatal, which keep the phase they left.
    pub fn phase(self) -> Option<Phase> {
        match self {
            LayerState::Instantiated => Some(Phase::Instantiated),
            LayerState::InitializationMode => Some(Phase::InitializationMode),
            LayerState::StepComplete => Some(Phase::StepComplete),
            LayerState::Terminated => Some(Phase::Terminated),
            _ => None,
        }
    }
}

impl fmt::Display for LayerState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

pub(crate) fn phase_code(p: Phase) -> u8 {
    match p {
        Phase::Instantiated => 1,
        Phase::InitializationMode => 2,
        Phase::StepComplete => 3,
        Phase::Terminated => 4,
    }
}

pub(crate) fn phase_from_code(code: u8) -> Option<Phase> {
    [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::Terminated,
    ]
    .into_iter()
    .find(|p| phase_code(*p) == code)
}

/// Every FMI 2.0 common and co-simulation function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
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

impl Func {
    /// Every FMI 2.0 common and co-simulation function, in the order of
    /// the standard's header.
    pub const ALL: [Func; 34] = [
        Func::GetTypesPlatform,
        Func::GetVersion,
        Func::SetDebugLogging,
        Func::Instantiate,
        Func::FreeInstance,
        Func::SetupExperiment,
        Func::EnterInitializationMode,
        Func::ExitInitializationMode,
        Func::Terminate,
        Func::Reset,
        Func::GetReal,
        Func::GetInteger,
        Func::GetBoolean,
        Func::GetString,
        Func::SetReal,
        Func::SetInteger,
        Func::SetBoolean,
        Func::SetString,
        Func::GetFMUstate,
        Func::SetFMUstate,
        Func::FreeFMUstate,
        Func::SerializedFMUstateSize,
        Func::SerializeFMUstate,
        Func::DeSerializeFMUstate,
        Func::GetDirectionalDerivative,
        Func::SetRealInputDerivatives,
        Func::GetRealOutputDerivatives,
        Func::DoStep,
        Func::CancelStep,
        Func::GetStatus,
        Func::GetRealStatus,
        Func::GetIntegerStatus,
        Func::GetBooleanStatus,
        Func::GetStringStatus,
    ];
}

const INSTANTIATED: u16 = LayerState::Instantiated.bit();
const INIT: u16 = LayerState::InitializationMode.bit();
const STEP_COMPLETE: u16 = LayerState::StepComplete.bit();
const STEP_FAILED: u16 = LayerState::StepFailed.bit();
const STEP_CANCELED: u16 = LayerState::StepCanceled.bit();
const TERMINATED: u16 = LayerState::Terminated.bit();
const ERROR: u16 = LayerState::Error.bit();
const FATAL: u16 = LayerState::Fatal.bit();

/// Every state but Fatal.
const ALIVE: u16 =
    INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
/// The states in which values can be read (and the FMU is not Instantiated).
const READABLE: u16 = INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;

impl Func {
    /// The C name, for messages.
    pub const fn name(self) -> &'static str {
        use Func::*;
        match self {
            GetTypesPlatform => "fmi2GetTypesPlatform",
            GetVersion => "fmi2GetVersion",
            SetDebugLogging => "fmi2SetDebugLogging",
            Instantiate => "fmi2Instantiate",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            GetReal => "fmi2GetReal",
            GetInteger => "fmi2GetInteger",
            GetBoolean => "fmi2GetBoolean",
            GetString => "fmi2GetString",
            SetReal => "fmi2SetReal",
            SetInteger => "fmi2SetInteger",
            SetBoolean => "fmi2SetBoolean",
            SetString => "fmi2SetString",
            GetFMUstate => "fmi2GetFMUstate",
            SetFMUstate => "fmi2SetFMUstate",
            FreeFMUstate => "fmi2FreeFMUstate",
            SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            SerializeFMUstate => "fmi2SerializeFMUstate",
            DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the function may be called: the table of FMI
    /// 2.0.4 section 4.2.4 for co-simulation, as in the Reference FMUs,
    /// except that fmi2FreeInstance and fmi2FreeFMUstate are also allowed in
    /// Fatal (the only way to release the memory).
    pub const fn allowed(self) -> u16 {
        use Func::*;
        match self {
            // No instance; listed for completeness.
            GetTypesPlatform | GetVersion | Instantiate => ALIVE | FATAL,
            FreeInstance => ALIVE | FATAL,
            SetDebugLogging => ALIVE,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP_COMPLETE | STEP_FAILED,
            Reset => ALIVE,
            GetReal | GetInteger | GetBoolean | GetString => READABLE,
            // Which variables may be set in which phase (causality,
            // variability) is the model's check, with the Phase it is given.
            SetReal | SetInteger | SetBoolean | SetString => INSTANTIATED | INIT | STEP_COMPLETE,
            GetFMUstate | SetFMUstate => ALIVE,
            // Releasing memory is allowed in every state, as fmi2FreeInstance.
            FreeFMUstate => ALIVE | FATAL,
            SerializedFMUstateSize | SerializeFMUstate | DeSerializeFMUstate => ALIVE,
            GetDirectionalDerivative => READABLE,
            SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            GetRealOutputDerivatives => {
                STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR
            }
            DoStep => STEP_COMPLETE,
            // Only legal while a step is in progress, which never happens.
            CancelStep => 0,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                STEP_COMPLETE | STEP_FAILED | TERMINATED
            }
        }
    }

    pub const fn allows(self, state: LayerState) -> bool {
        self.allowed() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fatal_allows_only_freeing() {
        use Func::*;
        // GetTypesPlatform, GetVersion and Instantiate take no instance.
        let all = Func::ALL
            .into_iter()
            .filter(|f| !matches!(f, GetTypesPlatform | GetVersion | Instantiate));
        for f in all {
            assert_eq!(
                f.allows(LayerState::Fatal),
                matches!(f, FreeInstance | FreeFMUstate),
                "{}",
                f.name()
            );
        }
    }

    #[test]
    fn error_state_allows_what_the_standard_lists() {
        use Func::*;
        for f in [
            GetReal,
            GetString,
            GetFMUstate,
            SetFMUstate,
            FreeFMUstate,
            SerializeFMUstate,
            DeSerializeFMUstate,
            Reset,
            FreeInstance,
            SetDebugLogging,
        ] {
            assert!(f.allows(LayerState::Error), "{}", f.name());
        }
        for f in [
            DoStep,
            SetReal,
            SetInteger,
            Terminate,
            ExitInitializationMode,
            GetStatus,
        ] {
            assert!(!f.allows(LayerState::Error), "{}", f.name());
        }
    }

    #[test]
    fn codes_round_trip() {
        for code in 1..=8 {
            assert_eq!(LayerState::from_code(code).unwrap().code(), code);
        }
        assert!(LayerState::from_code(0).is_none());
        assert!(LayerState::from_code(9).is_none());
        for code in 1..=4 {
            assert_eq!(phase_code(phase_from_code(code).unwrap()), code);
        }
        assert!(phase_from_code(5).is_none());
    }
}
