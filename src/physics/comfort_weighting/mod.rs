//! ISO 2631-1's frequency weighting Wk (vertical acceleration, seated comfort) as the
//! standard's band-limited transfer function, its state-space realisation and frequency
//! response; `discrete` holds its exact time discretisation.
//!
//! Wk(s) = Hh(s) Hl(s) Ht(s) Hs(s), of order 8: a second-order high-pass band limit at
//! 0.4 Hz, a second-order low-pass band limit at 100 Hz, the acceleration-velocity
//! transition at 12.5 Hz and the upward step between 2.37 and 3.35 Hz (docs/MODEL.md,
//! "Ride comfort and road holding"). Each of the four denominators is a quadratic with
//! Q > 1/2, so the eight poles are four complex pairs, known in closed form; the
//! realisation is the modal (parallel) one, one real 2-state block per pair, whose
//! discretisation is block diagonal too and costs 16 multiplications per sample for
//! the state.

pub mod discrete;

use nalgebra::Complex;
use std::f64::consts::{FRAC_1_SQRT_2, TAU};

/// The parameters of Wk (ISO 2631-1 Table 3, as ISO 8041 prints them): corner
/// frequencies in Hz and quality factors.
pub mod parameters {
    use super::FRAC_1_SQRT_2;
    /// High-pass band limit.
    pub const F1: f64 = 0.4;
    /// Low-pass band limit.
    pub const F2: f64 = 100.0;
    /// Acceleration-velocity transition (numerator and denominator).
    pub const F3: f64 = 12.5;
    pub const F4: f64 = 12.5;
    /// Upward step (numerator and denominator).
    pub const F5: f64 = 2.37;
    pub const F6: f64 = 3.35;
    /// Quality factors of the band limits.
    pub const Q1: f64 = FRAC_1_SQRT_2;
    pub const Q2: f64 = FRAC_1_SQRT_2;
    pub const Q4: f64 = 0.63;
    pub const Q5: f64 = 0.91;
    pub const Q6: f64 = 0.91;
    /// Gain.
    pub const K: f64 = 1.0;
}

/// Wk at the complex frequency `s` (rad/s), the product of the standard's four factors
/// written as the standard writes them.
pub fn wk(s: Complex<f64>) -> Complex<f64> {
    use parameters::*;
    let [w1, w2, w3, w4, w5, w6] = [F1, F2, F3, F4, F5, F6].map(|f| TAU * f);
    let one = Complex::new(1.0, 0.0);
    let high_pass = s * s / (s * s + s * (w1 / Q1) + w1 * w1);
    let low_pass = one * (w2 * w2) / (s * s + s * (w2 / Q2) + w2 * w2);
    let transition = (one + s / w3) / (one + s / (Q4 * w4) + s * s / (w4 * w4));
    let step = ((one + s / (Q5 * w5) + s * s / (w5 * w5))
        / (one + s / (Q6 * w6) + s * s / (w6 * w6)))
        * ((w5 / w6) * (w5 / w6));
    high_pass * low_pass * transition * step * K
}

/// |Wk| at `frequency` Hz.
pub fn wk_magnitude(frequency: f64) -> f64 {
    wk(Complex::new(0.0, TAU * frequency)).norm()
}

/// Number of states of the realisation.
pub const ORDER: usize = 8;
/// Number of complex pole pairs (2-state blocks).
pub const PAIRS: usize = ORDER / 2;

/// One pole pair of the partial-fraction expansion `r / (s - p) + conj(r) / (s - conj(p))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolePair {
    /// The pole with positive imaginary part.
    pub pole: Complex<f64>,
    pub residue: Complex<f64>,
}

/// The modal realisation of `Wk(s) s^k`: `x' = A x + B u`, `y = C x`, with the state
/// in pairs `(Re z, Im z)` of complex modes `z' = p z + u` and `y = sum 2 Re(r z)`.
/// For `k` up to 2 the function is strictly proper (Wk has relative degree 3), so
/// there is no direct feedthrough: a weighted acceleration driven by the velocity
/// (`k` = 1) is continuous where the acceleration jumps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Realisation {
    pub pairs: [PolePair; PAIRS],
}

