//! Unit tests of src/physics/peak_velocity.rs against hand and closed-form values.

use super::*;
use std::f64::consts::{PI, TAU};

#[test]
fn eq6_partials_match_central_differences() {
    for &(x, v, a) in &[(0.01, 0.2, -3.0), (-0.02, -0.1, 5.0), (0.004, 0.0, -40.0)] {
        let (value, d_x, d_v, d_a) = instantaneous_peak_velocity_with_partials(x, v, a);
        assert_eq!(value, instantaneous_peak_velocity(x, v, a));
        let eq6 = |x, v, a| instantaneous_peak_velocity(x, v, a);
        let central = |f: &dyn Fn(f64) -> f64, at: f64| {
            let step = 1e-6 * at.abs().max(1e-3);
            (f(at + step) - f(at - step)) / (2.0 * step)
        };
        let expect = [
            central(&|x| eq6(x, v, a), x),
            central(&|v| eq6(x, v, a), v),
            central(&|a| eq6(x, v, a), a),
        ];
        for (got, want) in [d_x, d_v, d_a].into_iter().zip(expect) {
            assert_close(got, want, 1e-7 * want.abs().max(1.0), "eq. 6 partial");
        }
    }
    // Inside the clamp nothing moves.
    assert_eq!(
        instantaneous_peak_velocity_with_partials(0.01, 0.0, 1.0),
        (0.0, 0.0, 0.0, 0.0)
    );
}

#[test]
fn derivative_is_the_rate_of_the_exact_step() {
    // The exact step of a constant input over a short h, as a difference quotient,
    // against the derivative: they differ by h/2 times the next derivative (bounded
    // here by h times it), plus rounding.
    let state = PeakVelocityFilter {
        value: 0.3,
        rate: -2.0,
    };
    for &(wc, input) in &[(TAU * 0.25, 0.2), (31.4, -0.1), (100.0, 0.7)] {
        let (d_value, d_rate) = state.derivative(wc, input);
        assert_eq!(d_value, state.rate);
        let h = 1e-7;
        let stepped = state.advanced(wc, input, input, h);
        let rounding = 1e-8;
        assert_close(
            (stepped.value - state.value) / h,
            d_value,
            h * d_rate.abs() + rounding,
            "value's rate",
        );
        let next = wc * wc * state.rate.abs() + 2.0 * wc * d_rate.abs();
        assert_close(
            (stepped.rate - state.rate) / h,
            d_rate,
            h * next + rounding,
            "rate's rate",
        );
    }
    // At rest at its input the filter stays.
    assert_eq!(
        PeakVelocityFilter::at_rest(0.4).derivative(31.4, 0.4),
        (0.0, 0.0)
    );
}

#[test]
fn end_input_weight_is_the_exact_sensitivity() {
    // advanced() is linear in input_end, so a difference quotient is exact up to
    // rounding, for any step size.
    let state = PeakVelocityFilter {
        value: 0.3,
        rate: -2.0,
    };
    for &(wc, h) in &[(31.4, 1e-3), (31.4, 0.2), (TAU * 5.0, 1e-6), (100.0, 0.5)] {
        let weight = PeakVelocityFilter::end_input_weight(wc, h);
        let delta = 1e-3;
        let moved =
            state.advanced(wc, 0.2, 0.25 + delta, h).value - state.advanced(wc, 0.2, 0.25, h).value;
        assert_close(
            weight,
            moved / delta,
            1e-12_f64.max(1e-9 * weight),
            "weight",
        );
        // The closed form of first - second/q: 1 - e^{-q}(1 + q) - (2 - e^{-q}(2 + 2q + q^2))/q.
        let q: f64 = wc * h;
        if q > 1e-2 {
            let d = (-q).exp();
            let closed = 1.0 - d * (1.0 + q) - (2.0 - d * (2.0 + 2.0 * q + q * q)) / q;
            assert_close(weight, closed, 1e-12, "closed form");
        }
    }
    assert_eq!(PeakVelocityFilter::end_input_weight(10.0, 0.0), 0.0);
}

fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: got {actual:e}, expected {expected:e}, tolerance {tolerance:e}"
    );
}

/// `q = wc h` from 1e-9 to 1e3, four per decade.
fn dimensionless_steps() -> impl Iterator<Item = f64> {
    (-36..=12).map(|k| 10f64.powf(f64::from(k) / 4.0))
}

