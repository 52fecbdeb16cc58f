//! The damper parameters of eqs. 1-5 as the fit sees them: their names and
//! units (MRDamper's declaration), which are free, and the unconstrained
//! coordinates the optimiser moves in, so that no step leaves the physical
//! range (no bound-constrained solver is needed).

use mr_suspension::models::mr_damper::VARIABLES;
use mr_suspension::physics::mr_damper::DamperParameters;

/// How an optimiser coordinate `u` maps to a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transform {
    /// `theta = u`.
    Linear,
    /// `theta = e^u`: a parameter declared `min = 0`, which must stay
    /// positive (a0 > 0 is required at initialization; f0, k1c, k1e, k4 are
    /// magnitudes).
    Log,
    /// `theta = tanh(u)`: k5, which must stay inside (-1, 1); at `|k5| >= 1`
    /// the force `f_t (tanh(...) - k5)` never changes sign.
    Tanh,
}

impl Transform {
    pub fn to_parameter(self, u: f64) -> f64 {
        match self {
            Transform::Linear => u,
            Transform::Log => u.exp(),
            Transform::Tanh => u.tanh(),
        }
    }

    /// The coordinate of `theta`, or why there is none.
    pub fn to_coordinate(self, theta: f64) -> Result<f64, String> {
        match self {
            Transform::Linear => Ok(theta),
            Transform::Log if theta > 0.0 => Ok(theta.ln()),
            Transform::Log => Err(format!("{theta} must be > 0")),
            Transform::Tanh if theta.abs() < 1.0 => Ok(theta.atanh()),
            Transform::Tanh => Err(format!("{theta} must lie strictly between -1 and 1")),
        }
    }
}

/// One parameter of eqs. 1-5.
pub struct Spec {
    /// Its name in the declaration and the FMUs (`I0`, not `i0`).
    pub name: &'static str,
    pub transform: Transform,
    pub get: fn(&DamperParameters) -> f64,
    pub set: fn(&mut DamperParameters, f64),
}

macro_rules! spec {
    ($name:literal, $field:ident, $transform:ident) => {
        Spec {
            name: $name,
            transform: Transform::$transform,
            get: |p| p.$field,
            set: |p, value| p.$field = value,
        }
    };
}

/// Table 1 without `k0`, which no equation uses, in the declaration's order.
pub const SPECS: [Spec; 15] = [
    spec!("a0", a0, Log),
    spec!("a1", a1, Linear),
    spec!("a2", a2, Linear),
    spec!("a3", a3, Linear),
    spec!("a4", a4, Linear),
    spec!("I0", i0, Linear),
    spec!("I1", i1, Linear),
    spec!("f0", f0, Log),
    spec!("k1c", k1c, Log),
    spec!("k1e", k1e, Log),
    spec!("k2", k2, Linear),
    spec!("k3", k3, Linear),
    spec!("k4", k4, Log),
    spec!("k5", k5, Tanh),
    spec!("k6", k6, Linear),
];

/// Fixed unless `--free` names them. `a0` sets the width of eq. 1's force
/// transition, about `4 / a0` = 3 mm/s: a sine stroke crosses it in well under
/// a millisecond, so at a test rig's 1-5 kHz one sample or none per crossing
/// falls inside it and the force data hardly constrain it.
pub const DEFAULT_FIXED: [&str; 1] = ["a0"];

/// The unit MRDamper declares for parameter `name` ("-" for none).
pub fn unit(name: &str) -> &'static str {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| v.unit)
        .unwrap_or("-")
}

pub fn index(name: &str) -> Result<usize, String> {
    SPECS.iter().position(|s| s.name == name).ok_or_else(|| {
        let names: Vec<&str> = SPECS.iter().map(|s| s.name).collect();
        format!(
            "no damper parameter `{name}` (they are {})",
            names.join(", ")
        )
    })
}

/// The parameters with `value` at index `k`.
pub fn with(mut p: DamperParameters, k: usize, value: f64) -> DamperParameters {
    (SPECS[k].set)(&mut p, value);
    p
}

/// Which parameters are free, and the values of all of them.
#[derive(Clone, Debug)]
pub struct Setup {
    pub start: DamperParameters,
    /// Indices into `SPECS`, in its order.
    pub free: Vec<usize>,
}

