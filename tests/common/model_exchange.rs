//! The FMI 2.0 Model Exchange functions of the FMU library, looked up by name
//! as an importer would (the project's importer knows only Co-Simulation), and
//! the calls a test makes with them on a [`Sim`]: each passes its arrays with
//! the count and the NULLs the test chooses, and returns the raw fmi2Status.
#![allow(dead_code, non_snake_case)]

use crate::common::{CO_SIMULATION, MODEL_EXCHANGE, Options, Sim, Status, library_path};
use libloading::Library;
use std::ffi::{c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

type Component = *mut c_void;

/// fmi2EventInfo (fmi2FunctionTypes.h).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

impl EventInfo {
    /// Values no FMU writes, so a field left unwritten shows.
    pub fn unwritten() -> Self {
        Self {
            new_discrete_states_needed: -7,
            terminate_simulation: -7,
            nominals_of_continuous_states_changed: -7,
            values_of_continuous_states_changed: -7,
            next_event_time_defined: -7,
            next_event_time: f64::NAN,
        }
    }

    /// Every Boolean is fmi2True or fmi2False.
    pub fn booleans_valid(&self) -> bool {
        [
            self.new_discrete_states_needed,
            self.terminate_simulation,
            self.nominals_of_continuous_states_changed,
            self.values_of_continuous_states_changed,
            self.next_event_time_defined,
        ]
        .iter()
        .all(|b| *b == 0 || *b == 1)
    }
}

macro_rules! me_functions {
    ($($name:ident : fn($($arg:ty),*) -> $ret:ty;)+) => {
        /// The ten functions of FMI 2.0 Model Exchange (section 3.2).
        pub struct MeFunctions {
            $(pub $name: unsafe extern "C" fn($($arg),*) -> $ret,)+
        }
        impl MeFunctions {
            fn load(lib: &Library) -> Result<Self, String> {
                Ok(Self {
                    $($name: {
                        let symbol = stringify!($name);
                        // SAFETY: the symbol is declared with the signature
                        // the FMI 2.0 standard gives that name.
                        *unsafe { lib.get::<unsafe extern "C" fn($($arg),*) -> $ret>(symbol.as_bytes()) }
                            .map_err(|e| format!("{symbol}: {e}"))?
                    },)+
                })
            }
        }
    };
}

me_functions! {
    fmi2SetTime: fn(Component, f64) -> Status;
    fmi2SetContinuousStates: fn(Component, *const f64, usize) -> Status;
    fmi2GetContinuousStates: fn(Component, *mut f64, usize) -> Status;
    fmi2GetDerivatives: fn(Component, *mut f64, usize) -> Status;
    fmi2GetEventIndicators: fn(Component, *mut f64, usize) -> Status;
    fmi2GetNominalsOfContinuousStates: fn(Component, *mut f64, usize) -> Status;
    fmi2EnterEventMode: fn(Component) -> Status;
    fmi2NewDiscreteStates: fn(Component, *mut EventInfo) -> Status;
    fmi2EnterContinuousTimeMode: fn(Component) -> Status;
    fmi2CompletedIntegratorStep: fn(Component, c_int, *mut c_int, *mut c_int) -> Status;
}

/// The names of the Model Exchange functions, in the order of the standard.
pub const ME_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The functions of the same library the tests' [`crate::common::binary`] loaded (the
/// dynamic loader hands out the same image again).
pub fn me() -> &'static MeFunctions {
    static ME: OnceLock<(Library, MeFunctions)> = OnceLock::new();
    &ME.get_or_init(|| {
        let path = library_path();
        // SAFETY: the library is already loaded by `binary()` or is loaded
        // now; its initializers are the Rust runtime's.
        let lib = unsafe { Library::new(&path) }
            .unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
        let functions = MeFunctions::load(&lib)
            .unwrap_or_else(|e| panic!("the library does not export Model Exchange: {e}"));
        (lib, functions)
    })
    .1
}

/// How a test passes the array of an array call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Count {
    /// The array, with the count the model declares.
    Right,
    /// The array, with a count one short (or 0 if the model has one element).
    Short,
    /// The array, with a count one too many (the array has room for it).
    Long,
    /// n = 0 and a NULL array.
    Zero,
    /// The right count and a NULL array.
    Null,
}

impl Count {
    /// The count passed for a model with `n` elements.
    pub fn of(self, n: usize) -> usize {
        match self {
            Count::Right | Count::Null => n,
            Count::Short => n.saturating_sub(1),
            Count::Long => n + 1,
            Count::Zero => 0,
        }
    }

    /// The call is right exactly when the count is the model's and the array
    /// is there (a model without elements takes n = 0 and NULL).
    pub fn is_right(self, n: usize) -> bool {
        match self {
            Count::Right => true,
            Count::Zero => n == 0,
            Count::Null => n == 0,
            // One short of none is none.
            Count::Short => n == 0,
            Count::Long => false,
        }
    }
}