/// `1 - (1 + q) e^{-q}` as its Taylor series `sum_{m >= 2} (-1)^{m+1} (m - 1) q^m / m!`
/// (coefficient of `q^m` in `(1 + q) e^{-q}` is `(-1)^m (1 - m) / m!`) for small `q`,
/// so that the reference does not cancel where the code under test might.
fn step_response(q: f64) -> f64 {
    if q > 1.0 {
        return 1.0 - (1.0 + q) * (-q).exp();
    }
    let mut sum = 0.0;
    let mut power_over_factorial = q; // q^1 / 1!
    for m in 2..40 {
        power_over_factorial *= q / f64::from(m);
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        sum += sign * f64::from(m - 1) * power_over_factorial;
    }
    sum
}

/// Response from rest to a unit-slope ramp, in units of `1/wc`:
/// `q - 2 + (2 + q) e^{-q}`, checked by hand: 0 at q = 0, derivative
/// `1 - (1 + q) e^{-q}` (0 at q = 0), second derivative `q e^{-q}` (0 at q = 0), as
/// `y'' = wc^2 (u - y) - 2 wc y'` requires from rest with `u(0) = 0`. Its Taylor series,
/// from the coefficient `(-1)^m (2 - m) / m!` of `q^m` in `(2 + q) e^{-q}`, is
/// `sum_{m >= 3} (-1)^{m+1} (m - 2) q^m / m!`.
fn ramp_response(q: f64) -> f64 {
    if q > 1.0 {
        return q - 2.0 + (2.0 + q) * (-q).exp();
    }
    let mut sum = 0.0;
    let mut power_over_factorial = q * q / 2.0; // q^2 / 2!
    for m in 3..40 {
        power_over_factorial *= q / f64::from(m);
        let sign = if m % 2 == 0 { -1.0 } else { 1.0 };
        sum += sign * f64::from(m - 2) * power_over_factorial;
    }
    sum
}

/// The exact state after `h` from `start` with the input going linearly from `u0` to
/// `u1`, by superposition of the free response, a step of `u0` and a ramp of slope
/// `(u1 - u0) / h`.
fn reference(start: PeakVelocityFilter, wc: f64, u0: f64, u1: f64, h: f64) -> PeakVelocityFilter {
    let q = wc * h;
    let decay = (-q).exp();
    let slope = (u1 - u0) / h;
    PeakVelocityFilter {
        value: decay * ((1.0 + q) * start.value + h * start.rate)
            + u0 * step_response(q)
            + slope / wc * ramp_response(q),
        // d/dt of the step response is wc q e^{-q}; of the ramp response, slope times
        // the step response.
        rate: decay * ((1.0 - q) * start.rate - wc * q * start.value)
            + u0 * wc * q * decay
            + slope * step_response(q),
    }
}

#[test]
fn ramp_integrals_agree_across_series_limit_and_at_extremes() {
    let below = RampIntegrals::new(SERIES_LIMIT);
    let above = RampIntegrals::new(SERIES_LIMIT * (1.0 + 1e-15));
    // At q = 1: first = 1 - 2/e = 0.2642411177, second / q = 2 - 5/e = 0.1606027941.
    for integrals in [&below, &above] {
        assert_close(integrals.first, 0.2642411177, 1e-10, "first at 1");
        assert_close(
            integrals.first_over_q,
            0.2642411177,
            1e-10,
            "first / q at 1",
        );
        assert_close(
            integrals.second_over_q,
            0.1606027941,
            1e-10,
            "second / q at 1",
        );
    }
    assert_close(below.first, above.first, 1e-15, "first across the limit");
    assert_close(
        below.second_over_q,
        above.second_over_q,
        1e-15,
        "second / q across the limit",
    );
    let zero = RampIntegrals::new(0.0);
    assert_eq!(
        (zero.first, zero.first_over_q, zero.second_over_q),
        (0.0, 0.0, 0.0)
    );
    // For large q the integrals tend to 1, 1/q and 2/q.
    for q in [1e3, 1e6, 1e200, f64::MAX] {
        let integrals = RampIntegrals::new(q);
        assert_eq!(integrals.first, 1.0);
        assert_close(integrals.first_over_q, 1.0 / q, 1e-15 / q, "1/q");
        assert_close(integrals.second_over_q, 2.0 / q, 1e-15 / q, "2/q");
    }
}

