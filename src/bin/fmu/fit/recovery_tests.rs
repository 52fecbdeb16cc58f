//! The fit against data whose source is known: the model itself at known
//! parameters with Gaussian noise on the force (the parameters must come back
//! within their intervals and the residual at the noise level), and a Bouc-Wen
//! damper written here, of another form (the fit must end and say how far
//! off it is).

use super::data::{Measurements, Stroke, Test};
use super::parameters::{SPECS, Setup};
use super::statistics::{Statistics, at_optimum};
use super::{optimiser, series};
use mr_suspension::physics::mr_damper::DamperParameters;
use std::f64::consts::TAU;

/// SplitMix64 and Box-Muller: reproducible normal deviates.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        (-2.0 * u.ln()).sqrt() * (TAU * self.uniform()).cos()
    }
}

/// Sampling rate of the synthetic rig, Hz.
const RATE: f64 = 2000.0;

/// A sine stroke from mid-stroke, `x = A sin(w t)`, for `cycles` cycles at a
/// held current, with the force still to fill in.
fn sine(name: &str, amplitude: f64, frequency: f64, current: f64, cycles: f64) -> Test {
    let n = (cycles / frequency * RATE).round() as usize;
    let time: Vec<f64> = (0..n).map(|k| k as f64 / RATE).collect();
    let w = TAU * frequency;
    Test {
        name: name.into(),
        lines: (2..n + 2).collect(),
        velocity: time.iter().map(|t| amplitude * w * (w * t).cos()).collect(),
        current: vec![current; n],
        force: vec![0.0; n],
        time,
        x_start: 0.0,
    }
}

/// Fig. 3's tests, shortened: 6.25 mm at 5 Hz from 0 to 1.5 A (Fig. 3a), at
/// 0.75 A at other frequencies (Fig. 3b), and a larger stroke, so that the
/// peak velocity takes several values.
fn fig3_like() -> Vec<Test> {
    let mut tests: Vec<Test> = [0.0, 0.25, 0.5, 1.0, 1.5]
        .iter()
        .map(|&i| sine(&format!("5Hz {i}A"), 6.25e-3, 5.0, i, 1.5))
        .collect();
    for f in [1.5, 3.0, 5.0] {
        tests.push(sine(&format!("{f}Hz 0.75A"), 6.25e-3, f, 0.75, 1.5));
    }
    tests.push(sine("12.5mm 3Hz 1.25A", 12.5e-3, 3.0, 1.25, 1.5));
    tests
}

/// Parameters of another damper of this form: Table 1 moved by 5-25 %.
fn truth() -> DamperParameters {
    DamperParameters {
        a1: 1.5,
        a2: 3.2,
        a3: 1.3,
        a4: 4.0,
        i0: 0.07,
        i1: -0.1,
        f0: 21.0,
        k1c: 2.2,
        k1e: 5.8,
        k2: 17.0,
        k3: 2.5,
        k4: 0.11,
        k5: 0.6,
        k6: 0.1,
        ..DamperParameters::TABLE_1
    }
}

fn with_model_force(
    mut tests: Vec<Test>,
    p: &DamperParameters,
    sigma: f64,
    seed: u64,
) -> Measurements {
    let mut noise = Noise(seed);
    for test in &mut tests {
        let mut f = vec![0.0; test.time.len()];
        series::force(p, test, &mut f).unwrap();
        test.force = f.iter().map(|f| f + sigma * noise.normal()).collect();
    }
    Measurements {
        tests,
        stroke: Stroke::Velocity,
    }
}

fn fit(data: &Measurements, setup: &Setup) -> (optimiser::Outcome, Statistics) {
    let outcome = optimiser::minimise(data, setup).unwrap();
    let statistics = at_optimum(data, setup, &outcome.parameters).unwrap();
    let fit = super::report::Fit {
        source: std::path::Path::new("synthetic.csv"),
        data,
        outcome: &outcome,
        statistics: &statistics,
        seconds: 0.0,
    };
    eprintln!("{}", super::report::text(&fit));
    (outcome, statistics)
}

#[test]
fn the_model_with_noise_gives_its_parameters_back_within_their_intervals() {
    const SIGMA: f64 = 5.0;
    let truth = truth();
    let data = with_model_force(fig3_like(), &truth, SIGMA, 7);
    let setup = Setup::new(&[], &[], &[]).unwrap();
    let (outcome, s) = fit(&data, &setup);
    assert!(outcome.converged, "{}", outcome.termination);
    assert!(s.unidentified.is_none(), "{:?}", s.unidentified);
    // A joint 95 % statement over the p free parameters (Bonferroni): each
    // within z(1 - 0.05 / (2 p)) standard errors; p = 14 gives 3.19.
    let joint = 3.19;
    for (j, &k) in s.free.iter().enumerate() {
        let (name, fitted, true_value) = (
            SPECS[k].name,
            (SPECS[k].get)(&outcome.parameters),
            (SPECS[k].get)(&truth),
        );
        let distance = (fitted - true_value).abs() / s.standard_errors[j];
        assert!(
            distance < joint,
            "{name}: {fitted} vs {true_value}, {distance:.2} standard errors"
        );
        // And the data moved it from the start (Table 1) towards the truth.
        let start = (SPECS[k].get)(&DamperParameters::TABLE_1);
        assert!(
            (fitted - true_value).abs() < (start - true_value).abs(),
            "{name} moved away"
        );
    }
    assert!(s.poorly_determined.is_empty(), "{:?}", s.poorly_determined);
    assert!(outcome.start_rms > 5.0 * SIGMA);
    // At the truth, the residuals are the noise alone: n samples of
    // N(0, sigma^2) give an rms within sqrt(1 / (2 n)) (relative standard
    // deviation) of sigma; the fit, with p parameters, lies below it by about
    // p / (2 n). Four standard deviations of the former:
    let n = data.samples() as f64;
    let tolerance = 4.0 * (1.0 / (2.0 * n)).sqrt() + s.free.len() as f64 / (2.0 * n);
    assert!(
        (s.rms / SIGMA - 1.0).abs() < tolerance,
        "rms {} against {SIGMA} (tolerance {tolerance})",
        s.rms
    );
    assert!(
        (s.sigma / SIGMA - 1.0).abs() < tolerance,
        "sigma {}",
        s.sigma
    );
    for t in &s.tests {
        assert!(
            (t.rms / SIGMA - 1.0).abs() < 4.0 * (1.0 / (2.0 * t.samples as f64)).sqrt() + 0.05,
            "{}: {}",
            t.name,
            t.rms
        );
    }
}

