//! `cargo fmu fit DATA.csv`: identifies the damper parameters of eqs. 1-5 from
//! measured force-velocity-current tests by nonlinear least squares on the
//! force, with MRDamper's own code run over each measured series, reports
//! them with their confidence intervals, correlations and each test's error,
//! and writes them as TOML, a plot of the loops and two FMUs that carry them.

mod data;
mod fitted_fmus;
mod loops_plot;
mod optimiser;
mod parameters;
#[cfg(test)]
mod recovery_tests;
mod report;
mod series;
mod statistics;

use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct FitArgs {
    /// The measurements: columns time, v (or x), i, f and test
    pub data: PathBuf,
    /// Folder for fitted_parameters.toml, the plot and the FMUs
    #[arg(long, default_value = "fit")]
    pub out: PathBuf,
    /// Fix a parameter, at VALUE or at its start value (repeatable)
    #[arg(long = "fix", value_name = "NAME[=VALUE]")]
    pub fix: Vec<String>,
    /// Free a parameter that is fixed by default (a0)
    #[arg(long = "free", value_name = "NAME")]
    pub free: Vec<String>,
    /// Start a parameter at VALUE instead of Table 1's (repeatable)
    #[arg(long = "start", value_name = "NAME=VALUE")]
    pub start: Vec<String>,
    /// Skip the two FMUs (they need a build of the library)
    #[arg(long)]
    pub no_fmus: bool,
}

pub fn run(args: &FitArgs) -> Result<(), String> {
    let started = Instant::now();
    let data = data::read(&args.data)?;
    let setup = parameters::Setup::new(&args.start, &args.fix, &args.free)?;
    println!(
        "{}: {} tests, {} samples; fitting {} of {} parameters ({})",
        args.data.display(),
        data.tests.len(),
        data.samples(),
        setup.free.len(),
        parameters::SPECS.len(),
        setup.free_names().join(", ")
    );
    let outcome = optimiser::minimise(&data, &setup)?;
    let statistics = statistics::at_optimum(&data, &setup, &outcome.parameters)?;
    let seconds = started.elapsed().as_secs_f64();
    let fit = report::Fit {
        source: &args.data,
        data: &data,
        outcome: &outcome,
        statistics: &statistics,
        seconds,
    };
    print!("{}", report::text(&fit));
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let toml_path = args.out.join(report::TOML_FILE);
    std::fs::write(&toml_path, report::toml(&fit))
        .map_err(|e| format!("{}: {e}", toml_path.display()))?;
    let force_path = args.out.join(report::FORCE_FILE);
    let fitted_force = optimiser::model_force(&data, &outcome.parameters)?;
    std::fs::write(&force_path, report::force_csv(&data, &fitted_force))
        .map_err(|e| format!("{}: {e}", force_path.display()))?;
    let plot_path = args.out.join(loops_plot::FILE);
    let svg = loops_plot::write(&plot_path, &data, &fitted_force, &args.data)?;
    println!(
        "wrote {}, {} and {}",
        toml_path.display(),
        force_path.display(),
        plot_path.display()
    );
    if !outcome.converged {
        return Err(format!(
            "the minimisation did not converge ({}); the files above hold where it stopped",
            outcome.termination
        ));
    }
    if let Some(why) = &statistics.unidentified {
        return Err(format!("{why}; the files above hold the fit, without FMUs"));
    }
    if !args.no_fmus {
        for fmu in fitted_fmus::write(&fit, &svg, &args.out)? {
            println!("wrote {}", fmu.display());
        }
    }
    Ok(())
}