#[test]
fn eq_6_is_exact_for_harmonic_motion() {
    for amplitude in [0.00625, 0.0125, 0.025] {
        for frequency in [0.5, 1.2, 5.0, 10.5, 20.0] {
            let w = TAU * frequency;
            for k in 0..500 {
                let t = f64::from(k) * 1.37e-3;
                let x = amplitude * (w * t).sin();
                let v = amplitude * w * (w * t).cos();
                let a = -amplitude * w * w * (w * t).sin();
                let expected = amplitude * w;
                assert_close(
                    instantaneous_peak_velocity(x, v, a),
                    expected,
                    1e-14 * expected,
                    "A w",
                );
            }
        }
    }
}

#[test]
fn eq_6_hand_values_and_clamping() {
    // 0.4^2 - 0.03 * (-2) = 0.16 + 0.06 = 0.22; sqrt(0.22) = 0.4690415760
    assert_close(
        instantaneous_peak_velocity(0.03, 0.4, -2.0),
        0.4690415760,
        1e-10,
        "sqrt(0.22)",
    );
    // At the centre of the stroke the peak velocity is |v|.
    assert_eq!(instantaneous_peak_velocity(0.0, -0.3, 5.0), 0.3);
    // 0 - 0.01 * 10 = -0.1 < 0: clamped.
    assert_eq!(instantaneous_peak_velocity(0.01, 0.0, 10.0), 0.0);
    // 1 - 1 * 1 = 0 exactly: 0, not -0 or NaN.
    let zero = instantaneous_peak_velocity(1.0, 1.0, 1.0);
    assert!(zero == 0.0 && zero.is_sign_positive());
    assert!(instantaneous_peak_velocity(f64::NAN, 1.0, 1.0).is_nan());
    for x in [-0.02, -0.001, 0.001, 0.02] {
        for v in [-0.5, -0.01, 0.0, 0.01, 0.5] {
            for a in [-50.0, -1.0, 0.0, 1.0, 50.0] {
                let peak = instantaneous_peak_velocity(x, v, a);
                assert!(peak >= 0.0);
                // Clamped exactly when the argument is not positive.
                assert_eq!(peak == 0.0, v * v - x * a <= 0.0);
            }
        }
    }
}

#[test]
fn cutoff_and_rest() {
    assert_eq!(PeakVelocityFilter::angular_cutoff(0.25), PI / 2.0);
    assert_eq!(
        PeakVelocityFilter::at_rest(0.4),
        PeakVelocityFilter {
            value: 0.4,
            rate: 0.0
        }
    );
}

#[test]
fn zero_step_is_identity() {
    let state = PeakVelocityFilter {
        value: 0.37,
        rate: -1.9,
    };
    assert_eq!(state.advanced(1.6, 5.0, -3.0, 0.0), state);
    let odd = PeakVelocityFilter {
        value: f64::INFINITY,
        rate: f64::NAN,
    };
    let advanced = odd.advanced(1.6, 5.0, -3.0, 0.0);
    assert!(advanced.value == f64::INFINITY && advanced.rate.is_nan());
}

/// The step written out in one piece, each product formed where it is used.
fn unprepared_step(
    state: PeakVelocityFilter,
    wc: f64,
    u0: f64,
    u1: f64,
    h: f64,
) -> PeakVelocityFilter {
    let q = wc * h;
    let decay = (-q).exp();
    let integrals = RampIntegrals::new(q);
    let rise = u1 - u0;
    let lead = u1 - state.value;
    PeakVelocityFilter {
        value: state.value + integrals.first * lead + h * decay * state.rate
            - rise * integrals.second_over_q,
        rate: (1.0 - q) * decay * state.rate + wc * q * decay * lead
            - wc * rise * (integrals.first_over_q - integrals.second_over_q),
    }
}

#[test]
fn prepared_step_rounds_as_the_unprepared_one() {
    let states = [
        PeakVelocityFilter::at_rest(0.0),
        PeakVelocityFilter {
            value: 0.3,
            rate: -2.0,
        },
        PeakVelocityFilter {
            value: 1e-3,
            rate: 40.0,
        },
    ];
    for q in dimensionless_steps() {
        for wc in [0.3, TAU * 0.25, 31.4, 1e3] {
            let h = q / wc;
            let step = FilterStep::new(wc, h);
            assert!(step.is_for(wc, h) && !step.is_for(wc, h * (1.0 + 1e-15)));
            for state in states {
                for (u0, u1) in [(0.0, 0.2), (0.2, 0.2), (0.25, 0.05)] {
                    let prepared = step.advance(&state, u0, u1);
                    let unprepared = unprepared_step(state, wc, u0, u1, h);
                    assert_eq!(prepared.value.to_bits(), unprepared.value.to_bits(), "{q}");
                    assert_eq!(prepared.rate.to_bits(), unprepared.rate.to_bits(), "{q}");
                    assert_eq!(state.advanced(wc, u0, u1, h), prepared);
                }
            }
            assert_eq!(
                step.end_input_weight(),
                PeakVelocityFilter::end_input_weight(wc, h)
            );
        }
    }
}

