//! QuarterCar.fmu: the controlled quarter car of eq. 7 with the MR damper,
//! integrated inside fmi2DoStep by the RODAS4 solver with located switches, so
//! that the answer does not depend on the importer's communication step.
//!
//! The road inputs `x_r`, `v_r` are known at communication points; inside a
//! step `v_r` is extrapolated with its supplied derivative, or else with its
//! change over the last communication step, and `x_r` with `v_r` (or its own
//! supplied derivative) and that acceleration: an importer that feeds a smooth
//! road at 1 ms gets it to second order.

use crate::fmi::model::{Events, Model, ModelInfo};
use crate::fmi::state::{StateError, StateReader, StateWriter};
use crate::physics::mr_damper::{Branch, DamperParameters};
use crate::physics::peak_velocity::PeakVelocityFilter;
use crate::physics::quarter_car::{Control, Mode, QuarterCar, Road, STATES, Side, State, index};
use crate::solver::{Integrator, Observer, Tolerances, advance};

mod declaration {
    include!(concat!(env!("OUT_DIR"), "/quarter_car_declaration.rs"));
}
pub use declaration::{
    Calculated, DOCUMENTATION_HTML, GUID, MODEL_DESCRIPTION_XML, VARIABLES, Variables, vr,
};

/// Magnitudes below which the solver measures errors absolutely:
/// displacements, velocities, peak velocity and its rate.
const NOMINAL: [f64; STATES] = [0.01, 0.1, 0.01, 0.1, 0.1, 1.0];

/// Running integrals of the power flows: Simpson's rule over each solver
/// segment (its ends and its Hermite midpoint); segments end at every
/// switch, so the integrands are smooth inside them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct EnergyLedger {
    road: f64,
    damper: f64,
    tire: f64,
    /// Time and powers (road, damper, tire) at the last point added.
    last: Option<(f64, [f64; 3])>,
    midpoint: Option<[f64; 3]>,
}

impl EnergyLedger {
    fn add(&mut self, t: f64, power: [f64; 3]) {
        if let Some((t0, p0)) = self.last {
            let dt = t - t0;
            let integral = |k: usize| match self.midpoint {
                Some(pm) => dt / 6.0 * (p0[k] + 4.0 * pm[k] + power[k]),
                None => 0.5 * dt * (p0[k] + power[k]),
            };
            let (road, damper, tire) = (integral(0), integral(1), integral(2));
            self.road += road;
            self.damper += damper;
            self.tire += tire;
        }
        self.last = Some((t, power));
        self.midpoint = None;
    }
}

/// What do_step records along the solver's trajectory.
struct Recorder<'a> {
    car: &'a QuarterCar,
    energy: EnergyLedger,
    extremes: (f64, f64),
    mode: Mode,
    events: &'a mut Events,
    last: Option<EndPoint>,
}

/// The solver's last point of a step with its right-hand side and the road
/// there: the outputs at the new communication point are evaluated from it
/// when nothing they depend on has changed since (see `calculate`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct EndPoint {
    t: f64,
    y: State,
    mode: Mode,
    dydt: State,
    /// `(x_i, v_i)` of the road the solver used at `t`.
    road: (f64, f64),
}

