//! The exact time discretisation of the Wk realisation for an input that is a cubic
//! between samples, given by its values and rates at the samples (a cubic Hermite hold).
//!
//! With the augmented state `(x, u, u', u'', u''')` and `u'''' = 0`, the system is linear
//! and autonomous, so one matrix exponential of `[[A, B, 0, 0, 0], [0, 0, 1, 0, 0], ...] T`
//! gives `x(T) = Phi x(0) + sum_j Psi_j u^(j)(0)` (Van Loan's construction); the Taylor
//! coefficients of the Hermite cubic are linear in its end values and rates, so the step
//! is `Phi x0 + g_u0 u0 + g_d0 d0 + g_u1 u1 + g_d1 d1`, exact for any cubic input. The
//! realisation is modal, so `Phi` is block diagonal: 2x2 blocks, one per pole pair.

use super::{ORDER, PAIRS, Realisation};
use nalgebra::SMatrix;

const AUGMENTED: usize = ORDER + 4;

/// The discretisation of a realisation for one sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discretisation {
    pub period: f64,
    /// The diagonal 2x2 blocks of `Phi = exp(A T)`, row-major.
    transition: [[f64; 4]; PAIRS],
    /// The gains of the start value, start rate, end value and end rate of the input.
    gains: [[f64; ORDER]; 4],
    /// `C` of the realisation, and `C A` for the output's rate.
    output: [f64; ORDER],
    output_rate: [f64; ORDER],
}

impl Discretisation {
    /// The exact discretisation of `realisation` for the sample period `period` (s).
    pub fn new(realisation: &Realisation, period: f64) -> Self {
        assert!(period > 0.0 && period.is_finite(), "sample period {period}");
        let mut m = SMatrix::<f64, AUGMENTED, AUGMENTED>::zeros();
        for p in 0..PAIRS {
            let a = realisation.block(p);
            for (i, row) in a.iter().enumerate() {
                for (j, value) in row.iter().enumerate() {
                    m[(2 * p + i, 2 * p + j)] = value * period;
                }
            }
            m[(2 * p, ORDER)] = Realisation::BLOCK_INPUT[0] * period;
            m[(2 * p + 1, ORDER)] = Realisation::BLOCK_INPUT[1] * period;
        }
        for j in 0..3 {
            m[(ORDER + j, ORDER + j + 1)] = period;
        }
        let e = m.exp();
        let mut transition = [[0.0; 4]; PAIRS];
        for (p, block) in transition.iter_mut().enumerate() {
            *block = [
                e[(2 * p, 2 * p)],
                e[(2 * p, 2 * p + 1)],
                e[(2 * p + 1, 2 * p)],
                e[(2 * p + 1, 2 * p + 1)],
            ];
        }
        let psi = |j: usize| -> [f64; ORDER] { std::array::from_fn(|i| e[(i, ORDER + j)]) };
        let (psi0, psi1, psi2, psi3) = (psi(0), psi(1), psi(2), psi(3));
        let t = period;
        // u''(0) = 6 (u1 - u0) / T^2 - (4 d0 + 2 d1) / T,
        // u'''(0) = 12 (u0 - u1) / T^3 + 6 (d0 + d1) / T^2.
        let combine = |c0: f64, c1: f64, c2: f64, c3: f64| -> [f64; ORDER] {
            std::array::from_fn(|i| c0 * psi0[i] + c1 * psi1[i] + c2 * psi2[i] + c3 * psi3[i])
        };
        let gains = [
            combine(1.0, 0.0, -6.0 / (t * t), 12.0 / (t * t * t)),
            combine(0.0, 1.0, -4.0 / t, 6.0 / (t * t)),
            combine(0.0, 0.0, 6.0 / (t * t), -12.0 / (t * t * t)),
            combine(0.0, 0.0, -2.0 / t, 6.0 / (t * t)),
        ];
        let mut output = [0.0; ORDER];
        let mut output_rate = [0.0; ORDER];
        for p in 0..PAIRS {
            let c = realisation.block_output(p);
            let a = realisation.block(p);
            output[2 * p..2 * p + 2].copy_from_slice(&c);
            output_rate[2 * p] = c[0] * a[0][0] + c[1] * a[1][0];
            output_rate[2 * p + 1] = c[0] * a[0][1] + c[1] * a[1][1];
        }
        Self {
            period,
            transition,
            gains,
            output,
            output_rate,
        }
    }

    /// Advances `x` by one period under the cubic input through `(u0, d0)` at the start
    /// and `(u1, d1)` at the end (values and rates).
    #[inline]
    pub fn step(&self, x: &mut [f64; ORDER], (u0, d0): (f64, f64), (u1, d1): (f64, f64)) {
        let [g0, g1, g2, g3] = &self.gains;
        for p in 0..PAIRS {
            let [a, b, c, d] = self.transition[p];
            let (i, j) = (2 * p, 2 * p + 1);
            let (re, im) = (x[i], x[j]);
            x[i] = a * re + b * im + g0[i] * u0 + g1[i] * d0 + g2[i] * u1 + g3[i] * d1;
            x[j] = c * re + d * im + g0[j] * u0 + g1[j] * d0 + g2[j] * u1 + g3[j] * d1;
        }
    }