/// The poles of `s^2 + (w/Q) s + w^2` for Q > 1/2: the one with positive imaginary part.
fn upper_pole(w: f64, q: f64) -> Complex<f64> {
    Complex::new(-w / (2.0 * q), w * (1.0 - 1.0 / (4.0 * q * q)).sqrt())
}

impl Realisation {
    /// The realisation of `Wk(s) s^extra_differentiations` (at most 2).
    pub fn new(extra_differentiations: u32) -> Self {
        use parameters::*;
        assert!(
            extra_differentiations <= 2,
            "Wk(s) s^k is proper only for k <= 2"
        );
        let [w1, w2, w3, w4, w5, w6] = [F1, F2, F3, F4, F5, F6].map(|f| TAU * f);
        let upper = [
            upper_pole(w1, Q1),
            upper_pole(w2, Q2),
            upper_pole(w4, Q4),
            upper_pole(w6, Q6),
        ];
        let poles: Vec<Complex<f64>> = upper.iter().flat_map(|p| [*p, p.conj()]).collect();
        // Wk with monic denominator: K w2^2 (w4^2 / w3) s^2 (s + w3) (s^2 + w5 s / Q5 + w5^2)
        // over the product of the four monic quadratics.
        let numerator = |s: Complex<f64>| {
            K * w2
                * w2
                * (w4 * w4 / w3)
                * s.powu(2 + extra_differentiations)
                * (s + w3)
                * (s * s + s * (w5 / Q5) + w5 * w5)
        };
        let pairs = upper.map(|p| {
            let others: Complex<f64> = poles.iter().filter(|q| **q != p).map(|q| p - q).product();
            PolePair {
                pole: p,
                residue: numerator(p) / others,
            }
        });
        Self { pairs }
    }

    /// The frequency response `C (sI - A)^-1 B` at the complex frequency `s`.
    pub fn response(&self, s: Complex<f64>) -> Complex<f64> {
        self.pairs
            .iter()
            .map(|m| m.residue / (s - m.pole) + m.residue.conj() / (s - m.pole.conj()))
            .sum()
    }

    /// `A` of the real realisation: 2x2 blocks `[[Re p, -Im p], [Im p, Re p]]`.
    pub fn block(&self, pair: usize) -> [[f64; 2]; 2] {
        let p = self.pairs[pair].pole;
        [[p.re, -p.im], [p.im, p.re]]
    }

    /// `B` of a block: the input drives the real part.
    pub const BLOCK_INPUT: [f64; 2] = [1.0, 0.0];

    /// `C` of a block: `2 Re(r z) = 2 Re r Re z - 2 Im r Im z`.
    pub fn block_output(&self, pair: usize) -> [f64; 2] {
        let r = self.pairs[pair].residue;
        [2.0 * r.re, -2.0 * r.im]
    }

    /// The state derivative `A x + B u`.
    pub fn derivative(&self, x: &[f64; ORDER], u: f64) -> [f64; ORDER] {
        let mut dx = [0.0; ORDER];
        for m in 0..PAIRS {
            let a = self.block(m);
            let (re, im) = (x[2 * m], x[2 * m + 1]);
            dx[2 * m] = a[0][0] * re + a[0][1] * im + u;
            dx[2 * m + 1] = a[1][0] * re + a[1][1] * im;
        }
        dx
    }

    /// The output `C x`.
    pub fn output(&self, x: &[f64; ORDER]) -> f64 {
        (0..PAIRS)
            .map(|m| {
                let c = self.block_output(m);
                c[0] * x[2 * m] + c[1] * x[2 * m + 1]
            })
            .sum()
    }

