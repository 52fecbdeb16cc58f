//! The two elementary functions of the quarter car's right-hand side, written out
//! here so that they inline into it: `exp` (up to five per damper force) and the
//! sine and cosine of the road's phase (`f64::sin_cos` of the phase in radians was a
//! library call with a large-argument reduction).
//!
//! Both reduce their argument exactly, then evaluate truncated Taylor series with
//! the coefficients `1/n!`, whose remainder is bounded by the first neglected term;
//! the comments give the bounds. The exponential also takes a table of `2^(j/32)`,
//! computed at compile time. The target has no guaranteed FMA, so products that must
//! be exact are arranged to fit in 53 bits instead of using `mul_add` (a library call
//! there). Error bounds are in units of the result's last place (ulp); the tests
//! measure them against a double-double reference.
//!
//! Constants were derived with Python's `decimal` at 60 digits (`Decimal(2).ln()`;
//! pi from Machin's formula), and the tests check them against `std`'s.

/// `1.5 * 2^52`. For `|y| < 2^51`, `y + ROUND_SHIFTER` lies in `[2^52, 2^53)`, where the
/// doubles are exactly the integers, so the addition rounds `y` to the nearest integer
/// (ties to even) and subtracting the shifter back is exact. The low bits of the sum's
/// representation are then that integer modulo a power of two (two's complement, since
/// the shifter's own low 51 bits are zero). This replaces `f64::round`, which is a library
/// call on the baseline x86-64 target, and a float-to-integer conversion.
const ROUND_SHIFTER: f64 = 6_755_399_441_055_744.0;

/// `ln 2 = LN2_HI + LN2_LO` to about 2^-85. `LN2_HI` is `ln 2` rounded to a multiple of
/// `2^-32` (a 32-bit integer over `2^32`), so `k * LN2_HI` is exact for `|k| < 2^21`.
const LN2_HI: f64 = 2_977_044_472.0 / 4_294_967_296.0;
/// `ln 2 - LN2_HI`, rounded.
const LN2_LO: f64 = -4.200_915_072_681_084_6e-11;

/// `2 pi = TAU_HI + TAU_LO` to about 2^-80. `TAU_HI` is `2 pi` rounded to a multiple of
/// `2^-24`: 27 significant bits, so its product with a 26-bit number is exact.
const TAU_HI: f64 = 105_414_357.0 / 16_777_216.0;
/// `2 pi - TAU_HI`, rounded.
const TAU_LO: f64 = 3.968_374_318_722_162e-9;

/// The sign bit of a double.
const SIGN_BIT: u64 = 1 << 63;

/// `2^27 + 1`: Veltkamp's splitting constant. `c = s * SPLIT; hi = c - (c - s)` gives the
/// upper 26 bits of `s` in `hi` and `lo = s - hi` exactly (no overflow for the values
/// split here: `|s| <= 1/8`, and the exponential's table entries).
const SPLIT: f64 = 134_217_729.0;

/// The fast path of [`exp`] covers `|x| <= EXP_FAST_LIMIT`: there `k = round(32 x / ln 2)`
/// lies in `[-32502, 32502]`, so `2^floor(k/32)` is a normal double built from its exponent
/// bits, and `e^x >= e^-704 > 2^-1015.7` is far enough above the subnormals
/// (`2^-1022 = 2.2e-308`) that the last product, about `0.011 e^x`, loses at most
/// `2^-1075` to gradual underflow, under 0.01 ulp of the result. Beyond it (overflow from
/// 709.78, gradual underflow below -708.4, infinities, NaN), [`exp`] returns `f64::exp`.
pub const EXP_FAST_LIMIT: f64 = 704.0;

/// Steps of the exponential's table: `2^(j / EXP_STEPS)` for `j` in `0..EXP_STEPS`.
const EXP_STEPS: usize = 32;

