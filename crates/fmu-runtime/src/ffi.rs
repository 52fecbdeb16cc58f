//! The exported FMI 2.0 Co-Simulation C API, and every `unsafe` block of an
//! FMU built with fmu-runtime: it turns raw C arguments into Rust values
//! (refusing NULL, misaligned or foreign pointers), catches every panic, and
//! forwards to the instance (`fmu_runtime::instance`), which owns all of FMI's
//! rules.
//!
//! fmu-runtime does not compile this file itself. The registry that
//! `fmu_runtime::codegen` generates for a model crate includes it as a child
//! module of the module that defines `MODELS`, so the exported functions find
//! that crate's models as `super::MODELS` and the runtime depends on no model.
#![allow(non_snake_case, non_upper_case_globals)]
#![allow(unsafe_code)]

use ::fmu_runtime::instance::{Api, Call, LogSink, Status, StatusKind, StatusValue};
use ::fmu_runtime::registry::find;
use ::fmu_runtime::types::*;
use ::fmu_runtime::uri::resource_directory;
use std::any::Any;
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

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

/// The environment's logger, owned by one instance.
struct CLogger {
    logger: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

// SAFETY: the logger and its environment pointer belong to the importer, which
// by FMI 2.0 calls an instance from one thread at a time; the pointer is only
// passed back to the importer's own callback, never dereferenced here.
unsafe impl Send for CLogger {}

fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).expect("NUL bytes were replaced")
}

impl CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: the callback was supplied non-NULL by the importer for this
        // instance; all string arguments are valid NUL-terminated strings that
        // outlive the call. The message is passed as the argument of a "%s"
        // format, so a '%' in it is never read as a directive.
        unsafe {
            (self.logger)(
                self.environment,
                self.instance_name.as_ptr(),
                to_c(status),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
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

// ---- functions that need no instance ----------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

// ---- creation and destruction -----------------------------------------------

/// # Safety
/// Arguments as FMI 2.0 specifies: NUL-terminated strings or NULL, and a
/// callback struct that outlives the instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = visible;
    let created = catch_unwind(AssertUnwindSafe(|| {
        if !usable(functions, 1) {
            return None;
        }
        // SAFETY: non-NULL and aligned; FMI requires it to point to the callbacks.
        let functions = unsafe { &*functions };
        let logger = functions.logger?;
        // SAFETY: instanceName is NULL or NUL-terminated (FMI contract).
        let name = unsafe { text(instanceName) };
        let log = CLogger {
            logger,
            environment: functions.componentEnvironment,
            instance_name: c_string(name.as_deref().unwrap_or("")),
        };
        let refuse = |why: &str| {
            log.log(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {why}"),
            );
            None
        };
        let Some(name) = name else {
            return refuse("instanceName is NULL");
        };
        if functions.allocateMemory.is_none() || functions.freeMemory.is_none() {
            return refuse("allocateMemory and freeMemory must not be NULL");
        }
        if fmuType != fmi2CoSimulation {
            return refuse(&format!(
                "fmuType {fmuType} requested, but this FMU implements only Co-Simulation ({fmi2CoSimulation})"
            ));
        }
        // SAFETY: fmuGUID is NULL or NUL-terminated (FMI contract).
        let Some(guid) = (unsafe { text(fmuGUID) }) else {
            return refuse("fmuGUID is NULL");
        };
        // SAFETY: fmuResourceLocation is NULL or NUL-terminated (FMI contract).
        let resources = unsafe { text(fmuResourceLocation) };
        let models = super::MODELS;
        let Some(model) = find(models, &guid) else {
            let known: Vec<String> = models
                .iter()
                .map(|m| format!("{} {}", m.info.model_identifier, m.info.guid))
                .collect();
            return refuse(&format!(
                "GUID {guid} matches none of this binary's FMUs ({})",
                known.join(", ")
            ));
        };
        if let Some(uri) = &resources {
            if resource_directory(uri).is_none() {
                log.log(
                    Status::Warning,
                    "logStatusWarning",
                    &format!("fmi2Instantiate: fmuResourceLocation {uri:?} is not a file URI; it is not needed and ignored"),
                );
            }
        }
        let sink: LogSink =
            Box::new(move |status, category, message| log.log(status, category, message));
        let api = (model.new_instance)(&name, loggingOn != fmi2False, sink);
        Some(Box::new(Component { magic: LIVE, api }))
    }));
    match created {
        Ok(Some(component)) => Box::into_raw(component) as fmi2Component,
        _ => std::ptr::null_mut(),
    }
}

/// # Safety
/// `c` is NULL or an instance from fmi2Instantiate, not used after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() || !(c as *const Component).is_aligned() {
        return;
    }
    let component = c as *mut Component;
    // SAFETY: non-NULL and aligned; by the FMI contract it came from
    // fmi2Instantiate. The magic check refuses a second free.
    if unsafe { (*component).magic } != LIVE {
        return;
    }
    // SAFETY: as above; the instance is live, so it was created by
    // Box::into_raw and ownership returns to us here exactly once.
    let mut owned = unsafe { Box::from_raw(component) };
    owned.magic = 0;
    let _ = catch_unwind(AssertUnwindSafe(move || drop(owned)));
}

