//! The damper under FMI Model Exchange: the importer integrates the stroke
//! `x` (its rate is the input `v`) and the peak-velocity filter, fed with
//! eq. 6 of `x`, `v` and the acceleration input `a_in`. The hysteresis branch
//! is a discrete state, switched in event mode where its indicator
//! `s a_in` (the branch's sign times the acceleration) stops being positive.
//! The force depends on `v`, `i` and the states, never on `a_in` directly, so
//! a tool that connects `a_in = der(v)` meets no algebraic loop.
//!
//! Conventions: docs/MODEL.md#model-exchange.

use super::{Calculated, MrDamper, Variables, WATCHED, parameters};
use crate::physics::mr_damper::{Branch, DamperForceValues, damper_force_values};
use crate::physics::peak_velocity::{PeakVelocityFilter, instantaneous_peak_velocity};
use fmu_runtime::model::{DiscreteUpdate, Events};

/// Nominal magnitudes of the states: stroke (m), v_m (m/s), its rate (m/s2).
const NOMINALS: [f64; 3] = [0.01, 0.1, 1.0];

/// The continuous and discrete state under Model Exchange.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Exchange {
    /// The stroke `x`, m.
    pub(super) stroke: f64,
    pub(super) filter: PeakVelocityFilter,
    pub(super) branch: Branch,
    /// Whether the branch's indicator was positive at the last event (or the
    /// start): the branch switches once it is not (as the solver's events).
    pub(super) armed: bool,
}

/// The branch's indicator: positive while the acceleration agrees with it.
fn indicator(branch: Branch, acceleration: f64) -> f64 {
    branch.sign() * acceleration
}

fn flipped(branch: Branch) -> Branch {
    match branch {
        Branch::Accelerating => Branch::Decelerating,
        Branch::Decelerating => Branch::Accelerating,
    }
}

impl Exchange {
    /// The state at the start: the stroke at `x_start`, the filter at rest
    /// (at eq. 6 of the initial inputs where `filter_start_steady`), the
    /// branch of the initial acceleration.
    pub(super) fn initial(vars: &Variables) -> Self {
        let raw = instantaneous_peak_velocity(vars.x_start, vars.v, vars.a_in);
        let start = if vars.filter_start_steady { raw } else { 0.0 };
        let branch = Branch::from_acceleration(vars.a_in, Branch::Accelerating);
        Self {
            stroke: vars.x_start,
            filter: PeakVelocityFilter::at_rest(start),
            branch,
            armed: indicator(branch, vars.a_in) > 0.0,
        }
    }
}

impl MrDamper {
    pub(super) fn exchange(&self, vars: &Variables) -> Exchange {
        self.exchange.unwrap_or_else(|| Exchange::initial(vars))
    }

    fn exchange_force(&self, vars: &Variables, s: &Exchange) -> DamperForceValues {
        let parameters = parameters(vars);
        damper_force_values(
            &parameters,
            vars.v,
            &self.current_factors(&parameters, vars.i),
            s.filter.value,
            s.branch,
        )
    }

    /// Every calculated variable at the states as set.
    pub(super) fn exchange_calculated(&self, vars: &Variables) -> Calculated {
        let s = self.exchange(vars);
        let raw = instantaneous_peak_velocity(s.stroke, vars.v, vars.a_in);
        let wc = PeakVelocityFilter::angular_cutoff(vars.f_c);
        let (d_value, d_rate) = s.filter.derivative(wc, raw);
        let force = self.exchange_force(vars, &s);
        Calculated {
            f: force.force,
            v_m: s.filter.value,
            x: s.stroke,
            a: vars.a_in,
            v_m_raw: raw,
            f_t: force.transition_force,
            v_h: force.hysteresis_velocity,
            branch: if s.branch == Branch::Accelerating {
                1
            } else {
                -1
            },
            v_m_rate: s.filter.rate,
            der_x: vars.v,
            der_v_m: d_value,
            der_v_m_rate: d_rate,
        }
    }

    /// The filter must be on: `v_m` is a state.
    pub(super) fn exchange_start(&mut self, vars: &Variables) -> Result<(), String> {
        if !vars.filter {
            return Err("filter = false: under Model Exchange v_m is a continuous state (the filter's output), so the filter must be on".into());
        }
        self.exchange = Some(Exchange::initial(vars));
        Ok(())
    }

