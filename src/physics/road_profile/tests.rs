//! The profile against independent evaluations: std's cosine, finite
//! differences, and its own bits at other arguments.

use super::*;
use std::f64::consts::PI;

fn class_c(seed: i32, bump: Option<Bump>) -> RoadProfile {
    RoadProfile::new(RoadParameters {
        gd_n0: 256e-6,
        waviness: 2.0,
        n_min: 0.011,
        n_max: 2.83,
        seed,
        bump,
    })
    .unwrap()
}

#[test]
fn is_the_sum_of_its_cosines() {
    let road = class_c(7, None);
    for i in 0..2000 {
        let s = i as f64 * 1.37 - 100.0;
        let (z, slope) = road.at(s);
        let (mut z_std, mut slope_std) = (0.0, 0.0);
        for t in &road.terms {
            let angle = TAU * (t.frequency * s + t.phase);
            z_std += t.amplitude * angle.cos();
            slope_std -= TAU * t.frequency * t.amplitude * angle.sin();
        }
        // A phase of up to 1e3 turns in radians loses about 1e-13 in std's argument.
        assert!((z - z_std).abs() < 1e-12 * road.rms().max(1.0), "{s}");
        assert!((slope - slope_std).abs() < 1e-11, "{s}");
    }
}

#[test]
fn the_slope_is_the_derivative_of_the_profile() {
    let road = class_c(3, None);
    // A central difference of step h errs by h^2/6 z''' <= h^2/6 sum a (2 pi n)^3.
    let h = 1e-4;
    let third: f64 = road
        .terms
        .iter()
        .map(|t| t.amplitude * (TAU * t.frequency).powi(3))
        .sum();
    let bound = h * h / 6.0 * third + 4.0 * 1e-16 * 0.1 / h;
    for i in 0..500 {
        let s = i as f64 * 3.1;
        let difference = (road.at(s + h).0 - road.at(s - h).0) / (2.0 * h);
        assert!((difference - road.at(s).1).abs() < bound, "{s}");
    }
}

#[test]
fn the_curvature_is_the_derivative_of_the_slope() {
    let road = class_c(3, None);
    // As for the slope, one order up: h^2/6 times the fourth derivative, plus
    // the rounding of the slope (1e-16 of its amplitudes' sum) over 2 h.
    let h = 1e-4;
    let fourth: f64 = road
        .terms
        .iter()
        .map(|t| t.amplitude * (TAU * t.frequency).powi(4))
        .sum();
    let slope_scale: f64 = road.terms.iter().map(|t| t.slope).sum();
    let bound = h * h / 6.0 * fourth + 4.0 * 1e-16 * slope_scale / h;
    let mut largest: f64 = 0.0;
    for i in 0..500 {
        let s = i as f64 * 3.1;
        let difference = (road.at(s + h).1 - road.at(s - h).1) / (2.0 * h);
        assert!((difference - road.curvature(s)).abs() < bound, "{s}");
        largest = largest.max(road.curvature(s).abs());
    }
    // The bound is far below the values it judges.
    assert!(bound < 1e-4 * largest, "{bound} against {largest}");
}

#[test]
fn the_bumps_curvature_is_continuous_at_its_edges() {
    let bump = Bump {
        height: 0.05,
        length: 2.0,
        position: 10.0,
    };
    let road = class_c(3, Some(bump));
    let flat = class_c(3, None);
    let k = PI / 2.0;
    for (s, expected) in [
        (9.0, 0.0),
        (10.0, 0.0),
        (11.0, -0.05 * k * k),
        (10.5, -0.05 * k * k * (PI / 4.0).sin()),
        (12.0, 0.0),
        (13.0, 0.0),
    ] {
        let own = road.curvature(s) - flat.curvature(s);
        assert!(
            (own - expected).abs() < 1e-15,
            "{s}: {own} against {expected}"
        );
    }
    // Inside, the derivative of the bump's slope.
    let h = 1e-5;
    for s in [10.3, 11.0, 11.9] {
        let difference = (bump.at(s + h).1 - bump.at(s - h).1) / (2.0 * h);
        assert!((difference - bump.curvature(s)).abs() < 1e-8, "{s}");
    }
}

