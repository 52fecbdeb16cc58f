//! summary.md's section on the paper's claims: each criterion, its verdict
//! and the numbers behind it, as `paper::claims` computed them.

use super::format::{cm, curve, describe, ms, pct, verdict};
use crate::histories::{self as hist, CASES, HYSTERETIC, History, LOW_GAIN, WEAK_FILTER};
use crate::measure::signed_change;
use crate::paper::claims::{
    BARELY, CLEAR, Comparison, Comparisons, HistoryClaims, NEAR, current_lowers, history_claims,
    near_paper, skyhook_suppresses,
};
use crate::paper::sweep_analysis::{Mode, REGION, Resonance};
use crate::transmissibility::{
    AMPLITUDES, CONTROLLERS, MEASURES, PASSIVE_HIGH, PASSIVE_LOW, SKYHOOK, SPRUNG_MODE, STEP,
    Sweep, UNSPRUNG_MODE,
};
use std::fmt::Write as _;

pub fn write(s: &mut String, sweep: &Sweep, rs: &[Resonance], h: &[History]) {
    writeln!(s, "\n## The paper's claims\n").unwrap();
    write_near_paper(s, rs);
    write_skyhook_suppresses(s, sweep);
    write_current_lowers(s, sweep);
    match history_claims(h) {
        Some(c) => {
            write_hysteresis_spikes(s, &c);
            write_low_gain(s, &c);
            write_filter(s, &c);
        }
        None => writeln!(s, "\nClaims 4-6: a time-history run failed (see above).").unwrap(),
    }
}

fn write_near_paper(s: &mut String, rs: &[Resonance]) {
    writeln!(
        s,
        "### 1. Resonances near {SPRUNG_MODE} Hz (sprung) and {UNSPRUNG_MODE} Hz (unsprung)\n\nCriterion: a peak inside the band within {:.0} % of the paper's frequency.\n",
        100.0 * NEAR
    )
    .unwrap();
    for n in near_paper(rs) {
        let k = n.mode.index();
        let found: Vec<String> = n
            .resonances
            .iter()
            .map(|r| {
                format!(
                    "{}: {}",
                    curve(r.controller, r.amplitude),
                    describe(&r.peaks[k], r.steady[k])
                )
            })
            .collect();
        writeln!(
            s,
            "- {} mode, {}: **{}** ({} of {} curves). {}.",
            n.mode.name(),
            n.measure.name(),
            verdict(n.tally),
            n.tally.yes,
            n.tally.of,
            found.join("; ")
        )
        .unwrap();
    }
}

/// "1.20-1.80 Hz": where a claim looks for a mode's resonance.
fn region(mode: Mode) -> String {
    let (lo, hi) = mode.region();
    format!("{lo:.2}-{hi:.2} Hz")
}

/// One line per measure: the verdict, then each comparison as
/// "sprung 1.25 cm: <subject> 1.161 at 1.20 Hz vs <reference> 1.610 at 1.64 Hz (-27.9 %)".
fn write_comparisons(s: &mut String, all: &[Comparisons], subject: &str, reference: &str) {
    for c in all {
        let items: Vec<String> = c
            .items
            .iter()
            .map(
                |Comparison {
                     amplitude,
                     mode,
                     subject: a,
                     reference: b,
                 }| {
                    format!(
                        "{} {}: {subject} {:.3} at {:.2} Hz vs {reference} {:.3} at {:.2} Hz ({})",
                        mode.name(),
                        cm(*amplitude),
                        a.1,
                        a.0,
                        b.1,
                        b.0,
                        pct(signed_change(a.1, b.1))
                    )
                },
            )
            .collect();
        writeln!(
            s,
            "- {}: **{}** ({} of {}). {}.",
            c.measure.name(),
            verdict(c.tally),
            c.tally.yes,
            c.tally.of,
            items.join("; ")
        )
        .unwrap();
    }
}

/// "0.5 A": a passive controller's current.
fn current(controller: usize) -> String {
    format!("{} A", CONTROLLERS[controller].i_passive)
}

