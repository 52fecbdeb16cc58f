//! `cargo fmu paper`: runs the paper's experiments through the packaged FMUs'
//! C API (Fig. 3 on MRDamper.fmu, Figs. 5-9 on QuarterCar.fmu), analyses
//! them and writes the results. The analyses across runs and the figure files
//! are the child modules here; the runs are in histories.rs and
//! transmissibility.rs, the text in summary.rs.

pub mod claims;
pub mod damper_loops;
mod history_figures;
mod loop_figures;
pub mod sweep_analysis;
mod sweep_figure;

use crate::run::unpack;
use crate::summary::{self, console, format::conditions};
use crate::{histories, transmissibility as tr};
use damper_loops::{AMPLITUDE, FIG3A_CURRENTS, FIG3A_FREQUENCY, FIG3B_CURRENT, FIG3B_FREQUENCIES};
use std::path::Path;
use std::time::Instant;

/// The figures kept in docs/figures/ (committed; the results folder is not):
/// the README shows Fig. 3a and Fig. 9, and `cargo fmu` packages the ones
/// each FMU's documentation names (documentation.rs).
pub const DOCS_FIGURES: [&str; 4] = [
    loop_figures::FIG3A_SVG,
    loop_figures::FIG3B_SVG,
    history_figures::FIG8_SVG,
    sweep_figure::FIG9_SVG,
];

/// Where the committed figures are, from the repository root.
pub const DOCS_FIGURES_DIR: &str = "docs/figures";

/// The default of `cargo fmu paper --results`.
pub const DEFAULT_RESULTS: &str = "results";

pub fn reproduce(fmu_dir: &Path, results: &Path) -> Result<(), String> {
    let started = Instant::now();
    std::fs::create_dir_all(results).map_err(|e| format!("{}: {e}", results.display()))?;
    let damper = unpack(&fmu_dir.join("MRDamper.fmu"))?;
    let mm = AMPLITUDE * 1e3;

    println!(
        "Fig. 3a: {mm} mm at {FIG3A_FREQUENCY} Hz, {} to {} A ...",
        FIG3A_CURRENTS[0],
        FIG3A_CURRENTS[FIG3A_CURRENTS.len() - 1]
    );
    let fig3a = damper_loops::fig3a(&damper)?;
    loop_figures::write_fig3a(results, &fig3a)?;

    println!(
        "Fig. 3b: {mm} mm at {FIG3B_CURRENT} A, {} to {} Hz ...",
        FIG3B_FREQUENCIES[0],
        FIG3B_FREQUENCIES[FIG3B_FREQUENCIES.len() - 1]
    );
    let fig3b = damper_loops::fig3b(&damper)?;
    loop_figures::write_fig3b(results, &fig3b)?;

    console::print_force_ranges(&fig3a);
    console::print_force_ranges(&fig3b);
    quarter_car(fmu_dir, results, started)?;
    println!("wrote {}", results.display());
    copy_to_docs(results)?;
    println!(
        "cargo fmu paper: {:.1} s after packaging",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Figs. 5-9 through QuarterCar.fmu.
fn quarter_car(fmu_dir: &Path, results: &Path, started: Instant) -> Result<(), String> {
    let car = unpack(&fmu_dir.join("QuarterCar.fmu"))?;
    let plan = tr::PLAN;
    println!(
        "Fig. 9: transmissibility sweep, {} frequencies x {} controllers x {} amplitudes on {} thread(s) ...",
        plan.frequencies().len(),
        tr::CONTROLLERS.len(),
        tr::AMPLITUDES.len(),
        rayon::current_num_threads()
    );
    let sweep = tr::sweep(&car, plan);
    println!(
        "  sweep: {} runs, {} communication steps of {}, {:.1} s wall",
        sweep.points.len(),
        sweep.steps,
        summary::format::ms(tr::STEP),
        sweep.wall_seconds,
    );
    let resonances = sweep_analysis::resonances(&sweep);
    console::print_resonances(&sweep, &resonances);
    let long = tr::long_runs(&car, &sweep);
    console::print_long_runs(&long);
    sweep_figure::write_fig9(results, &sweep)?;

    println!(
        "Figs. 5-8: {}: {} runs ...",
        conditions(),
        histories::CASES.len()
    );
    let runs = histories::run_all(&car);
    console::print_histories(&runs);
    history_figures::write_figures(results, &runs)?;

    let timing = summary::Timing {
        figures_seconds: started.elapsed().as_secs_f64(),
    };
    let path = results.join("summary.md");
    summary::write(&path, &sweep, &resonances, &long, &runs, &timing)?;
    println!("  summary: {}", path.display());
    Ok(())
}

/// Copies `DOCS_FIGURES` to docs/figures/, only when the results go to the
/// default folder, so that a run into a scratch folder leaves the docs alone.
fn copy_to_docs(results: &Path) -> Result<(), String> {
    if results != Path::new(DEFAULT_RESULTS) {
        println!(
            "results are not in the default folder: {DOCS_FIGURES_DIR}/ left unchanged (copy {} from {} there to update it)",
            DOCS_FIGURES.join(", "),
            results.display()
        );
        return Ok(());
    }
    let docs = Path::new(DOCS_FIGURES_DIR);
    std::fs::create_dir_all(docs).map_err(|e| format!("{}: {e}", docs.display()))?;
    for name in DOCS_FIGURES {
        std::fs::copy(results.join(name), docs.join(name))
            .map_err(|e| format!("{}: {e}", docs.join(name).display()))?;
        println!("copied {} to {}", name, docs.display());
    }
    Ok(())
}
