//! Rough timing of the quarter-car solver without the FMI layer.
mod common;

use std::time::Instant;

fn main() {
    for (control, amp, freq) in common::RUNS {
        let mut run = common::SolverRun::at_rest(control, amp, freq);
        let start = Instant::now();
        let n = 20000;
        for k in 0..n {
            run.advance_to((k + 1) as f64 * 1e-3);
        }
        let integ = run.integrator;
        let el = start.elapsed().as_secs_f64();
        println!(
            "{control:?} {amp} {freq}: {:.3} us per 1 ms step, {:.3} internal steps per ms, {} rejected, {} events",
            el / n as f64 * 1e6,
            integ.statistics.steps as f64 / n as f64,
            integ.statistics.rejected,
            integ.statistics.events
        );
    }
}
