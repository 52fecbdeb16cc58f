//! Where the steps go: internal steps per 1 ms communication step and the
//! step size the controller asks for, per run (TOL env var).
use mr_suspension::physics::mr_damper::{Branch, DamperParameters};
use mr_suspension::physics::quarter_car::*;
use mr_suspension::solver::*;

fn main() {
    let tol_rel: f64 = std::env::var("TOL")
        .map(|s| s.parse().unwrap())
        .unwrap_or(1e-6);
    for (control, amp, freq) in [
        (Control::Passive { current: 0.5 }, 0.0125, 1.2),
        (
            Control::Skyhook {
                gain: 7.0,
                max_current: 1.0,
            },
            0.025,
            1.2,
        ),
        (
            Control::Skyhook {
                gain: 7.0,
                max_current: 1.0,
            },
            0.025,
            10.0,
        ),
    ] {
        let q = QuarterCar::new(
            288.9,
            28.6,
            19960.0,
            155900.0,
            100.0,
            DamperParameters::TABLE_1,
            2.0 * std::f64::consts::PI * 0.25,
            control,
            Road {
                amplitude: amp,
                frequency: freq,
                input_time: 0.0,
                input_displacement: 0.0,
                input_displacement_rate: 0.0,
                input_velocity: 0.0,
                input_acceleration: 0.0,
            },
        );
        let tol = Tolerances {
            relative: tol_rel,
            nominal: State::from([0.01, 0.1, 0.01, 0.1, 0.1, 1.0]),
            max_step: 0.005,
        };
        let mut y = State::zeros();
        let mut mode = Mode::Moving {
            branch: Branch::Accelerating,
            side: Side::Compression,
        };
        let mut integ = Integrator::new(1e-4);
        let mut t = 0.0;
        let n = 20000;
        let mut per = [0u64; 8];
        let mut per_noevent = [0u64; 8];
        let mut hist = [0u64; 8];
        let (mut s0, mut e0, mut r0) = (0, 0, 0);
        let mut rej_event = 0;
        let mut prev_event = false;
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
            let s = integ.statistics;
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
            let b = ((integ.next_step / 1e-3).log2() + 4.0)
                .floor()
                .clamp(0.0, 7.0) as usize;
            hist[b] += 1;
            s0 = s.steps;
            e0 = s.events;
            r0 = s.rejected;
        }
        let s = integ.statistics;
        println!(
            "{control:?} {amp} {freq} tol {tol_rel:e}: {:.3} steps/ms, {} rejected ({} in or after event intervals), {} events",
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
