//! The road under the tire: a sine plus a profile given to second order about a time.

use crate::physics::elementary::sin_cos_turns;

/// The road under the tire: a sine `amplitude sin(2 pi frequency t)` plus a
/// profile given to second order about `input_time`: its displacement and the
/// displacement's rate there, and a velocity with its rate. The velocity, which
/// the tire damping sees, is given apart from the displacement's rate, so the
/// two may disagree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Road {
    pub amplitude: f64,
    pub frequency: f64,
    pub input_time: f64,
    pub input_displacement: f64,
    pub input_displacement_rate: f64,
    pub input_velocity: f64,
    pub input_acceleration: f64,
}

impl Road {
    /// `(x_i, v_i, a_i)` at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let (x, _, v, a) = self.with_rates(t);
        (x, v, a)
    }

    /// `(x_i, dx_i/dt, v_i, dv_i/dt)`: the displacement's own rate differs
    /// from the velocity where the profile's displacement rate and velocity do.
    /// Always inlined: the callers use some of the four results, and the sine
    /// and cosine then start as soon as `t` is known.
    #[inline(always)]
    pub fn with_rates(&self, t: f64) -> (f64, f64, f64, f64) {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        // A road without the sine (the profile alone) skips the trigonometry. The phase is
        // reduced in turns, `f t`, exactly (see `sin_cos_turns`), not as `w t` in radians.
        let (sin, cos) = if self.amplitude != 0.0 {
            sin_cos_turns(self.frequency * t)
        } else {
            (0.0, 0.0)
        };
        let tau = t - self.input_time;
        let x = self.amplitude * sin
            + self.input_displacement
            + self.input_displacement_rate * tau
            + 0.5 * self.input_acceleration * tau * tau;
        let v = self.amplitude * w * cos + self.input_velocity + self.input_acceleration * tau;
        let a = -self.amplitude * w * w * sin + self.input_acceleration;
        let dx =
            self.amplitude * w * cos + self.input_displacement_rate + self.input_acceleration * tau;
        (x, dx, v, a)
    }
}
