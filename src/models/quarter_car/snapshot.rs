//! The model's hidden state in a saved FMU state (the runtime saves the
//! variables), and its reading back with every value checked.

use super::QuarterCarModel;
use super::kpi::Kpis;
use crate::models::fitted_range::Excursions;
use fmu_runtime::state::{StateError, StateReader, StateWriter};
use crate::physics::mr_damper::Branch;
use crate::physics::quarter_car::{Mode, Side, State};
use crate::solver::Integrator;

fn write_mode(out: &mut StateWriter, mode: &Mode) {
    let branch = |b: Branch| if b == Branch::Accelerating { 1 } else { 0 };
    match *mode {
        Mode::Moving { branch: b, side } => {
            out.u8(0);
            out.u8(branch(b));
            out.u8(if side == Side::Compression { 1 } else { 0 });
        }
        Mode::Locked { branch: b } => {
            out.u8(1);
            out.u8(branch(b));
            out.u8(0);
        }
    }
}

fn read_mode(input: &mut StateReader) -> Result<Mode, StateError> {
    let kind = input.u8()?;
    let branch = match input.u8()? {
        1 => Branch::Accelerating,
        0 => Branch::Decelerating,
        _ => return Err(StateError::Invalid("hysteresis branch")),
    };
    let side = match input.u8()? {
        1 => Side::Compression,
        0 => Side::Rebound,
        _ => return Err(StateError::Invalid("damper side")),
    };
    match kind {
        0 => Ok(Mode::Moving { branch, side }),
        1 => Ok(Mode::Locked { branch }),
        _ => Err(StateError::Invalid("damper mode")),
    }
}

fn write_kpis(out: &mut StateWriter, k: &Kpis) {
    let reals = [k.window_start, k.static_load]
        .into_iter()
        .chain(k.filter)
        .chain([k.sample.0, k.sample.1, k.sample.2, k.weighted.0, k.weighted.1])
        .chain(k.integrals)
        .chain([k.lift_off, k.x_rel_max]);
    reals.for_each(|x| out.f64(x));
}

fn read_kpis(input: &mut StateReader) -> Result<Kpis, StateError> {
    let mut f = || input.finite_f64();
    let mut k = Kpis {
        window_start: f()?,
        static_load: f()?,
        ..Kpis::default()
    };
    for x in k.filter.iter_mut() {
        *x = f()?;
    }
    k.sample = (f()?, f()?, f()?);
    k.weighted = (f()?, f()?);
    for x in k.integrals.iter_mut() {
        *x = f()?;
    }
    k.lift_off = f()?;
    k.x_rel_max = f()?;
    Ok(k)
}

impl QuarterCarModel {
    pub(super) fn write_snapshot(&self, out: &mut StateWriter) {
        out.bool(self.state.is_some());
        if let Some((y, mode)) = &self.state {
            for x in y.iter() {
                out.f64(*x);
            }
            write_mode(out, mode);
        }
        out.f64(self.integrator.next_step);
        let s = self.integrator.statistics;
        out.u64(s.steps);
        out.u64(s.rejected);
        out.u64(s.events);
        // The step-size predictor's memory: without it a restored run would
        // choose other steps than the run it was saved from.
        out.bool(self.integrator.previous.is_some());
        let (step, error) = self.integrator.previous.unwrap_or((0.0, 0.0));
        out.f64(step);
        out.f64(error);
        out.f64(self.energy.road);
        out.f64(self.energy.damper);
        out.f64(self.energy.tire);
        out.bool(self.energy.last.is_some());
        let (t, p) = self.energy.last.unwrap_or((0.0, [0.0; 3]));
        out.f64(t);
        p.iter().for_each(|x| out.f64(*x));
        out.bool(self.step_extremes.is_some());
        let (lo, hi) = self.step_extremes.unwrap_or((0.0, 0.0));
        out.f64(lo);
        out.f64(hi);
        out.option_f64(self.inputs.rates[0]);
        out.option_f64(self.inputs.rates[1]);
        out.bool(self.inputs.last_velocity.is_some());
        let (t0, v0) = self.inputs.last_velocity.unwrap_or((0.0, 0.0));
        out.f64(t0);
        out.f64(v0);
        self.excursions.write(out);
        self.armed.iter().for_each(|armed| out.bool(*armed));
        write_kpis(out, &self.kpis);
    }

    pub(super) fn read_snapshot(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        self.state = if input.bool()? {
            let mut y = State::zeros();
            for x in y.iter_mut() {
                *x = input.finite_f64()?;
            }
            Some((y, read_mode(input)?))
        } else {
            None
        };
        let next_step = input.finite_f64()?;
        if next_step <= 0.0 {
            return Err(StateError::Invalid("solver step size"));
        }
        self.integrator = Integrator::new(next_step);
        self.integrator.statistics.steps = input.u64()?;
        self.integrator.statistics.rejected = input.u64()?;
        self.integrator.statistics.events = input.u64()?;
        let has_previous = input.bool()?;
        let previous = (input.finite_f64()?, input.finite_f64()?);
        self.integrator.previous = has_previous.then_some(previous);
        self.energy.road = input.finite_f64()?;
        self.energy.damper = input.finite_f64()?;
        self.energy.tire = input.finite_f64()?;
        let has_last = input.bool()?;
        let t = input.finite_f64()?;
        let p = [
            input.finite_f64()?,
            input.finite_f64()?,
            input.finite_f64()?,
        ];
        self.energy.last = has_last.then_some((t, p));
        let has_extremes = input.bool()?;
        let (lo, hi) = (input.finite_f64()?, input.finite_f64()?);
        self.step_extremes = has_extremes.then_some((lo, hi));
        self.inputs.rates = [input.option_f64()?, input.option_f64()?];
        let has_last = input.bool()?;
        let last = (input.finite_f64()?, input.finite_f64()?);
        self.inputs.last_velocity = has_last.then_some(last);
        self.excursions = Excursions::read(input)?;
        for armed in self.armed.iter_mut() {
            *armed = input.bool()?;
        }
        self.kpis = read_kpis(input)?;
        // Rebuilt from the restored parameters on first use.
        self.car = None;
        self.end = None;
        Ok(())
    }
}
