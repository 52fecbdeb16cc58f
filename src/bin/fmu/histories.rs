//! Figs. 5-8 experiment: the skyhook quarter car at the paper's conditions
//! (2.5 Hz, 2.5 cm sine road) as declared and with one parameter changed, and
//! the measures over the last cycles of each run (the cycles the figures show).
//!
//! Definitions: docs/MODEL.md#mean-and-symmetric-models.

use crate::measure::{
    Window, harmonic, mean, peak_to_peak_samples, peak_to_peak_solver, share, std_dev, switches,
};
use crate::run::{QuarterCarRun, Sample, Unpacked, quarter_car_run};
use crate::transmissibility::{CONTROL_SKYHOOK, STEP};
use mr_suspension::models::quarter_car::{Variables, vr};
use rayon::prelude::*;
use std::sync::LazyLock;

pub const FREQUENCY: f64 = 2.5;
pub const AMPLITUDE: f64 = 0.025;
/// The runs last this long; the figures show the last `SHOWN_CYCLES` cycles.
pub const STOP: f64 = 12.0;
pub const SHOWN_CYCLES: usize = 4;
/// The high-frequency part of a_s: above this harmonic of the road.
pub const HF_ABOVE_HARMONIC: usize = 10;

/// The parameters a case sets; the rest keep their declared values.
#[derive(Clone, Copy)]
pub struct Case {
    pub k_sky: f64,
    pub hysteresis: bool,
    pub f_c: f64,
}

/// "hysteretic" or "mean model".
pub fn model_name(hysteresis: bool) -> &'static str {
    if hysteresis {
        "hysteretic"
    } else {
        "mean model"
    }
}

impl Case {
    fn declared() -> Self {
        let d = Variables::default();
        Self {
            k_sky: d.k_sky,
            hysteresis: d.hysteresis,
            f_c: d.f_c,
        }
    }
    pub fn label(&self) -> String {
        format!(
            "{}, k = {}, f_c = {} Hz",
            model_name(self.hysteresis),
            self.k_sky,
            self.f_c
        )
    }
    /// Suffix of the case's CSV columns: the model, the gain, and the
    /// cut-off where it is not the declared one.
    pub fn key(&self) -> String {
        let model = if self.hysteresis {
            "hysteretic"
        } else {
            "mean"
        };
        let mut key = format!("{model}_k{}", self.k_sky);
        if self.f_c != Case::declared().f_c {
            key.push_str(&format!("_fc{}", self.f_c));
        }
        key
    }
}

/// Indices into `CASES`.
pub const HYSTERETIC: usize = 0;
pub const MEAN: usize = 1;
pub const WEAK_FILTER: usize = 2;
pub const LOW_GAIN: usize = 3;

/// The declared model (hysteretic, the paper's gain and filter), then the
/// mean model, a much weaker filter and a smaller gain.
pub static CASES: LazyLock<[Case; 4]> = LazyLock::new(|| {
    let declared = Case::declared();
    [
        declared,
        Case {
            hysteresis: false,
            ..declared
        },
        Case {
            f_c: 5.0,
            ..declared
        },
        Case {
            k_sky: 3.0,
            ..declared
        },
    ]
});

/// Measures over the shown cycles of one run.
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    /// Peak-to-peak sprung acceleration from the solver's extremes, and from
    /// the 1 ms samples (m/s2).
    pub a_p2p_solver: f64,
    pub a_p2p_samples: f64,
    /// First-harmonic amplitude of a_s (m/s2).
    pub a_h1: f64,
    /// a_p2p_solver / (2 a_h1): 1 for a pure sine; the spikes raise it.
    pub crest: f64,
    /// RMS of a_s above harmonic `HF_ABOVE_HARMONIC`, from the samples.
    pub a_hf_rms: f64,
    pub switches_per_cycle: f64,
    /// Share of the time off, on and locked.
    pub state_share: [f64; 3],
    pub i_mean: f64,
    pub i_sq_mean: f64,
    pub x_s_mean: f64,
    pub x_s_h1: f64,
    pub v_s_h1: f64,
    pub v_rel_h1: f64,
    pub v_m_mean: f64,
    pub v_m_std: f64,
    pub v_m_raw_mean: f64,
    pub v_m_raw_std: f64,
    pub v_m_raw_max: f64,
}

