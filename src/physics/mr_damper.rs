//! Force of the asymmetric hysteretic MR damper: eqs. 1-5 of Wang, Ma, Rakheja and Su,
//! "Semi-active control study of asymmetric MR-damper in vehicle suspension", read as
//! docs/MODEL.md fixes them.
//!
//! Sign convention: a positive velocity is compression, and away from the narrow transition
//! the force has the sign of the velocity. The hysteresis branch comes from the sign of the
//! piston acceleration, not from the sign of the velocity as eq. 2 is printed: with the
//! velocity's sign eq. 1 jumps at `v = 0` and draws no loop. The branch sign is chosen so
//! that the force lags the velocity, as measured MR dampers do.
//!
//! Units are SI throughout, with the coil current in A. The peak velocity `v_m` is the
//! (filtered) value of eq. 6; see [`super::peak_velocity`].
//!
//! Range: the paper fits Table 1 to strokes of 6.25 mm (e.g. 5 Hz, `v_m` about 0.2 m/s) at
//! currents from 0 to 1.5 A. The equations are evaluated as printed for any input, with no
//! clamping, so that what they give outside that range is visible rather than hidden:
//! - `f_t` grows like `e^{a1 v_m}`, and the tanh transition is only about `4 / a0 = 3 mm/s`
//!   wide, so at large `v_m` the force is very steep in `v` near its zero crossing
//!   (`dforce_dvelocity` of order `f_t a0 / 2`).
//! - Below about -0.072 A the current factor of eq. 3 turns negative, and with it `f_t`;
//!   negative currents are outside the model.
//!
//! Conventions: docs/MODEL.md#hysteresis-sign, docs/MODEL.md#tanh-form, docs/MODEL.md#k0,
//! docs/MODEL.md#current-factor-at-zero-current, docs/MODEL.md#velocity-zero-is-compression.

/// The exponential of eqs. 1-5, in one place, so that a different implementation would
/// replace it everywhere at once. A force evaluation takes four: two of the current (the
/// current factors, which a caller with a held current prepares once) and two of the peak
/// velocity (eqs. 3 and 4), and a fifth for the tanh inside eq. 1's narrow transition; the
/// factors' constant terms take two more of the parameters alone ([`current_offsets`]).
/// These exponentials lie on the critical path of the quarter car's right-hand side, so a
/// replacement is to be judged by wall time, not by its instruction count alone.
#[inline]
fn exp(x: f64) -> f64 {
    x.exp()
}

/// Parameters of eqs. 1-5. Names follow the paper; `a0` is the paper's `alpha`.
///
/// Table 1 also lists `k0 = 112.5`, which appears in none of eqs. 1-5 as printed. It is left
/// out rather than carried unused, so that nothing suggests it has an effect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperParameters {
    /// Slope of the tanh transition in eq. 1, s/m.
    pub a0: f64,
    /// Growth of the transition force with the peak velocity (eq. 3), s/m.
    pub a1: f64,
    /// Slope of the current dependence of the transition force (eq. 3), 1/A.
    pub a2: f64,
    /// Slope of the current dependence of the hysteresis velocity (eq. 2), 1/A.
    pub a3: f64,
    /// Decay of the post-yield damping coefficients with the peak velocity (eq. 4), s/m.
    pub a4: f64,
    /// Current offset of the transition force (eq. 3), A.
    pub i0: f64,
    /// Current offset of the hysteresis velocity (eq. 2), A.
    pub i1: f64,
    /// Transition force scale (eq. 3), N.
    pub f0: f64,
    /// Compression damping coefficient at zero peak velocity (eq. 4), s/m.
    pub k1c: f64,
    /// Rebound ("extension") damping coefficient at zero peak velocity (eq. 4), s/m.
    pub k1e: f64,
    /// Current gain of the transition force (eq. 3), dimensionless.
    pub k2: f64,
    /// Current gain of the hysteresis velocity (eq. 2), dimensionless.
    pub k3: f64,
    /// Width of the hysteresis loop relative to the peak velocity (eq. 2), dimensionless.
    pub k4: f64,
    /// Force offset relative to the transition force (eq. 5), dimensionless.
    pub k5: f64,
    /// Velocity offset relative to the peak velocity (eq. 5), dimensionless.
    pub k6: f64,
}