impl Observer<STATES, Mode> for Recorder<'_> {
    fn point(&mut self, t: f64, y: &State, dydt: &State, mode: &Mode) {
        let a_s = dydt[index::V_S];
        self.extremes = (self.extremes.0.min(a_s), self.extremes.1.max(a_s));
        let (x_i, v_i, _) = self.car.road.at(t);
        self.energy.add(t, powers(self.car, v_i, y, dydt));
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
        let (_, v_i, _) = self.car.road.at(t);
        self.energy.midpoint = Some(powers(self.car, v_i, y, dydt));
    }
    fn wants_midpoints(&self) -> bool {
        true
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct QuarterCarModel {
    /// `None` until initialization ends; the state then comes from the parameters.
    state: Option<(State, Mode)>,
    integrator: Integrator,
    energy: EnergyLedger,
    /// Extremes of the sprung acceleration over the last communication step.
    step_extremes: Option<(f64, f64)>,
    /// Supplied derivatives of x_r and v_r for the current communication point.
    input_rates: [Option<f64>; 2],
    /// Time and `v_r` of the last communication point a step started from:
    /// without a supplied derivative, `v_r` is extrapolated with its change
    /// since then, so a road given as a table is followed to second order.
    last_road_velocity: Option<(f64, f64)>,
    /// The car of the (fixed) parameters, from initialization on; each use
    /// sets the road it needs.
    car: Option<QuarterCar>,
    /// The last do_step's end point, for evaluating the outputs there.
    end: Option<EndPoint>,
}

fn control(vars: &Variables) -> Control {
    if vars.control == 0 {
        Control::Passive {
            current: vars.i_passive,
        }
    } else {
        Control::Skyhook {
            gain: vars.k_sky,
            max_current: vars.i_max,
        }
    }
}

fn damper(vars: &Variables) -> DamperParameters {
    damper_parameters!(vars)
}

/// The car of the parameters in `vars`, with no road yet.
fn build_car(vars: &Variables) -> QuarterCar {
    let no_road = Road {
        amplitude: 0.0,
        frequency: 0.0,
        input_time: 0.0,
        input_displacement: 0.0,
        input_displacement_rate: 0.0,
        input_velocity: 0.0,
        input_acceleration: 0.0,
    };
    QuarterCar::new(
        vars.m_s,
        vars.m_u,
        vars.k_s,
        vars.k_t,
        vars.c_t,
        damper(vars),
        PeakVelocityFilter::angular_cutoff(vars.f_c),
        control(vars),
        no_road,
    )
}

impl QuarterCarModel {
    /// The quarter car with the road inputs as known at `time`. Parameters
    /// are fixed after initialization, so the car is built once then.
    fn car(&self, vars: &Variables, time: f64) -> QuarterCar {
        let mut car = self.car.unwrap_or_else(|| build_car(vars));
        car.road = self.road(vars, time);
        car
    }

    /// The road inputs as known at `time`.
    fn road(&self, vars: &Variables, time: f64) -> Road {
        Road {
            amplitude: vars.road_amplitude,
            frequency: vars.road_frequency,
            input_time: time,
            input_displacement: vars.x_r,
            input_displacement_rate: self.input_rates[0].unwrap_or(vars.v_r),
            input_velocity: vars.v_r,
            input_acceleration: self.input_rates[1].unwrap_or_else(|| {
                match self.last_road_velocity {
                    Some((t0, v0)) if time > t0 => (vars.v_r - v0) / (time - t0),
                    _ => 0.0,
                }
            }),
        }
    }

    fn initial(vars: &Variables) -> (State, Mode) {
        let y = State::from([
            vars.x_s_start,
            vars.v_s_start,
            vars.x_u_start,
            vars.v_u_start,
            vars.v_m_start,
            0.0,
        ]);
        let side = Side::of(vars.v_u_start - vars.v_s_start);
        (
            y,
            Mode::Moving {
                branch: Branch::Accelerating,
                side,
            },
        )
    }

    fn current(&self, vars: &Variables) -> (State, Mode) {
        self.state.unwrap_or_else(|| Self::initial(vars))
    }
}

/// Power delivered by the road, dissipated by the damper and by the tire
/// damping, from a state, its derivative and the road velocity `v_i` (the forces follow from Newton).
fn powers(q: &QuarterCar, v_i: f64, y: &State, dydt: &State) -> [f64; 3] {
    let spring = q.suspension_stiffness * (y[index::X_S] - y[index::X_U]);
    let f = q.sprung_mass * dydt[index::V_S] + spring;
    let tire = q.unsprung_mass * dydt[index::V_U] - spring + f;
    let slip = y[index::V_U] - v_i;
    [
        tire * v_i,
        f * (y[index::V_U] - y[index::V_S]),
        q.tire_damping * slip * slip,
    ]
}

/// The mechanical energy for a road displacement `x_i`.
fn mechanical_energy(q: &QuarterCar, x_i: f64, y: &State) -> f64 {
    0.5 * (q.sprung_mass * y[index::V_S].powi(2)
        + q.unsprung_mass * y[index::V_U].powi(2)
        + q.suspension_stiffness * (y[index::X_S] - y[index::X_U]).powi(2)
        + q.tire_stiffness * (y[index::X_U] - x_i).powi(2))
}

fn require(ok: bool, message: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(message()) }
}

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

