//! `cargo bench --bench fig9_sweep`: the whole Fig. 9 sweep of `cargo fmu
//! paper` (2 amplitudes x 3 controllers x 62 frequencies, about 4.9 million
//! 1 ms steps) through QuarterCar.fmu's C API, on one core. It takes minutes:
//! criterion needs ten samples.

#![allow(dead_code)]

#[path = "../src/bin/fmu/importer.rs"]
mod importer;
#[path = "../src/bin/fmu/measure.rs"]
mod measure;
#[path = "../src/bin/fmu/plot.rs"]
mod plot;
#[path = "../src/bin/fmu/run.rs"]
mod run;
#[path = "../src/bin/fmu/transmissibility.rs"]
mod transmissibility;

use criterion::{Criterion, criterion_group, criterion_main};
use mr_suspension::models::MODELS;

fn sweep(c: &mut Criterion) {
    // Package QuarterCar.fmu from the library cargo just built (in deps/).
    let exe = std::env::current_exe().unwrap();
    let library = exe.parent().unwrap().join("libmr_suspension.so");
    let dir = std::env::temp_dir().join(format!("mr-suspension-bench-{}", std::process::id()));
    let fmu_path = dir.join("QuarterCar.fmu");
    let model = MODELS
        .iter()
        .find(|m| m.info.model_identifier == "QuarterCar")
        .unwrap();
    fmu_runtime::packaging::write_fmu(&model.info, &library, &fmu_path).unwrap();
    let fmu = run::unpack(&fmu_path).unwrap();
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();

    let mut group = c.benchmark_group("Fig. 9");
    group.sample_size(10);
    group.bench_function("whole sweep, one core", |b| {
        b.iter(|| one_core.install(|| transmissibility::sweep(&fmu, transmissibility::PLAN).steps))
    });
    group.finish();
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(benches, sweep);
criterion_main!(benches);