impl DamperParameters {
    /// The values identified in the paper's Table 1.
    pub const TABLE_1: Self = Self {
        a0: 1300.0,
        a1: 1.75,
        a2: 2.85,
        a3: 1.55,
        a4: 4.60,
        i0: 0.05,
        i1: -0.08,
        f0: 17.9,
        k1c: 2.5,
        k1e: 5.2,
        k2: 19.4,
        k3: 2.90,
        k4: 0.095,
        k5: 0.65,
        k6: 0.12,
    };

    /// The paper's "mean" model: no hysteresis loop, only the mean force-velocity curve.
    #[must_use]
    pub fn mean(self) -> Self {
        Self { k4: 0.0, ..self }
    }

    /// These parameters with their hysteresis loop, or the mean model without it.
    #[must_use]
    pub fn with_hysteresis(self, hysteresis: bool) -> Self {
        if hysteresis { self } else { self.mean() }
    }

    /// The paper's symmetric reduction: no offsets, equal damping in compression and rebound.
    #[must_use]
    pub fn symmetric(self) -> Self {
        Self {
            k5: 0.0,
            k6: 0.0,
            k1e: self.k1c,
            ..self
        }
    }
}

impl Default for DamperParameters {
    fn default() -> Self {
        Self::TABLE_1
    }
}

/// Which side of the hysteresis loop the damper is on (the sign `s` of eq. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branch {
    /// Piston acceleration positive, `s = +1`: the force crosses zero at the higher velocity.
    Accelerating,
    /// Piston acceleration negative, `s = -1`: the force crosses zero at the lower velocity.
    Decelerating,
}

impl Branch {
    /// The sign `s` of eq. 2.
    pub fn sign(self) -> f64 {
        match self {
            Branch::Accelerating => 1.0,
            Branch::Decelerating => -1.0,
        }
    }

    /// The branch for a piston acceleration, or `previous` when the acceleration is zero or
    /// not finite.
    ///
    /// The branch is a relay with memory: a zero acceleration says nothing about which side
    /// of the loop the damper is on, and a non-finite one is no evidence at all, so neither
    /// may flip it.
    pub fn from_acceleration(acceleration: f64, previous: Branch) -> Branch {
        if !acceleration.is_finite() {
            previous
        } else if acceleration > 0.0 {
            Branch::Accelerating
        } else if acceleration < 0.0 {
            Branch::Decelerating
        } else {
            previous
        }
    }
}

/// The logistic function `1 / (1 + e^{-z})`.
///
/// The exponential is only ever taken of `-|z|`, so no intermediate overflows. The printed
/// form still gives the right 0 as `1 / (1 + inf)` for `z` below about -709, but forms built
/// from it, such as its slope `e^{-z} / (1 + e^{-z})^2`, would give `inf / inf = NaN` there.
pub fn logistic(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + exp(-z))
    } else {
        let growth = exp(z);
        growth / (1.0 + growth)
    }
}

/// `d logistic / dz`, as `logistic(z) logistic(-z)` because `1 - logistic(z)` would lose all
/// its digits for large `z`.
#[cfg(test)]
fn logistic_slope(z: f64) -> f64 {
    logistic(z) * logistic(-z)
}

/// `(logistic(z), d logistic / dz)` from a single exponential of `-|z|`: the
/// slope is `e / (1 + e)^2` with `e = e^{-|z|}` on both sides, which neither
/// overflows nor cancels.
fn logistic_with_slope(z: f64) -> (f64, f64) {
    let e = exp(-z.abs());
    let inverse = 1.0 / (1.0 + e);
    let value = if z >= 0.0 { inverse } else { e * inverse };
    (value, e * inverse * inverse)
}