impl Model for QuarterCarModel {
    type Variables = Variables;
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "QuarterCar",
        guid: GUID,
        model_description_xml: MODEL_DESCRIPTION_XML,
        documentation_html: DOCUMENTATION_HTML,
        capabilities: declaration::CAPABILITIES,
    };

    fn new() -> Self {
        Self {
            state: None,
            integrator: Integrator::new(1e-4),
            energy: EnergyLedger::default(),
            step_extremes: None,
            input_rates: [None, None],
            last_road_velocity: None,
            car: None,
            end: None,
        }
    }

    fn exit_initialization(&mut self, vars: &Variables, _time: f64) -> Result<(), String> {
        for (name, value) in [
            ("m_s", vars.m_s),
            ("m_u", vars.m_u),
            ("k_s", vars.k_s),
            ("k_t", vars.k_t),
        ] {
            require(value > 0.0, || format!("{name} = {value}: must be > 0"))?;
        }
        require(vars.f_c > 0.0, || {
            format!(
                "f_c = {} Hz: the filter's cut-off frequency must be > 0",
                vars.f_c
            )
        })?;
        require(vars.a0 > 0.0, || {
            format!("a0 = {} s/m: the force transition needs a0 > 0", vars.a0)
        })?;
        self.state = Some(Self::initial(vars));
        self.car = Some(build_car(vars));
        Ok(())
    }

    fn calculate(&self, vars: &Variables, time: f64) -> Result<Calculated, String> {
        let (y, mode) = self.current(vars);
        let q = self.car(vars, time);
        let road = q.road.at(time);
        // The right-hand side depends on the road only through (x_i, v_i): where
        // the point and those are the solver's last, its derivative is reused.
        let e = match &self.end {
            Some(end)
                if end.t == time
                    && end.y == y
                    && end.mode == mode
                    && end.road == (road.0, road.1) =>
            {
                q.evaluate_with_rate(&mode, time, &y, &end.dydt, road)
            }
            _ => q.evaluate(&mode, time, &y),
        };
        let (lo, hi) = self
            .step_extremes
            .unwrap_or((e.sprung_acceleration, e.sprung_acceleration));
        Ok(Calculated {
            x_s: y[index::X_S],
            x_u: y[index::X_U],
            v_s: y[index::V_S],
            v_u: y[index::V_U],
            a_s: e.sprung_acceleration,
            a_u: e.unsprung_acceleration,
            f: e.damper_force,
            i: e.current,
            v_m: y[index::PEAK_VELOCITY],
            x_rel: y[index::X_U] - y[index::X_S],
            v_rel: y[index::V_U] - y[index::V_S],
            f_tire: e.tire_force,
            x_road: e.road.0,
            a_s_max: hi,
            a_s_min: lo,
            v_m_raw: e.raw_peak_velocity,
            work_road: self.energy.road,
            dissipated_damper: self.energy.damper,
            dissipated_tire: self.energy.tire,
            energy: mechanical_energy(&q, e.road.0, &y),
            control_state: e.control_state as i32,
            branch: if mode.branch() == Branch::Accelerating {
                1
            } else {
                -1
            },
            internal_steps: self.integrator.statistics.steps.min(i32::MAX as u64) as i32,
            events: self.integrator.statistics.events.min(i32::MAX as u64) as i32,
        })
    }

    fn do_step(
        &mut self,
        vars: &Variables,
        time: f64,
        h: f64,
        events: &mut Events,
    ) -> Result<(), String> {
        let (mut y, mut mode) = self.current(vars);
        let road = self.road(vars, time);
        // Built again after a restored state (the parameters are final again);
        // the road is set in place rather than on a copy of the car.
        let q = self.car.get_or_insert_with(|| build_car(vars));
        q.road = road;
        let q = &*q;
        let tolerances = Tolerances {
            relative: vars.tolerance,
            nominal: State::from(NOMINAL),
            max_step: vars.max_internal_step,
        };
        let mut t = time;
        let mut recorder = Recorder {
            car: q,
            energy: self.energy,
            extremes: (f64::INFINITY, f64::NEG_INFINITY),
            mode,
            events,
            last: None,
        };
        advance(
            q,
            &mut mode,
            &mut t,
            &mut y,
            time + h,
            &tolerances,
            &mut self.integrator,
            &mut recorder,
        )
        .map_err(|e| e.to_string())?;
        self.state = Some((y, mode));
        self.end = recorder
            .last
            .filter(|end| end.t == t && end.y == y && end.mode == mode);
        self.energy = recorder.energy;
        self.step_extremes = Some(recorder.extremes);
        self.input_rates = [None, None];
        self.last_road_velocity = Some((time, vars.v_r));
        Ok(())
    }

    /// The road inputs enter the tire force without delay, and through it the
    /// accelerations (and, while the damper is locked, the force holding it).
    fn output_partials(
        &self,
        vars: &Variables,
        time: f64,
        pairs: &[(usize, usize)],
    ) -> Result<Vec<f64>, String> {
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
        Ok(pairs.iter().map(partial).collect())
    }

    /// Exact time derivatives at the point (the mode held, the road following
    /// its supplied or extrapolated rates). The extremes over the last step
    /// hold until the next step ends, so their derivative is 0.
    fn output_derivatives(
        &self,
        vars: &Variables,
        time: f64,
        outputs: &[usize],
    ) -> Result<Vec<f64>, String> {
        let (y, mode) = self.current(vars);
        let q = self.car(vars, time);
        let r = q.evaluation_rates(&mode, time, &y);
        let (rate, e) = (&r.state, &r.evaluation);
        let (x_i, _, v_i, _) = q.road.with_rates(time);
        let (v_s, v_u) = (y[index::V_S], y[index::V_U]);
        let (a_s, a_u) = (rate[index::V_S], rate[index::V_U]);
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
                _ => return Err(format!("{} has no time derivative", VARIABLES[output].name)),
            })
        };
        outputs.iter().map(derivative).collect()
    }

    fn set_input_derivative(&mut self, index: usize, value: f64) -> Result<(), String> {
        match VARIABLES[index].value_reference {
            vr::X_R => self.input_rates[0] = Some(value),
            vr::V_R => self.input_rates[1] = Some(value),
            _ => return Err(format!("{} takes no derivative", VARIABLES[index].name)),
        }
        Ok(())
    }

    fn save(&self, out: &mut StateWriter) {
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
        out.option_f64(self.input_rates[0]);
        out.option_f64(self.input_rates[1]);
        out.bool(self.last_road_velocity.is_some());
        let (t0, v0) = self.last_road_velocity.unwrap_or((0.0, 0.0));
        out.f64(t0);
        out.f64(v0);
    }

    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError> {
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
        self.input_rates = [input.option_f64()?, input.option_f64()?];
        let has_last = input.bool()?;
        let last = (input.finite_f64()?, input.finite_f64()?);
        self.last_road_velocity = has_last.then_some(last);
        // Rebuilt from the restored parameters on first use.
        self.car = None;
        self.end = None;
        Ok(())
    }
}