// ---- logging, experiment, initialization ------------------------------------

/// # Safety
/// `categories` holds `nCategories` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, Call::SetDebugLogging, |api| {
        // SAFETY: FMI requires categories to hold nCategories strings.
        let Some(raw) = (unsafe { slice(categories, nCategories) }) else {
            return api.refuse(
                Call::SetDebugLogging,
                "categories is NULL with nCategories > 0",
            );
        };
        let mut names = Vec::with_capacity(raw.len());
        for &p in raw {
            // SAFETY: each element is NULL or NUL-terminated (FMI contract).
            match unsafe { text(p) } {
                Some(name) => names.push(name.into_owned()),
                None => return api.refuse(Call::SetDebugLogging, "a category is NULL"),
            }
        }
        api.set_debug_logging(loggingOn != fmi2False, &names)
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetupExperiment, |api| {
        api.setup_experiment(
            (toleranceDefined != fmi2False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi2False).then_some(stopTime),
        )
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::EnterInitializationMode, |api| {
        api.enter_initialization_mode()
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::ExitInitializationMode, |api| {
        api.exit_initialization_mode()
    })
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::Terminate, |api| api.terminate())
}

/// # Safety
/// `c` is an instance from fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, Call::Reset, |api| api.reset())
}

// ---- getting and setting variables ------------------------------------------

macro_rules! arrays_or_refuse {
    ($api:ident, $call:expr, $($binding:ident = $make:expr),+) => {
        $(
            let Some($binding) = ($make) else {
                return $api.refuse($call, concat!(stringify!($binding), " is NULL or misaligned while its length is > 0"));
            };
        )+
    };
}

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

// ---- FMU states ---------------------------------------------------------------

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

// ---- derivatives ----------------------------------------------------------------

/// # Safety
/// The reference and value arrays hold the counts given.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetDirectionalDerivative, |api| {
        arrays_or_refuse!(
            api,
            Call::GetDirectionalDerivative,
            // SAFETY: FMI requires `vUnknown_ref` to hold `nUnknown` elements; `slice` refuses NULL and misaligned pointers.
            unknowns = unsafe { slice(vUnknown_ref, nUnknown) },
            // SAFETY: FMI requires `vKnown_ref` to hold `nKnown` elements; `slice` refuses NULL and misaligned pointers.
            knowns = unsafe { slice(vKnown_ref, nKnown) },
            // SAFETY: FMI requires `dvKnown` to hold `nKnown` elements; `slice` refuses NULL and misaligned pointers.
            seed = unsafe { slice(dvKnown, nKnown) },
            // SAFETY: FMI requires `dvUnknown` to hold `nUnknown` elements; `slice_mut` refuses NULL and misaligned pointers.
            out = unsafe { slice_mut(dvUnknown, nUnknown) }
        );
        api.get_directional_derivative(unknowns, knowns, seed, out)
    })
}

/// # Safety
/// `vr`, `order` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::SetRealInputDerivatives, |api| {
        arrays_or_refuse!(
            api,
            Call::SetRealInputDerivatives,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `order` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            orders = unsafe { slice(order, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            values = unsafe { slice(value, nvr) }
        );
        api.set_real_input_derivatives(vrs, orders, values)
    })
}

/// # Safety
/// `vr`, `order` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, Call::GetRealOutputDerivatives, |api| {
        arrays_or_refuse!(
            api,
            Call::GetRealOutputDerivatives,
            // SAFETY: FMI requires `vr` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            vrs = unsafe { slice(vr, nvr) },
            // SAFETY: FMI requires `order` to hold `nvr` elements; `slice` refuses NULL and misaligned pointers.
            orders = unsafe { slice(order, nvr) },
            // SAFETY: FMI requires `value` to hold `nvr` elements; `slice_mut` refuses NULL and misaligned pointers.
            values = unsafe { slice_mut(value, nvr) }
        );
        api.get_real_output_derivatives(vrs, orders, values)
    })
}

// ---- stepping -------------------------------------------------------------------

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

#[allow(dead_code)]
fn _assert_c_void_is_component(_: *mut c_void) {}
