//! Runs a study's coupled runs on a pool of threads with a progress bar. Each
//! run has its own two instances and nothing is shared between runs but the
//! loaded binaries, so the results are those of the runs one by one, in the
//! study's order, whatever the number of threads.

use super::coupling::{self, Coupling, Fmus};
use super::study::{RunPoint, Study, Value};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::time::Instant;

/// One run's place in the study and its KPIs, in the order of `Study::kpis`.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub point: RunPoint,
    pub kpis: Vec<f64>,
}

/// What running a study took.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub threads: usize,
    pub wall_seconds: f64,
    /// CPU time of the whole process over the runs (all threads), where the
    /// system tells it.
    pub cpu_seconds: Option<f64>,
}

/// The parameters of both FMUs for one run: the study's common ones, then the
/// run's coordinates (and a controller's own parameters over the common ones).
fn coupling_of<'a>(study: &'a Study, point: &RunPoint) -> Coupling<'a> {
    let controller = &study.controllers[point.controller];
    let mut road_parameters: Vec<(&str, Value)> = study
        .road
        .iter()
        .map(|(k, v)| (k.as_str(), v.clone()))
        .collect();
    road_parameters.extend([
        (
            "road_class",
            Value::Integer(study.road_class_number(point.road_class).into()),
        ),
        ("speed", Value::Real(study.speeds[point.speed])),
        ("seed", Value::Integer(study.seeds[point.seed])),
    ]);
    let mut car_parameters: Vec<(&str, Value)> = study
        .quarter_car
        .iter()
        .filter(|(k, _)| !controller.parameters.contains_key(*k))
        .map(|(k, v)| (k.as_str(), v.clone()))
        .collect();
    car_parameters.extend(
        controller
            .parameters
            .iter()
            .map(|(k, v)| (k.as_str(), v.clone())),
    );
    car_parameters.extend([
        ("control", Value::Integer(controller.control)),
        ("kpi_start_time", Value::Real(study.kpi_start_time)),
    ]);
    Coupling {
        road_parameters,
        car_parameters,
        steps: study.steps(),
        step: study.communication_step,
        outputs: &study.kpis,
        road_rates: true,
    }
}

/// The run's coordinates in words, for an error.
pub fn describe(study: &Study, point: &RunPoint) -> String {
    format!(
        "class {} at {} m/s, {}, seed {}",
        study.road_classes[point.road_class],
        study.speeds[point.speed],
        study.controllers[point.controller].name,
        study.seeds[point.seed]
    )
}

/// Runs every run of `study` on `threads` threads (None: one per core).
pub fn run_all(
    fmus: &Fmus,
    study: &Study,
    threads: Option<usize>,
    progress: bool,
) -> Result<(Vec<RunResult>, Timing), String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| e.to_string())?;
    let points = study.runs();
    let bar = if progress {
        ProgressBar::new(points.len() as u64)
    } else {
        ProgressBar::with_draw_target(Some(points.len() as u64), ProgressDrawTarget::hidden())
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .map_err(|e| e.to_string())?,
    );
    let started = Instant::now();
    let cpu_before = process_cpu_seconds();
    let results: Vec<Result<RunResult, String>> = pool.install(|| {
        points
            .par_iter()
            .map(|point| {
                let kpis = coupling::run(fmus, &coupling_of(study, point), |_, _| Ok(()))
                    .map_err(|e| format!("run {}: {e}", describe(study, point)))?;
                bar.inc(1);
                Ok(RunResult {
                    point: *point,
                    kpis,
                })
            })
            .collect()
    });
    bar.finish_and_clear();
    let timing = Timing {
        threads: pool.current_num_threads(),
        wall_seconds: started.elapsed().as_secs_f64(),
        cpu_seconds: cpu_before
            .zip(process_cpu_seconds())
            .map(|(before, after)| after - before),
    };
    Ok((results.into_iter().collect::<Result<_, _>>()?, timing))
}

/// User plus system time of this process, from /proc/self/stat (fields 14 and
/// 15, in the kernel's fixed USER_HZ of 100 ticks per second); None elsewhere.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let after_name = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k - 3)?.parse::<f64>().ok();
    Some((ticks(14)? + ticks(15)?) / 100.0)
}
