//! The measurements `cargo fmu fit` reads: a CSV of one or more tests, each a
//! time series of stroke (`v`, or `x` to differentiate), current `i` and force
//! `f`, checked row by row so that bad data is refused with the line it is on.

use mr_suspension::models::mr_damper::VARIABLES;
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// One test: a contiguous run of rows with the same `test` label.
#[derive(Clone, Debug)]
pub struct Test {
    pub name: String,
    /// The file's line of each sample (the header is line 1).
    pub lines: Vec<usize>,
    pub time: Vec<f64>,
    /// Relative velocity, m/s, compression positive: the column `v`, or the
    /// derivative of `x`.
    pub velocity: Vec<f64>,
    pub current: Vec<f64>,
    pub force: Vec<f64>,
    /// MRDamper's `x_start` for this test: the displacement at its first sample
    /// from the centre of its stroke, midway between the stroke's extremes
    /// (eq. 6 needs `x` about the centre).
    pub x_start: f64,
}

/// Which column gave the stroke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    Velocity,
    Displacement,
}

#[derive(Clone, Debug)]
pub struct Measurements {
    pub tests: Vec<Test>,
    pub stroke: Stroke,
}

impl Measurements {
    pub fn samples(&self) -> usize {
        self.tests.iter().map(|t| t.time.len()).sum()
    }
}

/// The columns, as the README's "Fitting your damper" names them.
pub const FORMAT: &str = "columns time (s), v (m/s, compression positive) or x (m), i (A), f (N, compression positive), and test (a label; optional for one test)";

/// Fewest samples in a test: the stroke reconstruction needs a step, and the
/// centring and the derivative of `x` need three points.
const MIN_SAMPLES: usize = 3;

pub fn read(path: &Path) -> Result<Measurements, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(file).map_err(|e| format!("{}: {e}", path.display()))
}

/// MRDamper's declared range of the current (its variable `i`).
fn current_range() -> (f64, f64) {
    VARIABLES
        .iter()
        .find(|v| v.name == "i")
        .map(|v| (v.min, v.max))
        .expect("MRDamper declares the current i")
}

struct Columns {
    time: usize,
    velocity: Option<usize>,
    displacement: Option<usize>,
    current: usize,
    force: usize,
    test: Option<usize>,
}

fn columns(header: &csv::StringRecord) -> Result<Columns, String> {
    let index: HashMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(k, name)| (name.trim(), k))
        .collect();
    let have = header
        .iter()
        .map(|h| h.trim())
        .collect::<Vec<_>>()
        .join(", ");
    let required = |name: &str| {
        index.get(name).copied().ok_or_else(|| {
            format!("line 1: no column `{name}` (the header has {have}; expected {FORMAT})")
        })
    };
    let columns = Columns {
        time: required("time")?,
        velocity: index.get("v").copied(),
        displacement: index.get("x").copied(),
        current: required("i")?,
        force: required("f")?,
        test: index.get("test").copied(),
    };
    if columns.velocity.is_none() && columns.displacement.is_none() {
        return Err(format!(
            "line 1: no column `v` or `x` (the header has {have}; expected {FORMAT})"
        ));
    }
    Ok(columns)
}

fn number(
    record: &csv::StringRecord,
    column: usize,
    name: &str,
    line: usize,
) -> Result<f64, String> {
    let text = record.get(column).map(str::trim).unwrap_or("");
    let value: f64 = text
        .parse()
        .map_err(|_| format!("line {line}, column {name}: `{text}` is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!(
            "line {line}, column {name}: `{text}` is not a finite number"
        ))
    }
}

