//! The run `cargo fmu` makes of every registered FMU through its C API: the
//! default experiment with the inputs and parameters of the `[demo]` table of
//! the model's declaration, summarised in one line.

use crate::importer::OK;
use crate::run::{Unpacked, check, unpack};
use fmu_runtime::variables::{VariableInfo, VariableType};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// The `[demo]` table of a declaration.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Demo {
    /// What the run shows, in words, for the printed line.
    description: String,
    /// Parameter values different from the start values.
    #[serde(default)]
    parameters: BTreeMap<String, toml::Value>,
    /// Real inputs as functions of time.
    #[serde(default)]
    inputs: BTreeMap<String, Signal>,
    /// Outputs whose range over the last `window` seconds is reported.
    range: Vec<String>,
    /// Variables whose value at the end is reported.
    #[serde(default)]
    last: Vec<String>,
    /// Length of the reported window at the end of the run, s.
    window: f64,
}

/// `offset + amplitude sin(2 pi frequency t + phase)`, phase in degrees.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Signal {
    #[serde(default)]
    offset: f64,
    #[serde(default)]
    amplitude: f64,
    #[serde(default)]
    frequency: f64,
    #[serde(default)]
    phase: f64,
}

impl Signal {
    fn at(&self, t: f64) -> f64 {
        let phase = self.phase.to_radians();
        self.offset
            + self.amplitude * (2.0 * std::f64::consts::PI * self.frequency * t + phase).sin()
    }
}

fn demo_of(model_identifier: &str) -> Result<Demo, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("modelDescription")
        .join(format!("{model_identifier}.toml"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut table: toml::Table = text
        .parse()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let demo = table
        .remove("demo")
        .ok_or_else(|| format!("{}: no [demo] table", path.display()))?;
    demo.try_into()
        .map_err(|e| format!("{}: [demo]: {e}", path.display()))
}

fn variable<'a>(table: &'a [VariableInfo], name: &str) -> Result<&'a VariableInfo, String> {
    table
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("[demo] names {name}, which is not a variable"))
}

/// Runs the demonstration of the FMU at `fmu_path` and describes it in one line.
pub fn run(fmu_path: &Path) -> Result<String, String> {
    let fmu = unpack(fmu_path)?;
    let model = mr_suspension::models::MODELS
        .iter()
        .find(|m| m.info.model_identifier == fmu.model_identifier)
        .ok_or_else(|| format!("{} is not a model of this library", fmu.model_identifier))?;
    let demo = demo_of(&fmu.model_identifier)?;
    let started = Instant::now();
    let summary = simulate(&fmu, model.variables, &demo)?;
    Ok(format!(
        "{} s of {} in {} steps ({:.1} ms): {summary}",
        fmu.default_stop,
        demo.description,
        (fmu.default_stop / fmu.default_step).round(),
        started.elapsed().as_secs_f64() * 1e3
    ))
}

fn simulate(fmu: &Unpacked, table: &[VariableInfo], demo: &Demo) -> Result<String, String> {
    let mut s = fmu.instantiate(&fmu.model_identifier)?;
    for (name, value) in &demo.parameters {
        let v = variable(table, name)?;
        let status = match (v.kind, value) {
            (VariableType::Real, toml::Value::Float(x)) => s.set_real(&[v.value_reference], &[*x]),
            (VariableType::Integer, toml::Value::Integer(n)) => {
                let n = i32::try_from(*n).map_err(|_| format!("{name} = {n} is out of range"))?;
                s.set_integer(&[v.value_reference], &[n])
            }
            (VariableType::Boolean, toml::Value::Boolean(b)) => {
                s.set_boolean(&[v.value_reference], &[*b])
            }
            _ => return Err(format!("[demo] parameter {name}: wrong type of value")),
        };
        check(status, "fmi2Set", &s)?;
    }
    let inputs: Vec<(u32, &Signal)> = demo
        .inputs
        .iter()
        .map(|(name, signal)| Ok((variable(table, name)?.value_reference, signal)))
        .collect::<Result<_, String>>()?;
    let set_inputs = |s: &mut crate::importer::Instance, t: f64| -> i32 {
        for (vr, signal) in &inputs {
            let status = s.set_real(&[*vr], &[signal.at(t)]);
            if status != OK {
                return status;
            }
        }
        OK
    };
    let n = (fmu.default_stop / fmu.default_step).round() as usize;
    let h = fmu.default_step;
    check(
        s.setup_experiment(0.0, Some(n as f64 * h)),
        "fmi2SetupExperiment",
        &s,
    )?;
    check(
        s.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
        &s,
    )?;
    check(set_inputs(&mut s, 0.0), "fmi2SetReal", &s)?;
    check(
        s.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
        &s,
    )?;
    let ranged: Vec<&VariableInfo> = demo
        .range
        .iter()
        .map(|name| variable(table, name))
        .collect::<Result<_, _>>()?;
    let ranged_refs: Vec<u32> = ranged.iter().map(|v| v.value_reference).collect();
    let mut ranges = vec![(f64::INFINITY, f64::NEG_INFINITY); ranged.len()];
    let window_start = n as f64 * h - demo.window;
    for k in 0..=n {
        let t = k as f64 * h;
        check(set_inputs(&mut s, t), "fmi2SetReal", &s)?;
        if t >= window_start - 0.5 * h {
            let (status, y) = s.get_real(&ranged_refs);
            check(status, "fmi2GetReal", &s)?;
            for ((lo, hi), y) in ranges.iter_mut().zip(y) {
                *lo = lo.min(y);
                *hi = hi.max(y);
            }
        }
        if k < n {
            check(s.do_step(t, h), "fmi2DoStep", &s)?;
        }
    }
    let mut parts: Vec<String> = ranged
        .iter()
        .zip(&ranges)
        .map(|(v, (lo, hi))| {
            format!(
                "{} {} to {} {} over the last {} s",
                v.name,
                significant(*lo),
                significant(*hi),
                v.unit.unwrap_or(""),
                demo.window
            )
        })
        .collect();
    for name in &demo.last {
        let v = variable(table, name)?;
        let text = match v.kind {
            VariableType::Real => format!(
                "{} {}",
                significant(s.real(v.value_reference)),
                v.unit.unwrap_or("")
            ),
            VariableType::Integer => {
                let (status, n) = s.get_integer(&[v.value_reference]);
                check(status, "fmi2GetInteger", &s)?;
                n[0].to_string()
            }
            VariableType::Boolean => {
                let (status, b) = s.get_boolean(&[v.value_reference]);
                check(status, "fmi2GetBoolean", &s)?;
                b[0].to_string()
            }
        };
        parts.push(format!("{name} = {}", text.trim_end()));
    }
    check(s.terminate(), "fmi2Terminate", &s)?;
    Ok(parts.join(", "))
}

/// Four significant digits, without an exponent for everyday magnitudes.
fn significant(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}
