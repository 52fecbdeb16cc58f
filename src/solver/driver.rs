//! The integration driver: steps a [`System`] across an interval under error
//! control, stopping at each event to apply it, and shows an [`Observer`]
//! the solution.

use super::event_location::{self, StepEnd, StepStart};
use super::step_control::{self, min_step};
use super::{
    Integrator, MAX_EVENTS, MAX_EVENTS_AT_ONCE, MAX_STEPS_PER_CALL, Observer, SolverError, System,
    Tolerances, rodas4,
};
use nalgebra::SVector;

/// Events closer together than this (s, relative to `max(|t|, 1)`) are at
/// practically one instant: it is the width within which a switch is
/// located, so their order in time is not resolved.
const SAME_INSTANT: f64 = 1e-12;

/// Integrates from `*t` to `t_end`, stopping at every event to apply it, and
/// shows `observer` the solution (see [`Observer`]).
#[allow(clippy::too_many_arguments)]
pub fn advance<S: System<N>, const N: usize>(
    system: &S,
    mode: &mut S::Mode,
    t: &mut f64,
    y: &mut SVector<f64, N>,
    t_end: f64,
    tolerances: &Tolerances<N>,
    integrator: &mut Integrator,
    observer: &mut impl Observer<N, S::Mode>,
) -> Result<(), SolverError> {
    let (mut dydt, mut linearization) = system.rhs_and_jacobian(mode, *t, y);
    let mut linearized_at = Some(*t);
    observer.point(*t, y, &dydt, mode);
    let mut g = [0.0; MAX_EVENTS];
    let mut n_events = system.events(mode, *t, y, &dydt, &mut g);
    if t_end - *t > MAX_STEPS_PER_CALL as f64 * tolerances.max_step {
        return Err(SolverError::IntervalTooLong {
            span: t_end - *t,
            max_step: tolerances.max_step,
        });
    }
    let mut cascade = Cascade::new();
    let mut tried = 0u64;
    // Whether the last attempt was rejected: the step after it may not grow.
    let mut after_rejection = false;

    while t_end - *t > min_step(*t) {
        tried += 1;
        if tried > MAX_STEPS_PER_CALL {
            return Err(SolverError::TooManySteps { time: *t });
        }
        let (h, truncated) =
            step_control::step_to_try(integrator.next_step, tolerances.max_step, t_end - *t);
        // One Jacobian per point: a rejected step retries with the same one.
        if linearized_at != Some(*t) {
            linearization = system.jacobian(mode, *t, y);
            linearized_at = Some(*t);
        }
        let step = rodas4::step_with(system, mode, *t, y, &dydt, &linearization, h, tolerances);
        if !step_control::meets_tolerance(step.error_norm) {
            reject(integrator, h, step.error_norm, *t)?;
            after_rejection = true;
            continue;
        }
        step_control::accept(integrator, h, step.error_norm, truncated, after_rejection);
        after_rejection = false;

        let t_new = *t + h;
        let y_end = step.y_new;
        // Where another step follows, its Jacobian comes with the right-hand
        // side (a system may share their terms); it is dropped if a switch
        // inside this step moves the next start.
        let (dydt_new, linearization_new) = if t_end - t_new > min_step(t_new) {
            let (rate, linearization) = system.rhs_and_jacobian(mode, t_new, &y_end);
            (rate, Some(linearization))
        } else {
            (system.rhs(mode, t_new, &y_end), None)
        };
        let mut g_new = [0.0; MAX_EVENTS];
        system.events(mode, t_new, &y_end, &dydt_new, &mut g_new);

        let start = StepStart {
            system,
            mode,
            t: *t,
            y,
            dydt: &dydt,
            linearization: &linearization,
            tolerances,
        };
        let end = StepEnd {
            dydt: &dydt_new,
            linearization: linearization_new.as_ref(),
            g: &g_new,
        };
        let Some((index, switch)) =
            event_location::first_event(&start, &g[..n_events], h, step, &end)
        else {
            integrator.statistics.steps += 1;
            observe_segment(observer, mode, *t, h, (y, &dydt), (&y_end, &dydt_new));
            *t = t_new;
            *y = y_end;
            dydt = dydt_new;
            if let Some(linearization_new) = linearization_new {
                linearization = linearization_new;
                linearized_at = Some(*t);
            }
            g = g_new;
            continue;
        };

        // The step to the switch is a step of its own, and the state it ends
        // on decides the motion after the switch (where the switch is
        // ill-conditioned, a state error there is amplified many times). So
        // it must meet the tolerance like any other, though it is shorter
        // than the step just accepted: a Rosenbrock method's error estimate
        // in the stiff components need not shrink with the step. Where it
        // does not meet it, retry from `t` with a step short of the switch,
        // as after a rejection; the switch is then refined from a later
        // start.
        if !step_control::meets_tolerance(switch.step.error_norm) {
            reject(integrator, switch.length, switch.step.error_norm, *t)?;
            after_rejection = true;
            continue;
        }
        integrator.statistics.steps += 1;
        let t_event = *t + switch.length;
        let y_event = switch.step.y_new;
        let dydt_event = system.rhs(mode, t_event, &y_event);
        observe_segment(
            observer,
            mode,
            *t,
            switch.length,
            (y, &dydt),
            (&y_event, &dydt_event),
        );
        cascade.record(t_event)?;
        *t = t_event;
        *y = y_event;
        system.apply(mode, index, *t, y);
        linearized_at = None;
        if t_end - *t > min_step(*t) {
            (dydt, linearization) = system.rhs_and_jacobian(mode, *t, y);
            linearized_at = Some(*t);
            step_control::restart(integrator, &linearization.0);
        } else {
            dydt = system.rhs(mode, *t, y);
        }
        step_control::after_event(integrator);
        integrator.statistics.events += 1;
        n_events = system.events(mode, *t, y, &dydt, &mut g);
        observer.point(*t, y, &dydt, mode);
    }
    Ok(())
}

