//! Peak velocity `v_m` of the damper stroke: eq. 6 and the paper's second-order low-pass
//! filter `H(s) = 1 / (s/wc + 1)^2` that smooths it.
//!
//! For a harmonic stroke eq. 6 is exactly the amplitude of the velocity; for the non-harmonic
//! strokes of a suspension it fluctuates within each cycle, which the filter removes. The
//! filter has unit DC gain and, being critically damped, a non-negative impulse response, so
//! a non-negative input gives a non-negative `v_m` from a state at rest.
//!
//! Conventions: docs/MODEL.md#peak-velocity-clamp, docs/MODEL.md#filter-update.

/// Eq. 6: the peak velocity `sqrt(v^2 - x a)` of a harmonic stroke through `(x, v, a)`.
///
/// Away from harmonic motion `v^2 - x a` can be negative; it is clamped at 0 because no
/// real amplitude fits it. A NaN is passed through rather than clamped, so that a bad
/// input is not hidden as a zero peak velocity.
pub fn instantaneous_peak_velocity(displacement: f64, velocity: f64, acceleration: f64) -> f64 {
    let square = velocity * velocity - displacement * acceleration;
    let clamped = if square <= 0.0 { 0.0 } else { square };
    clamped.sqrt()
}

/// Eq. 6 with its partial derivatives `(v_m, dv_m/dx, dv_m/dv, dv_m/da)`; where the clamp
/// holds `v_m` at 0 the partials are 0 (the derivative from inside the clamp).
pub fn instantaneous_peak_velocity_with_partials(
    displacement: f64,
    velocity: f64,
    acceleration: f64,
) -> (f64, f64, f64, f64) {
    let value = instantaneous_peak_velocity(displacement, velocity, acceleration);
    if value > 0.0 {
        let half_over = 0.5 / value;
        (
            value,
            -acceleration * half_over,
            2.0 * velocity * half_over,
            -displacement * half_over,
        )
    } else {
        (value, 0.0, 0.0, 0.0)
    }
}

/// State of `H(s) = 1 / (s/wc + 1)^2` (critically damped second-order low-pass, unit DC
/// gain), i.e. of `y'' + 2 wc y' + wc^2 y = wc^2 u`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakVelocityFilter {
    /// Filter output: the peak velocity `v_m` that eqs. 2-5 use, m/s.
    pub value: f64,
    /// Time derivative of `value`, m/s^2.
    pub rate: f64,
}

/// Above this `wc h` the closed forms `1 - (1 + q) e^{-q}` etc. lose no more than a few
/// digits; below it they cancel, and the series are used instead.
const SERIES_LIMIT: f64 = 1.0;

/// Terms of the series kept below [`SERIES_LIMIT`]: the last is `q^17 / 20! < 4e-19`,
/// far below the rounding error of the leading term `1/6`.
const SERIES_TERMS: i32 = 18;

/// The integrals the first-order-hold solution needs, for `q = wc h >= 0`:
/// `first = int_0^q s e^{-s} ds = 1 - (1 + q) e^{-q}`,
/// `first_over_q = first / q` and
/// `second_over_q = (1/q) int_0^q s^2 e^{-s} ds = (2 - (2 + 2q + q^2) e^{-q}) / q`.
struct RampIntegrals {
    first: f64,
    first_over_q: f64,
    second_over_q: f64,
}

impl RampIntegrals {
    #[cfg(test)]
    fn new(q: f64) -> Self {
        Self::with_decay(q, (-q).exp())
    }

    /// The integrals for `q`, given its `decay = e^{-q}` (which the step uses as well).
    fn with_decay(q: f64, decay: f64) -> Self {
        if q <= SERIES_LIMIT {
            // int_0^q s^n e^{-s} ds = n! e^{-q} sum_{k > n} q^k / k!: all terms are positive,
            // so nothing cancels, and no division by q is needed, so q = 0 is fine.
            // tail3 = sum_{k >= 3} q^{k-3} / k!, and sum_{k >= 2} q^{k-2} / k! = 1/2 + q tail3.
            let mut term = 1.0 / 6.0;
            let mut tail3 = 0.0;
            for j in 0..SERIES_TERMS {
                tail3 += term;
                term *= q / f64::from(j + 4);
            }
            let tail2 = 0.5 + q * tail3;
            Self {
                first: decay * q * q * tail2,
                first_over_q: decay * q * tail2,
                second_over_q: 2.0 * decay * q * q * tail3,
            }
        } else {
            // q e^{-q} before q^2 e^{-q}: for huge q, e^{-q} underflows to 0 and q^2 could
            // overflow, and inf * 0 would be NaN.
            let q_decay = q * decay;
            let first = 1.0 - decay - q_decay;
            Self {
                first,
                first_over_q: first / q,
                second_over_q: (2.0 - 2.0 * decay - 2.0 * q_decay - q * q_decay) / q,
            }
        }
    }
}

impl PeakVelocityFilter {
    /// A filter at rest at `value`. Starting at rest at the first value of eq. 6, rather than
    /// at 0, avoids the slow rise of `v_m` through the first seconds (time constant `1/wc`).
    pub fn at_rest(value: f64) -> Self {
        Self { value, rate: 0.0 }
    }

    /// `wc = 2 pi f_c`, rad/s, for a cut-off frequency `f_c` in Hz.
    pub fn angular_cutoff(cutoff_hz: f64) -> f64 {
        std::f64::consts::TAU * cutoff_hz
    }

