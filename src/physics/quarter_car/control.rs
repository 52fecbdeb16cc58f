//! The control law (skyhook on-off, eq. 8, or a constant passive current) and
//! the damper force it gives on either side of `v = 0`.
//!
//! Conventions: docs/MODEL.md#skyhook-switch, docs/MODEL.md#passive-control.

use super::index::*;
use super::{QuarterCar, Side, State};
use crate::physics::mr_damper::{
    Branch, CurrentFactors, current_factors, damper_force_from_factors, damper_force_value,
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// A constant coil current, A.
    Passive { current: f64 },
    /// Eq. 8: `i = min(gain |v_s|, max_current)` while `v_s (v_s - v_u) >= 0`, else 0.
    Skyhook { gain: f64, max_current: f64 },
}

/// Whether eq. 8's current is on, off, or chattering at a lock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlState {
    Off = 0,
    On = 1,
    Locked = 2,
}

/// The damper force on one side of `v = 0` with its partial derivatives.
pub(super) struct Forces {
    pub(super) force: f64,
    pub(super) current: f64,
    pub(super) on: bool,
    /// df/d(v_u - v_s), df/dv_s through the current, df/dv_m.
    pub(super) dforce_dvelocity: f64,
    pub(super) dforce_dsprung_velocity: f64,
    pub(super) dforce_dpeak_velocity: f64,
}

impl QuarterCar {
    /// The damper's current factors for `current`, computed only when needed.
    fn factors(&self, current: f64) -> CurrentFactors {
        match (self.prepared.passive, self.control) {
            (Some(factors), _) => factors,
            (None, _) if current == 0.0 => self.prepared.off,
            (None, Control::Skyhook { max_current, .. }) if current == max_current => {
                self.prepared.saturated
            }
            _ => current_factors(&self.damper, current, &self.prepared.offsets),
        }
    }

    /// Eq. 8 on one side of `v = 0`: `(current, on, d current / d v_s)`.
    pub(super) fn current(&self, sprung_velocity: f64, side: Side) -> (f64, bool, f64) {
        match self.control {
            Control::Passive { current } => (current, true, 0.0),
            Control::Skyhook { gain, max_current } => {
                // v_s (v_s - v_u) = -v_s v >= 0, with the sign of v taken from the side.
                if -sprung_velocity * side.sign() >= 0.0 {
                    let i = gain * sprung_velocity.abs();
                    if i < max_current {
                        (i, true, gain * sprung_velocity.signum())
                    } else {
                        (max_current, true, 0.0)
                    }
                } else {
                    (0.0, false, 0.0)
                }
            }
        }
    }

    /// Whether the current reported with `current` and `on` counts as on.
    pub(super) fn control_state(&self, current: f64, on: bool) -> ControlState {
        if on && current > 0.0 || matches!(self.control, Control::Passive { .. }) {
            ControlState::On
        } else {
            ControlState::Off
        }
    }

    pub(super) fn forces(&self, y: &State, branch: Branch, side: Side, velocity: f64) -> Forces {
        let (current, on, dcurrent) = self.current(y[V_S], side);
        let peak = y[PEAK_VELOCITY].max(0.0);
        let factors = self.factors(current);
        let d = damper_force_from_factors(&self.damper, velocity, &factors, peak, branch);
        Forces {
            force: d.force,
            current,
            on,
            dforce_dvelocity: d.dforce_dvelocity,
            dforce_dsprung_velocity: d.dforce_dcurrent * dcurrent,
            dforce_dpeak_velocity: if y[PEAK_VELOCITY] > 0.0 {
                d.dforce_dpeak_velocity
            } else {
                0.0
            },
        }
    }

    /// The damper force alone (the right-hand side needs no derivatives).
    pub(super) fn force_value(&self, y: &State, branch: Branch, side: Side, velocity: f64) -> f64 {
        // The prepared factors where the skyhook current is off or saturated
        // (most of the time), as forces() uses: the same values.
        let factors = self.factors(self.current(y[V_S], side).0);
        damper_force_value(
            &self.damper,
            velocity,
            &factors,
            y[PEAK_VELOCITY].max(0.0),
            branch,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::car;
    use super::*;

    #[test]
    fn skyhook_current_follows_eq_8() {
        let q = car(Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        });
        // v_s = 0.05 up; on in rebound (v < 0: v_s (v_s - v_u) > 0), off in compression.
        assert_eq!(
            q.current(0.05, Side::Rebound),
            (0.35000000000000003, true, 7.0)
        );
        assert_eq!(q.current(0.05, Side::Compression).0, 0.0);
        // Limited to 1 A.
        assert_eq!(q.current(-0.5, Side::Compression), (1.0, true, 0.0));
    }
}
