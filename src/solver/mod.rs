//! The interface of the solver of stiff hybrid systems: an L-stable
//! Rosenbrock method (RODAS4) with error control and dense output
//! ([`rodas4`]), driven through a system's discrete events ([`System`],
//! [`advance`]). Knows nothing of FMI or of any particular model.
//!
//! Its parts: `driver` (the integration loop, [`advance`]), `step_control`
//! (the step-size controller), `event_location` (where inside a step an event
//! function switches), `root_finding` (the scalar root finders behind it), and
//! [`rodas4`] with `tableau` and `lu` (one Rosenbrock step). The helpers the
//! driver's loop calls at every step are `#[inline]`: a module may be compiled
//! in a codegen unit of its own, and the loop is meant to run as one function.

mod driver;
mod event_location;
mod lu;
pub mod rodas4;
mod root_finding;
mod step_control;
mod tableau;
#[cfg(test)]
mod testing;

pub use driver::advance;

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
