//! Numerical integration of stiff hybrid systems: an L-stable Rosenbrock
//! method (RODAS4) with error control and dense output ([`rodas4`]), driven
//! through a system's discrete events ([`System`], [`advance`]). Knows nothing
//! of FMI or of dampers.

mod lu;
pub mod rodas4;
mod tableau;

use nalgebra::{SMatrix, SVector};

/// Most event functions a system may have.
pub const MAX_EVENTS: usize = 4;

/// A system `y' = f(mode, t, y)` whose discrete `mode` changes at events.
pub trait System<const N: usize> {
    type Mode: Copy + PartialEq + std::fmt::Debug;

    fn rhs(&self, mode: &Self::Mode, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;

    /// `(df/dy, df/dt)` at `(t, y)` in `mode`.
    fn jacobian(
        &self,
        mode: &Self::Mode,
        t: f64,
        y: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>);

    /// `rhs` and `jacobian` at one point. A system whose Jacobian evaluates the
    /// right-hand side's terms anyway can share them; the right-hand side must
    /// be the one `rhs` gives, bit for bit.
    #[allow(clippy::type_complexity)]
    fn rhs_and_jacobian(
        &self,
        mode: &Self::Mode,
        t: f64,
        y: &SVector<f64, N>,
    ) -> (SVector<f64, N>, (SMatrix<f64, N, N>, SVector<f64, N>)) {
        (self.rhs(mode, t, y), self.jacobian(mode, t, y))
    }

    /// Writes the event functions into `out` and returns how many there are.
    /// An event fires where its function goes from positive to non-positive;
    /// `dydt` is `rhs` at the same point.
    fn events(
        &self,
        mode: &Self::Mode,
        t: f64,
        y: &SVector<f64, N>,
        dydt: &SVector<f64, N>,
        out: &mut [f64; MAX_EVENTS],
    ) -> usize;

    /// Applies event `index`, located at `(t, y)`; may change `mode` and `y`.
    fn apply(&self, mode: &mut Self::Mode, index: usize, t: f64, y: &mut SVector<f64, N>);

    /// The time derivatives of the event functions at `(t, y)`, given the
    /// right-hand side `dydt` and `linearization` = `(df/dy, df/dt)` there,
    /// written into `out` (NaN where not known; the default knows none).
    /// With them the solver finds an event function that dips to zero and
    /// back inside one step, which its signs at the step's ends do not show.
    #[allow(clippy::type_complexity)]
    fn event_rates(
        &self,
        mode: &Self::Mode,
        t: f64,
        y: &SVector<f64, N>,
        dydt: &SVector<f64, N>,
        linearization: &(SMatrix<f64, N, N>, SVector<f64, N>),
        out: &mut [f64; MAX_EVENTS],
    ) {
        let _ = (mode, t, y, dydt, linearization);
        out.fill(f64::NAN);
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances<const N: usize> {
    /// Relative tolerance of each step's local error.
    pub relative: f64,
    /// Magnitudes below which a component's error is measured absolutely
    /// (relative to this nominal value instead of the component itself).
    pub nominal: SVector<f64, N>,
    pub max_step: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    pub steps: u64,
    pub rejected: u64,
    pub events: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SolverError {
    StepSizeUnderflow {
        time: f64,
        step: f64,
    },
    TooManyEvents {
        time: f64,
    },
    /// The interval needs more than [`MAX_STEPS_PER_CALL`] steps of `max_step`.
    IntervalTooLong {
        span: f64,
        max_step: f64,
    },
    /// [`MAX_STEPS_PER_CALL`] steps were tried without reaching the end.
    TooManySteps {
        time: f64,
    },
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::StepSizeUnderflow { time, step } => {
                write!(
                    f,
                    "the solver's step size fell to {step:e} s at t = {time} s without meeting the tolerance"
                )
            }
            SolverError::TooManyEvents { time } => {
                write!(
                    f,
                    "more than {MAX_EVENTS_AT_ONCE} events at t = {time} s (the switching does not settle)"
                )
            }
            SolverError::IntervalTooLong { span, max_step } => {
                write!(
                    f,
                    "an interval of {span:e} s needs more than {MAX_STEPS_PER_CALL} internal steps of at most {max_step:e} s; take shorter communication steps"
                )
            }
            SolverError::TooManySteps { time } => {
                write!(
                    f,
                    "{MAX_STEPS_PER_CALL} internal steps were taken without reaching the end of the interval (stopped at t = {time} s)"
                )
            }
        }
    }
}

/// Events at practically one instant beyond this are taken as a Zeno
/// cascade that will not settle.
const MAX_EVENTS_AT_ONCE: u32 = 64;

/// The work one call of [`advance`] may do: steps tried, accepted or rejected.
/// It bounds the time a call can take (an interval far longer than the largest
/// step, or a time so large that a step no longer advances it, would otherwise
/// never end).
pub const MAX_STEPS_PER_CALL: u64 = 100_000;

/// Receives the solution as it is computed.
pub trait Observer<const N: usize, M> {
    /// The start, every accepted step end, and both sides of each event.
    fn point(&mut self, t: f64, y: &SVector<f64, N>, dydt: &SVector<f64, N>, mode: &M);
    /// The midpoint of each accepted segment, state and derivative from the
    /// cubic Hermite interpolant of the segment's ends, just before the
    /// segment's end point (for Simpson quadratures).
    fn midpoint(&mut self, t: f64, y: &SVector<f64, N>, dydt: &SVector<f64, N>, mode: &M) {
        let _ = (t, y, dydt, mode);
    }
    fn wants_midpoints(&self) -> bool {
        false
    }
}

/// Ignores the solution.
pub struct NoObserver;
impl<const N: usize, M> Observer<N, M> for NoObserver {
    fn point(&mut self, _: f64, _: &SVector<f64, N>, _: &SVector<f64, N>, _: &M) {}
}

/// What the integrator carries from one call to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrator {
    /// Step size to try next (the last accepted step's error estimate).
    pub next_step: f64,
    pub statistics: Statistics,
    /// The last accepted step's size and error, for the step-size predictor.
    pub previous: Option<(f64, f64)>,
}

impl Integrator {
    pub fn new(first_step: f64) -> Self {
        Self {
            next_step: first_step,
            statistics: Statistics::default(),
            previous: None,
        }
    }
}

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
    // A segment's midpoint from the cubic Hermite interpolant of its ends'
    // states and rates (both on the solution, where the dense output is not
    // in the stiff direction), with that cubic's own derivative: no
    // right-hand side evaluation.
    let midpoint = |observer: &mut dyn Observer<N, S::Mode>,
                    mode: &S::Mode,
                    t0: f64,
                    h: f64,
                    (y0, f0): (&SVector<f64, N>, &SVector<f64, N>),
                    (y1, f1): (&SVector<f64, N>, &SVector<f64, N>)| {
        let y_mid = (y0 + y1) * 0.5 + (f0 - f1) * (0.125 * h);
        let rate = (y1 - y0) * (1.5 / h) - (f0 + f1) * 0.25;
        observer.midpoint(t0 + 0.5 * h, &y_mid, &rate, mode);
    };
    let mut g = [0.0; MAX_EVENTS];
    let mut n_events = system.events(mode, *t, y, &dydt, &mut g);
    let mut events_here = 0u32;
    let mut last_event_time = f64::NEG_INFINITY;
    let min_step = |t: f64| 1e-14 * t.abs().max(1.0);
    if t_end - *t > MAX_STEPS_PER_CALL as f64 * tolerances.max_step {
        return Err(SolverError::IntervalTooLong {
            span: t_end - *t,
            max_step: tolerances.max_step,
        });
    }
    let mut tried = 0u64;
    // Whether the last attempt was rejected: the step after it may not grow.
    let mut after_rejection = false;

