//! A minimal FMI 2.0 Co-Simulation importer: loads an FMU's shared library and
//! calls it through its C API, as any simulation tool would. The `cargo fmu`
//! tool and the integration tests use it; the tests also reach the raw
//! function pointers to make the calls no well-behaved importer makes.
#![allow(dead_code, non_snake_case)]

use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::path::Path;
use std::sync::Mutex;

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// The logger is declared variadic in C. Stable Rust cannot define a variadic
/// function, so ours takes the one argument our FMUs pass after the "%s"
/// format (on x86-64 System V a variadic argument arrives where the next fixed
/// one would). The C header test checks a real variadic logger.
type Logger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Logger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

macro_rules! functions {
    ($($name:ident : fn($($arg:ty),*) $(-> $ret:ty)?;)+) => {
        /// Every function of the FMI 2.0 Co-Simulation API, looked up by name.
        pub struct Functions {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)+
        }
        impl Functions {
            fn load(lib: &Library) -> Result<Self, String> {
                Ok(Self {
                    $($name: {
                        let symbol = stringify!($name);
                        // SAFETY: the symbol is declared with the signature of
                        // the FMI 2.0 standard for that name.
                        *unsafe { lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(symbol.as_bytes()) }
                            .map_err(|e| format!("{symbol}: {e}"))?
                    },)+
                })
            }
        }
    };
}

