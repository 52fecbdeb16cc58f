//! The quarter-car runs the solver examples share: the three reference runs
//! and QuarterCar.fmu's defaults, without the FMI layer.
#![allow(dead_code)]

use mr_suspension::physics::mr_damper::{Branch, DamperParameters};
use mr_suspension::physics::quarter_car::*;
use mr_suspension::solver::*;

const SKYHOOK: Control = Control::Skyhook {
    gain: 7.0,
    max_current: 1.0,
};

/// `(control, road amplitude m, road frequency Hz)` of the reference runs.
pub const RUNS: [(Control, f64, f64); 3] = [
    (Control::Passive { current: 0.5 }, 0.0125, 1.2),
    (SKYHOOK, 0.025, 1.2),
    (SKYHOOK, 0.025, 10.0),
];

/// The paper's car on the built-in sine road.
pub fn car(control: Control, amplitude: f64, frequency: f64) -> QuarterCar {
    QuarterCar::new(
        288.9,
        28.6,
        19960.0,
        155900.0,
        100.0,
        DamperParameters::TABLE_1,
        2.0 * std::f64::consts::PI * 0.25,
        control,
        Road {
            amplitude,
            frequency,
            input_time: 0.0,
            input_displacement: 0.0,
            input_displacement_rate: 0.0,
            input_velocity: 0.0,
            input_acceleration: 0.0,
        },
    )
}

/// QuarterCar.fmu's solver settings, the relative tolerance from the TOL
/// environment variable (default 1e-6).
pub fn tolerances() -> Tolerances<STATES> {
    Tolerances {
        relative: std::env::var("TOL")
            .map(|s| s.parse().unwrap())
            .unwrap_or(1e-6),
        nominal: State::from([0.01, 0.1, 0.01, 0.1, 0.1, 1.0]),
        max_step: 0.005,
    }
}

/// One of the runs on the solver alone, from rest as QuarterCar.fmu starts,
/// with QuarterCar.fmu's solver settings.
pub struct SolverRun {
    pub car: QuarterCar,
    pub tolerances: Tolerances<STATES>,
    pub t: f64,
    pub y: State,
    pub mode: Mode,
    pub integrator: Integrator,
}

impl SolverRun {
    pub fn at_rest(control: Control, amplitude: f64, frequency: f64) -> Self {
        Self {
            car: car(control, amplitude, frequency),
            tolerances: tolerances(),
            t: 0.0,
            y: State::zeros(),
            mode: Mode::Moving {
                branch: Branch::Accelerating,
                side: Side::Compression,
            },
            integrator: Integrator::new(1e-4),
        }
    }

    /// Integrates on to `t_end`, as one fmi2DoStep does.
    pub fn advance_to(&mut self, t_end: f64) {
        advance(
            &self.car,
            &mut self.mode,
            &mut self.t,
            &mut self.y,
            t_end,
            &self.tolerances,
            &mut self.integrator,
            &mut NoObserver,
        )
        .unwrap();
    }
}

#[path = "../../src/bin/fmu/importer.rs"]
pub mod importer;
use mr_suspension::models::quarter_car::{GUID, vr};

/// The cdylib cargo built with the rlib the example links (target/<profile>/deps).
pub fn library() -> importer::Binary {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap().parent().unwrap().join("deps");
    importer::Binary::load(&deps.join("libmr_suspension.so")).unwrap()
}

/// QuarterCar.fmu through its C API, initialized on the built-in road
/// (`control` 0 passive at 0.5 A, 1 skyhook), ready for its first step.
pub fn quarter_car<'a>(
    binary: &'a importer::Binary,
    control: i32,
    amplitude: f64,
    frequency: f64,
    tolerance: f64,
) -> importer::Instance<'a> {
    let mut s = importer::Instance::new(binary, "example", GUID, None, false).unwrap();
    s.set_integer(&[vr::CONTROL], &[control]);
    s.set_real(
        &[
            vr::ROAD_AMPLITUDE,
            vr::ROAD_FREQUENCY,
            vr::I_PASSIVE,
            vr::TOLERANCE,
        ],
        &[amplitude, frequency, 0.5, tolerance],
    );
    s.setup_experiment(0.0, None);
    s.enter_initialization_mode();
    s.exit_initialization_mode();
    s
}
