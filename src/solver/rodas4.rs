//! One step of RODAS4 (Hairer and Wanner, Solving ODEs II, section IV.7): a
//! six-stage, order-4 Rosenbrock method, L-stable and stiffly accurate, with
//! an embedded order-3 error estimate and an order-3 dense output. Each step
//! costs one Jacobian, one LU factorization of `I/(h gamma) - J` and six
//! right-hand-side evaluations; no Newton iteration, so its cost is fixed.
//! The coefficients are in the `tableau` module.

use super::lu::Solver;
use super::tableau::{A, C, D, DENSE, GAMMA, NODES};
use super::{System, Tolerances};
use nalgebra::{SMatrix, SVector};

/// The outcome of one attempted step.
pub struct Step<const N: usize> {
    pub y_start: SVector<f64, N>,
    pub y_new: SVector<f64, N>,
    /// RMS of the local error estimate in units of the tolerance (accept if <= 1);
    /// infinite when the step produced non-finite values or a singular matrix.
    pub error_norm: f64,
    /// The stage increments; the dense output is formed from them when asked
    /// for (rejected steps never need it).
    k: [[f64; N]; 6],
}

impl<const N: usize> Step<N> {
    /// The two coefficient vectors of the dense output.
    #[inline]
    fn dense_coefficients(&self) -> [SVector<f64, N>; 2] {
        let mut dense = [[0.0; N]; 2];
        for (row, out) in DENSE.iter().zip(dense.iter_mut()) {
            // The last stage's coefficient is zero.
            for (j, k) in self.k[..5].iter().enumerate() {
                for (o, x) in out.iter_mut().zip(k) {
                    *o += row[j] * x;
                }
            }
        }
        dense.map(SVector::from)
    }

    /// The solution at `t + theta h`, `0 <= theta <= 1`.
    pub fn dense(&self, y_start: &SVector<f64, N>, theta: f64) -> SVector<f64, N> {
        let [d0, d1] = self.dense_coefficients();
        let rest = 1.0 - theta;
        y_start * rest + (self.y_new + (d0 + d1 * theta) * rest) * theta
    }
}

/// `(df/dy, df/dt)` at a step's start, shared by every attempt from there.
pub type Linearization<const N: usize> = (SMatrix<f64, N, N>, SVector<f64, N>);

pub fn step<S: System<N>, const N: usize>(
    system: &S,
    mode: &S::Mode,
    t: f64,
    y: &SVector<f64, N>,
    dydt: &SVector<f64, N>,
    h: f64,
    tolerances: &Tolerances<N>,
) -> Step<N> {
    step_with(
        system,
        mode,
        t,
        y,
        dydt,
        &system.jacobian(mode, t, y),
        h,
        tolerances,
    )
}