fn write_skyhook_suppresses(s: &mut String, sweep: &Sweep) {
    writeln!(
        s,
        "\n### 2. The skyhook suppresses both resonances\n\nCriterion: the skyhook curve's largest value near each resonance ({} and {}, a factor {REGION} either side of {SPRUNG_MODE} and {UNSPRUNG_MODE} Hz) is below the smaller of the two passive curves' largest values there.\n",
        region(Mode::Sprung),
        region(Mode::Unsprung),
    )
    .unwrap();
    write_comparisons(s, &skyhook_suppresses(sweep), "skyhook", "passive");
    writeln!(
        s,
        "- At the paper's frequencies themselves (skyhook / passive {} / passive {}):",
        current(PASSIVE_LOW),
        current(PASSIVE_HIGH)
    )
    .unwrap();
    let order = [SKYHOOK, PASSIVE_LOW, PASSIVE_HIGH];
    for m in MEASURES {
        for a in AMPLITUDES {
            let [s1, l1, h1] = order.map(|c| sweep.value_at(c, a, m, SPRUNG_MODE));
            let [s2, l2, h2] = order.map(|c| sweep.value_at(c, a, m, UNSPRUNG_MODE));
            writeln!(
                s,
                "  - {} {}: {SPRUNG_MODE} Hz {s1:.3} / {l1:.3} / {h1:.3}; {UNSPRUNG_MODE} Hz {s2:.3} / {l2:.3} / {h2:.3}",
                m.name(),
                cm(a),
            )
            .unwrap();
        }
    }
}

fn write_current_lowers(s: &mut String, sweep: &Sweep) {
    let (high, low) = (current(PASSIVE_HIGH), current(PASSIVE_LOW));
    writeln!(
        s,
        "\n### 3. More passive current gives lower transmissibility at resonance\n\nCriterion: near each resonance (same regions), the {high} curve's largest value is below the {low} curve's.\n"
    )
    .unwrap();
    write_comparisons(s, &current_lowers(sweep), &high, &low);
}

/// "k = 7" of a time-history case.
fn gain(case: usize) -> String {
    format!("k = {}", CASES[case].k_sky)
}

/// "f_c = 5 Hz" of a time-history case.
fn cut_off(case: usize) -> String {
    format!("f_c = {} Hz", CASES[case].f_c)
}

fn write_hysteresis_spikes(s: &mut String, c: &HistoryClaims) {
    let (hy, me) = (c.hysteretic, c.mean);
    writeln!(
        s,
        "\n### 4. Hysteresis causes peak noise shoots\n\nCriterion: at {} Hz / {}, skyhook {}, the hysteretic run's crest factor and HF RMS of a_s exceed the mean model's by more than {:.0} %.\n",
        hist::FREQUENCY,
        cm(hist::AMPLITUDE),
        gain(HYSTERETIC),
        100.0 * CLEAR
    )
    .unwrap();
    writeln!(
        s,
        "- **{}**: crest {:.2} (hysteretic) vs {:.2} (mean), HF RMS {:.3} vs {:.3} m/s2, p2p from the solver {:.2} vs {:.2} m/s2 (from {} samples {:.2} vs {:.2}), first harmonic {:.2} vs {:.2} m/s2, switches per cycle {:.1} vs {:.1}.",
        verdict(c.hysteresis_spikes),
        hy.crest,
        me.crest,
        hy.a_hf_rms,
        me.a_hf_rms,
        hy.a_p2p_solver,
        me.a_p2p_solver,
        ms(STEP),
        hy.a_p2p_samples,
        me.a_p2p_samples,
        hy.a_h1,
        me.a_h1,
        hy.switches_per_cycle,
        me.switches_per_cycle
    )
    .unwrap();
    writeln!(
        s,
        "- Peak-to-peak (solver extremes) changes by {} from the mean to the hysteretic model, the first harmonic by {}: the hysteretic damper also changes the response itself; the crest factor and the HF RMS separate the spikes from that.",
        pct(signed_change(hy.a_p2p_solver, me.a_p2p_solver)),
        pct(signed_change(hy.a_h1, me.a_h1))
    )
    .unwrap();
}

