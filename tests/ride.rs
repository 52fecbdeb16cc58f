//! `cargo fmu ride` on Road.fmu and QuarterCar.fmu packaged from the library
//! these tests link: a tiny study's CSV, its independence of the number of
//! threads, the same CSV from `fmu ride --fmus` on FMUs packaged before, a
//! bad study file, and the coupling against independent
//! computations (Road's profile from the physics crate; a flat road).
#![allow(dead_code)]

#[path = "../src/bin/fmu/importer.rs"]
mod importer;
#[path = "../src/bin/fmu/plot.rs"]
mod plot;
#[path = "../src/bin/fmu/ride/mod.rs"]
mod ride;
#[path = "../src/bin/fmu/run.rs"]
mod run;

use mr_suspension::models::MODELS;
use mr_suspension::physics::road_profile::spectrum::class_gd_n0;
use mr_suspension::physics::road_profile::{RoadParameters, RoadProfile};
use ride::coupling::{self, Coupling, Fmus};
use ride::study::{Study, Value};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The packaged FMUs are unpacked into a folder named after the process and
/// the model, so the tests that open them take turns.
fn turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

/// A folder with Road.fmu and QuarterCar.fmu of the library cargo built with
/// these tests (beside the test executable in target/<profile>/deps/).
fn fmu_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let exe = std::env::current_exe().unwrap();
        let library = exe.parent().unwrap().join(format!(
            "{}mr_suspension{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        ));
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ride_fmus");
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["Road", "QuarterCar"] {
            let model = MODELS
                .iter()
                .find(|m| m.info.model_identifier == name)
                .unwrap();
            fmu_runtime::packaging::write_fmu(
                &model.info,
                &library,
                &dir.join(format!("{name}.fmu")),
            )
            .unwrap();
        }
        dir
    })
}

fn open() -> Fmus {
    let dir = fmu_dir();
    Fmus::open(&dir.join("Road.fmu"), &dir.join("QuarterCar.fmu")).unwrap()
}

/// 2 runs of 0.6 s: passive and skyhook on a class D road.
const TINY: &str = r#"
duration = 0.6
kpi_start_time = 0.2
communication_step = 1e-3
road_classes = ["D"]
speeds = [25.0]
seeds = [3]
controllers = [
    { name = "passive", control = 0 },
    { name = "skyhook", control = 1, parameters = { k_sky = 7.0 } },
]
"#;

fn results_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn write_study(name: &str, text: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn ride_csv(study: &str, name: &str, threads: usize) -> String {
    let path = write_study(name, study);
    let results = results_dir(name);
    let docs = results.join("docs-untouched");
    ride::ride(fmu_dir(), &path, &results, Some(threads), &docs).unwrap();
    assert!(!docs.exists(), "only the default study updates the docs");
    for plot in ride::DOCS_FIGURES {
        let svg = std::fs::read_to_string(results.join(plot)).unwrap();
        assert!(svg.starts_with("<svg width="), "{plot}");
        assert!(
            svg.contains("viewBox"),
            "{plot}: drawn larger under a viewBox"
        );
    }
    std::fs::read_to_string(results.join(ride::csv::FILE)).unwrap()
}

#[test]
fn a_tiny_study_writes_one_row_per_run_with_finite_kpis() {
    let _turn = turn();
    let csv = ride_csv(TINY, "ride_tiny", 2);
    let study = Study::parse(TINY).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[..5], ride::csv::COORDINATES);
    assert_eq!(
        header[5..],
        study.kpis.iter().map(String::as_str).collect::<Vec<_>>()[..]
    );
    for (line, controller) in lines[1..].iter().zip(["passive,0", "skyhook,1"]) {
        assert!(
            line.starts_with(&format!("D,25.0,{controller},3,")),
            "{line}"
        );
        let kpis: Vec<f64> = line
            .split(',')
            .skip(5)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(kpis.len(), study.kpis.len());
        assert!(kpis.iter().all(|x| x.is_finite() && *x >= 0.0), "{line}");
        // The RMS values of a class D road are not zero.
        assert!(kpis[..3].iter().all(|x| *x > 0.0), "{line}");
    }
}

#[test]
fn the_csv_does_not_depend_on_the_number_of_threads() {
    let _turn = turn();
    let study = TINY
        .replace("speeds = [25.0]", "speeds = [15.0, 30.0]")
        .replace("duration = 0.6", "duration = 0.4");
    let one = ride_csv(&study, "ride_threads_1", 1);
    let two = ride_csv(&study, "ride_threads_2", 2);
    assert_eq!(one.lines().count(), 5);
    assert_eq!(one, two);
}