pub struct History {
    pub run: Result<QuarterCarRun, String>,
    pub metrics: Option<Metrics>,
}

pub fn window() -> Window {
    Window::new(
        STOP - SHOWN_CYCLES as f64 / FREQUENCY,
        SHOWN_CYCLES,
        FREQUENCY,
        STEP,
    )
}

fn metrics(rows: &[Sample]) -> Metrics {
    let w = window();
    let a_h1 = harmonic(rows, w, FREQUENCY, |r| r.a_s);
    let a_p2p_solver = peak_to_peak_solver(rows, w);
    let variance = std_dev(rows, w, |r| r.a_s).powi(2);
    let low: f64 = (1..=HF_ABOVE_HARMONIC)
        .map(|h| {
            let amplitude = harmonic(rows, w, h as f64 * FREQUENCY, |r| r.a_s);
            amplitude * amplitude / 2.0
        })
        .sum();
    let part = w.rows(rows);
    Metrics {
        a_p2p_solver,
        a_p2p_samples: peak_to_peak_samples(rows, w, |r| r.a_s),
        a_h1,
        crest: a_p2p_solver / (2.0 * a_h1),
        a_hf_rms: (variance - low).max(0.0).sqrt(),
        switches_per_cycle: switches(rows, w) as f64 / SHOWN_CYCLES as f64,
        state_share: [
            share(rows, w, |r| r.control_state == 0),
            share(rows, w, |r| r.control_state == 1),
            share(rows, w, |r| r.control_state == 2),
        ],
        i_mean: mean(rows, w, |r| r.i),
        i_sq_mean: mean(rows, w, |r| r.i * r.i),
        x_s_mean: mean(rows, w, |r| r.x_s),
        x_s_h1: harmonic(rows, w, FREQUENCY, |r| r.x_s),
        v_s_h1: harmonic(rows, w, FREQUENCY, |r| r.v_s),
        v_rel_h1: harmonic(rows, w, FREQUENCY, |r| r.v_rel),
        v_m_mean: mean(rows, w, |r| r.v_m),
        v_m_std: std_dev(rows, w, |r| r.v_m),
        v_m_raw_mean: mean(rows, w, |r| r.v_m_raw),
        v_m_raw_std: std_dev(rows, w, |r| r.v_m_raw),
        v_m_raw_max: part.iter().map(|r| r.v_m_raw).fold(0.0, f64::max),
    }
}

pub fn run_all(fmu: &Unpacked) -> Vec<History> {
    CASES
        .par_iter()
        .map(|c| {
            let run = quarter_car_run(
                fmu,
                &[
                    (vr::ROAD_AMPLITUDE, AMPLITUDE),
                    (vr::ROAD_FREQUENCY, FREQUENCY),
                    (vr::K_SKY, c.k_sky),
                    (vr::F_C, c.f_c),
                ],
                &[(vr::CONTROL, CONTROL_SKYHOOK)],
                &[(vr::HYSTERESIS, c.hysteresis)],
                STOP + STEP,
                STEP,
            );
            let metrics = run.as_ref().ok().map(|r| metrics(&r.rows));
            History { run, metrics }
        })
        .collect()
}

/// The samples of the shown cycles of a case's run.
pub fn shown(histories: &[History], case: usize) -> Result<&[Sample], String> {
    match &histories[case].run {
        Ok(run) => Ok(&run.rows[window().start..=window().end]),
        Err(e) => Err(format!("{}: {e}", CASES[case].label())),
    }
}
