//! Fig. 9's files: the sweep as CSV (every run, both windows) and the
//! transmissibility curves as SVG.

use crate::histories::model_name;
use crate::plot::{Panel, Series, color, plot};
use crate::summary::format::{cm, ms};
use crate::transmissibility::{
    AMPLITUDES, CONTROLLERS, MEASURES, Measure, STEADY_TOLERANCE, STEP, Sweep, curves,
};
use mr_suspension::models::quarter_car::Variables;
use plotters::prelude::{BLACK, SeriesLabelPosition};
use std::fmt::Write as _;
use std::path::Path;

/// The Fig. 9 plot, which the README and QuarterCar's documentation show.
pub const FIG9_SVG: &str = "fig9_transmissibility.svg";

/// The CSV and the plot.
pub fn write_fig9(results: &Path, sweep: &Sweep) -> Result<(), String> {
    write_csv(&results.join("fig9_transmissibility.csv"), sweep)?;
    plot_sweep(&results.join(FIG9_SVG), sweep)
}

/// A panel's name for each measure.
fn caption(measure: Measure) -> String {
    match measure {
        Measure::PeakToPeak => "peak-to-peak (a_s_max/a_s_min, solver points)".into(),
        Measure::FirstHarmonic => format!("first harmonic ({} samples)", ms(STEP)),
    }
}

fn write_csv(path: &Path, sweep: &Sweep) -> Result<(), String> {
    let mut text = String::from(
        "controller,amplitude_m,frequency_Hz,window_cycles,p2p_ratio,p2p_ratio_window1,p2p_change,h1_ratio,h1_ratio_window1,h1_change,v_m_window1,v_m_window2,switches_per_cycle,steady,comm_steps,internal_steps,events,run_seconds,error\n",
    );
    for (c, a) in curves() {
        for p in sweep.curve(c, a) {
            writeln!(
                    text,
                    "{},{},{:.6},{},{:.6},{:.6},{:.5},{:.6},{:.6},{:.5},{:.4},{:.4},{:.2},{},{},{},{},{:.3},{}",
                    CONTROLLERS[c].name,
                    a,
                    p.frequency,
                    p.cycles,
                    p.p2p[1],
                    p.p2p[0],
                    p.p2p_change(),
                    p.h1[1],
                    p.h1[0],
                    p.h1_change(),
                    p.v_m[0],
                    p.v_m[1],
                    p.switches_per_cycle,
                    p.steady(),
                    p.steps,
                    p.internal_steps,
                    p.events,
                    p.seconds,
                    p.error.as_deref().unwrap_or("").replace([',', '\n'], ";"),
                )
                .unwrap();
        }
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn plot_sweep(path: &Path, sweep: &Sweep) -> Result<(), String> {
    // One y range for all four panels, so that they compare at a glance.
    let values: Vec<f64> = sweep
        .points
        .iter()
        .flat_map(|p| [p.p2p_ratio(), p.h1_ratio()])
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min) / 1.3;
    let hi = values.iter().copied().fold(0.0, f64::max) * 1.3;
    let mut panels = Vec::new();
    for m in MEASURES {
        let measure = m.value();
        for a in AMPLITUDES {
            let mut panel = Panel::new(
                format!("{}, A = {}", caption(m), cm(a)),
                "road frequency (Hz)",
                "sprung acceleration transmissibility",
            );
            panel.log_x = true;
            panel.log_y = true;
            panel.y_range = Some((lo, hi));
            panel.legend = SeriesLabelPosition::LowerLeft;
            for (c, controller) in CONTROLLERS.iter().enumerate() {
                let curve = sweep.curve(c, a);
                panel.series.push(
                    Series::line(
                        controller.name.as_str(),
                        curve.iter().map(|p| (p.frequency, measure(p))).collect(),
                        color(c),
                    )
                    .with_dots(),
                );
                panel.crosses.extend(
                    curve
                        .iter()
                        .filter(|p| !p.steady())
                        .map(|p| (p.frequency, measure(p), BLACK)),
                );
            }
            panels.push(panel);
        }
    }
    plot(
        path,
        &format!(
            "Fig. 9: sprung-mass acceleration transmissibility, {} damper (x: not steady, two windows differ by > {:.0} %)",
            model_name(Variables::default().hysteresis),
            100.0 * STEADY_TOLERANCE
        ),
        &panels,
        (2, 2),
        (1300, 1000),
    )
}
