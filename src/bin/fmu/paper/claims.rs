//! The paper's quarter-car claims checked against the runs: for each, the
//! numbers its criterion compares and how many of its cases meet it.

use super::sweep_analysis::{MODES, Mode, Resonance, largest_near};
use crate::histories::{HYSTERETIC, History, LOW_GAIN, MEAN, Metrics, WEAK_FILTER};
use crate::measure::relative_change;
use crate::transmissibility::{
    AMPLITUDES, MEASURES, Measure, PASSIVE_HIGH, PASSIVE_LOW, SKYHOOK, Sweep,
};

/// A resonance is "near" the paper's frequency within this relative distance
/// (about one and a half grid steps of the sweep).
pub const NEAR: f64 = 0.10;
/// "Barely changes": a relative change below this.
pub const BARELY: f64 = 0.05;
/// A measure "rises" or "falls" by more than this between two cases.
pub const CLEAR: f64 = 0.10;

/// How many of a claim's cases meet its criterion.
#[derive(Clone, Copy)]
pub struct Tally {
    pub yes: usize,
    pub of: usize,
}

impl Tally {
    fn count(met: impl IntoIterator<Item = bool>) -> Self {
        let (mut yes, mut of) = (0, 0);
        for m in met {
            yes += m as usize;
            of += 1;
        }
        Self { yes, of }
    }
}

/// Claim 1 for one measure and mode: how many curves have a resonance near
/// the paper's frequency; `resonances` are all the curves'.
pub struct NearPaper<'a> {
    pub measure: Measure,
    pub mode: Mode,
    pub tally: Tally,
    pub resonances: Vec<&'a Resonance>,
}

/// Claim 1, by measure, then mode.
pub fn near_paper(rs: &[Resonance]) -> Vec<NearPaper<'_>> {
    let mut out = Vec::new();
    for measure in MEASURES {
        for mode in MODES {
            let resonances: Vec<&Resonance> = rs.iter().filter(|r| r.measure == measure).collect();
            let tally = Tally::count(resonances.iter().map(|r| {
                r.peaks[mode.index()].as_ref().is_some_and(|p| {
                    p.interior && (p.refined / mode.paper_frequency() - 1.0).abs() <= NEAR
                })
            }));
            out.push(NearPaper {
                measure,
                mode,
                tally,
                resonances,
            });
        }
    }
    out
}

/// One case of claims 2 and 3: a curve's largest value near a resonance
/// (`subject`) against a reference curve's, each as (frequency, value).
pub struct Comparison {
    pub amplitude: f64,
    pub mode: Mode,
    pub subject: (f64, f64),
    pub reference: (f64, f64),
}

impl Comparison {
    pub fn holds(&self) -> bool {
        self.subject.1 < self.reference.1
    }
}

/// Claim 2 or 3 under one measure: its cases by amplitude, then mode.
pub struct Comparisons {
    pub measure: Measure,
    pub tally: Tally,
    pub items: Vec<Comparison>,
}

fn compare(pair: impl Fn(f64, Measure, Mode) -> ((f64, f64), (f64, f64))) -> Vec<Comparisons> {
    MEASURES
        .into_iter()
        .map(|measure| {
            let items: Vec<Comparison> = AMPLITUDES
                .into_iter()
                .flat_map(|amplitude| {
                    MODES.map(|mode| {
                        let (subject, reference) = pair(amplitude, measure, mode);
                        Comparison {
                            amplitude,
                            mode,
                            subject,
                            reference,
                        }
                    })
                })
                .collect();
            Comparisons {
                measure,
                tally: Tally::count(items.iter().map(Comparison::holds)),
                items,
            }
        })
        .collect()
}

/// Claim 2: the skyhook's largest value near each resonance against the
/// smaller of the two passive curves' there.
pub fn skyhook_suppresses(sweep: &Sweep) -> Vec<Comparisons> {
    compare(|a, m, mode| {
        let sky = largest_near(sweep, SKYHOOK, a, m, mode);
        let low = largest_near(sweep, PASSIVE_LOW, a, m, mode);
        let high = largest_near(sweep, PASSIVE_HIGH, a, m, mode);
        (sky, if low.1 <= high.1 { low } else { high })
    })
}

