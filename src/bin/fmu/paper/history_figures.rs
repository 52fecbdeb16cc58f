//! Figs. 5-8's files: the shown cycles of the time histories as CSV and as
//! SVG plots.

use crate::histories::{
    CASES, HYSTERETIC, History, LOW_GAIN, MEAN, WEAK_FILTER, model_name, shown,
};
use crate::plot::{Panel, Series, color, plot, stairs};
use crate::run::Sample;
use crate::summary::format::{conditions, ms};
use crate::transmissibility::STEP;
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;
use std::path::Path;

/// The Fig. 8 plot (a skyhook run's acceleration and current), which
/// QuarterCar's documentation shows.
pub const FIG8_SVG: &str = "fig8_gain.svg";

fn points(rows: &[Sample], value: fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t, value(r))).collect()
}

/// A CSV column: the case, the variable's name, the variable.
type Column = (usize, &'static str, fn(&Sample) -> f64);

/// One CSV of the shown cycles: t, then one column per (case, variable).
fn write_csv(path: &Path, columns: &[Column], histories: &[History]) -> Result<(), String> {
    let mut text = String::from("t_s");
    for (case, name, _) in columns {
        write!(text, ",{name}_{}", CASES[*case].key()).unwrap();
    }
    text.push('\n');
    let data: Vec<&[Sample]> = columns
        .iter()
        .map(|(case, _, _)| shown(histories, *case))
        .collect::<Result<_, _>>()?;
    for k in 0..data[0].len() {
        write!(text, "{:.3}", data[0][k].t).unwrap();
        for ((_, _, value), rows) in columns.iter().zip(&data) {
            write!(text, ",{}", value(&rows[k])).unwrap();
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Sprung acceleration of a run: the 1 ms samples, and thin lines through
/// the extremes the solver met in each step (where the spikes show).
fn acceleration(panel: &mut Panel, rows: &[Sample], label: &str, k: usize) {
    panel
        .series
        .push(Series::line(label, points(rows, |r| r.a_s), color(k)));
    panel.series.push(
        Series::line(
            format!("{label}: extremes within each {} step", ms(STEP)),
            points(rows, |r| r.a_s_max),
            color(k),
        )
        .thin(1, 0.45),
    );
    panel.series.push(
        Series::line("", points(rows, |r| r.a_s_min), color(k))
            .thin(1, 0.45)
            .unlabelled(),
    );
}

const TIME: &str = "time (s)";

pub fn write_figures(results: &Path, histories: &[History]) -> Result<(), String> {
    let hyst = shown(histories, HYSTERETIC)?;
    let mean_rows = shown(histories, MEAN)?;
    let weak = shown(histories, WEAK_FILTER)?;
    let low_gain = shown(histories, LOW_GAIN)?;
    let conditions = conditions();
    let hysteretic = model_name(CASES[HYSTERETIC].hysteresis);
    let mean_model = model_name(CASES[MEAN].hysteresis);
    let k = |case: usize| format!("k = {}", CASES[case].k_sky);
    let f_c = |case: usize| format!("f_c = {} Hz", CASES[case].f_c);

    // Fig. 5: control logic and current, mean vs hysteretic.
    write_csv(
        &results.join("fig5_control.csv"),
        &[
            (MEAN, "control_state", |r| r.control_state as f64),
            (MEAN, "i_A", |r| r.i),
            (HYSTERETIC, "control_state", |r| r.control_state as f64),
            (HYSTERETIC, "i_A", |r| r.i),
        ],
        histories,
    )?;
    let state = |rows: &[Sample], label: &str, k: usize| {
        let mut p = Panel::new(
            format!("(a) control logic, {label}"),
            TIME,
            "control_state (0 off, 1 on, 2 locked)",
        );
        p.y_range = Some((-0.2, 2.2));
        p.series.push(Series::line(
            label,
            stairs(&points(rows, |r| r.control_state as f64)),
            color(k),
        ));
        p
    };
    let mut current = Panel::new("(b) control current", TIME, "i (A)");
    current.series.push(Series::line(
        mean_model,
        points(mean_rows, |r| r.i),
        color(0),
    ));
    current
        .series
        .push(Series::line(hysteretic, points(hyst, |r| r.i), color(1)));
    plot(
        &results.join("fig5_control.svg"),
        &format!(
            "Fig. 5: control logic and current, mean vs hysteretic damper ({conditions} {})",
            k(HYSTERETIC)
        ),
        &[
            state(mean_rows, mean_model, 0),
            state(hyst, hysteretic, 1),
            current,
        ],
        (3, 1),
        (1100, 1100),
    )?;

    // Fig. 6: sprung and relative velocity, mean vs hysteretic.
    write_csv(
        &results.join("fig6_velocities.csv"),
        &[
            (MEAN, "x_road_m", |r| r.x_road),
            (MEAN, "v_s_m_per_s", |r| r.v_s),
            (MEAN, "v_rel_m_per_s", |r| r.v_rel),
            (MEAN, "f_N", |r| r.f),
            (HYSTERETIC, "v_s_m_per_s", |r| r.v_s),
            (HYSTERETIC, "v_rel_m_per_s", |r| r.v_rel),
            (HYSTERETIC, "f_N", |r| r.f),
        ],
        histories,
    )?;
    let mut panels = Vec::new();
    for (name, y, value) in [
        (
            "(a) sprung-mass velocity",
            "v_s (m/s)",
            (|r: &Sample| r.v_s) as fn(&Sample) -> f64,
        ),
        (
            "(b) suspension relative velocity (compression positive)",
            "v_rel (m/s)",
            |r: &Sample| r.v_rel,
        ),
    ] {
        let mut p = Panel::new(name, TIME, y);
        p.series
            .push(Series::line(mean_model, points(mean_rows, value), color(0)));
        p.series
            .push(Series::line(hysteretic, points(hyst, value), color(1)));
        panels.push(p);
    }
    plot(
        &results.join("fig6_velocities.svg"),
        &format!(
            "Fig. 6: responses with mean and hysteretic damping ({conditions} {})",
            k(HYSTERETIC)
        ),
        &panels,
        (2, 1),
        (1100, 800),
    )?;

    // Fig. 7: the peak-velocity filter.
    write_csv(
        &results.join("fig7_filter.csv"),
        &[
            (HYSTERETIC, "v_m_raw_m_per_s", |r| r.v_m_raw),
            (HYSTERETIC, "v_m_m_per_s", |r| r.v_m),
            (HYSTERETIC, "a_s_m_per_s2", |r| r.a_s),
            (HYSTERETIC, "a_s_min_m_per_s2", |r| r.a_s_min),
            (HYSTERETIC, "a_s_max_m_per_s2", |r| r.a_s_max),
            (WEAK_FILTER, "v_m_m_per_s", |r| r.v_m),
            (WEAK_FILTER, "a_s_m_per_s2", |r| r.a_s),
            (WEAK_FILTER, "a_s_min_m_per_s2", |r| r.a_s_min),
            (WEAK_FILTER, "a_s_max_m_per_s2", |r| r.a_s_max),
        ],
        histories,
    )?;
    let mut vm = Panel::new(
        format!(
            "(a) peak velocity: eq. 6 before the filter vs after it (same run, {})",
            f_c(HYSTERETIC)
        ),
        TIME,
        "v_m (m/s)",
    );
    vm.legend = SeriesLabelPosition::UpperLeft;
    vm.series.push(
        Series::line(
            "eq. 6 without the filter (v_m_raw)",
            points(hyst, |r| r.v_m_raw),
            color(0),
        )
        .thin(1, 1.0),
    );
    vm.series.push(Series::line(
        format!("filtered, {} (v_m)", f_c(HYSTERETIC)),
        points(hyst, |r| r.v_m),
        color(1),
    ));
    vm.series.push(Series::line(
        format!(
            "filtered, {} (v_m of the weak-filter run)",
            f_c(WEAK_FILTER)
        ),
        points(weak, |r| r.v_m),
        color(2),
    ));
    let mut acc = Panel::new(
        "(b) sprung acceleration: default filter vs a much weaker one (the FMU cannot run without a filter)",
        TIME,
        "a_s (m/s2)",
    );
    acc.legend = SeriesLabelPosition::LowerRight;
    acceleration(&mut acc, hyst, &f_c(HYSTERETIC), 1);
    acceleration(
        &mut acc,
        weak,
        &format!("{} (stand-in for no filter)", f_c(WEAK_FILTER)),
        2,
    );
    plot(
        &results.join("fig7_filter.svg"),
        &format!(
            "Fig. 7: the peak-velocity filter ({conditions} {}, {hysteretic})",
            k(HYSTERETIC)
        ),
        &[vm, acc],
        (2, 1),
        (1100, 900),
    )?;

    // Fig. 8: gain 3 vs 7.
    write_csv(
        &results.join("fig8_gain.csv"),
        &[
            (LOW_GAIN, "a_s_m_per_s2", |r| r.a_s),
            (LOW_GAIN, "a_s_min_m_per_s2", |r| r.a_s_min),
            (LOW_GAIN, "a_s_max_m_per_s2", |r| r.a_s_max),
            (LOW_GAIN, "i_A", |r| r.i),
            (HYSTERETIC, "a_s_m_per_s2", |r| r.a_s),
            (HYSTERETIC, "a_s_min_m_per_s2", |r| r.a_s_min),
            (HYSTERETIC, "a_s_max_m_per_s2", |r| r.a_s_max),
            (HYSTERETIC, "i_A", |r| r.i),
        ],
        histories,
    )?;
    let mut acc = Panel::new("(a) sprung acceleration", TIME, "a_s (m/s2)");
    acc.legend = SeriesLabelPosition::LowerRight;
    acceleration(&mut acc, low_gain, &k(LOW_GAIN), 0);
    acceleration(&mut acc, hyst, &k(HYSTERETIC), 1);
    let mut current = Panel::new("(b) control current", TIME, "i (A)");
    current.series.push(Series::line(
        k(LOW_GAIN),
        points(low_gain, |r| r.i),
        color(0),
    ));
    current
        .series
        .push(Series::line(k(HYSTERETIC), points(hyst, |r| r.i), color(1)));
    plot(
        &results.join(FIG8_SVG),
        &format!("Fig. 8: influence of the skyhook gain ({conditions}, {hysteretic})"),
        &[acc, current],
        (2, 1),
        (1100, 900),
    )?;
    Ok(())
}
