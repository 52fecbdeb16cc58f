//! The calling sequences of FMI 2.0 Co-Simulation and Model Exchange: the
//! states an instance can be in, the functions that take an instance, which
//! interface each belongs to, and which is allowed in which state.

use crate::model::Interface;
use std::fmt;

/// The states of FMI 2.0 Co-Simulation (section 4.2.4) and Model Exchange
/// (section 3.2.3) that this synchronous implementation can be in;
/// `StepInProgress` and `StepCanceled` never occur. The codes (`as u8`) are
/// those of saved FMU states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

impl FmiState {
    pub(super) const ALL: [FmiState; 9] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepFailed,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
        FmiState::EventMode,
        FmiState::ContinuousTimeMode,
    ];
    const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    /// The state saved as `code` (`FmiState as u8`).
    pub(super) fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// Declares `Call` with each function's C name and the interface it belongs
/// to (`None`: both).
macro_rules! calls {
    ($($call:ident => $name:literal, $interface:expr;)+) => {
        /// Every FMI function that takes an instance.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Call {
            $($call,)+
        }

        impl Call {
            pub fn name(self) -> &'static str {
                match self {
                    $(Call::$call => $name,)+
                }
            }

            /// The one interface whose instances may call it, if not both.
            pub fn interface(self) -> Option<Interface> {
                match self {
                    $(Call::$call => $interface,)+
                }
            }
        }
    };
}

const CS: Option<Interface> = Some(Interface::CoSimulation);
const ME: Option<Interface> = Some(Interface::ModelExchange);

calls! {
    SetDebugLogging => "fmi2SetDebugLogging", None;
    FreeInstance => "fmi2FreeInstance", None;
    SetupExperiment => "fmi2SetupExperiment", None;
    EnterInitializationMode => "fmi2EnterInitializationMode", None;
    ExitInitializationMode => "fmi2ExitInitializationMode", None;
    Terminate => "fmi2Terminate", None;
    Reset => "fmi2Reset", None;
    GetReal => "fmi2GetReal", None;
    GetInteger => "fmi2GetInteger", None;
    GetBoolean => "fmi2GetBoolean", None;
    GetString => "fmi2GetString", None;
    SetReal => "fmi2SetReal", None;
    SetInteger => "fmi2SetInteger", None;
    SetBoolean => "fmi2SetBoolean", None;
    SetString => "fmi2SetString", None;
    GetFMUstate => "fmi2GetFMUstate", None;
    SetFMUstate => "fmi2SetFMUstate", None;
    FreeFMUstate => "fmi2FreeFMUstate", None;
    SerializedFMUstateSize => "fmi2SerializedFMUstateSize", None;
    SerializeFMUstate => "fmi2SerializeFMUstate", None;
    DeSerializeFMUstate => "fmi2DeSerializeFMUstate", None;
    GetDirectionalDerivative => "fmi2GetDirectionalDerivative", None;
    SetRealInputDerivatives => "fmi2SetRealInputDerivatives", CS;
    GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives", CS;
    DoStep => "fmi2DoStep", CS;
    CancelStep => "fmi2CancelStep", CS;
    GetStatus => "fmi2GetStatus", CS;
    GetRealStatus => "fmi2GetRealStatus", CS;
    GetIntegerStatus => "fmi2GetIntegerStatus", CS;
    GetBooleanStatus => "fmi2GetBooleanStatus", CS;
    GetStringStatus => "fmi2GetStringStatus", CS;
    EnterEventMode => "fmi2EnterEventMode", ME;
    NewDiscreteStates => "fmi2NewDiscreteStates", ME;
    EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode", ME;
    CompletedIntegratorStep => "fmi2CompletedIntegratorStep", ME;
    SetTime => "fmi2SetTime", ME;
    SetContinuousStates => "fmi2SetContinuousStates", ME;
    GetEventIndicators => "fmi2GetEventIndicators", ME;
    GetContinuousStates => "fmi2GetContinuousStates", ME;
    GetDerivatives => "fmi2GetDerivatives", ME;
    GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates", ME;
}

impl Call {
    /// The calling-sequence tables of FMI 2.0 section 4.2.4 (Co-Simulation)
    /// and 3.2.3 (Model Exchange) in one: the states of the two interfaces
    /// are disjoint but for Instantiated, InitializationMode, Terminated and
    /// Error, where both tables agree. Which variables a setter may set in
    /// which state is `Instance::check_settable`.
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
                        S::EventMode,
                        S::ContinuousTimeMode,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
            SetupExperiment | EnterInitializationMode => const { mask(&[S::Instantiated]) },
            ExitInitializationMode => const { mask(&[S::InitializationMode]) },
            Terminate => {
                const {
                    mask(&[
                        S::StepComplete,
                        S::StepFailed,
                        S::EventMode,
                        S::ContinuousTimeMode,
                    ])
                }
            }
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => {
                const {
                    mask(&[
                        S::InitializationMode,
                        S::StepComplete,
                        S::StepFailed,
                        S::EventMode,
                        S::ContinuousTimeMode,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
            // Only Reals may change in continuous-time mode (continuous
            // inputs); discrete ones change at events.
            SetReal => {
                const {
                    mask(&[
                        S::Instantiated,
                        S::InitializationMode,
                        S::StepComplete,
                        S::EventMode,
                        S::ContinuousTimeMode,
                    ])
                }
            }
            SetInteger | SetBoolean | SetString => {
                const {
                    mask(&[
                        S::Instantiated,
                        S::InitializationMode,
                        S::StepComplete,
                        S::EventMode,
                    ])
                }
            }
            SetRealInputDerivatives => {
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
            EnterEventMode | SetTime => const { mask(&[S::EventMode, S::ContinuousTimeMode]) },
            NewDiscreteStates | EnterContinuousTimeMode => const { mask(&[S::EventMode]) },
            CompletedIntegratorStep | SetContinuousStates => {
                const { mask(&[S::ContinuousTimeMode]) }
            }
            GetEventIndicators | GetContinuousStates => {
                const {
                    mask(&[
                        S::InitializationMode,
                        S::EventMode,
                        S::ContinuousTimeMode,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
            GetDerivatives => {
                const { mask(&[S::EventMode, S::ContinuousTimeMode, S::Terminated, S::Error]) }
            }
            GetNominalsOfContinuousStates => {
                const {
                    mask(&[
                        S::Instantiated,
                        S::EventMode,
                        S::ContinuousTimeMode,
                        S::Terminated,
                        S::Error,
                    ])
                }
            }
        };
        states & state.bit() != 0
    }
}

/// The set of `states` as a bit mask, one bit per state, computed at compile
/// time for each row of the table.
const fn mask(states: &[FmiState]) -> u16 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i].bit();
        i += 1;
    }
    bits
}
