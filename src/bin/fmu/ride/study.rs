//! A ride study file (`studies/*.toml`): the road classes, speeds,
//! controllers and seeds whose every combination is one coupled run of
//! Road.fmu into QuarterCar.fmu, with the run's duration, the start of the KPI
//! window and the communication step. Controllers are named tables of
//! QuarterCar parameters, so the tool needs no knowledge of their definitions.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The QuarterCar outputs a study reports unless it names its own `kpis`.
pub const DEFAULT_KPIS: [&str; 5] = [
    "a_s_wk_rms",
    "tire_load_ratio_rms",
    "x_rel_rms",
    "x_rel_max_abs",
    "lift_off_time",
];

/// ISO 8608's class letters, A = Road's `road_class` 1.
pub const CLASS_LETTERS: [char; 8] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'];

/// A parameter value as the study gives it; its FMI type must match the variable's.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Value {
    Boolean(bool),
    Integer(i64),
    Real(f64),
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// The name in the CSV, the table and the plots.
    pub name: String,
    /// QuarterCar's `control`.
    pub control: i64,
    /// Other QuarterCar parameters this controller sets, by name.
    #[serde(default)]
    pub parameters: BTreeMap<String, Value>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Length of each run, s.
    pub duration: f64,
    /// QuarterCar's `kpi_start_time`: the start transient is left out of the KPIs, s.
    pub kpi_start_time: f64,
    /// The step at which Road's outputs are passed to QuarterCar, s.
    pub communication_step: f64,
    /// ISO 8608 classes by letter, "A" to "H".
    pub road_classes: Vec<String>,
    /// Vehicle speeds, m/s.
    pub speeds: Vec<f64>,
    /// Road seeds: each a different profile of the same spectrum.
    pub seeds: Vec<i64>,
    pub controllers: Vec<Controller>,
    /// QuarterCar outputs read at the end of each run (the CSV's KPI columns).
    #[serde(default = "default_kpis")]
    pub kpis: Vec<String>,
    /// Road parameters for every run (other than road_class, speed and seed).
    #[serde(default)]
    pub road: BTreeMap<String, Value>,
    /// QuarterCar parameters for every run (a controller's own override these).
    #[serde(default)]
    pub quarter_car: BTreeMap<String, Value>,
}

fn default_kpis() -> Vec<String> {
    DEFAULT_KPIS.iter().map(|s| s.to_string()).collect()
}

/// One run of a study: indices into its lists.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunPoint {
    pub road_class: usize,
    pub speed: usize,
    pub controller: usize,
    pub seed: usize,
}

impl Study {
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn parse(text: &str) -> Result<Self, String> {
        let study: Study = toml::from_str(text).map_err(|e| e.to_string())?;
        study.check()?;
        Ok(study)
    }

    /// Road's `road_class` of the class at `index` (checked by `parse`).
    pub fn road_class_number(&self, index: usize) -> i32 {
        class_number(&self.road_classes[index]).expect("checked when the study was read")
    }

    /// Every combination, road class outermost and seed innermost: the order
    /// of the CSV's rows, whatever order the runs finish in.
    pub fn runs(&self) -> Vec<RunPoint> {
        let mut runs = Vec::new();
        for road_class in 0..self.road_classes.len() {
            for speed in 0..self.speeds.len() {
                for controller in 0..self.controllers.len() {
                    for seed in 0..self.seeds.len() {
                        runs.push(RunPoint {
                            road_class,
                            speed,
                            controller,
                            seed,
                        });
                    }
                }
            }
        }
        runs
    }

    /// The number of communication steps of a run.
    pub fn steps(&self) -> usize {
        (self.duration / self.communication_step).round() as usize
    }

    fn check(&self) -> Result<(), String> {
        let positive = |key: &str, x: f64| {
            if x > 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(format!("{key} = {x}: must be a finite number > 0"))
            }
        };
        positive("duration", self.duration)?;
        positive("communication_step", self.communication_step)?;
        let steps = self.duration / self.communication_step;
        if (steps - steps.round()).abs() > 1e-9 * steps {
            return Err(format!(
                "duration = {} s is not a whole number of communication_step = {} s",
                self.duration, self.communication_step
            ));
        }
        if !(self.kpi_start_time >= 0.0 && self.kpi_start_time < self.duration) {
            return Err(format!(
                "kpi_start_time = {} s: must lie in [0, duration = {} s)",
                self.kpi_start_time, self.duration
            ));
        }
        non_empty("road_classes", self.road_classes.len())?;
        non_empty("speeds", self.speeds.len())?;
        non_empty("seeds", self.seeds.len())?;
        non_empty("controllers", self.controllers.len())?;
        non_empty("kpis", self.kpis.len())?;
        for class in &self.road_classes {
            class_number(class).ok_or_else(|| {
                format!("road_classes: \"{class}\" is not an ISO 8608 class (\"A\" to \"H\")")
            })?;
        }
        for &speed in &self.speeds {
            if !(speed > 0.0 && speed.is_finite()) {
                return Err(format!("speeds: {speed} m/s must be a finite number > 0"));
            }
        }
        if self.speeds.windows(2).any(|w| w[1] <= w[0]) {
            return Err("speeds: must increase (the plots draw lines through them)".into());
        }
        for &seed in &self.seeds {
            i32::try_from(seed)
                .map_err(|_| format!("seeds: {seed} does not fit Road's 32-bit Integer"))?;
        }
        for c in &self.controllers {
            i32::try_from(c.control).map_err(|_| {
                format!(
                    "controllers: \"{}\": control = {} does not fit a 32-bit Integer",
                    c.name, c.control
                )
            })?;
            if c.parameters.contains_key("control") {
                return Err(format!(
                    "controllers: \"{}\": give control as its own key, not in parameters",
                    c.name
                ));
            }
        }
        unique("road_classes", self.road_classes.iter())?;
        unique("controllers", self.controllers.iter().map(|c| &c.name))?;
        unique("kpis", self.kpis.iter())?;
        unique("seeds", self.seeds.iter())?;
        for (key, owned) in [
            ("road_class", "road_classes"),
            ("speed", "speeds"),
            ("seed", "seeds"),
        ] {
            if self.road.contains_key(key) {
                return Err(format!("road: {key} is set by the study's {owned}"));
            }
        }
        for key in ["control", "kpi_start_time"] {
            if self.quarter_car.contains_key(key) {
                return Err(format!("quarter_car: {key} is set by the study itself"));
            }
        }
        Ok(())
    }
}

