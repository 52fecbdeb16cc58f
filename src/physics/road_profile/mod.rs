//! A road profile as a closed-form function of the distance `s` along it
//! (docs/MODEL.md#road): ISO 8608's random profile as a sum of cosines with
//! seeded phases, plus an optional half-sine bump. Being a function, it gives the
//! same value at the same `s` whatever steps an importer takes, and it uses only
//! correctly rounded operations and the crate's own sine and cosine, so the same
//! bits on every platform.

pub mod bump;
pub mod power_law;
pub mod spectrum;
pub mod splitmix;

use crate::physics::elementary::sin_cos_turns;
use bump::Bump;
use spectrum::Component;
use splitmix::SplitMix64;
use std::f64::consts::TAU;

/// What defines a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadParameters {
    /// `Gd(n0)`, m^3 (from the class or given).
    pub gd_n0: f64,
    pub waviness: f64,
    /// The band, cycles/m.
    pub n_min: f64,
    pub n_max: f64,
    pub seed: i32,
    pub bump: Option<Bump>,
}

impl RoadParameters {
    /// Why these parameters make no profile, if they do not.
    pub fn check(&self) -> Result<(), String> {
        if !(self.gd_n0 >= 0.0 && self.gd_n0.is_finite()) {
            return Err(format!(
                "Gd(n0) = {} m3 must be finite and >= 0",
                self.gd_n0
            ));
        }
        if !(self.waviness >= 0.0 && self.waviness <= 10.0) {
            return Err(format!("waviness = {} must lie in [0, 10]", self.waviness));
        }
        if !(self.n_min > 0.0 && self.n_max > self.n_min && self.n_max.is_finite()) {
            return Err(format!(
                "the band n_min = {}, n_max = {} cycles/m needs 0 < n_min < n_max",
                self.n_min, self.n_max
            ));
        }
        let widest = f64::from(1u32 << spectrum::MAX_OCTAVES);
        if self.n_max / self.n_min > widest {
            return Err(format!(
                "the band n_min = {}, n_max = {} cycles/m spans more than {} octaves",
                self.n_min,
                self.n_max,
                spectrum::MAX_OCTAVES
            ));
        }
        if let Some(b) = self.bump {
            if !(b.length > 0.0 && b.length.is_finite()) {
                return Err(format!(
                    "bump_length = {} m must be > 0 for a bump of height {} m",
                    b.length, b.height
                ));
            }
        }
        Ok(())
    }
}

/// One cosine, ready to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Term {
    frequency: f64,
    /// Phase in turns, in [0, 1).
    phase: f64,
    amplitude: f64,
    /// `2 pi frequency amplitude`: the slope's amplitude, 1/m times m.
    slope: f64,
    /// `2 pi frequency` times that: the curvature's amplitude, 1/m.
    curvature: f64,
}

/// The profile of a set of parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadProfile {
    parameters: RoadParameters,
    terms: Vec<Term>,
    /// The random part's mean square, `sum a^2 / 2`, m^2.
    variance: f64,
}

impl RoadProfile {
    /// The cosines of the spectrum, each given the next phase of SplitMix64 seeded
    /// with `seed` sign-extended to 64 bits, in order of increasing frequency.
    pub fn new(parameters: RoadParameters) -> Result<Self, String> {
        parameters.check()?;
        let mut phases = SplitMix64::new(i64::from(parameters.seed) as u64);
        let terms: Vec<Term> = spectrum::components(
            parameters.gd_n0,
            parameters.waviness,
            parameters.n_min,
            parameters.n_max,
        )
        .iter()
        .map(
            |&Component {
                 frequency,
                 amplitude,
                 ..
             }| Term {
                frequency,
                phase: phases.next_unit(),
                amplitude,
                slope: TAU * frequency * amplitude,
                curvature: TAU * frequency * (TAU * frequency * amplitude),
            },
        )
        .collect();
        if terms.iter().any(|t| !t.amplitude.is_finite()) {
            return Err(format!(
                "Gd(n0) = {} m3 with waviness {} overflows over the band",
                parameters.gd_n0, parameters.waviness
            ));
        }
        let variance = terms.iter().map(|t| 0.5 * t.amplitude * t.amplitude).sum();
        Ok(Self {
            parameters,
            terms,
            variance,
        })
    }

    pub fn parameters(&self) -> &RoadParameters {
        &self.parameters
    }

    /// How many cosines one evaluation sums.
    pub fn components(&self) -> usize {
        self.terms.len()
    }

    /// The RMS of the random part, m.
    pub fn rms(&self) -> f64 {
        self.variance.sqrt()
    }

    /// `(z, dz/ds)` at `s`, m and m/m: the cosines summed in order of increasing
    /// frequency, plus the bump.
    pub fn at(&self, s: f64) -> (f64, f64) {
        self.at_side(s, false)
    }

    /// [`Self::at`], with the bump's value at an edge taken from below (`left`) or
    /// above: the profile is continuous there, its slope is not.
    pub fn at_side(&self, s: f64, left: bool) -> (f64, f64) {
        let mut z = 0.0;
        let mut slope = 0.0;
        for t in &self.terms {
            let (sin, cos) = sin_cos_turns(t.frequency * s + t.phase);
            z += t.amplitude * cos;
            slope -= t.slope * sin;
        }
        if let Some(bump) = &self.parameters.bump {
            let (bz, bslope) = if left { bump.at_left(s) } else { bump.at(s) };
            z += bz;
            slope += bslope;
        }
        (z, slope)
    }

    /// `d2z/ds2` at `s`, 1/m: the cosines' second derivatives in the order of
    /// [`Self::at_side`], plus the bump's, which is continuous at its edges.
    pub fn curvature(&self, s: f64) -> f64 {
        let mut curvature = 0.0;
        for t in &self.terms {
            let (_, cos) = sin_cos_turns(t.frequency * s + t.phase);
            curvature -= t.curvature * cos;
        }
        if let Some(bump) = &self.parameters.bump {
            curvature += bump.curvature(s);
        }
        curvature
    }
}

#[cfg(test)]
mod tests;