/// `e^x`, within 0.6 ulp of the exact value on `|x| <= 704` (measured: 0.55 ulp), and
/// `f64::exp(x)` itself elsewhere.
///
/// Reduction: `x = (32 m + j) ln2/32 + r` with `k = 32 m + j` the integer nearest
/// `32 x / ln 2`, `0 <= j < 32`, so `e^x = 2^m 2^(j/32) e^r` and `|r| <= ln2/64 + 2^-40`
/// (the slack covers the rounding of `32 x / ln 2`). With `ln2/32 = LN2_HI/32 + LN2_LO/32`
/// (exact divisions), `x - k LN2_HI/32` is exact: the product is exact (16 + 32 bits), and
/// it and `x` are both multiples of `ulp(x)` (`|x| < 2^10`, so `ulp(x) <= 2^-43`, while the
/// product is a multiple of `2^-37`) with a difference of at most about `|x|`. Subtracting
/// `k LN2_LO/32` (at most `4.3e-8`) rounds, by at most `ulp(r)/2 <= 2^-60` as `|r| < 2^-6`:
/// a relative error of `2^-60` in `e^x`, under 0.01 ulp, so it is not recovered.
///
/// Polynomial: `q = e^r - 1 = r + r^2/2! + ... + r^6/6!`. The remainder is at most
/// `e^|r| |r|^7 / 7! < 1.011 * 0.01083^7 / 7! = 3.5e-18` relative to `e^r >= 0.989`, under
/// 0.04 ulp (degree 5 would leave `2.3e-15`, twenty ulp). The terms after `r` sum to at
/// most `6e-5`, so their roundings weigh under 2^-66.
///
/// Reconstruction: `2^m 2^(j/32) e^r = P + P (q + c)` with `P = 2^m p` (exact) and the
/// table's `p (1 + c) = 2^(j/32)` (see [`EXP_TABLE`]; `c q`, left out, is below 2^-59
/// relative). `P (q + c) <= 0.011 P`, so the last addition is the one rounding at full
/// weight: 0.5 ulp, plus under 0.05 ulp from the others and the series.
///
/// `2^m` is built from its exponent field `m + 1023` (in `[1, 2044]`, no overflow).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // NaN fails the comparison too.
    if x.abs() <= EXP_FAST_LIMIT {
        exp_fast(x)
    } else {
        x.exp()
    }
}

/// [`exp`] for `|x| <= EXP_FAST_LIMIT`.
#[inline(always)]
fn exp_fast(x: f64) -> f64 {
    const STEP_HI: f64 = LN2_HI / EXP_STEPS as f64;
    const STEP_LO: f64 = LN2_LO / EXP_STEPS as f64;
    let shifted = x * (EXP_STEPS as f64 * std::f64::consts::LOG2_E) + ROUND_SHIFTER;
    let k = shifted - ROUND_SHIFTER;
    let r = (x - k * STEP_HI) - k * STEP_LO;

    // k is an integer in [-32502, 32502]; the sum's low bits hold it in two's complement.
    // m = floor(k / 32) is in [-1016, 1015], so m + 1023 is a normal exponent field, and
    // 2^m 2^(j/32) (exact) is known long before e^r.
    let k = shifted.to_bits().wrapping_sub(ROUND_SHIFTER.to_bits()) as i64;
    let (power, correction) = EXP_TABLE[(k & (EXP_STEPS as i64 - 1)) as usize];
    let m = k >> EXP_STEPS.trailing_zeros();
    let scaled = power * f64::from_bits(((m + 1023) as u64) << 52);

    // e^r - 1 = r + r^2 (1/2! + r/3!) + r^4 (1/4! + r/5! + r^2/6!) + remainder, grouped so
    // that the chain of dependent operations is short; the table's correction joins the
    // small terms.
    let r2 = r * r;
    let r4 = r2 * r2;
    let small = (correction + r2 * (1.0 / 2.0 + r * (1.0 / 6.0)))
        + r4 * ((1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0));
    scaled + scaled * (r + small)
}