impl Setup {
    /// Table 1 as the start, `DEFAULT_FIXED` fixed; then `NAME=VALUE` of
    /// `starts` sets a start value, `NAME[=VALUE]` of `fixes` fixes a
    /// parameter (at VALUE, or at its start), and `frees` frees one.
    pub fn new(starts: &[String], fixes: &[String], frees: &[String]) -> Result<Self, String> {
        let mut start = DamperParameters::TABLE_1;
        let mut fixed: Vec<usize> = DEFAULT_FIXED.iter().map(|n| index(n).unwrap()).collect();
        let parse = |text: &str, need_value: bool| -> Result<(usize, Option<f64>), String> {
            let (name, value) = match text.split_once('=') {
                Some((name, value)) => {
                    let value: f64 = value
                        .trim()
                        .parse()
                        .ok()
                        .filter(|v: &f64| v.is_finite())
                        .ok_or_else(|| format!("`{text}`: `{value}` is not a finite number"))?;
                    (name.trim(), Some(value))
                }
                None if need_value => return Err(format!("`{text}`: expected NAME=VALUE")),
                None => (text.trim(), None),
            };
            Ok((index(name)?, value))
        };
        for text in starts {
            if let (k, Some(value)) = parse(text, true)? {
                start = with(start, k, value);
            }
        }
        for text in frees {
            let (k, _) = parse(text, false)?;
            fixed.retain(|&f| f != k);
        }
        for text in fixes {
            let (k, value) = parse(text, false)?;
            if let Some(value) = value {
                start = with(start, k, value);
            }
            if !fixed.contains(&k) {
                fixed.push(k);
            }
        }
        let free: Vec<usize> = (0..SPECS.len()).filter(|k| !fixed.contains(k)).collect();
        for &k in &free {
            let spec = &SPECS[k];
            spec.transform
                .to_coordinate((spec.get)(&start))
                .map_err(|e| format!("{} (free): {e}", spec.name))?;
        }
        Ok(Self { start, free })
    }

    /// The optimiser's coordinates of the free parameters of `p`.
    pub fn coordinates(&self, p: &DamperParameters) -> Vec<f64> {
        self.free
            .iter()
            .map(|&k| {
                SPECS[k]
                    .transform
                    .to_coordinate((SPECS[k].get)(p))
                    .expect("checked in Setup::new and kept by the transforms")
            })
            .collect()
    }

    /// The parameters at the coordinates `u` of the free ones.
    pub fn parameters(&self, u: &[f64]) -> DamperParameters {
        let mut p = self.start;
        for (&k, &u) in self.free.iter().zip(u) {
            (SPECS[k].set)(&mut p, SPECS[k].transform.to_parameter(u));
        }
        p
    }

    pub fn free_names(&self) -> Vec<&'static str> {
        self.free.iter().map(|&k| SPECS[k].name).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_of_the_group_is_a_spec_with_the_declared_bound() {
        let table = DamperParameters::TABLE_1;
        for spec in &SPECS {
            let declared = VARIABLES.iter().find(|v| v.name == spec.name).unwrap();
            assert_eq!(
                declared.min == 0.0,
                spec.transform == Transform::Log,
                "{}",
                spec.name
            );
            let mut p = table;
            (spec.set)(&mut p, 1234.5);
            assert_eq!((spec.get)(&p), 1234.5);
            assert_ne!(p, table, "{}", spec.name);
        }
    }

    #[test]
    fn coordinates_round_trip_and_options_apply() {
        let setup = Setup::new(
            &["k4=0.2".into()],
            &["k6".into(), "k5=0.5".into()],
            &["a0".into()],
        )
        .unwrap();
        assert!(!setup.free_names().contains(&"k6") && setup.free_names().contains(&"a0"));
        assert_eq!(setup.start.k5, 0.5);
        assert_eq!(setup.free.len(), 13);
        let u = setup.coordinates(&setup.start);
        let back = setup.parameters(&u);
        for &k in &setup.free {
            let (a, b) = ((SPECS[k].get)(&back), (SPECS[k].get)(&setup.start));
            assert!(
                (a - b).abs() <= 1e-15 * b.abs(),
                "{}: {a} {b}",
                SPECS[k].name
            );
        }
        assert!(
            Setup::new(&["k5=1.5".into()], &[], &[])
                .unwrap_err()
                .contains("k5")
        );
        // A fixed parameter may sit on its bound: k4 = 0 is the mean model.
        assert!(Setup::new(&[], &["k4=0".into()], &[]).is_ok());
        assert!(
            Setup::new(&["f0=-1".into()], &[], &[])
                .unwrap_err()
                .contains("f0")
        );
        assert!(
            Setup::new(&["k9=1".into()], &[], &[])
                .unwrap_err()
                .contains("no damper parameter `k9`")
        );
        assert!(
            Setup::new(&["k4".into()], &[], &[])
                .unwrap_err()
                .contains("NAME=VALUE")
        );
    }
}
