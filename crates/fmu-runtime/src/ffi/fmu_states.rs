//! The exported functions of saved FMU states: get, set, free, and their
//! serialization.

use super::{handle_of, put, slice, slice_mut, usable, with_instance};
use ::fmu_runtime::instance::{Call, Status};
use ::fmu_runtime::types::*;

/// # Safety
/// `FMUstate` points to NULL or to a state this instance returned.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::GetFMUstate, |api| {
        if !usable(FMUstate, 1) {
            return api.refuse(Call::GetFMUstate, "FMUstate is NULL or misaligned");
        }
        // SAFETY: non-NULL and aligned; FMI requires it to point to a state handle.
        let existing = handle_of(unsafe { FMUstate.read() });
        match api.get_fmu_state(existing) {
            Ok(handle) => {
                // SAFETY: checked usable above.
                unsafe { FMUstate.write(handle as fmi2FMUstate) };
                Status::Ok
            }
            Err(status) => status,
        }
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    with_instance(c, Call::SetFMUstate, |api| match handle_of(FMUstate) {
        Some(handle) => api.set_fmu_state(handle),
        None => api.refuse(Call::SetFMUstate, "FMUstate is NULL"),
    })
}

/// # Safety
/// `FMUstate` is NULL or points to NULL or to a state this instance returned.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::FreeFMUstate, |api| {
        if FMUstate.is_null() {
            return api.free_fmu_state(None);
        }
        if !usable(FMUstate, 1) {
            return api.refuse(Call::FreeFMUstate, "FMUstate is misaligned");
        }
        // SAFETY: non-NULL and aligned; FMI requires it to point to a state handle.
        let handle = handle_of(unsafe { FMUstate.read() });
        let status = api.free_fmu_state(handle);
        if status == Status::Ok {
            // SAFETY: as above.
            unsafe { FMUstate.write(std::ptr::null_mut()) };
        }
        status
    })
}

/// # Safety
/// `size` points to a writable size_t.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, Call::SerializedFMUstateSize, |api| {
        if !usable(size, 1) {
            return api.refuse(Call::SerializedFMUstateSize, "size is NULL or misaligned");
        }
        let Some(handle) = handle_of(FMUstate) else {
            return api.refuse(Call::SerializedFMUstateSize, "FMUstate is NULL");
        };
        match api.serialized_fmu_state_size(handle) {
            Ok(n) => {
                // SAFETY: checked usable above.
                unsafe { put(size, n) };
                Status::Ok
            }
            Err(status) => status,
        }
    })
}

/// # Safety
/// `serializedState` holds `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, Call::SerializeFMUstate, |api| {
        let Some(handle) = handle_of(FMUstate) else {
            return api.refuse(Call::SerializeFMUstate, "FMUstate is NULL");
        };
        // SAFETY: FMI requires serializedState to hold size bytes.
        arrays_or_refuse!(
            api,
            Call::SerializeFMUstate,
            // SAFETY: FMI requires `serializedState` to hold `size` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(serializedState as *mut u8, size) }
        );
        api.serialize_fmu_state(handle, out)
    })
}

/// # Safety
/// `serializedState` holds `size` bytes; `FMUstate` points to NULL or to a
/// state this instance returned.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, Call::DeSerializeFMUstate, |api| {
        if !usable(FMUstate, 1) {
            return api.refuse(Call::DeSerializeFMUstate, "FMUstate is NULL or misaligned");
        }
        // SAFETY: FMI requires serializedState to hold size bytes.
        arrays_or_refuse!(
            api,
            Call::DeSerializeFMUstate,
            // SAFETY: FMI requires `serializedState` to hold `size` elements; `slice` refuses NULL and misaligned pointers.
            bytes = unsafe { slice(serializedState as *const u8, size) }
        );
        // SAFETY: checked usable above.
        let existing = handle_of(unsafe { FMUstate.read() });
        match api.deserialize_fmu_state(bytes, existing) {
            Ok(handle) => {
                // SAFETY: checked usable above.
                unsafe { FMUstate.write(handle as fmi2FMUstate) };
                Status::Ok
            }
            Err(status) => status,
        }
    })
}
