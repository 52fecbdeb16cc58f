//! The outputs' partial derivatives with respect to the road inputs, and
//! their time derivatives along the motion.

use super::control::Forces;
use super::index::*;
use super::{Evaluation, Mode, QuarterCar, State};
use crate::physics::peak_velocity::instantaneous_peak_velocity_with_partials;
use crate::solver::System;

/// The partial derivatives of an [`Evaluation`]'s quantities with respect to
/// one road input at the tire (its displacement or its velocity), the state
/// and the mode held: what a road or tire model coupled to the car needs to
/// solve the coupling, since these quantities feel the road without delay.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RoadSensitivity {
    pub sprung_acceleration: f64,
    pub unsprung_acceleration: f64,
    pub damper_force: f64,
    pub current: f64,
    pub raw_peak_velocity: f64,
    pub tire_force: f64,
}

/// Time derivatives at one point, the mode held and the road following its
/// own rates: what extrapolating the outputs over an interval needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluationRates {
    /// The point's evaluation the rates belong to.
    pub evaluation: Evaluation,
    /// `dy/dt`.
    pub state: State,
    pub sprung_jerk: f64,
    pub unsprung_jerk: f64,
    pub damper_force: f64,
    pub current: f64,
    pub raw_peak_velocity: f64,
    pub tire_force: f64,
    /// `dx_i/dt` of the road displacement.
    pub road_displacement: f64,
}

impl QuarterCar {
    /// `[d/dx_i, d/dv_i]` of the evaluation at `(t, y)` in `mode`.
    pub fn road_sensitivities(&self, mode: &Mode, t: f64, y: &State) -> [RoadSensitivity; 2] {
        // The tire force -c_t (v_u - v_i) - k_t (x_u - x_i).
        let tire = [self.tire_stiffness, self.tire_damping];
        match *mode {
            Mode::Moving { .. } => {
                let e = self.evaluate(mode, t, y);
                let x = y[X_U] - y[X_S];
                let v = y[V_U] - y[V_S];
                let a = e.unsprung_acceleration - e.sprung_acceleration;
                let (_, _, _, raw_da) = instantaneous_peak_velocity_with_partials(x, v, a);
                tire.map(|d_tire| RoadSensitivity {
                    unsprung_acceleration: d_tire / self.unsprung_mass,
                    raw_peak_velocity: raw_da * d_tire / self.unsprung_mass,
                    tire_force: d_tire,
                    ..RoadSensitivity::default()
                })
            }
            Mode::Locked { branch } => {
                let e = self.evaluate(mode, t, y);
                let duty = self.duty(y, branch, e.damper_force);
                let interior = duty.weight > 0.0 && duty.weight < 1.0;
                tire.map(|d_tire| {
                    let d_a = d_tire / self.total_mass();
                    let d_force = self.sprung_mass * d_a;
                    RoadSensitivity {
                        sprung_acceleration: d_a,
                        unsprung_acceleration: d_a,
                        damper_force: d_force,
                        current: if interior {
                            (duty.on.current - duty.off.current) * d_force
                                / (duty.on.force - duty.off.force)
                        } else {
                            0.0
                        },
                        raw_peak_velocity: 0.0,
                        tire_force: d_tire,
                    }
                })
            }
        }
    }

    /// Time derivatives at `(t, y)` in `mode`: `d2y/dt2 = J dy/dt + df/dt`
    /// from the analytic Jacobian, and the forces from Newton's law.
    pub fn evaluation_rates(&self, mode: &Mode, t: f64, y: &State) -> EvaluationRates {
        let e = self.evaluate(mode, t, y);
        let (rate, (jacobian, explicit)) = self.rhs_and_jacobian(mode, t, y);
        let second = jacobian * rate + explicit;
        let (_, dx_i, _, a_i) = self.road.with_rates(t);
        let (sprung_jerk, unsprung_jerk) = (second[V_S], second[V_U]);
        // m_s a_s = -k_s (x_s - x_u) + f, in both modes.
        let damper_force =
            self.sprung_mass * sprung_jerk + self.suspension_stiffness * (y[V_S] - y[V_U]);
        let tire_force =
            -self.tire_damping * (rate[V_U] - a_i) - self.tire_stiffness * (y[V_U] - dx_i);
        let (raw_peak_velocity, current) = match *mode {
            Mode::Moving { side, .. } => {
                let x = y[X_U] - y[X_S];
                let v = y[V_U] - y[V_S];
                let a = rate[V_U] - rate[V_S];
                let (_, raw_dx, raw_dv, raw_da) =
                    instantaneous_peak_velocity_with_partials(x, v, a);
                let raw = raw_dx * v + raw_dv * a + raw_da * (unsprung_jerk - sprung_jerk);
                let current = self.current(y, side);
                (
                    raw,
                    current.dsprung * rate[V_S] + current.dunsprung * rate[V_U],
                )
            }
            Mode::Locked { branch } => {
                let duty = self.duty(y, branch, e.damper_force);
                let current_rate = |side| {
                    let c = self.current(y, side);
                    c.dsprung * rate[V_S] + c.dunsprung * rate[V_U]
                };
                let on_current_rate = current_rate(duty.on_side);
                let off_current_rate = current_rate(duty.on_side.other());
                let weight_rate = if duty.weight > 0.0 && duty.weight < 1.0 {
                    // v stays 0, so the two forces move with v_s, v_u (through
                    // the current) and v_m only.
                    let side_rate = |f: &Forces| {
                        f.dforce_dsprung_velocity * rate[V_S]
                            + f.dforce_dunsprung_velocity * rate[V_U]
                            + f.dforce_dpeak_velocity * rate[PEAK_VELOCITY]
                    };
                    let (on_rate, off_rate) = (side_rate(&duty.on), side_rate(&duty.off));
                    let span = duty.on.force - duty.off.force;
                    (damper_force - off_rate) / span
                        - (e.damper_force - duty.off.force) * (on_rate - off_rate) / (span * span)
                } else {
                    0.0
                };
                (
                    0.0,
                    weight_rate * (duty.on.current - duty.off.current)
                        + duty.weight * on_current_rate
                        + (1.0 - duty.weight) * off_current_rate,
                )
            }
        };
        EvaluationRates {
            evaluation: e,
            state: rate,
            sprung_jerk,
            unsprung_jerk,
            damper_force,
            current,
            raw_peak_velocity,
            tire_force,
            road_displacement: dx_i,
        }
    }
}
