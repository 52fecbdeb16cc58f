//! What a step records along the solver's trajectory: the energy ledger, the
//! extremes of the sprung acceleration, the ride KPIs (when on), the mode
//! switches and the last point.

use super::energy::{EnergyLedger, powers};
use super::kpi::{KpiStep, PointValues};
use fmu_runtime::model::Events;
use crate::physics::quarter_car::{Mode, QuarterCar, STATES, State, index};
use crate::solver::Observer;

/// What do_step records along the solver's trajectory.
pub(super) struct Recorder<'a> {
    pub(super) car: &'a QuarterCar,
    pub(super) energy: EnergyLedger,
    pub(super) extremes: (f64, f64),
    pub(super) mode: Mode,
    pub(super) events: &'a mut Events,
    pub(super) last: Option<EndPoint>,
    /// The ride KPIs, if they are on.
    pub(super) kpis: Option<KpiStep<'a>>,
}

/// The solver's last point of a step with its right-hand side and the road
/// there: the outputs at the new communication point are evaluated from it
/// when nothing they depend on has changed since (see `calculate`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct EndPoint {
    pub(super) t: f64,
    pub(super) y: State,
    pub(super) mode: Mode,
    pub(super) dydt: State,
    /// `(x_i, v_i)` of the road the solver used at `t`.
    pub(super) road: (f64, f64),
}

impl Observer<STATES, Mode> for Recorder<'_> {
    fn point(&mut self, t: f64, y: &State, dydt: &State, mode: &Mode) {
        let a_s = dydt[index::V_S];
        self.extremes = (self.extremes.0.min(a_s), self.extremes.1.max(a_s));
        let (x_i, v_i, _) = self.car.road.at(t);
        self.energy.add(t, powers(self.car, v_i, y, dydt));
        if let Some(kpis) = &mut self.kpis {
            let values = PointValues::of(self.car, kpis.kpis.static_load, y, dydt, x_i, v_i);
            kpis.point(t, values);
        }
        self.last = Some(EndPoint {
            t,
            y: *y,
            mode: *mode,
            dydt: *dydt,
            road: (x_i, v_i),
        });
        if *mode != self.mode {
            let before = self.mode;
            self.events
                .record(|| format!("t = {t:.6} s: {before:?} -> {mode:?}"));
            self.mode = *mode;
        }
    }
    fn midpoint(&mut self, t: f64, y: &State, dydt: &State, _: &Mode) {
        let (x_i, v_i, _) = self.car.road.at(t);
        self.energy.midpoint = Some(powers(self.car, v_i, y, dydt));
        if let Some(kpis) = &mut self.kpis {
            let values = PointValues::of(self.car, kpis.kpis.static_load, y, dydt, x_i, v_i);
            kpis.midpoint(values.x_rel, values.ratio);
        }
    }
    fn wants_midpoints(&self) -> bool {
        true
    }
}