    while t_end - *t > min_step(*t) {
        tried += 1;
        if tried > MAX_STEPS_PER_CALL {
            return Err(SolverError::TooManySteps { time: *t });
        }
        let remaining = t_end - *t;
        let mut h = integrator.next_step.min(tolerances.max_step);
        // Reach t_end exactly, without leaving a sliver of a step behind.
        let truncated = h >= remaining * (1.0 - 1e-9) || h > 0.95 * remaining && h < remaining;
        if truncated {
            h = remaining;
        }
        // One Jacobian per point: a rejected step retries with the same one.
        if linearized_at != Some(*t) {
            linearization = system.jacobian(mode, *t, y);
            linearized_at = Some(*t);
        }
        let step = rodas4::step_with(system, mode, *t, y, &dydt, &linearization, h, tolerances);
        // A NaN error norm is a failed step too.
        if step.error_norm.is_nan() || step.error_norm > 1.0 {
            reject(integrator, h, step.error_norm, *t, min_step(*t))?;
            after_rejection = true;
            continue;
        }
        let error = step.error_norm.max(1e-10);
        let mut grow = 0.9 / quartic_root(error);
        // Gustafsson's predictive control: where the error grows from step to
        // step, shrink ahead of it instead of paying for a rejection.
        if let Some((h_previous, error_previous)) = integrator.previous {
            grow = grow.min(grow * (h / h_previous) * quartic_root(error_previous / error));
        }
        // As in Hairer and Wanner's codes: no growth right after a rejection
        // (the error model just failed; growing at once into the same trouble
        // costs another rejection).
        let grow = grow.clamp(0.2, if after_rejection { 1.0 } else { 6.0 });
        after_rejection = false;
        integrator.previous = Some((h, error));
        if !truncated || grow < 1.0 {
            integrator.next_step = h * grow;
        }

        let t_new = *t + h;
        let y_end = step.y_new;
        // Where another step follows, its Jacobian comes with the right-hand
        // side (they share the damper's terms); it is dropped if a switch
        // inside this step moves the next start.
        let continues = t_end - t_new > min_step(t_new);
        let (dydt_new, linearization_new) = if continues {
            let (rate, linearization) = system.rhs_and_jacobian(mode, t_new, &step.y_new);
            (rate, Some(linearization))
        } else {
            (system.rhs(mode, t_new, &step.y_new), None)
        };
        let mut g_new = [0.0; MAX_EVENTS];
        system.events(mode, t_new, &step.y_new, &dydt_new, &mut g_new);

        // The first event that fires inside the step by the dense output, if
        // any; the others' dense switches are kept as guesses for `refine`.
        let mut first: Option<(usize, f64)> = None;
        let mut dense_theta = [f64::NAN; MAX_EVENTS];
        for i in 0..n_events {
            if g[i] > 0.0 && g_new[i] <= 0.0 {
                let theta = locate(system, mode, *t, h, &step, i, g[i], g_new[i]);
                dense_theta[i] = theta;
                if first.is_none_or(|(_, best)| theta < best) {
                    first = Some((i, theta));
                }
            }
        }

        // With no sign change, an event function may still have dipped to
        // zero and back inside the step (a relay whose acceleration grazes
        // zero): the first switch is then inside a shorter real step.
        let start = StepStart {
            system,
            mode,
            t: *t,
            y,
            dydt: &dydt,
            linearization: &linearization,
            tolerances,
        };
        let dip = match first {
            Some(_) => None,
            None => find_dip(
                &start,
                h,
                (&step.y_new, &dydt_new, linearization_new.as_ref()),
                (&g[..n_events], &g_new),
            ),
        };
        let switch = match (first, dip) {
            (Some((index, _)), _) => Some((
                index,
                SpanEnd {
                    length: h,
                    step,
                    g: g_new,
                },
            )),
            (None, Some((index, guess, end))) => {
                dense_theta[index] = guess;
                Some((index, end))
            }
            (None, None) => None,
        };
        match switch {
            None => {
                integrator.statistics.steps += 1;
                if observer.wants_midpoints() {
                    midpoint(observer, mode, *t, h, (y, &dydt), (&y_end, &dydt_new));
                }
                *t = t_new;
                *y = y_end;
                dydt = dydt_new;
                if let Some(linearization_new) = linearization_new {
                    linearization = linearization_new;
                    linearized_at = Some(*t);
                }
                g = g_new;
                observer.point(*t, y, &dydt, mode);
            }
            Some((dense_first, end)) => {
                // The dense output is not error-controlled and, in the stiff
                // direction, not on the slow manifold: where the damper's
                // slope is 1e7 N.s/m its small error in v is a large one in
                // the acceleration, and so in the switch time (and in the
                // order of two switches close together). Refine the switch
                // with real steps from t, whose ends are.
                let (index, switch) =
                    first_switch(&start, &g[..n_events], (dense_first, &dense_theta), end);
                // The step to the switch is a step of its own, and the
                // state it ends on decides the motion after the switch
                // (where the relay is ill-conditioned, a state error there
                // is amplified some 1e4 times). So it must meet the
                // tolerance like any other, though it is shorter than the
                // step just accepted: a Rosenbrock method's error estimate
                // in the stiff components need not shrink with the step.
                // Where it does not meet it, retry from `t` with a step
                // short of the switch, as after a rejection; the switch is
                // then refined from a later start.
                if switch.step.error_norm > 1.0 {
                    reject(
                        integrator,
                        switch.length,
                        switch.step.error_norm,
                        *t,
                        min_step(*t),
                    )?;
                    after_rejection = true;
                    continue;
                }
                integrator.statistics.steps += 1;
                let t_event = *t + switch.length;
                let y_event = switch.step.y_new;
                let dydt_event = system.rhs(mode, t_event, &y_event);
                if observer.wants_midpoints() {
                    midpoint(
                        observer,
                        mode,
                        *t,
                        switch.length,
                        (y, &dydt),
                        (&y_event, &dydt_event),
                    );
                }
                observer.point(t_event, &y_event, &dydt_event, mode);
                if t_event - last_event_time <= 1e-12 * t_event.abs().max(1.0) {
                    events_here += 1;
                    if events_here > MAX_EVENTS_AT_ONCE {
                        return Err(SolverError::TooManyEvents { time: t_event });
                    }
                } else {
                    events_here = 0;
                }
                last_event_time = t_event;
                *t = t_event;
                *y = y_event;
                system.apply(mode, index, *t, y);
                linearized_at = None;
                if t_end - *t > min_step(*t) {
                    (dydt, linearization) = system.rhs_and_jacobian(mode, *t, y);
                    linearized_at = Some(*t);
                    // Restart at the time scale of the fastest mode, h ||J||_inf <= 1,
                    // as after a cold start: a switch sets off a transient in
                    // the stiff components that a long first step would jump
                    // over with its stages far off the solution, where
                    // non-smooth terms (the clamp of eq. 6) can give the slow
                    // states a kick the error estimate does not see.
                    let stiffness = linearization.0.abs().column_sum().max();
                    if stiffness > 0.0 {
                        integrator.next_step = integrator.next_step.min(1.0 / stiffness);
                    }
                } else {
                    dydt = system.rhs(mode, *t, y);
                }
                // The dynamics change at a switch: the error history before it
                // predicts nothing after it.
                integrator.previous = None;
                integrator.statistics.events += 1;
                n_events = system.events(mode, *t, y, &dydt, &mut g);
                observer.point(*t, y, &dydt, mode);
            }
        }
    }
    Ok(())
}