fn class_number(letter: &str) -> Option<i32> {
    let mut chars = letter.chars();
    let c = chars.next()?;
    if chars.next().is_some() {
        return None;
    }
    CLASS_LETTERS
        .iter()
        .position(|&l| l == c)
        .map(|k| k as i32 + 1)
}

fn non_empty(key: &str, n: usize) -> Result<(), String> {
    if n == 0 {
        Err(format!("{key}: the list is empty"))
    } else {
        Ok(())
    }
}

fn unique<T: std::fmt::Debug + PartialEq>(
    key: &str,
    items: impl Iterator<Item = T>,
) -> Result<(), String> {
    let items: Vec<T> = items.collect();
    for (k, a) in items.iter().enumerate() {
        if items[..k].contains(a) {
            return Err(format!("{key}: {a:?} appears twice"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = r#"
        duration = 2.0
        kpi_start_time = 0.5
        communication_step = 1e-3
        road_classes = ["C", "D"]
        speeds = [10.0, 20.0, 30.0]
        seeds = [1, 2]
        controllers = [
            { name = "passive", control = 0 },
            { name = "skyhook", control = 1, parameters = { k_sky = 7.0 } },
        ]
    "#;

    #[test]
    fn every_combination_is_a_run_seed_innermost() {
        let study = Study::parse(SMALL).unwrap();
        let runs = study.runs();
        assert_eq!(runs.len(), 2 * 3 * 2 * 2);
        assert_eq!(runs[1].seed, 1);
        assert_eq!(runs[2].controller, 1);
        assert_eq!(runs.last().unwrap().road_class, 1);
        assert_eq!(study.road_class_number(1), 4);
        assert_eq!(study.steps(), 2000);
        assert_eq!(study.kpis, DEFAULT_KPIS);
        assert_eq!(study.controllers[1].parameters["k_sky"], Value::Real(7.0));
    }

    #[test]
    fn the_default_study_reads() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(crate::ride::DEFAULT_STUDY);
        let study = Study::read(&path).unwrap();
        assert_eq!(study.runs().len(), 3 * 5 * 5 * 2);
        assert_eq!(study.kpis, DEFAULT_KPIS);
        let controls: Vec<i64> = study.controllers.iter().map(|c| c.control).collect();
        assert_eq!(controls, [0, 1, 2, 3, 4]);
    }

    fn error_of(edit: (&str, &str)) -> String {
        assert!(SMALL.contains(edit.0), "{}", edit.0);
        Study::parse(&SMALL.replace(edit.0, edit.1)).unwrap_err()
    }

    #[test]
    fn bad_studies_are_refused_naming_the_key() {
        for (edit, key) in [
            (("duration = 2.0", "duration = -2.0"), "duration"),
            (
                ("duration = 2.0", "duration = 2.0005"),
                "communication_step",
            ),
            (
                ("kpi_start_time = 0.5", "kpi_start_time = 2.0"),
                "kpi_start_time",
            ),
            (("[\"C\", \"D\"]", "[\"C\", \"J\"]"), "road_classes"),
            (("[\"C\", \"D\"]", "[]"), "road_classes"),
            (("[10.0, 20.0, 30.0]", "[10.0, 0.0]"), "speeds"),
            (("[10.0, 20.0, 30.0]", "[20.0, 10.0]"), "speeds"),
            (("seeds = [1, 2]", "seeds = [1, 1]"), "seeds"),
            (("seeds = [1, 2]", "seeds = [1, 4294967296]"), "seeds"),
            (("seeds = [1, 2]", "seeds = [1, 2]\nspeed = 3.0"), "speed"),
            (("name = \"skyhook\"", "name = \"passive\""), "controllers"),
            (("control = 1,", "contrl = 1,"), "contrl"),
            (("duration = 2.0", "duration = \"long\""), "duration"),
            (("duration = 2.0", ""), "duration"),
        ] {
            let error = error_of(edit);
            assert!(error.contains(key), "{edit:?}: {error}");
        }
    }

    #[test]
    fn values_keep_their_toml_types() {
        let study = Study::parse(&SMALL.replace(
            "seeds = [1, 2]",
            "seeds = [1, 2]\nquarter_car = { kpis = true, i_max = 2, tolerance = 1e-7 }",
        ))
        .unwrap();
        assert_eq!(study.quarter_car["kpis"], Value::Boolean(true));
        assert_eq!(study.quarter_car["i_max"], Value::Integer(2));
        assert_eq!(study.quarter_car["tolerance"], Value::Real(1e-7));
    }
}
