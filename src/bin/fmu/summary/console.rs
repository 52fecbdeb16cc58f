//! What `cargo fmu paper` prints of its results: Fig. 3's force ranges, the
//! Fig. 9 resonances, unsteady runs and long runs, and the Figs. 5-8 measures.

use super::format::{cm, curve, describe, slow_period, span};
use crate::histories::{CASES, History};
use crate::paper::damper_loops::Loop;
use crate::paper::sweep_analysis::Resonance;
use crate::transmissibility::{CONTROLLERS, LONG_STOP, LongRun, STEADY_TOLERANCE, Sweep, curves};

pub fn print_force_ranges(loops: &[Loop]) {
    for l in loops {
        let (lo, hi) = l.force_range();
        println!("  {:>7}: force {lo:8.1} N to {hi:7.1} N", l.label);
    }
}

/// The resonances per controller and amplitude, then the runs that were not
/// steady.
pub fn print_resonances(sweep: &Sweep, rs: &[Resonance]) {
    println!("  resonances (parabola through the grid peak, in log f; value = transmissibility):");
    for r in rs {
        println!(
            "    {:<14} {:>7} {:<15} sprung {:<44} unsprung {}",
            CONTROLLERS[r.controller].name,
            cm(r.amplitude),
            r.measure.name(),
            describe(&r.peaks[0], r.steady[0]),
            describe(&r.peaks[1], r.steady[1]),
        );
    }
    let unsteady = sweep.unsteady();
    let failed = unsteady.iter().filter(|p| p.error.is_some()).count();
    println!(
        "  {} of {} runs not steady (windows differ by > {:.0} %), {failed} of them failed",
        unsteady.len(),
        sweep.points.len(),
        100.0 * STEADY_TOLERANCE
    );
    for (c, a) in curves() {
        let listed: Vec<String> = unsteady
            .iter()
            .filter(|p| p.controller == c && p.amplitude == a)
            .map(|p| match &p.error {
                Some(e) => format!("{:.2} (FAILED: {e})", p.frequency),
                None => format!("{:.2}", p.frequency),
            })
            .collect();
        if !listed.is_empty() {
            println!(
                "    {:<14} {:>7}: {} Hz",
                CONTROLLERS[c].name,
                cm(a),
                listed.join(", ")
            );
        }
    }
}

pub fn print_long_runs(long: &[LongRun]) {
    println!(
        "  least steady point of each curve, run to {LONG_STOP} s (range over all windows after the transient):",
    );
    for l in long {
        let name = format!("{} {:.3} Hz", curve(l.controller, l.amplitude), l.frequency);
        match &l.error {
            Some(e) => println!("    {name}: FAILED: {e}"),
            None => println!(
                "    {name:<32} v_m {} m/s, peak-to-peak {}, first harmonic {}, slow period {}",
                span(l.v_m_range()),
                span(l.p2p_range()),
                span(l.h1_range()),
                slow_period(l)
            ),
        }
    }
}

pub fn print_histories(runs: &[History]) {
    for (case, h) in CASES.iter().zip(runs) {
        match &h.metrics {
            Some(m) => println!(
                "  {:<34} a_s p2p {:6.2} m/s2 (solver), first harmonic {:5.2} m/s2, crest {:4.2}, {:5.1} switches/cycle, mean i {:.3} A",
                case.label(),
                m.a_p2p_solver,
                m.a_h1,
                m.crest,
                m.switches_per_cycle,
                m.i_mean
            ),
            None => println!(
                "  {:<34} FAILED: {}",
                case.label(),
                h.run.as_ref().err().map_or("", |e| e.as_str())
            ),
        }
    }
}