/// After an attempt of length `h` with an error above the tolerance (in
/// units of it; NaN or infinite for a failed one): the next, shorter attempt.
fn reject(
    integrator: &mut Integrator,
    h: f64,
    error_norm: f64,
    t: f64,
    min_step: f64,
) -> Result<(), SolverError> {
    integrator.statistics.rejected += 1;
    let factor = if error_norm.is_finite() {
        (0.9 / quartic_root(error_norm)).clamp(0.1, 0.9)
    } else {
        0.1
    };
    integrator.next_step = h * factor;
    if integrator.next_step < min_step {
        return Err(SolverError::StepSizeUnderflow {
            time: t,
            step: integrator.next_step,
        });
    }
    Ok(())
}

/// `x^(1/4)` for the step-size controller, as two square roots (a fraction
/// of the cost of `powf`).
fn quartic_root(x: f64) -> f64 {
    x.sqrt().sqrt()
}

/// An event that fires inside an accepted step although its function is
/// positive at both ends: the function falls at the start, so that its
/// tangent there reaches zero inside the step, and rises at the end (by the
/// system's event rates), and the cubic Hermite interpolant of
/// the ends' values and rates dips to zero or below between them. A real
/// step to the interpolant's minimum then decides: where the function is not
/// positive there, the event (the earliest such minimum's), a guess of its
/// switch as a fraction of the step (the interpolant's first zero), and
/// that step, ending on its fired side. The rates at the end need the
/// Jacobian there, computed only if some function falls at the start.
#[allow(clippy::type_complexity)]
fn find_dip<S: System<N>, const N: usize>(
    start: &StepStart<'_, S, N>,
    h: f64,
    (y_end, dydt_end, linearization_end): (
        &SVector<f64, N>,
        &SVector<f64, N>,
        Option<&rodas4::Linearization<N>>,
    ),
    (g_start, g_end): (&[f64], &[f64; MAX_EVENTS]),
) -> Option<(usize, f64, SpanEnd<N>)> {
    // No event functions (the mean model, passive): nothing can dip.
    if g_start.is_empty() {
        return None;
    }
    let StepStart {
        system, mode, t, ..
    } = *start;
    let mut rate_start = [0.0; MAX_EVENTS];
    system.event_rates(
        mode,
        t,
        start.y,
        start.dydt,
        start.linearization,
        &mut rate_start,
    );
    // Falling fast enough that its tangent at the start reaches zero inside
    // the step: a function that only sags a little (most steps) is passed
    // without the Jacobian at the end. (A dip that steepens from a gentle
    // start is missed, as the ends' signs miss any dip.)
    let falling =
        |i: usize| g_start[i] > 0.0 && g_end[i] > 0.0 && g_start[i] + h * rate_start[i] <= 0.0;
    if !(0..g_start.len()).any(falling) {
        return None;
    }
    let computed;
    let linearization_end = match linearization_end {
        Some(l) => l,
        None => {
            computed = system.jacobian(mode, t + h, y_end);
            &computed
        }
    };
    let mut rate_end = [0.0; MAX_EVENTS];
    system.event_rates(
        mode,
        t + h,
        y_end,
        dydt_end,
        linearization_end,
        &mut rate_end,
    );
    let mut earliest: Option<(usize, f64, Hermite)> = None;
    for i in (0..g_start.len()).filter(|&i| falling(i) && rate_end[i] > 0.0) {
        let cubic = Hermite::new(g_start[i], g_end[i], h * rate_start[i], h * rate_end[i]);
        let theta = cubic.minimum();
        if cubic.at(theta) <= 0.0 && earliest.as_ref().is_none_or(|(_, first, _)| theta < *first) {
            earliest = Some((i, theta, cubic));
        }
    }
    let (index, theta, cubic) = earliest?;
    let end = start.reach(theta * h)?;
    if end.g[index] > 0.0 {
        return None;
    }
    let guess = illinois((cubic.at(0.0), cubic.at(theta)), None, 50, 1e-6, |s| {
        Some(cubic.at(s * theta))
    }) * theta;
    Some((index, guess, end))
}

