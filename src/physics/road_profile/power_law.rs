//! `x^y` for the road's spectrum from IEEE basic operations only (`+ - * /`, `sqrt`
//! and bit manipulation, each correctly rounded on every platform), so that the
//! amplitudes, and so the profile, are the same bits on linux64, win64 and
//! darwin64: the platforms' `pow`, `exp` and `ln` are library calls that may
//! differ in the last place. Speed does not matter: they run once per
//! initialization.

use std::f64::consts::{LN_2, SQRT_2};

/// `ln 2 = LN2_HI + LN2_LO` (fdlibm's split): `LN2_HI` has 32 significant bits, so
/// its product with an integer below 2^21 is exact.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);

/// `ln x` for finite `x > 0`, within a few ulp; NaN otherwise.
///
/// `x = m 2^e` with `m` in `[sqrt(1/2), sqrt(2))` from the bits (exact), then
/// `ln m = 2 atanh(f)`, `f = (m - 1)/(m + 1)`, `|f| <= 0.172`, by its series: the 14
/// terms to `f^27/27` leave a remainder below `0.172^29/29 < 1e-23`.
pub fn ln(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return f64::NAN;
    }
    // Subnormals: scale into the normal range first (exact).
    let (x, offset) = if x < f64::MIN_POSITIVE {
        (x * 18_014_398_509_481_984.0, -54.0) // 2^54
    } else {
        (x, 0.0)
    };
    let bits = x.to_bits();
    let mut exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m > SQRT_2 {
        m *= 0.5;
        exponent += 1;
    }
    let f = (m - 1.0) / (m + 1.0);
    let f2 = f * f;
    let mut series = 0.0;
    for k in (0..14).rev() {
        series = 1.0 / (2 * k + 1) as f64 + f2 * series;
    }
    let e = exponent as f64 + offset;
    e * LN2_HI + (e * LN2_LO + 2.0 * f * series)
}

/// `exp y`, within a few ulp; 0 below -745, infinity above 709.8, NaN for NaN.
///
/// `y = k ln 2 + r` with `k = round(y / ln 2)`, `|r| <= 0.35`, then the Taylor series
/// of `exp r` to `r^20/20!` (remainder below `0.35^21/21! < 1e-28`), scaled by `2^k`
/// built from its bits.
pub fn exp(y: f64) -> f64 {
    if y.is_nan() {
        return y;
    }
    if y > 709.8 {
        return f64::INFINITY;
    }
    if y < -745.2 {
        return 0.0;
    }
    let k = (y / LN_2).round();
    let r = (y - k * LN2_HI) - k * LN2_LO;
    let mut series = 1.0;
    for n in (1..=20).rev() {
        series = 1.0 + r * series / n as f64;
    }
    // 2^k in two factors, each a normal double, for k in [-1075, 1024].
    let k = k as i64;
    let half = k / 2;
    series * power_of_two(half) * power_of_two(k - half)
}

/// `2^k` for `-1022 <= k <= 1023`, exactly.
fn power_of_two(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// `x^y` for `x > 0`: `exp(y ln x)`.
pub fn powf(x: f64, y: f64) -> f64 {
    exp(y * ln(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn relative(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn agree_with_std_to_a_few_ulp() {
        for i in 0..20_000 {
            let x = 1e-6 * 1.002f64.powi(i);
            assert!(
                relative(ln(x), x.ln()) < 4e-16 || (ln(x) - x.ln()).abs() < 4e-16,
                "ln {x}"
            );
        }
        for i in -7000..7000 {
            let y = i as f64 * 0.1013;
            assert!(
                relative(exp(y), y.exp()) < 2e-15,
                "exp {y}: {} {}",
                exp(y),
                y.exp()
            );
        }
        // The spectrum's use: (n / n0)^-w over the band and beyond.
        for i in 0..5000 {
            let ratio = 0.01 * 1.003f64.powi(i);
            for w in [0.0, 1.0, 1.5, 2.0, 2.5, 3.5] {
                let ours = powf(ratio, -w);
                assert!(relative(ours, ratio.powf(-w)) < 1e-14, "{ratio}^-{w}");
            }
        }
    }

    #[test]
    fn special_values() {
        assert_eq!(LN2_HI + LN2_LO, LN_2);
        assert_eq!(LN2_HI.to_bits() & 0x1F_FFFF, 0, "21 trailing zero bits");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(powf(7.3, 0.0), 1.0);
        assert!(ln(0.0).is_nan() && ln(-1.0).is_nan() && ln(f64::INFINITY).is_nan());
        assert_eq!(exp(800.0), f64::INFINITY);
        assert_eq!(exp(-800.0), 0.0);
        assert!(
            relative(exp(-744.0), (-744.0f64).exp()) < 1e-3,
            "subnormal result"
        );
        assert!(relative(ln(5e-320), (5e-320f64).ln()) < 1e-15);
        // Integer powers of 2 and of 10 come out to the last place or next to it.
        assert!(relative(powf(2.0, 10.0), 1024.0) < 3e-16);
        assert!(relative(powf(0.1, -2.0), 100.0) < 5e-16);
    }
}
