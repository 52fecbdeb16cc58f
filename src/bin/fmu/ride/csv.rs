//! `ride.csv`: one row per run, the study's coordinates and the KPIs at full
//! precision (Rust's shortest representation that reads back to the same
//! double, with an exponent where it is shorter), in the study's order.

use super::schedule::RunResult;
use super::study::Study;
use std::fmt::Write;
use std::path::Path;

pub const FILE: &str = "ride.csv";

/// The columns before the KPIs.
pub const COORDINATES: [&str; 5] = ["road_class", "speed", "controller", "control", "seed"];

pub fn text(study: &Study, results: &[RunResult]) -> String {
    let mut out = COORDINATES.join(",");
    for kpi in &study.kpis {
        out.push(',');
        out.push_str(kpi);
    }
    out.push('\n');
    for r in results {
        let p = &r.point;
        let controller = &study.controllers[p.controller];
        write!(
            out,
            "{},{:?},{},{},{}",
            study.road_classes[p.road_class],
            study.speeds[p.speed],
            quoted(&controller.name),
            controller.control,
            study.seeds[p.seed]
        )
        .expect("writing to a String");
        for x in &r.kpis {
            write!(out, ",{x:?}").expect("writing to a String");
        }
        out.push('\n');
    }
    out
}

/// A field as RFC 4180 wants it where it holds a comma, a quote or a line end.
fn quoted(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

pub fn write(dir: &Path, study: &Study, results: &[RunResult]) -> Result<(), String> {
    let path = dir.join(FILE);
    std::fs::write(&path, text(study, results)).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ride::study::RunPoint;

    #[test]
    fn rows_hold_coordinates_and_round_tripping_kpis() {
        let study = Study::parse(
            r#"duration = 1.0
            kpi_start_time = 0.0
            communication_step = 0.5
            road_classes = ["B"]
            speeds = [12.5]
            seeds = [-3]
            kpis = ["a", "b"]
            controllers = [{ name = "sky, hook", control = 1 }]"#,
        )
        .unwrap();
        let kpi = 0.1 + 0.2;
        let results = [RunResult {
            point: RunPoint {
                road_class: 0,
                speed: 0,
                controller: 0,
                seed: 0,
            },
            kpis: vec![kpi, 1e-300],
        }];
        let text = text(&study, &results);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "road_class,speed,controller,control,seed,a,b");
        assert_eq!(
            lines[1],
            "B,12.5,\"sky, hook\",1,-3,0.30000000000000004,1e-300"
        );
        let read_back: f64 = lines[1].rsplit(',').nth(1).unwrap().parse().unwrap();
        assert_eq!(read_back.to_bits(), kpi.to_bits());
    }
}