fn write_low_gain(s: &mut String, c: &HistoryClaims) {
    let (low, hy) = (c.low_gain, c.hysteretic);
    let (k_low, k_high) = (gain(LOW_GAIN), gain(HYSTERETIC));
    writeln!(
        s,
        "\n### 5. A smaller gain ({k_low} vs {}) reduces the peak noise shoots\n\nCriterion: the {k_low} run's crest factor and HF RMS of a_s are below the {k_high} run's by more than {:.0} %.\n",
        CASES[HYSTERETIC].k_sky,
        100.0 * CLEAR
    )
    .unwrap();
    writeln!(
        s,
        "- **{}**: crest {:.2} ({k_low}) vs {:.2} ({k_high}), HF RMS {:.3} vs {:.3} m/s2, p2p from the solver {:.2} vs {:.2} m/s2, first harmonic {:.2} vs {:.2} m/s2, switches per cycle {:.1} vs {:.1}; mean i^2 (coil power) {:.3} vs {:.3} A^2; locked {:.0} % vs {:.0} % of the time.",
        verdict(c.low_gain_calms),
        low.crest,
        hy.crest,
        low.a_hf_rms,
        hy.a_hf_rms,
        low.a_p2p_solver,
        hy.a_p2p_solver,
        low.a_h1,
        hy.a_h1,
        low.switches_per_cycle,
        hy.switches_per_cycle,
        low.i_sq_mean,
        hy.i_sq_mean,
        100.0 * low.state_share[2],
        100.0 * hy.state_share[2]
    )
    .unwrap();
}

fn write_filter(s: &mut String, c: &HistoryClaims) {
    let (weak, hy, f) = (c.weak_filter, c.hysteretic, &c.filter);
    let weak_f_c = cut_off(WEAK_FILTER);
    writeln!(
        s,
        "\n### 6. The filter barely changes the response\n\nThe FMU always filters eq. 6 (without a filter eq. 6 is an algebraic loop through the acceleration), so \"without the filter\" is stood in for by a much weaker filter, {weak_f_c} instead of {} Hz. Criterion: the first harmonics of a_s and x_s and the mean x_s change by less than {:.0} %.\n",
        CASES[HYSTERETIC].f_c,
        100.0 * BARELY
    )
    .unwrap();
    let changes = [
        ("a_s first harmonic", f.a_s_h1),
        ("x_s first harmonic", f.x_s_h1),
        ("x_s mean (downward shift)", f.x_s_mean),
    ];
    writeln!(
        s,
        "- **{}** under the first harmonic: {}. a_s first harmonic {:.2} ({weak_f_c}) vs {:.2} m/s2; x_s mean {:.2} vs {:.2} mm.",
        verdict(c.filter_first_harmonic),
        changes
            .iter()
            .map(|(n, c)| format!("{n} changes by {:.1} %", 100.0 * c))
            .collect::<Vec<_>>()
            .join(", "),
        weak.a_h1,
        hy.a_h1,
        1e3 * weak.x_s_mean,
        1e3 * hy.x_s_mean
    )
    .unwrap();
    writeln!(
        s,
        "- The weaker filter lets v_m follow eq. 6 within the cycle (std {:.3} vs {:.4} m/s), and the response gets rougher: HF RMS of a_s {:.3} vs {:.3} m/s2, {:.1} vs {:.1} switches per cycle.",
        weak.v_m_std,
        hy.v_m_std,
        weak.a_hf_rms,
        hy.a_hf_rms,
        weak.switches_per_cycle,
        hy.switches_per_cycle
    )
    .unwrap();
    writeln!(
        s,
        "- Peak-to-peak a_s (solver extremes): {:.2} ({weak_f_c}) vs {:.2} m/s2, a change of {:.1} %: **{}** under the peak-to-peak measure.",
        weak.a_p2p_solver,
        hy.a_p2p_solver,
        100.0 * f.a_s_p2p,
        verdict(c.filter_peak_to_peak)
    )
    .unwrap();
    writeln!(
        s,
        "- Fig. 7a (the filter gives the mean of a noisy eq. 6): **{}**, criterion: eq. 6's standard deviation above {:.0} % of its mean and the filtered v_m within {:.0} % of eq. 6's mean. Standard deviation {:.0} % of the mean; filtered v_m {:.1} % from it.",
        verdict(c.filter_gives_mean),
        100.0 * CLEAR,
        100.0 * BARELY,
        100.0 * hy.v_m_raw_std / hy.v_m_raw_mean,
        100.0 * c.filtered_mean_distance
    )
    .unwrap();
    writeln!(
        s,
        "- Fig. 7a: eq. 6 before the filter (v_m_raw) has mean {:.3} m/s, standard deviation {:.3} m/s and maximum {:.3} m/s over the shown cycles; the filtered v_m of the same run is {:.3} m/s with a ripple (std) of {:.4} m/s. For comparison, the first-harmonic amplitude of v_rel is {:.3} m/s.",
        hy.v_m_raw_mean,
        hy.v_m_raw_std,
        hy.v_m_raw_max,
        hy.v_m_mean,
        hy.v_m_std,
        hy.v_rel_h1
    )
    .unwrap();
}