/// `(tanh(x), d tanh / dx)` from a single exponential of `-2|x|`.
fn tanh_with_slope(x: f64) -> (f64, f64) {
    let e = exp(-2.0 * x.abs());
    let inverse = 1.0 / (1.0 + e);
    let magnitude = (1.0 - e) * inverse;
    (
        if x >= 0.0 { magnitude } else { -magnitude },
        4.0 * e * inverse * inverse,
    )
}

/// `tanh(x)`, equal to `tanh_with_slope(x).0` bit for bit: beyond `|x| = 19`,
/// `e^{-2|x|} < 2^-54` and `(1 - e) / (1 + e)` rounds to exactly 1, so the
/// exponential is skipped (the damper is mostly outside its narrow transition).
fn tanh_value(x: f64) -> f64 {
    if x.abs() > 19.0 {
        // Also what tanh_with_slope gives there; NaN takes the other path.
        1.0f64.copysign(x)
    } else {
        tanh_with_slope(x).0
    }
}

/// `d tanh(x) / dx = 1 / cosh^2(x)`, from `e^{-2|x|}` so that neither `cosh` overflows nor
/// `1 - tanh^2` cancels to zero long before the true value underflows.
#[cfg(test)]
fn tanh_slope(x: f64) -> f64 {
    let decay = (-2.0 * x.abs()).exp();
    4.0 * decay / ((1.0 + decay) * (1.0 + decay))
}

/// A quantity with its partial derivatives with respect to the current and the peak velocity.
#[derive(Clone, Copy, Debug)]
struct WithPartials {
    value: f64,
    d_current: f64,
    d_peak_velocity: f64,
}

/// The current factor shared by eqs. 2 and 3, `1 + k/(1+e^{-a(i+I)}) - k/(1+e^{-aI})`, and
/// its derivative with respect to `i`, given the constant `1/(1+e^{-aI})`.
///
/// The two logistic terms are subtracted before adding 1 so that at `i = 0` the factor is
/// exactly 1; the printed order would leave a rounding error of the size of `k`.
fn current_factor(gain: f64, slope: f64, offset: f64, at_zero: f64, current: f64) -> (f64, f64) {
    let (shifted, d_shifted) = logistic_with_slope(slope * (current + offset));
    let value = 1.0 + gain * (shifted - at_zero);
    (value, gain * slope * d_shifted)
}

/// The current-only parts of eqs. 3 and 2, `1 + k2 L(a2 (i + I0)) - k2 L(a2 I0)` and
/// `1 + k3 L(a3 (i + I1)) - k3 L(a3 I1)`, with their derivatives in `i`. A caller whose
/// current is constant (a passive damper) computes them once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurrentFactors {
    pub transition: f64,
    pub transition_slope: f64,
    pub hysteresis: f64,
    pub hysteresis_slope: f64,
}

/// `[L(a2 I0), L(a3 I1)]`: the current factors' constant terms, fixed by the parameters.
pub fn current_offsets(p: &DamperParameters) -> [f64; 2] {
    [logistic(p.a2 * p.i0), logistic(p.a3 * p.i1)]
}

/// The current factors at `current`, given the constants `offsets` from [`current_offsets`].
pub fn current_factors(p: &DamperParameters, current: f64, offsets: &[f64; 2]) -> CurrentFactors {
    let (transition, transition_slope) = current_factor(p.k2, p.a2, p.i0, offsets[0], current);
    let (hysteresis, hysteresis_slope) = current_factor(p.k3, p.a3, p.i1, offsets[1], current);
    CurrentFactors {
        transition,
        transition_slope,
        hysteresis,
        hysteresis_slope,
    }
}

fn transition_force_with_partials(
    p: &DamperParameters,
    factors: &CurrentFactors,
    peak_velocity: f64,
) -> WithPartials {
    let growth = exp(p.a1 * peak_velocity);
    WithPartials {
        value: p.f0 * (1.0 + growth) * factors.transition,
        d_current: p.f0 * (1.0 + growth) * factors.transition_slope,
        d_peak_velocity: p.f0 * p.a1 * growth * factors.transition,
    }
}

