//! Scalar root finding on `[0, 1]` for a function positive at 0 and not
//! positive at 1: the bracket both finders keep, the secant method for
//! expensive points and the Illinois method for cheap ones. Both return the
//! bracket's end on the non-positive side, where an event has fired.

/// A bracket `[lo, hi]` of a root of `g` on `[0, 1]`: `g(lo) > 0 >= g(hi)`.
struct Bracket {
    lo: f64,
    g_lo: f64,
    hi: f64,
    g_hi: f64,
}

impl Bracket {
    /// `[0, 1]`, with `g` positive at 0 and not positive at 1.
    #[inline]
    fn new((g_start, g_end): (f64, f64)) -> Self {
        Self {
            lo: 0.0,
            g_lo: g_start,
            hi: 1.0,
            g_hi: g_end,
        }
    }

    #[inline]
    fn width(&self) -> f64 {
        self.hi - self.lo
    }

    #[inline]
    fn contains(&self, theta: f64) -> bool {
        theta > self.lo && theta < self.hi
    }

    /// `theta` if it lies inside, else the regula falsi point, or the middle
    /// where that fails too.
    #[inline]
    fn inside(&self, theta: f64) -> f64 {
        if self.contains(theta) {
            return theta;
        }
        let falsi = self.hi - self.g_hi * (self.hi - self.lo) / (self.g_hi - self.g_lo);
        if self.contains(falsi) {
            falsi
        } else {
            0.5 * (self.lo + self.hi)
        }
    }

    /// Narrows to `theta`, where `g` is `value`; whether that is the fired side.
    #[inline]
    fn narrow(&mut self, theta: f64, value: f64) -> bool {
        let fired = value <= 0.0;
        if fired {
            self.hi = theta;
            self.g_hi = value;
        } else {
            self.lo = theta;
            self.g_lo = value;
        }
        fired
    }
}

