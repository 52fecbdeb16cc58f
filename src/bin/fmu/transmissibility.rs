//! Fig. 9 experiment: QuarterCar.fmu on its built-in sine road, swept over the
//! road frequency under three controllers and two amplitudes in parallel (one
//! FMU instance per run), and the transmissibility each run measures.
//!
//! Definitions: docs/MODEL.md#transmissibility-fig-9.

use crate::measure::{
    Window, harmonic, mean, peak_to_peak_solver, range, relative_change, switches,
};
use crate::run::{QuarterCarRun, Sample, Unpacked, quarter_car_run};
use mr_suspension::models::quarter_car::{Variables, vr};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::LazyLock;
use std::time::Instant;

/// Communication step of the quarter-car runs.
pub const STEP: f64 = 1e-3;
/// Values of QuarterCar.fmu's `control` parameter.
pub const CONTROL_PASSIVE: i32 = 0;
pub const CONTROL_SKYHOOK: i32 = 1;

pub struct Controller {
    pub name: String,
    pub control: i32,
    pub i_passive: f64,
    pub k_sky: f64,
}

impl Controller {
    /// A constant coil current; the skyhook gain, unused, stays as declared.
    fn passive(i_passive: f64) -> Self {
        Self {
            name: format!("passive {i_passive} A"),
            control: CONTROL_PASSIVE,
            i_passive,
            k_sky: Variables::default().k_sky,
        }
    }

    /// Eq. 8 with the declared gain; the passive current, unused, stays as declared.
    fn skyhook() -> Self {
        let declared = Variables::default();
        Self {
            name: format!("skyhook k = {}", declared.k_sky),
            control: CONTROL_SKYHOOK,
            i_passive: declared.i_passive,
            k_sky: declared.k_sky,
        }
    }

    /// QuarterCar.fmu under this controller on the built-in sine, 1 ms steps.
    fn run(
        &self,
        fmu: &Unpacked,
        amplitude: f64,
        frequency: f64,
        stop: f64,
    ) -> Result<QuarterCarRun, String> {
        quarter_car_run(
            fmu,
            &[
                (vr::ROAD_AMPLITUDE, amplitude),
                (vr::ROAD_FREQUENCY, frequency),
                (vr::I_PASSIVE, self.i_passive),
                (vr::K_SKY, self.k_sky),
            ],
            &[(vr::CONTROL, self.control)],
            &[],
            stop,
            STEP,
        )
    }
}

/// The paper's lower passive current. Its higher one and its skyhook gain are
/// the FMU's declared `i_passive` and `k_sky`.
const LOW_CURRENT: f64 = 0.2;

/// Indices into `CONTROLLERS`.
pub const PASSIVE_LOW: usize = 0;
pub const PASSIVE_HIGH: usize = 1;
pub const SKYHOOK: usize = 2;

pub static CONTROLLERS: LazyLock<[Controller; 3]> = LazyLock::new(|| {
    [
        Controller::passive(LOW_CURRENT),
        Controller::passive(Variables::default().i_passive),
        Controller::skyhook(),
    ]
});

/// Road amplitudes A of x_i = A sin(2 pi f t).
pub const AMPLITUDES: [f64; 2] = [0.0125, 0.025];

/// Every curve of the sweep, as (controller index, amplitude), in the order
/// the tables list them.
pub fn curves() -> impl Iterator<Item = (usize, f64)> {
    (0..CONTROLLERS.len()).flat_map(|c| AMPLITUDES.into_iter().map(move |a| (c, a)))
}

/// Two measurement windows whose measures differ by more than this are flagged.
pub const STEADY_TOLERANCE: f64 = 0.03;
/// Frequencies at which the paper places the resonances; the sweep includes them.
pub const SPRUNG_MODE: f64 = 1.2;
pub const UNSPRUNG_MODE: f64 = 10.5;

/// The sweep's frequencies and how long each run is: a transient, then two
/// windows of whole cycles.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// The lowest and the highest frequency of the log-spaced grid.
    pub lowest: f64,
    pub highest: f64,
    pub log_frequencies: usize,
    /// Transient before the first window (at least; rounded up to whole cycles).
    pub settle: f64,
    /// Shortest window; a window has at least `min_cycles` cycles.
    pub min_window: f64,
    pub min_cycles: usize,
}

pub const PLAN: Plan = Plan {
    lowest: 0.5,
    highest: 20.0,
    log_frequencies: 60,
    settle: 10.0,
    min_window: 1.0,
    min_cycles: 2,
};

impl Plan {
    pub fn frequencies(&self) -> Vec<f64> {
        let (lo, hi) = (self.lowest, self.highest);
        let n = self.log_frequencies;
        let mut f: Vec<f64> = (0..n)
            .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
            .collect();
        f.extend([SPRUNG_MODE, UNSPRUNG_MODE]);
        f.sort_by(f64::total_cmp);
        f.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        f
    }
    pub fn cycles(&self, frequency: f64) -> usize {
        self.min_cycles
            .max((self.min_window * frequency).ceil() as usize)
    }
    /// Start of the first window: whole cycles after the transient.
    pub fn start(&self, frequency: f64) -> f64 {
        (self.settle * frequency).ceil() / frequency
    }
    pub fn stop(&self, frequency: f64) -> f64 {
        self.start(frequency) + 2.0 * self.cycles(frequency) as f64 / frequency + 2.0 * STEP
    }
}