/// The cubic on [0, 1] with values `p0`, `p1` and slopes `m0 < 0 < m1` at
/// its ends (slopes per unit of the interval).
struct Hermite {
    p0: f64,
    p1: f64,
    m0: f64,
    m1: f64,
}

impl Hermite {
    fn new(p0: f64, p1: f64, m0: f64, m1: f64) -> Self {
        Self { p0, p1, m0, m1 }
    }

    fn at(&self, s: f64) -> f64 {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.p0
            + (s3 - 2.0 * s2 + s) * self.m0
            + (3.0 * s2 - 2.0 * s3) * self.p1
            + (s3 - s2) * self.m1
    }

    /// Where the slope, negative at 0 and positive at 1, is zero: the
    /// quadratic `a s^2 + b s + c` has exactly one root in (0, 1) then.
    fn minimum(&self) -> f64 {
        let a = 6.0 * (self.p0 - self.p1) + 3.0 * (self.m0 + self.m1);
        let b = 6.0 * (self.p1 - self.p0) - 4.0 * self.m0 - 2.0 * self.m1;
        let c = self.m0;
        let slope = |s: f64| (a * s + b) * s + c;
        // Bisection: the sign change is certain, the closed form's
        // cancellation is not worth the care it needs.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if slope(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The start of an accepted step, from which the switch searches take real
/// steps (with the step's own linearization, as every attempt from there).
struct StepStart<'a, S: System<N>, const N: usize> {
    system: &'a S,
    mode: &'a S::Mode,
    t: f64,
    y: &'a SVector<f64, N>,
    dydt: &'a SVector<f64, N>,
    linearization: &'a rodas4::Linearization<N>,
    tolerances: &'a Tolerances<N>,
}

impl<S: System<N>, const N: usize> StepStart<'_, S, N> {
    /// A real step of `length` from the start, with the event functions at
    /// its end; `None` if the step failed (non-finite).
    fn reach(&self, length: f64) -> Option<SpanEnd<N>> {
        let step = rodas4::step_with(
            self.system,
            self.mode,
            self.t,
            self.y,
            self.dydt,
            self.linearization,
            length,
            self.tolerances,
        );
        if !step.error_norm.is_finite() {
            return None;
        }
        let t_end = self.t + length;
        let dydt_end = self.system.rhs(self.mode, t_end, &step.y_new);
        let mut g = [0.0; MAX_EVENTS];
        self.system
            .events(self.mode, t_end, &step.y_new, &dydt_end, &mut g);
        Some(SpanEnd { length, step, g })
    }
}

