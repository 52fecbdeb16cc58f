//! The example FMU through its C API: instantiated by GUID, stepped, and
//! compared with the closed-form response of the lag to a unit step.
#![allow(unsafe_code)]

use libloading::Library;
use std::ffi::{CString, c_char, c_int, c_uint, c_void};

type Component = *mut c_void;

#[repr(C)]
struct Callbacks {
    // Declared without the trailing `...`: the FMU calls it with one string
    // argument after the format ("%s"), which a non-variadic callee may ignore.
    logger: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    allocate: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    environment: *mut c_void,
}

unsafe extern "C" fn logger(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no preconditions.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: p came from calloc (or is NULL).
    unsafe { libc_free(p) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

fn library() -> Library {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let name = format!(
        "{}lag{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    // SAFETY: our own cdylib, built by cargo with this test; loading runs no initialisers of note.
    unsafe { Library::new(deps.join(name)).expect("the example's cdylib") }
}

#[test]
fn a_unit_step_rises_as_one_minus_exp() {
    let lib = library();
    let guid = CString::new(lag::models::MODELS[0].info.guid).unwrap();
    let name = CString::new("lag").unwrap();
    let callbacks = Callbacks {
        logger,
        allocate,
        free,
        step_finished: None,
        environment: std::ptr::null_mut(),
    };
    // SAFETY: the fmi2 signatures of the FMI 2.0 standard; every pointer passed is valid for the call.
    unsafe {
        type Instantiate = unsafe extern "C" fn(
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const Callbacks,
            c_int,
            c_int,
        ) -> Component;
        type Plain = unsafe extern "C" fn(Component) -> c_int;
        type Setup = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
        type Real = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int;
        type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
        type Free = unsafe extern "C" fn(Component);
        let instantiate = lib.get::<Instantiate>(b"fmi2Instantiate").unwrap();
        let setup = lib.get::<Setup>(b"fmi2SetupExperiment").unwrap();
        let enter = lib.get::<Plain>(b"fmi2EnterInitializationMode").unwrap();
        let exit = lib.get::<Plain>(b"fmi2ExitInitializationMode").unwrap();
        let set = lib.get::<Real>(b"fmi2SetReal").unwrap();
        let get = lib.get::<Real>(b"fmi2GetReal").unwrap();
        let do_step = lib.get::<DoStep>(b"fmi2DoStep").unwrap();
        let free_instance = lib.get::<Free>(b"fmi2FreeInstance").unwrap();

        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let refused = instantiate(
            name.as_ptr(),
            1,
            wrong.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(refused.is_null(), "a wrong GUID is refused");

        let c = instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(enter(c), 0);
        let u = [lag::models::lag::vr::U];
        let mut one = [1.0];
        assert_eq!(set(c, u.as_ptr(), 1, one.as_mut_ptr()), 0);
        assert_eq!(exit(c), 0);
        let h = 0.01;
        for k in 0..50 {
            assert_eq!(do_step(c, k as f64 * h, h, 1), 0);
        }
        let y = [lag::models::lag::vr::Y];
        let mut out = [f64::NAN];
        assert_eq!(get(c, y.as_ptr(), 1, out.as_mut_ptr()), 0);
        let exact = 1.0 - (-0.5_f64 / 0.1).exp();
        assert!(
            (out[0] - exact).abs() < 1e-14,
            "y(0.5) = {} against {exact}",
            out[0]
        );
        free_instance(c);
    }
}