/// Counts a rejected attempt of length `h` at `t` (error in units of the
/// tolerance; NaN or infinite for a failed one) and sets the next, shorter
/// one; an error where that is too short to advance `t`.
#[inline]
fn reject(integrator: &mut Integrator, h: f64, error_norm: f64, t: f64) -> Result<(), SolverError> {
    integrator.statistics.rejected += 1;
    integrator.next_step = step_control::after_rejection(h, error_norm);
    if integrator.next_step < min_step(t) {
        return Err(SolverError::StepSizeUnderflow {
            time: t,
            step: integrator.next_step,
        });
    }
    Ok(())
}

/// Shows `observer` an accepted segment of length `h` from `t0`: its
/// midpoint where wanted, then its end. The midpoint is the cubic Hermite
/// interpolant's of the ends' states and rates (both on the solution, where
/// the dense output is not in the stiff direction), with that cubic's own
/// derivative: no right-hand side evaluation.
#[inline(always)]
fn observe_segment<O: Observer<N, M>, M, const N: usize>(
    observer: &mut O,
    mode: &M,
    t0: f64,
    h: f64,
    (y0, f0): (&SVector<f64, N>, &SVector<f64, N>),
    (y1, f1): (&SVector<f64, N>, &SVector<f64, N>),
) {
    if observer.wants_midpoints() {
        let y_mid = (y0 + y1) * 0.5 + (f0 - f1) * (0.125 * h);
        let rate = (y1 - y0) * (1.5 / h) - (f0 + f1) * 0.25;
        observer.midpoint(t0 + 0.5 * h, &y_mid, &rate, mode);
    }
    observer.point(t0 + h, y1, f1, mode);
}

/// Counts events at practically one instant, to stop a cascade of them that
/// does not settle (a Zeno cascade) after [`MAX_EVENTS_AT_ONCE`].
struct Cascade {
    at_once: u32,
    last_time: f64,
}

impl Cascade {
    #[inline]
    fn new() -> Self {
        Self {
            at_once: 0,
            last_time: f64::NEG_INFINITY,
        }
    }

    #[inline]
    fn record(&mut self, t_event: f64) -> Result<(), SolverError> {
        if t_event - self.last_time <= SAME_INSTANT * t_event.abs().max(1.0) {
            self.at_once += 1;
            if self.at_once > MAX_EVENTS_AT_ONCE {
                return Err(SolverError::TooManyEvents { time: t_event });
            }
        } else {
            self.at_once = 0;
        }
        self.last_time = t_event;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::over_unit_interval;
    use super::super::{MAX_EVENTS, Observer, System, Tolerances};
    use nalgebra::{SMatrix, Vector1};

    /// `y' = 1 + bump(t)`, a Gaussian bump of height 1 and width `WIDTH`
    /// centred on `BUMP`, and a switch at `SWITCH`: the nodes of a step over
    /// [0, 1] (0, 0.21, 0.386, 0.63, 1) all miss the bump, so that step's
    /// error estimate is zero, while the step from 0 to the switch has its
    /// node 0.63 on the bump's peak.
    struct BumpBeforeSwitch;

    const BUMP: f64 = 0.63 * SWITCH;
    const WIDTH: f64 = 0.01;
    const SWITCH: f64 = 0.5;

    fn bump(t: f64) -> f64 {
        (-((t - BUMP) / WIDTH).powi(2)).exp()
    }

    impl System<1> for BumpBeforeSwitch {
        type Mode = ();
        fn rhs(&self, _: &(), t: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(1.0 + bump(t))
        }
        fn jacobian(&self, _: &(), t: f64, _: &Vector1<f64>) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (
                SMatrix::<f64, 1, 1>::new(0.0),
                Vector1::new(-2.0 * (t - BUMP) / (WIDTH * WIDTH) * bump(t)),
            )
        }
        fn events(
            &self,
            _: &(),
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = SWITCH - t;
            1
        }
        fn apply(&self, _: &mut (), _: usize, _: f64, _: &mut Vector1<f64>) {}
    }

    #[test]
    fn the_step_to_a_switch_meets_the_tolerance() {
        // Taking the step to the switch without checking its error (it is
        // shorter than a step just accepted) put y there at 0.7357, 0.22
        // off: its one node on the bump weighed it as if it were wide.
        let tol = Tolerances {
            relative: 1e-6,
            nominal: Vector1::new(1.0),
            max_step: 1.0,
        };
        struct AtSwitch(Option<f64>);
        impl Observer<1, ()> for AtSwitch {
            fn point(&mut self, t: f64, y: &Vector1<f64>, _: &Vector1<f64>, _: &()) {
                if t == SWITCH {
                    self.0.get_or_insert(y[0]);
                }
            }
        }
        let mut at_switch = AtSwitch(None);
        let (_, integrator) = over_unit_interval(&BumpBeforeSwitch, &mut (), &tol, &mut at_switch);
        // The bump lies wholly inside (0, SWITCH): its integral there is
        // WIDTH sqrt(pi) to far below rounding (erfc(31) < 1e-400).
        let exact = SWITCH + WIDTH * std::f64::consts::PI.sqrt();
        let y_switch = at_switch.0.expect("the switch at 0.5 was applied");
        assert!(
            (y_switch - exact).abs() < 1e-5,
            "y at the switch {y_switch}, exact {exact} ({:?})",
            integrator.statistics
        );
        assert_eq!(integrator.statistics.events, 1);
    }
}