    pub(super) fn set_states(&mut self, vars: &Variables, states: &[f64]) -> Result<(), String> {
        let &[stroke, value, rate] = states else {
            return Err(format!("{} continuous states given, 3 expected", states.len()));
        };
        let mut s = self.exchange(vars);
        s.stroke = stroke;
        s.filter = PeakVelocityFilter { value, rate };
        self.exchange = Some(s);
        Ok(())
    }

    pub(super) fn nominals(nominals: &mut [f64]) {
        for (slot, nominal) in nominals.iter_mut().zip(NOMINALS) {
            *slot = nominal;
        }
    }

    pub(super) fn indicators(&self, vars: &Variables, indicators: &mut [f64]) {
        indicators.fill(1.0);
        if let Some(slot) = indicators.first_mut() {
            *slot = indicator(self.exchange(vars).branch, vars.a_in);
        }
    }

    /// Switches the branch where its armed indicator is no longer positive,
    /// then arms it if positive.
    pub(super) fn event_update(
        &mut self,
        vars: &Variables,
        time: f64,
        events: &mut Events,
    ) -> DiscreteUpdate {
        let mut s = self.exchange(vars);
        if s.armed && indicator(s.branch, vars.a_in) <= 0.0 {
            s.branch = flipped(s.branch);
            events.record(|| {
                format!(
                    "t = {time}: hysteresis branch now {:?} at v = {} m/s, a_in = {} m/s2",
                    s.branch, vars.v, vars.a_in
                )
            });
        }
        s.armed = indicator(s.branch, vars.a_in) > 0.0;
        self.exchange = Some(s);
        DiscreteUpdate::default()
    }

