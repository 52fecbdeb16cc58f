//! Event location: where inside an accepted step an event function first
//! switches, found by the dense output or by the event functions' rates,
//! then placed with real steps from the step's start.

use super::rodas4::{self, Linearization};
use super::root_finding::{illinois, secant};
use super::{MAX_EVENTS, System, Tolerances};
use nalgebra::SVector;

/// How close to its switch (s, relative to `max(|t|, 1)`) a real step from
/// the start ends on an event's fired side: far below any step the
/// tolerance allows, yet well above the rounding of `t`.
const SWITCH_WIDTH: f64 = 1e-12;

/// Real steps `refine` may spend on one switch; the secant needs a handful.
const REFINE_ITERATIONS: usize = 60;

/// How closely (s, relative to `max(|t|, 1)`) the dense output's switch is
/// found: the guess `refine` starts from. Each of its points costs a
/// right-hand side, not a real step, so it is found finer than
/// [`SWITCH_WIDTH`].
const DENSE_WIDTH: f64 = 1e-13;

/// Points the dense output's search may spend: a bound on the work where the
/// Illinois method converges slowly (on a smooth function it reaches the
/// width in far fewer).
const DENSE_ITERATIONS: usize = 100;

/// How closely (a fraction of the span to the dip's minimum) the Hermite
/// cubic's first zero is found: it is only a guess for `refine`.
const DIP_GUESS_WIDTH: f64 = 1e-6;

/// Points the search for the Hermite cubic's first zero may spend.
const DIP_GUESS_ITERATIONS: usize = 50;

/// Bisections of the Hermite cubic's slope for its minimum: `2^-40` of the
/// step, far below where the dip's real step could tell the difference.
const MINIMUM_BISECTIONS: usize = 40;

/// The start of an accepted step, from which the switch searches take real
/// steps (with the step's own linearization, as every attempt from there).
pub(super) struct StepStart<'a, S: System<N>, const N: usize> {
    pub system: &'a S,
    pub mode: &'a S::Mode,
    pub t: f64,
    pub y: &'a SVector<f64, N>,
    pub dydt: &'a SVector<f64, N>,
    pub linearization: &'a Linearization<N>,
    pub tolerances: &'a Tolerances<N>,
}

impl<S: System<N>, const N: usize> StepStart<'_, S, N> {
    /// A real step of `length` from the start, with the event functions at
    /// its end; `None` if the step failed (non-finite).
    #[inline]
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
pub(super) struct SpanEnd<const N: usize> {
    /// The step's length (s).
    pub length: f64,
    pub step: rodas4::Step<N>,
    /// The event functions at its end.
    pub g: [f64; MAX_EVENTS],
}

/// The end of an accepted step: the right-hand side there, the linearization
/// where it was already computed, and the event functions.
pub(super) struct StepEnd<'a, const N: usize> {
    pub dydt: &'a SVector<f64, N>,
    pub linearization: Option<&'a Linearization<N>>,
    pub g: &'a [f64; MAX_EVENTS],
}

