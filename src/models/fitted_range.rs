//! The range the damper's parameters were fitted on, and the watch that
//! reports, under `logRangeWarnings`, each excursion of an input or result
//! from it: one message when a quantity leaves its range, none while it stays
//! out, another once it has come back and leaves again.
//!
//! The paper fits Table 1 on 6.25 mm strokes: at 5 Hz (peak velocity
//! 0.196 m/s) from 0 to 1.5 A, and at several frequencies at 0.75 A. So the
//! current's range is 0 to 1.5 A, and the velocity's and the peak velocity's
//! is 0.2 m/s in magnitude. The force has a physical bound instead of a fitted
//! range: five times the largest force within the fitted range (held by
//! `force_bound_is_five_times_the_fitted_forces`), beyond which no damper of
//! this size can push.
//!
//! Conventions: docs/MODEL.md#range-of-validity.

use fmu_runtime::log_categories::LogCategory;
use fmu_runtime::model::Events;
use fmu_runtime::state::{StateError, StateReader, StateWriter};

/// An interval a quantity is expected in, with its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub low: f64,
    pub high: f64,
    pub unit: &'static str,
    /// What the interval is, for the message.
    pub what: &'static str,
}

impl Range {
    fn contains(&self, value: f64) -> bool {
        (self.low..=self.high).contains(&value)
    }
}

const FITTED: &str = "the range the damper was fitted on";

/// Coil current.
pub const CURRENT: Range = Range {
    low: 0.0,
    high: 1.5,
    unit: "A",
    what: FITTED,
};

/// Relative piston velocity.
pub const VELOCITY: Range = Range {
    low: -0.2,
    high: 0.2,
    unit: "m/s",
    what: FITTED,
};

/// Peak velocity `v_m` (the filter's output).
pub const PEAK_VELOCITY: Range = Range {
    low: 0.0,
    high: 0.2,
    unit: "m/s",
    what: FITTED,
};

/// Damper force.
pub const FORCE: Range = Range {
    low: -FORCE_BOUND,
    high: FORCE_BOUND,
    unit: "N",
    what: "the damper's physical bound",
};

/// N; see the file's opening.
const FORCE_BOUND: f64 = 6000.0;

/// The watched quantities' ranges, in the order of their values in
/// [`Excursions::check`]: velocity, current, peak velocity, force.
static RANGES: [Range; 4] = [VELOCITY, CURRENT, PEAK_VELOCITY, FORCE];

/// Which watched quantities are out of their range: bit `k` for the `k`-th
/// of [`RANGES`]. Part of the model's committed state, so that a restored
/// state neither repeats nor loses a warning.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Excursions(u8);

impl Excursions {
    /// Updates the flags for the quantities' `values` at communication point
    /// `time` (named `names` in the model) and reports each that has just left
    /// its range. The flags follow the values whether or not the category is
    /// on, so switching it on later reports only new excursions.
    pub fn check(
        &mut self,
        time: f64,
        names: &[&'static str; 4],
        values: [f64; 4],
        events: &mut Events,
    ) {
        for (k, (range, value)) in RANGES.iter().zip(values).enumerate() {
            let bit = 1 << k;
            if range.contains(value) {
                self.0 &= !bit;
            } else if self.0 & bit == 0 {
                self.0 |= bit;
                let name = names[k];
                events.record_under(LogCategory::RangeWarnings, || {
                    format!(
                        "t = {time} s: {name} = {value} {unit} left {what}, [{low}, {high}] {unit}; reported again once it has come back",
                        unit = range.unit,
                        what = range.what,
                        low = range.low,
                        high = range.high,
                    )
                });
            }
        }
    }

    pub fn write(&self, out: &mut StateWriter) {
        out.u8(self.0);
    }

    pub fn read(input: &mut StateReader) -> Result<Self, StateError> {
        match input.u8()? {
            bits if bits < 1 << 4 => Ok(Self(bits)),
            _ => Err(StateError::Invalid("range excursion flags")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::mr_damper::{Branch, DamperParameters, damper_force};

    #[test]
    fn force_bound_is_five_times_the_fitted_forces() {
        let p = DamperParameters::TABLE_1;
        let mut largest: f64 = 0.0;
        let steps = 40;
        for a in 0..=steps {
            let v = VELOCITY.low + (VELOCITY.high - VELOCITY.low) * a as f64 / steps as f64;
            for b in 0..=steps {
                let i = CURRENT.high * b as f64 / steps as f64;
                for c in 0..=steps {
                    let v_m = PEAK_VELOCITY.high * c as f64 / steps as f64;
                    for branch in [Branch::Accelerating, Branch::Decelerating] {
                        largest = largest.max(damper_force(&p, v, i, v_m, branch).force.abs());
                    }
                }
            }
        }
        assert!(
            (4.5..=5.5).contains(&(FORCE_BOUND / largest)),
            "largest fitted force {largest} N"
        );
    }

    #[test]
    fn one_message_per_excursion() {
        let mut events = Events::new(true);
        let mut excursions = Excursions::default();
        for (t, v) in [(0.0, 0.1), (1.0, 0.3), (2.0, 0.4), (3.0, 0.1), (4.0, -0.5)] {
            excursions.check(t, &["v", "i", "v_m", "f"], [v, 1.0, 0.1, 0.0], &mut events);
        }
        let messages: Vec<&str> = events.messages().iter().map(|(_, m)| m.as_str()).collect();
        assert_eq!(messages.len(), 2, "{messages:?}");
        assert!(messages[0].starts_with("t = 1 s: v = 0.3 m/s left"));
        assert!(messages[0].contains("[-0.2, 0.2] m/s"));
        assert!(messages[1].starts_with("t = 4 s: v = -0.5 m/s"));
        assert_eq!(excursions, Excursions(1));
    }
}
