//! The sine and cosine of the road's phase, written out here so that they inline
//! into the quarter car's right-hand side: `f64::sin_cos` of the phase in radians was
//! a library call with a large-argument reduction.
//!
//! The phase is reduced exactly in turns, then truncated Taylor series with the
//! coefficients `1/n!` are evaluated, whose remainder is bounded by the first
//! neglected term; the comments give the bounds. The target has no guaranteed FMA,
//! so products that must be exact are arranged to fit in 53 bits instead of using
//! `mul_add` (a library call there). Error bounds are in units of the result's last
//! place (ulp); the tests measure them against a double-double reference.
//!
//! `2 pi` was split with Python's `decimal` at 60 digits (pi from Machin's formula),
//! and the tests check the parts against `std`'s constant.

/// `2 pi = TAU_HI + TAU_LO` to about 2^-80. `TAU_HI` is `2 pi` rounded to a multiple of
/// `2^-24`: 27 significant bits, so its product with a 26-bit number is exact.
const TAU_HI: f64 = 105_414_357.0 / 16_777_216.0;
/// `2 pi - TAU_HI`, rounded.
const TAU_LO: f64 = 3.968_374_318_722_162e-9;

/// The sign bit of a double.
const SIGN_BIT: u64 = 1 << 63;

/// `2^27 + 1`: Veltkamp's splitting constant. `c = s * SPLIT; hi = c - (c - s)` gives the
/// upper 26 bits of `s` in `hi` and `lo = s - hi` exactly (no overflow here, `|s| <= 1/8`).
const SPLIT: f64 = 134_217_729.0;

/// `1.5 * 2^50`. For `0 <= y < 2^49`, `y + QUARTER_SHIFTER` lies in `[2^50, 2^51)`, where
/// the doubles are exactly the multiples of 1/4, so the addition rounds `y` to the nearest
/// quarter and subtracting the shifter back is exact; the sum's two lowest bits count
/// that quarter's quarters modulo 4 (the shifter's own low 51 bits are zero).
const QUARTER_SHIFTER: f64 = 1_688_849_860_263_936.0;

/// `2^49`: the shifter's limit. Larger phases are first reduced with `%` (exact).
const LARGE_TURNS: f64 = 562_949_953_421_312.0;

/// `(sin(2 pi turns), cos(2 pi turns))`: the sine and cosine of a phase given in turns,
/// within 1.4 ulp of the exact values (measured: 0.99 ulp) for every finite `turns`.
/// A non-finite `turns` gives NaN for both, as `f64::sin_cos` does.
///
/// Reduction, all exact: on `a = |turns|` (the sine is odd, the cosine even), the nearest
/// quarter turn `n = round(4a)/4` by the shifter, and `s = a - n` with `|s| <= 1/8` (`a`
/// and `n` are within a factor of two of each other, or `n = 0`), so that
/// `(sin, cos)(2 pi a)` is `(sin, cos)(2 pi s)` rotated by `4n mod 4` quarter turns. So a
/// phase of any size is reduced without error, where a phase in radians (`2 pi f t`,
/// hundreds of radians after minutes of simulated time) would need `pi` to many more
/// digits. From `a >= 2^49` (never reached by a simulation: 2^49 s at 1 Hz) the shifter
/// no longer rounds to quarters, and `a % 1` (exact) comes first.
#[inline(always)]
pub fn sin_cos_turns(turns: f64) -> (f64, f64) {
    let magnitude = turns.abs();
    // NaN and infinities take the `%` too, and stay NaN.
    let magnitude = if magnitude < LARGE_TURNS {
        magnitude
    } else {
        magnitude % 1.0
    };
    let shifted = magnitude + QUARTER_SHIFTER;
    let s = magnitude - (shifted - QUARTER_SHIFTER);
    let (sin, cos) = sin_cos_eighth_turn(s);
    // sin(q pi/2 + x), cos(q pi/2 + x) by the quarter turns q modulo 4.
    let (sin, cos) = match shifted.to_bits() & 3 {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    };
    (
        f64::from_bits(sin.to_bits() ^ (turns.to_bits() & SIGN_BIT)),
        cos,
    )
}