fn hysteresis_velocity_with_partials(
    p: &DamperParameters,
    factors: &CurrentFactors,
    peak_velocity: f64,
    branch: Branch,
) -> WithPartials {
    // The minus sign makes the force lag the velocity (see the module documentation).
    let scale = -branch.sign() * p.k4;
    WithPartials {
        value: scale * peak_velocity * factors.hysteresis,
        d_current: scale * peak_velocity * factors.hysteresis_slope,
        d_peak_velocity: scale * factors.hysteresis,
    }
}

fn factors_for(p: &DamperParameters, current: f64) -> CurrentFactors {
    current_factors(p, current, &current_offsets(p))
}

/// Eq. 3: the transition force `f_t`, N.
pub fn transition_force(p: &DamperParameters, current: f64, peak_velocity: f64) -> f64 {
    transition_force_with_partials(p, &factors_for(p, current), peak_velocity).value
}

/// Eq. 2: the hysteresis velocity `v_h`, m/s, with the branch sign of docs/MODEL.md#hysteresis-sign.
pub fn hysteresis_velocity(
    p: &DamperParameters,
    current: f64,
    peak_velocity: f64,
    branch: Branch,
) -> f64 {
    hysteresis_velocity_with_partials(p, &factors_for(p, current), peak_velocity, branch).value
}

/// Eq. 4: the damping coefficients `(k_vc, k_ve)` for compression and rebound, s/m.
pub fn damping_coefficients(p: &DamperParameters, peak_velocity: f64) -> (f64, f64) {
    let decay = exp(-p.a4 * peak_velocity);
    (p.k1c * decay, p.k1e * decay)
}

/// All intermediate quantities and the analytic partial derivatives of the force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperForce {
    /// Eq. 1: damper force `f`, N; positive in compression.
    pub force: f64,
    /// Eq. 3: `f_t`, N.
    pub transition_force: f64,
    /// Eq. 2: `v_h`, m/s.
    pub hysteresis_velocity: f64,
    /// Eq. 5: `v_d`, m/s.
    pub velocity_offset: f64,
    /// Eq. 5: `f_d`, N.
    pub force_offset: f64,
    /// Eq. 4: the coefficient eq. 1 uses at this velocity, `k_vc` or `k_ve`, s/m.
    pub damping_coefficient: f64,
    /// `df/dv`, N.s/m. At `v = 0` exactly, where `|v|` has a kink, this is the derivative
    /// from the compression side, the side eq. 1 assigns `v = 0` to.
    pub dforce_dvelocity: f64,
    /// `df/di`, N/A.
    pub dforce_dcurrent: f64,
    /// `df/dv_m`, N.s/m.
    pub dforce_dpeak_velocity: f64,
}

/// Eq. 1 with eqs. 2-5: the damper force at a piston velocity (m/s, positive in
/// compression), coil current (A) and peak velocity (m/s) on a hysteresis branch.
///
/// `(1 - e^{-y}) / (1 + e^{-y})` is evaluated as `tanh(y / 2)`: the printed ratio becomes
/// `inf / inf` for `y` below about -709, while `tanh` saturates at -1.
///
/// `v = 0`, and `-0.0`, belong to compression (`v >= 0` in eq. 1).
///
/// The one-off form: it computes the current's factors and their constant terms on every
/// call. A caller that evaluates the force often prepares them ([`current_offsets`],
/// [`current_factors`]) and calls [`damper_force_from_factors`].
pub fn damper_force(
    p: &DamperParameters,
    velocity: f64,
    current: f64,
    peak_velocity: f64,
    branch: Branch,
) -> DamperForce {
    damper_force_from_factors(p, velocity, &factors_for(p, current), peak_velocity, branch)
}

/// What eq. 1 gives without derivatives: the force and the intermediate quantities a
/// caller reports, equal bit for bit to the same fields of [`damper_force_from_factors`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperForceValues {
    /// Eq. 1: damper force `f`, N; positive in compression.
    pub force: f64,
    /// Eq. 3: `f_t`, N.
    pub transition_force: f64,
    /// Eq. 2: `v_h`, m/s.
    pub hysteresis_velocity: f64,
}

