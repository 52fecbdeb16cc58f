//! The fit's statistics at the optimum: the noise variance from the residual
//! sum of squares, each free parameter's standard error and confidence interval
//! from the linearised model (the Jacobian in the parameters themselves, by
//! central differences), their correlations, and each test's error.

use super::data::Measurements;
use super::optimiser;
use super::parameters::{SPECS, Setup, with};
use mr_suspension::physics::mr_damper::DamperParameters;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// The confidence level of the intervals.
pub const LEVEL: f64 = 0.95;

/// The standard normal quantile of `(1 + LEVEL) / 2`.
const NORMAL_QUANTILE: f64 = 1.959_963_984_540_054;

/// Student's t quantile of `(1 + LEVEL) / 2` with `dof` degrees of freedom,
/// by the Cornish-Fisher expansion about the normal quantile (Abramowitz and
/// Stegun 26.7.5): within 3e-3 of the exact value at 5 degrees of freedom,
/// 2e-4 at 10.
pub fn t_quantile(dof: f64) -> f64 {
    let z = NORMAL_QUANTILE;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * dof)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * dof * dof)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * dof.powi(3))
}

/// One test's error, fitted minus measured.
#[derive(Clone, Debug)]
pub struct TestError {
    pub name: String,
    pub samples: usize,
    pub rms: f64,
    pub peak: f64,
    /// The largest measured |f| of the test, which the percentages refer to.
    pub peak_force: f64,
}

impl TestError {
    pub fn rms_percent(&self) -> f64 {
        100.0 * self.rms / self.peak_force
    }
    pub fn peak_percent(&self) -> f64 {
        100.0 * self.peak / self.peak_force
    }
}

pub struct Statistics {
    /// Indices into `SPECS` of the free parameters, the order of the arrays.
    pub free: Vec<usize>,
    pub standard_errors: Vec<f64>,
    /// `values -+ t standard_errors`.
    pub intervals: Vec<(f64, f64)>,
    pub correlation: Vec<Vec<f64>>,
    /// `sqrt(SSR / (n - p))`, N: the estimate of the force noise.
    pub sigma: f64,
    pub degrees_of_freedom: usize,
    pub t: f64,
    pub rms: f64,
    pub tests: Vec<TestError>,
    /// Where the Jacobian is (numerically) rank-deficient: the parameters
    /// that the data do not separate.
    pub unidentified: Option<String>,
    /// Indices into `SPECS` of the free parameters whose standard error
    /// exceeds their size: the data do not tell them from 0 (or, with a large
    /// correlation, from a combination of the others).
    pub poorly_determined: Vec<usize>,
}

/// The central-difference step of parameter `theta`.
fn step(theta: f64) -> f64 {
    1e-6 * theta.abs().max(1e-3)
}

fn errors(data: &Measurements, residuals: &[f64]) -> Vec<TestError> {
    let mut offset = 0;
    data.tests
        .iter()
        .map(|test| {
            let r = &residuals[offset..offset + test.time.len()];
            offset += test.time.len();
            TestError {
                name: test.name.clone(),
                samples: r.len(),
                rms: (r.iter().map(|r| r * r).sum::<f64>() / r.len() as f64).sqrt(),
                peak: r.iter().fold(0.0, |m, r| m.max(r.abs())),
                peak_force: test.force.iter().fold(0.0, |m, f| m.max(f.abs())),
            }
        })
        .collect()
}

/// The statistics of the fit `fitted` with the free parameters of `setup`.
pub fn at_optimum(
    data: &Measurements,
    setup: &Setup,
    fitted: &DamperParameters,
) -> Result<Statistics, String> {
    let residuals = optimiser::residuals(data, fitted)?;
    let n = residuals.len();
    let p = setup.free.len();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let dof = n.saturating_sub(p).max(1);
    let sigma = (ssr / dof as f64).sqrt();
    let values: Vec<f64> = setup.free.iter().map(|&k| (SPECS[k].get)(fitted)).collect();
    let columns: Result<Vec<Vec<f64>>, String> = setup
        .free
        .par_iter()
        .zip(&values)
        .map(|(&k, &theta)| {
            let h = step(theta);
            let up = optimiser::model_force(data, &with(*fitted, k, theta + h))?;
            let down = optimiser::model_force(data, &with(*fitted, k, theta - h))?;
            Ok(up
                .iter()
                .zip(&down)
                .map(|(u, d)| (u - d) / (2.0 * h))
                .collect())
        })
        .collect();
    let columns = columns?;
    let jacobian = DMatrix::from_fn(n, p, |i, j| columns[j][i]);
    // Columns scaled to unit norm, so the singular values measure how well
    // the data separate the parameters, whatever their units.
    let norms: Vec<f64> = (0..p).map(|j| jacobian.column(j).norm()).collect();
    let mut scaled = jacobian.clone();
    for (j, norm) in norms.iter().enumerate() {
        if *norm > 0.0 {
            scaled.column_mut(j).scale_mut(1.0 / norm);
        }
    }
    let svd = scaled.svd(false, true);
    let v_t = svd.v_t.as_ref().expect("asked for V^T");
    let largest = svd.singular_values.max();
    let mut unidentified = None;
    let mut inverse = DMatrix::zeros(p, p);
    for (s, row) in svd.singular_values.iter().zip(v_t.row_iter()) {
        if *s <= 1e-8 * largest || *s == 0.0 {
            let mut weights: Vec<(f64, &str)> = row
                .iter()
                .zip(&setup.free)
                .map(|(w, &k)| (w.abs(), SPECS[k].name))
                .filter(|(w, _)| *w > 0.1)
                .collect();
            weights.sort_by(|a, b| b.0.total_cmp(&a.0));
            let names: Vec<&str> = weights.iter().map(|(_, n)| *n).collect();
            unidentified = Some(format!(
                "the data do not separate {} (a combination of them leaves the force unchanged); fix some with --fix",
                names.join(", ")
            ));
            continue;
        }
        inverse += row.transpose() * row / (s * s);
    }
    let covariance = DMatrix::from_fn(p, p, |i, j| {
        sigma * sigma * inverse[(i, j)] / (norms[i] * norms[j])
    });
    let standard_errors: Vec<f64> = (0..p).map(|j| covariance[(j, j)].sqrt()).collect();
    let poorly_determined = setup
        .free
        .iter()
        .zip(&values)
        .zip(&standard_errors)
        .filter(|((_, v), se)| se.is_nan() || **se > v.abs())
        .map(|((&k, _), _)| k)
        .collect();
    let t = t_quantile(dof as f64);
    let intervals = values
        .iter()
        .zip(&standard_errors)
        .map(|(v, se)| (v - t * se, v + t * se))
        .collect();
    let correlation = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| covariance[(i, j)] / (standard_errors[i] * standard_errors[j]))
                .collect()
        })
        .collect();
    Ok(Statistics {
        free: setup.free.clone(),
        standard_errors,
        intervals,
        correlation,
        sigma,
        degrees_of_freedom: dof,
        t,
        rms: (ssr / n as f64).sqrt(),
        tests: errors(data, &residuals),
        unidentified,
        poorly_determined,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Exact two-sided 95 % quantiles of Student's t.
        for (dof, exact, tolerance) in [
            (5.0, 2.570_582, 3e-3),
            (10.0, 2.228_139, 2e-4),
            (30.0, 2.042_272, 1e-4),
            (1e4, 1.960_201, 1e-5),
        ] {
            assert!(
                (t_quantile(dof) - exact).abs() < tolerance,
                "{dof}: {}",
                t_quantile(dof)
            );
        }
    }
}
