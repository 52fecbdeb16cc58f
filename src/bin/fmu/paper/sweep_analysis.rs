//! Analysis of the Fig. 9 sweep across its runs: the resonance peaks of each
//! curve, its largest response near the paper's frequencies, how much the
//! switching spikes dominate the peak-to-peak measure, the run that switches
//! most, and for reference the model's undamped linear modes.

use crate::transmissibility::{
    MEASURES, Measure, Point, SPRUNG_MODE, Sweep, UNSPRUNG_MODE, curves,
};
use mr_suspension::models::quarter_car::Variables;

/// The two modes are searched for below and above this frequency.
pub const MODE_SPLIT: f64 = 4.0;
/// "At resonance": within this factor of the paper's frequency.
pub const REGION: f64 = 1.5;

#[derive(Clone, Copy, PartialEq)]
pub enum Mode {
    Sprung,
    Unsprung,
}

pub const MODES: [Mode; 2] = [Mode::Sprung, Mode::Unsprung];

impl Mode {
    /// Its position in `MODES` and in per-mode arrays.
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn name(self) -> &'static str {
        match self {
            Mode::Sprung => "sprung",
            Mode::Unsprung => "unsprung",
        }
    }
    /// Where the paper places the resonance.
    pub fn paper_frequency(self) -> f64 {
        match self {
            Mode::Sprung => SPRUNG_MODE,
            Mode::Unsprung => UNSPRUNG_MODE,
        }
    }
    /// Where the reported resonance is searched for.
    pub fn band(self) -> (f64, f64) {
        match self {
            Mode::Sprung => (0.0, MODE_SPLIT),
            Mode::Unsprung => (MODE_SPLIT, f64::INFINITY),
        }
    }
    /// Within a factor `REGION` of the paper's frequency.
    pub fn region(self) -> (f64, f64) {
        let centre = self.paper_frequency();
        (centre / REGION, centre * REGION)
    }
}

/// A resonance peak of a curve inside a frequency band.
pub struct Peak {
    /// The grid frequency of the peak.
    pub grid: f64,
    /// Refined by a parabola through the peak and its two neighbours (in log f).
    pub refined: f64,
    pub value: f64,
    /// False if the curve has no local maximum inside the band: then `grid`
    /// and `value` are those of its largest value, on the band's edge.
    pub interior: bool,
}

/// The largest local maximum (larger than both grid neighbours) of a curve
/// inside `band`; failing that, the largest value, flagged as not interior.
pub fn peak(curve: &[&Point], measure: fn(&Point) -> f64, band: (f64, f64)) -> Option<Peak> {
    let all: Vec<(f64, f64)> = curve
        .iter()
        .map(|p| (p.frequency, measure(p)))
        .filter(|(_, v)| v.is_finite())
        .collect();
    let in_band = |f: f64| f >= band.0 && f <= band.1;
    let local = (1..all.len().saturating_sub(1))
        .filter(|&k| in_band(all[k].0) && all[k].1 > all[k - 1].1 && all[k].1 > all[k + 1].1)
        .max_by(|&a, &b| all[a].1.total_cmp(&all[b].1));
    let Some(k) = local else {
        let (grid, value) = all
            .iter()
            .copied()
            .filter(|(f, _)| in_band(*f))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        return Some(Peak {
            grid,
            refined: grid,
            value,
            interior: false,
        });
    };
    let (grid, value) = all[k];
    let (x0, x1, x2) = (all[k - 1].0.ln(), grid.ln(), all[k + 1].0.ln());
    let (y0, y1, y2) = (all[k - 1].1, value, all[k + 1].1);
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    let refined = (-b / (2.0 * a)).clamp(x0, x2).exp();
    Some(Peak {
        grid,
        refined,
        value,
        interior: true,
    })
}

/// The resonances of one curve under one measure.
pub struct Resonance {
    pub controller: usize,
    pub amplitude: f64,
    pub measure: Measure,
    /// Per mode (in `MODES` order): the peak, and whether the run at its grid
    /// frequency was steady.
    pub peaks: [Option<Peak>; 2],
    pub steady: [bool; 2],
}

/// Every curve's resonances, by curve (`curves()` order), then measure.
pub fn resonances(sweep: &Sweep) -> Vec<Resonance> {
    let mut out = Vec::new();
    for (c, a) in curves() {
        let curve = sweep.curve(c, a);
        for m in MEASURES {
            let peaks = MODES.map(|mode| peak(&curve, m.value(), mode.band()));
            let steady = |p: &Option<Peak>| {
                p.as_ref()
                    .and_then(|p| sweep.at(c, a, p.grid))
                    .is_some_and(Point::steady)
            };
            out.push(Resonance {
                controller: c,
                amplitude: a,
                measure: m,
                steady: [steady(&peaks[0]), steady(&peaks[1])],
                peaks,
            });
        }
    }
    out
}

/// The largest value of a curve within a factor `REGION` of the paper's
/// frequency of `mode`, as (frequency, value): the response "at resonance"
/// that the claims compare, whether or not the curve has a peak there. NaN
/// if the curve has no finite value there.
pub fn largest_near(
    sweep: &Sweep,
    controller: usize,
    amplitude: f64,
    measure: Measure,
    mode: Mode,
) -> (f64, f64) {
    let (lo, hi) = mode.region();
    let value = measure.value();
    sweep
        .curve(controller, amplitude)
        .iter()
        .filter(|p| p.frequency >= lo && p.frequency <= hi)
        .map(|p| (p.frequency, value(p)))
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((f64::NAN, f64::NAN))
}

/// Frequency bands (Hz, [lo, hi)) over which `spike_dominance` is taken.
pub const DOMINANCE_BANDS: [(f64, f64); 5] = [
    (0.5, 1.0),
    (1.0, 4.0),
    (4.0, 8.0),
    (8.0, 15.0),
    (15.0, 20.01),
];

/// Median of the peak-to-peak over the first-harmonic ratio in a band: how
/// much the spikes dominate the peak-to-peak measure there.
pub fn spike_dominance(sweep: &Sweep, c: usize, a: f64, band: (f64, f64)) -> f64 {
    let mut r: Vec<f64> = sweep
        .curve(c, a)
        .into_iter()
        .filter(|p| p.frequency >= band.0 && p.frequency < band.1 && p.error.is_none())
        .map(|p| p.p2p_ratio() / p.h1_ratio())
        .collect();
    if r.is_empty() {
        return f64::NAN;
    }
    r.sort_by(f64::total_cmp);
    r[r.len() / 2]
}

/// The run with the most switches per second.
pub fn most_switching(sweep: &Sweep) -> Option<&Point> {
    sweep
        .points
        .iter()
        .filter(|p| p.error.is_none())
        .max_by(|a, b| {
            (a.switches_per_cycle * a.frequency).total_cmp(&(b.switches_per_cycle * b.frequency))
        })
}

/// Undamped linear modes (Hz) of the quarter car with the FMU's declared
/// masses and springs: the damper as no link, and as no damping.
pub fn linear_modes() -> (f64, f64) {
    let Variables {
        m_s, m_u, k_s, k_t, ..
    } = Variables::default();
    // Eigenvalues of M^-1 K for the 2-DOF system.
    let (a, b, d) = (k_s / m_s, -k_s / m_s, (k_s + k_t) / m_u);
    let c = -k_s / m_u;
    let tr = a + d;
    let det = a * d - b * c;
    let disc = (tr * tr / 4.0 - det).sqrt();
    let w1 = (tr / 2.0 - disc).sqrt();
    let w2 = (tr / 2.0 + disc).sqrt();
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    (hz(w1), hz(w2))
}
