//! A fixed run of MRDamper.fmu through the C API, for profiling one
//! co-simulation cycle (`valgrind --tool=callgrind`): each cycle sets `v` and
//! `i`, gets `f` and takes a 1 ms step. `CYCLES` sets the number of cycles
//! (default 20000), so that the cost of one cycle is the difference of two runs
//! divided by the difference of their cycles, with start-up excluded.
//!
//! The stroke is the paper's 6.25 mm at 5 Hz; the current sweeps 0 to 1.5 A
//! at 1/0.7 Hz, so that it differs from one cycle to the next. Both come from
//! tables of one period, filled before the loop, so the loop itself costs the
//! same for any number of cycles. The final outputs are printed exactly, with
//! the sum of the forces read along the way, for bit-for-bit comparison. The
//! importer's `get_real` returns a `Vec`: one allocation per cycle is this
//! example's own, not the FMU's.
mod common;
use mr_suspension::models::mr_damper::{GUID, vr};
use std::f64::consts::TAU;

const STEP: f64 = 1e-3;

fn main() {
    let cycles: usize = std::env::var("CYCLES")
        .map(|s| s.parse().unwrap())
        .unwrap_or(20000);
    // 5 Hz: 200 steps per period; the current's period is 700 steps.
    let velocity: Vec<f64> = (0..200)
        .map(|k| 5.0 * TAU * 0.00625 * (5.0 * TAU * k as f64 * STEP).sin())
        .collect();
    let current: Vec<f64> = (0..700)
        .map(|k| 0.75 * (1.0 - (TAU * k as f64 / 700.0).cos()))
        .collect();

    let bin = common::library();
    let mut s = common::importer::Instance::new(&bin, "damper_profile", GUID, None, false).unwrap();
    assert_eq!(s.setup_experiment(0.0, None), common::importer::OK);
    assert_eq!(s.enter_initialization_mode(), common::importer::OK);
    assert_eq!(s.exit_initialization_mode(), common::importer::OK);

    let mut force_sum = 0.0;
    for k in 0..cycles {
        let inputs = [velocity[k % velocity.len()], current[k % current.len()]];
        assert_eq!(s.set_real(&[vr::V, vr::I], &inputs), common::importer::OK);
        let (status, force) = s.get_real(&[vr::F]);
        assert_eq!(status, common::importer::OK);
        force_sum += force[0];
        assert_eq!(s.do_step(k as f64 * STEP, STEP), common::importer::OK);
    }
    println!(
        "{cycles} cycles: f = {:?}, v_m = {:?}, x = {:?}, sum of f = {:?}",
        s.real(vr::F),
        s.real(vr::V_M),
        s.real(vr::X),
        force_sum
    );
}
