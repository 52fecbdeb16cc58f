//! The model over a measured time series: MRDamper's own Co-Simulation code
//! (its `Model` implementation, so its stroke reconstruction, peak-velocity
//! filter and branch relay) driven as an importer drives the FMU, sample by
//! sample: set `v` and `i`, read `f`, step to the next sample. So the fitted
//! force is the force the packaged FMU gives on the same samples.

use super::data::Test;
use fmu_runtime::model::{Events, Interface, Model};
use fmu_runtime::variables::VariableStore;
use mr_suspension::models::mr_damper::{MrDamper, Variables};
use mr_suspension::physics::mr_damper::DamperParameters;

/// MRDamper's variables at their start values, with these damper parameters
/// and the test's `x_start`.
pub fn variables(p: &DamperParameters, x_start: f64) -> Variables {
    Variables {
        a0: p.a0,
        a1: p.a1,
        a2: p.a2,
        a3: p.a3,
        a4: p.a4,
        I0: p.i0,
        I1: p.i1,
        f0: p.f0,
        k1c: p.k1c,
        k1e: p.k1e,
        k2: p.k2,
        k3: p.k3,
        k4: p.k4,
        k5: p.k5,
        k6: p.k6,
        x_start,
        ..Variables::default()
    }
}

/// The force MRDamper.fmu gives at each sample of `test` with parameters `p`,
/// written into `force` (as long as the test).
pub fn force(p: &DamperParameters, test: &Test, force: &mut [f64]) -> Result<(), String> {
    let mut vars = variables(p, test.x_start);
    let mut model = MrDamper::new(Interface::CoSimulation);
    let mut events = Events::new(false);
    model.exit_initialization(&vars, test.time[0])?;
    let n = test.time.len();
    for (k, slot) in force.iter_mut().enumerate().take(n) {
        vars.v = test.velocity[k];
        vars.i = test.current[k];
        let values = model.calculate(&vars, test.time[k])?;
        if !values.f.is_finite() {
            return Err(format!(
                "test `{}`, line {}: the model's force is {} with these parameters",
                test.name, test.lines[k], values.f
            ));
        }
        *slot = values.f;
        vars.set_calculated(&values);
        if k + 1 < n {
            let h = test.time[k + 1] - test.time[k];
            model.do_step(&vars, test.time[k], h, &mut events)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use mr_suspension::physics::mr_damper::{Branch, damper_force};
    use std::f64::consts::TAU;

    /// Fig. 3's stroke from mid-stroke, `v = A w cos(w t)`, sampled at 1 kHz.
    fn sine_test(current: f64) -> Test {
        let (amplitude, frequency, h) = (6.25e-3, 5.0, 1e-3);
        let time: Vec<f64> = (0..600).map(|k| k as f64 * h).collect();
        let w = TAU * frequency;
        Test {
            name: "sine".into(),
            lines: (2..602).collect(),
            velocity: time.iter().map(|t| amplitude * w * (w * t).cos()).collect(),
            current: vec![current; time.len()],
            force: vec![0.0; time.len()],
            time,
            x_start: 0.0,
        }
    }

    #[test]
    fn the_series_is_eq_1_at_the_filtered_peak_velocity_on_the_relay_branch() {
        // Eq. 6 of this stroke is A w at every instant, and the filter starts
        // at rest there, so v_m stays within the trapezoid's and the backward
        // difference's error of A w; the branch is the sign of dv/dt away from
        // the extremes. Eq. 1 evaluated by hand there must agree.
        let test = sine_test(0.75);
        let p = DamperParameters::TABLE_1;
        let mut f = vec![0.0; test.time.len()];
        force(&p, &test, &mut f).unwrap();
        let peak_velocity = 6.25e-3 * TAU * 5.0;
        let mut checked = 0;
        for (k, &fk) in f.iter().enumerate().skip(1) {
            let phase = (TAU * 5.0 * test.time[k]).rem_euclid(TAU);
            // sin(phase) > 0.2: decelerating, away from the extremes.
            let (branch, away) = if phase.sin() > 0.2 {
                (Branch::Decelerating, true)
            } else {
                (Branch::Accelerating, phase.sin() < -0.2)
            };
            let velocity = test.velocity[k];
            if !away || velocity.abs() < 0.06 {
                continue;
            }
            let by_hand = damper_force(&p, velocity, 0.75, peak_velocity, branch).force;
            assert!(
                (fk - by_hand).abs() < 1e-3 * by_hand.abs() + 0.5,
                "t = {}: {fk} against {by_hand}",
                test.time[k]
            );
            checked += 1;
        }
        assert!(checked > 200, "{checked}");
    }

    #[test]
    fn a_non_finite_force_is_an_error_naming_the_line() {
        let test = sine_test(0.75);
        let p = DamperParameters {
            a1: 1e6,
            ..DamperParameters::TABLE_1
        };
        let mut f = vec![0.0; test.time.len()];
        let e = force(&p, &test, &mut f).unwrap_err();
        assert!(e.contains("line 2") && e.contains("test `sine`"), "{e}");
    }
}
