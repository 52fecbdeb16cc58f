//! Fig. 9: sprung-mass acceleration transmissibility of the quarter car, swept
//! over the road frequency in parallel (one FMU instance per run).

use crate::measure::{Window, harmonic, mean, peak_to_peak_solver, relative_change, switches};
use crate::plot::{Panel, Series, color, plot};
use crate::run::{QuarterCarRun, Unpacked, quarter_car_run};
use mr_suspension::models::quarter_car::vr;
use plotters::prelude::{BLACK, SeriesLabelPosition};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

pub struct Controller {
    pub name: &'static str,
    pub control: i32,
    pub i_passive: f64,
    pub k_sky: f64,
}

impl Controller {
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

pub const CONTROLLERS: [Controller; 3] = [
    Controller {
        name: "passive 0.2 A",
        control: 0,
        i_passive: 0.2,
        k_sky: 7.0,
    },
    Controller {
        name: "passive 0.5 A",
        control: 0,
        i_passive: 0.5,
        k_sky: 7.0,
    },
    Controller {
        name: "skyhook k = 7",
        control: 1,
        i_passive: 0.5,
        k_sky: 7.0,
    },
];

/// Road amplitudes A of x_i = A sin(2 pi f t).
pub const AMPLITUDES: [f64; 2] = [0.0125, 0.025];
/// Communication step.
pub const STEP: f64 = 1e-3;
/// Two measurement windows whose measures differ by more than this are flagged.
pub const STEADY_TOLERANCE: f64 = 0.03;
/// Frequencies at which the paper places the resonances.
pub const SPRUNG_MODE: f64 = 1.2;
pub const UNSPRUNG_MODE: f64 = 10.5;
/// The two modes are searched for below and above this frequency.
pub const MODE_SPLIT: f64 = 4.0;
/// "At resonance": within this factor of the paper's frequency.
pub const REGION: f64 = 1.5;

/// How long each run is: a transient, then two windows of whole cycles.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Transient before the first window (at least; rounded up to whole cycles).
    pub settle: f64,
    /// Shortest window; a window has at least `min_cycles` cycles.
    pub min_window: f64,
    pub min_cycles: usize,
    pub log_frequencies: usize,
}

pub const PLAN: Plan = Plan {
    settle: 10.0,
    min_window: 1.0,
    min_cycles: 2,
    log_frequencies: 60,
};

impl Plan {
    pub fn frequencies(&self) -> Vec<f64> {
        let (lo, hi) = (0.5f64, 20.0f64);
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
            let road = amplitude * (2.0 * PI * frequency).powi(2);
            let first = Window::new(plan.start(frequency), cycles, frequency, STEP);
            let second = first.next(cycles, frequency, STEP);
            for (k, w) in [first, second].into_iter().enumerate() {
                point.p2p[k] = peak_to_peak_solver(&run.rows, w) / (2.0 * road);
                point.h1[k] = harmonic(&run.rows, w, frequency, |r| r.a_s) / road;
                point.v_m[k] = mean(&run.rows, w, |r| r.v_m);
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
    for controller in 0..CONTROLLERS.len() {
        for amplitude in AMPLITUDES {
            for &frequency in &frequencies {
                jobs.push((controller, amplitude, frequency));
            }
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
    /// Per window: start time, mean v_m, peak-to-peak and first-harmonic ratios.
    pub windows: Vec<(f64, f64, f64, f64)>,
    pub error: Option<String>,
}

pub const LONG_STOP: f64 = 60.0;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

impl LongRun {
    pub fn v_m_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.1))
    }
    pub fn p2p_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.2))
    }
    pub fn h1_range(&self) -> (f64, f64) {
        range(self.windows.iter().map(|w| w.3))
    }
    /// Period of the slow oscillation of the window means of v_m, from its
    /// upward crossings of their average; None with fewer than two.
    pub fn slow_period(&self) -> Option<f64> {
        let n = self.windows.len() as f64;
        let avg = self.windows.iter().map(|w| w.1).sum::<f64>() / n;
        let ups: Vec<f64> = self
            .windows
            .windows(2)
            .filter(|p| p[0].1 < avg && p[1].1 >= avg)
            .map(|p| p[1].0)
            .collect();
        (ups.len() >= 2).then(|| (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64)
    }
}

