//! Rough timing of the quarter-car solver without the FMI layer.
mod common;

use mr_suspension::solver::*;
use std::time::Instant;

fn main() {
    for (control, amp, freq) in common::RUNS {
        let q = common::car(control, amp, freq);
        let tol = common::tolerances();
        let (mut y, mut mode, mut integ) = common::at_rest();
        let mut t = 0.0;
        let start = Instant::now();
        let n = 20000;
        for k in 0..n {
            let t_end = (k + 1) as f64 * 1e-3;
            advance(
                &q,
                &mut mode,
                &mut t,
                &mut y,
                t_end,
                &tol,
                &mut integ,
                &mut NoObserver,
            )
            .unwrap();
        }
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
