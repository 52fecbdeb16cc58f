//! `rust_fmi_run`: a small FMI 2.0 Co-Simulation master on the third-party `fmi`
//! crate (jondo2010/rust-fmi). It is the tests' second importer, independent of
//! fmpy and of the main crate's own importer: the `fmi` crate unzips the FMU,
//! parses modelDescription.xml (its `fmi-schema` crate), loads the shared
//! library and makes the C calls; this file only sequences them.
//!
//! ```text
//! rust_fmi_run FMU [NAME=VALUE ...] [--step H] [--stop T] [--start T0]
//!              [--input-csv FILE] [--record NAME,NAME,...] [--output FILE] [--log]
//! rust_fmi_run FMU --describe
//! ```
//!
//! The run: instantiate (Co-Simulation), set each NAME=VALUE (Real, Integer or
//! Boolean, typed by the model description), fmi2SetupExperiment(T0, no stop
//! time), enter and exit initialization mode, then at every communication point
//! t_k = T0 + k H, k = 0..N with N = round((T - T0) / H): set the inputs of t_k
//! (row k of the input table), read the recorded variables (CSV row k belongs
//! to t_k and to those inputs), and, unless k = N, fmi2DoStep(t_k, H). Every
//! FMI status other than OK or Warning ends the run with exit status 1.
//!
//! The input CSV has a header `time,NAME,...` naming input variables and one
//! row per communication point (its time must be t_k). The output CSV is
//! `time,NAME,...`: by default every variable of causality output, in
//! model-description order. Reals are written in Rust's shortest round-trip
//! form, so a reader gets the exact doubles the FMU returned.
//!
//! `--describe` prints the GUID, the model identifier and one tab-separated line
//! per variable (name, value reference, type, causality, variability, initial,
//! start), as the `fmi` crate parsed them, so the tests can compare them with fmpy.

use std::{
    fmt::Write as _,
    io::Write as _,
    path::{Path, PathBuf},
    process::ExitCode,
};

use fmi::{
    fmi2::{
        Fmi2Error,
        import::Fmi2Import,
        instance::{CoSimulation, Common, InstanceCS},
        schema::{Causality, Fmi2ModelDescription, ScalarVariable, ScalarVariableElement},
    },
    import,
    traits::FmiImport,
};

/// Everything that can end a run; printed to stderr by `main`.
type Result<T> = std::result::Result<T, String>;

fn main() -> ExitCode {
    log::set_logger(&StderrLogger).expect("only logger");
    log::set_max_level(log::LevelFilter::Info);
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("rust_fmi_run: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The `fmi` crate passes the FMU's log messages (fmi2CallbackLogger) to the
/// `log` facade; print them, so an FMU's warning or error shows up in the test
/// output. Info messages only appear with `--log` (loggingOn = fmi2True).
struct StderrLogger;

impl log::Log for StderrLogger {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        // Messages of the `fmi` crate itself (target "fmi::...") below Warn are noise.
        if record.target().starts_with("fmi") && record.level() > log::Level::Warn {
            return;
        }
        eprintln!("[{} {}] {}", record.level(), record.target(), record.args());
    }
    fn flush(&self) {}
}

#[derive(Default)]
struct Options {
    fmu: Option<PathBuf>,
    start_values: Vec<(String, String)>,
    start: Option<f64>,
    step: Option<f64>,
    stop: Option<f64>,
    input_csv: Option<PathBuf>,
    record: Option<Vec<String>>,
    output: Option<PathBuf>,
    describe: bool,
    logging_on: bool,
}

fn parse_args(args: Vec<String>) -> Result<Options> {
    let mut o = Options::default();
    let mut it = args.into_iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--start" => o.start = Some(parse_f64(&value("--start")?)?),
            "--step" => o.step = Some(parse_f64(&value("--step")?)?),
            "--stop" => o.stop = Some(parse_f64(&value("--stop")?)?),
            "--input-csv" => o.input_csv = Some(value("--input-csv")?.into()),
            "--record" => {
                o.record = Some(value("--record")?.split(',').map(str::to_owned).collect())
            }
            "--output" => o.output = Some(value("--output")?.into()),
            "--describe" => o.describe = true,
            "--log" => o.logging_on = true,
            "-h" | "--help" => return Err(usage()),
            _ if arg.starts_with("--") => return Err(format!("unknown option {arg}\n{}", usage())),
            _ => match arg.split_once('=') {
                Some((name, v)) => o.start_values.push((name.to_owned(), v.to_owned())),
                None if o.fmu.is_none() => o.fmu = Some(arg.into()),
                None => return Err(format!("unexpected argument {arg}\n{}", usage())),
            },
        }
    }
    if o.fmu.is_none() {
        return Err(usage());
    }
    Ok(o)
}