/// `(p, c)` with `p (1 + c) = 2^(j/32)` to about 2^-104 and `p` the double nearest it, for
/// `j` in `0..32`: `c` is the rest relative to `p`, below `2^-53`, so that it can be added to
/// `e^r - 1`. Computed at compile time from the series of `e^y` at `y = j ln2 / 32` in
/// double-double arithmetic (below), with `ln 2 = LN_2 + LN2_TAIL`. The tests check every
/// entry against an independent double-double computation and `(p (1 + c))^32 = 2^j`.
const EXP_TABLE: [(f64, f64); EXP_STEPS] = exp_table();

/// `ln 2 - std::f64::consts::LN_2`, rounded: `LN_2` and this carry `ln 2` to 2^-106.
const LN2_TAIL: f64 = 2.319_046_813_846_299_6e-17;

const fn exp_table() -> [(f64, f64); EXP_STEPS] {
    let mut table = [(0.0, 0.0); EXP_STEPS];
    let mut j = 0;
    while j < EXP_STEPS {
        // y = (j/32) ln 2: (j/32) LN_2 exactly as a double-double, and (j/32) LN2_TAIL.
        let step = j as f64 / EXP_STEPS as f64;
        let head = dd::two_product(step, std::f64::consts::LN_2);
        let y = dd::add(head, (step * LN2_TAIL, 0.0));
        // e^y = sum y^n / n!, |y| < 0.7: 30 terms leave 0.7^30 / 30! < 1e-37.
        let mut term = (1.0, 0.0);
        let mut sum = (1.0, 0.0);
        let mut n = 1;
        while n < 30 {
            term = dd::divide_small(dd::multiply(term, y), n as f64);
            sum = dd::add(sum, term);
            n += 1;
        }
        table[j] = (sum.0, sum.1 / sum.0);
        j += 1;
    }
    table
}

