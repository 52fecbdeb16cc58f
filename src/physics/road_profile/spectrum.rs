//! ISO 8608's displacement spectrum and its discretisation into the cosines of
//! the profile (docs/MODEL.md#road): the classes' values, the frequency grid and
//! the amplitudes.

use super::power_law::powf;

/// The reference spatial frequency of ISO 8608, cycles/m.
pub const N0: f64 = 0.1;

/// `Gd(n0)` of class A, m^3 (the geometric mean of its range, 16e-6 m^3); each
/// class up to H is 4 times the one before.
const CLASS_A_GD_N0: f64 = 16e-6;

/// Cosines per octave of the grid: enough that a cell holds 1/32 of an octave,
/// so the power a band edge splits off is a few percent of the band's.
pub const CELLS_PER_OCTAVE: u32 = 32;

/// The widest band, in octaves (`n_max / n_min <= 2^16`): at most 512 cosines.
pub const MAX_OCTAVES: u32 = 16;

/// The geometric-mean `Gd(n0)` of ISO 8608 class `class` (1 = A to 8 = H), m^3.
pub fn class_gd_n0(class: i32) -> Option<f64> {
    (1..=8)
        .contains(&class)
        // A power of 4 times 16e-6: the multiplication is exact.
        .then(|| CLASS_A_GD_N0 * f64::from(1u32 << (2 * (class - 1))))
}

/// `Gd(n) = Gd(n0) (n/n0)^-w`, m^3.
pub fn displacement_psd(gd_n0: f64, waviness: f64, n: f64) -> f64 {
    gd_n0 * powf(n / N0, -waviness)
}

/// One cosine of the profile: `amplitude cos(2 pi (frequency s + phase))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Component {
    /// Spatial frequency, cycles/m: the geometric centre of its cell.
    pub frequency: f64,
    /// `sqrt(2 Gd(frequency) width)`, m: its mean square is the cell's power (to
    /// `(w^2 - 2w) (ln 2/32)^2 / 24` relative, 0 for w = 2: docs/MODEL.md#road).
    pub amplitude: f64,
    /// The width of its cell, cycles/m.
    pub width: f64,
}

/// `2^(1/32)`: five square roots of 2, each correctly rounded.
fn cell_ratio() -> f64 {
    let mut r = 2.0f64;
    for _ in 0..CELLS_PER_OCTAVE.trailing_zeros() {
        r = r.sqrt();
    }
    r
}

/// The cells of `[n_min, n_max]`: edges `n_min r^k` (repeated products, `r = 2^(1/32)`),
/// the last cut at `n_max`, each with its cosine at the cell's geometric centre.
pub fn components(gd_n0: f64, waviness: f64, n_min: f64, n_max: f64) -> Vec<Component> {
    let r = cell_ratio();
    let mut cells = Vec::new();
    let mut low = n_min;
    while low < n_max {
        let high = (low * r).min(n_max);
        let frequency = (low * high).sqrt();
        let width = high - low;
        let psd = displacement_psd(gd_n0, waviness, frequency);
        cells.push(Component {
            frequency,
            amplitude: (2.0 * psd * width).sqrt(),
            width,
        });
        low = high;
    }
    cells
}

/// `integral of Gd(n) dn` from `a` to `b`, in closed form (the variance a band holds).
pub fn band_power(gd_n0: f64, waviness: f64, a: f64, b: f64) -> f64 {
    if waviness == 1.0 {
        gd_n0 * N0 * super::power_law::ln(b / a)
    } else {
        let e = 1.0 - waviness;
        gd_n0 * N0 * (powf(b / N0, e) - powf(a / N0, e)) / e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GD_C: f64 = 256e-6;

    #[test]
    fn classes_are_the_standards_geometric_means() {
        let expected = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (class, value) in (1..=8).zip(expected) {
            let gd = class_gd_n0(class).unwrap();
            assert!((gd / (value * 1e-6) - 1.0).abs() < 1e-15, "class {class}");
        }
        assert_eq!(class_gd_n0(0), None);
        assert_eq!(class_gd_n0(9), None);
    }

    #[test]
    fn the_grid_covers_the_band_in_32_cells_per_octave() {
        let c = components(GD_C, 2.0, 0.011, 2.83);
        // log2(2.83 / 0.011) = 8.007 octaves: 256 whole cells and a part.
        assert_eq!(c.len(), 257);
        let total: f64 = c.iter().map(|k| k.width).sum();
        assert!((total - (2.83 - 0.011)).abs() < 1e-12);
        for pair in c.windows(2) {
            let ratio = pair[1].frequency / pair[0].frequency;
            if pair[1].width / pair[1].frequency > 0.02 {
                assert!((ratio - 2f64.powf(1.0 / 32.0)).abs() < 1e-12);
            }
        }
        assert!(c[0].frequency > 0.011 && c[256].frequency < 2.83);
    }

    #[test]
    fn the_cosines_hold_the_psds_variance() {
        // Mean square of a sum of cosines with independent phases: sum of a^2/2, against
        // the closed-form integral of Gd over the band. On a cell of log-width
        // h = ln 2 / 32, Gd at the geometric centre times the width is the integral
        // times 1 - (a^2 - 1) h^2 / 24 + O(h^4), a = 1 - w: exact to second order for
        // w = 2 (and 0), 1.5e-5 high for w = 1.5, 5.9e-5 low for w = 3. The partial
        // last cell and the h^4 terms change that by under 1e-7.
        let h = std::f64::consts::LN_2 / 32.0;
        for w in [2.0, 1.5, 3.0, 1.0, 0.0, 2.5] {
            let c = components(GD_C, w, 0.011, 2.83);
            let variance: f64 = c.iter().map(|k| 0.5 * k.amplitude * k.amplitude).sum();
            let exact = band_power(GD_C, w, 0.011, 2.83);
            let a: f64 = 1.0 - w;
            let expected = (a * a - 1.0) * h * h / 24.0;
            let error = 1.0 - variance / exact;
            assert!(
                (error - expected).abs() < 1e-7,
                "w = {w}: {error:e} vs {expected:e}"
            );
        }
        // For w = 2 the integral is Gd(n0) n0^2 (1/n_min - 1/n_max).
        let exact = GD_C * N0 * N0 * (1.0 / 0.011 - 1.0 / 2.83);
        assert!((band_power(GD_C, 2.0, 0.011, 2.83) / exact - 1.0).abs() < 1e-14);
    }

    #[test]
    fn each_octave_band_holds_its_share_within_ten_percent() {
        // Octave bands centred on 2^j cycles/m (j = -6..1), from 0.01105 to 2.83: the
        // power of the cosines in each against the integral of Gd over it.
        for w in [2.0, 1.5, 3.0] {
            let c = components(GD_C, w, 0.011, 2.83);
            for j in -6..=1 {
                let centre = 2f64.powi(j);
                let (a, b) = (centre / 2f64.sqrt(), centre * 2f64.sqrt());
                let power: f64 = c
                    .iter()
                    .filter(|k| (a..b).contains(&k.frequency))
                    .map(|k| 0.5 * k.amplitude * k.amplitude)
                    .sum();
                let error = power / band_power(GD_C, w, a, b) - 1.0;
                // A cell is 1/32 octave: a band edge moves at most half a cell's power.
                assert!(error.abs() < 0.05, "w = {w}, band at {centre}: {error:+.4}");
            }
        }
    }
}
