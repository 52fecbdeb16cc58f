//! Text pieces shared by the console lines, summary.md and the figures:
//! units, percentages, peaks, verdicts and the time histories' conditions.

use crate::histories::{AMPLITUDE, FREQUENCY};
use crate::paper::claims::Tally;
use crate::paper::sweep_analysis::Peak;
use crate::transmissibility::{CONTROLLERS, LongRun};

/// A length in metres, in centimetres: "2.5 cm".
pub fn cm(a: f64) -> String {
    format!("{} cm", a * 100.0)
}

/// A time in seconds, in milliseconds: "1 ms".
pub fn ms(t: f64) -> String {
    format!("{} ms", t * 1e3)
}

/// A signed relative change in percent: "+39.2 %".
pub fn pct(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

/// "1.19 Hz (2.21)", "none: largest at the band edge 0.50 Hz (1.71)", with
/// "unsteady" where the run at the peak was not.
pub fn describe(p: &Option<Peak>, steady: bool) -> String {
    let flag = if steady { "" } else { ", unsteady" };
    match p {
        None => "no data".into(),
        Some(p) if p.interior => format!("{:.2} Hz ({:.3}{flag})", p.refined, p.value),
        Some(p) => format!(
            "none (no local maximum; largest {:.3} at {:.2} Hz{flag})",
            p.value, p.grid
        ),
    }
}

pub fn verdict(t: Tally) -> &'static str {
    if t.of == 0 {
        "no data"
    } else if t.yes == t.of {
        "reproduced"
    } else if t.yes == 0 {
        "not reproduced"
    } else {
        "partly reproduced"
    }
}

/// The time histories' road and controller: "2.5 Hz, 2.5 cm road, skyhook".
pub fn conditions() -> String {
    format!("{FREQUENCY} Hz, {} road, skyhook", cm(AMPLITUDE))
}

/// A range of transmissibilities or velocities: "0.117-0.140".
pub fn span((lo, hi): (f64, f64)) -> String {
    format!("{lo:.3}-{hi:.3}")
}

/// A long run's slow period: "2.9 s" or "none found".
pub fn slow_period(l: &LongRun) -> String {
    l.slow_period()
        .map_or("none found".into(), |t| format!("{t:.1} s"))
}

/// A curve: "passive 0.2 A 1.25 cm".
pub fn curve(controller: usize, amplitude: f64) -> String {
    format!("{} {}", CONTROLLERS[controller].name, cm(amplitude))
}
