//! `cargo fmu`: packages every FMU into fmu/ and runs each one once through its
//! own C API. `cargo fmu paper`: reproduces the paper's figures from the
//! packaged FMUs (CSV and SVG in the folder it prints).

mod demo;
mod histories;
mod importer;
mod measure;
mod paper;
mod plot;
mod run;
mod summary;
mod transmissibility;

use clap::{Parser, Subcommand};
use mr_suspension::models::MODELS;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Build, package and demonstrate the MR-damper suspension FMUs")]
struct Cli {
    /// Folder for the .fmu files
    #[arg(long, default_value = "fmu")]
    out: PathBuf,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Package the FMUs and reproduce the paper's figures through them
    Paper {
        /// Folder for the CSV files and plots
        #[arg(long, default_value = paper::DEFAULT_RESULTS)]
        results: PathBuf,
    },
}

/// The shared library cargo built next to this executable.
fn library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    // cargo writes the library a binary depends on into deps/ and copies it
    // up beside the binary only on `cargo build`: the copy beside it can be stale.
    let dir = exe.parent().ok_or("no executable directory")?.join("deps");
    let lib = dir.join(format!(
        "{}mr_suspension{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    if lib.exists() {
        Ok(lib)
    } else {
        Err(format!(
            "{} is missing: run this through `cargo fmu`, which builds it",
            lib.display()
        ))
    }
}

fn package_all(out: &Path) -> Result<Vec<PathBuf>, String> {
    let lib = library()?;
    let mut written = Vec::new();
    for model in MODELS {
        let path = out.join(format!("{}.fmu", model.info.model_identifier));
        println!("packaging {} ...", path.display());
        fmu_runtime::packaging::write_fmu(&model.info, &lib, &path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = package_all(&cli.out).and_then(|fmus| match cli.command {
        None => {
            for fmu in &fmus {
                let line = demo::run(fmu)?;
                println!("{}: {line}", fmu.display());
            }
            Ok(())
        }
        Some(Command::Paper { results }) => paper::reproduce(&cli.out, &results),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
