//! The right-hand side of eq. 7 with the peak-velocity filter, and its
//! analytic Jacobian `(df/dy, df/dt)`: the car as the solver's system, whose
//! switch functions and switches are in `modes`.

use super::index::*;
use super::{Jacobian, Mode, QuarterCar, STATES, State};
use crate::physics::peak_velocity::instantaneous_peak_velocity;
use crate::solver::{MAX_EVENTS, System};

impl System<STATES> for QuarterCar {
    type Mode = Mode;

    fn rhs(&self, mode: &Mode, t: f64, y: &State) -> State {
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let f = self.force_value(y, branch, side, v);
                let (a_s, a_u) = self.accelerations(t, y, f);
                let u = instantaneous_peak_velocity(y[X_U] - y[X_S], v, a_u - a_s);
                let (dm, dr) = self.filter_rates(y, u);
                State::from([y[V_S], a_s, y[V_U], a_u, dm, dr])
            }
            Mode::Locked { .. } => {
                let (x_i, v_i, _) = self.road.at(t);
                let tire =
                    -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
                let a = tire / self.total_mass();
                // Locked: v = 0 and a = 0, so eq. 6 gives 0.
                let (dm, dr) = self.filter_rates(y, 0.0);
                State::from([y[V_S], a, y[V_U], a, dm, dr])
            }
        }
    }

    fn jacobian(&self, mode: &Mode, t: f64, y: &State) -> (Jacobian, State) {
        let (_, j, dfdt) = self.linearize(mode, t, y);
        (j, dfdt)
    }

    fn rhs_and_jacobian(&self, mode: &Mode, t: f64, y: &State) -> (State, (Jacobian, State)) {
        let (rate, j, dfdt) = self.linearize(mode, t, y);
        (rate, (j, dfdt))
    }

    fn events(
        &self,
        mode: &Mode,
        t: f64,
        y: &State,
        dydt: &State,
        out: &mut [f64; MAX_EVENTS],
    ) -> usize {
        self.switch_functions(mode, t, y, dydt, out)
    }

    fn event_rates(
        &self,
        mode: &Mode,
        _: f64,
        _: &State,
        dydt: &State,
        linearization: &(Jacobian, State),
        out: &mut [f64; MAX_EVENTS],
    ) {
        self.switch_function_rates(mode, dydt, linearization, out);
    }

    fn apply(&self, mode: &mut Mode, index: usize, t: f64, y: &mut State) {
        self.switch(mode, index, t, y);
    }
}

impl QuarterCar {
    /// The two accelerations for a damper force `f` at time `t`.
    pub(super) fn accelerations(&self, t: f64, y: &State, f: f64) -> (f64, f64) {
        let (x_i, v_i, _) = self.road.at(t);
        self.accelerations_on(x_i, v_i, y, f)
    }

    /// [`QuarterCar::accelerations`] with the road's displacement and velocity given.
    pub(super) fn accelerations_on(&self, x_i: f64, v_i: f64, y: &State, f: f64) -> (f64, f64) {
        let spring = self.suspension_stiffness * (y[X_S] - y[X_U]);
        let a_s = (-spring + f) / self.sprung_mass;
        let tire = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        let a_u = (tire + spring - f) / self.unsprung_mass;
        (a_s, a_u)
    }

    /// The filter's derivatives for an eq. 6 input `u`.
    pub(super) fn filter_rates(&self, y: &State, u: f64) -> (f64, f64) {
        let wc = self.angular_cutoff;
        (
            y[PEAK_VELOCITY_RATE],
            wc * wc * (u - y[PEAK_VELOCITY]) - 2.0 * wc * y[PEAK_VELOCITY_RATE],
        )
    }