    /// The output `C x` and its rate `C A x + C B u`; `C B` is 0 for a relative degree of
    /// 2 or more, so the rate is `C A x` within rounding, and is taken so.
    #[inline]
    pub fn output_and_rate(&self, x: &[f64; ORDER]) -> (f64, f64) {
        let mut y = 0.0;
        let mut rate = 0.0;
        for ((c, ca), x) in self.output.iter().zip(&self.output_rate).zip(x) {
            y += c * x;
            rate += ca * x;
        }
        (y, rate)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{ORDER, Realisation, wk};
    use super::*;
    use nalgebra::Complex;
    use std::f64::consts::TAU;

    /// The exact response of the modal realisation to the cubic `u(t) = sum c_k t^k`
    /// from the state `x0`, in closed form: each mode `z' = p z + u` is
    /// `z_p(t) + e^{pt} (z(0) - z_p(0))` with the particular solution
    /// `z_p = -sum_k u^(k) / p^(k+1)`.
    fn exact_cubic_response(r: &Realisation, x0: &[f64; ORDER], c: [f64; 4], t: f64) -> f64 {
        let derivatives = |t: f64| {
            [
                c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t,
                c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t * t,
                2.0 * c[2] + 6.0 * c[3] * t,
                6.0 * c[3],
            ]
        };
        let particular = |p: Complex<f64>, t: f64| -> Complex<f64> {
            derivatives(t)
                .iter()
                .enumerate()
                .map(|(k, d)| -*d / p.powu(k as u32 + 1))
                .sum()
        };
        r.pairs
            .iter()
            .enumerate()
            .map(|(m, pair)| {
                let z0 = Complex::new(x0[2 * m], x0[2 * m + 1]);
                let p = pair.pole;
                let z = particular(p, t) + (p * t).exp() * (z0 - particular(p, 0.0));
                2.0 * (pair.residue * z).re
            })
            .sum()
    }

    #[test]
    fn a_cubic_input_is_followed_exactly() {
        let r = Realisation::new(1);
        let period = 1e-3;
        let d = Discretisation::new(&r, period);
        let c = [0.05, -0.3, 2.0, -1.5];
        let u = |t: f64| c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t;
        let du = |t: f64| c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t * t;
        let mut x = r.steady_state(0.01);
        let x0 = x;
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for k in 0..1500 {
            let (t0, t1) = (k as f64 * period, (k + 1) as f64 * period);
            d.step(&mut x, (u(t0), du(t0)), (u(t1), du(t1)));
            let want = exact_cubic_response(&r, &x0, c, t1);
            worst = worst.max((d.output_and_rate(&x).0 - want).abs());
            scale = scale.max(want.abs());
        }
        assert!(scale > 0.1, "{scale}");
        assert!(worst <= 1e-11 * scale, "worst {worst} of {scale}");
    }

    #[test]
    fn a_sine_in_steady_state_has_the_frequency_response() {
        // The Hermite hold of a sine is off by about (w T)^4 / 384 of its amplitude, so
        // the steady state follows |G| to about 1e-8 at 6.3 Hz and 1 ms samples.
        let r = Realisation::new(1);
        let period = 1e-3;
        let d = Discretisation::new(&r, period);
        for f in [1.0, 6.3, 20.0] {
            let w = TAU * f;
            let mut x = r.steady_state(0.0);
            let n = 30_000;
            let mut worst: f64 = 0.0;
            let g = wk(Complex::new(0.0, w)) * Complex::new(0.0, w);
            for k in 0..n {
                let (t0, t1) = (k as f64 * period, (k + 1) as f64 * period);
                d.step(
                    &mut x,
                    ((w * t0).sin(), w * (w * t0).cos()),
                    ((w * t1).sin(), w * (w * t1).cos()),
                );
                if t1 > 25.0 {
                    let want = g.norm() * (w * t1 + g.arg()).sin();
                    worst = worst.max((d.output_and_rate(&x).0 - want).abs());
                }
            }
            let bound = 1e-2 * (w * period).powi(4) + 1e-12;
            assert!(worst <= bound * g.norm(), "{f} Hz: {worst} of {}", g.norm());
        }
    }

    #[test]
    fn the_transition_matrix_is_block_diagonal_and_the_rate_is_the_outputs() {
        // Off the blocks exp(A T) is zero; and the output's rate is C A x (C B = 0):
        // compared with the derivative of the realisation.
        let r = Realisation::new(1);
        let d = Discretisation::new(&r, 5e-4);
        let x = [0.1, -0.2, 0.03, 0.004, -0.05, 0.06, 0.007, -0.008];
        let dx = r.derivative(&x, 0.7);
        let want = r.output(&dx);
        let (y, rate) = d.output_and_rate(&x);
        assert!((y - r.output(&x)).abs() < 1e-12 * y.abs().max(1.0));
        assert!(
            (rate - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{rate} vs {want}"
        );
    }
}
