//! The exported functions of Model Exchange: the mode switches, the event
//! update with its fmi2EventInfo, the completed integrator step, and the time,
//! states, derivatives, event indicators and nominals as arrays.

use super::{put, slice, slice_mut, usable, with_instance};
use ::fmu_runtime::instance::{Call, Status};
use ::fmu_runtime::types::*;

fn boolean(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::EnterEventMode, |api| api.enter_event_mode())
}

/// # Safety
/// `fmi2eventInfo` points to a writable fmi2EventInfo.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    fmi2eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    with_instance(c, Call::NewDiscreteStates, |api| {
        if !usable(fmi2eventInfo, 1) {
            return api.refuse(
                Call::NewDiscreteStates,
                "fmi2eventInfo is NULL or misaligned",
            );
        }
        match api.new_discrete_states() {
            Ok(update) => {
                let info = fmi2EventInfo {
                    newDiscreteStatesNeeded: boolean(update.again),
                    terminateSimulation: fmi2False,
                    nominalsOfContinuousStatesChanged: boolean(update.nominals_changed),
                    valuesOfContinuousStatesChanged: boolean(update.continuous_states_changed),
                    nextEventTimeDefined: boolean(update.next_event_time.is_some()),
                    nextEventTime: update.next_event_time.unwrap_or(0.0),
                };
                // SAFETY: checked usable above; FMI requires it to be writable.
                unsafe { put(fmi2eventInfo, info) };
                Status::Ok
            }
            Err(status) => status,
        }
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::EnterContinuousTimeMode, |api| {
        api.enter_continuous_time_mode()
    })
}

/// # Safety
/// `enterEventMode` and `terminateSimulation` point to writable fmi2Booleans.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::CompletedIntegratorStep, |api| {
        if !usable(enterEventMode, 1) || !usable(terminateSimulation, 1) {
            return api.refuse(
                Call::CompletedIntegratorStep,
                "enterEventMode or terminateSimulation is NULL or misaligned",
            );
        }
        match api.completed_integrator_step(noSetFMUStatePriorToCurrentPoint != fmi2False) {
            Ok(enter) => {
                // SAFETY: both checked usable above; FMI requires them to be writable.
                unsafe {
                    put(enterEventMode, boolean(enter));
                    put(terminateSimulation, fmi2False);
                }
                Status::Ok
            }
            Err(status) => status,
        }
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    with_instance(c, Call::SetTime, |api| api.set_time(time))
}

/// # Safety
/// `x` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, Call::SetContinuousStates, |api| {
        arrays_or_refuse!(
            api,
            Call::SetContinuousStates,
            // SAFETY: FMI requires `x` to hold `nx` elements; `slice` refuses NULL and misaligned pointers.
            states = unsafe { slice(x, nx) }
        );
        api.set_continuous_states(states)
    })
}

/// # Safety
/// `derivatives` holds `nx` writable elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetDerivatives, |api| {
        arrays_or_refuse!(
            api,
            Call::GetDerivatives,
            // SAFETY: FMI requires `derivatives` to hold `nx` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(derivatives, nx) }
        );
        api.get_derivatives(out)
    })
}

/// # Safety
/// `eventIndicators` holds `ni` writable elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    with_instance(c, Call::GetEventIndicators, |api| {
        arrays_or_refuse!(
            api,
            Call::GetEventIndicators,
            // SAFETY: FMI requires `eventIndicators` to hold `ni` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(eventIndicators, ni) }
        );
        api.get_event_indicators(out)
    })
}

/// # Safety
/// `x` holds `nx` writable elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetContinuousStates, |api| {
        arrays_or_refuse!(
            api,
            Call::GetContinuousStates,
            // SAFETY: FMI requires `x` to hold `nx` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(x, nx) }
        );
        api.get_continuous_states(out)
    })
}

/// # Safety
/// `x_nominal` holds `nx` writable elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, Call::GetNominalsOfContinuousStates, |api| {
        arrays_or_refuse!(
            api,
            Call::GetNominalsOfContinuousStates,
            // SAFETY: FMI requires `x_nominal` to hold `nx` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(x_nominal, nx) }
        );
        api.get_nominals_of_continuous_states(out)
    })
}