/// Claim 3: the higher passive current's largest value near each resonance
/// against the lower current's.
pub fn current_lowers(sweep: &Sweep) -> Vec<Comparisons> {
    compare(|a, m, mode| {
        (
            largest_near(sweep, PASSIVE_HIGH, a, m, mode),
            largest_near(sweep, PASSIVE_LOW, a, m, mode),
        )
    })
}

/// Relative changes from the declared filter to the much weaker one.
pub struct FilterChanges {
    pub a_s_h1: f64,
    pub x_s_h1: f64,
    pub x_s_mean: f64,
    pub a_s_p2p: f64,
}

/// Claims 4-6, from the time histories.
pub struct HistoryClaims<'a> {
    pub hysteretic: &'a Metrics,
    pub mean: &'a Metrics,
    pub weak_filter: &'a Metrics,
    pub low_gain: &'a Metrics,
    /// Claim 4: the crest factor and the HF RMS rise by more than `CLEAR`
    /// from the mean to the hysteretic model.
    pub hysteresis_spikes: Tally,
    /// Claim 5: both fall by more than `CLEAR` with the smaller gain.
    pub low_gain_calms: Tally,
    /// Claim 6: the first harmonics and the mean x_s change by less than
    /// `BARELY`, and the peak-to-peak does.
    pub filter: FilterChanges,
    pub filter_first_harmonic: Tally,
    pub filter_peak_to_peak: Tally,
    /// Fig. 7a: the filtered v_m's distance from eq. 6's mean, and whether
    /// eq. 6 is noisy (std above `CLEAR` of its mean) with the filter at its
    /// mean (within `BARELY`).
    pub filtered_mean_distance: f64,
    pub filter_gives_mean: Tally,
}

/// None if a time-history run failed.
pub fn history_claims(h: &[History]) -> Option<HistoryClaims<'_>> {
    let metrics = |k: usize| h[k].metrics.as_ref();
    let (Some(hy), Some(me), Some(weak), Some(low)) = (
        metrics(HYSTERETIC),
        metrics(MEAN),
        metrics(WEAK_FILTER),
        metrics(LOW_GAIN),
    ) else {
        return None;
    };
    let rises = |a: f64, b: f64| a > b * (1.0 + CLEAR);
    let falls = |a: f64, b: f64| a < b * (1.0 - CLEAR);
    let filter = FilterChanges {
        a_s_h1: relative_change(weak.a_h1, hy.a_h1),
        x_s_h1: relative_change(weak.x_s_h1, hy.x_s_h1),
        x_s_mean: relative_change(weak.x_s_mean, hy.x_s_mean),
        a_s_p2p: relative_change(weak.a_p2p_solver, hy.a_p2p_solver),
    };
    let filtered_mean_distance = relative_change(hy.v_m_mean, hy.v_m_raw_mean);
    Some(HistoryClaims {
        hysteretic: hy,
        mean: me,
        weak_filter: weak,
        low_gain: low,
        hysteresis_spikes: Tally::count([
            rises(hy.crest, me.crest),
            rises(hy.a_hf_rms, me.a_hf_rms),
        ]),
        low_gain_calms: Tally::count([
            falls(low.crest, hy.crest),
            falls(low.a_hf_rms, hy.a_hf_rms),
        ]),
        filter_first_harmonic: Tally::count(
            [filter.a_s_h1, filter.x_s_h1, filter.x_s_mean].map(|c| c < BARELY),
        ),
        filter_peak_to_peak: Tally::count([filter.a_s_p2p < BARELY]),
        filter,
        filtered_mean_distance,
        filter_gives_mean: Tally::count([
            hy.v_m_raw_std > CLEAR * hy.v_m_raw_mean && filtered_mean_distance < BARELY
        ]),
    })
}