#[test]
fn step_response_matches_closed_form() {
    let wc = PeakVelocityFilter::angular_cutoff(0.25);
    // One step from rest to each t, and a march of fixed steps, against
    // y = 1 - (1 + wc t) e^{-wc t}, y' = wc^2 t e^{-wc t}.
    let h = 0.01;
    let mut marched = PeakVelocityFilter::at_rest(0.0);
    for k in 1..=2000 {
        let t = f64::from(k) * h;
        let q = wc * t;
        let expected_value = 1.0 - (1.0 + q) * (-q).exp();
        let expected_rate = wc * wc * t * (-q).exp();
        marched = marched.advanced(wc, 1.0, 1.0, h);
        let direct = PeakVelocityFilter::at_rest(0.0).advanced(wc, 1.0, 1.0, t);
        for state in [marched, direct] {
            assert_close(state.value, expected_value, 1e-13, "step value");
            assert_close(state.rate, expected_rate, 1e-13, "step rate");
        }
    }
    // For small q the value is q^2/2 - q^3/3 + q^4/8 - q^5/30 + O(q^6) (the series in
    // `step_response`); the relative accuracy must hold however small it gets.
    for q in [1e-9, 1e-6, 1e-4] {
        let value = PeakVelocityFilter::at_rest(0.0)
            .advanced(1.0, 1.0, 1.0, q)
            .value;
        let expected = q * q / 2.0 - q.powi(3) / 3.0 + q.powi(4) / 8.0 - q.powi(5) / 30.0;
        assert_close(value, expected, 1e-12 * expected, "tiny step");
    }
}

#[test]
fn step_response_never_overshoots() {
    // Critical damping: the step response rises monotonically to 1 without overshoot.
    // Once the value has rounded to 1, a leftover rate of order 1e-17 is damped through
    // zero, so allow rounding-level excursions.
    let wc = 2.0;
    for h in [1e-3, 0.05, 0.7, 3.0] {
        let mut state = PeakVelocityFilter::at_rest(0.0);
        for _ in 0..2000 {
            let next = state.advanced(wc, 1.0, 1.0, h);
            assert!(next.value >= state.value - 1e-15 && next.value <= 1.0 + 1e-15);
            assert!(next.rate >= -1e-15 * wc);
            state = next;
        }
    }
}

#[test]
fn ramp_response_matches_closed_form() {
    // From rest with u = r t: y = (r/wc) (q - 2 + (2 + q) e^{-q}), q = wc t.
    for wc in [0.3, PeakVelocityFilter::angular_cutoff(0.25), 25.0] {
        for slope in [-2.0, 0.5, 7.0] {
            for q in dimensionless_steps() {
                let t = q / wc;
                let state = PeakVelocityFilter::at_rest(0.0).advanced(wc, 0.0, slope * t, t);
                let expected_value = slope / wc * ramp_response(q);
                let expected_rate = slope * step_response(q);
                // Relative accuracy, down to values of order q^3 / 6 ~ 1e-28.
                assert_close(
                    state.value,
                    expected_value,
                    1e-13 * expected_value.abs(),
                    "ramp value",
                );
                assert_close(
                    state.rate,
                    expected_rate,
                    1e-13 * expected_rate.abs(),
                    "ramp rate",
                );
            }
        }
    }
}

#[test]
fn matches_exact_solution_from_any_state() {
    let starts = [
        PeakVelocityFilter::at_rest(0.0),
        PeakVelocityFilter::at_rest(0.8),
        PeakVelocityFilter {
            value: -0.3,
            rate: 2.5,
        },
        PeakVelocityFilter {
            value: 1.7,
            rate: -40.0,
        },
    ];
    let inputs = [(0.0, 1.0), (1.0, 0.0), (0.45, 0.45), (-0.2, 3.0)];
    for wc in [0.5, PeakVelocityFilter::angular_cutoff(0.25), 40.0] {
        for start in starts {
            for (u0, u1) in inputs {
                for q in dimensionless_steps() {
                    let h = q / wc;
                    let state = start.advanced(wc, u0, u1, h);
                    let expected = reference(start, wc, u0, u1, h);
                    let scale = start.value.abs() + start.rate.abs() / wc + u0.abs() + u1.abs();
                    assert_close(state.value, expected.value, 1e-14 * scale, "value");
                    assert_close(state.rate, expected.rate, 1e-14 * wc * scale, "rate");
                }
            }
        }
    }
}

