//! Fig. 3's files: the force-velocity loops as CSV and as SVG plots.

use super::damper_loops::{AMPLITUDE, FIG3A_FREQUENCY, FIG3B_CURRENT, Loop};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The Fig. 3a plot, which the README shows.
pub const FIG3A_SVG: &str = "fig3a_force_velocity.svg";

/// Fig. 3a: the loops at each current.
pub fn write_fig3a(results: &Path, loops: &[Loop]) -> Result<(), String> {
    write_csv(
        &results.join("fig3a_force_velocity.csv"),
        "current,v_m_per_s,f_N",
        loops,
    )?;
    plot_loops(
        &results.join(FIG3A_SVG),
        &format!(
            "Fig. 3a: MR damper, {} mm at {FIG3A_FREQUENCY} Hz",
            AMPLITUDE * 1e3
        ),
        loops,
    )
}

/// Fig. 3b: the loops at each frequency.
pub fn write_fig3b(results: &Path, loops: &[Loop]) -> Result<(), String> {
    write_csv(
        &results.join("fig3b_force_velocity.csv"),
        "frequency,v_m_per_s,f_N",
        loops,
    )?;
    plot_loops(
        &results.join("fig3b_force_velocity.svg"),
        &format!(
            "Fig. 3b: MR damper, {} mm at {FIG3B_CURRENT} A",
            AMPLITUDE * 1e3
        ),
        loops,
    )
}

fn write_csv(path: &Path, header: &str, loops: &[Loop]) -> Result<(), String> {
    let mut text = String::new();
    writeln!(text, "{header}").unwrap();
    for l in loops {
        for (v, f) in &l.points {
            writeln!(text, "{},{v},{f}", l.label).unwrap();
        }
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn plot_loops(path: &Path, title: &str, loops: &[Loop]) -> Result<(), String> {
    let root = SVGBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (mut v_lo, mut v_hi, mut f_lo, mut f_hi) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (v, f) in loops.iter().flat_map(|l| l.points.iter()) {
        v_lo = v_lo.min(*v);
        v_hi = v_hi.max(*v);
        f_lo = f_lo.min(*f);
        f_hi = f_hi.max(*f);
    }
    let margin = |lo: f64, hi: f64| 0.05 * (hi - lo);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (v_lo - margin(v_lo, v_hi))..(v_hi + margin(v_lo, v_hi)),
            (f_lo - margin(f_lo, f_hi))..(f_hi + margin(f_lo, f_hi)),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("relative velocity v (m/s), compression positive")
        .y_desc("damper force f (N)")
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, l) in loops.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(
                l.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(l.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
