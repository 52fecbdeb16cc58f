//! Fig. 3 experiment: MRDamper.fmu driven by a sine stroke at constant
//! current; the last full cycle of each run is its force-velocity loop.

use crate::measure::range;
use crate::run::{Unpacked, damper_sine};

/// Stroke amplitude of every run (m).
pub const AMPLITUDE: f64 = 6.25e-3;
/// Fig. 3a: the currents (A), at one frequency (Hz).
pub const FIG3A_FREQUENCY: f64 = 5.0;
pub const FIG3A_CURRENTS: [f64; 7] = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5];
/// Fig. 3b: the frequencies (Hz), at one current (A).
pub const FIG3B_CURRENT: f64 = 0.75;
pub const FIG3B_FREQUENCIES: [f64; 5] = [1.0, 2.5, 5.0, 7.5, 10.0];
/// Communication points per cycle, and the cycles run before the loop is kept.
const POINTS_PER_CYCLE: usize = 500;
const CYCLES: f64 = 3.0;

/// One f-v loop: the last full cycle of a run.
pub struct Loop {
    pub label: String,
    /// (v, f) at the communication points.
    pub points: Vec<(f64, f64)>,
}

impl Loop {
    /// The smallest and the largest force of the loop.
    pub fn force_range(&self) -> (f64, f64) {
        range(self.points.iter().map(|p| p.1))
    }
}

/// Runs a few cycles and keeps the last one as (v, f) points.
fn damper_loop(
    fmu: &Unpacked,
    frequency: f64,
    current: f64,
    label: String,
) -> Result<Loop, String> {
    let period = 1.0 / frequency;
    let step = period / POINTS_PER_CYCLE as f64;
    let rows = damper_sine(fmu, AMPLITUDE, frequency, current, CYCLES * period, step)?;
    let start = rows.len() - (POINTS_PER_CYCLE + 1);
    Ok(Loop {
        label,
        points: rows[start..].iter().map(|r| (r[2], r[3])).collect(),
    })
}

/// Fig. 3a: one loop per current.
pub fn fig3a(fmu: &Unpacked) -> Result<Vec<Loop>, String> {
    FIG3A_CURRENTS
        .iter()
        .map(|&current| damper_loop(fmu, FIG3A_FREQUENCY, current, format!("{current} A")))
        .collect()
}

/// Fig. 3b: one loop per frequency.
pub fn fig3b(fmu: &Unpacked) -> Result<Vec<Loop>, String> {
    FIG3B_FREQUENCIES
        .iter()
        .map(|&frequency| damper_loop(fmu, frequency, FIG3B_CURRENT, format!("{frequency} Hz")))
        .collect()
}