#[test]
fn one_step_equals_many_for_linear_input() {
    let start = PeakVelocityFilter {
        value: 0.6,
        rate: -0.9,
    };
    let wc = PeakVelocityFilter::angular_cutoff(0.25);
    let (u0, u1) = (0.2, 1.1);
    for q in dimensionless_steps() {
        let h = q / wc;
        let single = start.advanced(wc, u0, u1, h);
        for n in [2, 7, 100] {
            let mut split = start;
            for k in 0..n {
                let from = u0 + (u1 - u0) * f64::from(k) / f64::from(n);
                let to = u0 + (u1 - u0) * f64::from(k + 1) / f64::from(n);
                split = split.advanced(wc, from, to, h / f64::from(n));
            }
            let scale = 1.0 + start.rate.abs() / wc;
            assert_close(split.value, single.value, 1e-13 * scale, "value");
            assert_close(split.rate, single.rate, 1e-13 * wc * scale, "rate");
        }
    }
}

#[test]
fn unit_dc_gain() {
    let wc = PeakVelocityFilter::angular_cutoff(0.25);
    // A state at rest at the input stays there exactly, whatever the step.
    for q in dimensionless_steps() {
        let state = PeakVelocityFilter::at_rest(0.45).advanced(wc, 0.45, 0.45, q / wc);
        assert_eq!(state, PeakVelocityFilter::at_rest(0.45));
    }
    // Any state settles to a constant input: after 60 s, e^{-wc t} (1 + wc t) ~ 8e-40.
    let mut state = PeakVelocityFilter {
        value: 3.0,
        rate: -2.0,
    };
    for _ in 0..6000 {
        state = state.advanced(wc, 0.7, 0.7, 0.01);
    }
    assert_close(state.value, 0.7, 1e-14, "settled value");
    assert_close(state.rate, 0.0, 1e-14, "settled rate");
    let long = PeakVelocityFilter {
        value: 3.0,
        rate: -2.0,
    }
    .advanced(wc, 0.7, 0.7, 1e3 / wc);
    assert_close(long.value, 0.7, 1e-15, "one long step");
    assert_close(long.rate, 0.0, 1e-15, "one long step rate");
}

#[test]
fn attenuates_fast_sinusoid_by_cutoff_ratio_squared() {
    let wc = PeakVelocityFilter::angular_cutoff(0.25);
    let w = TAU * 5.0;
    let h = 1e-3;
    let input = |k: u32| (w * f64::from(k) * h).sin();
    let mut state = PeakVelocityFilter::at_rest(0.0);
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    // 40 s: the start transient has decayed by e^{-wc 38 s} ~ 1e-26 before measuring.
    for k in 0..40_000 {
        state = state.advanced(wc, input(k), input(k + 1), h);
        if k >= 38_000 {
            low = low.min(state.value);
            high = high.max(state.value);
        }
    }
    let amplitude = 0.5 * (high - low);
    // |H(jw)| = 1 / (1 + (w/wc)^2) = 1 / (1 + 20^2) = 1/401; about (wc/w)^2 = 1/400.
    assert_close(amplitude, 1.0 / 401.0, 1e-3 / 401.0, "|H(jw)|");
    assert_close(amplitude, (wc / w).powi(2), 0.01 / 400.0, "(wc/w)^2");
}

#[test]
fn non_negative_input_gives_non_negative_output() {
    // The impulse response wc^2 t e^{-wc t} is non-negative, and so is a linear
    // interpolation of non-negative samples; v_m from eq. 6 is therefore never negative.
    let wc = PeakVelocityFilter::angular_cutoff(0.25);
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next_unit = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for h in [1e-3, 0.02, 0.5, 4.0] {
        let mut state = PeakVelocityFilter::at_rest(0.0);
        let mut previous_input = 0.0;
        for _ in 0..3000 {
            // Sparse bursts, so the output often decays towards 0 between them.
            let input = if next_unit() < 0.1 {
                3.0 * next_unit()
            } else {
                0.0
            };
            state = state.advanced(wc, previous_input, input, h);
            assert!(state.value >= 0.0, "negative v_m {}", state.value);
            previous_input = input;
        }
    }
}