/// A real step from the start of an accepted step, ending on the fired side
/// of some event.
struct SpanEnd<const N: usize> {
    /// The step's length (s).
    length: f64,
    step: rodas4::Step<N>,
    /// The event functions at its end.
    g: [f64; MAX_EVENTS],
}

/// The first switch inside an accepted step (`end`, from `start`), placed
/// with real steps: the event to apply and a step from `start` that ends on
/// its fired side, within 1e-12 s of its switch. `g_start` holds the event
/// functions at the start; `dense_first` is the first event by the dense
/// output, `dense_theta` each fired event's dense switch (NaN where none).
///
/// The dense output can misplace a switch by several per cent of the step,
/// so it can order two switches wrongly. An event that has fired at the
/// point refined for another one switched before it (its function was
/// positive at the start): that event is refined instead, inside the shorter
/// span, from the values at the span's ends (already known, no extra
/// right-hand side). Applying the later event would have left the earlier
/// one's function non-positive at the restart, so it would not fire at all
/// until its function turned positive again.
///
/// Each event is refined at most once, so this ends after at most as many
/// refinements as there are events. An event refined before that has fired
/// again at a later refinement's point (an earlier time) switched between
/// that point and its own refined one, which is within the width of its
/// switch: so it switched within the width of this point too, unless its
/// function crosses zero more than once inside the step (which the step's
/// end cannot show either). The two are simultaneous, and the one refined
/// last is applied. The other is not: after the apply the functions are
/// evaluated in the new mode; if the other's is positive there, it fires
/// where it next crosses zero, but if it is non-positive it goes unseen until
/// it turns positive again. The solver cannot apply it on its own, since an
/// index may name a different event in the new mode (in the quarter car, 0
/// and 1 are the relay and the skyhook switch while moving, but the lock's
/// two ends while locked).
fn first_switch<S: System<N>, const N: usize>(
    start: &StepStart<'_, S, N>,
    g_start: &[f64],
    (dense_first, dense_theta): (usize, &[f64; MAX_EVENTS]),
    end: SpanEnd<N>,
) -> (usize, SpanEnd<N>) {
    let h = end.length;
    let mut index = dense_first;
    let mut end = end;
    let mut refined = [false; MAX_EVENTS];
    loop {
        refined[index] = true;
        // Outside the span (or NaN), `secant` starts from regula falsi.
        let guess = dense_theta[index] * (h / end.length);
        end = refine(start, index, (g_start[index], guess), end);
        let earlier =
            (0..g_start.len()).find(|&j| !refined[j] && g_start[j] > 0.0 && end.g[j] <= 0.0);
        match earlier {
            Some(j) => index = j,
            None => return (index, end),
        }
    }
}