/// One step with the Jacobian already evaluated at `(t, y)`.
///
/// Works on plain arrays (the stage sums are small fixed loops), uses that the
/// method is stiffly accurate (the last two stages share their `A` row but for
/// one term, and the solution is the last stage's point plus its increment),
/// and checks for non-finite values once at the end: they propagate.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
pub fn step_with<S: System<N>, const N: usize>(
    system: &S,
    mode: &S::Mode,
    t: f64,
    y: &SVector<f64, N>,
    dydt: &SVector<f64, N>,
    linearization: &Linearization<N>,
    h: f64,
    tolerances: &Tolerances<N>,
) -> Step<N> {
    let failed = |y: &SVector<f64, N>| Step {
        y_start: *y,
        y_new: *y,
        error_norm: f64::INFINITY,
        k: [[0.0; N]; 6],
    };
    let (jacobian, dfdt) = linearization;
    let diagonal = 1.0 / (h * GAMMA);
    let mut rows = [[0.0; N]; N];
    for (r, row) in rows.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = jacobian[(r, c)];
        }
    }
    let Some(lu) = Solver::new(&rows, diagonal) else {
        return failed(y);
    };
    let y0: [f64; N] = (*y).into();
    let dfdt: [f64; N] = (*dfdt).into();
    let inverse_h = 1.0 / h;
    let mut k = [[0.0; N]; 6];
    let mut u = y0;
    for i in 0..6 {
        let mut rhs: [f64; N];
        if i == 0 {
            rhs = (*dydt).into();
        } else {
            if i == 5 {
                // A[5] = A[4] + e_4: the last stage's point is the one before plus k_4.
                for (x, k4) in u.iter_mut().zip(&k[4]) {
                    *x += k4;
                }
            } else {
                u = y0;
                for j in 0..i {
                    let a = A[i][j];
                    for x in 0..N {
                        u[x] += a * k[j][x];
                    }
                }
            }
            rhs = system.rhs(mode, t + NODES[i] * h, &SVector::from(u)).into();
            for j in 0..i {
                let c = C[i][j] * inverse_h;
                for x in 0..N {
                    rhs[x] += c * k[j][x];
                }
            }
        }
        // D[4] = D[5] = 0: the last two stages have no df/dt term.
        if i < 4 {
            let d = h * D[i];
            for x in 0..N {
                rhs[x] += d * dfdt[x];
            }
        }
        lu.solve_into(&rhs, &mut k[i]);
    }
    // Stiffly accurate: the solution is the last stage's point plus its increment.
    let mut y_new = [0.0; N];
    let mut sum = 0.0;
    for i in 0..N {
        y_new[i] = u[i] + k[5][i];
        let scale =
            tolerances.relative * y0[i].abs().max(y_new[i].abs()).max(tolerances.nominal[i]);
        let e = k[5][i] / scale;
        sum += e * e;
    }
    let error_norm = (sum / N as f64).sqrt();
    // NaN or infinity anywhere in the stages reaches y_new or the error.
    if !error_norm.is_finite() || !y_new.iter().all(|x| x.is_finite()) {
        return failed(y);
    }
    Step {
        y_start: *y,
        y_new: SVector::from(y_new),
        error_norm,
        k,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{MAX_EVENTS, System, Tolerances};
    use nalgebra::{SMatrix, Vector1};

    /// Prothero-Robinson: y' = lambda (y - cos t) - sin t, exact y = cos t for
    /// any lambda; with lambda = -1e6 it is stiff: `h |lambda|` is far above 1
    /// at any step its accuracy needs.
    struct ProtheroRobinson(f64);
    impl System<1> for ProtheroRobinson {
        type Mode = ();
        fn rhs(&self, _: &(), t: f64, y: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(self.0 * (y[0] - t.cos()) - t.sin())
        }
        fn jacobian(&self, _: &(), t: f64, _: &Vector1<f64>) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (
                SMatrix::<f64, 1, 1>::new(self.0),
                Vector1::new(self.0 * t.sin() - t.cos()),
            )
        }
        fn events(
            &self,
            _: &(),
            _: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            _: &mut [f64; MAX_EVENTS],
        ) -> usize {
            0
        }
        fn apply(&self, _: &mut (), _: usize, _: f64, _: &mut Vector1<f64>) {}
    }

    fn fixed_steps(system: &ProtheroRobinson, n: usize, t_end: f64) -> f64 {
        let tol = Tolerances {
            relative: 1.0,
            nominal: Vector1::new(1.0),
            max_step: 1.0,
        };
        let h = t_end / n as f64;
        let mut y = Vector1::new(1.0);
        for k in 0..n {
            let t = k as f64 * h;
            let dydt = system.rhs(&(), t, &y);
            y = super::step(system, &(), t, &y, &dydt, h, &tol).y_new;
        }
        (y[0] - t_end.cos()).abs()
    }

    #[test]
    fn fourth_order_on_a_non_stiff_problem() {
        // Halving h must divide the error by about 2^4 = 16.
        let system = ProtheroRobinson(-1.0);
        let e1 = fixed_steps(&system, 20, 2.0);
        let e2 = fixed_steps(&system, 40, 2.0);
        let order = (e1 / e2).log2();
        assert!(
            (3.7..4.5).contains(&order),
            "observed order {order} ({e1:e}, {e2:e})"
        );
    }

    #[test]
    fn stiffly_accurate_on_a_very_stiff_problem() {
        // L-stability and stiff accuracy: with h * |lambda| = 1e4 the solution
        // still follows cos t to far better than the step's own size suggests.
        let system = ProtheroRobinson(-1e6);
        let error = fixed_steps(&system, 100, 1.0);
        assert!(error < 1e-6, "error {error:e}");
    }

    #[test]
    fn dense_output_is_third_order_and_matches_the_ends() {
        let system = ProtheroRobinson(-1.0);
        let tol = Tolerances {
            relative: 1.0,
            nominal: Vector1::new(1.0),
            max_step: 1.0,
        };
        let mid_error = |h: f64| {
            let y = Vector1::new(1.0);
            let s = super::step(&system, &(), 0.0, &y, &system.rhs(&(), 0.0, &y), h, &tol);
            assert_eq!(s.dense(&y, 0.0), y);
            assert!((s.dense(&y, 1.0) - s.y_new).norm() < 1e-15);
            (s.dense(&y, 0.5)[0] - (0.5 * h).cos()).abs()
        };
        // The local error of an order-3 interpolant scales like h^4.
        let ratio = mid_error(0.2) / mid_error(0.1);
        assert!(ratio > 12.0, "ratio {ratio}");
    }
}
