//! Measures on the communication-point samples of a QuarterCar.fmu run, over
//! windows of whole road cycles.

use crate::run::Sample;
use std::f64::consts::PI;

/// Sample indices [start, end) covering `cycles` whole periods from `t0`
/// (to within one communication step).
#[derive(Clone, Copy, Debug)]
pub struct Window {
    pub start: usize,
    pub end: usize,
}

impl Window {
    pub fn new(t0: f64, cycles: usize, frequency: f64, step: f64) -> Self {
        let start = (t0 / step).round() as usize;
        let end = ((t0 + cycles as f64 / frequency) / step).round() as usize;
        Self { start, end }
    }
    pub fn next(&self, cycles: usize, frequency: f64, step: f64) -> Self {
        Self::new(self.end as f64 * step, cycles, frequency, step)
    }
    pub fn rows<'a>(&self, rows: &'a [Sample]) -> &'a [Sample] {
        &rows[self.start..self.end]
    }
}

/// Amplitude of the Fourier component at `frequency` of `value` sampled at
/// the communication points of the window: |(2/N) sum y_k e^{-i w t_k}|.
/// Over whole cycles this is the rectangle (= trapezoidal) rule, exact for
/// harmonics below the Nyquist frequency.
pub fn harmonic(rows: &[Sample], window: Window, frequency: f64, value: fn(&Sample) -> f64) -> f64 {
    let w = 2.0 * PI * frequency;
    let (mut re, mut im) = (0.0, 0.0);
    let part = window.rows(rows);
    for r in part {
        let y = value(r);
        re += y * (w * r.t).cos();
        im -= y * (w * r.t).sin();
    }
    2.0 * (re * re + im * im).sqrt() / part.len() as f64
}

/// Peak-to-peak sprung acceleration from a_s_max and a_s_min, which hold the
/// extremes at the solver's own points during the step that ended at each
/// sample: the steps ending at samples start+1 ..= end cover the window.
pub fn peak_to_peak_solver(rows: &[Sample], window: Window) -> f64 {
    let part = &rows[window.start + 1..=window.end.min(rows.len() - 1)];
    let hi = part
        .iter()
        .map(|r| r.a_s_max)
        .fold(f64::NEG_INFINITY, f64::max);
    let lo = part.iter().map(|r| r.a_s_min).fold(f64::INFINITY, f64::min);
    hi - lo
}

/// Peak-to-peak of `value` at the communication points only.
pub fn peak_to_peak_samples(rows: &[Sample], window: Window, value: fn(&Sample) -> f64) -> f64 {
    let (lo, hi) = range(window.rows(rows).iter().map(value));
    hi - lo
}

pub fn mean(rows: &[Sample], window: Window, value: fn(&Sample) -> f64) -> f64 {
    let part = window.rows(rows);
    part.iter().map(value).sum::<f64>() / part.len() as f64
}

pub fn std_dev(rows: &[Sample], window: Window, value: fn(&Sample) -> f64) -> f64 {
    let m = mean(rows, window, value);
    let part = window.rows(rows);
    (part.iter().map(|r| (value(r) - m).powi(2)).sum::<f64>() / part.len() as f64).sqrt()
}

/// Share of the window's samples for which `test` holds.
pub fn share(rows: &[Sample], window: Window, test: fn(&Sample) -> bool) -> f64 {
    let part = window.rows(rows);
    part.iter().filter(|r| test(r)).count() as f64 / part.len() as f64
}

/// Switches the solver located inside the window.
pub fn switches(rows: &[Sample], window: Window) -> i32 {
    rows[window.end.min(rows.len() - 1)].events - rows[window.start].events
}

/// |a - b| / |b|.
pub fn relative_change(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// a / b - 1: how much `a` is above (positive) or below `b`, relative to it.
pub fn signed_change(a: f64, b: f64) -> f64 {
    a / b - 1.0
}

/// The smallest and the largest of `values`.
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}