fn usage() -> String {
    "usage: rust_fmi_run FMU [NAME=VALUE ...] [--step H] [--stop T] [--start T0] \
     [--input-csv FILE] [--record NAME,...] [--output FILE] [--log] | FMU --describe"
        .to_owned()
}

fn parse_f64(s: &str) -> Result<f64> {
    s.trim()
        .parse()
        .map_err(|e| format!("not a number: {s:?} ({e})"))
}

fn run(args: Vec<String>) -> Result<()> {
    let o = parse_args(args)?;
    let fmu = o.fmu.as_deref().expect("checked");
    // Unzips into a temporary directory (removed when `import` is dropped) and
    // parses modelDescription.xml.
    let import: Fmi2Import =
        import::from_path(fmu).map_err(|e| format!("cannot import {}: {e}", fmu.display()))?;
    let md = import.model_description();
    if o.describe {
        print!("{}", describe(md));
        return Ok(());
    }
    simulate(&import, &o)
}

fn type_name(var: &ScalarVariable) -> &'static str {
    match var.elem {
        ScalarVariableElement::Real(_) => "Real",
        ScalarVariableElement::Integer(_) => "Integer",
        ScalarVariableElement::Boolean(_) => "Boolean",
        ScalarVariableElement::String => "String",
        ScalarVariableElement::Enumeration => "Enumeration",
    }
}

fn describe(md: &Fmi2ModelDescription) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "fmiVersion\t{}", md.fmi_version);
    let _ = writeln!(s, "modelName\t{}", md.model_name);
    let _ = writeln!(s, "guid\t{}", md.guid);
    if let Some(cs) = &md.co_simulation {
        let _ = writeln!(s, "coSimulation.modelIdentifier\t{}", cs.model_identifier);
    }
    if let Some(de) = &md.default_experiment {
        let opt = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
        let _ = writeln!(
            s,
            "defaultExperiment\t{}\t{}\t{}\t{}",
            opt(de.start_time),
            opt(de.stop_time),
            opt(de.tolerance),
            opt(de.step_size)
        );
    }
    for var in md.get_model_variables() {
        let start = match &var.elem {
            ScalarVariableElement::Real(r) => r.start.map(|x| format!("{x:?}")),
            ScalarVariableElement::Integer(i) => i.start.map(|x| x.to_string()),
            ScalarVariableElement::Boolean(b) => b.start.map(|x| x.to_string()),
            _ => None,
        };
        let _ = writeln!(
            s,
            "variable\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            var.name,
            var.value_reference,
            type_name(var),
            var.causality,
            var.variability.map(|v| v.to_string()).unwrap_or_default(),
            var.initial
                .as_ref()
                .map(|v| v.to_string())
                .unwrap_or_default(),
            start.unwrap_or_default()
        );
    }
    s
}

/// A variable resolved to its FMI type and value reference.
#[derive(Clone, Copy)]
enum Var {
    Real(u32),
    Integer(u32),
    Boolean(u32),
}

impl Var {
    fn vr(&self) -> u32 {
        match *self {
            Var::Real(vr) | Var::Integer(vr) | Var::Boolean(vr) => vr,
        }
    }
}

