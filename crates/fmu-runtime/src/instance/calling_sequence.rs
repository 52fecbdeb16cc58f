//! The calling sequence of FMI 2.0 Co-Simulation: the states an instance can
//! be in, the functions that take an instance, and which is allowed in which.

use std::fmt;

/// The states of FMI 2.0 Co-Simulation (section 4.2.4) that this synchronous
/// implementation can be in; `StepInProgress` and `StepCanceled` never occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl FmiState {
    pub(super) const ALL: [FmiState; 7] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepFailed,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];
    const fn bit(self) -> u8 {
        1 << (self as u8)
    }
    /// The state saved as `code` (`FmiState as u8`).
    pub(super) fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "InitializationMode",
            FmiState::StepComplete => "StepComplete",
            FmiState::StepFailed => "StepFailed",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
            FmiState::Fatal => "Fatal",
        };
        f.write_str(name)
    }
}

/// Every FMI function that takes an instance, with the states it is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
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

impl Call {
    pub fn name(self) -> &'static str {
        use Call::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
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

    /// The calling-sequence table of FMI 2.0 section 4.2.4 (Co-Simulation).
    pub fn allowed_in(self, state: FmiState) -> bool {
        use Call::*;
        use FmiState as S;
        let states = match self {
            SetDebugLogging
            | FreeInstance
            | Reset
            | GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => {
                const {
                    mask(&[
                        S::Instantiated,
                        S::InitializationMode,
                        S::StepComplete,
                        S::StepFailed,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
            SetupExperiment | EnterInitializationMode => const { mask(&[S::Instantiated]) },
            ExitInitializationMode => const { mask(&[S::InitializationMode]) },
            Terminate => const { mask(&[S::StepComplete, S::StepFailed]) },
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => {
                const {
                    mask(&[
                        S::InitializationMode,
                        S::StepComplete,
                        S::StepFailed,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                const { mask(&[S::Instantiated, S::InitializationMode, S::StepComplete]) }
            }
            GetRealOutputDerivatives => {
                const { mask(&[S::StepComplete, S::StepFailed, S::Terminated, S::Error]) }
            }
            DoStep => const { mask(&[S::StepComplete]) },
            // Only while a step is in progress, which never happens here.
            CancelStep => const { mask(&[]) },
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                const { mask(&[S::StepComplete, S::StepFailed, S::Terminated]) }
            }
        };
        states & state.bit() != 0
    }
}

/// The set of `states` as a bit mask, one bit per state, computed at compile
/// time for each row of the table.
const fn mask(states: &[FmiState]) -> u8 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i].bit();
        i += 1;
    }
    bits
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calling_sequence_table() {
        use Call::*;
        use FmiState as S;
        assert!(DoStep.allowed_in(S::StepComplete));
        for s in [
            S::Instantiated,
            S::InitializationMode,
            S::StepFailed,
            S::Terminated,
            S::Error,
            S::Fatal,
        ] {
            assert!(!DoStep.allowed_in(s), "{s}");
        }
        assert!(GetReal.allowed_in(S::Error) && !GetReal.allowed_in(S::Instantiated));
        assert!(SetReal.allowed_in(S::Instantiated) && !SetReal.allowed_in(S::Terminated));
        assert!(Reset.allowed_in(S::Error) && !Reset.allowed_in(S::Fatal));
        for s in FmiState::ALL {
            assert!(!CancelStep.allowed_in(s));
        }
    }
}
