//! When a switch function calls for its switch under Model Exchange, where the
//! importer, not our solver, finds the sign changes.

/// Whether a switch function at value `g` calls for its switch: where it is
/// negative, or zero once `armed` (positive at the last event or the start).
///
/// A zero that was never positive does not switch, so a function that starts
/// at zero and stays there (a car at rest, `v = 0`) does not flip its mode
/// back and forth. A negative one always does, also where the importer saw no
/// sign change: a root finder that starts at a zero takes the sign the
/// function then moves to as its initial sign, and reports no root.
pub fn fires(armed: bool, g: f64) -> bool {
    g < 0.0 || (armed && g <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::fires;

    #[test]
    fn negative_always_fires_zero_only_when_armed_positive_never() {
        assert!(fires(false, -1e-300) && fires(true, -2.0));
        assert!(fires(true, 0.0) && !fires(false, 0.0));
        assert!(!fires(true, 1e-300) && !fires(false, 3.0));
    }
}