fn lookup(md: &Fmi2ModelDescription, name: &str) -> Result<Var> {
    let var = md
        .model_variable_by_name(name)
        .map_err(|_| format!("no variable named {name:?} in {}", md.model_name))?;
    let vr = var.value_reference;
    match var.elem {
        ScalarVariableElement::Real(_) => Ok(Var::Real(vr)),
        ScalarVariableElement::Integer(_) => Ok(Var::Integer(vr)),
        ScalarVariableElement::Boolean(_) => Ok(Var::Boolean(vr)),
        _ => Err(format!(
            "{name}: only Real, Integer and Boolean variables are supported"
        )),
    }
}

/// Turns an FMI status into this program's error, naming the call.
fn check<T>(what: &str, r: std::result::Result<T, Fmi2Error>) -> Result<T> {
    r.map_err(|e| format!("{what} returned {e}"))
}

/// Sets one value given as text, typed by the variable.
fn set_text(inst: &mut InstanceCS, name: &str, var: Var, text: &str) -> Result<()> {
    let what = format!("set {name} = {text}");
    match var {
        Var::Real(vr) => check(&what, inst.set_real(&[vr], &[parse_f64(text)?]))?,
        Var::Integer(vr) => {
            let v: i32 = text
                .trim()
                .parse()
                .map_err(|e| format!("{name}: not an integer: {text:?} ({e})"))?;
            check(&what, inst.set_integer(&[vr], &[v]))?
        }
        Var::Boolean(vr) => {
            let v = match text.trim() {
                "true" | "1" => 1,
                "false" | "0" => 0,
                _ => {
                    return Err(format!(
                        "{name}: not a Boolean: {text:?} (true, false, 1 or 0)"
                    ));
                }
            };
            check(&what, inst.set_boolean(&[vr], &[v]))?
        }
    };
    Ok(())
}

/// The input table: the input variables of its header and one row of values
/// per communication point.
struct InputTable {
    vars: Vec<(String, Var)>,
    rows: Vec<(f64, Vec<String>)>,
}

fn read_inputs(md: &Fmi2ModelDescription, path: &Path) -> Result<InputTable> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines
        .next()
        .ok_or("input CSV is empty")?
        .split(',')
        .map(str::trim)
        .collect();
    if header.first() != Some(&"time") {
        return Err("input CSV: the first column must be `time`".into());
    }
    let mut vars = Vec::new();
    for name in &header[1..] {
        let var = md
            .model_variable_by_name(name)
            .map_err(|_| format!("input CSV: no variable {name:?}"))?;
        if var.causality != Causality::Input {
            return Err(format!(
                "input CSV: {name} is not an input (causality {})",
                var.causality
            ));
        }
        vars.push((name.to_string(), lookup(md, name)?));
    }
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<String> = line.split(',').map(|c| c.trim().to_owned()).collect();
        if cells.len() != header.len() {
            return Err(format!(
                "input CSV row {}: {} cells, header has {}",
                n + 1,
                cells.len(),
                header.len()
            ));
        }
        rows.push((parse_f64(&cells[0])?, cells[1..].to_vec()));
    }
    Ok(InputTable { vars, rows })
}