    /// The state at rest under a constant input `u` (each mode at `-u / p`), whose
    /// output is `Wk(0) 0^k u = 0`: the filter as if the input had always been `u`.
    pub fn steady_state(&self, u: f64) -> [f64; ORDER] {
        let mut x = [0.0; ORDER];
        for (m, pair) in self.pairs.iter().enumerate() {
            let z = -u / pair.pole;
            x[2 * m] = z.re;
            x[2 * m + 1] = z.im;
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 2631-1 Table 3's Wk values, to its three digits.
    const TABLE: [(f64, f64); 5] = [
        (0.5, 0.418),
        (1.0, 0.482),
        (6.3, 1.054),
        (12.5, 0.902),
        (80.0, 0.132),
    ];

    #[test]
    fn wk_has_the_table_values_of_the_standard() {
        for (f, table) in TABLE {
            let got = wk_magnitude(f);
            assert!(
                (got - table).abs() <= 0.0005,
                "{f} Hz: |Wk| = {got}, table {table}"
            );
        }
    }

    #[test]
    fn the_band_limits_and_the_asymptotes() {
        // Far above the band the response falls as w2^2 (w4^2 / w3) / s^3 (the step is 1
        // there); far below it rises as s^2 / w1^2 times the step's DC gain (w5 / w6)^2.
        use parameters::*;
        let [w1, w2, w3, w4, w5, w6] = [F1, F2, F3, F4, F5, F6].map(|f| TAU * f);
        let w = TAU * 1e5;
        let high = w2 * w2 * w4 * w4 / w3 / w.powi(3);
        assert!((wk_magnitude(1e5) / high - 1.0).abs() < 1e-3);
        let w = TAU * 1e-4;
        let low = w * w / (w1 * w1) * (w5 / w6).powi(2);
        assert!((wk_magnitude(1e-4) / low - 1.0).abs() < 1e-3);
    }

    #[test]
    fn the_realisation_has_the_product_forms_response() {
        for k in 0..=2u32 {
            let r = Realisation::new(k);
            for f in [0.01, 0.4, 1.0, 2.5, 6.3, 12.5, 50.0, 100.0, 1000.0] {
                let s = Complex::new(0.0, TAU * f);
                let want = wk(s) * s.powu(k);
                let got = r.response(s);
                // The partial fractions cancel far below the band: their sum rounds to
                // a few ulps of its largest term, not of the (small) result.
                let terms: f64 = r
                    .pairs
                    .iter()
                    .map(|m| 2.0 * (m.residue / (s - m.pole)).norm())
                    .sum();
                let bound = 1e-12 * want.norm() + 1e-14 * terms;
                assert!(
                    (got - want).norm() <= bound,
                    "k {k}, {f} Hz: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn the_state_space_matrices_give_the_response() {
        // C (sI - A)^-1 B block by block from the real matrices, against the product form.
        let r = Realisation::new(1);
        let s = Complex::new(0.0, TAU * 4.0);
        let mut sum = Complex::new(0.0, 0.0);
        for m in 0..PAIRS {
            let a = r.block(m);
            let c = r.block_output(m);
            // (sI - A)^-1 [1, 0] for the 2x2 block by Cramer's rule.
            let (m00, m01, m10, m11) = (
                s - a[0][0],
                -a[0][1] + s * 0.0,
                -a[1][0] + s * 0.0,
                s - a[1][1],
            );
            let det = m00 * m11 - m01 * m10;
            let x = [m11 / det, -m10 / det];
            sum += x[0] * c[0] + x[1] * c[1];
        }
        let want = wk(s) * s;
        assert!((sum - want).norm() <= 1e-12 * want.norm());
    }

    #[test]
    fn the_steady_state_is_at_rest_with_zero_output() {
        let r = Realisation::new(1);
        let x = r.steady_state(0.3);
        assert!(
            r.derivative(&x, 0.3).iter().all(|d| d.abs() < 1e-14),
            "{:?}",
            r.derivative(&x, 0.3)
        );
        assert!(r.output(&x).abs() < 1e-12);
    }
}
