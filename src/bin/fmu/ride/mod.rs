//! `cargo fmu ride`: a ride study through the packaged Road.fmu and
//! QuarterCar.fmu. Every combination of the study's road classes, speeds,
//! controllers and seeds is one coupled run; the KPIs QuarterCar computes go
//! to a CSV, two SVG plots and a printed table.

pub mod coupling;
pub mod csv;
pub mod figures;
pub mod means;
pub mod schedule;
pub mod study;
pub mod table;
pub mod variables;

use coupling::Fmus;
use std::path::Path;
use study::Study;

/// The defaults of `cargo fmu ride`'s arguments.
pub const DEFAULT_STUDY: &str = "studies/default.toml";
pub const DEFAULT_RESULTS: &str = "results/ride";

/// The plots of the default study kept in docs/figures/ for the README.
pub const DOCS_FIGURES: [&str; 2] = [figures::TRADE_OFF_SVG, figures::SPEED_SVG];

/// Runs `study_path` with the FMUs in `fmu_dir` and writes into `results`;
/// the default study's plots also into `docs` (see `copy_to_docs`).
pub fn ride(
    fmu_dir: &Path,
    study_path: &Path,
    results: &Path,
    threads: Option<usize>,
    docs: &Path,
) -> Result<(), String> {
    let study = Study::read(study_path)?;
    let fmus = Fmus::open(&fmu_dir.join("Road.fmu"), &fmu_dir.join("QuarterCar.fmu"))?;
    let runs = study.runs().len();
    println!(
        "ride study {}: {} road classes x {} speeds x {} controllers x {} seeds = {runs} runs of {} s at a {} s communication step{}",
        study_path.display(),
        study.road_classes.len(),
        study.speeds.len(),
        study.controllers.len(),
        study.seeds.len(),
        study.duration,
        study.communication_step,
        if fmus.road_variables.max_output_derivative_order >= 1 {
            " (Road's dv_r/dt passed as v_r's derivative)"
        } else {
            ""
        }
    );
    let (results_of_runs, timing) = schedule::run_all(&fmus, &study, threads, true)?;
    std::fs::create_dir_all(results).map_err(|e| format!("{}: {e}", results.display()))?;
    csv::write(results, &study, &results_of_runs)?;
    let means = means::over_seeds(&study, &results_of_runs);
    let plots = figures::write(results, &study, &means)?;
    print!("{}", table::text(&study, &means));
    println!(
        "(seed means; in parentheses against {})",
        study.controllers[0].name
    );
    let cpu = timing.cpu_seconds.map_or(String::new(), |cpu| {
        format!(", {cpu:.1} s CPU ({:.2} s per run)", cpu / runs as f64)
    });
    println!(
        "{runs} runs on {} threads: {:.1} s wall{cpu}",
        timing.threads, timing.wall_seconds
    );
    println!("wrote {}", results.join(csv::FILE).display());
    for p in &plots {
        println!("wrote {}", p.display());
    }
    copy_to_docs(study_path, results, docs)
}

/// Copies the default study's plots to docs/figures/ when both the study and
/// the results folder are the defaults, so other studies leave the docs alone.
fn copy_to_docs(study_path: &Path, results: &Path, docs: &Path) -> Result<(), String> {
    if study_path != Path::new(DEFAULT_STUDY) || results != Path::new(DEFAULT_RESULTS) {
        return Ok(());
    }
    std::fs::create_dir_all(docs).map_err(|e| format!("{}: {e}", docs.display()))?;
    for name in DOCS_FIGURES {
        std::fs::copy(results.join(name), docs.join(name))
            .map_err(|e| format!("{}: {e}", docs.join(name).display()))?;
        println!("copied {name} to {}", docs.display());
    }
    Ok(())
}
