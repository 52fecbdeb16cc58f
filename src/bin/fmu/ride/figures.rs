//! The study's SVG plots, from the seed means: comfort against road holding
//! per controller (the classic trade-off, one panel per road class, each
//! controller a line through its speeds), and every KPI against speed. They
//! are drawn with plot.rs, at four times their size under a viewBox, so the
//! lines are placed to a quarter of a pixel.

use super::means::Mean;
use super::study::Study;
use crate::plot::{Panel, Series, color, plot};
use plotters::prelude::SeriesLabelPosition;
use std::path::{Path, PathBuf};

/// The trade-off's axes: road holding across, comfort up.
pub const TRADE_OFF: (&str, &str) = ("tire_load_ratio_rms", "a_s_wk_rms");
pub const TRADE_OFF_SVG: &str = "ride_trade_off.svg";
pub const SPEED_SVG: &str = "ride_speed.svg";

/// A KPI's axis label: its name and unit, where the name is one of QuarterCar's KPIs.
fn label(kpi: &str) -> String {
    let unit = match kpi {
        "a_s_wk_rms" | "a_s_wk" => " (m/s2)",
        "x_rel_rms" | "x_rel_max_abs" => " (m)",
        "lift_off_time" => " (s)",
        _ => "",
    };
    format!("{kpi}{unit}")
}

fn points(
    means: &[Mean],
    road_class: usize,
    controller: usize,
    xy: impl Fn(&Mean) -> (f64, f64),
) -> Vec<(f64, f64)> {
    means
        .iter()
        .filter(|m| m.road_class == road_class && m.controller == controller)
        .map(xy)
        .collect()
}

/// A controller's line; `legend`: with its legend entry (only the first
/// panel of a figure has the legend, the colours are the same in all).
fn series(study: &Study, controller: usize, points: Vec<(f64, f64)>, legend: bool) -> Series {
    let line = Series::line(
        study.controllers[controller].name.clone(),
        points,
        color(controller),
    )
    .with_dots();
    if legend { line } else { line.unlabelled() }
}

/// Writes the plots into `dir` and returns their paths (no trade-off plot
/// where the study does not report both of its KPIs).
pub fn write(dir: &Path, study: &Study, means: &[Mean]) -> Result<Vec<PathBuf>, String> {
    let index = |name: &str| study.kpis.iter().position(|k| k == name);
    let classes = study.road_classes.len();
    let mut written = Vec::new();
    if let (Some(x), Some(y)) = (index(TRADE_OFF.0), index(TRADE_OFF.1)) {
        let panels: Vec<Panel> = (0..classes)
            .map(|class| {
                let mut panel = Panel::new(
                    format!(
                        "Class {} road, {} to {} m/s",
                        study.road_classes[class],
                        first(&study.speeds),
                        last(&study.speeds)
                    ),
                    &label(TRADE_OFF.0),
                    &label(TRADE_OFF.1),
                );
                panel.legend = SeriesLabelPosition::LowerRight;
                panel.series = (0..study.controllers.len())
                    .map(|c| {
                        series(
                            study,
                            c,
                            points(means, class, c, |m| (m.kpis[x], m.kpis[y])),
                            class == 0,
                        )
                    })
                    .collect();
                panel
            })
            .collect();
        let path = dir.join(TRADE_OFF_SVG);
        plot(
            &path,
            "Comfort against road holding: seed means, each line through the speeds",
            &panels,
            (1, classes),
            (460 * classes as u32, 420),
        )?;
        written.push(path);
    }
    let mut panels = Vec::new();
    for (k, kpi) in study.kpis.iter().enumerate() {
        for class in 0..classes {
            let mut panel = Panel::new(
                format!("{kpi}, class {}", study.road_classes[class]),
                "speed (m/s)",
                &label(kpi),
            );
            panel.legend = SeriesLabelPosition::UpperLeft;
            panel.series = (0..study.controllers.len())
                .map(|c| {
                    let speeds = &study.speeds;
                    series(
                        study,
                        c,
                        points(means, class, c, |m| (speeds[m.speed], m.kpis[k])),
                        k == 0 && class == 0,
                    )
                })
                .collect();
            // A KPI that is zero throughout (no lift-off on a smooth road) gets
            // an axis of its own rather than one of rounding width.
            if panel
                .series
                .iter()
                .flat_map(|s| &s.points)
                .all(|p| p.1 == 0.0)
            {
                panel.y_range = Some((0.0, 1.0));
            }
            panels.push(panel);
        }
    }
    let path = dir.join(SPEED_SVG);
    plot(
        &path,
        "KPIs against speed: seed means",
        &panels,
        (study.kpis.len(), classes),
        (420 * classes as u32, 300 * study.kpis.len() as u32),
    )?;
    written.push(path);
    Ok(written)
}

fn first(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::INFINITY, f64::min)
}

fn last(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}
