//! The exported functions of Co-Simulation stepping: fmi2DoStep,
//! fmi2CancelStep and the five status queries.

use super::{put, usable, with_instance};
use ::fmu_runtime::instance::{Call, Status, StatusKind, StatusValue};
use ::fmu_runtime::types::*;

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::DoStep, |api| {
        api.do_step(
            currentCommunicationPoint,
            communicationStepSize,
            noSetFMUStatePriorToCurrentPoint != fmi2False,
        )
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::CancelStep, |api| api.cancel_step())
}

fn status_kind(kind: fmi2StatusKind) -> Option<StatusKind> {
    match kind {
        fmi2DoStepStatus => Some(StatusKind::DoStepStatus),
        fmi2PendingStatus => Some(StatusKind::PendingStatus),
        fmi2LastSuccessfulTime => Some(StatusKind::LastSuccessfulTime),
        fmi2Terminated => Some(StatusKind::Terminated),
        _ => None,
    }
}

/// Shared body of the five status queries: checks the output pointer, asks the
/// instance, and writes the answer with `write`.
fn query_status<T>(
    c: fmi2Component,
    call: Call,
    kind: fmi2StatusKind,
    value: *mut T,
    write: impl FnOnce(*mut T, StatusValue) -> bool,
) -> fmi2Status {
    with_instance(c, call, |api| {
        if !usable(value, 1) {
            return api.refuse(call, "value is NULL or misaligned");
        }
        match api.get_status(call, status_kind(kind)) {
            Ok(answer) if write(value, answer) => Status::Ok,
            Ok(_) => api.refuse(call, "the status has another type"),
            Err(status) => status,
        }
    })
}

/// # Safety
/// `value` points to a writable fmi2Status.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    query_status(c, Call::GetStatus, s, value, |_, _| false)
}

/// # Safety
/// `value` points to a writable fmi2Real.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    query_status(c, Call::GetRealStatus, s, value, |p, answer| match answer {
        // SAFETY: query_status checked the pointer is usable.
        StatusValue::Real(x) => unsafe { put(p, x) },
        _ => false,
    })
}

/// # Safety
/// `value` points to a writable fmi2Integer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    query_status(c, Call::GetIntegerStatus, s, value, |_, _| false)
}

/// # Safety
/// `value` points to a writable fmi2Boolean.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    query_status(
        c,
        Call::GetBooleanStatus,
        s,
        value,
        |p, answer| match answer {
            // SAFETY: query_status checked the pointer is usable.
            StatusValue::Boolean(b) => unsafe { put(p, if b { fmi2True } else { fmi2False }) },
            _ => false,
        },
    )
}

/// # Safety
/// `value` points to a writable fmi2String.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    query_status(c, Call::GetStringStatus, s, value, |_, _| false)
}