    /// The state after `h` seconds, exactly, when the input varies linearly from
    /// `input_start` to `input_end` over the step (first-order hold). `self` is unchanged.
    ///
    /// The one-off form of [`FilterStep::advance`]; a caller that takes many steps of one
    /// size prepares the [`FilterStep`] once.
    #[must_use]
    pub fn advanced(&self, angular_cutoff: f64, input_start: f64, input_end: f64, h: f64) -> Self {
        FilterStep::new(angular_cutoff, h).advance(self, input_start, input_end)
    }

    /// The time derivative of the state for the input `input`: `(rate, wc^2 (input -
    /// value) - 2 wc rate)`, the filter's equation as a first-order system, for an
    /// integrator outside the model (FMI Model Exchange).
    pub fn derivative(&self, angular_cutoff: f64, input: f64) -> (f64, f64) {
        let wc = angular_cutoff;
        (
            self.rate,
            wc * wc * (input - self.value) - 2.0 * wc * self.rate,
        )
    }

    /// `∂value/∂input_end` of [`advanced`](Self::advanced); the one-off form of
    /// [`FilterStep::end_input_weight`].
    pub fn end_input_weight(angular_cutoff: f64, h: f64) -> f64 {
        FilterStep::new(angular_cutoff, h).end_input_weight()
    }
}

/// What one step of the filter needs that depends on neither its state nor its input,
/// for one cut-off and one step size: `e^{-wc h}`, the ramp integrals, and their products
/// with the step's constants. A step size that repeats (a fixed communication step)
/// prepares them once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterStep {
    angular_cutoff: f64,
    h: f64,
    /// `int_0^q s e^{-s} ds`: the weight of `input_end - value` in the new value.
    first: f64,
    /// `(1/q) int_0^q s^2 e^{-s} ds`: the weight of the input's rise in the new value.
    second_over_q: f64,
    /// `h e^{-q}`: the weight of the rate in the new value.
    rate_into_value: f64,
    /// `(1 - q) e^{-q}`: the weight of the rate in the new rate.
    rate_into_rate: f64,
    /// `wc q e^{-q}`: the weight of `input_end - value` in the new rate.
    lead_into_rate: f64,
    /// `first / q - second / q`: with `wc`, the weight of the input's rise in the new rate.
    rise_into_rate: f64,
}

impl FilterStep {
    /// The step of `h` seconds at `angular_cutoff` rad/s. Needs `angular_cutoff > 0` and
    /// `h >= 0`.
    pub fn new(angular_cutoff: f64, h: f64) -> Self {
        let wc = angular_cutoff;
        let q = wc * h;
        let decay = (-q).exp();
        let integrals = RampIntegrals::with_decay(q, decay);
        // Each product is formed in the order `advance` multiplies it out, left to
        // right, so that preparing it changes no rounding.
        Self {
            angular_cutoff,
            h,
            first: integrals.first,
            second_over_q: integrals.second_over_q,
            rate_into_value: h * decay,
            rate_into_rate: (1.0 - q) * decay,
            lead_into_rate: wc * q * decay,
            rise_into_rate: integrals.first_over_q - integrals.second_over_q,
        }
    }

    /// Whether this is the step of `h` at `angular_cutoff`, bit for bit (so that a
    /// prepared step is reused exactly where preparing it anew would give the same).
    pub fn is_for(&self, angular_cutoff: f64, h: f64) -> bool {
        self.angular_cutoff.to_bits() == angular_cutoff.to_bits() && self.h.to_bits() == h.to_bits()
    }

    /// The state after the step from `state`, exactly, when the input varies linearly from
    /// `input_start` to `input_end` over it (first-order hold).
    ///
    /// Being exact, the result does not depend on how an interval of linear input is split
    /// into steps, so a co-simulation step size changes nothing but the hold. Accurate to
    /// rounding for `wc h` from 0 to 1e3 (tested from 1e-9), and free of overflow and NaN
    /// for any larger finite `wc h`.
    ///
    /// With `q = wc h`, `d = e^{-q}`, the homogeneous part is
    /// `d [[1 + q, h], [-wc q, 1 - q]]` and the input enters through the convolution with
    /// `wc^2 d(s) [s, 1 - wc s]`. For a ramp this equals adding the particular solution
    /// `u(t) - (2/wc) du/dt`, but that form subtracts terms of size `(du/dt)/wc` that are
    /// huge next to the result when `q` is small; here the input terms are written through
    /// integrals that stay accurate down to `q = 0`.
    #[must_use]
    pub fn advance(
        &self,
        state: &PeakVelocityFilter,
        input_start: f64,
        input_end: f64,
    ) -> PeakVelocityFilter {
        if self.h == 0.0 {
            // Exact identity, even for a non-finite state.
            return *state;
        }
        let rise = input_end - input_start;
        // Written around the previous value and the input at the end of the step, so that
        // a constant input equal to the state leaves it exactly unchanged.
        let lead = input_end - state.value;
        let value = state.value + self.first * lead + self.rate_into_value * state.rate
            - rise * self.second_over_q;
        let rate = self.rate_into_rate * state.rate + self.lead_into_rate * lead
            - self.angular_cutoff * rise * self.rise_into_rate;
        PeakVelocityFilter { value, rate }
    }

    /// `∂value/∂input_end` of [`advance`](Self::advance): how much the filter's output
    /// after the step moves with the input at the step's end (the state and the input at
    /// the start held). Of order `(wc h)^2 / 3` for short steps: the filter lets a change
    /// of its input through only by integrating it twice.
    pub fn end_input_weight(&self) -> f64 {
        if self.h == 0.0 {
            return 0.0;
        }
        self.first - self.second_over_q
    }
}

#[cfg(test)]
mod tests;
