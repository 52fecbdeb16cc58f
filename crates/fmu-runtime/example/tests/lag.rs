//! The example FMU through its C API: instantiated by GUID, stepped (Co-
//! Simulation) or integrated by a fixed-step Runge-Kutta method of the test's
//! own (Model Exchange), and compared with the closed-form response of the lag
//! to a unit step; and packaged as an .fmu.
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

fn library_path() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let name = format!(
        "{}lag{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    deps.join(name)
}

fn library() -> Library {
    // SAFETY: our own cdylib, built by cargo with this test; loading runs no initialisers of note.
    unsafe { Library::new(library_path()).expect("the example's cdylib") }
}

const TIME_CONSTANT: f64 = 0.1;

fn callbacks() -> Callbacks {
    Callbacks {
        logger,
        allocate,
        free,
        step_finished: None,
        environment: std::ptr::null_mut(),
    }
}

#[test]
fn a_unit_step_rises_as_one_minus_exp() {
    let lib = library();
    let guid = CString::new(lag::models::MODELS[0].info.guid).unwrap();
    let name = CString::new("lag").unwrap();
    let callbacks = callbacks();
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
        let exact = 1.0 - (-0.5_f64 / TIME_CONSTANT).exp();
        assert!(
            (out[0] - exact).abs() < 1e-14,
            "y(0.5) = {} against {exact}",
            out[0]
        );
        free_instance(c);
    }
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Default)]
struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_changed: c_int,
    values_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

