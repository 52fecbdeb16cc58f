//! A half-sine bump on the road: `height sin(pi (s - position) / length)` for
//! `position <= s < position + length`, zero elsewhere. Its ends are kinks (the
//! slope jumps), which [`Bump::edge_time`] turns into exact time events.

use crate::physics::elementary::sin_cos_turns;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// m; negative for a dip.
    pub height: f64,
    /// m, > 0.
    pub length: f64,
    /// Where it starts along the road, m.
    pub position: f64,
}

impl Bump {
    /// Where it ends along the road, m (rounded once; the same value decides
    /// membership and the end's time event).
    pub fn end(&self) -> f64 {
        self.position + self.length
    }

    /// `(z, dz/ds)` at `s`: right-continuous, so at each end the value beyond it.
    #[inline]
    pub fn at(&self, s: f64) -> (f64, f64) {
        if !(s >= self.position && s < self.end()) {
            return (0.0, 0.0);
        }
        // sin(pi u) and cos(pi u) with u = (s - position) / length: half a turn.
        let u = (s - self.position) / self.length;
        let (sin, cos) = sin_cos_turns(0.5 * u);
        (self.height * sin, self.height * PI / self.length * cos)
    }

    /// `d2z/ds2` at `s`: `-height (pi / length)^2 sin(pi u)`, zero at both ends
    /// and outside, so continuous where the slope jumps (no side to choose).
    pub fn curvature(&self, s: f64) -> f64 {
        if !(s >= self.position && s < self.end()) {
            return 0.0;
        }
        let u = (s - self.position) / self.length;
        let (sin, _) = sin_cos_turns(0.5 * u);
        let k = PI / self.length;
        -self.height * k * k * sin
    }

    /// `(z, dz/ds)` at `s` as the limit from below: at an edge the value before it.
    pub fn at_left(&self, s: f64) -> (f64, f64) {
        if s == self.position {
            (0.0, 0.0)
        } else if s == self.end() {
            // sin(pi) = 0 and cos(pi) = -1.
            (0.0, -self.height * PI / self.length)
        } else {
            self.at(s)
        }
    }

    /// The edges along the road, m: start and end.
    pub fn edges(&self) -> [f64; 2] {
        [self.position, self.end()]
    }

    /// The earliest time `t` with `speed t >= edge`, for `speed > 0`: at that
    /// double the profile is already past the edge, so an importer that stops
    /// there for the event sees the new slope.
    pub fn edge_time(edge: f64, speed: f64) -> f64 {
        let mut t = edge / speed;
        while speed * t < edge {
            t = next_up(t);
        }
        while speed * next_down(t) >= edge {
            t = next_down(t);
        }
        t
    }
}

/// The next double above a finite `x`.
fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BUMP: Bump = Bump {
        height: 0.05,
        length: 2.0,
        position: 10.0,
    };

    #[test]
    fn is_a_half_sine_between_its_edges() {
        for i in 0..=100 {
            let s = 9.0 + i as f64 * 0.04;
            let (z, slope) = BUMP.at(s);
            let u = (s - 10.0) / 2.0;
            let (expected, expected_slope) = if (0.0..1.0).contains(&u) {
                (0.05 * (PI * u).sin(), 0.05 * PI / 2.0 * (PI * u).cos())
            } else {
                (0.0, 0.0)
            };
            assert!((z - expected).abs() < 1e-16, "{s}");
            assert!((slope - expected_slope).abs() < 1e-15, "{s}");
        }
        assert_eq!(BUMP.at(11.0).0, 0.05);
        // The slope jumps at both edges by height pi / length.
        let jump = 0.05 * PI / 2.0;
        assert_eq!(BUMP.at(10.0), (0.0, jump));
        assert_eq!(BUMP.at(next_down(10.0)), (0.0, 0.0));
        assert_eq!(BUMP.at(12.0), (0.0, 0.0));
        let (z, slope) = BUMP.at(next_down(12.0));
        assert!(z.abs() < 1e-15 && (slope + jump).abs() < 1e-15);
        // From below: before the start nothing, at the end the falling slope.
        assert_eq!(BUMP.at_left(10.0), (0.0, 0.0));
        assert_eq!(BUMP.at_left(12.0), (0.0, -jump));
        assert_eq!(BUMP.at_left(11.0), BUMP.at(11.0));
    }

    #[test]
    fn edge_times_are_the_first_doubles_past_the_edges() {
        for speed in [0.3, 1.0, 7.0, 13.9, 20.0, 33.3, 1e-3] {
            for edge in [10.0, 12.0, 0.1, 1e5 + 0.3, -4.0, 0.0] {
                let t = Bump::edge_time(edge, speed);
                assert!(speed * t >= edge, "{edge} at {speed}");
                assert!(speed * next_down(t) < edge, "{edge} at {speed}");
                assert!(
                    (t - edge / speed).abs() <= 4.0 * f64::EPSILON * (edge / speed).abs() + 1e-300
                );
            }
        }
    }
}