    /// The fitted range checked at each of the importer's completed steps.
    pub(super) fn integrator_step(&mut self, vars: &Variables, time: f64, events: &mut Events) {
        let s = self.exchange(vars);
        let f = self.exchange_force(vars, &s).force;
        let values = [vars.v, vars.i, s.filter.value, f];
        self.excursions.check(time, &WATCHED, values, events);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_runtime::model::{Interface, Model};
    use std::f64::consts::TAU;

    fn exchange_damper(v: f64, a_in: f64) -> (MrDamper, Variables) {
        let vars = Variables {
            v,
            i: 0.8,
            a_in,
            x_start: 0.002,
            ..Variables::default()
        };
        let mut damper = MrDamper::new(Interface::ModelExchange);
        damper.exit_initialization(&vars, 0.0).unwrap();
        (damper, vars)
    }

    #[test]
    fn derivatives_are_the_stroke_and_the_filter_fed_with_eq_6() {
        let (mut damper, mut vars) = exchange_damper(0.1, 2.0);
        damper.set_continuous_states(&vars, &[0.003, 0.15, -0.4]).unwrap();
        vars.v = -0.12;
        vars.a_in = 3.5;
        let c = damper.calculate(&vars, 0.5).unwrap();
        assert_eq!((c.x, c.v_m, c.v_m_rate, c.a), (0.003, 0.15, -0.4, 3.5));
        assert_eq!(c.der_x, -0.12);
        assert_eq!(c.der_v_m, -0.4);
        // Eq. 6 and the filter's equation, written out.
        let raw = (0.12f64 * 0.12 - 0.003 * 3.5).sqrt();
        assert!((c.v_m_raw - raw).abs() < 1e-15);
        let wc = TAU * vars.f_c;
        let expected = wc * wc * (raw - 0.15) + 2.0 * wc * 0.4;
        assert!((c.der_v_m_rate - expected).abs() < 1e-12, "{}", c.der_v_m_rate);
    }

    #[test]
    fn the_force_does_not_depend_on_the_acceleration_input() {
        let (mut damper, mut vars) = exchange_damper(0.1, 2.0);
        damper.set_continuous_states(&vars, &[0.003, 0.15, -0.4]).unwrap();
        let f = damper.calculate(&vars, 0.5).unwrap().f;
        for a_in in [-50.0, -2.0, 0.0, 7.0, 300.0] {
            vars.a_in = a_in;
            let c = damper.calculate(&vars, 0.5).unwrap();
            assert_eq!(c.f, f, "a_in = {a_in}");
            assert_eq!(c.branch, 1, "the branch changes in event mode only");
        }
        // It is the Co-Simulation force of the same point on the same branch.
        let p = parameters(&vars);
        let direct = damper_force_values(
            &p,
            0.1,
            &damper.current_factors(&p, 0.8),
            0.15,
            Branch::Accelerating,
        );
        assert_eq!(f, direct.force);
    }

    #[test]
    fn the_branch_switches_in_event_mode_where_its_indicator_falls() {
        let (mut damper, mut vars) = exchange_damper(0.1, 2.0);
        let mut events = Events::new(false);
        let mut g = [0.0];
        damper.event_indicators(&vars, 0.0, &mut g).unwrap();
        assert_eq!(g, [2.0], "accelerating with a_in = 2");
        vars.a_in = -1.5;
        damper.event_indicators(&vars, 0.1, &mut g).unwrap();
        assert_eq!(g, [-1.5]);
        let update = damper.update_discrete_states(&vars, 0.1, &mut events).unwrap();
        assert_eq!(update, DiscreteUpdate::default());
        assert_eq!(damper.calculate(&vars, 0.1).unwrap().branch, -1);
        damper.event_indicators(&vars, 0.1, &mut g).unwrap();
        assert_eq!(g, [1.5], "positive in the new branch");
        // 0 is not positive: the armed branch switches there, and the new
        // one's indicator, 0 too, is not armed, so it does not switch back
        // until it has been positive (the solver's rule for its events).
        vars.a_in = 0.0;
        damper.update_discrete_states(&vars, 0.2, &mut events).unwrap();
        assert_eq!(damper.calculate(&vars, 0.2).unwrap().branch, 1);
        vars.a_in = -0.5;
        damper.update_discrete_states(&vars, 0.3, &mut events).unwrap();
        assert_eq!(damper.calculate(&vars, 0.3).unwrap().branch, 1, "not armed at 0");
        vars.a_in = 0.5;
        damper.update_discrete_states(&vars, 0.4, &mut events).unwrap();
        vars.a_in = -0.5;
        damper.update_discrete_states(&vars, 0.5, &mut events).unwrap();
        assert_eq!(damper.calculate(&vars, 0.5).unwrap().branch, -1, "armed at 0.5");
    }

    #[test]
    fn the_start_is_the_initial_inputs_and_the_filter_must_be_on() {
        let (damper, vars) = exchange_damper(0.1, -2.0);
        let c = damper.calculate(&vars, 0.0).unwrap();
        let raw = (0.01f64 + 0.002 * 2.0).sqrt();
        assert_eq!((c.x, c.v_m_rate, c.branch), (0.002, 0.0, -1));
        assert!((c.v_m - raw).abs() < 1e-15);
        let mut nominals = [0.0; 3];
        damper.nominal_continuous_states(&vars, &mut nominals);
        assert_eq!(nominals, NOMINALS);
        let vars = Variables {
            filter: false,
            ..vars
        };
        let mut damper = MrDamper::new(Interface::ModelExchange);
        let refused = damper.exit_initialization(&vars, 0.0).unwrap_err();
        assert!(refused.contains("filter = false"), "{refused}");
        // Co-Simulation still takes it.
        let mut damper = MrDamper::new(Interface::CoSimulation);
        damper.exit_initialization(&vars, 0.0).unwrap();
    }

    #[test]
    fn a_saved_state_restores_the_exchange_state() {
        let (mut damper, vars) = exchange_damper(0.1, 2.0);
        damper.set_continuous_states(&vars, &[0.003, 0.15, -0.4]).unwrap();
        let mut out = fmu_runtime::state::StateWriter::new("guid");
        damper.save(&mut out);
        let bytes = out.finish();
        let mut restored = MrDamper::new(Interface::ModelExchange);
        let mut input = fmu_runtime::state::StateReader::new(&bytes, "guid").unwrap();
        restored.restore(&mut input).unwrap();
        assert_eq!(restored.exchange, damper.exchange);
    }
}
