//! The reference model of the FMI 2.0 Model Exchange calling sequence, from
//! the standard alone (section 3.2.3, its state machine and the table of
//! which function may be called in which state, with the table's notes on
//! which variables fmi2Set* may set; section 2.1.3: an fmi2Error leaves the
//! instance in the Error state, which fmi2Reset, fmi2SetFMUstate and
//! fmi2FreeInstance leave). It knows nothing of the runtime's own table.
//!
//! The machine: fmi2Instantiate -> Instantiated; fmi2EnterInitializationMode
//! -> InitializationMode; fmi2ExitInitializationMode -> EventMode;
//! fmi2EnterContinuousTimeMode (from EventMode) -> ContinuousTimeMode;
//! fmi2EnterEventMode (from ContinuousTimeMode or EventMode) -> EventMode;
//! fmi2Terminate (from either mode) -> Terminated; fmi2Reset -> Instantiated.
//! No call here reaches Fatal.
#![allow(dead_code)]

use super::me_description::{Kind, Var};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeState {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

use MeState::*;

pub const ALL_STATES: [MeState; 6] = [
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];

/// The Co-Simulation functions, which a Model Exchange instance refuses in
/// every state.
pub const CS_ONLY: [&str; 9] = [
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The table of section 3.2.3, the rows of the functions that take an
/// instance of Model Exchange.
pub fn allowed(function: &str, s: MeState) -> bool {
    let states: &[MeState] = match function {
        "fmi2SetDebugLogging"
        | "fmi2Reset"
        | "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => &ALL_STATES,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" => &[EventMode, ContinuousTimeMode],
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        "fmi2SetReal" => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
        ],
        // Discrete variables change at events only.
        "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
            &[Instantiated, InitializationMode, EventMode]
        }
        "fmi2EnterEventMode" => &[EventMode, ContinuousTimeMode],
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => &[EventMode],
        "fmi2CompletedIntegratorStep" | "fmi2SetContinuousStates" => &[ContinuousTimeMode],
        "fmi2SetTime" => &[EventMode, ContinuousTimeMode],
        "fmi2GetEventIndicators" | "fmi2GetContinuousStates" => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        "fmi2GetDerivatives" => &[EventMode, ContinuousTimeMode, Terminated, Error],
        "fmi2GetNominalsOfContinuousStates" => &[
            Instantiated,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        f if CS_ONLY.contains(&f) => &[],
        other => panic!("no row for {other}"),
    };
    states.contains(&s)
}

/// The notes of the table on fmi2SetReal (1, 3, 4, 5) and on the setters of
/// discrete types (1, 3, 5): which variables may be set in which state.
pub fn settable(v: &Var, s: MeState) -> bool {
    let constant = v.variability == "constant";
    let input = v.causality == "input";
    let initial = v.initial.as_deref();
    match s {
        // 1: variability != constant with initial exact or approx (and the
        // inputs, whose start values these are).
        Instantiated => !constant && (input || matches!(initial, Some("exact" | "approx"))),
        // 3: variability != constant with initial exact, or an input.
        InitializationMode => !constant && (input || initial == Some("exact")),
        // 4: continuous-time inputs.
        ContinuousTimeMode => v.kind == Kind::Real && input && v.variability == "continuous",
        // 5: inputs and tunable parameters.
        EventMode => input || (v.causality == "parameter" && v.variability == "tunable"),
        Terminated | Error => false,
    }
}

/// The state a call that returned fmi2OK leaves the instance in, where it
/// changes the state.
pub fn next_state(function: &str) -> Option<MeState> {
    match function {
        "fmi2EnterInitializationMode" => Some(InitializationMode),
        "fmi2ExitInitializationMode" | "fmi2EnterEventMode" => Some(EventMode),
        "fmi2EnterContinuousTimeMode" => Some(ContinuousTimeMode),
        "fmi2Terminate" => Some(Terminated),
        "fmi2Reset" => Some(Instantiated),
        _ => None,
    }
}
