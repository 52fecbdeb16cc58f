//! The exported FMI 2.0 C API (Co-Simulation and Model Exchange), and every `unsafe` block of an
//! FMU built with fmu-runtime: it turns raw C arguments into Rust values
//! (refusing NULL, misaligned or foreign pointers), catches every panic, and
//! forwards to the instance (`fmu_runtime::instance`), which owns all of FMI's
//! rules.
//!
//! fmu-runtime does not compile this module itself. The registry that
//! `fmu_runtime::codegen` generates for a model crate includes this file as a
//! child module of the module that defines `MODELS`, so the exported functions
//! find that crate's models as `super::MODELS` and the runtime depends on no
//! model. This file holds the pointer and string helpers, the instance behind
//! a component and the panic catching; each group of exported functions has a
//! file of its own.
#![allow(non_snake_case, non_upper_case_globals)]
#![allow(unsafe_code)]

use ::fmu_runtime::instance::{Api, Call, Status};
use ::fmu_runtime::types::*;
use std::any::Any;
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Refuses, from inside a [`with_instance`] body, every array argument that
/// cannot be read or written (`slice`, `slice_mut` gave `None`).
macro_rules! arrays_or_refuse {
    ($api:ident, $call:expr, $($binding:ident = $make:expr),+) => {
        $(
            let Some($binding) = ($make) else {
                return $api.refuse($call, concat!(stringify!($binding), " is NULL or misaligned while its length is > 0"));
            };
        )+
    };
}

mod logger;

// The groups of exported functions, in the order of FMI 2.0's chapters (the
// order of the generated header).
mod lifecycle;

mod variables;

mod fmu_states;

mod derivatives;

mod stepping;

mod model_exchange;

use super::MODELS;

/// Marks a live instance; cleared on free so a stale pointer is refused.
const LIVE: u64 = 0x4d52_5355_5350_454e;

struct Component {
    magic: u64,
    api: Box<dyn Api>,
}

fn to_c(status: Status) -> fmi2Status {
    match status {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Reads a C string argument; `None` for NULL.
///
/// # Safety
/// A non-NULL `ptr` must point to a NUL-terminated string, as FMI requires.
unsafe fn text<'a>(ptr: fmi2String) -> Option<std::borrow::Cow<'a, str>> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(ptr) }.to_string_lossy())
}

fn usable<T>(ptr: *const T, n: usize) -> bool {
    !ptr.is_null()
        && ptr.is_aligned()
        && n.checked_mul(size_of::<T>())
            .is_some_and(|b| b <= isize::MAX as usize)
}

/// An input array of `n` elements; `None` if it cannot be read.
///
/// # Safety
/// A usable `ptr` must point to `n` initialized elements, as FMI requires.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if !usable(ptr, n) {
        return None;
    }
    // SAFETY: non-NULL, aligned, size in range, and n elements by contract.
    Some(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// An output array of `n` elements; `None` if it cannot be written.
///
/// # Safety
/// A usable `ptr` must point to `n` writable elements, as FMI requires.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if !usable(ptr, n) {
        return None;
    }
    // SAFETY: non-NULL, aligned, size in range, and n writable elements by contract.
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Writes one value through an output pointer; false if it is unusable.
///
/// # Safety
/// A usable `ptr` must point to writable memory for one `T`.
unsafe fn put<T>(ptr: *mut T, value: T) -> bool {
    if !usable(ptr, 1) {
        return false;
    }
    // SAFETY: non-NULL and aligned, writable by contract.
    unsafe { ptr.write(value) };
    true
}

/// Runs `body` on the instance behind `c`, converting its status and turning
/// a panic into fmi2Error (never letting it unwind into the importer).
/// Inlined: it is the whole of each exported function but its arguments.
#[inline]
fn with_instance(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut dyn Api) -> Status,
) -> fmi2Status {
    if c.is_null() || !(c as *const Component).is_aligned() {
        return fmi2Status::fmi2Error;
    }
    let component = c as *mut Component;
    // SAFETY: a non-NULL fmi2Component is, by the FMI contract, a pointer that
    // fmi2Instantiate returned; reading the magic first (through the raw
    // pointer, without asserting the rest is a valid Component) refuses most
    // freed or foreign pointers before anything else is touched.
    if unsafe { (*component).magic } != LIVE {
        return fmi2Status::fmi2Error;
    }
    // SAFETY: the magic says this is a live instance from fmi2Instantiate.
    let component = unsafe { &mut *component };
    let api = component.api.as_mut();
    match catch_unwind(AssertUnwindSafe(|| body(&mut *api))) {
        Ok(status) => to_c(status),
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            catch_unwind(AssertUnwindSafe(|| api.panicked(call, &message)))
                .map(to_c)
                .unwrap_or(fmi2Status::fmi2Fatal)
        }
    }
}

fn handle_of(state: fmi2FMUstate) -> Option<usize> {
    (!state.is_null()).then_some(state as usize)
}
