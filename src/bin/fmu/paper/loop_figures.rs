//! Fig. 3's files: the force-velocity loops as CSV and as SVG plots.

use super::damper_loops::{AMPLITUDE, FIG3A_FREQUENCY, FIG3B_CURRENT, Loop};
use crate::plot::{configure_mesh, draw_legend, font, legend_line, px, write_svg};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The Fig. 3a plot, which the README and MRDamper's documentation show.
pub const FIG3A_SVG: &str = "fig3a_force_velocity.svg";
/// The Fig. 3b plot, which MRDamper's documentation shows.
pub const FIG3B_SVG: &str = "fig3b_force_velocity.svg";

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
        &results.join(FIG3B_SVG),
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
    let (mut v_lo, mut v_hi, mut f_lo, mut f_hi) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (v, f) in loops.iter().flat_map(|l| l.points.iter()) {
        v_lo = v_lo.min(*v);
        v_hi = v_hi.max(*v);
        f_lo = f_lo.min(*f);
        f_hi = f_hi.max(*f);
    }
    let margin = |lo: f64, hi: f64| 0.05 * (hi - lo);
    write_svg(path, (800, 560), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, font(20))
            .margin(px(12))
            .x_label_area_size(px(40))
            .y_label_area_size(px(60))
            .build_cartesian_2d(
                (v_lo - margin(v_lo, v_hi))..(v_hi + margin(v_lo, v_hi)),
                (f_lo - margin(f_lo, f_hi))..(f_hi + margin(f_lo, f_hi)),
            )
            .map_err(|e| e.to_string())?;
        configure_mesh(
            &mut chart,
            "relative velocity v (m/s), compression positive",
            "damper force f (N)",
            (RGBColor(200, 200, 200), RGBColor(238, 238, 238)),
        )?;
        for (k, l) in loops.iter().enumerate() {
            let style = Palette99::pick(k).to_rgba().stroke_width(px(2));
            chart
                .draw_series(LineSeries::new(l.points.iter().copied(), style))
                .map_err(|e| e.to_string())?
                .label(l.label.clone())
                .legend(legend_line(style));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}
