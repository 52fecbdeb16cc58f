//! The road inputs between communication points: `x_r`, `v_r` are known at
//! communication points; inside a step `v_r` is extrapolated with its supplied
//! derivative, or else with its change over the last communication step, and
//! `x_r` with `v_r` (or its own supplied derivative) and that acceleration: a
//! smooth road fed at the communication points is followed to second order.

use super::Variables;
use crate::physics::quarter_car::Road;

/// What the extrapolation of the road inputs remembers between calls.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct RoadInputs {
    /// Supplied derivatives of x_r and v_r for the current communication point.
    pub(super) rates: [Option<f64>; 2],
    /// Time and `v_r` of the last communication point a step started from:
    /// without a supplied derivative, `v_r` is extrapolated with its change
    /// since then, so a road given as a table is followed to second order.
    pub(super) last_velocity: Option<(f64, f64)>,
}

impl RoadInputs {
    /// The road inputs as known at `time`, with the built-in sine.
    pub(super) fn road(&self, vars: &Variables, time: f64) -> Road {
        Road {
            amplitude: vars.road_amplitude,
            frequency: vars.road_frequency,
            input_time: time,
            input_displacement: vars.x_r,
            input_displacement_rate: self.rates[0].unwrap_or(vars.v_r),
            input_velocity: vars.v_r,
            input_acceleration: self.rates[1].unwrap_or_else(|| match self.last_velocity {
                Some((t0, v0)) if time > t0 => (vars.v_r - v0) / (time - t0),
                _ => 0.0,
            }),
        }
    }

    /// A step from `time` has ended: the supplied derivatives were for its
    /// start only, and its `v_r` is the one the next step's change is taken from.
    pub(super) fn step_taken(&mut self, vars: &Variables, time: f64) {
        self.rates = [None, None];
        self.last_velocity = Some((time, vars.v_r));
    }
}