#[test]
fn seeds_give_different_profiles_of_the_same_spectrum() {
    let a = class_c(1, None);
    let b = class_c(2, None);
    assert_eq!(a.rms(), b.rms());
    assert_eq!(a.components(), 257);
    let differs = (0..100)
        .filter(|&i| a.at(i as f64).0 != b.at(i as f64).0)
        .count();
    assert_eq!(differs, 100);
    // The same seed, the same profile, bit for bit.
    let again = class_c(1, None);
    for i in 0..100 {
        let s = i as f64 * 0.7;
        assert_eq!(a.at(s).0.to_bits(), again.at(s).0.to_bits());
    }
    // A negative seed is sign-extended: -1 is the state u64::MAX.
    let minus_one = class_c(-1, None);
    let mut g = SplitMix64::new(u64::MAX);
    assert_eq!(minus_one.terms[0].phase, g.next_unit());
}

#[test]
fn the_bits_are_pinned() {
    // A checksum of the profile's bits over 10 km: any change of the algorithm, the
    // generator, the grid or the sine shows here (and on another platform, any
    // difference of its arithmetic).
    let road = class_c(42, None);
    let mut hash = 0u64;
    for i in 0..10_000 {
        let (z, slope) = road.at(i as f64 * 1.0001);
        hash = hash.rotate_left(5) ^ z.to_bits();
        hash = hash.rotate_left(5) ^ slope.to_bits();
    }
    assert_eq!(hash, PINNED_HASH, "{hash:#018x}");
}

const PINNED_HASH: u64 = 0x76a0_82b4_ba4e_1671;

#[test]
fn the_mean_square_over_a_long_road_is_the_variance() {
    // Sampled every 0.1 m over 100 km: cross terms of cosines average out as
    // 1 / (pi L dn) with the smallest difference dn ~ 2.4e-4 cycles/m of the grid's
    // lowest cells.
    let road = class_c(5, None);
    let n = 1_000_000;
    let mean_square: f64 = (0..n)
        .map(|i| road.at(i as f64 * 0.1).0.powi(2))
        .sum::<f64>()
        / n as f64;
    let expected = spectrum::band_power(256e-6, 2.0, 0.011, 2.83);
    assert!(
        (mean_square / expected - 1.0).abs() < 0.05,
        "{mean_square} vs {expected}"
    );
}

#[test]
fn the_bump_adds_to_the_random_part() {
    let bump = Bump {
        height: 0.08,
        length: 0.5,
        position: 30.0,
    };
    let plain = class_c(9, None);
    let bumped = class_c(9, Some(bump));
    for i in 0..400 {
        let s = 29.0 + i as f64 * 0.01;
        let (z0, d0) = plain.at(s);
        let (z, d) = bumped.at(s);
        let (bz, bd) = bump.at(s);
        assert_eq!((z, d), (z0 + bz, d0 + bd));
    }
    assert!((bumped.at(30.25).0 - plain.at(30.25).0 - 0.08).abs() < 1e-16);
    assert!((bump.at(30.0).1 - 0.08 * PI / 0.5).abs() < 1e-15);
}

#[test]
fn unusable_parameters_are_refused() {
    let good = *class_c(1, None).parameters();
    let refused = |p: RoadParameters, fragment: &str| {
        let e = RoadProfile::new(p).unwrap_err();
        assert!(e.contains(fragment), "{e}");
    };
    refused(
        RoadParameters {
            gd_n0: -1e-6,
            ..good
        },
        "Gd(n0)",
    );
    refused(
        RoadParameters {
            gd_n0: f64::NAN,
            ..good
        },
        "Gd(n0)",
    );
    refused(
        RoadParameters {
            waviness: -0.5,
            ..good
        },
        "waviness",
    );
    refused(RoadParameters { n_min: 0.0, ..good }, "0 < n_min < n_max");
    refused(
        RoadParameters {
            n_max: 0.01,
            ..good
        },
        "0 < n_min < n_max",
    );
    refused(
        RoadParameters {
            n_min: 1e-5,
            n_max: 10.0,
            ..good
        },
        "octaves",
    );
    let flat = Bump {
        height: 0.1,
        length: 0.0,
        position: 1.0,
    };
    refused(
        RoadParameters {
            bump: Some(flat),
            ..good
        },
        "bump_length",
    );
    // Gd(n0) = 0 is a flat road.
    let flat_road = RoadProfile::new(RoadParameters { gd_n0: 0.0, ..good }).unwrap();
    assert_eq!(flat_road.at(12.3), (0.0, 0.0));
}