impl Sim {
    /// A Model Exchange instance of the model with `guid`.
    pub fn model_exchange(name: &str, guid: &str) -> Self {
        Self::instantiate(
            Options {
                name: Some(name),
                guid: Some(guid),
                fmu_type: MODEL_EXCHANGE,
                ..Options::default()
            },
            |_| {},
        )
        .unwrap_or_else(|log| panic!("fmi2Instantiate(fmi2ModelExchange) failed: {log:?}"))
    }

    /// A Co-Simulation instance of the model with `guid`.
    pub fn co_simulation(name: &str, guid: &str) -> Self {
        Self::instantiate(
            Options {
                name: Some(name),
                guid: Some(guid),
                fmu_type: CO_SIMULATION,
                ..Options::default()
            },
            |_| {},
        )
        .unwrap_or_else(|log| panic!("fmi2Instantiate(fmi2CoSimulation) failed: {log:?}"))
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        // SAFETY: a live instance.
        unsafe { (me().fmi2SetTime)(self.c, t) }
    }

    /// fmi2SetContinuousStates of `x`, passed as `count` says for a model of
    /// `x.len()` states (`x` holds one more element for `Count::Long`).
    pub fn set_states(&mut self, x: &[f64], count: Count, n: usize) -> Status {
        let nx = count.of(n);
        assert!(x.len() >= nx);
        let p = if matches!(count, Count::Null | Count::Zero) {
            null()
        } else {
            x.as_ptr()
        };
        // SAFETY: an array of at least nx elements, or NULL.
        unsafe { (me().fmi2SetContinuousStates)(self.c, p, nx) }
    }

    /// One of the four array getters of Model Exchange, `count` as the test
    /// chooses for a model of `n` elements; the array as the FMU left it.
    pub fn me_array(&mut self, function: MeArray, count: Count, n: usize) -> (Status, Vec<f64>) {
        let k = count.of(n);
        let mut out = vec![f64::NAN; k.max(n) + 1];
        let p = if matches!(count, Count::Null | Count::Zero) {
            null_mut()
        } else {
            out.as_mut_ptr()
        };
        let f = match function {
            MeArray::States => me().fmi2GetContinuousStates,
            MeArray::Derivatives => me().fmi2GetDerivatives,
            MeArray::Indicators => me().fmi2GetEventIndicators,
            MeArray::Nominals => me().fmi2GetNominalsOfContinuousStates,
        };
        // SAFETY: an array of more than k elements, or NULL.
        let s = unsafe { f(self.c, p, k) };
        out.truncate(n);
        (s, out)
    }

    pub fn enter_event_mode(&mut self) -> Status {
        // SAFETY: a live instance.
        unsafe { (me().fmi2EnterEventMode)(self.c) }
    }

    /// fmi2NewDiscreteStates, with a NULL event info if `null`.
    pub fn new_discrete_states(&mut self, null: bool) -> (Status, EventInfo) {
        let mut info = EventInfo::unwritten();
        let p = if null { null_mut() } else { &mut info };
        // SAFETY: a valid fmi2EventInfo, or NULL.
        let s = unsafe { (me().fmi2NewDiscreteStates)(self.c, p) };
        (s, info)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        // SAFETY: a live instance.
        unsafe { (me().fmi2EnterContinuousTimeMode)(self.c) }
    }

    /// fmi2CompletedIntegratorStep; `null` bit 0 passes enterEventMode as
    /// NULL, bit 1 terminateSimulation. Returns the two flags as written.
    pub fn completed_integrator_step(
        &mut self,
        no_set_state_prior: bool,
        null: u8,
    ) -> (Status, c_int, c_int) {
        let (mut enter, mut terminate) = (-7, -7);
        let pe = if null & 1 != 0 {
            null_mut()
        } else {
            &mut enter as *mut c_int
        };
        let pt = if null & 2 != 0 {
            null_mut()
        } else {
            &mut terminate as *mut c_int
        };
        // SAFETY: valid out pointers, or NULL.
        let s = unsafe {
            (me().fmi2CompletedIntegratorStep)(self.c, no_set_state_prior as c_int, pe, pt)
        };
        (s, enter, terminate)
    }
}

/// The array getters of Model Exchange.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeArray {
    States,
    Derivatives,
    Indicators,
    Nominals,
}

impl MeArray {
    pub fn name(self) -> &'static str {
        match self {
            MeArray::States => "fmi2GetContinuousStates",
            MeArray::Derivatives => "fmi2GetDerivatives",
            MeArray::Indicators => "fmi2GetEventIndicators",
            MeArray::Nominals => "fmi2GetNominalsOfContinuousStates",
        }
    }
}
