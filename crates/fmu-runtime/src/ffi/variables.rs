//! The exported getters and setters of variables, fmi2Get* and fmi2Set* of
//! each type.

use super::{slice, slice_mut, with_instance};
use ::fmu_runtime::instance::Call;
use ::fmu_runtime::types::*;

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetReal, |api| {
        arrays_or_refuse!(
            api,
            Call::GetReal,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice_mut` refuses NULL and misaligned pointers.
            values = unsafe { slice_mut(value, nvr) }
        );
        api.get_real(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, Call::GetInteger, |api| {
        arrays_or_refuse!(
            api,
            Call::GetInteger,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice_mut` refuses NULL and misaligned pointers.
            values = unsafe { slice_mut(value, nvr) }
        );
        api.get_integer(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::GetBoolean, |api| {
        arrays_or_refuse!(
            api,
            Call::GetBoolean,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice_mut` refuses NULL and misaligned pointers.
            values = unsafe { slice_mut(value, nvr) }
        );
        api.get_boolean(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, Call::GetString, |api| {
        arrays_or_refuse!(
            api,
            Call::GetString,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice_mut` refuses NULL and misaligned pointers.
            _values = unsafe { slice_mut(value, nvr) }
        );
        api.get_string(vrs)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetReal, |api| {
        arrays_or_refuse!(
            api,
            Call::SetReal,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            values = unsafe { slice(value, nvr) }
        );
        api.set_real(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with_instance(c, Call::SetInteger, |api| {
        arrays_or_refuse!(
            api,
            Call::SetInteger,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            values = unsafe { slice(value, nvr) }
        );
        api.set_integer(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with_instance(c, Call::SetBoolean, |api| {
        arrays_or_refuse!(
            api,
            Call::SetBoolean,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            values = unsafe { slice(value, nvr) }
        );
        api.set_boolean(vrs, values)
    })
}

/// # Safety
/// `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with_instance(c, Call::SetString, |api| {
        arrays_or_refuse!(
            api,
            Call::SetString,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            _values = unsafe { slice(value, nvr) }
        );
        api.set_string(vrs)
    })
}
