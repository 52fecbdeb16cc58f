//! summary.md, the written results of the quarter car: how Fig. 9 was
//! measured, its resonance and transmissibility tables, the unsteady and the
//! long runs, how much the spikes weigh, and the Figs. 5-8 measures. The
//! claims section is in `claims_section`, the console lines in `console`.
//!
//! Definitions: docs/MODEL.md#transmissibility-fig-9.

mod claims_section;
pub mod console;
pub mod format;

use crate::histories::{self as hist, CASES, HF_ABOVE_HARMONIC, History, model_name};
use crate::paper::sweep_analysis::{
    DOMINANCE_BANDS, MODE_SPLIT, Resonance, linear_modes, most_switching, spike_dominance,
};
use crate::transmissibility::{
    AMPLITUDES, CONTROL_PASSIVE, CONTROL_SKYHOOK, CONTROLLERS, LONG_STOP, LongRun, Measure,
    PASSIVE_HIGH, PASSIVE_LOW, Point, SKYHOOK, SPRUNG_MODE, STEADY_TOLERANCE, STEP, Sweep,
    UNSPRUNG_MODE, curves,
};
use format::{cm, conditions, curve, describe, ms, slow_period, span};
use mr_suspension::models::quarter_car::Variables;
use std::fmt::Write as _;
use std::path::Path;

pub struct Timing {
    pub figures_seconds: f64,
}

/// Writes summary.md from the sweep, its resonances (`rs`, from
/// `sweep_analysis::resonances`), the long runs and the time histories.
pub fn write(
    path: &Path,
    sweep: &Sweep,
    rs: &[Resonance],
    long: &[LongRun],
    histories: &[History],
    timing: &Timing,
) -> Result<(), String> {
    let mut s = String::new();
    write_method(&mut s, sweep, timing);
    write_resonances(&mut s, rs);
    write_at_paper_frequencies(&mut s, sweep);
    write_unsteady(&mut s, sweep, long);
    write_spikes(&mut s, sweep);
    write_histories(&mut s, histories);
    claims_section::write(&mut s, sweep, rs, histories);
    std::fs::write(path, s).map_err(|e| format!("{}: {e}", path.display()))
}

fn write_method(s: &mut String, sweep: &Sweep, timing: &Timing) {
    let plan = sweep.plan;
    let declared = Variables::default();
    let (f1, f2) = linear_modes();
    writeln!(
        s,
        "# Quarter car through QuarterCar.fmu: Figs. 5-9 of the paper\n"
    )
    .unwrap();
    writeln!(
        s,
        "Written by `cargo fmu paper`. Every number below comes from QuarterCar.fmu's C API with its default parameters (Table 1 damper, {}, f_c = {} Hz, tolerance {:e}) unless stated; nothing was tuned towards the paper. Communication step {}.\n",
        model_name(declared.hysteresis),
        declared.f_c,
        declared.tolerance,
        ms(STEP)
    )
    .unwrap();
    writeln!(s, "## Fig. 9: how the transmissibility was measured\n").unwrap();
    writeln!(
        s,
        "- Road x_i = A sin(2 pi f t), A = {}, {} frequencies from {} to {} Hz ({} log-spaced, plus {SPRUNG_MODE} and {UNSPRUNG_MODE} Hz); passive {} A and {} A (control = {CONTROL_PASSIVE}) and skyhook k = {} A.s/m (control = {CONTROL_SKYHOOK}).",
        AMPLITUDES.map(cm).join(" and "),
        sweep.frequencies.len(),
        plan.lowest,
        plan.highest,
        plan.log_frequencies,
        CONTROLLERS[PASSIVE_LOW].i_passive,
        CONTROLLERS[PASSIVE_HIGH].i_passive,
        CONTROLLERS[SKYHOOK].k_sky
    )
    .unwrap();
    writeln!(
        s,
        "- Each run starts at rest; the first {:.0} s (rounded up to whole cycles) are discarded, then two consecutive windows of max({}, ceil(f x {:.0} s)) whole cycles are measured. The values reported are those of the second window; a point is flagged *unsteady* where the two windows differ by more than {:.0} % in either measure.",
        plan.settle,
        plan.min_cycles,
        plan.min_window,
        100.0 * STEADY_TOLERANCE
    )
    .unwrap();
    writeln!(s, "- **peak-to-peak** = (max a_s_max - min a_s_min over the window) / (2 A w^2): the FMU's a_s_max/a_s_min hold the extremes of the sprung acceleration at the solver's own points in each communication step, so switching spikes are included, not sampled.").unwrap();
    writeln!(s, "- **first harmonic** = |Fourier coefficient of a_s at f| (a_s sampled at the {} communication points, whole cycles) / (A w^2): robust to the spikes.", ms(STEP)).unwrap();
    writeln!(
        s,
        "- Resonance = the largest local maximum (above both grid neighbours) of a curve below {MODE_SPLIT} Hz (sprung) and above it (unsprung), refined by a parabola in log f through it and its neighbours; *none* where the curve has no local maximum in the band. Where the run at the peak was not steady, the peak is marked so.",
    )
    .unwrap();
    writeln!(
        s,
        "- For reference, the undamped linear modes of the model's masses and springs are {f1:.2} Hz and {f2:.2} Hz.\n"
    )
    .unwrap();
    writeln!(
        s,
        "Sweep: {} runs, {} communication steps, {:.1} s wall on {} thread(s); whole `cargo fmu paper` figure work (Figs. 3 and 5-9): {:.1} s.\n",
        sweep.points.len(),
        sweep.steps,
        sweep.wall_seconds,
        sweep.threads,
        timing.figures_seconds
    )
    .unwrap();
}