/// What one window of a run measures.
#[derive(Clone, Copy, Debug)]
pub struct WindowMeasures {
    /// Mean filtered peak velocity v_m (m/s).
    pub v_m: f64,
    /// Peak-to-peak sprung acceleration from the solver's extremes over
    /// 2 A w^2, and its first harmonic over A w^2: the two transmissibilities.
    pub p2p: f64,
    pub h1: f64,
}

fn measure_window(rows: &[Sample], w: Window, amplitude: f64, frequency: f64) -> WindowMeasures {
    // A w^2: the amplitude of the road's acceleration.
    let road = amplitude * (2.0 * PI * frequency).powi(2);
    WindowMeasures {
        v_m: mean(rows, w, |r| r.v_m),
        p2p: peak_to_peak_solver(rows, w) / (2.0 * road),
        h1: harmonic(rows, w, frequency, |r| r.a_s) / road,
    }
}

/// The two transmissibility measures of a point.
#[derive(Clone, Copy, PartialEq)]
pub enum Measure {
    PeakToPeak,
    FirstHarmonic,
}

pub const MEASURES: [Measure; 2] = [Measure::PeakToPeak, Measure::FirstHarmonic];

impl Measure {
    pub fn name(self) -> &'static str {
        match self {
            Measure::PeakToPeak => "peak-to-peak",
            Measure::FirstHarmonic => "first harmonic",
        }
    }
    pub fn value(self) -> fn(&Point) -> f64 {
        match self {
            Measure::PeakToPeak => Point::p2p_ratio,
            Measure::FirstHarmonic => Point::h1_ratio,
        }
    }
}

pub struct Point {
    pub controller: usize,
    pub amplitude: f64,
    pub frequency: f64,
    pub cycles: usize,
    /// Measures in the first and the second window.
    pub p2p: [f64; 2],
    pub h1: [f64; 2],
    /// Mean filtered peak velocity v_m in each window (m/s).
    pub v_m: [f64; 2],
    /// Switches the solver located per cycle in the second window.
    pub switches_per_cycle: f64,
    pub steps: usize,
    pub internal_steps: i32,
    pub events: i32,
    pub seconds: f64,
    pub error: Option<String>,
}

impl Point {
    /// Peak-to-peak transmissibility (second window).
    pub fn p2p_ratio(&self) -> f64 {
        self.p2p[1]
    }
    /// First-harmonic transmissibility (second window).
    pub fn h1_ratio(&self) -> f64 {
        self.h1[1]
    }
    pub fn p2p_change(&self) -> f64 {
        relative_change(self.p2p[0], self.p2p[1])
    }
    pub fn h1_change(&self) -> f64 {
        relative_change(self.h1[0], self.h1[1])
    }
    pub fn steady(&self) -> bool {
        self.error.is_none()
            && self.p2p_change() <= STEADY_TOLERANCE
            && self.h1_change() <= STEADY_TOLERANCE
    }
}

pub struct Sweep {
    pub plan: Plan,
    pub frequencies: Vec<f64>,
    pub points: Vec<Point>,
    pub wall_seconds: f64,
    pub steps: usize,
    pub threads: usize,
}

impl Sweep {
    /// The curve of one controller and amplitude, in frequency order.
    pub fn curve(&self, controller: usize, amplitude: f64) -> Vec<&Point> {
        let mut c: Vec<&Point> = self
            .points
            .iter()
            .filter(|p| p.controller == controller && p.amplitude == amplitude)
            .collect();
        c.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
        c
    }
    pub fn at(&self, controller: usize, amplitude: f64, frequency: f64) -> Option<&Point> {
        self.points.iter().find(|p| {
            p.controller == controller
                && p.amplitude == amplitude
                && (p.frequency - frequency).abs() < 1e-9
        })
    }
    /// A measure at a grid frequency; NaN if the sweep has no such point.
    pub fn value_at(
        &self,
        controller: usize,
        amplitude: f64,
        measure: Measure,
        frequency: f64,
    ) -> f64 {
        self.at(controller, amplitude, frequency)
            .map_or(f64::NAN, |p| measure.value()(p))
    }
    /// The runs that were not steady, failed ones included, by controller,
    /// amplitude and frequency.
    pub fn unsteady(&self) -> Vec<&Point> {
        let mut points: Vec<&Point> = self.points.iter().filter(|p| !p.steady()).collect();
        points.sort_by(|a, b| {
            a.controller
                .cmp(&b.controller)
                .then(a.amplitude.total_cmp(&b.amplitude))
                .then(a.frequency.total_cmp(&b.frequency))
        });
        points
    }
}