/// [`damper_force_from_factors`] without the derivatives: the same operations in the same
/// order, so the same rounding, but no tanh (and no exponential for it) outside eq. 1's
/// transition, where it is exactly +-1.
#[inline]
pub fn damper_force_values(
    p: &DamperParameters,
    velocity: f64,
    factors: &CurrentFactors,
    peak_velocity: f64,
    branch: Branch,
) -> DamperForceValues {
    let transition = p.f0 * (1.0 + exp(p.a1 * peak_velocity)) * factors.transition;
    let hysteresis = -branch.sign() * p.k4 * peak_velocity * factors.hysteresis;
    let decay = exp(-p.a4 * peak_velocity);
    let coefficient = if velocity >= 0.0 {
        p.k1c * decay
    } else {
        p.k1e * decay
    };
    let shape = tanh_value(0.5 * p.a0 * (velocity + hysteresis + p.k6 * peak_velocity));
    DamperForceValues {
        force: (transition * shape - p.k5 * transition) * (1.0 + coefficient * velocity.abs()),
        transition_force: transition,
        hysteresis_velocity: hysteresis,
    }
}

/// The force alone, for hot loops that need no derivatives; equal to
/// `damper_force_from_factors(..).force`.
#[inline]
pub fn damper_force_value(
    p: &DamperParameters,
    velocity: f64,
    factors: &CurrentFactors,
    peak_velocity: f64,
    branch: Branch,
) -> f64 {
    damper_force_values(p, velocity, factors, peak_velocity, branch).force
}

/// [`damper_force`] with the current's factors computed beforehand.
pub fn damper_force_from_factors(
    p: &DamperParameters,
    velocity: f64,
    factors: &CurrentFactors,
    peak_velocity: f64,
    branch: Branch,
) -> DamperForce {
    let transition = transition_force_with_partials(p, factors, peak_velocity);
    let hysteresis = hysteresis_velocity_with_partials(p, factors, peak_velocity, branch);
    let velocity_offset = p.k6 * peak_velocity;
    let force_offset = p.k5 * transition.value;

    let (compression_coefficient, rebound_coefficient) = damping_coefficients(p, peak_velocity);
    let (damping_coefficient, dspeed_dvelocity) = if velocity >= 0.0 {
        (compression_coefficient, 1.0)
    } else {
        (rebound_coefficient, -1.0)
    };

    let half_a0 = 0.5 * p.a0;
    let shifted_velocity = velocity + hysteresis.value + velocity_offset;
    let (shape, dshape) = tanh_with_slope(half_a0 * shifted_velocity);
    let dshape_dshifted = half_a0 * dshape;

    let yield_force = transition.value * shape - force_offset;
    let post_yield_gain = 1.0 + damping_coefficient * velocity.abs();
    let force = yield_force * post_yield_gain;

    // f_d = k5 f_t, so f_t and f_d move together: d(f_t shape - f_d) = (shape - k5) df_t + ...
    let transition_weight = shape - p.k5;
    let dyield_dvelocity = transition.value * dshape_dshifted;
    let dyield_dcurrent = transition.d_current * transition_weight
        + transition.value * dshape_dshifted * hysteresis.d_current;
    let dyield_dpeak_velocity = transition.d_peak_velocity * transition_weight
        + transition.value * dshape_dshifted * (hysteresis.d_peak_velocity + p.k6);
    let dcoefficient_dpeak_velocity = -p.a4 * damping_coefficient;

    DamperForce {
        force,
        transition_force: transition.value,
        hysteresis_velocity: hysteresis.value,
        velocity_offset,
        force_offset,
        damping_coefficient,
        dforce_dvelocity: dyield_dvelocity * post_yield_gain
            + yield_force * damping_coefficient * dspeed_dvelocity,
        dforce_dcurrent: dyield_dcurrent * post_yield_gain,
        dforce_dpeak_velocity: dyield_dpeak_velocity * post_yield_gain
            + yield_force * velocity.abs() * dcoefficient_dpeak_velocity,
    }
}

#[cfg(test)]
mod tests;