fn write_resonances(s: &mut String, rs: &[Resonance]) {
    writeln!(s, "## Resonance frequencies\n").unwrap();
    writeln!(s, "Frequency (transmissibility at the grid peak).\n").unwrap();
    writeln!(
        s,
        "| controller | A | measure | sprung mode | unsprung mode |"
    )
    .unwrap();
    writeln!(s, "|---|---|---|---|---|").unwrap();
    for r in rs {
        writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            CONTROLLERS[r.controller].name,
            cm(r.amplitude),
            r.measure.name(),
            describe(&r.peaks[0], r.steady[0]),
            describe(&r.peaks[1], r.steady[1])
        )
        .unwrap();
    }
}

fn write_at_paper_frequencies(s: &mut String, sweep: &Sweep) {
    let (f1, f2) = (SPRUNG_MODE, UNSPRUNG_MODE);
    writeln!(s, "\n## Transmissibility at {f1} Hz and {f2} Hz\n").unwrap();
    writeln!(
        s,
        "| controller | A | p2p {f1} Hz | H1 {f1} Hz | p2p {f2} Hz | H1 {f2} Hz |"
    )
    .unwrap();
    writeln!(s, "|---|---|---|---|---|---|").unwrap();
    let cell = |p: Option<&Point>, m: Measure| match p {
        Some(p) if p.error.is_none() => format!(
            "{:.3}{}",
            m.value()(p),
            if p.steady() { "" } else { " (unsteady)" }
        ),
        Some(_) => "failed".into(),
        None => "-".into(),
    };
    for (c, a) in curves() {
        let p1 = sweep.at(c, a, f1);
        let p2 = sweep.at(c, a, f2);
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            CONTROLLERS[c].name,
            cm(a),
            cell(p1, Measure::PeakToPeak),
            cell(p1, Measure::FirstHarmonic),
            cell(p2, Measure::PeakToPeak),
            cell(p2, Measure::FirstHarmonic)
        )
        .unwrap();
    }
}

fn write_unsteady(s: &mut String, sweep: &Sweep, long: &[LongRun]) {
    writeln!(s, "\n## Runs that were not steady or failed\n").unwrap();
    let unsteady = sweep.unsteady();
    if unsteady.is_empty() {
        writeln!(s, "None.").unwrap();
    } else {
        writeln!(s, "| controller | A | f (Hz) | p2p window 1 -> 2 | H1 window 1 -> 2 | mean v_m window 1 -> 2 (m/s) | switches/cycle | error |").unwrap();
        writeln!(s, "|---|---|---|---|---|---|---|---|").unwrap();
        for p in unsteady {
            writeln!(
                s,
                "| {} | {} | {:.3} | {:.3} -> {:.3} | {:.3} -> {:.3} | {:.3} -> {:.3} | {:.1} | {} |",
                CONTROLLERS[p.controller].name,
                cm(p.amplitude),
                p.frequency,
                p.p2p[0],
                p.p2p[1],
                p.h1[0],
                p.h1[1],
                p.v_m[0],
                p.v_m[1],
                p.switches_per_cycle,
                p.error.as_deref().unwrap_or("")
            )
            .unwrap();
        }
    }

    writeln!(
        s,
        "\nThe least steady point of each curve, run to {LONG_STOP} s and measured over every window after the first {:.0} s (range over the windows; slow period = period of the window means of v_m, from their crossings of their average):\n",
        sweep.plan.settle
    )
    .unwrap();
    writeln!(
        s,
        "| controller | A | f (Hz) | windows | mean v_m (m/s) | p2p | H1 | slow period |"
    )
    .unwrap();
    writeln!(s, "|---|---|---|---|---|---|---|---|").unwrap();
    for l in long {
        let controller = &CONTROLLERS[l.controller].name;
        match &l.error {
            Some(e) => writeln!(
                s,
                "| {controller} | {} | {:.3} | failed: {e} | | | | |",
                cm(l.amplitude),
                l.frequency
            )
            .unwrap(),
            None => writeln!(
                s,
                "| {controller} | {} | {:.3} | {} | {} | {} | {} | {} |",
                cm(l.amplitude),
                l.frequency,
                l.windows.len(),
                span(l.v_m_range()),
                span(l.p2p_range()),
                span(l.h1_range()),
                slow_period(l)
            )
            .unwrap(),
        }
    }
}