fn simulate(import: &Fmi2Import, o: &Options) -> Result<()> {
    let md = import.model_description();
    let de = md.default_experiment.as_ref();
    let t0 = o.start.or(de.and_then(|d| d.start_time)).unwrap_or(0.0);
    let h = o
        .step
        .or(de.and_then(|d| d.step_size))
        .ok_or("no --step and no default step size")?;
    let t_end = o
        .stop
        .or(de.and_then(|d| d.stop_time))
        .ok_or("no --stop and no default stop time")?;
    // (also refuses NaN)
    if !(h.is_finite() && h > 0.0 && t_end.is_finite() && t_end >= t0) {
        return Err(format!(
            "need --step > 0 and --stop >= --start (got {h}, {t0}..{t_end})"
        ));
    }
    let n = ((t_end - t0) / h).round() as usize;

    let recorded: Vec<String> = match &o.record {
        Some(names) => names.clone(),
        None => md
            .get_model_variables()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.name.clone())
            .collect(),
    };
    let rec_vars = recorded
        .iter()
        .map(|name| lookup(md, name))
        .collect::<Result<Vec<_>>>()?;
    // One get call per type and point, as a master would batch them.
    let vrs_where = |is: fn(&Var) -> bool| {
        rec_vars
            .iter()
            .filter(|v| is(v))
            .map(Var::vr)
            .collect::<Vec<u32>>()
    };
    let real_vrs = vrs_where(|v| matches!(v, Var::Real(_)));
    let int_vrs = vrs_where(|v| matches!(v, Var::Integer(_)));
    let bool_vrs = vrs_where(|v| matches!(v, Var::Boolean(_)));

    let inputs = o
        .input_csv
        .as_deref()
        .map(|p| read_inputs(md, p))
        .transpose()?;
    if let Some(table) = &inputs
        && table.rows.len() < n + 1
    {
        return Err(format!(
            "input CSV has {} rows, the run needs {} (t_0..t_{n})",
            table.rows.len(),
            n + 1
        ));
    }
    let start_values = o
        .start_values
        .iter()
        .map(|(name, text)| Ok((name.as_str(), lookup(md, name)?, text.as_str())))
        .collect::<Result<Vec<_>>>()?;

    let mut out = String::new();
    let _ = writeln!(out, "time,{}", recorded.join(","));

    // instance name, visible = false, loggingOn
    let mut inst = import
        .instantiate_cs("rust_fmi_run", false, o.logging_on)
        .map_err(|e| format!("fmi2Instantiate (CoSimulation) failed: {e}"))?;
    // Start values before initialization: allowed for every variable with
    // initial = exact or approx (FMI 2.0, 4.2.4), the way fmpy's simulate_fmu does it.
    for (name, var, text) in &start_values {
        set_text(&mut inst, name, *var, text)?;
    }
    check("fmi2SetupExperiment", inst.setup_experiment(None, t0, None))?;
    check(
        "fmi2EnterInitializationMode",
        inst.enter_initialization_mode(),
    )?;
    check(
        "fmi2ExitInitializationMode",
        inst.exit_initialization_mode(),
    )?;

    let mut reals = vec![0.0; real_vrs.len()];
    let mut ints = vec![0; int_vrs.len()];
    let mut bools = vec![0; bool_vrs.len()];
    for k in 0..=n {
        // Each point's time from k, not by adding h up, so that it is the
        // same double as in a master that computes k * h.
        let t = t0 + k as f64 * h;
        if let Some(table) = &inputs {
            let (t_row, cells) = &table.rows[k];
            if (t_row - t).abs() > 1e-9 * h {
                return Err(format!(
                    "input CSV row {k}: time {t_row}, the communication point is {t}"
                ));
            }
            for ((name, var), cell) in table.vars.iter().zip(cells) {
                set_text(&mut inst, name, *var, cell)?;
            }
        }
        // (no call for a type with nothing to read, as fmpy's masters do it)
        if !real_vrs.is_empty() {
            check("fmi2GetReal", inst.get_real(&real_vrs, &mut reals))?;
        }
        if !int_vrs.is_empty() {
            check("fmi2GetInteger", inst.get_integer(&int_vrs, &mut ints))?;
        }
        if !bool_vrs.is_empty() {
            check("fmi2GetBoolean", inst.get_boolean(&bool_vrs, &mut bools))?;
        }
        let _ = write!(out, "{t:?}");
        let (mut r, mut i, mut b) = (reals.iter(), ints.iter(), bools.iter());
        for var in &rec_vars {
            let _ = match var {
                Var::Real(_) => write!(out, ",{:?}", r.next().expect("one per Real")),
                Var::Integer(_) => write!(out, ",{}", i.next().expect("one per Integer")),
                Var::Boolean(_) => write!(out, ",{}", b.next().expect("one per Boolean")),
            };
        }
        out.push('\n');
        if k < n {
            check(
                &format!("fmi2DoStep({t:?}, {h:?})"),
                inst.do_step(t, h, true),
            )?;
        }
    }
    check("fmi2Terminate", inst.terminate())?;
    // fmi2FreeInstance: when `inst` is dropped.
    drop(inst);

    match &o.output {
        Some(path) => std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display())),
        None => std::io::stdout()
            .write_all(out.as_bytes())
            .map_err(|e| e.to_string()),
    }
}