/// Double-double arithmetic for [`exp_table`], at compile time (no FMA: Dekker's products).
/// A value is a pair `(hi, lo)`, `hi` the rounded sum and `|lo| <= ulp(hi)/2`.
mod dd {
    /// `a + b` exactly, for any `a, b` (Knuth's TwoSum).
    pub const fn two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        let v = s - a;
        (s, (a - (s - v)) + (b - v))
    }

    /// `a + b` exactly, for `|a| >= |b|` (Fast2Sum).
    const fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        (s, b - (s - a))
    }

    /// `a` as two 26-bit halves (Veltkamp).
    const fn split(a: f64) -> (f64, f64) {
        let c = a * super::SPLIT;
        let hi = c - (c - a);
        (hi, a - hi)
    }

    /// `a b` exactly (Dekker): the halves' products are exact.
    pub const fn two_product(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        let (a_hi, a_lo) = split(a);
        let (b_hi, b_lo) = split(b);
        let err = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo;
        (p, err)
    }

    pub const fn add(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
        let (s, e) = two_sum(x.0, y.0);
        let (t, f) = two_sum(x.1, y.1);
        let (s, e) = fast_two_sum(s, e + t);
        fast_two_sum(s, e + f)
    }

    pub const fn multiply(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
        let (p, e) = two_product(x.0, y.0);
        fast_two_sum(p, e + (x.0 * y.1 + x.1 * y.0))
    }

    /// `x / d` for a small integer `d`.
    pub const fn divide_small(x: (f64, f64), d: f64) -> (f64, f64) {
        let q = x.0 / d;
        let (p, e) = two_product(q, d);
        let rest = add(x, (-p, -e));
        fast_two_sum(q, rest.0 / d)
    }
}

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
    /// `ln 2` to 106 bits.
    const LN2_DD: Dd = Dd(std::f64::consts::LN_2, 2.319_046_813_846_299_6e-17);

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

    /// The exact `e^x = 2^k e^r` for `|x| <= 708` to about 2^-100, as `(e^r, k)`: `r = x -
    /// k ln 2` in double-double, then the full series of `e^r`. The scaling by `2^k` is left
    /// to the caller, so that a result near the bottom of the range keeps all its digits.
    fn exp_reference(x: f64) -> (Dd, i32) {
        let k = (x / std::f64::consts::LN_2).round();
        let r = add(Dd(x, 0.0), mul(LN2_DD, Dd(-k, 0.0)));
        (add(series(r, 0, false), series(r, 1, false)), k as i32)
    }

    /// `2^k` for `|k| <= 1021`.
    fn pow2(k: i32) -> f64 {
        f64::from_bits(((k + 1023) as u64) << 52)
    }

    /// `(ours, std, exact)` for `e^x`, all divided by the reference's `2^k` (exact: the
    /// results are normal), so that the exact value's low part stays normal too.
    fn exp_values(x: f64) -> (f64, f64, Dd) {
        let (exact, k) = exp_reference(x);
        let unscale = 1.0 / pow2(k);
        (exp(x) * unscale, x.exp() * unscale, exact)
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
    const EXP_BOUND: f64 = 0.6;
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
        // LN2_HI has the claimed 32 bits, and LN2_HI + LN2_LO is ln 2.
        let ln2_bits = LN2_HI * 4_294_967_296.0;
        assert!(ln2_bits == ln2_bits.round() && ln2_bits < 4_294_967_296.0);
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        let ln2_rest = add(LN2_DD, Dd(-LN2_HI, 0.0));
        assert!((ln2_rest.0 - LN2_LO).abs() <= 1e-16 * LN2_LO.abs());
        // The reference's ln 2: e^(LN_2) = 2 e^(LN_2 - ln 2), so its e^r is 1 - LN2_DD.1.
        let (e_r, k) = exp_reference(std::f64::consts::LN_2);
        let deviation = add(e_r, Dd(-1.0, 0.0));
        assert_eq!(k, 1);
        assert!((deviation.0 + LN2_DD.1).abs() < 1e-32, "{:e}", deviation.0);
        // The shifters' low 51 bits are zero.
        assert_eq!(ROUND_SHIFTER.to_bits() & ((1 << 51) - 1), 0);
        assert_eq!(ROUND_SHIFTER, 1.5 * 2f64.powi(52));
        assert_eq!(QUARTER_SHIFTER.to_bits() & ((1 << 51) - 1), 0);
        assert_eq!(QUARTER_SHIFTER, 1.5 * 2f64.powi(50));
        assert_eq!(LARGE_TURNS, 2f64.powi(49));
    }

    #[test]
    fn exp_table_holds_the_powers_of_two() {
        for (j, &(power, correction)) in EXP_TABLE.iter().enumerate() {
            // p (1 + c) as a double-double.
            let entry = add(Dd(power, 0.0), mul(Dd(power, 0.0), Dd(correction, 0.0)));
            // Against the reference's own series at y = j ln2 / 32.
            let y = mul(LN2_DD, Dd(j as f64 / EXP_STEPS as f64, 0.0));
            let exact = add(series(y, 0, false), series(y, 1, false));
            let difference = add(entry, Dd(-exact.0, -exact.1));
            assert!(difference.0.abs() < 1e-31, "entry {j}: {:e}", difference.0);
            // p is the double nearest 2^(j/32).
            assert!(
                correction.abs() * power <= 0.5 * ulp(Dd(power, 0.0)),
                "entry {j}"
            );
            // (p (1 + c))^32 = 2^j, by five squarings.
            let mut square = entry;
            for _ in 0..5 {
                square = mul(square, square);
            }
            let target = 2f64.powi(j as i32);
            let difference = add(square, Dd(-target, 0.0));
            assert!(
                difference.0.abs() < 1e-29 * target,
                "entry {j}: {:e}",
                difference.0
            );
        }
        assert_eq!(EXP_TABLE[0], (1.0, 0.0));
        assert_eq!(LN2_TAIL, LN2_DD.1);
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
        // std's exp is within about half an ulp of the exponential's reference.
        let mut worst: f64 = 0.0;
        for i in 0..10_000 {
            let x = -700.0 + 1400.0 * (i as f64 + 0.37) / 10_000.0;
            let (_, std, exact) = exp_values(x);
            worst = worst.max(ulp_error(std, exact));
        }
        assert!(worst < 0.55, "std exp {worst} ulp from the reference");
    }

    #[test]
    fn exp_within_bounds_on_dense_grids() {
        for (lo, hi) in [
            (-50.0, 50.0),
            (-EXP_FAST_LIMIT, EXP_FAST_LIMIT),
            (-1.0, 1.0),
            (-1e-3, 1e-3),
        ] {
            let mut worst = Worst::default();
            for i in 0..POINTS {
                let x = lo + (hi - lo) * i as f64 / (POINTS - 1) as f64;
                let (ours, std, exact) = exp_values(x);
                worst.record(x, ours, std, exact);
            }
            worst.check(&format!("exp on [{lo}, {hi}]"), EXP_BOUND);
        }
        // Random arguments, and the neighbourhoods of the reduction's rounding points
        // (x near (k + 1/2) ln 2, where |r| is largest).
        let mut random = Lcg(1);
        let mut worst = Worst::default();
        for i in 0..POINTS {
            let x = if i % 2 == 0 {
                EXP_FAST_LIMIT * (2.0 * random.next() - 1.0)
            } else {
                let k = (2042.0 * random.next()).floor() - 1021.0;
                let x = (k + 0.5) * std::f64::consts::LN_2 * (1.0 + 1e-12 * random.next());
                x.clamp(-EXP_FAST_LIMIT, EXP_FAST_LIMIT)
            };
            let (ours, std, exact) = exp_values(x);
            worst.record(x, ours, std, exact);
        }
        worst.check("exp, random", EXP_BOUND);
    }

    #[test]
    fn exp_is_std_outside_the_fast_range() {
        let mut outside: Vec<f64> = vec![
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            // Overflow threshold: e^709.782712893384 is just below f64::MAX.
            709.782_712_893_384,
            709.782_712_893_385,
            709.79,
            710.0,
            // Gradual underflow from -708.3964, no nonzero result below -745.1332.
            -708.396_418_532_264_1,
            -708.396_418_532_264_2,
            -720.0,
            -745.133_219_101_941_1,
            -745.133_219_101_941_2,
            -746.0,
            -1e300,
            f64::from_bits(EXP_FAST_LIMIT.to_bits() + 1),
            -f64::from_bits(EXP_FAST_LIMIT.to_bits() + 1),
        ];
        for i in 0..=100_000 {
            outside.push(EXP_FAST_LIMIT + 6.0 * i as f64 / 100_000.0);
            outside.push(-EXP_FAST_LIMIT - 42.0 * i as f64 / 100_000.0);
        }
        for x in outside {
            if x.abs() > EXP_FAST_LIMIT || x.is_nan() {
                let (ours, std) = (exp(x), x.exp());
                assert!(
                    ours.to_bits() == std.to_bits() || (ours.is_nan() && std.is_nan()),
                    "exp({x:e}) = {ours:e}, std {std:e}"
                );
            }
        }
    }

    #[test]
    fn exp_special_values() {
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(1.0), std::f64::consts::E);
        assert_eq!(exp(-1.0), 1.0 / std::f64::consts::E);
        assert_eq!(exp(std::f64::consts::LN_2), 2.0);
        // The fast range's ends: normal results, as std classifies them.
        for x in [EXP_FAST_LIMIT, -EXP_FAST_LIMIT] {
            assert!(exp(x).is_normal() && x.exp().is_normal());
            let (ours, _, exact) = exp_values(x);
            assert!(ulp_error(ours, exact) <= EXP_BOUND);
        }
        // Tiny arguments: e^x = 1 + x to the last bit.
        for x in [1e-300, -1e-300, 5e-324, 1e-17, -1e-17, 1.1e-16, -1.1e-16] {
            assert_eq!(exp(x), x.exp(), "exp({x:e})");
        }
        // Classification agrees with std over and beyond the whole range.
        let mut x = -800.0;
        while x <= 800.0 {
            let (ours, std) = (exp(x), x.exp());
            assert_eq!(ours.classify(), std.classify(), "exp({x})");
            x += 0.01;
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