/// A root of `g` on `[0, 1]`, positive at 0 (`g_ends.0`) and not positive at
/// 1 (`g_ends.1`), from `guess`: secant steps through the two latest points,
/// which converge faster than regula falsi's (one of its points stays at a
/// far end for a while), kept inside the bracket of the points seen so far
/// (a regula falsi step where a secant step would leave it). Where each point
/// costs a real step of the solver, it pays to stop as soon as a point on the fired
/// side is within `width` of the root by the secant's estimate, without
/// spending another point to close the bracket. Returns that point (the
/// bracket's end on the non-positive side), after at most `iterations` points
/// or when `g` returns `None`.
#[inline]
pub(super) fn secant(
    g_ends: (f64, f64),
    guess: f64,
    iterations: usize,
    width: f64,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> f64 {
    let mut bracket = Bracket::new(g_ends);
    let mut last: Option<(f64, f64)> = None;
    let mut theta = guess;
    for _ in 0..iterations {
        if bracket.width() <= width {
            break;
        }
        theta = bracket.inside(theta);
        let Some(value) = g(theta) else {
            break;
        };
        let fired = bracket.narrow(theta, value);
        // The secant through this point and the last (the opposite end of the
        // bracket at first: interpolation, not extrapolation).
        let (other, g_other) = last.unwrap_or(if fired {
            (bracket.lo, bracket.g_lo)
        } else {
            (bracket.hi, bracket.g_hi)
        });
        last = Some((theta, value));
        let next = theta - value * (theta - other) / (value - g_other);
        if (next - theta).abs() <= width {
            if fired {
                break;
            }
            // Converged from the positive side: one point just past the
            // root, on the fired side and within the width of it.
            theta = next + 0.5 * width;
        } else {
            theta = next;
        }
    }
    bracket.hi
}

/// The Illinois variant of regula falsi on `[0, 1]` for `g`, positive at 0
/// (`g_ends.0`) and not positive at 1 (`g_ends.1`): superlinear, and it never
/// leaves the bracket. Starts from `guess` if given, stops after `iterations`,
/// when the bracket is narrower than `width`, or when `g` returns `None`.
/// Returns the bracket's end on the non-positive side.
#[inline]
pub(super) fn illinois(
    g_ends: (f64, f64),
    mut guess: Option<f64>,
    iterations: usize,
    width: f64,
    mut g: impl FnMut(f64) -> Option<f64>,
) -> f64 {
    let mut bracket = Bracket::new(g_ends);
    let mut side = 0i8;
    for _ in 0..iterations {
        if bracket.width() <= width {
            break;
        }
        // A guess outside, or the regula falsi point where there is none.
        let theta = bracket.inside(guess.take().unwrap_or(f64::NAN));
        let Some(value) = g(theta) else {
            break;
        };
        // Where the same end moves twice, halve the other end's value: the
        // next point then falls nearer it, and the bracket shrinks from both sides.
        if bracket.narrow(theta, value) {
            if side == -1 {
                bracket.g_lo *= 0.5;
            }
            side = -1;
        } else {
            if side == 1 {
                bracket.g_hi *= 0.5;
            }
            side = 1;
        }
    }
    bracket.hi
}

#[cfg(test)]
mod tests {
    use super::{illinois, secant};

    /// Counts the points a root finder asks for on `g`, and checks the answer:
    /// on the fired side (`g <= 0`) and within `width` of the root.
    fn solve(
        finder: impl Fn(&mut dyn FnMut(f64) -> Option<f64>) -> f64,
        g: impl Fn(f64) -> f64,
        root: f64,
        width: f64,
    ) -> usize {
        let mut points = 0;
        let theta = finder(&mut |theta| {
            points += 1;
            Some(g(theta))
        });
        assert!(g(theta) <= 0.0, "theta {theta} is not on the fired side");
        assert!(
            theta >= root && theta - root <= width,
            "theta {theta} vs root {root}"
        );
        points
    }

    #[test]
    fn secant_finds_the_fired_side_in_fewer_points_than_illinois() {
        let width = 1e-12;
        // Smooth, curved and nearly flat at the ends: the shapes of a
        // switch function crossing zero inside a step; the guesses are a few per
        // cent off, as the dense output's are.
        let cases: [(&dyn Fn(f64) -> f64, f64); 3] = [
            (&|x: f64| 0.6 - x * x, 0.8),
            (&|x: f64| (2.0 * x).cos() - 0.5 * x, 0.62),
            (&|x: f64| (0.3 - x).powi(3) + 1e-3 * (0.3 - x), 0.33),
        ];
        for (g, guess) in cases {
            // The root's fired side by bisection, to the last bit.
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if g(mid) > 0.0 { lo = mid } else { hi = mid }
            }
            let root = hi;
            let ends = (g(0.0), g(1.0));
            let by_secant = solve(|f| secant(ends, guess, 60, width, f), g, root, width);
            let by_illinois = solve(
                |f| illinois(ends, Some(guess), 60, width, f),
                g,
                root,
                width,
            );
            assert!(
                by_secant <= by_illinois,
                "root {root}: secant {by_secant} points, illinois {by_illinois}"
            );
        }
    }

    #[test]
    fn secant_survives_a_flat_pair_and_a_guess_outside() {
        // Equal values make the secant undefined; a guess outside the bracket
        // must not be evaluated there.
        let g = |x: f64| if x < 0.5 { 1.0 } else { -1.0 };
        let mut outside = false;
        let theta = secant((1.0, -1.0), 1.5, 200, 1e-12, |x| {
            outside |= !(0.0..=1.0).contains(&x);
            Some(g(x))
        });
        assert!(!outside);
        assert!(g(theta) <= 0.0 && (theta - 0.5).abs() < 1e-9, "{theta}");
        // A failing point stops the search with the bracket's fired end.
        assert_eq!(secant((1.0, -1.0), 0.5, 60, 1e-12, |_| None), 1.0);
    }
}
