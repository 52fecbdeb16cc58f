//! What the solver's unit tests share: one-state runs over `[0, 1]` that try
//! the whole interval as one step.

use super::{Integrator, Observer, System, Tolerances, advance};
use nalgebra::Vector1;

/// Integrates a one-state system from `y(0) = 0` to `t = 1`, trying the
/// whole interval as its first step; the time reached and the integrator.
pub(super) fn over_unit_interval<S: System<1>>(
    system: &S,
    mode: &mut S::Mode,
    tolerances: &Tolerances<1>,
    observer: &mut impl Observer<1, S::Mode>,
) -> (f64, Integrator) {
    let (mut t, mut y) = (0.0, Vector1::new(0.0));
    let mut integrator = Integrator::new(1.0);
    advance(
        system,
        mode,
        &mut t,
        &mut y,
        1.0,
        tolerances,
        &mut integrator,
        observer,
    )
    .unwrap();
    (t, integrator)
}

/// Loose enough to take [0, 1] in one step; real steps are exact anyway.
pub(super) const ONE_STEP: Tolerances<1> = Tolerances {
    relative: 1.0,
    nominal: Vector1::new(1.0),
    max_step: 1.0,
};