/// The lag under Model Exchange: a unit step integrated to t = 0.5 by the
/// classical Runge-Kutta method with h = 0.01, through the calling sequence
/// of FMI 2.0 section 3.2.3.
#[test]
fn model_exchange_integrates_the_unit_step() {
    let lib = library();
    let guid = CString::new(lag::models::MODELS[0].info.guid).unwrap();
    let name = CString::new("lag").unwrap();
    let callbacks = callbacks();
    // SAFETY: the fmi2 signatures of the FMI 2.0 standard; every pointer passed
    // is valid for the call, or NULL where the call must refuse it.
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
        type Array = unsafe extern "C" fn(Component, *mut f64, usize) -> c_int;
        type SetStates = unsafe extern "C" fn(Component, *const f64, usize) -> c_int;
        type SetTime = unsafe extern "C" fn(Component, f64) -> c_int;
        type NewDiscrete = unsafe extern "C" fn(Component, *mut EventInfo) -> c_int;
        type Completed = unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> c_int;
        type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
        type Free = unsafe extern "C" fn(Component);
        let instantiate = lib.get::<Instantiate>(b"fmi2Instantiate").unwrap();
        let setup = lib.get::<Setup>(b"fmi2SetupExperiment").unwrap();
        let enter = lib.get::<Plain>(b"fmi2EnterInitializationMode").unwrap();
        let exit = lib.get::<Plain>(b"fmi2ExitInitializationMode").unwrap();
        let set = lib.get::<Real>(b"fmi2SetReal").unwrap();
        let get = lib.get::<Real>(b"fmi2GetReal").unwrap();
        let new_discrete = lib.get::<NewDiscrete>(b"fmi2NewDiscreteStates").unwrap();
        let continuous_time = lib.get::<Plain>(b"fmi2EnterContinuousTimeMode").unwrap();
        let event_mode = lib.get::<Plain>(b"fmi2EnterEventMode").unwrap();
        let set_time = lib.get::<SetTime>(b"fmi2SetTime").unwrap();
        let set_states = lib.get::<SetStates>(b"fmi2SetContinuousStates").unwrap();
        let get_states = lib.get::<Array>(b"fmi2GetContinuousStates").unwrap();
        let derivatives = lib.get::<Array>(b"fmi2GetDerivatives").unwrap();
        let indicators = lib.get::<Array>(b"fmi2GetEventIndicators").unwrap();
        let nominals = lib
            .get::<Array>(b"fmi2GetNominalsOfContinuousStates")
            .unwrap();
        let completed = lib
            .get::<Completed>(b"fmi2CompletedIntegratorStep")
            .unwrap();
        let do_step = lib.get::<DoStep>(b"fmi2DoStep").unwrap();
        let terminate = lib.get::<Plain>(b"fmi2Terminate").unwrap();
        let free_instance = lib.get::<Free>(b"fmi2FreeInstance").unwrap();
        let new = || {
            let c = instantiate(
                name.as_ptr(),
                0,
                guid.as_ptr(),
                std::ptr::null(),
                &callbacks,
                0,
                0,
            );
            assert!(!c.is_null(), "fmi2ModelExchange is accepted");
            assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(enter(c), 0);
            let u = [lag::models::lag::vr::U];
            assert_eq!(set(c, u.as_ptr(), 1, [1.0].as_mut_ptr()), 0);
            assert_eq!(exit(c), 0);
            // Event iteration at the start, then continuous time.
            let mut info = EventInfo {
                new_discrete_states_needed: 1,
                ..EventInfo::default()
            };
            while info.new_discrete_states_needed != 0 {
                assert_eq!(new_discrete(c, &mut info), 0);
            }
            assert_eq!((info.values_changed, info.next_event_time_defined), (0, 0));
            assert_eq!(continuous_time(c), 0);
            c
        };

        let c = new();
        let mut nominal = [0.0];
        assert_eq!(nominals(c, nominal.as_mut_ptr(), 1), 0);
        assert_eq!(nominal, [1.0]);
        assert_eq!(
            indicators(c, std::ptr::null_mut(), 0),
            0,
            "no event indicators"
        );
        let mut y = [f64::NAN];
        assert_eq!(get_states(c, y.as_mut_ptr(), 1), 0);
        assert_eq!(y, [0.0]);
        let rate = |t: f64, y: f64| {
            assert_eq!(set_time(c, t), 0);
            assert_eq!(set_states(c, [y].as_ptr(), 1), 0);
            let mut dy = [f64::NAN];
            assert_eq!(derivatives(c, dy.as_mut_ptr(), 1), 0);
            dy[0]
        };
        let (h, steps) = (0.01, 50);
        let mut t = 0.0;
        for k in 0..steps {
            let k1 = rate(t, y[0]);
            let k2 = rate(t + h / 2.0, y[0] + h / 2.0 * k1);
            let k3 = rate(t + h / 2.0, y[0] + h / 2.0 * k2);
            let k4 = rate(t + h, y[0] + h * k3);
            y[0] += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t = (k + 1) as f64 * h;
            assert_eq!(set_time(c, t), 0);
            assert_eq!(set_states(c, y.as_ptr(), 1), 0);
            let (mut enter_event, mut stop) = (1, 1);
            assert_eq!(completed(c, 1, &mut enter_event, &mut stop), 0);
            assert_eq!((enter_event, stop), (0, 0));
        }
        // For dy/dt = (1 - y)/T the method multiplies 1 - y by
        // R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, z = -h/T, per step: the FMU's
        // derivatives are exact if y is 1 - R^n to rounding.
        let z = -h / TIME_CONSTANT;
        let r = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        let discrete = 1.0 - r.powi(steps);
        assert!(
            (y[0] - discrete).abs() < 1e-14,
            "y = {} against 1 - R^n = {discrete}",
            y[0]
        );
        // Against the exact response the error is RK4's: each step's local
        // error is at most |z|^5/120 of 1 - y.
        let exact = 1.0 - (-t / TIME_CONSTANT).exp();
        let bound = steps as f64 * z.abs().powi(5) / 120.0;
        let error = (y[0] - exact).abs();
        assert!(
            error < bound && error > 0.0,
            "|y - exact| = {error:e}, bound {bound:e}"
        );
        let mut out = [f64::NAN];
        assert_eq!(
            get(c, [lag::models::lag::vr::Y].as_ptr(), 1, out.as_mut_ptr()),
            0
        );
        assert_eq!(out, y, "the output is the state");
        assert_eq!(
            get(
                c,
                [lag::models::lag::vr::DER_Y].as_ptr(),
                1,
                out.as_mut_ptr()
            ),
            0
        );
        assert_eq!(out[0], (1.0 - y[0]) / TIME_CONSTANT);
        assert_eq!(event_mode(c), 0);
        assert_eq!(terminate(c), 0);
        free_instance(c);

        // Refused: NULL arrays, wrong counts, non-finite states, and
        // Co-Simulation calls; each leaves the instance in the Error state.
        type Refusal<'a> = Box<dyn Fn(Component) -> c_int + 'a>;
        let refusals: [Refusal; 6] = [
            Box::new(|c| derivatives(c, std::ptr::null_mut(), 1)),
            Box::new(|c| set_states(c, std::ptr::null(), 1)),
            Box::new(|c| get_states(c, [0.0; 2].as_mut_ptr(), 2)),
            Box::new(|c| set_states(c, [f64::NAN].as_ptr(), 1)),
            Box::new(|c| completed(c, 1, std::ptr::null_mut(), &mut 0)),
            Box::new(|c| do_step(c, 0.0, 0.1, 1)),
        ];
        for (k, refused) in refusals.iter().enumerate() {
            let c = new();
            assert_eq!(refused(c), 3, "refusal {k} returns fmi2Error");
            assert_eq!(set_time(c, 0.1), 3, "refusal {k}: now in the Error state");
            free_instance(c);
        }
        let c = new();
        assert_eq!(event_mode(c), 0);
        assert_eq!(new_discrete(c, std::ptr::null_mut()), 3);
        free_instance(c);
    }
}

/// The .fmu of the example: its XML declares both interfaces.
#[test]
fn the_fmu_is_packaged() {
    let info = &lag::models::MODELS[0].info;
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("Lag.fmu");
    fmu_runtime::packaging::write_fmu(info, &library_path(), &out).unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"PK"), "a zip archive");
    let contains = |needle: &[u8]| bytes.windows(needle.len()).any(|w| w == needle);
    assert!(contains(b"modelDescription.xml") && contains(b"binaries/linux64/Lag.so"));
    assert!(
        info.model_description_xml
            .contains("<ModelExchange modelIdentifier=\"Lag\"")
    );
    assert!(
        info.model_description_xml
            .contains("<CoSimulation modelIdentifier=\"Lag\"")
    );
    eprintln!("packaged {}", out.display());
}
