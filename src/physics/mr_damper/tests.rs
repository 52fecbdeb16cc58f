//! Unit tests of src/physics/mr_damper.rs against hand and closed-form values.

use super::*;

const P: DamperParameters = DamperParameters::TABLE_1;
const BRANCHES: [Branch; 2] = [Branch::Accelerating, Branch::Decelerating];

fn other(branch: Branch) -> Branch {
    match branch {
        Branch::Accelerating => Branch::Decelerating,
        Branch::Decelerating => Branch::Accelerating,
    }
}

fn assert_close(actual: f64, expected: f64, relative: f64, what: &str) {
    let tolerance = relative * expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: got {actual:e}, expected {expected:e} (relative tolerance {relative:e})"
    );
}

/// `n + 1` evenly spaced values from `start` to `end`.
fn grid(start: f64, end: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |k| start + (end - start) * k as f64 / n as f64)
}

/// Zero crossing of eq. 1 in closed form: the post-yield gain is positive, so f = 0
/// where `tanh(a0 (v + v_h + v_d) / 2) = f_d / f_t = k5`.
fn zero_crossing_velocity(p: &DamperParameters, current: f64, vm: f64, branch: Branch) -> f64 {
    2.0 / p.a0 * p.k5.atanh() - hysteresis_velocity(p, current, vm, branch) - p.k6 * vm
}

#[test]
fn saturated_tanh_is_exact() {
    for x in [19.0, 19.000001, 19.5, 25.0, 1e3, 1e300, f64::INFINITY] {
        for x in [x, -x] {
            assert_eq!(tanh_value(x), tanh_with_slope(x).0, "{x}");
        }
    }
    // Just below the cut the exponential still counts.
    assert!(tanh_with_slope(18.0).0 < 1.0);
    assert!(tanh_value(f64::NAN).is_nan());
}