/// `(sin x, cos x)` with `x = 2 pi s`, `|s| <= 1/8`, so `|x| <= pi/4`. Write `u = 2^-53`,
/// the largest relative error of one rounding; on `[0.5, 1)` it is also the ulp.
///
/// `x` is taken two ways: `x0 = TAU s`, rounded (relative error under `1.35 u`, with the
/// constant's), for the series; and `x_hi + x_lo`, `x_hi = TAU_HI s_hi` exact (27 + 26 bits)
/// and `x_lo = TAU_HI s_lo + TAU_LO s` (under `2^-26 |x|`, rounding at about 2^-80
/// relative), for the leading terms, which must be right to the last bit. (Deriving the
/// series' `z` from `x_hi + x_lo` instead would be more accurate by about 0.2 ulp, and
/// slower: it lengthens the chain of dependent operations, which set the speed here.)
///
/// Series in `z = x0^2 <= (pi/4)^2 = 0.617` (relative error `3.7 u`), alternating with
/// decreasing terms, so the remainder is below the first neglected term:
/// - `sin x = x + x z S(z)`, `S(z) = -1/3! + z/5! - ... + z^7/17!`; first neglected term
///   `x^19/19! < 8.3e-20` (relative to `sin x`: `(pi/4)^18 / 19! < 1.1e-19`). The tail
///   `x0 z S(z)`, at most `x^3/6 = 0.081` where `sin x` is largest (`0.707`, ulp `u`),
///   carries at most `10.4 u` relative error (`x0` 1.35, `z` 3.7, the two products 2, `S`
///   3.3): 0.84 ulp there (0.5 ulp where `sin x` is just under 1/2), plus 0.06 ulp for
///   adding `x_lo` and 0.5 ulp for the final addition to `x_hi`: under 1.4 ulp.
/// - `cos x = 1 - x^2/2 + z^2 C(z)`, `C(z) = 1/4! - z/6! + ... + z^6/16!`; first neglected
///   term `x^18/18! < 2.1e-18` (0.02 ulp of `cos x >= 0.707`). `x^2/2` is formed as
///   `x_hi^2/2 + x_lo (x_hi + x_lo/2)`; `w = 1 - x_hi^2/2` rounds and its error
///   `(1 - w) - x_hi^2/2` is exact (Fast2Sum) and added back. Rounding: the final
///   addition (0.5 ulp), `x_hi^2` (0.25 ulp after halving), `z^2 C(z) <= 0.016` with its
///   `12 u` (0.19 ulp), the small sums (0.05 ulp): under 1.0 ulp.
///
/// The quarter-turn rotation in [`sin_cos_turns`] hands either kernel to either output,
/// so both outputs have the sine's bound.
#[inline(always)]
fn sin_cos_eighth_turn(s: f64) -> (f64, f64) {
    let x0 = std::f64::consts::TAU * s;
    let split = s * SPLIT;
    let s_hi = split - (split - s);
    let s_lo = s - s_hi;
    let x_hi = TAU_HI * s_hi;
    let x_lo = TAU_HI * s_lo + TAU_LO * s;

    let z = x0 * x0;
    let z2 = z * z;
    let z4 = z2 * z2;
    // Estrin's scheme: pairs, then z^2, then z^4.
    let s01 = -1.0 / 6.0 + z * (1.0 / 120.0);
    let s23 = -1.0 / 5_040.0 + z * (1.0 / 362_880.0);
    let s45 = -1.0 / 39_916_800.0 + z * (1.0 / 6_227_020_800.0);
    let s67 = -1.0 / 1_307_674_368_000.0 + z * (1.0 / 355_687_428_096_000.0);
    let sine_series = (s01 + z2 * s23) + z4 * (s45 + z2 * s67);
    let c01 = 1.0 / 24.0 - z * (1.0 / 720.0);
    let c23 = 1.0 / 40_320.0 - z * (1.0 / 3_628_800.0);
    let c45 = 1.0 / 479_001_600.0 - z * (1.0 / 87_178_291_200.0);
    let c6 = 1.0 / 20_922_789_888_000.0;
    let cosine_series = (c01 + z2 * c23) + z4 * (c45 + z2 * c6);

    let sin = x_hi + (x_lo + x0 * z * sine_series);
    let half_square = 0.5 * (x_hi * x_hi);
    let w = 1.0 - half_square;
    let w_error = (1.0 - w) - half_square;
    let cos = w + (w_error + (z2 * cosine_series - x_lo * (x_hi + 0.5 * x_lo)));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    // ---- a double-double reference ---------------------------------------------------
    // Values as unevaluated sums hi + lo with |lo| <= ulp(hi)/2, about 106 bits; products
    // through `mul_add` (exact there: the test build's speed does not matter).

    #[derive(Clone, Copy, Debug)]
    struct Dd(f64, f64);

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let v = s - a;
        Dd(s, (a - (s - v)) + (b - v))
    }

    fn fast_two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        Dd(s, b - (s - a))
    }

    fn add(x: Dd, y: Dd) -> Dd {
        let s = two_sum(x.0, y.0);
        let t = two_sum(x.1, y.1);
        let u = fast_two_sum(s.0, s.1 + t.0);
        fast_two_sum(u.0, u.1 + t.1)
    }

    fn mul(x: Dd, y: Dd) -> Dd {
        let p = x.0 * y.0;
        let err = x.0.mul_add(y.0, -p);
        fast_two_sum(p, err + (x.0 * y.1 + x.1 * y.0))
    }

    fn div_by(x: Dd, d: f64) -> Dd {
        let q1 = x.0 / d;
        let prod = Dd(q1 * d, q1.mul_add(d, -(q1 * d)));
        let rest = add(x, Dd(-prod.0, -prod.1));
        fast_two_sum(q1, rest.0 / d)
    }

    /// `2 pi` to 106 bits: `std::f64::consts::TAU` and its rounding error.
    const TAU_DD: Dd = Dd(std::f64::consts::TAU, 2.449_293_598_294_706_4e-16);

    /// `sum_n x^n / n!` over the `n` of one parity, starting at `first` (0 or 1), with
    /// alternating signs when `alternate`, to 2^-106 relative for `|x| <= 1`.
    fn series(x: Dd, first: u32, alternate: bool) -> Dd {
        let x2 = mul(x, x);
        let mut term = if first == 0 { Dd(1.0, 0.0) } else { x };
        let mut sum = term;
        let mut n = first;
        while term.0.abs() > 1e-40 * sum.0.abs().max(1e-300) {
            term = div_by(mul(term, x2), ((n + 1) * (n + 2)) as f64);
            if alternate {
                term = Dd(-term.0, -term.1);
            }
            sum = add(sum, term);
            n += 2;
        }
        sum
    }

    /// `sin(2 pi r)` for `|r| <= 1/4`, by its series at `x = 2 pi r`, `|x| <= pi/2`.
    fn sin_turns_reference(r: f64) -> Dd {
        let x = mul(TAU_DD, Dd(r, 0.0));
        series(x, 1, true)
    }

    /// The exact `(sin, cos)(2 pi turns)` to about 2^-100, by its own exact reduction:
    /// `cos(2 pi r) = sin(2 pi (1/4 - r))` with `1/4 - |r|` exact for `|r| >= 1/8` and the
    /// cosine series below, and `sin(2 pi r) = sin(2 pi (1/2 - r))` for `|r| > 1/4`.
    fn sin_cos_turns_reference(turns: f64) -> (Dd, Dd) {
        let r = turns - turns.round();
        let a = r.abs();
        let sign = if r < 0.0 { -1.0 } else { 1.0 };
        let sin = if a <= 0.25 {
            sin_turns_reference(a)
        } else {
            sin_turns_reference(0.5 - a)
        };
        let cos = if a <= 0.125 {
            series(mul(TAU_DD, Dd(a, 0.0)), 0, true)
        } else {
            // sin(2 pi (1/4 - a)), 1/4 - a exact (Sterbenz) and in [-1/4, 1/8].
            sin_turns_reference(0.25 - a)
        };
        (Dd(sign * sin.0, sign * sin.1), cos)
    }

    /// The ulp of the exact value `hi + lo` (normal range): the spacing of the doubles
    /// in the binade that holds it, `2^(floor(log2 |value|) - 52)`.
    fn ulp(value: Dd) -> f64 {
        let hi = value.0.abs();
        let binade = f64::from_bits(hi.to_bits() & 0x7ff0_0000_0000_0000);
        // hi a power of two with the exact value just below it: the lower binade.
        let binade = if hi == binade && value.1 * value.0.signum() < 0.0 {
            binade / 2.0
        } else {
            binade
        };
        // Zero and subnormals: the subnormals' fixed spacing.
        (binade * f64::EPSILON).max(f64::from_bits(1))
    }

    /// `|computed - exact|` in ulps of the exact value.
    fn ulp_error(computed: f64, exact: Dd) -> f64 {
        // computed - exact.0 is exact when both are close (Sterbenz).
        ((computed - exact.0) - exact.1).abs() / ulp(exact)
    }

    /// `|computed - reference|` in ulps of the (double) reference.
    fn ulp_error_vs(computed: f64, reference: f64) -> f64 {
        (computed - reference).abs() / ulp(Dd(reference, 0.0))
    }

    /// A small deterministic generator for random arguments.
    struct Lcg(u64);

    impl Lcg {
        /// Uniform in [0, 1).
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Points of the test grids: fewer in debug builds, where the reference is slow.
    const POINTS: usize = if cfg!(debug_assertions) {
        100_000
    } else {
        1_000_000
    };

    /// The error bounds derived in the functions' documentation, ulp.
    const SIN_BOUND: f64 = 1.4;
    const COS_BOUND: f64 = SIN_BOUND;

    #[derive(Default)]
    struct Worst {
        exact: f64,
        exact_at: f64,
        std: f64,
        std_at: f64,
        std_vs_exact: f64,
    }

    impl Worst {
        fn record(&mut self, at: f64, ours: f64, std: f64, exact: Dd) {
            let e = ulp_error(ours, exact);
            if e > self.exact {
                self.exact = e;
                self.exact_at = at;
            }
            let e = ulp_error_vs(ours, std);
            if e > self.std {
                self.std = e;
                self.std_at = at;
            }
            self.std_vs_exact = self.std_vs_exact.max(ulp_error(std, exact));
        }

        /// Ours within `bound` ulp of the exact value (the bounds derived above) and
        /// within 2 ulp of std.
        fn check(&self, what: &str, bound: f64) {
            println!(
                "{what}: ours {:.3} ulp from exact (at {:e}), {:.3} ulp from std (at {:e}); \
                 std {:.3} ulp from exact",
                self.exact, self.exact_at, self.std, self.std_at, self.std_vs_exact
            );
            assert!(
                self.exact <= bound,
                "{what}: {} ulp at {:e}",
                self.exact,
                self.exact_at
            );
            assert!(
                self.std <= 2.0,
                "{what}: {} ulp from std at {:e}",
                self.std,
                self.std_at
            );
        }
    }

    #[test]
    fn constants_split_their_values() {
        // TAU_HI has the claimed 27 bits, and TAU_HI + TAU_LO is 2 pi: it rounds to std's
        // constant and agrees with the reference's double-double one.
        let tau_bits = TAU_HI * 16_777_216.0;
        assert!(tau_bits == tau_bits.round() && tau_bits < (1u64 << 27) as f64);
        assert_eq!(TAU_HI + TAU_LO, std::f64::consts::TAU);
        let tau_rest = add(TAU_DD, Dd(-TAU_HI, 0.0));
        assert!((tau_rest.0 - TAU_LO).abs() <= 1e-16 * TAU_LO);
        // The reference's 2 pi to 106 bits: sin(pi) = 0 through the reference itself.
        let pi_sin = sin_turns_reference(0.5);
        assert!(pi_sin.0.abs() < 1e-30, "sin(pi) = {:e}", pi_sin.0);
        // The shifter's low 51 bits are zero.
        assert_eq!(QUARTER_SHIFTER.to_bits() & ((1 << 51) - 1), 0);
        assert_eq!(QUARTER_SHIFTER, 1.5 * 2f64.powi(50));
        assert_eq!(LARGE_TURNS, 2f64.powi(49));
    }

    #[test]
    fn reference_agrees_with_std() {
        // The reference is checked independently of our function: std's sin_cos (of the
        // argument with its rounding corrected) is within about an ulp of it, so a
        // mistake in it would show here.
        for i in 0..100_000 {
            let turns = i as f64 * 1.234_567e-5 - 0.6;
            let (sin, cos) = sin_cos_turns_reference(turns);
            let (std_sin, std_cos) = std_sin_cos_turns(turns);
            assert!(ulp_error(std_sin, sin) < 1.1, "sin {turns}");
            assert!(ulp_error(std_cos, cos) < 1.1, "cos {turns}");
        }
    }

    /// std's `sin_cos` of `2 pi r`, `r` the exact fraction of a turn, with the rounding
    /// error of the argument `2 pi r` corrected to first order: the comparison std allows.
    fn std_sin_cos_turns(turns: f64) -> (f64, f64) {
        let r = turns - turns.round();
        let a = std::f64::consts::TAU * r;
        let a_error = std::f64::consts::TAU.mul_add(r, -a) + TAU_DD.1 * r;
        let (sin, cos) = a.sin_cos();
        (sin + a_error * cos, cos - a_error * sin)
    }

    #[test]
    fn sin_cos_turns_within_bounds_on_dense_grids() {
        // The road's phase f t for t in [0, 1e4] s at several frequencies, Hz.
        for frequency in [0.1, 1.2, 3.7, 10.0, 25.0] {
            let mut worst_sin = Worst::default();
            let mut worst_cos = Worst::default();
            for i in 0..POINTS {
                let t = 1e4 * i as f64 / (POINTS - 1) as f64;
                let turns = frequency * t;
                let (sin, cos) = sin_cos_turns(turns);
                let (exact_sin, exact_cos) = sin_cos_turns_reference(turns);
                let (std_sin, std_cos) = std_sin_cos_turns(turns);
                worst_sin.record(turns, sin, std_sin, exact_sin);
                worst_cos.record(turns, cos, std_cos, exact_cos);
            }
            worst_sin.check(&format!("sin at {frequency} Hz"), SIN_BOUND);
            worst_cos.check(&format!("cos at {frequency} Hz"), COS_BOUND);
        }
        // The kernel's whole range, densely, and tiny phases.
        let mut worst_sin = Worst::default();
        let mut worst_cos = Worst::default();
        for i in 0..POINTS {
            let turns = -0.5 + i as f64 / (POINTS - 1) as f64;
            let (sin, cos) = sin_cos_turns(turns);
            let (exact_sin, exact_cos) = sin_cos_turns_reference(turns);
            let (std_sin, std_cos) = std_sin_cos_turns(turns);
            worst_sin.record(turns, sin, std_sin, exact_sin);
            worst_cos.record(turns, cos, std_cos, exact_cos);
        }
        worst_sin.check("sin on [-1/2, 1/2] turns", SIN_BOUND);
        worst_cos.check("cos on [-1/2, 1/2] turns", COS_BOUND);
        let mut worst_tiny = Worst::default();
        for i in 0..1000 {
            let turns = 10f64.powf(-300.0 + 0.29 * i as f64);
            let (sin, _) = sin_cos_turns(turns);
            let exact = sin_turns_reference(turns);
            worst_tiny.record(turns, sin, exact.0, exact);
        }
        worst_tiny.check("sin of tiny phases", SIN_BOUND);
    }

    #[test]
    fn sin_cos_turns_special_values() {
        for turns in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (sin, cos) = sin_cos_turns(turns);
            assert!(sin.is_nan() && cos.is_nan(), "{turns}");
            let (std_sin, std_cos) = turns.sin_cos();
            assert!(std_sin.is_nan() && std_cos.is_nan());
        }
        // Zeros keep their sign, as std's do.
        for zero in [0.0, -0.0] {
            let (sin, cos) = sin_cos_turns(zero);
            let (std_sin, std_cos) = f64::sin_cos(zero);
            assert_eq!(
                (sin.to_bits(), cos.to_bits()),
                (std_sin.to_bits(), std_cos.to_bits())
            );
        }
        // Exact quarter turns give exact values.
        for (turns, expected) in [
            (0.25, (1.0, 0.0)),
            (0.5, (0.0, -1.0)),
            (0.75, (-1.0, 0.0)),
            (1.0, (0.0, 1.0)),
            (-0.25, (-1.0, 0.0)),
            (1e6 + 0.25, (1.0, 0.0)),
        ] {
            let (sin, cos) = sin_cos_turns(turns);
            assert_eq!((sin, cos), expected, "{turns}");
        }
        // Large phases: every double from 2^52 up is an integer, from 2^51 a multiple of
        // 1/2, so the exact values are 0 and +-1.
        let mut random = Lcg(7);
        for i in 0..10_000 {
            let turns =
                2f64.powf(51.0 + 970.0 * random.next()) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let (sin, cos) = sin_cos_turns(turns);
            let expected_cos = if turns % 1.0 == 0.0 { 1.0 } else { -1.0 };
            assert!(sin == 0.0 && cos == expected_cos, "{turns:e}: {sin} {cos}");
        }
        for turns in [
            f64::MAX,
            f64::MIN,
            2f64.powi(51) + 0.5,
            2f64.powi(52) + 1.0,
            2f64.powi(53) + 2.0,
        ] {
            let (sin, cos) = sin_cos_turns(turns);
            let expected_cos = if turns % 1.0 == 0.0 { 1.0 } else { -1.0 };
            assert!(sin == 0.0 && cos == expected_cos, "{turns:e}: {sin} {cos}");
        }
        // Around the shifter's limit 2^49, where the doubles are multiples of 1/128 to 1.
        for i in 0..10_000 {
            let turns = 2f64.powf(45.0 + 8.0 * random.next()) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let (sin, cos) = sin_cos_turns(turns);
            let (exact_sin, exact_cos) = sin_cos_turns_reference(turns);
            assert!(ulp_error(sin, exact_sin) <= SIN_BOUND, "sin {turns:e}");
            assert!(ulp_error(cos, exact_cos) <= COS_BOUND, "cos {turns:e}");
        }
        // sin^2 + cos^2 = 1 to rounding over many turns.
        for i in 0..100_000 {
            let (sin, cos) = sin_cos_turns(i as f64 * 0.012_345_678_9);
            assert!((sin * sin + cos * cos - 1.0).abs() < 4.5e-16);
        }
    }
}
