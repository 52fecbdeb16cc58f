//! The outputs' partial derivatives with respect to the road inputs and their
//! time derivatives, by variable, for the directional and output-derivative calls.

use super::{QuarterCarModel, VARIABLES, Variables, kpi, vr};
use crate::physics::quarter_car::State;
use fmu_runtime::model::Interface;
use crate::physics::quarter_car::index;

impl QuarterCarModel {
    /// The road inputs enter the tire force without delay, and through it the
    /// accelerations (and, while the damper is locked, the force holding it).
    pub(super) fn road_partials(
        &self,
        vars: &Variables,
        time: f64,
        pairs: &[(usize, usize)],
        partials: &mut [f64],
    ) -> Result<(), String> {
        let (y, mode) = self.current(vars);
        let q = self.car(vars, time);
        let sensitivities = q.road_sensitivities(&mode, time, &y);
        let (x_i, _, _) = q.road.at(time);
        let partial = |&(output, input): &(usize, usize)| {
            let road_input = match VARIABLES[input].value_reference {
                vr::X_R => 0,
                vr::V_R => 1,
                _ => return 0.0,
            };
            let d = &sensitivities[road_input];
            match VARIABLES[output].value_reference {
                vr::A_S => d.sprung_acceleration,
                vr::A_U => d.unsprung_acceleration,
                vr::F => d.damper_force,
                vr::I => d.current,
                vr::V_M_RAW => d.raw_peak_velocity,
                vr::F_TIRE => d.tire_force,
                vr::X_ROAD if road_input == 0 => 1.0,
                vr::ENERGY if road_input == 0 => -q.tire_stiffness * (y[index::X_U] - x_i),
                // Before the first step the extremes are the acceleration itself.
                vr::A_S_MIN | vr::A_S_MAX if self.step_extremes.is_none() => d.sprung_acceleration,
                _ => 0.0,
            }
        };
        for (slot, pair) in partials.iter_mut().zip(pairs) {
            *slot = partial(pair);
        }
        Ok(())
    }

    /// Exact time derivatives at the point (the mode held, the road following
    /// its supplied or extrapolated rates). The extremes over the last step
    /// hold until the next step ends, so their derivative is 0.
    pub(super) fn time_derivatives(
        &self,
        vars: &Variables,
        time: f64,
        outputs: &[usize],
        rates: &mut [f64],
    ) -> Result<(), String> {
        let (y, mode) = self.current(vars);
        let q = self.car(vars, time);
        let r = q.evaluation_rates(&mode, time, &y);
        let (rate, e) = (&r.state, &r.evaluation);
        let (x_i, _, v_i, _) = q.road.with_rates(time);
        let (v_s, v_u) = (y[index::V_S], y[index::V_U]);
        let (a_s, a_u) = (rate[index::V_S], rate[index::V_U]);
        let kpi = self.kpi_rates(vars, time, &y, e.tire_force);
        let derivative = |&output: &usize| {
            Ok(match VARIABLES[output].value_reference {
                vr::X_S => rate[index::X_S],
                vr::X_U => rate[index::X_U],
                vr::V_S => a_s,
                vr::V_U => a_u,
                vr::A_S => r.sprung_jerk,
                vr::A_U => r.unsprung_jerk,
                vr::F => r.damper_force,
                vr::I => r.current,
                vr::V_M => rate[index::PEAK_VELOCITY],
                vr::X_REL => v_u - v_s,
                vr::V_REL => a_u - a_s,
                vr::F_TIRE => r.tire_force,
                vr::X_ROAD => r.road_displacement,
                vr::A_S_MAX | vr::A_S_MIN => 0.0,
                vr::V_M_RAW => r.raw_peak_velocity,
                vr::WORK_ROAD => e.tire_force * v_i,
                vr::DISSIPATED_DAMPER => e.damper_force * (v_u - v_s),
                vr::DISSIPATED_TIRE => q.tire_damping * (v_u - v_i) * (v_u - v_i),
                vr::ENERGY => {
                    q.sprung_mass * v_s * a_s
                        + q.unsprung_mass * v_u * a_u
                        + q.suspension_stiffness * (y[index::X_S] - y[index::X_U]) * (v_s - v_u)
                        + q.tire_stiffness * (y[index::X_U] - x_i) * (v_u - r.road_displacement)
                }
                vr::A_S_WK => kpi.0,
                vr::A_S_WK_RMS => kpi.1[0],
                vr::TIRE_LOAD_RATIO_RMS => kpi.1[1],
                vr::X_REL_RMS => kpi.1[2],
                vr::X_REL_MAX_ABS => 0.0,
                vr::LIFT_OFF_TIME => kpi.2,
                _ => return Err(format!("{} has no time derivative", VARIABLES[output].name)),
            })
        };
        for (slot, output) in rates.iter_mut().zip(outputs) {
            *slot = derivative(output)?;
        }
        Ok(())
    }

    /// The rates of a_s_wk, of the three RMS values and of the lift-off time:
    /// d/dt sqrt(I / T) = (f - rms^2) / (2 rms T) for the integrand f over the
    /// window's length T so far. The largest |x_rel| is held (rate 0).
    fn kpi_rates(&self, vars: &Variables, time: f64, y: &State, tire_force: f64) -> (f64, [f64; 3], f64) {
        if !vars.kpis {
            return (0.0, [0.0; 3], 0.0);
        }
        let wk = kpi::realisation();
        let x_rel = y[index::X_U] - y[index::X_S];
        let exchange = self.interface == Interface::ModelExchange;
        let k = self.kpis.values(time, y[index::V_S], x_rel, kpi::tire_load_ratio(vars, tire_force), exchange);
        let a_s_wk_rate = wk.output(&wk.derivative(&self.kpis.filter, y[index::V_S]));
        let span = time - self.kpis.window_start;
        let rms_rate = |j: usize| {
            let r = k.rms[j];
            if r > 0.0 && span > 0.0 { (k.integral_rates[j] - r * r) / (2.0 * r * span) } else { 0.0 }
        };
        (a_s_wk_rate, [rms_rate(0), rms_rate(1), rms_rate(2)], k.lift_off_rate)
    }
}
