//! Rows of the calling-sequence table (FMI 2.0 sections 3.2.3 and 4.2.4) and
//! the interface each function belongs to.

use crate::instance::{Call, FmiState};
use crate::model::Interface;

#[test]
fn co_simulation_rows() {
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
        S::EventMode,
        S::ContinuousTimeMode,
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

#[test]
fn model_exchange_rows() {
    use Call::*;
    use FmiState as S;
    let allowed = |call: Call| -> Vec<FmiState> {
        FmiState::ALL
            .into_iter()
            .filter(|&s| call.allowed_in(s))
            .collect()
    };
    assert_eq!(
        allowed(EnterEventMode),
        [S::EventMode, S::ContinuousTimeMode]
    );
    assert_eq!(allowed(SetTime), [S::EventMode, S::ContinuousTimeMode]);
    assert_eq!(allowed(NewDiscreteStates), [S::EventMode]);
    assert_eq!(allowed(EnterContinuousTimeMode), [S::EventMode]);
    assert_eq!(allowed(CompletedIntegratorStep), [S::ContinuousTimeMode]);
    assert_eq!(allowed(SetContinuousStates), [S::ContinuousTimeMode]);
    let getters = [
        S::InitializationMode,
        S::Terminated,
        S::Error,
        S::EventMode,
        S::ContinuousTimeMode,
    ];
    assert_eq!(allowed(GetEventIndicators), getters);
    assert_eq!(allowed(GetContinuousStates), getters);
    assert_eq!(allowed(GetDerivatives), getters[1..]);
    assert_eq!(
        allowed(GetNominalsOfContinuousStates),
        [
            S::Instantiated,
            S::Terminated,
            S::Error,
            S::EventMode,
            S::ContinuousTimeMode
        ]
    );
    for call in [Terminate, GetReal, SetReal, GetFMUstate, Reset] {
        assert!(call.allowed_in(S::EventMode), "{call:?}");
        assert!(call.allowed_in(S::ContinuousTimeMode), "{call:?}");
    }
    assert!(!ExitInitializationMode.allowed_in(S::EventMode));
}

#[test]
fn each_function_belongs_to_its_interface() {
    use Call::*;
    for call in [
        DoStep,
        CancelStep,
        GetStatus,
        GetRealStatus,
        SetRealInputDerivatives,
        GetRealOutputDerivatives,
    ] {
        assert_eq!(call.interface(), Some(Interface::CoSimulation), "{call:?}");
    }
    for call in [
        EnterEventMode,
        NewDiscreteStates,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetEventIndicators,
        GetContinuousStates,
        GetDerivatives,
        GetNominalsOfContinuousStates,
    ] {
        assert_eq!(call.interface(), Some(Interface::ModelExchange), "{call:?}");
        assert!(call.name().starts_with("fmi2") && call.name()[4..] == format!("{call:?}"));
    }
    for call in [
        GetReal,
        SetReal,
        Terminate,
        Reset,
        GetFMUstate,
        GetDirectionalDerivative,
    ] {
        assert_eq!(call.interface(), None, "{call:?}");
    }
}
