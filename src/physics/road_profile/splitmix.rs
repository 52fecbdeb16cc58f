//! SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014; the constants of Vigna's reference `splitmix64.c`):
//! the road's phases, written out so that a seed gives the same phases on every
//! platform and with every compiler, whatever a crate's version does.

/// The generator's state: a 64-bit counter advanced by the golden-ratio
/// increment, each output a mix of it.
#[derive(Clone, Copy, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on [0, 1): the upper 53 bits of the next output times 2^-53
    /// (exact: every such value is a double).
    pub fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_sequence() {
        // The first outputs of the reference implementation from state 0.
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn unit_values_lie_in_the_half_open_interval_and_fill_it() {
        let mut g = SplitMix64::new(12345);
        let values: Vec<f64> = (0..100_000).map(|_| g.next_unit()).collect();
        assert!(values.iter().all(|&u| (0.0..1.0).contains(&u)));
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        // The mean of 1e5 uniforms has a standard deviation of 0.29/316 = 9e-4.
        assert!((mean - 0.5).abs() < 5e-3, "{mean}");
    }
}