    /// The right-hand side (equal to `rhs` bit for bit: the same force and
    /// the same expressions) with `(df/dy, df/dt)`, sharing the damper terms.
    pub(super) fn linearize(&self, mode: &Mode, t: f64, y: &State) -> (State, Jacobian, State) {
        let (x_i, dx_i, v_i, a_i) = self.road.with_rates(t);
        let (m_s, m_u) = (self.sprung_mass, self.unsprung_mass);
        let (k_s, k_t, c_t) = (
            self.suspension_stiffness,
            self.tire_stiffness,
            self.tire_damping,
        );
        let wc = self.angular_cutoff;
        let mut j = Jacobian::zeros();
        let mut dfdt = State::zeros();
        let rate;
        j[(X_S, V_S)] = 1.0;
        j[(X_U, V_U)] = 1.0;
        j[(PEAK_VELOCITY, PEAK_VELOCITY_RATE)] = 1.0;
        j[(PEAK_VELOCITY_RATE, PEAK_VELOCITY)] = -wc * wc;
        j[(PEAK_VELOCITY_RATE, PEAK_VELOCITY_RATE)] = -2.0 * wc;
        // The road enters the tire force: d/dt of -c_t (v_u - v_i) - k_t (x_u - x_i).
        let dtire_dt = c_t * a_i + k_t * dx_i;
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let x = y[X_U] - y[X_S];
                let fo = self.forces(y, branch, side, v);
                // Gradient of f with respect to the state.
                let mut df = [0.0; STATES];
                df[V_S] = -fo.dforce_dvelocity + fo.dforce_dsprung_velocity;
                df[V_U] = fo.dforce_dvelocity + fo.dforce_dunsprung_velocity;
                df[PEAK_VELOCITY] = fo.dforce_dpeak_velocity;
                let mut da_s = [0.0; STATES];
                let mut da_u = [0.0; STATES];
                da_s[X_S] = -k_s / m_s;
                da_s[X_U] = k_s / m_s;
                da_u[X_S] = k_s / m_u;
                da_u[X_U] = -(k_s + k_t) / m_u;
                da_u[V_U] = -c_t / m_u;
                for c in 0..STATES {
                    da_s[c] += df[c] / m_s;
                    da_u[c] -= df[c] / m_u;
                    j[(V_S, c)] = da_s[c];
                    j[(V_U, c)] = da_u[c];
                }
                let (a_s, a_u) = {
                    let spring = k_s * (y[X_S] - y[X_U]);
                    let tire = -c_t * (y[V_U] - v_i) - k_t * (y[X_U] - x_i);
                    ((-spring + fo.force) / m_s, (tire + spring - fo.force) / m_u)
                };
                let a = a_u - a_s;
                let (dm, dr) = self.filter_rates(y, instantaneous_peak_velocity(x, v, a));
                rate = State::from([y[V_S], a_s, y[V_U], a_u, dm, dr]);
                dfdt[V_U] = dtire_dt / m_u;
                let argument = v * v - x * a;
                if argument > 0.0 {
                    // u = sqrt(v^2 - x a): du = (2 v dv - a dx - x da) / (2 u).
                    let u = argument.sqrt();
                    for c in 0..STATES {
                        let dv = match c {
                            V_U => 1.0,
                            V_S => -1.0,
                            _ => 0.0,
                        };
                        let dx = match c {
                            X_U => 1.0,
                            X_S => -1.0,
                            _ => 0.0,
                        };
                        let du = (2.0 * v * dv - a * dx - x * (da_u[c] - da_s[c])) / (2.0 * u);
                        j[(PEAK_VELOCITY_RATE, c)] += wc * wc * du;
                    }
                    dfdt[PEAK_VELOCITY_RATE] = wc * wc * (-x * dfdt[V_U]) / (2.0 * u);
                }
            }
            Mode::Locked { .. } => {
                rate = self.rhs(mode, t, y);
                let m = m_s + m_u;
                for row in [V_S, V_U] {
                    j[(row, X_U)] = -k_t / m;
                    j[(row, V_U)] = -c_t / m;
                    dfdt[row] = dtire_dt / m;
                }
            }
        }
        (rate, j, dfdt)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{CONTROLS, car, sample_state};
    use super::super::{Control, Side};
    use super::*;
    use crate::physics::mr_damper::Branch;

    #[test]
    fn equations_of_motion_by_hand() {
        // Passive 0.5 A, Moving on the decelerating branch in rebound: check
        // eq. 7 term by term against the damper force the physics computes.
        let q = car(Control::Passive { current: 0.5 });
        let y = sample_state();
        let t = 0.1;
        let mode = Mode::Moving {
            branch: Branch::Decelerating,
            side: Side::Rebound,
        };
        let dy = q.rhs(&mode, t, &y);
        let v = -0.09 - 0.05;
        let f =
            crate::physics::mr_damper::damper_force(&q.damper, v, 0.5, 0.11, Branch::Decelerating)
                .force;
        let w = 2.0 * std::f64::consts::PI * 1.2;
        let x_i = 0.0125 * (w * t).sin() + 0.001 + 0.002 * t + 0.25 * t * t;
        let v_i = 0.0125 * w * (w * t).cos() + 0.003 + 0.5 * t;
        let a_s = (-19_960.0 * (0.004 + 0.002) + f) / 288.9;
        let a_u =
            (-100.0 * (-0.09 - v_i) - 155_900.0 * (-0.002 - x_i) + 19_960.0 * 0.006 - f) / 28.6;
        assert_eq!(dy[X_S], 0.05);
        assert_eq!(dy[X_U], -0.09);
        assert!((dy[V_S] - a_s).abs() < 1e-12 * a_s.abs().max(1.0));
        assert!((dy[V_U] - a_u).abs() < 1e-12 * a_u.abs().max(1.0));
        let u = (v * v - (-0.006) * (a_u - a_s)).max(0.0).sqrt();
        let wc = q.angular_cutoff;
        assert!((dy[PEAK_VELOCITY_RATE] - (wc * wc * (u - 0.11) - 2.0 * wc * 0.3)).abs() < 1e-10);
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        // The sample state is in rebound with the body up and the wheel down,
        // where every controller's current is on and below its limit, so its
        // dependence on v_s and v_u enters; its mirror image is in compression.
        let mut mirrored = -sample_state();
        mirrored[PEAK_VELOCITY] = sample_state()[PEAK_VELOCITY];
        for control in CONTROLS {
            let q = car(control);
            for (mode, y) in [
                (
                    Mode::Moving {
                        branch: Branch::Decelerating,
                        side: Side::Rebound,
                    },
                    sample_state(),
                ),
                (
                    Mode::Moving {
                        branch: Branch::Accelerating,
                        side: Side::Rebound,
                    },
                    sample_state(),
                ),
                (
                    Mode::Moving {
                        branch: Branch::Accelerating,
                        side: Side::Compression,
                    },
                    mirrored,
                ),
                (
                    Mode::Locked {
                        branch: Branch::Accelerating,
                    },
                    sample_state(),
                ),
            ] {
                if let Mode::Moving { side, .. } = mode {
                    let current = q.current(&y, side).value;
                    assert!(
                        current > 0.0 && current < control.max_current()
                            || matches!(control, Control::Passive { .. }),
                        "{control:?} {mode:?}: current {current} not in the proportional range"
                    );
                }
                let t = 0.3;
                let (j, dfdt) = q.jacobian(&mode, t, &y);
                for c in 0..STATES {
                    let h = 1e-7 * y[c].abs().max(1e-3);
                    let mut up = y;
                    let mut down = y;
                    up[c] += h;
                    down[c] -= h;
                    let column = (q.rhs(&mode, t, &up) - q.rhs(&mode, t, &down)) / (2.0 * h);
                    for r in 0..STATES {
                        let scale = column[r].abs().max(j[(r, c)].abs()).max(1.0);
                        assert!(
                            (column[r] - j[(r, c)]).abs() < 1e-5 * scale,
                            "{control:?} {mode:?} d{r}/d{c}: fd {} analytic {}",
                            column[r],
                            j[(r, c)]
                        );
                    }
                }
                let h = 1e-6;
                let column = (q.rhs(&mode, t + h, &y) - q.rhs(&mode, t - h, &y)) / (2.0 * h);
                for r in 0..STATES {
                    let scale = column[r].abs().max(1.0);
                    assert!(
                        (column[r] - dfdt[r]).abs() < 1e-5 * scale,
                        "{mode:?} d{r}/dt: fd {} analytic {}",
                        column[r],
                        dfdt[r]
                    );
                }
            }
        }
    }

    #[test]
    fn shared_right_hand_side_is_bit_for_bit_rhs() {
        // The solver takes the right-hand side from rhs_and_jacobian at step
        // starts and from rhs inside steps: they must agree exactly.
        for control in CONTROLS {
            let q = car(control);
            for branch in [Branch::Accelerating, Branch::Decelerating] {
                for mode in [
                    Mode::Moving {
                        branch,
                        side: Side::Rebound,
                    },
                    Mode::Moving {
                        branch,
                        side: Side::Compression,
                    },
                    Mode::Locked { branch },
                ] {
                    for scale in [0.0, 1e-3, 0.01, 0.3, 1.0, 3.0] {
                        for sign in [1.0, -1.0] {
                            let mut y = sample_state() * scale;
                            y[V_U] *= sign;
                            y[PEAK_VELOCITY] = sample_state()[PEAK_VELOCITY] * scale;
                            let t = 0.3 * scale;
                            let (rate, (j, dfdt)) = q.rhs_and_jacobian(&mode, t, &y);
                            assert_eq!(rate, q.rhs(&mode, t, &y), "{mode:?} {y:?}");
                            assert_eq!((j, dfdt), q.jacobian(&mode, t, &y));
                        }
                    }
                }
            }
        }
    }
}