/// Refines the switch of event `index` inside the span from `start` to
/// `end` (on its fired side) with real steps from `start` (secant with the
/// Illinois safeguard on the step length, from `guess`, a fraction of the
/// span). The step returned ends on the fired side, within 1e-12 s of the
/// switch.
fn refine<S: System<N>, const N: usize>(
    start: &StepStart<'_, S, N>,
    index: usize,
    (g_start, guess): (f64, f64),
    end: SpanEnd<N>,
) -> SpanEnd<N> {
    let span = end.length;
    let g_end = end.g[index];
    let mut best = end;
    secant(
        (g_start, g_end),
        guess,
        60,
        1e-12 * start.t.abs().max(1.0) / span,
        |theta| {
            let trial = start.reach(theta * span)?;
            let g = trial.g[index];
            // The bracket's fired end, where `secant` returns.
            if g <= 0.0 {
                best = trial;
            }
            Some(g)
        },
    );
    best
}

/// Finds where event `index` fires inside an accepted step, as the fraction
/// `theta` of the step (the point returned is on the fired side).
#[allow(clippy::too_many_arguments)]
fn locate<S: System<N>, const N: usize>(
    system: &S,
    mode: &S::Mode,
    t: f64,
    h: f64,
    step: &rodas4::Step<N>,
    index: usize,
    g_start: f64,
    g_end: f64,
) -> f64 {
    let mut out = [0.0; MAX_EVENTS];
    illinois(
        (g_start, g_end),
        None,
        100,
        1e-13 * t.abs().max(1.0) / h,
        |theta| {
            let y = step.dense(&step.y_start, theta);
            let dydt = system.rhs(mode, t + theta * h, &y);
            system.events(mode, t + theta * h, &y, &dydt, &mut out);
            Some(out[index])
        },
    )
}

