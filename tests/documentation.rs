//! Each FMU's documentation (documentation/index.html: the prose of
//! modelDescription/<Model>.html and the generated variable table) states each
//! fact once, or the same way where it states it twice:
//!
//! - every variable name the prose and the descriptions use exists in that model (or is one of
//!   the few equation symbols listed here, or an FMI name);
//! - the outputs the prose lists as direct feedthrough, with their inputs, are the
//!   ModelStructure's dependencies;
//! - every local variable is explained in the prose;
//! - a default the prose or the README states is the declared start value;
//! - the energy integrals are Simpson's rule, as the code computes them, and the tolerance's
//!   absolute floors are the solver's, in the table and in the Solver section.
//!
//! The `checker` module at the end feeds each check a wrong text, so that each is seen to fail.

use fmu_runtime::variables::{Causality, VariableInfo};
use mr_suspension::models::{mr_damper, quarter_car};
use mr_suspension::physics::quarter_car::index;
use std::collections::{BTreeMap, BTreeSet};

/// The source of the solver's absolute floors, per state of the quarter car.
const QUARTER_CAR_MODEL_SOURCE: &str = include_str!("../src/models/quarter_car/mod.rs");
/// The source of the energy ledger's quadrature.
const ENERGY_SOURCE: &str = include_str!("../src/models/quarter_car/energy.rs");
const README: &str = include_str!("../README.md");

/// Names of the FMI standard that the prose uses in `<code>`: functions and status values
/// (prefix `fmi2`), attributes of modelDescription.xml, and arguments of FMI functions.
const FMI_NAMES: &[&str] = &[
    "providesDirectionalDerivative",
    "maxOutputDerivativeOrder",
    "canInterpolateInputs",
    "startTime",
    "stopTime",
    "tolerance",
    "n",
];

/// Names of fmpy, the importer the documentation's examples use.
const IMPORTER_NAMES: &[&str] = &["simulate_fmu", "FMU2Slave"];

struct Documented {
    model: &'static str,
    html: &'static str,
    xml: &'static str,
    variables: &'static [VariableInfo],
    /// Symbols of the equations that are not variables of this model, each with what it is.
    symbols: &'static [(&'static str, &'static str)],
}

const DAMPER_SYMBOLS: &[(&str, &str)] = &[
    ("m", "a mass a master couples the damper to"),
    ("h", "a communication step, or the spacing of samples"),
    ("f_d", "the force offset of eq. 5"),
    ("v_d", "the velocity offset of eq. 5"),
    ("wc", "the filter's angular cut-off, 2 pi f_c"),
];

const CAR_SYMBOLS: &[(&str, &str)] = &[
    ("v", "the damper's relative velocity v_u - v_s"),
    ("x", "the damper's displacement x_u - x_s"),
    ("a", "the damper's relative acceleration a_u - a_s"),
    ("s", "the hysteresis branch's sign in eq. 2"),
    ("e", "a state error"),
    ("f_t", "the transition force of eq. 3"),
    ("f_d", "the force offset of eq. 5"),
    ("v_d", "the velocity offset of eq. 5"),
    ("wc", "the filter's angular cut-off, 2 pi f_c"),
    ("x_i", "the road displacement under the tire"),
    ("v_i", "the road velocity under the tire"),
    ("t_k", "a communication point"),
    ("a_r", "the road acceleration a step extrapolates with"),
];

fn documented() -> [Documented; 2] {
    [
        Documented {
            model: "MRDamper",
            html: mr_damper::DOCUMENTATION_HTML,
            xml: mr_damper::MODEL_DESCRIPTION_XML,
            variables: &mr_damper::VARIABLES,
            symbols: DAMPER_SYMBOLS,
        },
        Documented {
            model: "QuarterCar",
            html: quarter_car::DOCUMENTATION_HTML,
            xml: quarter_car::MODEL_DESCRIPTION_XML,
            variables: &quarter_car::VARIABLES,
            symbols: CAR_SYMBOLS,
        },
    ]
}

/// A row of the generated variable table.
#[derive(Debug)]
struct Row {
    name: String,
    start: String,
    unit: String,
    description: String,
}

const TABLE_HEADER: &str = "<table>\n<tr><th>name</th><th>causality</th>";