fn write_spikes(s: &mut String, sweep: &Sweep) {
    writeln!(
        s,
        "\n## How much the spikes dominate the peak-to-peak measure\n"
    )
    .unwrap();
    writeln!(s, "Median of peak-to-peak / first harmonic over the frequencies of each band (1 for a sinusoidal response).\n").unwrap();
    let mut header = String::from("| controller | A |");
    let mut rule = String::from("|---|---|");
    for b in DOMINANCE_BANDS {
        write!(header, " {}-{} Hz |", b.0, b.1.floor()).unwrap();
        rule.push_str("---|");
    }
    writeln!(s, "{header}\n{rule}").unwrap();
    for (c, a) in curves() {
        write!(s, "| {} | {} |", CONTROLLERS[c].name, cm(a)).unwrap();
        for b in DOMINANCE_BANDS {
            write!(s, " {:.2} |", spike_dominance(sweep, c, a, b)).unwrap();
        }
        s.push('\n');
    }
    if let Some(p) = most_switching(sweep) {
        writeln!(
            s,
            "\nMost switches per second: {} at {:.3} Hz, {:.0} switches per cycle ({:.0} per second; mean v_m {:.3} m/s). Switches are branch, current-side, lock and unlock events; where v_m is small, so is the hysteresis width, and the branch relay can switch back and forth every few milliseconds near the force's zero crossing (QuarterCar.html, \"Switches and the damper lock\"). Each switch puts a spike into a_s, which the peak-to-peak measure reports.",
            curve(p.controller, p.amplitude),
            p.frequency,
            p.switches_per_cycle,
            p.switches_per_cycle * p.frequency,
            p.v_m[1]
        )
        .unwrap();
    }
}

fn write_histories(s: &mut String, h: &[History]) {
    writeln!(s, "\n## Figs. 5-8: time histories ({})\n", conditions()).unwrap();
    writeln!(
        s,
        "Runs of {} s from rest; measures over the last {} cycles. p2p from the solver's extremes (a_s_max/a_s_min) and from the {} samples; H1 = first-harmonic amplitude; crest = p2p(solver) / (2 H1), 1 for a pure sine; HF = RMS of a_s above the {HF_ABOVE_HARMONIC}th harmonic ({} Hz), from the samples; switches = located switches (branch, current side, lock, unlock) per cycle.\n",
        hist::STOP,
        hist::SHOWN_CYCLES,
        ms(STEP),
        HF_ABOVE_HARMONIC as f64 * hist::FREQUENCY
    )
    .unwrap();
    writeln!(s, "| run | a_s p2p solver | a_s p2p samples | a_s H1 | crest | HF RMS | switches/cycle | off / on / locked | mean i | mean i^2 | x_s mean | x_s H1 | v_s H1 | v_m mean (std) | v_m_raw mean (std, max) |").unwrap();
    writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    .unwrap();
    for (c, history) in CASES.iter().zip(h) {
        match (&history.run, &history.metrics) {
            (Ok(_), Some(m)) => writeln!(
                s,
                "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1} | {:.0} / {:.0} / {:.0} % | {:.3} A | {:.3} A^2 | {:.2} mm | {:.2} mm | {:.3} | {:.3} ({:.3}) | {:.3} ({:.3}, {:.3}) |",
                c.label(),
                m.a_p2p_solver,
                m.a_p2p_samples,
                m.a_h1,
                m.crest,
                m.a_hf_rms,
                m.switches_per_cycle,
                100.0 * m.state_share[0],
                100.0 * m.state_share[1],
                100.0 * m.state_share[2],
                m.i_mean,
                m.i_sq_mean,
                1e3 * m.x_s_mean,
                1e3 * m.x_s_h1,
                m.v_s_h1,
                m.v_m_mean,
                m.v_m_std,
                m.v_m_raw_mean,
                m.v_m_raw_std,
                m.v_m_raw_max
            )
            .unwrap(),
            (Err(e), _) => writeln!(s, "| {} | failed: {e} |", c.label()).unwrap(),
            _ => {}
        }
    }
    writeln!(s, "\nAccelerations in m/s2, velocities in m/s.").unwrap();
}