/// Reads the CSV from `input`; errors name the line (the header is line 1).
pub fn parse(input: impl Read) -> Result<Measurements, String> {
    let mut reader = csv::ReaderBuilder::new().flexible(false).from_reader(input);
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let columns = columns(&header)?;
    let stroke = if columns.velocity.is_some() {
        Stroke::Velocity
    } else {
        Stroke::Displacement
    };
    let stroke_column = columns.velocity.or(columns.displacement).unwrap_or(0);
    let stroke_name = if stroke == Stroke::Velocity { "v" } else { "x" };
    let (i_min, i_max) = current_range();
    let mut tests: Vec<Test> = Vec::new();
    let mut stroke_values: Vec<Vec<f64>> = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = record.map_err(|e| format!("line {line}: {e}"))?;
        let name = columns
            .test
            .map_or("1", |c| record.get(c).map(str::trim).unwrap_or(""));
        if name.is_empty() {
            return Err(format!("line {line}, column test: empty test label"));
        }
        let time = number(&record, columns.time, "time", line)?;
        let stroke_value = number(&record, stroke_column, stroke_name, line)?;
        let current = number(&record, columns.current, "i", line)?;
        let force = number(&record, columns.force, "f", line)?;
        if !(i_min..=i_max).contains(&current) {
            return Err(format!(
                "line {line}: current i = {current} A is outside MRDamper's range {i_min} to {i_max} A"
            ));
        }
        let continues = tests.last().is_some_and(|t| t.name == name);
        if !continues {
            if let Some(earlier) = tests.iter().find(|t| t.name == name) {
                return Err(format!(
                    "line {line}: test `{name}` continues after other tests (it began on line {}); each test's rows must be together",
                    earlier.lines[0]
                ));
            }
            tests.push(Test {
                name: name.to_string(),
                lines: Vec::new(),
                time: Vec::new(),
                velocity: Vec::new(),
                current: Vec::new(),
                force: Vec::new(),
                x_start: 0.0,
            });
            stroke_values.push(Vec::new());
        }
        let test = tests.last_mut().expect("pushed above");
        if let (Some(&before), Some(&before_line)) = (test.time.last(), test.lines.last()) {
            if time <= before {
                return Err(format!(
                    "line {line}: time {time} s is not after {before} s on line {before_line}; times within test `{name}` must increase"
                ));
            }
        }
        test.lines.push(line);
        test.time.push(time);
        test.current.push(current);
        test.force.push(force);
        stroke_values
            .last_mut()
            .expect("pushed above")
            .push(stroke_value);
    }
    if tests.is_empty() {
        return Err("no data rows".into());
    }
    for (test, values) in tests.iter_mut().zip(stroke_values) {
        if test.time.len() < MIN_SAMPLES {
            return Err(format!(
                "line {}: test `{}` has {} samples; a test needs at least {MIN_SAMPLES}",
                test.lines[0],
                test.name,
                test.time.len()
            ));
        }
        match stroke {
            Stroke::Velocity => {
                test.x_start = centring_start(&test.time, &values);
                test.velocity = values;
            }
            Stroke::Displacement => {
                test.x_start = values[0] - midrange(&values);
                test.velocity = derivative(&test.time, &values);
            }
        }
    }
    Ok(Measurements { tests, stroke })
}

/// The midpoint between the extremes of `x`.
fn midrange(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    0.5 * (lo + hi)
}

/// `x_start` for a stroke given by `v` alone: minus the centre of the stroke
/// integrated from 0 by the trapezoid rule (as the FMU integrates it), the
/// centre being midway between its extremes. For a rig's sine stroke of a
/// cycle or more that is the centre of the oscillation whatever fraction of a
/// cycle the test ends on; the mean of the stroke, which MRDamper's
/// documentation gives for strokes of whole cycles, would lie 0.21 A off it
/// after one and a half cycles from mid-stroke.
fn centring_start(time: &[f64], velocity: &[f64]) -> f64 {
    let mut stroke = vec![0.0; time.len()];
    for k in 1..time.len() {
        stroke[k] = stroke[k - 1] + 0.5 * (time[k] - time[k - 1]) * (velocity[k] + velocity[k - 1]);
    }
    -midrange(&stroke)
}

