//! The hybrid modes (hysteresis branch, current side, Filippov lock), their
//! switch functions and the switches between them.
//!
//! Conventions: docs/MODEL.md#branch-relay, docs/MODEL.md#skyhook-switch,
//! docs/MODEL.md#sliding-lock.

use super::control::Forces;
use super::index::*;
use super::{Jacobian, QuarterCar, STATES, State};
use crate::physics::mr_damper::Branch;
use crate::solver::MAX_EVENTS;

/// Which side of `v = 0` an on-off law's current is computed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Compression,
    Rebound,
}

impl Side {
    pub fn sign(self) -> f64 {
        match self {
            Side::Compression => 1.0,
            Side::Rebound => -1.0,
        }
    }
    pub fn other(self) -> Side {
        match self {
            Side::Compression => Side::Rebound,
            Side::Rebound => Side::Compression,
        }
    }
    pub fn of(v: f64) -> Side {
        if v >= 0.0 {
            Side::Compression
        } else {
            Side::Rebound
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The piston moves; `side` matters only under the on-off laws (skyhook,
    /// groundhook, hybrid).
    Moving { branch: Branch, side: Side },
    /// Lock of an on-off law: `v = 0` is held (Filippov sliding).
    Locked { branch: Branch },
}

impl Mode {
    pub fn branch(&self) -> Branch {
        match *self {
            Mode::Moving { branch, .. } | Mode::Locked { branch } => branch,
        }
    }
}

/// While locked, the switch's duty cycle: the forces of the side whose current
/// is on (compression where both are) and of the other, and the weight of the
/// on side, the fraction of time an ideal switch holding the lock spends there.
pub(super) struct Duty {
    pub(super) weight: f64,
    pub(super) on: Forces,
    pub(super) off: Forces,
    pub(super) on_side: Side,
}

impl Duty {
    /// The duty-cycle average of the current: each side's current by its
    /// share of the time. Under eq. 8 and the groundhook the other side's
    /// current is 0, so it is `weight * on.current`; under the hybrid both can
    /// be on (skyhook on one side, groundhook on the other).
    pub(super) fn current(&self) -> f64 {
        self.weight * self.on.current + (1.0 - self.weight) * self.off.current
    }
}

impl QuarterCar {
    /// The relative acceleration `a_u - a_s` the damper would see at `v = 0`
    /// on `side` (used while locked to find where the lock ends).
    pub fn relative_acceleration_at_lock(
        &self,
        t: f64,
        y: &State,
        branch: Branch,
        side: Side,
    ) -> f64 {
        let f = self.force_value(y, branch, side, 0.0);
        let (a_s, a_u) = self.accelerations(t, y, f);
        a_u - a_s
    }

    /// Momentum-conserving projection onto the lock `v_u = v_s`.
    pub(super) fn lock(&self, y: &mut State) {
        let v = (self.sprung_mass * y[V_S] + self.unsprung_mass * y[V_U]) / self.total_mass();
        y[V_S] = v;
        y[V_U] = v;
    }

    /// The duty cycle at `force`, the force that holds the lock.
    pub(super) fn duty(&self, y: &State, branch: Branch, force: f64) -> Duty {
        let compression = self.forces(y, branch, Side::Compression, 0.0);
        let rebound = self.forces(y, branch, Side::Rebound, 0.0);
        let (on, off, on_side) = if compression.on {
            (compression, rebound, Side::Compression)
        } else {
            (rebound, compression, Side::Rebound)
        };
        let weight = if (on.force - off.force).abs() > 0.0 {
            ((force - off.force) / (on.force - off.force)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Duty {
            weight,
            on,
            off,
            on_side,
        }
    }

    /// The switch functions in `mode`: an event fires where one goes from
    /// positive to non-positive.
    pub(super) fn switch_functions(
        &self,
        mode: &Mode,
        t: f64,
        y: &State,
        dydt: &State,
        out: &mut [f64; MAX_EVENTS],
    ) -> usize {
        match *mode {
            Mode::Moving { branch, side } => {
                let mut n = 0;
                if self.has_hysteresis() {
                    // The relay: fires where the acceleration turns against the branch.
                    out[n] = branch.sign() * (dydt[V_U] - dydt[V_S]);
                    n += 1;
                }
                if self.has_side_switch() {
                    // The side's switch: fires where v reaches zero from the current side.
                    out[n] = side.sign() * (y[V_U] - y[V_S]);
                    n += 1;
                }
                n
            }
            Mode::Locked { branch } => {
                // The lock holds while the rebound side pushes v up and the
                // compression side pushes it down.
                out[0] = self.relative_acceleration_at_lock(t, y, branch, Side::Rebound);
                out[1] = -self.relative_acceleration_at_lock(t, y, branch, Side::Compression);
                2
            }
        }
    }

    /// While moving: the relay's `s da/dt`, from `d2y/dt2 = J dy/dt + df/dt`,
    /// and the side switch's `side a`. While locked the rates are not
    /// needed: the lock's ends are not grazed.
    pub(super) fn switch_function_rates(
        &self,
        mode: &Mode,
        dydt: &State,
        (jacobian, dfdt): &(Jacobian, State),
        out: &mut [f64; MAX_EVENTS],
    ) {
        out.fill(f64::NAN);
        if let Mode::Moving { branch, side } = *mode {
            let mut n = 0;
            if self.has_hysteresis() {
                // The V_U row of d2y/dt2 less the V_S row.
                let relative_jerk = (0..STATES)
                    .map(|c| (jacobian[(V_U, c)] - jacobian[(V_S, c)]) * dydt[c])
                    .sum::<f64>()
                    + dfdt[V_U]
                    - dfdt[V_S];
                out[n] = branch.sign() * relative_jerk;
                n += 1;
            }
            if self.has_side_switch() {
                out[n] = side.sign() * (dydt[V_U] - dydt[V_S]);
            }
        }
    }

    /// Switch `index` of `mode`, located at `(t, y)`: the new mode, and the
    /// state projected onto the lock where the damper locks.
    pub(super) fn switch(&self, mode: &mut Mode, index: usize, t: f64, y: &mut State) {
        match *mode {
            Mode::Moving { branch, side } => {
                let is_branch_event = self.has_hysteresis() && index == 0;
                if is_branch_event {
                    let flipped = match branch {
                        Branch::Accelerating => Branch::Decelerating,
                        Branch::Decelerating => Branch::Accelerating,
                    };
                    *mode = Mode::Moving {
                        branch: flipped,
                        side,
                    };
                } else {
                    // v reached zero under an on-off law: lock, or cross to the other side.
                    let rebound = self.relative_acceleration_at_lock(t, y, branch, Side::Rebound);
                    let compression =
                        self.relative_acceleration_at_lock(t, y, branch, Side::Compression);
                    if rebound > 0.0 && compression < 0.0 {
                        self.lock(y);
                        *mode = Mode::Locked { branch };
                    } else {
                        *mode = Mode::Moving {
                            branch,
                            side: side.other(),
                        };
                    }
                }
            }
            Mode::Locked { branch } => {
                // The lock ends towards the side whose acceleration now points
                // away from zero; the branch follows that acceleration.
                let (side, direction) = if index == 0 {
                    (Side::Rebound, Branch::Decelerating)
                } else {
                    (Side::Compression, Branch::Accelerating)
                };
                let branch = if self.has_hysteresis() {
                    direction
                } else {
                    branch
                };
                *mode = Mode::Moving { branch, side };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Control;
    use super::super::test_support::{CONTROLS, car, sample_state};
    use super::*;
    use crate::physics::mr_damper::Branch;
    use crate::solver::{MAX_EVENTS, System};

    #[test]
    fn event_rates_are_the_event_functions_change_along_the_motion() {
        // d/dt of each event function along the solution through (t, y),
        // by central differences on its second-order Taylor path.
        for control in CONTROLS {
            let q = car(control);
            for (branch, side) in [
                (Branch::Decelerating, Side::Rebound),
                (Branch::Accelerating, Side::Compression),
            ] {
                let mode = Mode::Moving { branch, side };
                let (y, t) = (sample_state(), 0.3);
                let dydt = q.rhs(&mode, t, &y);
                let linearization = q.jacobian(&mode, t, &y);
                let mut rates = [0.0; MAX_EVENTS];
                q.event_rates(&mode, t, &y, &dydt, &linearization, &mut rates);
                let second = linearization.0 * dydt + linearization.1;
                let along = |d: f64| {
                    let y_d = y + dydt * d + second * (0.5 * d * d);
                    let mut out = [0.0; MAX_EVENTS];
                    let n = q.events(&mode, t + d, &y_d, &q.rhs(&mode, t + d, &y_d), &mut out);
                    (out, n)
                };
                let h = 1e-5;
                let ((up, n), (down, _)) = (along(h), along(-h));
                assert_eq!(n, if q.has_side_switch() { 2 } else { 1 });
                for i in 0..n {
                    let fd = (up[i] - down[i]) / (2.0 * h);
                    assert!(
                        (fd - rates[i]).abs() < 1e-4 * fd.abs().max(1.0),
                        "{control:?} {mode:?} event {i}: fd {fd} analytic {}",
                        rates[i]
                    );
                }
            }
        }
    }

    #[test]
    fn lock_current_averages_both_sides_under_the_hybrid() {
        // At v = 0 with both masses moving up, the hybrid's groundhook term is
        // on in compression and its skyhook term in rebound: both sides carry
        // current, and a holding force halfway between the sides' forces
        // spends half the time on each.
        let q = car(Control::Hybrid {
            sky_gain: 7.0,
            ground_gain: 7.0,
            blend: 0.25,
            max_current: 1.0,
        });
        let mut y = sample_state();
        y[V_S] = 0.05;
        y[V_U] = 0.05;
        let branch = Branch::Accelerating;
        let compression = q.force_value(&y, branch, Side::Compression, 0.0);
        let rebound = q.force_value(&y, branch, Side::Rebound, 0.0);
        let duty = q.duty(&y, branch, 0.5 * (compression + rebound));
        let (i_compression, i_rebound) = (0.75 * 7.0 * 0.05, 0.25 * 7.0 * 0.05);
        assert!((duty.weight - 0.5).abs() < 1e-12, "{}", duty.weight);
        let expected = 0.5 * (i_compression + i_rebound);
        assert!(
            (duty.current() - expected).abs() < 1e-12,
            "{}",
            duty.current()
        );
        // Under eq. 8 only the rebound side (skyhook on for v_s > 0) carries current.
        let sky = car(Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        });
        let (c, r) = (
            sky.force_value(&y, branch, Side::Compression, 0.0),
            sky.force_value(&y, branch, Side::Rebound, 0.0),
        );
        let duty = sky.duty(&y, branch, 0.5 * (c + r));
        assert_eq!(duty.on_side, Side::Rebound);
        assert!((duty.current() - 0.5 * 7.0 * 0.05).abs() < 1e-12);
    }

    #[test]
    fn locked_motion_keeps_the_masses_together() {
        // While locked both masses share one acceleration, the tire force over
        // the total mass, and the damper carries m_s a + k_s (x_s - x_u).
        let q = car(Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        });
        let mut y = sample_state();
        q.lock(&mut y);
        let momentum = 288.9 * 0.05 + 28.6 * -0.09;
        assert!((y[V_S] * (288.9 + 28.6) - momentum).abs() < 1e-12);
        let mode = Mode::Locked {
            branch: Branch::Accelerating,
        };
        let dy = q.rhs(&mode, 0.2, &y);
        assert_eq!(dy[V_S], dy[V_U]);
        let e = q.evaluate(&mode, 0.2, &y);
        let check = 288.9 * e.sprung_acceleration + 19_960.0 * (y[X_S] - y[X_U]);
        assert!((e.damper_force - check).abs() < 1e-9);
        // Newton for the wheel with that force gives the same acceleration.
        let a_u = (e.tire_force + 19_960.0 * (y[X_S] - y[X_U]) - e.damper_force) / 28.6;
        assert!((a_u - e.unsprung_acceleration).abs() < 1e-9);
    }
}
