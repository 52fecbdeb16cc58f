//! What the fit reports: the console table, `fitted_parameters.toml` and the
//! measured and fitted force as CSV.

use super::data::{Measurements, Stroke};
use super::optimiser::Outcome;
use super::parameters::{SPECS, unit};
use super::statistics::{LEVEL, Statistics};
use std::fmt::Write as _;
use std::path::Path;

pub const TOML_FILE: &str = "fitted_parameters.toml";
pub const FORCE_FILE: &str = "fitted_force.csv";

/// Everything one fit produced.
pub struct Fit<'a> {
    pub source: &'a Path,
    pub data: &'a Measurements,
    pub outcome: &'a Outcome,
    pub statistics: &'a Statistics,
    /// Wall time of reading, minimising and the statistics.
    pub seconds: f64,
}

impl Fit<'_> {
    /// The source's file name, as the FMUs' documentation names it.
    pub fn source_name(&self) -> String {
        self.source.file_name().map_or_else(
            || self.source.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// Where free parameter `k` (index into `SPECS`) is in the statistics.
    fn free_position(&self, k: usize) -> Option<usize> {
        self.statistics.free.iter().position(|&f| f == k)
    }
}

/// A float as TOML writes it (Rust's shortest representation that reads back
/// to the same bits).
fn float(x: f64) -> String {
    let s = format!("{x:?}");
    if s == "NaN" {
        "nan".into()
    } else if s == "inf" {
        "inf".into()
    } else if s == "-inf" {
        "-inf".into()
    } else {
        s
    }
}

fn quoted(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

pub fn text(fit: &Fit) -> String {
    let s = fit.statistics;
    let mut out = String::new();
    let o = fit.outcome;
    writeln!(
        out,
        "minimisation: {} after {} model runs over the data; rms error {:.3} N at the start, {:.3} N fitted; {:.2} s",
        o.termination, o.evaluations, o.start_rms, s.rms, fit.seconds
    )
    .unwrap();
    writeln!(
        out,
        "noise estimate sigma = sqrt(SSR / (n - p)) = {:.4} N with n - p = {}; intervals at {:.0} % (t = {:.4}) from the Jacobian at the optimum",
        s.sigma,
        s.degrees_of_freedom,
        100.0 * LEVEL,
        s.t
    )
    .unwrap();
    writeln!(
        out,
        "{:<5} {:>14} {:>12} {:>29}  unit",
        "", "value", "std. error", "interval"
    )
    .unwrap();
    for (k, spec) in SPECS.iter().enumerate() {
        let value = (spec.get)(&o.parameters);
        match fit.free_position(k) {
            Some(j) => writeln!(
                out,
                "{:<5} {:>14.6e} {:>12.3e} [{:>13.6e}, {:>13.6e}]  {}",
                spec.name,
                value,
                s.standard_errors[j],
                s.intervals[j].0,
                s.intervals[j].1,
                unit(spec.name)
            ),
            None => writeln!(
                out,
                "{:<5} {:>14.6e} {:>12} {:>29}  {}",
                spec.name,
                value,
                "fixed",
                "",
                unit(spec.name)
            ),
        }
        .unwrap();
    }
    writeln!(out, "correlations of the free parameters:").unwrap();
    let names: Vec<&str> = s.free.iter().map(|&k| SPECS[k].name).collect();
    write!(out, "{:<5}", "").unwrap();
    for name in &names {
        write!(out, "{name:>6}").unwrap();
    }
    writeln!(out).unwrap();
    for (name, row) in names.iter().zip(&s.correlation) {
        write!(out, "{name:<5}").unwrap();
        for c in row {
            write!(out, "{c:>6.2}").unwrap();
        }
        writeln!(out).unwrap();
    }
    let width = s
        .tests
        .iter()
        .map(|t| t.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    writeln!(
        out,
        "{:<width$} {:>8} {:>10} {:>8} {:>10} {:>8} {:>11}",
        "test", "samples", "rms (N)", "rms %", "peak (N)", "peak %", "max |f| (N)"
    )
    .unwrap();
    for t in &s.tests {
        writeln!(
            out,
            "{:<width$} {:>8} {:>10.3} {:>8.2} {:>10.3} {:>8.2} {:>11.1}",
            t.name,
            t.samples,
            t.rms,
            t.rms_percent(),
            t.peak,
            t.peak_percent(),
            t.peak_force
        )
        .unwrap();
    }
    writeln!(out, "(percentages of each test's largest measured |f|)").unwrap();
    if let Some(why) = &s.unidentified {
        writeln!(out, "not identifiable: {why}").unwrap();
    }
    if !s.poorly_determined.is_empty() {
        writeln!(out, "warning: {}", poorly_determined(s)).unwrap();
    }
    out
}

/// The warning on the parameters the data hardly determine.
pub fn poorly_determined(s: &Statistics) -> String {
    let names: Vec<&str> = s.poorly_determined.iter().map(|&k| SPECS[k].name).collect();
    format!(
        "the data determine {} no better than to their own size (standard error above |value|): their values are one point of a range that fits as well; fix them (--fix) or add tests that vary what they describe",
        names.join(", ")
    )
}

pub fn toml(fit: &Fit) -> String {
    let s = fit.statistics;
    let o = fit.outcome;
    let mut out = String::new();
    writeln!(out, "# Damper parameters of eqs. 1-5 fitted by `cargo fmu fit` (README, \"Fitting your damper\").").unwrap();
    writeln!(
        out,
        "# [parameters] can be set as start values of MRDamper.fmu and QuarterCar.fmu.\n"
    )
    .unwrap();
    writeln!(out, "[parameters]").unwrap();
    for spec in &SPECS {
        writeln!(out, "{} = {}", spec.name, float((spec.get)(&o.parameters))).unwrap();
    }
    writeln!(out, "\n[fit]").unwrap();
    writeln!(out, "data = {}", quoted(&fit.source.display().to_string())).unwrap();
    let stroke = match fit.data.stroke {
        Stroke::Velocity => "v",
        Stroke::Displacement => "x, differentiated",
    };
    writeln!(out, "stroke = {}", quoted(stroke)).unwrap();
    writeln!(out, "samples = {}", fit.data.samples()).unwrap();
    let names = |ks: &[usize]| {
        ks.iter()
            .map(|&k| quoted(SPECS[k].name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(out, "free = [{}]", names(&s.free)).unwrap();
    let fixed: Vec<usize> = (0..SPECS.len()).filter(|k| !s.free.contains(k)).collect();
    writeln!(out, "fixed = [{}]", names(&fixed)).unwrap();
    writeln!(out, "termination = {}", quoted(&o.termination)).unwrap();
    writeln!(out, "converged = {}", o.converged).unwrap();
    writeln!(out, "model_runs = {}", o.evaluations).unwrap();
    writeln!(out, "seconds = {}", float(fit.seconds)).unwrap();
    writeln!(out, "rms_error_N = {}", float(s.rms)).unwrap();
    writeln!(
        out,
        "# sqrt(SSR / (n - p)): the estimate of the force noise"
    )
    .unwrap();
    writeln!(out, "sigma_N = {}", float(s.sigma)).unwrap();
    writeln!(out, "degrees_of_freedom = {}", s.degrees_of_freedom).unwrap();
    writeln!(out, "confidence_level = {}", float(LEVEL)).unwrap();
    writeln!(out, "t_quantile = {}", float(s.t)).unwrap();
    if let Some(why) = &s.unidentified {
        writeln!(out, "unidentified = {}", quoted(why)).unwrap();
    }
    writeln!(out, "poorly_determined = [{}]", names(&s.poorly_determined)).unwrap();
    writeln!(
        out,
        "\n# value -+ t standard_error, from the Jacobian at the optimum"
    )
    .unwrap();
    writeln!(out, "[standard_error]").unwrap();
    for (&k, se) in s.free.iter().zip(&s.standard_errors) {
        writeln!(out, "{} = {}", SPECS[k].name, float(*se)).unwrap();
    }
    writeln!(out, "\n[interval]").unwrap();
    for (&k, (lo, hi)) in s.free.iter().zip(&s.intervals) {
        writeln!(out, "{} = [{}, {}]", SPECS[k].name, float(*lo), float(*hi)).unwrap();
    }
    writeln!(out, "\n# rows and columns in the order of fit.free").unwrap();
    writeln!(out, "[correlation]").unwrap();
    let rows: Vec<String> = s
        .correlation
        .iter()
        .map(|row| {
            format!(
                "  [{}]",
                row.iter().map(|c| float(*c)).collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    writeln!(out, "matrix = [\n{},\n]", rows.join(",\n")).unwrap();
    for (t, test) in s.tests.iter().zip(&fit.data.tests) {
        writeln!(out, "\n[tests.{}]", quoted(&t.name)).unwrap();
        writeln!(out, "samples = {}", t.samples).unwrap();
        writeln!(out, "first_line = {}", test.lines[0]).unwrap();
        writeln!(
            out,
            "# MRDamper's x_start the fit used for this test (the centre of its stroke)"
        )
        .unwrap();
        writeln!(out, "x_start = {}", float(test.x_start)).unwrap();
        writeln!(out, "rms_error_N = {}", float(t.rms)).unwrap();
        writeln!(out, "peak_error_N = {}", float(t.peak)).unwrap();
        writeln!(out, "# percentages of the test's largest measured |f|").unwrap();
        writeln!(out, "largest_force_N = {}", float(t.peak_force)).unwrap();
        writeln!(out, "rms_error_percent = {}", float(t.rms_percent())).unwrap();
        writeln!(out, "peak_error_percent = {}", float(t.peak_percent())).unwrap();
    }
    out
}

/// Every sample with the velocity and current the model saw, the measured and
/// the fitted force (shortest exact decimal forms; test labels quoted as CSV
/// needs).
pub fn force_csv(data: &Measurements, fitted: &[f64]) -> String {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut rows = vec![["test", "time", "v", "i", "f_measured", "f_fitted"].map(String::from)];
    let mut k = 0;
    for test in &data.tests {
        for j in 0..test.time.len() {
            let number = |x: f64| format!("{x:?}");
            rows.push([
                test.name.clone(),
                number(test.time[j]),
                number(test.velocity[j]),
                number(test.current[j]),
                number(test.force[j]),
                number(fitted[k]),
            ]);
            k += 1;
        }
    }
    for row in rows {
        writer.write_record(&row).expect("writing to memory");
    }
    String::from_utf8(writer.into_inner().expect("writing to memory")).expect("UTF-8 in, UTF-8 out")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_force_csv_reads_back_with_its_labels_and_values() {
        let data = super::super::data::parse(
            "test,time,v,i,f\n\"a, b\",0,0.1,0.5,1\n\"a, b\",1,0.2,0.5,2\n\"a, b\",2,0.3,0.5,3\n"
                .as_bytes(),
        )
        .unwrap();
        let text = force_csv(&data, &[0.1 + 0.2, 1.0, 2.0]);
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(&rows[0][0], "a, b");
        assert_eq!(rows[0][5].parse::<f64>().unwrap(), 0.1 + 0.2);
    }

    #[test]
    fn floats_are_valid_toml_and_read_back_exactly() {
        for x in [1300.0, 0.095, -0.08, 1e-300, 6.02e23, 0.1 + 0.2] {
            let table: toml::Table = toml::from_str(&format!("x = {}", float(x))).unwrap();
            assert_eq!(table["x"].as_float(), Some(x));
        }
    }
}
