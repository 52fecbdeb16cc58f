//! Wall time of QuarterCar.fmu through the C API for the three reference runs
//! (same durations as reference/quarter_car_reference.py), at two tolerances,
//! for the README's comparison with the reference solution's timing.
mod common;
use mr_suspension::models::quarter_car::vr;
use std::time::Instant;

fn main() {
    let bin = common::library();
    let runs = [
        ("passive_0.5A_12.5mm_1.2Hz", 0, 0.0125, 1.2, 4.0),
        ("skyhook_25mm_1.2Hz", 1, 0.025, 1.2, 4.0),
        ("skyhook_25mm_10Hz", 1, 0.025, 10.0, 2.0),
    ];
    println!(
        "run                          tolerance  simulated  wall s   ms per sim. s  internal steps"
    );
    for (name, control, amplitude, frequency, stop) in runs {
        for tolerance in [1e-6, 1e-9] {
            let mut best = f64::INFINITY;
            let mut steps = 0;
            for _ in 0..5 {
                let mut s = common::quarter_car(&bin, control, amplitude, frequency, tolerance);
                let started = Instant::now();
                let n = (stop / 1e-3f64).round() as usize;
                for k in 0..n {
                    assert_eq!(s.do_step(k as f64 * 1e-3, 1e-3), 0);
                }
                best = best.min(started.elapsed().as_secs_f64());
                steps = s.get_integer(&[vr::INTERNAL_STEPS]).1[0];
            }
            println!(
                "{name:<28} {tolerance:>9.0e} {stop:>9.1}s {best:>8.4} {:>14.2} {steps:>15}",
                best / stop * 1e3
            );
        }
    }
}