functions! {
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(Component, c_int, usize, *const *const c_char) -> Status;
    fmi2Instantiate: fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
    fmi2FreeInstance: fn(Component);
    fmi2SetupExperiment: fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    fmi2EnterInitializationMode: fn(Component) -> Status;
    fmi2ExitInitializationMode: fn(Component) -> Status;
    fmi2Terminate: fn(Component) -> Status;
    fmi2Reset: fn(Component) -> Status;
    fmi2GetReal: fn(Component, *const c_uint, usize, *mut f64) -> Status;
    fmi2GetInteger: fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    fmi2GetBoolean: fn(Component, *const c_uint, usize, *mut c_int) -> Status;
    fmi2GetString: fn(Component, *const c_uint, usize, *mut *const c_char) -> Status;
    fmi2SetReal: fn(Component, *const c_uint, usize, *const f64) -> Status;
    fmi2SetInteger: fn(Component, *const c_uint, usize, *const c_int) -> Status;
    fmi2SetBoolean: fn(Component, *const c_uint, usize, *const c_int) -> Status;
    fmi2SetString: fn(Component, *const c_uint, usize, *const *const c_char) -> Status;
    fmi2GetFMUstate: fn(Component, *mut *mut c_void) -> Status;
    fmi2SetFMUstate: fn(Component, *mut c_void) -> Status;
    fmi2FreeFMUstate: fn(Component, *mut *mut c_void) -> Status;
    fmi2SerializedFMUstateSize: fn(Component, *mut c_void, *mut usize) -> Status;
    fmi2SerializeFMUstate: fn(Component, *mut c_void, *mut c_char, usize) -> Status;
    fmi2DeSerializeFMUstate: fn(Component, *const c_char, usize, *mut *mut c_void) -> Status;
    fmi2GetDirectionalDerivative: fn(Component, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> Status;
    fmi2SetRealInputDerivatives: fn(Component, *const c_uint, usize, *const c_int, *const f64) -> Status;
    fmi2GetRealOutputDerivatives: fn(Component, *const c_uint, usize, *const c_int, *mut f64) -> Status;
    fmi2DoStep: fn(Component, f64, f64, c_int) -> Status;
    fmi2CancelStep: fn(Component) -> Status;
    fmi2GetStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetRealStatus: fn(Component, c_int, *mut f64) -> Status;
    fmi2GetIntegerStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetBooleanStatus: fn(Component, c_int, *mut c_int) -> Status;
    fmi2GetStringStatus: fn(Component, c_int, *mut *const c_char) -> Status;
}

pub struct Binary {
    pub f: Functions,
    _library: Library,
}

impl Binary {
    pub fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading runs the library's initializers; ours has none
        // beyond what the Rust runtime does for a cdylib.
        let library =
            unsafe { Library::new(path) }.map_err(|e| format!("{}: {e}", path.display()))?;
        let f = Functions::load(&library)?;
        Ok(Self {
            f,
            _library: library,
        })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct LogMessage {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// Messages the logger received, per instance (the component environment).
#[derive(Default)]
pub struct Log {
    pub messages: Mutex<Vec<LogMessage>>,
}

impl Log {
    pub fn take(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *self.messages.lock().unwrap())
    }
    pub fn errors(&self) -> Vec<String> {
        self.messages
            .lock()
            .unwrap()
            .iter()
            .filter(|m| m.status >= ERROR)
            .map(|m| m.message.clone())
            .collect()
    }
}

unsafe extern "C" fn record_message(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    argument: *const c_char,
) {
    let text = |p: *const c_char| {
        // SAFETY: the FMU passes NUL-terminated strings (or NULL, checked).
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let format = text(format);
    // Our FMUs always log with the format "%s" and the message as argument.
    let message = if format == "%s" {
        text(argument)
    } else {
        format
    };
    // SAFETY: the environment is the Log that Instance::new passed and keeps alive.
    let log = unsafe { &*(environment as *const Log) };
    log.messages.lock().unwrap().push(LogMessage {
        instance: text(instance),
        status,
        category: text(category),
        message,
    });
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain calloc, as FMI importers pass it.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: p came from calloc above (or is NULL).
    unsafe { libc_free(p) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

pub fn callbacks(log: &Log) -> CallbackFunctions {
    CallbackFunctions {
        logger: record_message,
        allocate_memory: Some(allocate),
        free_memory: Some(release),
        step_finished: None,
        component_environment: log as *const Log as *mut c_void,
    }
}

/// One instance, freed on drop. Its methods return the raw fmi2Status.
pub struct Instance<'a> {
    pub bin: &'a Binary,
    pub c: Component,
    pub log: Box<Log>,
    _callbacks: Box<CallbackFunctions>,
}

// SAFETY: an FMI 2.0 instance may move between threads as long as one thread
// calls it at a time, which &mut self guarantees.
unsafe impl Send for Instance<'_> {}

impl<'a> Instance<'a> {
    pub fn new(
        bin: &'a Binary,
        name: &str,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Result<Self, Vec<String>> {
        let log = Box::new(Log::default());
        let callbacks = Box::new(callbacks(&log));
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: valid strings, callbacks that outlive the instance (boxed
        // and owned by it), FMI 2.0 argument types.
        let c = unsafe {
            (bin.f.fmi2Instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            return Err(log.take().into_iter().map(|m| m.message).collect());
        }
        Ok(Self {
            bin,
            c,
            log,
            _callbacks: callbacks,
        })
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        // SAFETY: live instance.
        unsafe {
            (self.bin.f.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2EnterInitializationMode)(self.c) }
    }
    pub fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2ExitInitializationMode)(self.c) }
    }
    pub fn terminate(&mut self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2Terminate)(self.c) }
    }
    pub fn reset(&mut self) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2Reset)(self.c) }
    }
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2DoStep)(self.c, t, h, 0) }
    }
    pub fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Status {
        assert_eq!(vr.len(), value.len());
        // SAFETY: arrays of the length passed.
        unsafe { (self.bin.f.fmi2SetReal)(self.c, vr.as_ptr(), vr.len(), value.as_ptr()) }
    }
    pub fn get_real(&mut self, vr: &[u32]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vr.len()];
        // SAFETY: arrays of the length passed.
        let s =
            unsafe { (self.bin.f.fmi2GetReal)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn real(&mut self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, OK, "fmi2GetReal({vr}): {:?}", self.log.errors());
        v[0]
    }
    pub fn set_integer(&mut self, vr: &[u32], value: &[i32]) -> Status {
        // SAFETY: arrays of the length passed.
        unsafe { (self.bin.f.fmi2SetInteger)(self.c, vr.as_ptr(), vr.len(), value.as_ptr()) }
    }
    pub fn get_integer(&mut self, vr: &[u32]) -> (Status, Vec<i32>) {
        let mut out = vec![0; vr.len()];
        // SAFETY: arrays of the length passed.
        let s =
            unsafe { (self.bin.f.fmi2GetInteger)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn set_boolean(&mut self, vr: &[u32], value: &[bool]) -> Status {
        let ints: Vec<c_int> = value.iter().map(|&b| b as c_int).collect();
        // SAFETY: arrays of the length passed.
        unsafe { (self.bin.f.fmi2SetBoolean)(self.c, vr.as_ptr(), vr.len(), ints.as_ptr()) }
    }
    pub fn get_boolean(&mut self, vr: &[u32]) -> (Status, Vec<bool>) {
        let mut out = vec![0; vr.len()];
        // SAFETY: arrays of the length passed.
        let s =
            unsafe { (self.bin.f.fmi2GetBoolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out.into_iter().map(|b| b != 0).collect())
    }
    pub fn set_input_derivative(&mut self, vr: u32, value: f64) -> Status {
        let order = [1 as c_int];
        // SAFETY: arrays of length 1.
        unsafe { (self.bin.f.fmi2SetRealInputDerivatives)(self.c, &vr, 1, order.as_ptr(), &value) }
    }
    /// The `order`-th time derivatives of the Real outputs `vr`.
    pub fn get_output_derivatives(&mut self, vr: &[u32], order: i32) -> (Status, Vec<f64>) {
        let orders = vec![order as c_int; vr.len()];
        let mut out = vec![f64::NAN; vr.len()];
        // SAFETY: three arrays of the length passed.
        let s = unsafe {
            (self.bin.f.fmi2GetRealOutputDerivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    pub fn get_state(&mut self, state: &mut *mut c_void) -> Status {
        // SAFETY: live instance, a valid place for the handle.
        unsafe { (self.bin.f.fmi2GetFMUstate)(self.c, state) }
    }
    pub fn set_state(&mut self, state: *mut c_void) -> Status {
        // SAFETY: live instance.
        unsafe { (self.bin.f.fmi2SetFMUstate)(self.c, state) }
    }
    pub fn free_state(&mut self, state: &mut *mut c_void) -> Status {
        // SAFETY: live instance, a valid place for the handle.
        unsafe { (self.bin.f.fmi2FreeFMUstate)(self.c, state) }
    }
    pub fn serialize(&mut self, state: *mut c_void) -> (Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: live instance, valid out pointer.
        let s = unsafe { (self.bin.f.fmi2SerializedFMUstateSize)(self.c, state, &mut size) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: a buffer of the size the FMU asked for.
        let s = unsafe {
            (self.bin.f.fmi2SerializeFMUstate)(
                self.c,
                state,
                bytes.as_mut_ptr() as *mut c_char,
                size,
            )
        };
        (s, bytes)
    }
    pub fn deserialize(&mut self, bytes: &[u8], state: &mut *mut c_void) -> Status {
        // SAFETY: a byte array of the length passed, a valid place for the handle.
        unsafe {
            (self.bin.f.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const c_char,
                bytes.len(),
                state,
            )
        }
    }
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: an array of valid strings of the length passed.
        unsafe {
            (self.bin.f.fmi2SetDebugLogging)(self.c, on as c_int, pointers.len(), pointers.as_ptr())
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the instance is live and not used after this.
        unsafe { (self.bin.f.fmi2FreeInstance)(self.c) }
    }
}

/// Reads the GUID and model identifier from a modelDescription.xml (enough
/// for instantiation; the tests parse the full XML with quick-xml).
pub fn attribute<'x>(xml: &'x str, name: &str) -> Option<&'x str> {
    let key = format!(" {name}=\"");
    let start = xml.find(&key)? + key.len();
    let end = start + xml[start..].find('"')?;
    Some(&xml[start..end])
}