/// The prose before the generated variable table, and the table's rows.
fn split(html: &str) -> (&str, Vec<Row>) {
    let at = html
        .find(TABLE_HEADER)
        .expect("the documentation has the variable table");
    let rows = html[at..]
        .lines()
        .filter_map(|line| line.strip_prefix("<tr><td><code>"))
        .map(|line| {
            let cells: Vec<String> = line
                .trim_end_matches("</td></tr>")
                .split("</td><td>")
                .map(|c| unescape(c.trim_end_matches("</code>")))
                .collect();
            Row {
                name: cells[0].clone(),
                start: cells[5].clone(),
                unit: cells[7].clone(),
                description: cells[8].clone(),
            }
        })
        .collect();
    (&html[..at], rows)
}

fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The prose as text: tags dropped, entities resolved, whitespace runs made one space.
fn text(html: &str) -> String {
    let mut out = String::new();
    let mut in_tag = false;
    for c in html.chars() {
        match c {
            '<' => in_tag = true,
            '>' if in_tag => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    unescape(&out.split_whitespace().collect::<Vec<_>>().join(" "))
}

/// The contents of each `<code>...</code>`, entities resolved.
fn code_spans(html: &str) -> Vec<String> {
    html.split("<code>")
        .skip(1)
        .filter_map(|rest| rest.split_once("</code>").map(|(code, _)| unescape(code)))
        .collect()
}

fn is_identifier(word: &str) -> bool {
    word.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && word.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The names a code span states a fact of: all of it when it is one name, or the name it opens
/// with when a relation follows (`filter = false`, `a0 > 0`, `f_t ~ exp(a1 v_m)`).
fn named_in_code(code: &str) -> Option<&str> {
    let code = code.trim();
    if is_identifier(code) {
        return Some(code);
    }
    let (first, rest) = code.split_once(' ')?;
    let relation = rest.split(' ').next()?;
    (is_identifier(first) && ["=", ">", "<", ">=", "<=", "~"].contains(&relation)).then_some(first)
}

/// The names a description sets equal to something (`filter = true`, `x_i = A sin(...)`).
fn named_in_description(description: &str) -> Vec<&str> {
    let words: Vec<&str> = description.split(' ').collect();
    words
        .windows(2)
        .filter(|w| w[1] == "=")
        .map(|w| w[0].trim_start_matches('('))
        .filter(|w| is_identifier(w))
        .collect()
}

/// The log categories modelDescription.xml declares.
fn log_categories(xml: &str) -> BTreeSet<&str> {
    xml.split("<Category name=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .collect()
}

/// Names the documentation of `doc` uses that are neither its variables nor declared symbols,
/// FMI names, log categories or Boolean literals: `(where, name)`.
fn unknown_names(doc: &Documented, prose: &str, rows: &[Row]) -> Vec<(String, String)> {
    let variables: BTreeSet<&str> = doc.variables.iter().map(|v| v.name).collect();
    let categories = log_categories(doc.xml);
    let known = |name: &str| {
        variables.contains(name)
            || doc.symbols.iter().any(|(s, _)| *s == name)
            || name.starts_with("fmi2")
            || FMI_NAMES.contains(&name)
            || IMPORTER_NAMES.contains(&name)
            || categories.contains(name)
            || name == "true"
            || name == "false"
    };
    let mut unknown = Vec::new();
    for code in code_spans(prose) {
        if let Some(name) = named_in_code(&code).filter(|n| !known(n)) {
            unknown.push(("the prose".to_owned(), name.to_owned()));
        }
    }
    for row in rows {
        for name in named_in_description(&row.description) {
            if !known(name) {
                unknown.push((format!("the description of {}", row.name), name.to_owned()));
            }
        }
    }
    unknown
}

#[test]
fn every_name_the_documentation_uses_exists_in_its_model() {
    for doc in documented() {
        let (prose, rows) = split(doc.html);
        let unknown = unknown_names(&doc, prose, &rows);
        assert!(
            unknown.is_empty(),
            "{}: names that are no variable of the model (nor a symbol listed in \
             tests/documentation.rs): {unknown:?}",
            doc.model
        );
        let names: Vec<&str> = rows.iter().map(|r| r.name.as_str()).collect();
        let declared: Vec<&str> = doc.variables.iter().map(|v| v.name).collect();
        assert_eq!(
            names, declared,
            "{}: the table lists the declaration",
            doc.model
        );
        // The symbols stay few: each one listed is used.
        let used = |s: &str| {
            code_spans(prose).iter().any(|c| {
                c.split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                    .any(|w| w == s)
            }) || prose.contains(&format!("{s} ="))
                || rows
                    .iter()
                    .any(|r| named_in_description(&r.description).contains(&s))
        };
        for (symbol, meaning) in doc.symbols {
            assert!(
                used(symbol),
                "{}: the symbol {symbol} ({meaning}) is no longer used: remove it from the list",
                doc.model
            );
        }
    }
}

/// `output -> inputs` of the prose's `<ul id="direct-feedthrough">`, each item opening with
/// `<code>output</code>, ... (on <code>input</code> and <code>input</code>)`.
fn listed_feedthrough(prose: &str) -> Result<BTreeMap<String, BTreeSet<String>>, String> {
    let start = prose
        .find("<ul id=\"direct-feedthrough\">")
        .ok_or("no <ul id=\"direct-feedthrough\"> in the prose")?;
    let list = &prose[start..start + prose[start..].find("</ul>").ok_or("unclosed list")?];
    let mut listed = BTreeMap::new();
    for item in list.split("<li>").skip(1) {
        let (outputs, rest) = item
            .split_once(" (on ")
            .ok_or_else(|| format!("item without \"(on ...)\": {item}"))?;
        let inputs = rest.split_once(')').ok_or("unclosed \"(on\"")?.0;
        let inputs: BTreeSet<String> = code_spans(inputs).into_iter().collect();
        for output in code_spans(outputs) {
            listed.insert(output, inputs.clone());
        }
    }
    Ok(listed)
}

fn declared_feedthrough(variables: &[VariableInfo]) -> BTreeMap<String, BTreeSet<String>> {
    let name_of = |vr: u32| {
        variables
            .iter()
            .find(|v| v.causality == Causality::Input && v.value_reference == vr)
            .map(|v| v.name.to_owned())
            .expect("dependencies are inputs")
    };
    variables
        .iter()
        .filter(|v| v.causality == Causality::Output && !v.depends_on.is_empty())
        .map(|v| {
            let inputs = v.depends_on.iter().map(|&vr| name_of(vr)).collect();
            (v.name.to_owned(), inputs)
        })
        .collect()
}

#[test]
fn the_prose_lists_the_declared_direct_feedthrough() {
    for doc in documented() {
        let (prose, _) = split(doc.html);
        let listed = listed_feedthrough(prose).unwrap_or_else(|e| panic!("{}: {e}", doc.model));
        assert_eq!(
            listed,
            declared_feedthrough(doc.variables),
            "{}: the direct-feedthrough list of the prose against the ModelStructure",
            doc.model
        );
    }
}

#[test]
fn the_prose_explains_every_local_variable() {
    for doc in documented() {
        let (prose, _) = split(doc.html);
        let named: BTreeSet<String> = code_spans(prose).into_iter().collect();
        for v in doc
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Local)
        {
            assert!(
                named.contains(v.name),
                "{}: the prose does not say what the local {} is and when",
                doc.model,
                v.name
            );
        }
    }
}

/// `(name, stated value in the variable's unit)` of each default the text states as
/// `NAME (default VALUE UNIT` or `NAME = VALUE (default)`; `open` opens and `close` closes a
/// name (`<code>`/`</code>` in HTML, a backtick in markdown).
fn stated_defaults(text: &str, open: &str, close: &str) -> Vec<(String, String)> {
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut found = Vec::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find(open) {
        let inside = &rest[at + open.len()..];
        let Some(end) = inside.find(close) else {
            break;
        };
        let code = unescape(&inside[..end]);
        let after = &inside[end + close.len()..];
        if let Some(value) = after.strip_prefix(" (default ") {
            let end = value.find([',', ')', ';']).unwrap_or(value.len());
            if is_identifier(&code) {
                found.push((code, value[..end].trim().to_owned()));
            }
        } else if after.starts_with(" (default)") {
            if let Some((name, value)) = code.split_once(" = ") {
                found.push((name.to_owned(), value.to_owned()));
            }
        }
        rest = after;
    }
    found
}

/// A stated value (`0.1 mm/s`, `1e-6`, `true`) in the unit `unit`, as a declared start reads.
fn in_unit(stated: &str, unit: &str) -> Option<f64> {
    let mut parts = stated.split(' ');
    let number: f64 = parts.next()?.parse().ok()?;
    let scale = match (parts.next(), unit) {
        (None, _) => 1.0,
        (Some(u), v) if u == v => 1.0,
        (Some("mm/s"), "m/s") | (Some("mm"), "m") => 1e-3,
        _ => return None,
    };
    Some(number * scale)
}

fn default_agrees(stated: &str, row: &Row) -> bool {
    match (stated, row.start.as_str()) {
        ("true" | "false", start) => stated == start,
        _ => match (in_unit(stated, &row.unit), row.start.parse::<f64>()) {
            (Some(s), Ok(d)) => (s - d).abs() <= 1e-12 * d.abs().max(1e-300),
            _ => false,
        },
    }
}

#[test]
fn stated_defaults_are_the_declared_starts() {
    let models: Vec<(Documented, Vec<Row>)> = documented()
        .into_iter()
        .map(|d| {
            let rows = split(d.html).1;
            (d, rows)
        })
        .collect();
    let mut checked = 0;
    for (doc, rows) in &models {
        let (prose, _) = split(doc.html);
        for (name, stated) in stated_defaults(prose, "<code>", "</code>") {
            let row = rows.iter().find(|r| r.name == name);
            let row = row.unwrap_or_else(|| panic!("{}: default of unknown {name}", doc.model));
            assert!(
                default_agrees(&stated, row),
                "{}: the prose says {name} defaults to {stated}, the declaration {} {}",
                doc.model,
                row.start,
                row.unit
            );
            checked += 1;
        }
    }
    for (name, stated) in stated_defaults(README, "`", "`") {
        let rows: Vec<&Row> = models
            .iter()
            .flat_map(|(_, rows)| rows.iter().filter(|r| r.name == name))
            .collect();
        assert!(!rows.is_empty(), "README: default of unknown {name}");
        assert!(
            rows.iter().all(|row| default_agrees(&stated, row)),
            "README says {name} defaults to {stated}, the declarations {:?}",
            rows.iter().map(|r| &r.start).collect::<Vec<_>>()
        );
        checked += 1;
    }
    assert!(
        checked >= 7,
        "the defaults the texts state were found ({checked})"
    );
}

#[test]
fn the_energy_integrals_are_simpsons_rule_as_the_code_computes_them() {
    // Simpson's weights (1, 4, 1) / 6 on each segment's ends and midpoint.
    assert!(
        ENERGY_SOURCE.contains("dt / 6.0 * (p0[k] + 4.0 * pm[k] + power[k])"),
        "the energy ledger no longer integrates by Simpson's rule: fix the documentation of \
         work_road, dissipated_damper and dissipated_tire, and this test"
    );
    let (prose, rows) = split(quarter_car::DOCUMENTATION_HTML);
    let problems = quadrature_problems(&text(prose), &rows);
    assert!(problems.is_empty(), "QuarterCar: {problems:?}");
}

fn quadrature_problems(prose: &str, rows: &[Row]) -> Vec<String> {
    let mut problems = Vec::new();
    if !prose.contains("by Simpson's rule over every solver segment") {
        problems.push("the Diagnostics do not say Simpson's rule".to_owned());
    }
    let work = rows
        .iter()
        .find(|r| r.name == "work_road")
        .expect("work_road");
    if !work.description.contains("Simpson's rule") {
        problems.push(format!("work_road: {:?}", work.description));
    }
    let everything = format!(
        "{prose} {}",
        rows.iter()
            .map(|r| r.description.as_str())
            .collect::<String>()
    );
    if everything.to_lowercase().contains("trapezoid") {
        problems.push("a trapezoidal quadrature is named".to_owned());
    }
    problems
}

/// The solver's floors `[displacement, velocity, v_m, its rate]` from the source's `NOMINAL`.
fn solver_floors() -> [f64; 4] {
    let line = QUARTER_CAR_MODEL_SOURCE
        .lines()
        .find(|l| l.starts_with("const NOMINAL"))
        .expect("src/models/quarter_car/mod.rs declares const NOMINAL");
    let list = line
        .split_once("= [")
        .expect("an array")
        .1
        .trim_end_matches("];");
    let nominal: Vec<f64> = list.split(',').map(|x| x.trim().parse().unwrap()).collect();
    assert_eq!(
        nominal[index::X_S],
        nominal[index::X_U],
        "one displacement floor"
    );
    assert_eq!(
        nominal[index::V_S],
        nominal[index::V_U],
        "one velocity floor"
    );
    [
        nominal[index::X_S],
        nominal[index::V_S],
        nominal[index::PEAK_VELOCITY],
        nominal[index::PEAK_VELOCITY_RATE],
    ]
}

const FLOORS_SENTENCE: &str = " for displacements, velocities, v_m and its rate";

/// The floors a text states as `absolute below 1 cm, 0.1 m/s, 0.1 m/s and 1 m/s2 for ...`.
fn stated_floors(text: &str) -> Result<Vec<f64>, String> {
    let end = text
        .find(FLOORS_SENTENCE)
        .ok_or_else(|| format!("no \"{FLOORS_SENTENCE}\" in {text:?}"))?;
    let start = text[..end]
        .rfind("absolute below ")
        .ok_or("no \"absolute below\"")?
        + "absolute below ".len();
    text[start..end]
        .replace(" and ", ", ")
        .split(", ")
        .map(|floor| match floor.split_once(' ') {
            Some((x, "cm")) => x.parse::<f64>().map(|x| x * 1e-2),
            Some((x, "m/s" | "m/s2")) => x.parse(),
            _ => "?".parse(),
        })
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{e} in {:?}", &text[start..end]))
}

#[test]
fn the_tolerance_floors_are_the_solvers_in_the_table_and_the_prose() {
    let (prose, rows) = split(quarter_car::DOCUMENTATION_HTML);
    let tolerance = rows.iter().find(|r| r.name == "tolerance").unwrap();
    let floors = solver_floors().to_vec();
    assert_eq!(
        stated_floors(&text(prose)),
        Ok(floors.clone()),
        "the Solver section"
    );
    assert_eq!(
        stated_floors(&tolerance.description),
        Ok(floors),
        "tolerance's description"
    );
}

#[cfg(test)]
mod checker {
    //! Each check, given a text with the mistake it exists to catch, reports it.
    use super::*;

    #[test]
    fn a_variable_of_another_model_is_reported() {
        let car = &documented()[1];
        let (_, mut rows) = split(car.html);
        let prose = "<p><code>filter = true</code> and <code>x_r</code></p>";
        assert_eq!(
            unknown_names(car, prose, &[]),
            [("the prose".to_owned(), "filter".to_owned())]
        );
        let f_c = rows.iter_mut().find(|r| r.name == "f_c").unwrap();
        f_c.description = "wc = 2 pi f_c; must be > 0 when filter = true".to_owned();
        assert_eq!(
            unknown_names(car, "", &rows),
            [("the description of f_c".to_owned(), "filter".to_owned())]
        );
    }

    #[test]
    fn a_wrong_feedthrough_list_is_reported() {
        let (prose, _) = split(quarter_car::DOCUMENTATION_HTML);
        let declared = declared_feedthrough(&quarter_car::VARIABLES);
        let without_x_road = prose.replace("<li><code>x_road</code> (on", "<li>x_road (on");
        assert_ne!(listed_feedthrough(&without_x_road).unwrap(), declared);
        let v_r_too = prose.replace(
            "<li><code>x_road</code> (on <code>x_r</code>)",
            "<li><code>x_road</code> (on <code>x_r</code> and <code>v_r</code>)",
        );
        assert_ne!(listed_feedthrough(&v_r_too).unwrap(), declared);
        assert!(listed_feedthrough("<p>none</p>").is_err());
    }

    #[test]
    fn a_wrong_default_is_reported() {
        let (_, rows) = split(mr_damper::DOCUMENTATION_HTML);
        let row = |name: &str| rows.iter().find(|r| r.name == name).unwrap();
        let stated = stated_defaults(
            "<code>branch_deadband</code> (default 0.1 mm/s, below) and \
             <code>filter_start_steady = true</code> (default)",
            "<code>",
            "</code>",
        );
        assert_eq!(stated.len(), 2);
        assert!(default_agrees(&stated[0].1, row(&stated[0].0)));
        assert!(default_agrees(&stated[1].1, row(&stated[1].0)));
        assert!(!default_agrees("1 mm/s", row("branch_deadband")));
        assert!(!default_agrees("0.1 m/s", row("branch_deadband")));
        assert!(!default_agrees("false", row("filter_start_steady")));
    }

    #[test]
    fn a_trapezoid_or_a_missing_floor_is_reported() {
        let (prose, mut rows) = split(quarter_car::DOCUMENTATION_HTML);
        let work = rows.iter_mut().find(|r| r.name == "work_road").unwrap();
        work.description = "Work (trapezoidal quadrature over the solver points)".to_owned();
        assert_eq!(quadrature_problems(&text(prose), &rows).len(), 2);
        let three = "absolute below 1 cm, 0.1 m/s, 1 m/s2 for displacements, velocities and the \
                     filter rate";
        assert!(stated_floors(three).is_err());
        let wrong = format!("absolute below 1 cm, 0.1 m/s, 1 cm/s and 1 m/s2{FLOORS_SENTENCE}");
        assert_ne!(stated_floors(&wrong), Ok(solver_floors().to_vec()));
    }
}