#[test]
fn values_equal_the_full_evaluation_bit_for_bit() {
    // Inside and outside the transition (|v| about 15 mm/s), at and around v = 0.
    let velocities = [
        -2.0, -0.3, -0.02, -1e-3, -1e-9, -0.0, 0.0, 1e-9, 1e-3, 0.003, 0.02, 0.3, 2.0,
    ];
    for p in [P, P.mean(), P.symmetric()] {
        let offsets = current_offsets(&p);
        for current in [0.0, 0.25, 1.0, 1.5, 2.0] {
            let factors = current_factors(&p, current, &offsets);
            for vm in [0.0, 0.05, 0.2, 1.0, 5.0] {
                for v in velocities {
                    for branch in BRANCHES {
                        let full = damper_force_from_factors(&p, v, &factors, vm, branch);
                        let values = damper_force_values(&p, v, &factors, vm, branch);
                        let at = format!("v {v}, i {current}, vm {vm}, {branch:?}");
                        assert_eq!(values.force.to_bits(), full.force.to_bits(), "{at}");
                        assert_eq!(
                            values.transition_force.to_bits(),
                            full.transition_force.to_bits(),
                            "{at}"
                        );
                        assert_eq!(
                            values.hysteresis_velocity.to_bits(),
                            full.hysteresis_velocity.to_bits(),
                            "{at}"
                        );
                        assert_eq!(
                            damper_force_value(&p, v, &factors, vm, branch).to_bits(),
                            full.force.to_bits()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn table_1_values_and_reductions() {
    assert_eq!(DamperParameters::default(), P);
    assert_eq!(
        (P.a0, P.a1, P.a2, P.a3, P.a4, P.i0, P.i1, P.f0),
        (1300.0, 1.75, 2.85, 1.55, 4.60, 0.05, -0.08, 17.9)
    );
    assert_eq!(
        (P.k1c, P.k1e, P.k2, P.k3, P.k4, P.k5, P.k6),
        (2.5, 5.2, 19.4, 2.90, 0.095, 0.65, 0.12)
    );
    assert_eq!(P.mean(), DamperParameters { k4: 0.0, ..P });
    assert_eq!(
        P.symmetric(),
        DamperParameters {
            k5: 0.0,
            k6: 0.0,
            k1e: 2.5,
            ..P
        }
    );
}

#[test]
fn branch_sign_and_relay() {
    assert_eq!(Branch::Accelerating.sign(), 1.0);
    assert_eq!(Branch::Decelerating.sign(), -1.0);
    for previous in BRANCHES {
        assert_eq!(
            Branch::from_acceleration(1e-300, previous),
            Branch::Accelerating
        );
        assert_eq!(
            Branch::from_acceleration(-3.0, previous),
            Branch::Decelerating
        );
        for no_information in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                Branch::from_acceleration(no_information, previous),
                previous
            );
        }
    }
}

#[test]
fn logistic_hand_values() {
    // 1 / (1 + e^0) = 1/2; 1 / (1 + e^{-ln 3}) = 1 / (1 + 1/3) = 3/4; and 1/4 by symmetry.
    assert_eq!(logistic(0.0), 0.5);
    assert_close(logistic(3f64.ln()), 0.75, 1e-15, "logistic(ln 3)");
    assert_close(logistic(-(3f64.ln())), 0.25, 1e-15, "logistic(-ln 3)");
    // e^{-2.9925} = 0.050161875149..., 1 / 1.050161875149 = 0.952234149481
    assert_close(logistic(2.9925), 0.952234149481, 1e-11, "logistic(2.9925)");
}

#[test]
fn logistic_extremes_and_symmetry() {
    assert_eq!(logistic(1000.0), 1.0);
    assert_eq!(logistic(-1000.0), 0.0);
    assert_eq!(logistic(f64::INFINITY), 1.0);
    assert_eq!(logistic(f64::NEG_INFINITY), 0.0);
    // e^{-700} ~ 9.86e-305 is still representable, so the result must not be 0.
    assert_close(logistic(-700.0), (-700f64).exp(), 1e-14, "logistic(-700)");
    assert!(logistic(f64::NAN).is_nan());
    let mut previous = 0.0;
    for z in grid(-60.0, 60.0, 2400) {
        let value = logistic(z);
        assert!((0.0..=1.0).contains(&value));
        assert!(value >= previous, "logistic not monotone at {z}");
        // Two roundings of values near 1: at most two ulps of 1.
        assert!(
            (value + logistic(-z) - 1.0).abs() <= 4.5e-16,
            "symmetry at {z}"
        );
        let slope = logistic_slope(z);
        let h = 1e-5;
        let numeric = (logistic(z + h) - logistic(z - h)) / (2.0 * h);
        assert!((slope - numeric).abs() <= 1e-10, "slope at {z}");
        previous = value;
    }
    // Where 1 - logistic(z) has no digits left, the slope still has its true value e^{-z}.
    assert_close(logistic_slope(50.0), (-50f64).exp(), 1e-14, "slope(50)");
}

#[test]
fn tanh_slope_matches_closed_form_and_never_fails() {
    for x in grid(-20.0, 20.0, 800) {
        let cosh = x.cosh();
        assert_close(tanh_slope(x), 1.0 / (cosh * cosh), 1e-13, "sech^2");
    }
    // sech^2(30) = 4 e^{-60} to 1e-26, where 1 - tanh^2 is already exactly 0.
    assert_close(tanh_slope(30.0), 4.0 * (-60f64).exp(), 1e-14, "sech^2(30)");
    assert_eq!(tanh_slope(1e6), 0.0);
    assert_eq!(tanh_slope(f64::INFINITY), 0.0);
    assert_eq!(tanh_slope(f64::NEG_INFINITY), 0.0);
}

#[test]
fn transition_force_hand_values() {
    // i = 0, v_m = 0: current factor 1 + k2 (l(a2 I0) - l(a2 I0)) = 1 exactly, and
    // 1 + e^0 = 2, so f_t = 2 f0 = 35.8 N.
    assert_eq!(transition_force(&P, 0.0, 0.0), 2.0 * P.f0);
    assert_eq!(transition_force(&P, 0.0, 0.0), 35.8);
    // i = 1 A, v_m = 0.2 m/s:
    //   1 + e^{1.75 * 0.2} = 1 + e^{0.35} = 1 + 1.4190675486 = 2.4190675486
    //   l(2.85 * 1.05) = l(2.9925) = 1 / (1 + 0.0501618751) = 0.9522341495
    //   l(2.85 * 0.05) = l(0.1425) = 1 / (1 + 0.8671875543) = 0.5355648380
    //   current factor = 1 + 19.4 * (0.9522341495 - 0.5355648380) = 9.0833846430
    //   f_t = 17.9 * 2.4190675486 * 9.0833846430 = 43.3013091198 * 9.0833846430
    //       = 393.3224463 N
    assert_close(transition_force(&P, 1.0, 0.2), 393.3224463, 1e-9, "f_t");
}

#[test]
fn hysteresis_velocity_hand_values() {
    // i = 1 A, v_m = 0.2 m/s:
    //   l(1.55 * (1 - 0.08)) = l(1.426) = 1 / (1 + 0.2402680750) = 0.8062773042
    //   l(1.55 * -0.08) = l(-0.124) = 1 / (1 + 1.1320158710) = 0.4690396604
    //   factor = 1 + 2.9 * (0.8062773042 - 0.4690396604) = 1.9779891672
    //   v_h = -s * 0.095 * 0.2 * 1.9779891672 = -s * 0.0375817942 m/s
    let accelerating = hysteresis_velocity(&P, 1.0, 0.2, Branch::Accelerating);
    let decelerating = hysteresis_velocity(&P, 1.0, 0.2, Branch::Decelerating);
    assert_close(accelerating, -0.0375817942, 1e-9, "v_h accelerating");
    assert_close(decelerating, 0.0375817942, 1e-9, "v_h decelerating");
    // i = 0: factor 1, v_h = -s k4 v_m = -0.095 * 0.5 = -0.0475 on the accelerating branch.
    assert_close(
        hysteresis_velocity(&P, 0.0, 0.5, Branch::Accelerating),
        -0.0475,
        1e-15,
        "v_h at i = 0",
    );
    for branch in BRANCHES {
        assert_eq!(hysteresis_velocity(&P, 1.0, 0.0, branch), 0.0);
        assert_eq!(hysteresis_velocity(&P.mean(), 1.0, 0.7, branch), 0.0);
    }
}

#[test]
fn damping_coefficients_hand_values() {
    assert_eq!(damping_coefficients(&P, 0.0), (2.5, 5.2));
    // e^{-4.6 * 0.5} = e^{-2.3} = 0.1002588437; 2.5 * that = 0.2506471093,
    // 5.2 * that = 0.5213459874
    let (compression, rebound) = damping_coefficients(&P, 0.5);
    assert_close(compression, 0.2506471093, 1e-9, "k_vc");
    assert_close(rebound, 0.5213459874, 1e-9, "k_ve");
}

#[test]
fn damper_force_hand_values() {
    // v_m = 0, i = 0: f_t = 35.8 N, f_d = 0.65 * 35.8 = 23.27 N, v_h = v_d = 0,
    // k_vc = 2.5, k_ve = 5.2; the branch has no effect.
    for branch in BRANCHES {
        // v = 0.1: tanh(1300 * 0.1 / 2) = tanh(65) = 1 - 2e^{-130} = 1 in f64.
        //   f = (35.8 - 23.27) * (1 + 2.5 * 0.1) = 12.53 * 1.25 = 15.6625 N
        let f = damper_force(&P, 0.1, 0.0, 0.0, branch);
        assert_close(f.force, 15.6625, 1e-14, "f(0.1, 0)");
        assert_eq!(f.damping_coefficient, 2.5);
        // v = -0.1: tanh(-65) = -1.
        //   f = (-35.8 - 23.27) * (1 + 5.2 * 0.1) = -59.07 * 1.52 = -89.7864 N
        let f = damper_force(&P, -0.1, 0.0, 0.0, branch);
        assert_close(f.force, -89.7864, 1e-14, "f(-0.1, 0)");
        assert_eq!(f.damping_coefficient, 5.2);
        // v = 0.001: tanh(0.65) = 0.5716699661
        //   f = (35.8 * 0.5716699661 - 23.27) * (1 + 2.5 * 0.001)
        //     = (20.4657847864 - 23.27) * 1.0025 = -2.8112257522 N
        let f = damper_force(&P, 0.001, 0.0, 0.0, branch);
        assert_close(f.force, -2.8112257522, 1e-9, "f(0.001, 0)");
    }

    // i = 1 A, v_m = 0.2 m/s: f_t = 393.3224463 N, f_d = 0.65 f_t = 255.6595901 N,
    // |v_h| = 0.0375817942 m/s, v_d = 0.12 * 0.2 = 0.024 m/s,
    // e^{-4.6 * 0.2} = e^{-0.92} = 0.3985190411, k_vc = 0.9962976027, k_ve = 2.0722990136.
    //
    // v = 0.3, decelerating: v + v_h + v_d = 0.3618 m/s, tanh(235) = 1.
    //   f = 0.35 * 393.3224463 * (1 + 0.9962976027 * 0.3)
    //     = 137.6628562 * 1.2988892808 = 178.8088083 N
    let f = damper_force(&P, 0.3, 1.0, 0.2, Branch::Decelerating);
    assert_close(f.force, 178.8088083, 1e-9, "f(0.3, 1, 0.2, dec)");
    assert_close(f.force_offset, 255.6595901, 1e-9, "f_d");
    assert_close(f.velocity_offset, 0.024, 1e-15, "v_d");
    assert_close(f.damping_coefficient, 0.9962976027, 1e-9, "k_vc");
    // v = -0.2, accelerating: tanh saturates at -1.
    //   f = -1.65 * 393.3224463 * (1 + 2.0722990136 * 0.2)
    //     = -648.9820364 * 1.4144598027 = -917.9590031 N
    let f = damper_force(&P, -0.2, 1.0, 0.2, Branch::Accelerating);
    assert_close(f.force, -917.9590031, 1e-9, "f(-0.2, 1, 0.2, acc)");
    assert_close(f.damping_coefficient, 2.0722990136, 1e-9, "k_ve");
    // v = 0.015, accelerating, inside the transition:
    //   v + v_h + v_d = 0.015 - 0.0375817942 + 0.024 = 0.0014182058 m/s
    //   tanh(650 * 0.0014182058) = tanh(0.9218337846) = 0.7267637745
    //   f = (393.3224463 * 0.7267637745 - 255.6595901) * (1 + 0.9962976027 * 0.015)
    //     = (285.8525057 - 255.6595901) * 1.0149444640 = 30.1929156 * 1.0149444640
    //     = 30.6441325 N
    let f = damper_force(&P, 0.015, 1.0, 0.2, Branch::Accelerating);
    assert_close(f.force, 30.6441325, 1e-8, "f(0.015, 1, 0.2, acc)");
    assert_close(f.hysteresis_velocity, -0.0375817942, 1e-9, "v_h");
    assert_close(f.transition_force, 393.3224463, 1e-9, "f_t");
}

#[test]
fn zero_crossing_at_closed_form_velocity() {
    // i = 0, v_m = 0: artanh(0.65) = ln(1.65 / 0.35) / 2 = ln(4.7142857143) / 2
    //   = 1.5505974124 / 2 = 0.7752987062, v0 = 2/1300 * 0.7752987062 = 0.0011927672403 m/s
    assert_close(
        zero_crossing_velocity(&P, 0.0, 0.0, Branch::Accelerating),
        0.0011927672403,
        1e-10,
        "v0",
    );
    for branch in BRANCHES {
        for current in grid(0.0, 1.5, 15) {
            for vm in grid(0.0, 1.0, 20) {
                let v0 = zero_crossing_velocity(&P, current, vm, branch);
                let at = damper_force(&P, v0, current, vm, branch);
                // tanh is evaluated at a rounded argument: allow a few ulps of f_t.
                assert!(
                    at.force.abs() <= 1e-12 * at.transition_force,
                    "f(v0) = {} at i = {current}, v_m = {vm}",
                    at.force
                );
                let below = damper_force(&P, v0 - 1e-6, current, vm, branch).force;
                let above = damper_force(&P, v0 + 1e-6, current, vm, branch).force;
                assert!(below < 0.0 && above > 0.0, "no sign change at v0");
            }
        }
    }
}

#[test]
fn force_lags_velocity() {
    for current in grid(0.0, 1.5, 15) {
        for vm in grid(0.01, 1.0, 20) {
            let accelerating = zero_crossing_velocity(&P, current, vm, Branch::Accelerating);
            let decelerating = zero_crossing_velocity(&P, current, vm, Branch::Decelerating);
            assert!(accelerating > decelerating);
            // Between the two crossings the accelerating branch still pulls (f < 0)
            // while the decelerating one already pushes (f > 0).
            let middle = 0.5 * (accelerating + decelerating);
            assert!(damper_force(&P, middle, current, vm, Branch::Accelerating).force < 0.0);
            assert!(damper_force(&P, middle, current, vm, Branch::Decelerating).force > 0.0);
        }
    }
}

#[test]
fn force_has_sign_of_velocity_outside_transition() {
    // Ten transition widths (4 / a0 each) from the zero crossing, tanh is within 1e-17
    // of +-1 and, since k5 < 1, the force has the sign of v - v0.
    let margin = 40.0 / P.a0;
    for branch in BRANCHES {
        for current in grid(0.0, 1.5, 6) {
            for vm in grid(0.0, 1.0, 10) {
                let v0 = zero_crossing_velocity(&P, current, vm, branch);
                for v in grid(-1.5, 1.5, 300) {
                    if (v - v0).abs() < margin {
                        continue;
                    }
                    let f = damper_force(&P, v, current, vm, branch).force;
                    assert_eq!(f > 0.0, v > v0, "v = {v}, v0 = {v0}, f = {f}");
                }
            }
        }
    }
}

#[test]
fn mean_model_ignores_branch() {
    let mean = P.mean();
    for current in grid(0.0, 1.5, 10) {
        for vm in grid(0.0, 1.0, 10) {
            for v in grid(-0.5, 0.5, 200) {
                let accelerating = damper_force(&mean, v, current, vm, Branch::Accelerating);
                let decelerating = damper_force(&mean, v, current, vm, Branch::Decelerating);
                assert_eq!(accelerating.force, decelerating.force);
                assert_eq!(
                    accelerating.dforce_dpeak_velocity,
                    decelerating.dforce_dpeak_velocity
                );
            }
        }
    }
}

#[test]
fn symmetric_model_is_odd() {
    let symmetric = P.symmetric();
    for branch in BRANCHES {
        for current in grid(0.0, 1.5, 10) {
            for vm in grid(0.0, 1.0, 10) {
                for v in grid(0.0, 0.5, 250) {
                    let forward = damper_force(&symmetric, v, current, vm, branch).force;
                    let mirrored = damper_force(&symmetric, -v, current, vm, other(branch)).force;
                    assert!(
                        (forward + mirrored).abs() <= 1e-13 * forward.abs().max(1.0),
                        "f({v}) = {forward}, f({}) = {mirrored}",
                        -v
                    );
                }
            }
        }
    }
}

#[test]
fn force_grows_with_current() {
    // The mean model has no current-dependent offset, so |f| grows with i at every v
    // (df/di = (tanh - k5) (1 + k_v|v|) df_t/di has the sign of f).
    let mean = P.mean();
    for vm in grid(0.0, 1.0, 10) {
        for v in grid(-0.5, 0.5, 200) {
            let mut previous = 0.0;
            for current in grid(0.0, 1.5, 30) {
                let magnitude = damper_force(&mean, v, current, vm, Branch::Accelerating)
                    .force
                    .abs();
                assert!(magnitude >= previous, "mean |f| falls with i at v = {v}");
                previous = magnitude;
            }
        }
    }
    // With hysteresis the zero crossing moves with i, so inside the band it sweeps
    // through |f| need not grow; outside it (all crossings ten widths away) it must.
    let margin = 40.0 / P.a0;
    let currents: Vec<f64> = grid(0.0, 1.5, 30).collect();
    for branch in BRANCHES {
        for vm in grid(0.0, 1.0, 10) {
            let crossings: Vec<f64> = currents
                .iter()
                .map(|&i| zero_crossing_velocity(&P, i, vm, branch))
                .collect();
            let lowest = crossings.iter().copied().fold(f64::INFINITY, f64::min);
            let highest = crossings.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for v in grid(-1.0, 1.0, 400) {
                if v > lowest - margin && v < highest + margin {
                    continue;
                }
                let mut previous = 0.0;
                for &current in &currents {
                    let magnitude = damper_force(&P, v, current, vm, branch).force.abs();
                    assert!(magnitude > previous, "|f| falls with i at v = {v}");
                    previous = magnitude;
                }
            }
        }
    }
}

#[test]
fn transition_force_and_coefficients_monotone() {
    for vm in grid(0.0, 2.0, 40) {
        let mut previous = f64::NEG_INFINITY;
        for current in grid(-0.5, 2.0, 50) {
            let f_t = transition_force(&P, current, vm);
            assert!(f_t > previous);
            // For i >= 0 the current factor is at least 1, so f_t >= f0 (1 + e^{a1 v_m}).
            if current >= 0.0 {
                assert!(f_t >= P.f0 * (1.0 + exp(P.a1 * vm)));
            }
            previous = f_t;
        }
    }
    // The current factor crosses zero near -0.0724 A (see the module documentation):
    // l(a2 (i + I0)) = l(0.1425) - 1/19.4 = 0.5355648 - 0.0515464 = 0.4840184,
    // a2 (i + I0) = ln(0.4840184 / 0.5159816) = -0.0639482, i = -0.0224380 - 0.05.
    assert!(transition_force(&P, -0.0723, 0.3) > 0.0);
    assert!(transition_force(&P, -0.0726, 0.3) < 0.0);
    for current in grid(0.0, 1.5, 15) {
        let mut previous_force = 0.0;
        let mut previous_coefficients = (f64::INFINITY, f64::INFINITY);
        for vm in grid(0.0, 2.0, 40) {
            let f_t = transition_force(&P, current, vm);
            let coefficients = damping_coefficients(&P, vm);
            assert!(f_t > previous_force);
            assert!(coefficients.0 < previous_coefficients.0);
            assert!(coefficients.1 < previous_coefficients.1);
            // Eq. 4 keeps the rebound/compression ratio at k1e / k1c for every v_m.
            assert_close(coefficients.1 / coefficients.0, 5.2 / 2.5, 1e-15, "ratio");
            previous_force = f_t;
            previous_coefficients = coefficients;
        }
    }
}

/// Central difference of `f` at `x` with step `h`.
fn central(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

fn assert_derivative(analytic: f64, numeric: f64, scale: f64, what: &str) {
    assert!(
        (analytic - numeric).abs() <= 2e-7 * (analytic.abs() + scale),
        "{what}: analytic {analytic:e}, finite difference {numeric:e}"
    );
}

#[test]
fn partial_derivatives_match_finite_differences() {
    let mut checked = 0;
    for branch in BRANCHES {
        for current in grid(0.0, 1.5, 6) {
            for vm in grid(0.0, 1.2, 6) {
                let v0 = zero_crossing_velocity(&P, current, vm, branch);
                // Points across the transition (a few widths either side of the zero
                // crossing, where the force is steepest) and on the post-yield parts.
                let near = [-6e-3, -2e-3, -8e-4, -3e-4, 0.0, 3e-4, 8e-4, 2e-3, 6e-3];
                let far = [-0.9, -0.35, -0.06, 0.06, 0.35, 0.9];
                let velocities = near.iter().map(|dv| v0 + dv).chain(far);
                for v in velocities {
                    // |v| has a kink at 0; stay well clear of it.
                    if v.abs() < 1e-5 {
                        continue;
                    }
                    let at = damper_force(&P, v, current, vm, branch);
                    // Where a derivative passes through zero only an absolute test makes
                    // sense; f_t per unit of v, i or v_m is far below their typical sizes
                    // (f_t a0 / 2, f_t a2, f_t a1), so it is a strict floor.
                    let scale = at.transition_force;
                    let by_velocity =
                        central(|x| damper_force(&P, x, current, vm, branch).force, v, 1e-8);
                    assert_derivative(at.dforce_dvelocity, by_velocity, scale, "df/dv");
                    let by_current =
                        central(|x| damper_force(&P, v, x, vm, branch).force, current, 1e-7);
                    assert_derivative(at.dforce_dcurrent, by_current, scale, "df/di");
                    // Eqs. 2-5 are smooth through v_m = 0, so the difference may straddle it.
                    let by_peak =
                        central(|x| damper_force(&P, v, current, x, branch).force, vm, 1e-7);
                    assert_derivative(at.dforce_dpeak_velocity, by_peak, scale, "df/dvm");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000);
}

#[test]
fn velocity_derivative_at_zero_is_compression_side() {
    for branch in BRANCHES {
        for current in grid(0.0, 1.5, 6) {
            for vm in grid(0.0, 1.2, 6) {
                let at_zero = damper_force(&P, 0.0, current, vm, branch);
                let compression = damper_force(&P, 1e-12, current, vm, branch);
                let rebound = damper_force(&P, -1e-12, current, vm, branch);
                assert_close(
                    at_zero.dforce_dvelocity,
                    compression.dforce_dvelocity,
                    1e-6,
                    "df/dv(0) vs df/dv(0+)",
                );
                assert_eq!(at_zero.damping_coefficient, compression.damping_coefficient);
                // The one-sided limits differ by (f_t tanh - f_d)(k_vc + k_ve) at v = 0:
                // f(0) (k_vc + k_ve), which is not zero here because the crossing is
                // not at 0.
                let jump = compression.dforce_dvelocity - rebound.dforce_dvelocity;
                let expected_jump =
                    at_zero.force * (at_zero.damping_coefficient + rebound.damping_coefficient);
                assert_close(jump, expected_jump, 1e-5, "kink at v = 0");
                // Second-order one-sided difference, (-3 f(0) + 4 f(h) - f(2h)) / (2h),
                // sees only v >= 0: the right derivative.
                let h = 1e-8;
                let force_at = |v: f64| damper_force(&P, v, current, vm, branch).force;
                let forward =
                    (-3.0 * at_zero.force + 4.0 * force_at(h) - force_at(2.0 * h)) / (2.0 * h);
                assert_derivative(
                    at_zero.dforce_dvelocity,
                    forward,
                    at_zero.transition_force,
                    "right derivative at 0",
                );
            }
        }
    }
    // -0.0 is compression too.
    let minus_zero = damper_force(&P, -0.0, 0.5, 0.3, Branch::Accelerating);
    let zero = damper_force(&P, 0.0, 0.5, 0.3, Branch::Accelerating);
    assert_eq!(minus_zero, zero);
}

#[test]
fn extreme_arguments_stay_finite() {
    for branch in BRANCHES {
        for v in [-1e300, -1e6, -1e3, 1e3, 1e6, 1e300] {
            let f = damper_force(&P, v, 1.0, 0.3, branch);
            assert!(f.force.is_finite(), "f({v})");
            assert!(f.dforce_dvelocity.is_finite(), "df/dv({v})");
            assert!(f.dforce_dcurrent.is_finite(), "df/di({v})");
            assert!(f.dforce_dpeak_velocity.is_finite(), "df/dvm({v})");
            // Saturated: tanh = sign(v), and the tanh slope has underflowed to 0.
            let saturated = f.transition_force * v.signum() - f.force_offset;
            assert_close(
                f.force,
                saturated * (1.0 + f.damping_coefficient * v.abs()),
                1e-14,
                "saturated force",
            );
        }
        for current in [-1e3, 1e3] {
            let f = damper_force(&P, 0.2, current, 0.3, branch);
            assert!(f.force.is_finite() && f.dforce_dcurrent.is_finite());
        }
    }
}
