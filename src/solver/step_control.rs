//! The step-size controller: which step to try, how the next one follows from
//! an accepted or a rejected step's error, and where to restart after an event.
//!
//! Errors are in units of the tolerance (a step is accepted at `<= 1`), and
//! the error estimate of RODAS4 is of order 3, so the step that would just
//! meet the tolerance is `h / error^(1/4)`.

use super::Integrator;
use nalgebra::SMatrix;

/// The fraction of the step that would just meet the tolerance that is tried:
/// the error model is only asymptotic, and aiming at the tolerance itself
/// would have many steps rejected.
const SAFETY: f64 = 0.9;

/// The least factor after an accepted step: it bounds how far the predictor
/// below reacts to one step's error history (the step was accepted, so the
/// next one need not be far shorter to be accepted too).
const MIN_FACTOR: f64 = 0.2;

/// The largest factor after an accepted step: a step far longer than the one
/// just taken leaves the region where its error estimate predicts anything.
const MAX_FACTOR: f64 = 6.0;

/// The largest factor right after a rejection: no growth, as in Hairer and
/// Wanner's codes (the error model just failed; growing at once into the same
/// trouble costs another rejection).
const MAX_FACTOR_AFTER_REJECTION: f64 = 1.0;

/// The floor of an accepted step's error in the controller: a step whose
/// estimate vanishes (a solution the method integrates exactly) would
/// otherwise ask for an infinite step, and the predictor's error ratio would
/// divide by zero. Any error this small is capped by [`MAX_FACTOR`] anyway.
const MIN_ERROR: f64 = 1e-10;

/// The least factor after a rejected step with a finite error: an error
/// thousands of times the tolerance says the error model does not hold there,
/// so what it predicts is not followed below a tenth of the step.
const MIN_FACTOR_REJECTED: f64 = 0.1;

/// The largest factor after a rejected step, a guard: a retry must be
/// shorter by a margin, or it misses the tolerance again by as little (for
/// errors above the tolerance [`SAFETY`] alone keeps the factor below it).
const MAX_FACTOR_REJECTED: f64 = 0.9;

/// The factor after a failed step (non-finite values or a singular matrix):
/// there is no error to scale by, so a tenth, as for a far-off error.
const FACTOR_FAILED: f64 = 0.1;

/// The smallest step at time `t` relative to `max(|t|, 1)`: a few dozen
/// units in the last place of `t`, below which a step no longer moves `t`
/// by a meaningful amount (an end closer than this counts as reached).
const MIN_STEP_RELATIVE: f64 = 1e-14;

/// A step within this relative distance of the rest of the interval is
/// taken to its end, as rounding of the proposed step would leave a sliver.
const REACH_END_RELATIVE: f64 = 1e-9;

/// A step longer than this fraction of the rest of the interval (but short
/// of it) is stretched to its end: it would leave behind a step so short
/// that its cost buys nothing.
const STRETCH_TO_END: f64 = 0.95;

/// The restart step after an event, times the largest row sum of `|J|`
/// (`h ||J||_inf <= 1`): the time scale of the fastest mode, as after a cold
/// start. An event sets off a transient in the stiff components that a long
/// first step would jump over with its stages far off the solution, where
/// non-smooth terms of the right-hand side can give the slow components a
/// kick the error estimate does not see.
const RESTART_STIFFNESS_PRODUCT: f64 = 1.0;

/// `x^(1/4)` for the step-size controller, as two square roots (a fraction
/// of the cost of `powf`).
#[inline]
fn quartic_root(x: f64) -> f64 {
    x.sqrt().sqrt()
}

/// The smallest step that still advances time `t`.
#[inline]
pub(super) fn min_step(t: f64) -> f64 {
    MIN_STEP_RELATIVE * t.abs().max(1.0)
}

/// Whether a step's error (in units of the tolerance) is acceptable; a NaN
/// error is a failed step.
#[inline]
pub(super) fn meets_tolerance(error_norm: f64) -> bool {
    !(error_norm.is_nan() || error_norm > 1.0)
}

/// The step to try with `remaining` left of the interval, and whether it was
/// cut or stretched to reach the interval's end exactly.
#[inline]
pub(super) fn step_to_try(next_step: f64, max_step: f64, remaining: f64) -> (f64, bool) {
    let h = next_step.min(max_step);
    let truncated = h >= remaining * (1.0 - REACH_END_RELATIVE)
        || h > STRETCH_TO_END * remaining && h < remaining;
    if truncated {
        (remaining, true)
    } else {
        (h, false)
    }
}

/// After an accepted step of length `h` with error `error_norm`: the next
/// step and the error history. A step truncated to the interval's end is no
/// measure of the step the error allows, so it only shrinks the next one.
#[inline]
pub(super) fn accept(
    integrator: &mut Integrator,
    h: f64,
    error_norm: f64,
    truncated: bool,
    after_rejection: bool,
) {
    let error = error_norm.max(MIN_ERROR);
    let mut grow = SAFETY / quartic_root(error);
    // Gustafsson's predictive control: where the error grows from step to
    // step, shrink ahead of it instead of paying for a rejection.
    if let Some((h_previous, error_previous)) = integrator.previous {
        grow = grow.min(grow * (h / h_previous) * quartic_root(error_previous / error));
    }
    let max_factor = if after_rejection {
        MAX_FACTOR_AFTER_REJECTION
    } else {
        MAX_FACTOR
    };
    let grow = grow.clamp(MIN_FACTOR, max_factor);
    integrator.previous = Some((h, error));
    if !truncated || grow < 1.0 {
        integrator.next_step = h * grow;
    }
}

/// The next attempt after one of length `h` with an error above the
/// tolerance (NaN or infinite for a failed one): a shorter one.
#[inline]
pub(super) fn after_rejection(h: f64, error_norm: f64) -> f64 {
    let factor = if error_norm.is_finite() {
        (SAFETY / quartic_root(error_norm)).clamp(MIN_FACTOR_REJECTED, MAX_FACTOR_REJECTED)
    } else {
        FACTOR_FAILED
    };
    h * factor
}

/// After an event: the dynamics change at it, so the error history before it
/// predicts nothing after it.
#[inline]
pub(super) fn after_event(integrator: &mut Integrator) {
    integrator.previous = None;
}

/// Where the integration goes on after an event, with `jacobian` the `df/dy`
/// in the new mode: the step to try is no longer than the fastest mode's time
/// scale.
#[inline]
pub(super) fn restart<const N: usize>(integrator: &mut Integrator, jacobian: &SMatrix<f64, N, N>) {
    let stiffness = jacobian.abs().column_sum().max();
    if stiffness > 0.0 {
        integrator.next_step = integrator
            .next_step
            .min(RESTART_STIFFNESS_PRODUCT / stiffness);
    }
}
