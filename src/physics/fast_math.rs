//! `exp` and `sin_cos` for the solver's hot path, inlined and without libm's
//! call and dispatch overhead: the damper's right-hand side takes up to five
//! exponentials and the road one `sin_cos`, and they were a third of a step.
//!
//! Both are the classic fdlibm algorithms (argument reduction by `ln 2` or
//! `pi/2` in two parts, then the fdlibm minimax kernels), accurate to about
//! one unit in the last place like libm's; arguments outside the range where
//! the reduction is exact fall back to the standard library.

// The constants are quoted digit for digit as fdlibm publishes them.
#![allow(clippy::excessive_precision)]

/// `e^x`; within about 1 ulp of [`f64::exp`].
#[inline]
pub fn exp(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    const P1: f64 = 1.666_666_666_666_660_190_37e-1;
    const P2: f64 = -2.777_777_777_701_559_338_42e-3;
    const P3: f64 = 6.613_756_321_437_934_361_17e-5;
    const P4: f64 = -1.653_390_220_546_525_153_90e-6;
    const P5: f64 = 4.138_136_797_057_238_460_39e-8;
    // Beyond +-700 (and for NaN) libm handles overflow, underflow and NaN.
    if x.is_nan() || x.abs() >= 700.0 {
        return x.exp();
    }
    let shifted = x * LOG2E + SHIFT;
    let n = shifted - SHIFT;
    // n has at most 11 bits and LN2_HI 32, so n LN2_HI and x - n LN2_HI are exact.
    let hi = x - n * LN2_HI;
    let lo = n * LN2_LO;
    let r = hi - lo;
    let z = r * r;
    let c = r - z * (P1 + z * (P2 + z * (P3 + z * (P4 + z * P5))));
    let e_r = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // 2^n for |n| <= 1010: a normal number built from its exponent bits.
    let scale = f64::from_bits((integer_bits(shifted) + 1023) << 52);
    e_r * scale
}

/// `(sin x, cos x)`; within about 1 ulp of [`f64::sin_cos`] (plus the
/// reduction's absolute error, below 1e-20 x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
    // pi/2 as its first 33 bits and the rest.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    // Up to 2^19 quarter turns n PIO2_1 and x - n PIO2_1 are exact.
    if x.is_nan() || x.abs() >= 8.0e5 {
        return x.sin_cos();
    }
    let shifted = x * TWO_OVER_PI + SHIFT;
    let n = shifted - SHIFT;
    let r = (x - n * PIO2_1) - n * PIO2_1T;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match integer_bits(shifted) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `1.5 2^52`: for `|x| < 2^51`, `(x + SHIFT) - SHIFT` is `x` rounded to the
/// nearest integer (ties to even), and the sum's low mantissa bits are that
/// integer in two's complement (`f64::round` is a libm call without SSE4.1,
/// and a float-to-integer conversion costs more than this).
const SHIFT: f64 = 6_755_399_441_055_744.0;

/// The integer `n` held by `n + SHIFT`, wrapped to 64 bits.
#[inline]
fn integer_bits(shifted: f64) -> u64 {
    shifted.to_bits().wrapping_sub(SHIFT.to_bits())
}

/// fdlibm's `__kernel_sin` for `|x| <= pi/4` (without the tail argument).
#[inline]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + v * (S1 + z * r)
}

/// fdlibm's `__kernel_cos` for `|x| <= pi/4` (without the tail argument).
#[inline]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units of the last place of the reference value.
    fn ulps(value: f64, reference: f64) -> f64 {
        if value == reference {
            return 0.0;
        }
        let spacing = f64::EPSILON * reference.abs().max(f64::MIN_POSITIVE);
        (value - reference).abs() / spacing
    }

    /// A deterministic spread of arguments (xorshift).
    fn arguments(count: usize, range: f64) -> impl Iterator<Item = f64> {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        (0..count).map(move |_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state as f64 / u64::MAX as f64 * 2.0 - 1.0) * range
        })
    }

    #[test]
    fn exp_matches_libm() {
        let mut worst: f64 = 0.0;
        for range in [1e-6, 1e-2, 1.0, 30.0, 700.0] {
            for x in arguments(200_000, range) {
                worst = worst.max(ulps(exp(x), x.exp()));
            }
        }
        eprintln!("exp: worst {worst} ulp against libm");
        assert!(worst <= 2.0, "worst {worst} ulp");
        for x in [
            0.0, -0.0, 1.0, -1.0, 699.9, -699.9, 709.0, -745.0, -800.0, 710.0,
        ] {
            assert!(ulps(exp(x), x.exp()) <= 2.0, "{x}");
        }
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn sin_cos_match_libm() {
        // Absolute error against libm, relative to 1 (the road needs the
        // displacement to rounding, not the relative error of tiny sines).
        let mut worst: f64 = 0.0;
        for range in [1e-3, 1.0, 10.0, 1e3, 7.9e5] {
            for x in arguments(200_000, range) {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                let tolerance = 2.0 * f64::EPSILON + 1e-20 * x.abs();
                worst = worst
                    .max((s - s0).abs() / tolerance)
                    .max((c - c0).abs() / tolerance);
                assert!(ulps(s, s0) <= 2.0 || (s - s0).abs() <= tolerance, "sin {x}");
            }
        }
        eprintln!("sin_cos: worst {worst} of the bound");
        assert!(worst <= 1.0, "worst {worst} of the bound");
        for x in [0.0, -0.0, 1e6, -3e7, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(s == s0 && c == c0 || s.is_nan() && s0.is_nan(), "{x}");
        }
    }
}