/// A bracket `[lo, hi]` of a root of `g` on `[0, 1]`: `g(lo) > 0 >= g(hi)`.
struct Bracket {
    lo: f64,
    g_lo: f64,
    hi: f64,
    g_hi: f64,
}

impl Bracket {
    /// `[0, 1]`, with `g` positive at 0 and not positive at 1.
    fn new((g_start, g_end): (f64, f64)) -> Self {
        Self {
            lo: 0.0,
            g_lo: g_start,
            hi: 1.0,
            g_hi: g_end,
        }
    }

    fn width(&self) -> f64 {
        self.hi - self.lo
    }

    fn contains(&self, theta: f64) -> bool {
        theta > self.lo && theta < self.hi
    }

    /// `theta` if it lies inside, else the regula falsi point, or the middle
    /// where that fails too.
    fn inside(&self, theta: f64) -> f64 {
        if self.contains(theta) {
            return theta;
        }
        let falsi = self.hi - self.g_hi * (self.hi - self.lo) / (self.g_hi - self.g_lo);
        if self.contains(falsi) {
            falsi
        } else {
            0.5 * (self.lo + self.hi)
        }
    }

    /// Narrows to `theta`, where `g` is `value`; whether that is the fired side.
    fn narrow(&mut self, theta: f64, value: f64) -> bool {
        let fired = value <= 0.0;
        if fired {
            self.hi = theta;
            self.g_hi = value;
        } else {
            self.lo = theta;
            self.g_lo = value;
        }
        fired
    }
}

