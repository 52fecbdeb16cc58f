//! Opens a packaged FMU the way an importer does (unzip, load the binary named
//! after its modelIdentifier, instantiate by GUID) and runs experiments on it.

use crate::importer::{Binary, Instance, OK, attribute};
use mr_suspension::models::quarter_car::vr as vr_qc;
use std::io::Read;
use std::path::{Path, PathBuf};

pub struct Unpacked {
    pub binary: Binary,
    pub guid: String,
    pub model_identifier: String,
    pub default_stop: f64,
    pub default_step: f64,
    pub dir: PathBuf,
}

pub fn unpack(fmu: &Path) -> Result<Unpacked, String> {
    let file = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| e.to_string())?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| e.to_string())?
        .read_to_string(&mut xml)
        .map_err(|e| e.to_string())?;
    let guid = attribute(&xml, "guid").ok_or("no guid")?.to_string();
    let model_identifier = attribute(&xml, "modelIdentifier")
        .ok_or("no modelIdentifier")?
        .to_string();
    let number = |name: &str| attribute(&xml, name).and_then(|v| v.parse::<f64>().ok());
    let dir = std::env::temp_dir().join(format!(
        "mr-suspension-fmu-{}-{model_identifier}",
        std::process::id()
    ));
    zip.extract(&dir).map_err(|e| e.to_string())?;
    let binary = Binary::load(&dir.join(format!("binaries/linux64/{model_identifier}.so")))?;
    Ok(Unpacked {
        binary,
        guid,
        model_identifier,
        default_stop: number("stopTime").unwrap_or(1.0),
        default_step: number("stepSize").unwrap_or(1e-3),

        dir,
    })
}

impl Unpacked {
    pub fn instantiate(&self, name: &str) -> Result<Instance<'_>, String> {
        let uri = format!("file://{}/resources", self.dir.display());
        Instance::new(&self.binary, name, &self.guid, Some(&uri), false).map_err(|e| e.join("; "))
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

pub fn check(status: i32, what: &str, instance: &Instance) -> Result<(), String> {
    if status == OK {
        Ok(())
    } else {
        Err(format!(
            "{what} returned status {status}: {:?}",
            instance.log.errors()
        ))
    }
}

/// One damper run: a sinusoidal stroke of `amplitude` at `frequency`, constant
/// current, `v = A w cos(w t)` so the piston starts mid-stroke. Returns
/// (t, x, v, f, v_m) at every communication point.
pub fn damper_sine(
    fmu: &Unpacked,
    amplitude: f64,
    frequency: f64,
    current: f64,
    stop: f64,
    step: f64,
) -> Result<Vec<[f64; 5]>, String> {
    use mr_suspension::models::mr_damper::vr;
    let mut s = fmu.instantiate("damper")?;
    check(
        s.setup_experiment(0.0, Some(stop)),
        "fmi2SetupExperiment",
        &s,
    )?;
    check(
        s.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
        &s,
    )?;
    let w = 2.0 * std::f64::consts::PI * frequency;
    let velocity = |t: f64| amplitude * w * (w * t).cos();
    check(
        s.set_real(&[vr::V, vr::I], &[velocity(0.0), current]),
        "fmi2SetReal",
        &s,
    )?;
    check(
        s.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
        &s,
    )?;
    let n = (stop / step).round() as usize;
    let mut rows = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * step;
        check(s.set_real(&[vr::V], &[velocity(t)]), "fmi2SetReal", &s)?;
        let (status, y) = s.get_real(&[vr::X, vr::V, vr::F, vr::V_M]);
        check(status, "fmi2GetReal", &s)?;
        rows.push([t, y[0], y[1], y[2], y[3]]);
        if k < n {
            check(s.do_step(t, step), "fmi2DoStep", &s)?;
        }
    }
    check(s.terminate(), "fmi2Terminate", &s)?;
    Ok(rows)
}

/// The outputs of QuarterCar.fmu at one communication point.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub a_s: f64,
    /// Extremes of a_s at the solver's own points during the step that ended here.
    pub a_s_min: f64,
    pub a_s_max: f64,
    pub x_s: f64,
    pub v_s: f64,
    pub v_rel: f64,
    pub f: f64,
    pub i: f64,
    pub v_m: f64,
    pub v_m_raw: f64,
    /// Eq. 8 logic: 0 off, 1 on, 2 locked.
    pub control_state: i32,
    pub x_road: f64,
    /// Switches located since the start.
    pub events: i32,
}

pub struct QuarterCarRun {
    pub rows: Vec<Sample>,
    pub internal_steps: i32,
    pub events: i32,
}

/// A run with the given Real, Integer and Boolean parameters. A failing
/// fmi2DoStep is reported with the time of the step it was asked to take.
pub fn quarter_car_run(
    fmu: &Unpacked,
    reals: &[(u32, f64)],
    integers: &[(u32, i32)],
    booleans: &[(u32, bool)],
    stop: f64,
    step: f64,
) -> Result<QuarterCarRun, String> {
    use vr_qc as vr;
    let mut s = fmu.instantiate("quarter car")?;
    for (r, x) in reals {
        check(s.set_real(&[*r], &[*x]), "fmi2SetReal", &s)?;
    }
    for (r, n) in integers {
        check(s.set_integer(&[*r], &[*n]), "fmi2SetInteger", &s)?;
    }
    for (r, b) in booleans {
        check(s.set_boolean(&[*r], &[*b]), "fmi2SetBoolean", &s)?;
    }
    // A whole number of communication steps, the last of which ends at the
    // declared stop time.
    let n = (stop / step).round() as usize;
    check(
        s.setup_experiment(0.0, Some(n as f64 * step)),
        "fmi2SetupExperiment",
        &s,
    )?;
    check(
        s.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
        &s,
    )?;
    check(
        s.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
        &s,
    )?;
    let outputs = [
        vr::A_S,
        vr::A_S_MIN,
        vr::A_S_MAX,
        vr::X_S,
        vr::V_S,
        vr::V_REL,
        vr::F,
        vr::I,
        vr::V_M,
        vr::V_M_RAW,
        vr::X_ROAD,
    ];
    let mut rows = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * step;
        let (status, y) = s.get_real(&outputs);
        check(status, "fmi2GetReal", &s)?;
        let (status, counts) = s.get_integer(&[vr::CONTROL_STATE, vr::EVENTS]);
        check(status, "fmi2GetInteger", &s)?;
        rows.push(Sample {
            t,
            a_s: y[0],
            a_s_min: y[1],
            a_s_max: y[2],
            x_s: y[3],
            v_s: y[4],
            v_rel: y[5],
            f: y[6],
            i: y[7],
            v_m: y[8],
            v_m_raw: y[9],
            control_state: counts[0],
            x_road: y[10],
            events: counts[1],
        });
        if k < n {
            let status = s.do_step(t, step);
            if status != OK {
                return Err(format!(
                    "fmi2DoStep from t = {t:.3} s returned status {status}: {:?}",
                    s.log.errors()
                ));
            }
        }
    }
    let (status, counts) = s.get_integer(&[vr::INTERNAL_STEPS, vr::EVENTS]);
    check(status, "fmi2GetInteger", &s)?;
    check(s.terminate(), "fmi2Terminate", &s)?;
    Ok(QuarterCarRun {
        rows,
        internal_steps: counts[0],
        events: counts[1],
    })
}