/// `fmu ride --fmus DIR` runs on FMUs packaged before, without packaging
/// (the Python package's rust engine runs it so on its workers).
#[test]
fn fmu_ride_on_given_fmus_writes_the_csv_of_the_same_study_run_here() {
    let _turn = turn();
    let here = ride_csv(TINY, "ride_here", 1);
    let study = write_study("ride_given_fmus", TINY);
    let results = results_dir("ride_given_fmus");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_fmu"))
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .arg("--out")
        .arg(results.join("not-packaged"))
        .arg("ride")
        .arg(&study)
        .arg("--fmus")
        .arg(fmu_dir())
        .arg("--results")
        .arg(&results)
        .args(["--threads", "1"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(!stdout.contains("packaging"), "{stdout}");
    assert!(!results.join("not-packaged").exists());
    let given = std::fs::read_to_string(results.join(ride::csv::FILE)).unwrap();
    assert_eq!(given, here);
}

#[test]
fn a_bad_study_is_refused_with_its_path_and_key() {
    let _turn = turn();
    let path = write_study("ride_bad", &TINY.replace("seeds = [3]", "seed = [3]"));
    let error = ride::ride(
        fmu_dir(),
        &path,
        &results_dir("ride_bad"),
        Some(1),
        Path::new("docs"),
    )
    .unwrap_err();
    assert!(error.contains("ride_bad.toml"), "{error}");
    assert!(error.contains("seed"), "{error}");
    let path = write_study(
        "ride_missing_output",
        &format!("{TINY}kpis = [\"x_rel\", \"comfort_index\"]\n"),
    );
    let error = ride::ride(
        fmu_dir(),
        &path,
        &results_dir("ride_missing"),
        Some(1),
        Path::new("docs"),
    )
    .unwrap_err();
    assert!(
        error.contains("QuarterCar has no variable comfort_index"),
        "{error}"
    );
}

fn coupling<'a>(road: Vec<(&'a str, Value)>, outputs: &'a [String], steps: usize) -> Coupling<'a> {
    Coupling {
        road_parameters: road,
        car_parameters: vec![("control", Value::Integer(1))],
        steps,
        step: 1e-3,
        outputs,
        road_rates: true,
    }
}

#[test]
fn quarter_car_sees_roads_profile_at_every_communication_point() {
    let _turn = turn();
    let fmus = open();
    let (speed, seed) = (27.5, -11);
    let profile = RoadProfile::new(RoadParameters {
        gd_n0: class_gd_n0(5).unwrap(),
        waviness: 2.0,
        n_min: 0.011,
        n_max: 2.83,
        seed,
        bump: None,
    })
    .unwrap();
    let x_road = fmus.car_variables.real("x_road").unwrap();
    let outputs = ["x_road".to_string()];
    let road = vec![
        ("road_class", Value::Integer(5)),
        ("speed", Value::Real(speed)),
        ("seed", Value::Integer(seed.into())),
    ];
    let mut points = 0;
    let h = 1e-3;
    let last = coupling::run(&fmus, &coupling(road, &outputs, 200), |e, car| {
        // The FMU's time after the step from t_(k-1) = (k-1) h is t_(k-1) + h,
        // which may differ from k h in the last bit.
        let k = (e.t / h).round();
        let fmu_time = if k == 0.0 { 0.0 } else { (k - 1.0) * h + h };
        let (z, slope) = profile.at(speed * fmu_time);
        assert_eq!((e.x_r, e.v_r), (z, speed * slope), "t = {}", e.t);
        assert_eq!(car.real(x_road), e.x_r, "t = {}", e.t);
        points += 1;
        Ok(())
    })
    .unwrap();
    assert_eq!(points, 201);
    assert_eq!(last[0], profile.at(speed * (199.0 * h + h)).0);
}

/// QuarterCar alone, its road inputs left at their start values of 0, with
/// control 1 as `coupling` sets it: `outputs` after `steps` steps of 1 ms.
fn car_alone(fmus: &Fmus, outputs: &[String], steps: usize) -> Vec<f64> {
    let cv = &fmus.car_variables;
    let mut car = fmus.car.instantiate("alone").unwrap();
    cv.set(&mut car, "control", &Value::Integer(1)).unwrap();
    assert_eq!(
        car.setup_experiment(0.0, Some(steps as f64 * 1e-3)),
        importer::OK
    );
    assert_eq!(car.enter_initialization_mode(), importer::OK);
    assert_eq!(car.exit_initialization_mode(), importer::OK);
    for k in 0..steps {
        assert_eq!(car.do_step(k as f64 * 1e-3, 1e-3), importer::OK);
    }
    let vrs: Vec<u32> = outputs.iter().map(|n| cv.real(n).unwrap()).collect();
    let (status, values) = car.get_real(&vrs);
    assert_eq!(status, importer::OK);
    values
}

#[test]
fn a_flat_road_is_the_car_alone() {
    let _turn = turn();
    let fmus = open();
    let study = Study::parse(TINY).unwrap();
    let mut outputs = study.kpis.clone();
    outputs.extend(["x_s", "x_u", "a_s", "f_tire"].map(String::from));
    let road = vec![
        ("road_class", Value::Integer(0)),
        ("Gd_n0", Value::Real(0.0)),
    ];
    let coupled = coupling::run(&fmus, &coupling(road, &outputs, 300), |e, _| {
        assert_eq!((e.x_r, e.v_r, e.a_r), (0.0, 0.0, Some(0.0)));
        Ok(())
    })
    .unwrap();
    // The damper's force at rest is not zero (its hysteresis), so the car
    // settles and the KPIs are small but not zero: the coupling must add
    // nothing to that, bit for bit.
    let alone = car_alone(&fmus, &outputs, 300);
    assert_eq!(coupled, alone, "{outputs:?}");
    assert!(coupled.iter().all(|x| x.is_finite()));
}

/// x_s at every communication point of a class D run at 30 m/s, skyhook.
fn sprung_displacement(fmus: &Fmus, step: f64, steps: usize, road_rates: bool) -> Vec<f64> {
    let x_s = fmus.car_variables.real("x_s").unwrap();
    let road = vec![
        ("road_class", Value::Integer(4)),
        ("speed", Value::Real(30.0)),
        ("seed", Value::Integer(5)),
    ];
    let mut trace = Vec::new();
    // A tight solver tolerance, so the input's extrapolation is what differs.
    let run = Coupling {
        step,
        road_rates,
        car_parameters: vec![
            ("control", Value::Integer(1)),
            ("tolerance", Value::Real(1e-10)),
        ],
        ..coupling(road, &[], steps)
    };
    coupling::run(fmus, &run, |_, car| {
        trace.push(car.real(x_s));
        Ok(())
    })
    .unwrap();
    trace
}

#[test]
fn roads_acceleration_brings_the_run_closer_to_a_fine_step() {
    let _turn = turn();
    let fmus = open();
    // A tenth of the step, with Road's dv_r/dt: the reference at every tenth point.
    let fine = sprung_displacement(&fmus, 1e-4, 2500, true);
    let reference: Vec<f64> = fine.iter().step_by(10).copied().collect();
    let error = |trace: Vec<f64>| {
        trace
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let with_rates = error(sprung_displacement(&fmus, 1e-3, 250, true));
    let without = error(sprung_displacement(&fmus, 1e-3, 250, false));
    let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "x_s error against h / 10: {with_rates:.3e} m with dv_r/dt, {without:.3e} m without (of {scale:.3e} m)"
    );
    // Measured: 2.2e-7 m against 4.9e-7 m.
    assert!(with_rates < 0.6 * without, "{with_rates} against {without}");
}

#[test]
fn the_kpi_window_starts_at_the_studys_kpi_start_time() {
    let _turn = turn();
    let fmus = open();
    let x_rel = fmus.car_variables.real("x_rel").unwrap();
    let road = vec![
        ("road_class", Value::Integer(4)),
        ("speed", Value::Real(25.0)),
        ("seed", Value::Integer(3)),
    ];
    let outputs = ["x_rel_rms".to_string()];
    let start = 0.2;
    let mut run = coupling(road, &outputs, 600);
    run.car_parameters
        .push(("kpi_start_time", Value::Real(start)));
    let mut samples = Vec::new();
    let kpi = coupling::run(&fmus, &run, |e, car| {
        samples.push((e.t, car.real(x_rel)));
        Ok(())
    })
    .unwrap()[0];
    // The trapezoidal mean square of the 1 ms samples: the KPI integrates over
    // the solver's own points, which differ from these by the sampling.
    let rms = |from: f64| {
        let window: Vec<f64> = samples
            .iter()
            .filter(|(t, _)| *t >= from - 1e-9)
            .map(|(_, x)| x * x)
            .collect();
        let sum: f64 = window.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum();
        (sum / (window.len() - 1) as f64).sqrt()
    };
    let (windowed, whole) = (rms(start), rms(0.0));
    println!(
        "x_rel_rms {kpi:.5e} m; samples from {start} s {windowed:.5e} m, from 0 {whole:.5e} m"
    );
    assert!(
        (kpi / windowed - 1.0).abs() < 0.01,
        "{kpi} against {windowed}"
    );
    assert!(
        (whole / windowed - 1.0).abs() > 0.03,
        "the window matters here"
    );
}