fn run_point(
    fmu: &Unpacked,
    plan: &Plan,
    controller: usize,
    amplitude: f64,
    frequency: f64,
) -> Point {
    let c = &CONTROLLERS[controller];
    let started = Instant::now();
    let cycles = plan.cycles(frequency);
    let stop = plan.stop(frequency);
    let mut point = Point {
        controller,
        amplitude,
        frequency,
        cycles,
        p2p: [f64::NAN; 2],
        h1: [f64::NAN; 2],
        v_m: [f64::NAN; 2],
        switches_per_cycle: f64::NAN,
        steps: (stop / STEP).round() as usize,
        internal_steps: 0,
        events: 0,
        seconds: 0.0,
        error: None,
    };
    let result = c.run(fmu, amplitude, frequency, stop);
    match result {
        Ok(run) => {
            let first = Window::new(plan.start(frequency), cycles, frequency, STEP);
            let second = first.next(cycles, frequency, STEP);
            for (k, w) in [first, second].into_iter().enumerate() {
                let m = measure_window(&run.rows, w, amplitude, frequency);
                point.p2p[k] = m.p2p;
                point.h1[k] = m.h1;
                point.v_m[k] = m.v_m;
            }
            point.switches_per_cycle = switches(&run.rows, second) as f64 / cycles as f64;
            point.internal_steps = run.internal_steps;
            point.events = run.events;
        }
        Err(e) => point.error = Some(e),
    }
    point.seconds = started.elapsed().as_secs_f64();
    point
}

pub fn sweep(fmu: &Unpacked, plan: Plan) -> Sweep {
    let frequencies = plan.frequencies();
    let mut jobs: Vec<(usize, f64, f64)> = Vec::new();
    for (controller, amplitude) in curves() {
        for &frequency in &frequencies {
            jobs.push((controller, amplitude, frequency));
        }
    }
    // Longest runs first, so that the threads finish together.
    jobs.sort_by(|a, b| plan.stop(b.2).total_cmp(&plan.stop(a.2)));
    let started = Instant::now();
    let points: Vec<Point> = jobs
        .par_iter()
        .map(|&(c, a, f)| run_point(fmu, &plan, c, a, f))
        .collect();
    let wall_seconds = started.elapsed().as_secs_f64();
    let steps = points.iter().map(|p| p.steps).sum();
    Sweep {
        plan,
        frequencies,
        points,
        wall_seconds,
        steps,
        threads: rayon::current_num_threads(),
    }
}

/// An unsteady point run for longer: the spread of its measures over
/// consecutive windows shows whether it is a slow transient or a lasting
/// (quasi-periodic) motion.
pub struct LongRun {
    pub controller: usize,
    pub amplitude: f64,
    pub frequency: f64,
    /// Per window: its start time and its measures.
    pub windows: Vec<(f64, WindowMeasures)>,
    pub error: Option<String>,
}

pub const LONG_STOP: f64 = 60.0;

impl LongRun {
    pub fn v_m_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.1.v_m))
    }
    pub fn p2p_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.1.p2p))
    }
    pub fn h1_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.1.h1))
    }
    /// Period of the slow oscillation of the window means of v_m, from its
    /// upward crossings of their average; None with fewer than two.
    pub fn slow_period(&self) -> Option<f64> {
        let n = self.windows.len() as f64;
        let avg = self.windows.iter().map(|w| w.1.v_m).sum::<f64>() / n;
        let ups: Vec<f64> = self
            .windows
            .windows(2)
            .filter(|p| p[0].1.v_m < avg && p[1].1.v_m >= avg)
            .map(|p| p[1].0)
            .collect();
        (ups.len() >= 2).then(|| (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64)
    }
}

/// For each controller and amplitude, its least steady point, run to
/// `LONG_STOP` and measured over every window after the transient.
pub fn long_runs(fmu: &Unpacked, sweep: &Sweep) -> Vec<LongRun> {
    let mut picks = Vec::new();
    for (c, a) in curves() {
        let worst = sweep
            .curve(c, a)
            .into_iter()
            .filter(|p| p.error.is_none() && !p.steady())
            .max_by(|x, y| {
                x.p2p_change()
                    .max(x.h1_change())
                    .total_cmp(&y.p2p_change().max(y.h1_change()))
            });
        if let Some(p) = worst {
            picks.push((c, a, p.frequency));
        }
    }
    let plan = sweep.plan;
    picks
        .par_iter()
        .map(|&(controller, amplitude, frequency)| {
            let c = &CONTROLLERS[controller];
            let mut long = LongRun {
                controller,
                amplitude,
                frequency,
                windows: Vec::new(),
                error: None,
            };
            let run = c.run(fmu, amplitude, frequency, LONG_STOP);
            match run {
                Ok(run) => {
                    let cycles = plan.cycles(frequency);
                    let mut w = Window::new(plan.start(frequency), cycles, frequency, STEP);
                    while w.end < run.rows.len() {
                        long.windows.push((
                            w.start as f64 * STEP,
                            measure_window(&run.rows, w, amplitude, frequency),
                        ));
                        w = w.next(cycles, frequency, STEP);
                    }
                }
                Err(e) => long.error = Some(e),
            }
            long
        })
        .collect()
}
