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
    use super::super::{
        Integrator, MAX_EVENTS, NoObserver, Observer, System, Tolerances, advance, locate,
    };
    use nalgebra::{SMatrix, Vector1, Vector2};
    use std::cell::RefCell;

    /// Prothero-Robinson: y' = lambda (y - cos t) - sin t, exact y = cos t for
    /// any lambda; with lambda = -1e6 it is as stiff as the damper near v = 0.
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

    /// A ball under gravity with a floor event: y = (height, velocity).
    struct Ball;
    impl System<2> for Ball {
        type Mode = u32;
        fn rhs(&self, _: &u32, _: f64, y: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(y[1], -9.81)
        }
        fn jacobian(
            &self,
            _: &u32,
            _: f64,
            _: &Vector2<f64>,
        ) -> (SMatrix<f64, 2, 2>, Vector2<f64>) {
            (
                SMatrix::<f64, 2, 2>::new(0.0, 1.0, 0.0, 0.0),
                Vector2::zeros(),
            )
        }
        fn events(
            &self,
            _: &u32,
            _: f64,
            y: &Vector2<f64>,
            _: &Vector2<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = y[0];
            1
        }
        fn apply(&self, bounces: &mut u32, _: usize, _: f64, y: &mut Vector2<f64>) {
            *bounces += 1;
            y[1] = -y[1];
            y[0] = y[0].abs();
        }
    }

    #[test]
    fn events_are_located_to_the_closed_form_time() {
        // Dropped from 1 m: it reaches the floor at sqrt(2/9.81) s and, with an
        // elastic bounce, again every 2 sqrt(2/9.81) s.
        let tol = Tolerances {
            relative: 1e-10,
            nominal: Vector2::new(1.0, 1.0),
            max_step: 0.1,
        };
        let mut y = Vector2::new(1.0, 0.0);
        let (mut t, mut bounces) = (0.0, 0u32);
        let mut integrator = Integrator::new(1e-3);
        struct Bounces(Vec<f64>, u32);
        impl Observer<2, u32> for Bounces {
            fn point(&mut self, t: f64, _: &Vector2<f64>, _: &Vector2<f64>, bounces: &u32) {
                if *bounces != self.1 {
                    self.1 = *bounces;
                    self.0.push(t);
                }
            }
        }
        let mut observer = Bounces(Vec::new(), 0);
        advance(
            &Ball,
            &mut bounces,
            &mut t,
            &mut y,
            2.0,
            &tol,
            &mut integrator,
            &mut observer,
        )
        .unwrap();
        let bounce_times = observer.0;
        let t0 = (2.0f64 / 9.81).sqrt();
        // Floor contacts at 0.452 s and 1.355 s; the next (2.258 s) is past the end.
        assert_eq!(bounces, 2);
        for (k, time) in bounce_times.iter().enumerate() {
            let expected = t0 * (1 + 2 * k) as f64;
            assert!(
                (time - expected).abs() < 1e-9,
                "bounce {k} at {time}, expected {expected}"
            );
        }
        assert!((t - 2.0).abs() < 1e-15);
        // Energy is conserved across located bounces: v^2/2 + g h = g.
        assert!((0.5 * y[1] * y[1] + 9.81 * y[0] - 9.81).abs() < 1e-7);
    }

    /// `y = 1 - (1 - t)^4`, by quadrature of `y' = 4 (1 - t)^3`: real RODAS4
    /// steps are exact for it (order 4), but the order-3 dense output of one
    /// step over [0, 1] is not, and puts the time `y` reaches a level up to
    /// several per cent of the step off: late for low levels, early for high
    /// ones. (A stiff Prothero-Robinson component would misplace it too, but
    /// there the real steps' rate is off as well, by order reduction, so the
    /// switch times could not be checked to the refinement's width.) Event 0
    /// fires where `y` reaches `level`, event 1 as `second` says; `apply`
    /// only records which fired when.
    struct TwoSwitches {
        level: f64,
        second: Second,
        applied: RefCell<Vec<(usize, f64)>>,
    }

    enum Second {
        At(f64),
        /// The same function as event 0: both switch at one instant.
        WithTheFirst,
    }

    impl System<1> for TwoSwitches {
        type Mode = ();
        fn rhs(&self, _: &(), t: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(4.0 * (1.0 - t).powi(3))
        }
        fn jacobian(&self, _: &(), t: f64, _: &Vector1<f64>) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (
                SMatrix::<f64, 1, 1>::new(0.0),
                Vector1::new(-12.0 * (1.0 - t).powi(2)),
            )
        }
        fn events(
            &self,
            _: &(),
            t: f64,
            y: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = self.level - y[0];
            out[1] = match self.second {
                Second::At(time) => time - t,
                Second::WithTheFirst => out[0],
            };
            2
        }
        fn apply(&self, _: &mut (), index: usize, t: f64, _: &mut Vector1<f64>) {
            self.applied.borrow_mut().push((index, t));
        }
    }

    impl TwoSwitches {
        fn new(level: f64, second: Second) -> Self {
            Self {
                level,
                second,
                applied: RefCell::default(),
            }
        }

        /// Where event 0 really fires.
        fn crossing(&self) -> f64 {
            1.0 - (1.0 - self.level).powf(0.25)
        }

        /// Where the dense output of one step over [0, 1] puts it.
        fn dense_crossing(&self) -> f64 {
            let y = Vector1::new(0.0);
            let step = super::step(self, &(), 0.0, &y, &self.rhs(&(), 0.0, &y), 1.0, &ONE_STEP);
            locate(
                self,
                &(),
                0.0,
                1.0,
                &step,
                0,
                self.level,
                self.level - step.y_new[0],
            )
        }

        /// Integrates [0, 1], in one step but where a switch cuts it short;
        /// returns the switches applied.
        fn run(self) -> Vec<(usize, f64)> {
            let (t, _) = over_unit_interval(&self, &mut (), &ONE_STEP, &mut NoObserver);
            assert_eq!(t, 1.0);
            self.applied.into_inner()
        }
    }

    /// Integrates a one-state system from `y(0) = 0` to `t = 1`, trying the
    /// whole interval as its first step; the time reached and the integrator.
    fn over_unit_interval<S: System<1>>(
        system: &S,
        mode: &mut S::Mode,
        tolerances: &Tolerances<1>,
        observer: &mut impl Observer<1, S::Mode>,
    ) -> (f64, Integrator) {
        let (mut t, mut y) = (0.0, Vector1::new(0.0));
        let mut integrator = Integrator::new(1.0);
        advance(
            system,
            mode,
            &mut t,
            &mut y,
            1.0,
            tolerances,
            &mut integrator,
            observer,
        )
        .unwrap();
        (t, integrator)
    }

    /// Loose enough to take [0, 1] in one step; real steps are exact anyway.
    const ONE_STEP: Tolerances<1> = Tolerances {
        relative: 1.0,
        nominal: Vector1::new(1.0),
        max_step: 1.0,
    };

    #[test]
    fn two_switches_in_one_step_are_applied_in_their_real_order() {
        // The dense output puts event 0 after event 1 where it is really
        // before, and then before where it is really after. Applying the
        // later switch first would leave the earlier one's function
        // non-positive from then on: it would never fire.
        for (level, t_second) in [(0.5, 0.165), (0.9, 0.4)] {
            let system = TwoSwitches::new(level, Second::At(t_second));
            let (real, dense) = (system.crossing(), system.dense_crossing());
            assert!(
                (real < t_second) != (dense < t_second),
                "level {level}: no misordering to correct (crossing {real}, dense {dense})"
            );
            let mut expected = [(0, real), (1, t_second)];
            expected.sort_by(|a, b| a.1.total_cmp(&b.1));
            let applied = system.run();
            assert_eq!(applied.len(), 2, "level {level}: {applied:?}");
            for (&(index, time), (expected_index, expected_time)) in applied.iter().zip(expected) {
                assert!(
                    index == expected_index && (time - expected_time).abs() <= 1e-12,
                    "level {level}: {applied:?}, expected {expected:?}"
                );
            }
        }
    }

    #[test]
    fn simultaneous_switches_end_the_refinement() {
        // Event 0 is refined first, event 1 has fired at its point and is
        // refined on the span before it, and event 0 has fired again at
        // event 1's point: they are simultaneous, and one is applied at
        // their instant. The other's function stays non-positive after the
        // apply, so it goes unseen, as `first_switch` documents.
        let system = TwoSwitches::new(0.5, Second::WithTheFirst);
        let real = system.crossing();
        let applied = system.run();
        assert_eq!(applied.len(), 1, "{applied:?}");
        assert!(
            (applied[0].1 - real).abs() <= 1e-12,
            "{applied:?} vs {real}"
        );
    }

    /// `y' = 1 + bump(t)`, a Gaussian bump of height 1 and width `WIDTH`
    /// centred on `BUMP`, and a switch at `SWITCH`: the nodes of a step over
    /// [0, 1] (0, 0.21, 0.386, 0.63, 1) all miss the bump, so that step's
    /// error estimate is zero, while the step from 0 to the switch has its
    /// node 0.63 on the bump's peak.
    struct BumpBeforeSwitch;

    const BUMP: f64 = 0.63 * SWITCH;
    const WIDTH: f64 = 0.01;
    const SWITCH: f64 = 0.5;

    fn bump(t: f64) -> f64 {
        (-((t - BUMP) / WIDTH).powi(2)).exp()
    }

    impl System<1> for BumpBeforeSwitch {
        type Mode = ();
        fn rhs(&self, _: &(), t: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(1.0 + bump(t))
        }
        fn jacobian(&self, _: &(), t: f64, _: &Vector1<f64>) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (
                SMatrix::<f64, 1, 1>::new(0.0),
                Vector1::new(-2.0 * (t - BUMP) / (WIDTH * WIDTH) * bump(t)),
            )
        }
        fn events(
            &self,
            _: &(),
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = SWITCH - t;
            1
        }
        fn apply(&self, _: &mut (), _: usize, _: f64, _: &mut Vector1<f64>) {}
    }

    #[test]
    fn the_step_to_a_switch_meets_the_tolerance() {
        // Taking the step to the switch without checking its error (it is
        // shorter than a step just accepted) put y there at 0.7357, 0.22
        // off: its one node on the bump weighed it as if it were wide.
        let tol = Tolerances {
            relative: 1e-6,
            nominal: Vector1::new(1.0),
            max_step: 1.0,
        };
        struct AtSwitch(Option<f64>);
        impl Observer<1, ()> for AtSwitch {
            fn point(&mut self, t: f64, y: &Vector1<f64>, _: &Vector1<f64>, _: &()) {
                if t == SWITCH {
                    self.0.get_or_insert(y[0]);
                }
            }
        }
        let mut at_switch = AtSwitch(None);
        let (_, integrator) = over_unit_interval(&BumpBeforeSwitch, &mut (), &tol, &mut at_switch);
        // The bump lies wholly inside (0, SWITCH): its integral there is
        // WIDTH sqrt(pi) to far below rounding (erfc(31) < 1e-400).
        let exact = SWITCH + WIDTH * std::f64::consts::PI.sqrt();
        let y_switch = at_switch.0.expect("the switch at 0.5 was applied");
        assert!(
            (y_switch - exact).abs() < 1e-5,
            "y at the switch {y_switch}, exact {exact} ({:?})",
            integrator.statistics
        );
        assert_eq!(integrator.statistics.events, 1);
    }

    /// An event function that dips below zero and back inside one step,
    /// `sign ((t - 1/2)^2 - 1/100)`, zero at 0.4 and 0.6, with its rate
    /// known; `apply` flips `sign` (the mode) and records the time.
    struct Dip {
        applied: RefCell<Vec<f64>>,
    }

    impl System<1> for Dip {
        type Mode = f64;
        fn rhs(&self, _: &f64, _: f64, _: &Vector1<f64>) -> Vector1<f64> {
            Vector1::new(1.0)
        }
        fn jacobian(
            &self,
            _: &f64,
            _: f64,
            _: &Vector1<f64>,
        ) -> (SMatrix<f64, 1, 1>, Vector1<f64>) {
            (SMatrix::<f64, 1, 1>::new(0.0), Vector1::new(0.0))
        }
        fn events(
            &self,
            sign: &f64,
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            out: &mut [f64; MAX_EVENTS],
        ) -> usize {
            out[0] = sign * ((t - 0.5).powi(2) - 0.01);
            1
        }
        fn event_rates(
            &self,
            sign: &f64,
            t: f64,
            _: &Vector1<f64>,
            _: &Vector1<f64>,
            _: &(SMatrix<f64, 1, 1>, Vector1<f64>),
            out: &mut [f64; MAX_EVENTS],
        ) {
            out[0] = sign * 2.0 * (t - 0.5);
        }
        fn apply(&self, sign: &mut f64, _: usize, t: f64, _: &mut Vector1<f64>) {
            *sign = -*sign;
            self.applied.borrow_mut().push(t);
        }
    }

    #[test]
    fn a_function_that_dips_inside_one_step_fires() {
        // One step covers [0, 1], and the function is 0.24 at both ends:
        // only its rates (falling at 0, rising at 1) show the dip.
        let system = Dip {
            applied: RefCell::default(),
        };
        over_unit_interval(&system, &mut 1.0, &ONE_STEP, &mut NoObserver);
        let applied = system.applied.into_inner();
        assert_eq!(applied.len(), 2, "{applied:?}");
        for (time, expected) in applied.iter().zip([0.4, 0.6]) {
            assert!((time - expected).abs() <= 1e-12, "{applied:?}");
        }
    }
}
