//! Nonlinear least squares on the force: the levenberg-marquardt crate (a port
//! of MINPACK's lmder) over the free parameters' unconstrained coordinates, the
//! residuals being the model's force over every test minus the measured force.
//! Its Jacobian is taken by forward differences of the model run, one column
//! per free parameter, in parallel.

use super::data::Measurements;
use super::parameters::Setup;
use super::series;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use mr_suspension::physics::mr_damper::DamperParameters;
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::sync::Mutex;

/// The model's force at every sample of every test, tests in order.
pub fn model_force(data: &Measurements, p: &DamperParameters) -> Result<Vec<f64>, String> {
    let per_test: Result<Vec<Vec<f64>>, String> = data
        .tests
        .par_iter()
        .map(|test| {
            let mut f = vec![0.0; test.time.len()];
            series::force(p, test, &mut f).map(|()| f)
        })
        .collect();
    Ok(per_test?.concat())
}

/// `model - measured` at `p`.
pub fn residuals(data: &Measurements, p: &DamperParameters) -> Result<Vec<f64>, String> {
    let model = model_force(data, p)?;
    let measured = data.tests.iter().flat_map(|t| t.force.iter());
    Ok(model.iter().zip(measured).map(|(m, f)| m - f).collect())
}

struct Problem<'a> {
    data: &'a Measurements,
    setup: &'a Setup,
    u: DVector<f64>,
    /// The residuals at `u`, or why the model has none there.
    residuals: Result<DVector<f64>, String>,
    /// Model runs over the whole data set, and the last failure.
    evaluations: Mutex<(usize, Option<String>)>,
}

impl Problem<'_> {
    fn evaluate(&self, u: &[f64]) -> Result<Vec<f64>, String> {
        let result = residuals(self.data, &self.setup.parameters(u));
        let mut count = self.evaluations.lock().expect("no panic while held");
        count.0 += 1;
        if let Err(e) = &result {
            count.1 = Some(e.clone());
        }
        result
    }
}

/// The forward-difference step of coordinate `u`: the square root of the
/// machine epsilon relative to its size (coordinates of order 1 or larger).
fn step(u: f64) -> f64 {
    f64::EPSILON.sqrt() * u.abs().max(1.0)
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
        self.residuals = self.evaluate(u.as_slice()).map(DVector::from_vec);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals.as_ref().ok().cloned()
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let base = self.residuals.as_ref().ok()?;
        let columns: Result<Vec<Vec<f64>>, String> = (0..self.u.len())
            .into_par_iter()
            .map(|j| {
                let mut u = self.u.as_slice().to_vec();
                let h = step(u[j]);
                u[j] += h;
                let shifted = self.evaluate(&u)?;
                Ok(shifted
                    .iter()
                    .zip(base.iter())
                    .map(|(r, r0)| (r - r0) / h)
                    .collect())
            })
            .collect();
        let columns = columns.ok()?;
        Some(DMatrix::from_fn(base.len(), columns.len(), |i, j| {
            columns[j][i]
        }))
    }
}

/// What the minimisation ended with.
pub struct Outcome {
    pub parameters: DamperParameters,
    /// The termination reason as the crate gives it, and whether it counts
    /// the minimisation as converged.
    pub termination: String,
    pub converged: bool,
    /// Model runs over the whole data set, Jacobian columns included.
    pub evaluations: usize,
    pub start_rms: f64,
}

fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|r| r * r).sum::<f64>() / r.len() as f64).sqrt()
}

/// Minimises the sum of squared force residuals over the free parameters of
/// `setup`, from its start values.
pub fn minimise(data: &Measurements, setup: &Setup) -> Result<Outcome, String> {
    let start = residuals(data, &setup.start)
        .map_err(|e| format!("the model fails at the start values: {e}"))?;
    if setup.free.is_empty() {
        return Ok(Outcome {
            parameters: setup.start,
            termination: "nothing to fit: every parameter is fixed".into(),
            converged: true,
            evaluations: 1,
            start_rms: rms(&start),
        });
    }
    if data.samples() <= setup.free.len() {
        return Err(format!(
            "{} samples for {} free parameters: the fit needs more samples than parameters",
            data.samples(),
            setup.free.len()
        ));
    }
    let u = DVector::from_vec(setup.coordinates(&setup.start));
    let problem = Problem {
        data,
        setup,
        residuals: Ok(DVector::from_vec(start.clone())),
        u,
        evaluations: Mutex::new((1, None)),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-10)
        .with_gtol(1e-12)
        .with_patience(200)
        .minimize(problem);
    let (evaluations, failure) = problem
        .evaluations
        .into_inner()
        .expect("no panic while held");
    let mut termination = format!("{:?}", report.termination);
    if let Some(failure) = failure {
        termination.push_str(&format!(" (a model run failed on the way: {failure})"));
    }
    let parameters = setup.parameters(problem.u.as_slice());
    // The minimiser may stop at a point whose residuals it never had.
    residuals(data, &parameters)
        .map_err(|e| format!("the model fails at the fitted parameters: {e}"))?;
    Ok(Outcome {
        parameters,
        converged: report.termination.was_successful(),
        termination,
        evaluations,
        start_rms: rms(&start),
    })
}