/// For each controller and amplitude, its least steady point, run to
/// `LONG_STOP` and measured over every window after the transient.
pub fn long_runs(fmu: &Unpacked, sweep: &Sweep) -> Vec<LongRun> {
    let mut picks = Vec::new();
    for c in 0..CONTROLLERS.len() {
        for a in AMPLITUDES {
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
                    let road = amplitude * (2.0 * PI * frequency).powi(2);
                    let cycles = plan.cycles(frequency);
                    let mut w = Window::new(plan.start(frequency), cycles, frequency, STEP);
                    while w.end < run.rows.len() {
                        long.windows.push((
                            w.start as f64 * STEP,
                            mean(&run.rows, w, |r| r.v_m),
                            peak_to_peak_solver(&run.rows, w) / (2.0 * road),
                            harmonic(&run.rows, w, frequency, |r| r.a_s) / road,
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

/// A resonance peak of a curve inside a frequency band.
pub struct Peak {
    /// The grid frequency of the peak.
    pub grid: f64,
    /// Refined by a parabola through the peak and its two neighbours (in log f).
    pub refined: f64,
    pub value: f64,
    /// False if the curve has no local maximum inside the band: then `grid`
    /// and `value` are those of its largest value, on the band's edge.
    pub interior: bool,
}

/// The largest local maximum (larger than both grid neighbours) of a curve
/// inside `band`; failing that, the largest value, flagged as not interior.
pub fn peak(curve: &[&Point], measure: fn(&Point) -> f64, band: (f64, f64)) -> Option<Peak> {
    let all: Vec<(f64, f64)> = curve
        .iter()
        .map(|p| (p.frequency, measure(p)))
        .filter(|(_, v)| v.is_finite())
        .collect();
    let in_band = |f: f64| f >= band.0 && f <= band.1;
    let local = (1..all.len().saturating_sub(1))
        .filter(|&k| in_band(all[k].0) && all[k].1 > all[k - 1].1 && all[k].1 > all[k + 1].1)
        .max_by(|&a, &b| all[a].1.total_cmp(&all[b].1));
    let Some(k) = local else {
        let (grid, value) = all
            .iter()
            .copied()
            .filter(|(f, _)| in_band(*f))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        return Some(Peak {
            grid,
            refined: grid,
            value,
            interior: false,
        });
    };
    let (grid, value) = all[k];
    let (x0, x1, x2) = (all[k - 1].0.ln(), grid.ln(), all[k + 1].0.ln());
    let (y0, y1, y2) = (all[k - 1].1, value, all[k + 1].1);
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    let refined = (-b / (2.0 * a)).clamp(x0, x2).exp();
    Some(Peak {
        grid,
        refined,
        value,
        interior: true,
    })
}

/// Where the reported resonances are searched for.
pub fn sprung_band() -> (f64, f64) {
    (0.0, MODE_SPLIT)
}
pub fn unsprung_band() -> (f64, f64) {
    (MODE_SPLIT, f64::INFINITY)
}

/// The largest value of a curve within a factor `REGION` of `centre`: the
/// response "at resonance" that the claims compare, whether or not the curve
/// has a peak there.
pub fn region_max(curve: &[&Point], measure: fn(&Point) -> f64, centre: f64) -> Option<(f64, f64)> {
    curve
        .iter()
        .filter(|p| p.frequency >= centre / REGION && p.frequency <= centre * REGION)
        .map(|p| (p.frequency, measure(p)))
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

pub fn write_csv(path: &Path, sweep: &Sweep) -> Result<(), String> {
    let mut text = String::from(
        "controller,amplitude_m,frequency_Hz,window_cycles,p2p_ratio,p2p_ratio_window1,p2p_change,h1_ratio,h1_ratio_window1,h1_change,v_m_window1,v_m_window2,switches_per_cycle,steady,comm_steps,internal_steps,events,run_seconds,error\n",
    );
    for (c, controller) in CONTROLLERS.iter().enumerate() {
        for a in AMPLITUDES {
            for p in sweep.curve(c, a) {
                writeln!(
                    text,
                    "{},{},{:.6},{},{:.6},{:.6},{:.5},{:.6},{:.6},{:.5},{:.4},{:.4},{:.2},{},{},{},{},{:.3},{}",
                    controller.name,
                    a,
                    p.frequency,
                    p.cycles,
                    p.p2p[1],
                    p.p2p[0],
                    p.p2p_change(),
                    p.h1[1],
                    p.h1[0],
                    p.h1_change(),
                    p.v_m[0],
                    p.v_m[1],
                    p.switches_per_cycle,
                    p.steady(),
                    p.steps,
                    p.internal_steps,
                    p.events,
                    p.seconds,
                    p.error.as_deref().unwrap_or("").replace([',', '\n'], ";"),
                )
                .unwrap();
            }
        }
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn plot_sweep(path: &Path, sweep: &Sweep) -> Result<(), String> {
    type Measure = (&'static str, fn(&Point) -> f64);
    let measures: [Measure; 2] = [
        (
            "peak-to-peak (a_s_max/a_s_min, solver points)",
            Point::p2p_ratio,
        ),
        ("first harmonic (1 ms samples)", Point::h1_ratio),
    ];
    // One y range for all four panels, so that they compare at a glance.
    let values: Vec<f64> = sweep
        .points
        .iter()
        .flat_map(|p| [p.p2p_ratio(), p.h1_ratio()])
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min) / 1.3;
    let hi = values.iter().copied().fold(0.0, f64::max) * 1.3;
    let mut panels = Vec::new();
    for (name, measure) in measures {
        for a in AMPLITUDES {
            let mut panel = Panel::new(
                format!("{name}, A = {} cm", a * 100.0),
                "road frequency (Hz)",
                "sprung acceleration transmissibility",
            );
            panel.log_x = true;
            panel.log_y = true;
            panel.y_range = Some((lo, hi));
            panel.legend = SeriesLabelPosition::LowerLeft;
            for (c, controller) in CONTROLLERS.iter().enumerate() {
                let curve = sweep.curve(c, a);
                panel.series.push(
                    Series::line(
                        controller.name,
                        curve.iter().map(|p| (p.frequency, measure(p))).collect(),
                        color(c),
                    )
                    .with_dots(),
                );
                panel.crosses.extend(
                    curve
                        .iter()
                        .filter(|p| !p.steady())
                        .map(|p| (p.frequency, measure(p), BLACK)),
                );
            }
            panels.push(panel);
        }
    }
    plot(
        path,
        "Fig. 9: sprung-mass acceleration transmissibility, hysteretic damper (x: not steady, two windows differ by > 3 %)",
        &panels,
        (2, 2),
        (1300, 1000),
    )
}