/// `dx/dt` at each sample: the second-order difference of three neighbours
/// (for uneven steps too), one-sided at the ends.
fn derivative(time: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|k| {
            if k == 0 {
                (x[1] - x[0]) / (time[1] - time[0])
            } else if k == n - 1 {
                (x[n - 1] - x[n - 2]) / (time[n - 1] - time[n - 2])
            } else {
                let (h0, h1) = (time[k] - time[k - 1], time[k + 1] - time[k]);
                ((x[k + 1] - x[k]) * h0 / h1 + (x[k] - x[k - 1]) * h1 / h0) / (h0 + h1)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(csv: &str) -> String {
        parse(csv.as_bytes()).unwrap_err()
    }

    const GOOD: &str = "test,time,v,i,f\na,0.0,0.1,0.5,10\na,0.001,0.2,0.5,20\na,0.002,0.1,0.5,5\nb,0.0,0.0,1.0,0\nb,0.5,1.0,1.0,1\nb,1.0,0.0,1.0,2\n";

    #[test]
    fn tests_are_read_in_order_with_their_lines() {
        let m = parse(GOOD.as_bytes()).unwrap();
        assert_eq!(m.stroke, Stroke::Velocity);
        assert_eq!(m.tests.len(), 2);
        assert_eq!(m.tests[1].name, "b");
        assert_eq!(m.tests[1].lines, [5, 6, 7]);
        assert_eq!(m.tests[1].force, [0.0, 1.0, 2.0]);
        // Stroke of b from 0: 0, 0.25, 0.5; minus its centre.
        assert_eq!(m.tests[1].x_start, -0.25);
    }

    #[test]
    fn a_nan_names_its_line_and_column() {
        let e = error(&GOOD.replace("a,0.001,0.2,0.5,20", "a,0.001,0.2,0.5,NaN"));
        assert!(
            e.contains("line 3, column f") && e.contains("not a finite"),
            "{e}"
        );
    }

    #[test]
    fn unsorted_time_names_both_lines() {
        let e = error(&GOOD.replace("b,0.5,", "b,-0.5,"));
        assert!(
            e.contains("line 6: time -0.5") && e.contains("line 5"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_column_is_named() {
        let e = error("test,time,v,f\na,0,0,0\n");
        assert!(e.contains("line 1: no column `i`"), "{e}");
        let e = error("test,time,i,f\na,0,0,0\n");
        assert!(e.contains("no column `v` or `x`"), "{e}");
    }

    #[test]
    fn a_current_outside_the_declared_range_names_its_line() {
        let e = error(&GOOD.replace("b,0.5,1.0,1.0,1", "b,0.5,1.0,2.5,1"));
        assert!(
            e.contains("line 6: current i = 2.5 A is outside") && e.contains("0 to 2 A"),
            "{e}"
        );
        let e = error(&GOOD.replace("a,0.0,0.1,0.5,10", "a,0.0,0.1,-0.1,10"));
        assert!(e.contains("line 2: current i = -0.1 A"), "{e}");
    }

    #[test]
    fn split_tests_short_tests_and_text_are_refused() {
        let e = error(&format!("{GOOD}a,3.0,0,0,0\n"));
        assert!(
            e.contains("line 8: test `a` continues") && e.contains("line 2"),
            "{e}"
        );
        let e = error("test,time,v,i,f\na,0,0,0,0\na,1,0,0,0\n");
        assert!(e.contains("line 2: test `a` has 2 samples"), "{e}");
        let e = error(&GOOD.replace("0.002", "soon"));
        assert!(
            e.contains("line 4, column time: `soon` is not a number"),
            "{e}"
        );
        let e = error("test,time,v,i,f\na,0,0,0\n");
        assert!(e.contains("line 2"), "{e}");
    }

    #[test]
    fn a_sine_stroke_ending_mid_cycle_is_centred_on_its_oscillation() {
        // 1.5 cycles of x = A sin(w t) from mid-stroke: the centre is x = 0,
        // where the stroke starts, while the stroke's mean lies 2 A / (3 pi) up.
        let (amplitude, w, h) = (6.25e-3, std::f64::consts::TAU * 5.0, 5e-4);
        let time: Vec<f64> = (0..600).map(|k| k as f64 * h).collect();
        let v: Vec<f64> = time.iter().map(|t| amplitude * w * (w * t).cos()).collect();
        assert!(centring_start(&time, &v).abs() < 1e-3 * amplitude);
    }

    #[test]
    fn a_displacement_is_differentiated_and_centred() {
        // x = t^2 on an uneven grid: the three-point difference is exact.
        let t = [0.0, 0.1, 0.3, 0.4];
        let rows: String = t.iter().map(|t| format!("{t},{},0.5,0\n", t * t)).collect();
        let m = parse(format!("time,x,i,f\n{rows}").as_bytes()).unwrap();
        assert_eq!(m.stroke, Stroke::Displacement);
        let v = &m.tests[0].velocity;
        for (k, tk) in [0.1, 0.3].iter().enumerate() {
            assert!((v[k + 1] - 2.0 * tk).abs() < 1e-12, "{v:?}");
        }
        // Extremes 0 and 0.16: the first sample is 0.08 below the centre.
        assert!((m.tests[0].x_start + 0.08).abs() < 1e-15);
    }
}