/// A root of `g` on `[0, 1]`, positive at 0 (`g_ends.0`) and not positive at
/// 1 (`g_ends.1`), from `guess`: secant steps through the two latest points,
/// which converge faster than regula falsi's (one of its points stays at a
/// far end for a while), kept inside the bracket of the points seen so far
/// (a regula falsi step where a secant step would leave it). Each point costs
/// `refine` a real step, so it also stops as soon as a point on the fired
/// side is within `width` of the root by the secant's estimate, without
/// spending another point to close the bracket. Returns that point (the
/// bracket's end on the non-positive side), after at most `iterations` points
/// or when `g` returns `None`.
fn secant(
    g_ends: (f64, f64),
    guess: f64,
    iterations: usize,
    width: f64,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> f64 {
    let mut bracket = Bracket::new(g_ends);
    let mut last: Option<(f64, f64)> = None;
    let mut theta = guess;
    for _ in 0..iterations {
        if bracket.width() <= width {
            break;
        }
        theta = bracket.inside(theta);
        let Some(value) = g(theta) else {
            break;
        };
        let fired = bracket.narrow(theta, value);
        // The secant through this point and the last (the opposite end of the
        // bracket at first: interpolation, not extrapolation).
        let (other, g_other) = last.unwrap_or(if fired {
            (bracket.lo, bracket.g_lo)
        } else {
            (bracket.hi, bracket.g_hi)
        });
        last = Some((theta, value));
        let next = theta - value * (theta - other) / (value - g_other);
        if (next - theta).abs() <= width {
            if fired {
                break;
            }
            // Converged from the positive side: one point just past the
            // root, on the fired side and within the width of it.
            theta = next + 0.5 * width;
        } else {
            theta = next;
        }
    }
    bracket.hi
}

/// The Illinois variant of regula falsi on `[0, 1]` for `g`, positive at 0
/// (`g_ends.0`) and not positive at 1 (`g_ends.1`): superlinear, and it never
/// leaves the bracket. Starts from `guess` if given, stops after `iterations`,
/// when the bracket is narrower than `width`, or when `g` returns `None`.
/// Returns the bracket's end on the non-positive side.
fn illinois(
    g_ends: (f64, f64),
    mut guess: Option<f64>,
    iterations: usize,
    width: f64,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> f64 {
    let mut bracket = Bracket::new(g_ends);
    let mut side = 0i8;
    for _ in 0..iterations {
        if bracket.width() <= width {
            break;
        }
        // A guess outside, or the regula falsi point where there is none.
        let theta = bracket.inside(guess.take().unwrap_or(f64::NAN));
        let Some(value) = g(theta) else {
            break;
        };
        // Where the same end moves twice, halve the other end's value: the
        // next point then falls nearer it, and the bracket shrinks from both sides.
        if bracket.narrow(theta, value) {
            if side == -1 {
                bracket.g_lo *= 0.5;
            }
            side = -1;
        } else {
            if side == 1 {
                bracket.g_hi *= 0.5;
            }
            side = 1;
        }
    }
    bracket.hi
}

#[cfg(test)]
mod tests {
    use super::{illinois, secant};

    /// Counts the points a root finder asks for on `g`, and checks the answer:
    /// on the fired side (`g <= 0`) and within `width` of the root.
    fn solve(
        finder: impl Fn(&mut dyn FnMut(f64) -> Option<f64>) -> f64,
        g: impl Fn(f64) -> f64,
        root: f64,
        width: f64,
    ) -> usize {
        let mut points = 0;
        let theta = finder(&mut |theta| {
            points += 1;
            Some(g(theta))
        });
        assert!(g(theta) <= 0.0, "theta {theta} is not on the fired side");
        assert!(
            theta >= root && theta - root <= width,
            "theta {theta} vs root {root}"
        );
        points
    }

    #[test]
    fn secant_finds_the_fired_side_in_fewer_points_than_illinois() {
        let width = 1e-12;
        // Smooth, curved and nearly flat at the ends: the shapes of an
        // acceleration crossing zero inside a step; the guesses are a few per
        // cent off, as the dense output's are.
        let cases: [(&dyn Fn(f64) -> f64, f64); 3] = [
            (&|x: f64| 0.6 - x * x, 0.8),
            (&|x: f64| (2.0 * x).cos() - 0.5 * x, 0.62),
            (&|x: f64| (0.3 - x).powi(3) + 1e-3 * (0.3 - x), 0.33),
        ];
        for (g, guess) in cases {
            // The root's fired side by bisection, to the last bit.
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if g(mid) > 0.0 { lo = mid } else { hi = mid }
            }
            let root = hi;
            let ends = (g(0.0), g(1.0));
            let by_secant = solve(|f| secant(ends, guess, 60, width, f), g, root, width);
            let by_illinois = solve(
                |f| illinois(ends, Some(guess), 60, width, f),
                g,
                root,
                width,
            );
            assert!(
                by_secant <= by_illinois,
                "root {root}: secant {by_secant} points, illinois {by_illinois}"
            );
        }
    }

    #[test]
    fn secant_survives_a_flat_pair_and_a_guess_outside() {
        // Equal values make the secant undefined; a guess outside the bracket
        // must not be evaluated there.
        let g = |x: f64| if x < 0.5 { 1.0 } else { -1.0 };
        let mut outside = false;
        let theta = secant((1.0, -1.0), 1.5, 200, 1e-12, |x| {
            outside |= !(0.0..=1.0).contains(&x);
            Some(g(x))
        });
        assert!(!outside);
        assert!(g(theta) <= 0.0 && (theta - 0.5).abs() < 1e-9, "{theta}");
        // A failing point stops the search with the bracket's fired end.
        assert_eq!(secant((1.0, -1.0), 0.5, 60, 1e-12, |_| None), 1.0);
    }
}