/// The first event that switches inside the accepted `step` of length `h`
/// from `start`, where the event functions are `g_start`: the event to apply
/// and a real step from `start` that ends on its fired side, within
/// [`SWITCH_WIDTH`] of its switch. `None` where no event switches inside.
#[inline]
pub(super) fn first_event<S: System<N>, const N: usize>(
    start: &StepStart<'_, S, N>,
    g_start: &[f64],
    h: f64,
    step: rodas4::Step<N>,
    end: &StepEnd<'_, N>,
) -> Option<(usize, SpanEnd<N>)> {
    // The first event that fires inside the step by the dense output, if
    // any; the others' dense switches are kept as guesses for `refine`.
    let mut first: Option<(usize, f64)> = None;
    let mut dense_theta = [f64::NAN; MAX_EVENTS];
    for i in 0..g_start.len() {
        if g_start[i] > 0.0 && end.g[i] <= 0.0 {
            let theta = locate(
                start.system,
                start.mode,
                start.t,
                h,
                &step,
                i,
                g_start[i],
                end.g[i],
            );
            dense_theta[i] = theta;
            if first.is_none_or(|(_, best)| theta < best) {
                first = Some((i, theta));
            }
        }
    }
    let (dense_first, span) = match first {
        Some((index, _)) => (
            index,
            SpanEnd {
                length: h,
                step,
                g: *end.g,
            },
        ),
        None => {
            // With no sign change, an event function may still have dipped
            // to zero and back inside the step (one that grazes zero): the
            // first switch is then inside a shorter real step.
            let (index, guess, span) = find_dip(
                start,
                h,
                (&step.y_new, end.dydt, end.linearization),
                (g_start, end.g),
            )?;
            dense_theta[index] = guess;
            (index, span)
        }
    };
    // The dense output is not error-controlled and, in the stiff direction,
    // not on the slow manifold: where a rate depends on a stiff component
    // with a large gain, the component's small error is a large one in that
    // rate, and so in the switch time of an event function of it (and in the
    // order of two switches close together). Refine the switch with real
    // steps from the start, whose ends are error-controlled.
    Some(first_switch(
        start,
        g_start,
        (dense_first, &dense_theta),
        span,
    ))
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
#[inline]
fn find_dip<S: System<N>, const N: usize>(
    start: &StepStart<'_, S, N>,
    h: f64,
    (y_end, dydt_end, linearization_end): (
        &SVector<f64, N>,
        &SVector<f64, N>,
        Option<&Linearization<N>>,
    ),
    (g_start, g_end): (&[f64], &[f64; MAX_EVENTS]),
) -> Option<(usize, f64, SpanEnd<N>)> {
    // No event functions (in this mode): nothing can dip.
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
    let guess = illinois(
        (cubic.at(0.0), cubic.at(theta)),
        None,
        DIP_GUESS_ITERATIONS,
        DIP_GUESS_WIDTH,
        |s| Some(cubic.at(s * theta)),
    ) * theta;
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
    #[inline]
    fn new(p0: f64, p1: f64, m0: f64, m1: f64) -> Self {
        Self { p0, p1, m0, m1 }
    }

    #[inline]
    fn at(&self, s: f64) -> f64 {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.p0
            + (s3 - 2.0 * s2 + s) * self.m0
            + (3.0 * s2 - 2.0 * s3) * self.p1
            + (s3 - s2) * self.m1
    }

    /// Where the slope, negative at 0 and positive at 1, is zero: the
    /// quadratic `a s^2 + b s + c` has exactly one root in (0, 1) then.
    #[inline]
    fn minimum(&self) -> f64 {
        let a = 6.0 * (self.p0 - self.p1) + 3.0 * (self.m0 + self.m1);
        let b = 6.0 * (self.p1 - self.p0) - 4.0 * self.m0 - 2.0 * self.m1;
        let c = self.m0;
        let slope = |s: f64| (a * s + b) * s + c;
        // Bisection: the sign change is certain, the closed form's
        // cancellation is not worth the care it needs.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..MINIMUM_BISECTIONS {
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

/// The first switch inside an accepted step (`end`, from `start`), placed
/// with real steps: the event to apply and a step from `start` that ends on
/// its fired side, within [`SWITCH_WIDTH`] of its switch. `g_start` holds the
/// event functions at the start; `dense_first` is the first event by the
/// dense output, `dense_theta` each fired event's dense switch (NaN where
/// none).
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
/// index may name a different event in the new mode (a system may number
/// each mode's event functions in its own way).
#[inline]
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
/// span). The step returned ends on the fired side, within [`SWITCH_WIDTH`]
/// of the switch.
#[inline]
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
        REFINE_ITERATIONS,
        SWITCH_WIDTH * start.t.abs().max(1.0) / span,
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
#[inline]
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
        DENSE_ITERATIONS,
        DENSE_WIDTH * t.abs().max(1.0) / h,
        |theta| {
            let y = step.dense(&step.y_start, theta);
            let dydt = system.rhs(mode, t + theta * h, &y);
            system.events(mode, t + theta * h, &y, &dydt, &mut out);
            Some(out[index])
        },
    )
}

#[cfg(test)]
mod tests {
    use super::super::testing::{ONE_STEP, over_unit_interval};
    use super::super::{Integrator, MAX_EVENTS, NoObserver, Observer, System, Tolerances, advance};
    use super::{locate, rodas4};
    use nalgebra::{SMatrix, Vector1, Vector2};
    use std::cell::RefCell;

    /// A ball under gravity with a floor event: y = (height, velocity).
    struct Ball;
    impl System<2> for Ball {
        type Mode = u32;
        fn rhs(&self, _: &u32, _: f64, y: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(y[1], -9.81)
        }
        fn jacobian(
            &self,
            _: &u32,
            _: f64,
            _: &Vector2<f64>,
        ) -> (SMatrix<f64, 2, 2>, Vector2<f64>) {
            (
                SMatrix::<f64, 2, 2>::new(0.0, 1.0, 0.0, 0.0),
                Vector2::zeros(),
            )
        }
        fn events(
            &self,
            _: &u32,
            _: f64,
            y: &Vector2<f64>,
            _: &Vector2<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = y[0];
            1
        }
        fn apply(&self, bounces: &mut u32, _: usize, _: f64, y: &mut Vector2<f64>) {
            *bounces += 1;
            y[1] = -y[1];
            y[0] = y[0].abs();
        }
    }

    #[test]
    fn events_are_located_to_the_closed_form_time() {
        // Dropped from 1 m: it reaches the floor at sqrt(2/9.81) s and, with an
        // elastic bounce, again every 2 sqrt(2/9.81) s.
        let tol = Tolerances {
            relative: 1e-10,
            nominal: Vector2::new(1.0, 1.0),
            max_step: 0.1,
        };
        let mut y = Vector2::new(1.0, 0.0);
        let (mut t, mut bounces) = (0.0, 0u32);
        let mut integrator = Integrator::new(1e-3);
        struct Bounces(Vec<f64>, u32);
        impl Observer<2, u32> for Bounces {
            fn point(&mut self, t: f64, _: &Vector2<f64>, _: &Vector2<f64>, bounces: &u32) {
                if *bounces != self.1 {
                    self.1 = *bounces;
                    self.0.push(t);
                }
            }
        }
        let mut observer = Bounces(Vec::new(), 0);
        advance(
            &Ball,
            &mut bounces,
            &mut t,
            &mut y,
            2.0,
            &tol,
            &mut integrator,
            &mut observer,
        )
        .unwrap();
        let bounce_times = observer.0;
        let t0 = (2.0f64 / 9.81).sqrt();
        // Floor contacts at 0.452 s and 1.355 s; the next (2.258 s) is past the end.
        assert_eq!(bounces, 2);
        for (k, time) in bounce_times.iter().enumerate() {
            let expected = t0 * (1 + 2 * k) as f64;
            assert!(
                (time - expected).abs() < 1e-9,
                "bounce {k} at {time}, expected {expected}"
            );
        }
        assert!((t - 2.0).abs() < 1e-15);
        // Energy is conserved across located bounces: v^2/2 + g h = g.
        assert!((0.5 * y[1] * y[1] + 9.81 * y[0] - 9.81).abs() < 1e-7);
    }

    /// `y = 1 - (1 - t)^4`, by quadrature of `y' = 4 (1 - t)^3`: real RODAS4
    /// steps are exact for it (order 4), but the order-3 dense output of one
    /// step over [0, 1] is not, and puts the time `y` reaches a level up to
    /// several per cent of the step off: late for low levels, early for high
    /// ones. (A stiff Prothero-Robinson component would misplace it too, but
    /// there the real steps' rate is off as well, by order reduction, so the
    /// switch times could not be checked to the refinement's width.) Event 0
    /// fires where `y` reaches `level`, event 1 as `second` says; `apply`
    /// only records which fired when.
    struct TwoSwitches {
        level: f64,
        second: Second,
        applied: RefCell<Vec<(usize, f64)>>,
    }

    enum Second {
        At(f64),
        /// The same function as event 0: both switch at one instant.
        WithTheFirst,
    }

    impl System<1> for TwoSwitches {
        type Mode = ();
        fn rhs(&self, _: &(), t: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(4.0 * (1.0 - t).powi(3))
        }
        fn jacobian(&self, _: &(), t: f64, _: &Vector1<f64>) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (
                SMatrix::<f64, 1, 1>::new(0.0),
                Vector1::new(-12.0 * (1.0 - t).powi(2)),
            )
        }
        fn events(
            &self,
            _: &(),
            t: f64,
            y: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = self.level - y[0];
            out[1] = match self.second {
                Second::At(time) => time - t,
                Second::WithTheFirst => out[0],
            };
            2
        }
        fn apply(&self, _: &mut (), index: usize, t: f64, _: &mut Vector1<f64>) {
            self.applied.borrow_mut().push((index, t));
        }
    }

    impl TwoSwitches {
        fn new(level: f64, second: Second) -> Self {
            Self {
                level,
                second,
                applied: RefCell::default(),
            }
        }

        /// Where event 0 really fires.
        fn crossing(&self) -> f64 {
            1.0 - (1.0 - self.level).powf(0.25)
        }

        /// Where the dense output of one step over [0, 1] puts it.
        fn dense_crossing(&self) -> f64 {
            let y = Vector1::new(0.0);
            let step = rodas4::step(self, &(), 0.0, &y, &self.rhs(&(), 0.0, &y), 1.0, &ONE_STEP);
            locate(
                self,
                &(),
                0.0,
                1.0,
                &step,
                0,
                self.level,
                self.level - step.y_new[0],
            )
        }

        /// Integrates [0, 1], in one step but where a switch cuts it short;
        /// returns the switches applied.
        fn run(self) -> Vec<(usize, f64)> {
            let (t, _) = over_unit_interval(&self, &mut (), &ONE_STEP, &mut NoObserver);
            assert_eq!(t, 1.0);
            self.applied.into_inner()
        }
    }

    #[test]
    fn two_switches_in_one_step_are_applied_in_their_real_order() {
        // The dense output puts event 0 after event 1 where it is really
        // before, and then before where it is really after. Applying the
        // later switch first would leave the earlier one's function
        // non-positive from then on: it would never fire.
        for (level, t_second) in [(0.5, 0.165), (0.9, 0.4)] {
            let system = TwoSwitches::new(level, Second::At(t_second));
            let (real, dense) = (system.crossing(), system.dense_crossing());
            assert!(
                (real < t_second) != (dense < t_second),
                "level {level}: no misordering to correct (crossing {real}, dense {dense})"
            );
            let mut expected = [(0, real), (1, t_second)];
            expected.sort_by(|a, b| a.1.total_cmp(&b.1));
            let applied = system.run();
            assert_eq!(applied.len(), 2, "level {level}: {applied:?}");
            for (&(index, time), (expected_index, expected_time)) in applied.iter().zip(expected) {
                assert!(
                    index == expected_index && (time - expected_time).abs() <= 1e-12,
                    "level {level}: {applied:?}, expected {expected:?}"
                );
            }
        }
    }

    #[test]
    fn simultaneous_switches_end_the_refinement() {
        // Event 0 is refined first, event 1 has fired at its point and is
        // refined on the span before it, and event 0 has fired again at
        // event 1's point: they are simultaneous, and one is applied at
        // their instant. The other's function stays non-positive after the
        // apply, so it goes unseen, as `first_switch` documents.
        let system = TwoSwitches::new(0.5, Second::WithTheFirst);
        let real = system.crossing();
        let applied = system.run();
        assert_eq!(applied.len(), 1, "{applied:?}");
        assert!(
            (applied[0].1 - real).abs() <= 1e-12,
            "{applied:?} vs {real}"
        );
    }

    /// An event function that dips below zero and back inside one step,
    /// `sign ((t - 1/2)^2 - 1/100)`, zero at 0.4 and 0.6, with its rate
    /// known; `apply` flips `sign` (the mode) and records the time.
    struct Dip {
        applied: RefCell<Vec<f64>>,
    }

    impl System<1> for Dip {
        type Mode = f64;
        fn rhs(&self, _: &f64, _: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(1.0)
        }
        fn jacobian(
            &self,
            _: &f64,
            _: f64,
            _: &Vector1<f64>,
        ) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (SMatrix::<f64, 1, 1>::new(0.0), Vector1::new(0.0))
        }
        fn events(
            &self,
            sign: &f64,
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = sign * ((t - 0.5).powi(2) - 0.01);
            1
        }
        fn event_rates(
            &self,
            sign: &f64,
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            _: &(SMatrix<f64, 1, 1>, Vector1<f64>),
            out: &mut [f64; MAX_EVENTS],
        ) {
            out[0] = sign * 2.0 * (t - 0.5);
        }
        fn apply(&self, sign: &mut f64, _: usize, t: f64, _: &mut Vector1<f64>) {
            *sign = -*sign;
            self.applied.borrow_mut().push(t);
        }
    }

    #[test]
    fn a_function_that_dips_inside_one_step_fires() {
        // One step covers [0, 1], and the function is 0.24 at both ends:
        // only its rates (falling at 0, rising at 1) show the dip.
        let system = Dip {
            applied: RefCell::default(),
        };
        over_unit_interval(&system, &mut 1.0, &ONE_STEP, &mut NoObserver);
        let applied = system.applied.into_inner();
        assert_eq!(applied.len(), 2, "{applied:?}");
        for (time, expected) in applied.iter().zip([0.4, 0.6]) {
            assert!((time - expected).abs() <= 1e-12, "{applied:?}");
        }
    }
}
