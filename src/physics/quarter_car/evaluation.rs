//! The quantities an observer reads at one point: accelerations, damper force,
//! coil current, tire force and the road.

use super::index::*;
use super::{ControlState, Mode, QuarterCar, State};
use crate::physics::peak_velocity::instantaneous_peak_velocity;

/// Everything an observer may want at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    pub sprung_acceleration: f64,
    pub unsprung_acceleration: f64,
    pub damper_force: f64,
    /// The coil current; while locked, the duty-cycle average of the ideal
    /// on-off switch that holds the lock (the two sides' currents weighted by
    /// the Filippov weights).
    pub current: f64,
    pub control_state: ControlState,
    /// Eq. 6 before the filter.
    pub raw_peak_velocity: f64,
    /// Force of the tire on the wheel, up positive (dynamic part).
    pub tire_force: f64,
    pub road: (f64, f64, f64),
}

impl QuarterCar {
    /// The outputs at `(t, y)` in `mode`.
    pub fn evaluate(&self, mode: &Mode, t: f64, y: &State) -> Evaluation {
        let (x_i, v_i, a_i) = self.road.at(t);
        let tire_force = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let x = y[X_U] - y[X_S];
                // The outputs need no derivatives: the force alone, as in rhs.
                let current = self.current(y, side);
                let force = self.force_value(y, branch, side, v);
                let (a_s, a_u) = self.accelerations_on(x_i, v_i, y, force);
                Evaluation {
                    sprung_acceleration: a_s,
                    unsprung_acceleration: a_u,
                    damper_force: force,
                    current: current.value,
                    control_state: self.control_state(current.value, current.on),
                    raw_peak_velocity: instantaneous_peak_velocity(x, v, a_u - a_s),
                    tire_force,
                    road: (x_i, v_i, a_i),
                }
            }
            Mode::Locked { branch } => {
                let a = tire_force / self.total_mass();
                let force = self.sprung_mass * a + self.suspension_stiffness * (y[X_S] - y[X_U]);
                let duty = self.duty(y, branch, force);
                Evaluation {
                    sprung_acceleration: a,
                    unsprung_acceleration: a,
                    damper_force: force,
                    current: duty.current(),
                    control_state: ControlState::Locked,
                    raw_peak_velocity: 0.0,
                    tire_force,
                    road: (x_i, v_i, a_i),
                }
            }
        }
    }

    /// The right-hand side at the point `e` was evaluated at, from its
    /// accelerations and eq. 6 value (no second force evaluation): equal to
    /// `rhs` there bit for bit, the same expressions of the same values.
    pub fn rate_at(&self, y: &State, e: &Evaluation) -> State {
        let (dm, dr) = self.filter_rates(y, e.raw_peak_velocity);
        State::from([
            y[V_S],
            e.sprung_acceleration,
            y[V_U],
            e.unsprung_acceleration,
            dm,
            dr,
        ])
    }

    /// [`QuarterCar::evaluate`] at a point whose right-hand side `dydt` is
    /// already known (the solver's last point) and whose road displacement and
    /// velocity are `road`: no damper force evaluation. While moving, the
    /// accelerations are `dydt`'s and the force follows from Newton for the
    /// sprung mass, `m_s a_s + k_s (x_s - x_u)` (equal to the damper's force to
    /// rounding); while locked it is [`QuarterCar::evaluate`].
    pub fn evaluate_with_rate(
        &self,
        mode: &Mode,
        t: f64,
        y: &State,
        dydt: &State,
        road: (f64, f64, f64),
    ) -> Evaluation {
        let Mode::Moving { side, .. } = *mode else {
            return self.evaluate(mode, t, y);
        };
        let (x_i, v_i, _) = road;
        let tire_force = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        let (a_s, a_u) = (dydt[V_S], dydt[V_U]);
        let current = self.current(y, side);
        Evaluation {
            sprung_acceleration: a_s,
            unsprung_acceleration: a_u,
            damper_force: self.sprung_mass * a_s + self.suspension_stiffness * (y[X_S] - y[X_U]),
            current: current.value,
            control_state: self.control_state(current.value, current.on),
            raw_peak_velocity: instantaneous_peak_velocity(
                y[X_U] - y[X_S],
                y[V_U] - y[V_S],
                a_u - a_s,
            ),
            tire_force,
            road,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Side;
    use super::super::test_support::{CONTROLS, car, sample_state};
    use super::*;
    use crate::physics::mr_damper::Branch;
    use crate::solver::System;

    #[test]
    fn rate_at_an_evaluation_is_the_right_hand_side() {
        for control in CONTROLS {
            let q = car(control);
            for mode in [
                Mode::Moving {
                    branch: Branch::Accelerating,
                    side: Side::Rebound,
                },
                Mode::Moving {
                    branch: Branch::Decelerating,
                    side: Side::Compression,
                },
                Mode::Locked {
                    branch: Branch::Decelerating,
                },
            ] {
                for scale in [0.01, 0.3, 1.0, 3.0] {
                    let y = sample_state() * scale;
                    let t = 0.7 * scale;
                    let rhs = q.rhs(&mode, t, &y);
                    assert_eq!(q.rate_at(&y, &q.evaluate(&mode, t, &y)), rhs, "{mode:?}");
                    let reused = q.evaluate_with_rate(&mode, t, &y, &rhs, q.road.at(t));
                    assert_eq!(q.rate_at(&y, &reused), rhs, "{mode:?} from the rate");
                }
            }
        }
    }

    #[test]
    fn evaluation_from_a_known_rate_matches() {
        for control in CONTROLS {
            let q = car(control);
            for mode in [
                Mode::Moving {
                    branch: Branch::Accelerating,
                    side: Side::Rebound,
                },
                Mode::Moving {
                    branch: Branch::Decelerating,
                    side: Side::Compression,
                },
                Mode::Locked {
                    branch: Branch::Accelerating,
                },
            ] {
                for scale in [0.01, 0.3, 1.0, 3.0] {
                    let y = sample_state() * scale;
                    let t = 0.3 * scale;
                    let direct = q.evaluate(&mode, t, &y);
                    let reused =
                        q.evaluate_with_rate(&mode, t, &y, &q.rhs(&mode, t, &y), q.road.at(t));
                    // The force from Newton differs from the damper's by rounding only.
                    let scale_f = direct
                        .damper_force
                        .abs()
                        .max(19_960.0 * (y[X_S] - y[X_U]).abs());
                    assert!((reused.damper_force - direct.damper_force).abs() <= 1e-14 * scale_f);
                    assert_eq!(
                        Evaluation {
                            damper_force: direct.damper_force,
                            ..reused
                        },
                        direct,
                        "{mode:?}"
                    );
                }
            }
        }
    }
}
