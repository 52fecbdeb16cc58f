//! The TOML form of a model's interface declaration (`modelDescription/*.toml`)
//! and the checks that make it a legal FMI 2.0 interface before anything is
//! generated from it.

use serde::Deserialize;
use std::collections::{BTreeMap, HashSet};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Declaration {
    pub model_name: String,
    pub model_identifier: String,
    pub rust_module: String,
    pub description: String,
    pub capabilities: Capabilities,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<Variable>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capabilities {
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    #[serde(default)]
    pub tolerance: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

#[derive(Debug, Deserialize, Clone, PartialEq)]
#[serde(untagged)]
pub enum Start {
    Boolean(bool),
    Integer(i64),
    Real(f64),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: VariableType,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    #[serde(default)]
    pub initial: Option<Initial>,
    #[serde(default)]
    pub start: Option<Start>,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    #[serde(default)]
    pub unit: Option<String>,
    #[serde(default)]
    pub display_unit: Option<String>,
    #[serde(default)]
    pub depends_on: Option<Vec<String>>,
    pub description: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitTable {
    pub units: Vec<Unit>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unit {
    pub name: String,
    pub base: BTreeMap<String, i32>,
    #[serde(default)]
    pub display: Vec<DisplayUnit>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    #[serde(default)]
    pub offset: f64,
}

impl Variable {
    /// The start value as a Real, for the kinds where that is meaningful.
    pub fn real_start(&self) -> Option<f64> {
        match self.start {
            Some(Start::Real(x)) => Some(x),
            Some(Start::Integer(n)) => Some(n as f64),
            _ => None,
        }
    }

    /// Computed by the model's `calculate` (part of the generated `Calculated`).
    pub fn is_calculated(&self) -> bool {
        matches!(
            self.causality,
            Causality::Output | Causality::Local | Causality::CalculatedParameter
        ) && self.variability != Variability::Constant
    }

    pub fn needs_start(&self) -> bool {
        self.causality == Causality::Input
            || matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx))
    }
}

const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

fn is_rust_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Rejects a declaration that would give an illegal or ambiguous FMU, with a
/// message that names the variable.
pub fn check(decl: &Declaration, units: &UnitTable) -> Result<(), String> {
    if !is_rust_identifier(&decl.model_identifier) || !is_rust_identifier(&decl.rust_module) {
        return Err("model_identifier and rust_module must be identifiers".into());
    }
    for unit in &units.units {
        if let Some(bad) = unit.base.keys().find(|k| !BASE_UNITS.contains(&k.as_str())) {
            return Err(format!("unit {}: unknown base unit {bad}", unit.name));
        }
    }
    let mut names = HashSet::new();
    let mut consts = HashSet::new();
    let mut references = HashSet::new();
    for v in &decl.variables {
        let what = |msg: &str| Err(format!("variable {}: {msg}", v.name));
        if !is_rust_identifier(&v.name) {
            return what("the name must be a Rust identifier (it names a field)");
        }
        if !names.insert(v.name.clone()) || !consts.insert(v.name.to_uppercase()) {
            return what("the name is not unique (case-insensitively)");
        }
        if !references.insert((v.kind as u8, v.value_reference)) {
            return what("the value reference is already used by a variable of the same type");
        }
        use Causality::*;
        use Variability::*;
        let legal = matches!(
            (v.causality, v.variability, v.initial),
            (Parameter, Fixed | Tunable, Some(Initial::Exact))
                | (
                    CalculatedParameter,
                    Fixed | Tunable,
                    Some(Initial::Calculated | Initial::Approx)
                )
                | (Input, Discrete | Continuous, None)
                | (Output, Constant, Some(Initial::Exact))
                | (Output, Discrete | Continuous, Some(_))
                | (Local, Constant, Some(Initial::Exact))
                | (
                    Local,
                    Fixed | Tunable,
                    Some(Initial::Calculated | Initial::Approx)
                )
                | (Local, Discrete | Continuous, Some(_))
        );
        if !legal {
            return what("illegal combination of causality, variability and initial");
        }
        if v.kind != VariableType::Real && v.variability == Continuous {
            return what("only Real variables may be continuous");
        }
        if v.needs_start() != v.start.is_some() {
            return what(
                "a start value is required exactly for inputs and initial = exact or approx",
            );
        }
        match (&v.start, v.kind) {
            (None, _)
            | (Some(Start::Boolean(_)), VariableType::Boolean)
            | (Some(Start::Integer(_)), VariableType::Integer)
            | (Some(Start::Real(_)), VariableType::Real) => {}
            _ => return what("the start value does not match the type"),
        }
        if v.kind == VariableType::Boolean && (v.min.is_some() || v.max.is_some()) {
            return what("a Boolean has no range");
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo > hi {
                return what("min > max");
            }
        }
        if let Some(start) = v.real_start() {
            // The runtime refuses non-finite Reals wherever they are set, so
            // it checks only the calculated ones after each calculation.
            if !start.is_finite() {
                return what("the start value must be finite");
            }
            if v.min.is_some_and(|lo| start < lo) || v.max.is_some_and(|hi| start > hi) {
                return what("the start value is outside [min, max]");
            }
        }
        if v.kind != VariableType::Real && (v.unit.is_some() || v.display_unit.is_some()) {
            return what("only Real variables carry units here");
        }
        if let Some(unit) = &v.unit {
            let Some(def) = units.units.iter().find(|u| &u.name == unit) else {
                return what("the unit is not in modelDescription/units.toml");
            };
            if let Some(display) = &v.display_unit {
                if !def.display.iter().any(|d| &d.name == display) {
                    return what("the display unit is not defined for its unit");
                }
            }
        } else if v.display_unit.is_some() {
            return what("a display unit needs a unit");
        }
        match (&v.depends_on, v.causality) {
            (None, Output) => {
                return what("an output must declare depends_on (inputs it depends on directly)");
            }
            (Some(_), c) if c != Output => return what("only outputs declare depends_on"),
            (Some(deps), _) => {
                for dep in deps {
                    let Some(input) = decl.variables.iter().find(|w| &w.name == dep) else {
                        return what("depends_on names an unknown variable");
                    };
                    if input.causality != Input {
                        return what("an output can depend directly only on inputs");
                    }
                }
            }
            (None, _) => {}
        }
    }
    let e = &decl.default_experiment;
    if !(e.start_time.is_finite() && e.stop_time > e.start_time && e.step_size > 0.0) {
        return Err("default_experiment must have start < stop and step_size > 0".into());
    }
    Ok(())
}