/// A Bouc-Wen damper (Spencer's form without the spring), current-dependent:
/// `f = c(i) v + alpha(i) z`, `dz/dt = (v - gamma |v| z |z| - beta v z^2) / y`,
/// `z` in (-1, 1), integrated with classical Runge-Kutta along the sine.
fn bouc_wen(test: &mut Test, amplitude: f64, frequency: f64) {
    let (gamma, beta, yield_stroke) = (0.5, 0.5, 3e-4);
    let i = test.current[0];
    let (c, alpha) = (900.0 + 1400.0 * i, 40.0 + 380.0 * i);
    let w = TAU * frequency;
    let v = |t: f64| amplitude * w * (w * t).cos();
    let rate = |t: f64, z: f64| {
        let v = v(t);
        (v - gamma * v.abs() * z * z.abs() - beta * v * z * z) / yield_stroke
    };
    // Start on the loop: z at its saturated value for the initial motion.
    let mut z = 1.0;
    let substeps = 20;
    for k in 0..test.time.len() {
        test.force[k] = c * test.velocity[k] + alpha * z;
        if k + 1 < test.time.len() {
            let h = (test.time[k + 1] - test.time[k]) / substeps as f64;
            for m in 0..substeps {
                let t = test.time[k] + m as f64 * h;
                let k1 = rate(t, z);
                let k2 = rate(t + h / 2.0, z + h / 2.0 * k1);
                let k3 = rate(t + h / 2.0, z + h / 2.0 * k2);
                let k4 = rate(t + h, z + h * k3);
                z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
        }
    }
}

#[test]
fn a_bouc_wen_damper_is_fitted_and_its_error_reported() {
    let mut tests = Vec::new();
    for (amplitude, frequency, i) in [
        (6.25e-3, 5.0, 0.0),
        (6.25e-3, 5.0, 0.75),
        (6.25e-3, 5.0, 1.5),
        (6.25e-3, 2.0, 0.75),
        (12.5e-3, 3.0, 0.5),
    ] {
        let mut test = sine(
            &format!("{amplitude} m {frequency} Hz {i} A"),
            amplitude,
            frequency,
            i,
            1.5,
        );
        bouc_wen(&mut test, amplitude, frequency);
        tests.push(test);
    }
    let data = Measurements {
        tests,
        stroke: Stroke::Velocity,
    };
    let setup = Setup::new(&[], &[], &[]).unwrap();
    let (outcome, s) = fit(&data, &setup);
    assert!(outcome.converged, "{}", outcome.termination);
    // The reported errors are those of the fitted parameters, recomputed here.
    let r = optimiser::residuals(&data, &outcome.parameters).unwrap();
    let rms = (r.iter().map(|r| r * r).sum::<f64>() / r.len() as f64).sqrt();
    assert_eq!(rms, s.rms);
    assert!(
        rms < 0.5 * outcome.start_rms,
        "{rms} from {}",
        outcome.start_rms
    );
    // Another form: no noise, yet a model error, reported per test, finite
    // and not zero.
    assert!(rms > 1.0);
    for t in &s.tests {
        assert!(
            t.rms.is_finite() && t.peak >= t.rms && t.rms_percent() > 0.5,
            "{t:?}"
        );
    }
    // Each free parameter has a finite interval no wider than its value, or
    // is named as poorly determined, in the TOML too.
    for (j, &k) in s.free.iter().enumerate() {
        let value = (SPECS[k].get)(&outcome.parameters);
        assert!(
            s.standard_errors[j] <= value.abs() || s.poorly_determined.contains(&k),
            "{}",
            SPECS[k].name
        );
    }
    let fit = super::report::Fit {
        source: std::path::Path::new("bw.csv"),
        data: &data,
        outcome: &outcome,
        statistics: &s,
        seconds: 0.0,
    };
    let table: toml::Table = toml::from_str(&super::report::toml(&fit)).unwrap();
    let listed = table["fit"]["poorly_determined"].as_array().unwrap().len();
    assert_eq!(listed, s.poorly_determined.len());
    eprintln!("Bouc-Wen: rms {rms} N, {:?}", s.tests);
}
