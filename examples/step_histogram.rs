//! Where the steps go: internal steps per 1 ms communication step and the
//! step size the controller asks for, per run (TOL env var).
mod common;

fn main() {
    for (control, amp, freq) in common::RUNS {
        let mut run = common::SolverRun::at_rest(control, amp, freq);
        let n = 20000;
        let mut per = [0u64; 8];
        let mut per_noevent = [0u64; 8];
        let mut hist = [0u64; 8];
        let (mut s0, mut e0, mut r0) = (0, 0, 0);
        let mut rej_event = 0;
        let mut prev_event = false;
        for k in 0..n {
            run.advance_to((k + 1) as f64 * 1e-3);
            let s = run.integrator.statistics;
            let ds = (s.steps - s0) as usize;
            let ev = s.events - e0;
            let dr = s.rejected - r0;
            if prev_event || ev > 0 {
                rej_event += dr;
            }
            prev_event = ev > 0;
            per[ds.min(7)] += 1;
            if ev == 0 {
                per_noevent[ds.min(7)] += 1;
            }
            let b = ((run.integrator.next_step / 1e-3).log2() + 4.0)
                .floor()
                .clamp(0.0, 7.0) as usize;
            hist[b] += 1;
            s0 = s.steps;
            e0 = s.events;
            r0 = s.rejected;
        }
        let s = run.integrator.statistics;
        println!(
            "{control:?} {amp} {freq} tol {:e}: {:.3} steps/ms, {} rejected ({} in or after event intervals), {} events",
            run.tolerances.relative,
            s.steps as f64 / n as f64,
            s.rejected,
            rej_event,
            s.events
        );
        println!("  steps per doStep 0..7+: {per:?}");
        println!("  same, intervals without events: {per_noevent:?}");
        println!("  next_step after doStep, bins [1/16,1/8),..[4,8) ms: {hist:?}");
    }
}
