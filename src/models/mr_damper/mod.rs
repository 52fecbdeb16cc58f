//! MRDamper.fmu: the damper of eqs. 1-6 driven by a relative velocity and a
//! coil current. The FMU sees `v` only at communication points, so this file
//! decides how the stroke between them is reconstructed:
//!
//! - `v` varies linearly between two communication points (or along the cubic
//!   Hermite curve when the importer supplies dv/dt), so the displacement `x`
//!   is integrated to second order (fourth with derivatives) once the value at
//!   the end of a step is known. Everything at a communication point is
//!   therefore a function of the inputs at that point and the committed state
//!   of the previous point: after fmi2SetReal, fmi2GetReal is up to date.
//! - The acceleration is the supplied input derivative, or else the change of
//!   `v` across the last step divided by its length.
//! - The peak-velocity filter is advanced exactly for an input (eq. 6) that is
//!   linear across the step.
//! - The hysteresis branch follows the sign of a supplied derivative; without
//!   one it switches only once `v` has turned back by more than
//!   `branch_deadband` from its last extreme, so that step-to-step chatter of a
//!   co-simulated `v` near zero does not flip it on every step.
//! - What costs exponentials is computed once for its arguments: the current
//!   factors once for a held current (their constant terms once for the
//!   parameters), the filter's step once for a repeated step size. They are
//!   remembered with what they were computed from and reused only where that
//!   is the same bit for bit, so reusing them changes no result. The rest of a
//!   point (stroke, acceleration, eq. 6, the filter's advance, the branch) is a
//!   few arithmetic operations, which fmi2DoStep repeats after fmi2GetReal
//!   rather than keeping a copy and checking that it still applies, which
//!   costs about as much.
//!
//! Under Model Exchange the importer integrates the stroke and the filter
//! instead (`model_exchange`).
//!
//! Conventions: docs/MODEL.md#stroke-reconstruction, docs/MODEL.md#branch-deadband,
//! docs/MODEL.md#filter-start, docs/MODEL.md#initial-branch.

mod model_exchange;

use super::fitted_range::Excursions;
use fmu_runtime::model::{DiscreteUpdate, Events, Interface, Model, ModelInfo};
use fmu_runtime::state::{StateError, StateReader, StateWriter};
use crate::physics::mr_damper::{
    Branch, CurrentFactors, DamperForce, DamperParameters, current_factors, current_offsets,
    damper_force_from_factors, damper_force_values,
};
use crate::physics::peak_velocity::{
    FilterStep, PeakVelocityFilter, instantaneous_peak_velocity,
    instantaneous_peak_velocity_with_partials,
};
use model_exchange::Exchange;
use std::cell::Cell;

/// The variables whose excursions from the damper's fitted range are
/// reported, in the order `Excursions::check` takes them.
const WATCHED: [&str; 4] = ["v", "i", "v_m", "f"];

mod declaration {
    include!(concat!(env!("OUT_DIR"), "/mr_damper_declaration.rs"));
}
pub use declaration::{
    Calculated, DOCUMENTATION_HTML, GUID, MODEL_DESCRIPTION_XML, VARIABLES, Variables, vr,
};

/// What the damper knows at one communication point.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Point {
    velocity: f64,
    velocity_derivative: Option<f64>,
    displacement: f64,
    acceleration: f64,
    /// Eq. 6 before the filter: the filter's input at this point.
    raw_peak_velocity: f64,
    filter: PeakVelocityFilter,
    branch: Branch,
    /// The velocity extreme reached on the current branch (deadband logic).
    velocity_extreme: f64,
}

#[derive(Clone, Debug)]
pub struct MrDamper {
    /// The last committed communication point and the step taken from it;
    /// `None` until the first fmi2DoStep.
    last: Option<(Point, f64)>,
    /// dv/dt supplied by the importer for the current communication point.
    velocity_derivative: Option<f64>,
    /// di/dt supplied by the importer for the current communication point;
    /// only the output derivatives use it (the force takes `i` at the point).
    current_derivative: Option<f64>,
    /// Which of v, i, v_m, f are outside the fitted range (range warnings).
    excursions: Excursions,
    /// Derived quantities for the next call that needs them again; no part of
    /// the state (not saved, and valid for any state).
    reuse: Reuse,
    /// The interface the instance was made for.
    interface: Interface,
    /// Model Exchange: the states and the branch, from initialization on.
    exchange: Option<Exchange>,
}

/// The constant terms of the current factors, `[L(a2 I0), L(a3 I1)]`, with
/// the bits of the parameters the factors read: `k2, a2, I0` (eq. 3) and
/// `k3, a3, I1` (eq. 2).
#[derive(Clone, Copy, Debug)]
struct PreparedOffsets {
    parameters: [u64; 6],
    offsets: [f64; 2],
}

/// The current factors at the current with these bits, for the parameters of
/// the prepared offsets.
#[derive(Clone, Copy, Debug)]
struct PreparedFactors {
    current: u64,
    factors: CurrentFactors,
}

fn current_parameter_bits(p: &DamperParameters) -> [u64; 6] {
    [p.k2, p.a2, p.i0, p.k3, p.a3, p.i1].map(f64::to_bits)
}

/// Quantities the `&self` methods derive, each with what it was computed
/// from, so that a later call with the same arguments takes it instead of
/// computing it again. The arguments are compared bit for bit, so a reused
/// value is the one the computation would give.
#[derive(Debug, Default)]
struct Reuse {
    offsets: Cell<Option<PreparedOffsets>>,
    /// Cleared whenever the offsets are prepared anew.
    factors: Cell<Option<PreparedFactors>>,
    filter_step: Cell<Option<FilterStep>>,
}

/// A copy starts empty and prepares what it needs on first use: the copies
/// the runtime takes before each step, to roll back a failed one, are
/// dropped unused nearly always, so carrying the prepared values into them
/// would be wasted.
impl Clone for Reuse {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// The damper parameters as eqs. 1-5 use them.
pub fn parameters(vars: &Variables) -> DamperParameters {
    vars.damper_parameters().with_hysteresis(vars.hysteresis)
}

/// Integral of v over a step of length `h` from `v0` to `v1`: the trapezoid,
/// corrected by the end derivatives that are known (Hermite interpolation).
fn stroke(h: f64, v0: f64, v1: f64, d0: Option<f64>, d1: Option<f64>) -> f64 {
    let trapezoid = 0.5 * h * (v0 + v1);
    match (d0, d1) {
        (Some(d0), Some(d1)) => trapezoid + h * h * (d0 - d1) / 12.0,
        // Quadratic through both values and the one known slope.
        (Some(d0), None) => trapezoid + h * (d0 * h - (v1 - v0)) / 6.0,
        (None, Some(d1)) => trapezoid + h * ((v1 - v0) - d1 * h) / 6.0,
        (None, None) => trapezoid,
    }
}

/// The branch and the extreme it is measured from, without a derivative: a
/// relay that switches once `v` has turned back by more than `deadband`.
fn relay(branch: Branch, extreme: f64, v: f64, deadband: f64) -> (Branch, f64) {
    match branch {
        Branch::Accelerating if v >= extreme => (Branch::Accelerating, v),
        Branch::Accelerating if v < extreme - deadband => (Branch::Decelerating, v),
        Branch::Decelerating if v <= extreme => (Branch::Decelerating, v),
        Branch::Decelerating if v > extreme + deadband => (Branch::Accelerating, v),
        _ => (branch, extreme),
    }
}

impl MrDamper {
    /// The filter's step of `h` at `f_c`, prepared once for a repeated step.
    fn filter_step(&self, vars: &Variables, h: f64) -> FilterStep {
        let wc = PeakVelocityFilter::angular_cutoff(vars.f_c);
        match self.reuse.filter_step.get() {
            Some(step) if step.is_for(wc, h) => step,
            _ => {
                let step = FilterStep::new(wc, h);
                self.reuse.filter_step.set(Some(step));
                step
            }
        }
    }

    /// The current factors of eqs. 2 and 3 at `current`: their constant terms
    /// once for the parameters, the factors once for a held current.
    fn current_factors(&self, p: &DamperParameters, current: f64) -> CurrentFactors {
        let parameters = current_parameter_bits(p);
        let offsets = match self.reuse.offsets.get() {
            Some(prepared) if prepared.parameters == parameters => prepared.offsets,
            _ => {
                let offsets = current_offsets(p);
                self.reuse.offsets.set(Some(PreparedOffsets {
                    parameters,
                    offsets,
                }));
                self.reuse.factors.set(None);
                offsets
            }
        };
        let current_bits = current.to_bits();
        if let Some(prepared) = self.reuse.factors.get() {
            if prepared.current == current_bits {
                return prepared.factors;
            }
        }
        let factors = current_factors(p, current, &offsets);
        self.reuse.factors.set(Some(PreparedFactors {
            current: current_bits,
            factors,
        }));
        factors
    }

    fn point(&self, vars: &Variables) -> Point {
        let v = vars.v;
        let derivative = self.velocity_derivative;
        match &self.last {
            None => {
                let acceleration = derivative.unwrap_or(0.0);
                let raw = instantaneous_peak_velocity(vars.x_start, v, acceleration);
                let start = if vars.filter_start_steady { raw } else { 0.0 };
                Point {
                    velocity: v,
                    velocity_derivative: derivative,
                    displacement: vars.x_start,
                    acceleration,
                    raw_peak_velocity: raw,
                    filter: PeakVelocityFilter::at_rest(start),
                    // With no motion yet the branch is a convention; the relay
                    // corrects it within `branch_deadband` of motion.
                    branch: derivative.map_or(Branch::Accelerating, |d| {
                        Branch::from_acceleration(d, Branch::Accelerating)
                    }),
                    velocity_extreme: v,
                }
            }
            Some((last, h)) => {
                let h = *h;
                let displacement = last.displacement
                    + stroke(h, last.velocity, v, last.velocity_derivative, derivative);
                let acceleration = derivative.unwrap_or((v - last.velocity) / h);
                let raw = instantaneous_peak_velocity(displacement, v, acceleration);
                let filter = if vars.filter {
                    self.filter_step(vars, h)
                        .advance(&last.filter, last.raw_peak_velocity, raw)
                } else {
                    PeakVelocityFilter::at_rest(raw)
                };
                let (branch, velocity_extreme) = match derivative {
                    Some(d) => (Branch::from_acceleration(d, last.branch), v),
                    None => relay(last.branch, last.velocity_extreme, v, vars.branch_deadband),
                };
                Point {
                    velocity: v,
                    velocity_derivative: derivative,
                    displacement,
                    acceleration,
                    raw_peak_velocity: raw,
                    filter,
                    branch,
                    velocity_extreme,
                }
            }
        }
    }
}

/// How the point's peak velocity and force respond, at fixed discrete state.
struct Sensitivity {
    force: DamperForce,
    /// `dv_m/dv` through the displacement, the acceleration and the filter.
    peak_velocity_dvelocity: f64,
    /// `dv_m/dt` at the point.
    peak_velocity_rate: f64,
    /// `dv/dt` at the point: the supplied derivative, else the acceleration
    /// the damper itself uses (the change of `v` across the last step).
    velocity_rate: f64,
}

impl MrDamper {
    /// The chain from `v` at the point to `v_m`: the stroke adds `dx/dv` (the
    /// weight of the end value in the quadrature), the backward-difference
    /// acceleration `1/h`, and the filter the weight of its input at the end of
    /// the step.
    fn sensitivity(&self, vars: &Variables, p: &Point) -> Sensitivity {
        let (displacement_dv, acceleration_dv, end_weight, raw_rate) = match &self.last {
            None => {
                let steady = !vars.filter || vars.filter_start_steady;
                (0.0, 0.0, if steady { 1.0 } else { 0.0 }, 0.0)
            }
            Some((last, h)) => {
                let h = *h;
                let displacement_dv = match (last.velocity_derivative, p.velocity_derivative) {
                    (Some(_), None) => h / 3.0,
                    (None, Some(_)) => 2.0 * h / 3.0,
                    _ => 0.5 * h,
                };
                let acceleration_dv = if p.velocity_derivative.is_some() {
                    0.0
                } else {
                    1.0 / h
                };
                let end_weight = if vars.filter {
                    self.filter_step(vars, h).end_input_weight()
                } else {
                    1.0
                };
                let raw_rate = (p.raw_peak_velocity - last.raw_peak_velocity) / h;
                (displacement_dv, acceleration_dv, end_weight, raw_rate)
            }
        };
        let (_, raw_dx, raw_dv, raw_da) =
            instantaneous_peak_velocity_with_partials(p.displacement, p.velocity, p.acceleration);
        let raw_dvelocity = raw_dx * displacement_dv + raw_dv + raw_da * acceleration_dv;
        let (peak_velocity, peak_velocity_rate) = if vars.filter {
            (p.filter.value, p.filter.rate)
        } else {
            (p.raw_peak_velocity, raw_rate)
        };
        let parameters = parameters(vars);
        Sensitivity {
            force: damper_force_from_factors(
                &parameters,
                p.velocity,
                &self.current_factors(&parameters, vars.i),
                peak_velocity,
                p.branch,
            ),
            peak_velocity_dvelocity: end_weight * raw_dvelocity,
            peak_velocity_rate,
            velocity_rate: p.velocity_derivative.unwrap_or(p.acceleration),
        }
    }
}

fn branch_code(branch: Branch) -> u8 {
    match branch {
        Branch::Accelerating => 1,
        Branch::Decelerating => 0,
    }
}

fn read_branch(input: &mut StateReader) -> Result<Branch, StateError> {
    match input.u8()? {
        1 => Ok(Branch::Accelerating),
        0 => Ok(Branch::Decelerating),
        _ => Err(StateError::Invalid("hysteresis branch")),
    }
}

fn write_point(out: &mut StateWriter, p: &Point) {
    out.f64(p.velocity);
    out.option_f64(p.velocity_derivative);
    out.f64(p.displacement);
    out.f64(p.acceleration);
    out.f64(p.raw_peak_velocity);
    out.f64(p.filter.value);
    out.f64(p.filter.rate);
    out.u8(branch_code(p.branch));
    out.f64(p.velocity_extreme);
}

fn read_point(input: &mut StateReader) -> Result<Point, StateError> {
    Ok(Point {
        velocity: input.finite_f64()?,
        velocity_derivative: input.option_f64()?,
        displacement: input.finite_f64()?,
        acceleration: input.finite_f64()?,
        raw_peak_velocity: input.finite_f64()?,
        filter: PeakVelocityFilter {
            value: input.finite_f64()?,
            rate: input.finite_f64()?,
        },
        branch: read_branch(input)?,
        velocity_extreme: input.finite_f64()?,
    })
}

impl Model for MrDamper {
    type Variables = Variables;
    const INFO: ModelInfo = declaration::INFO;

    fn new(interface: Interface) -> Self {
        Self {
            last: None,
            velocity_derivative: None,
            current_derivative: None,
            excursions: Excursions::default(),
            reuse: Reuse::default(),
            interface,
            exchange: None,
        }
    }

    fn exit_initialization(&mut self, vars: &Variables, _time: f64) -> Result<(), String> {
        if vars.filter && vars.f_c <= 0.0 {
            return Err(format!(
                "f_c = {} Hz: the filter's cut-off frequency must be > 0 (or set filter = false)",
                vars.f_c
            ));
        }
        if vars.a0 <= 0.0 {
            return Err(format!(
                "a0 = {} s/m: the force transition needs a0 > 0",
                vars.a0
            ));
        }
        if self.interface == Interface::ModelExchange {
            self.exchange_start(vars)?;
        }
        Ok(())
    }

    fn calculate(&self, vars: &Variables, _time: f64) -> Result<Calculated, String> {
        if self.interface == Interface::ModelExchange {
            return Ok(self.exchange_calculated(vars));
        }
        let p = self.point(vars);
        let peak_velocity = if vars.filter {
            p.filter.value
        } else {
            p.raw_peak_velocity
        };
        // The filter's rates at the point (0 with the filter off).
        let filter_rates = if vars.filter {
            p.filter.derivative(
                PeakVelocityFilter::angular_cutoff(vars.f_c),
                p.raw_peak_velocity,
            )
        } else {
            (0.0, 0.0)
        };
        let parameters = parameters(vars);
        let force = damper_force_values(
            &parameters,
            p.velocity,
            &self.current_factors(&parameters, vars.i),
            peak_velocity,
            p.branch,
        );
        Ok(Calculated {
            f: force.force,
            v_m: peak_velocity,
            x: p.displacement,
            a: p.acceleration,
            v_m_raw: p.raw_peak_velocity,
            f_t: force.transition_force,
            v_h: force.hysteresis_velocity,
            branch: if p.branch == Branch::Accelerating {
                1
            } else {
                -1
            },
            v_m_rate: filter_rates.0,
            der_x: p.velocity,
            der_v_m: filter_rates.0,
            der_v_m_rate: filter_rates.1,
        })
    }

    fn do_step(
        &mut self,
        vars: &Variables,
        time: f64,
        h: f64,
        events: &mut Events,
    ) -> Result<(), String> {
        // The outputs at `time` are up to date: the runtime calculates them
        // before each step.
        self.excursions
            .check(time, &WATCHED, [vars.v, vars.i, vars.v_m, vars.f], events);
        let point = self.point(vars);
        if let Some((last, _)) = &self.last {
            if last.branch != point.branch {
                events.record(|| {
                    format!(
                        "t = {time}: hysteresis branch now {:?} at v = {} m/s",
                        point.branch, point.velocity
                    )
                });
            }
        }
        self.last = Some((point, h));
        self.velocity_derivative = None;
        self.current_derivative = None;
        Ok(())
    }

    fn output_partials_into(
        &self,
        vars: &Variables,
        _time: f64,
        pairs: &[(usize, usize)],
        partials: &mut [f64],
    ) -> Result<(), String> {
        let sensitivity = self.sensitivity(vars, &self.point(vars));
        let force = &sensitivity.force;
        let dvm_dv = sensitivity.peak_velocity_dvelocity;
        let partial = |&(output, input): &(usize, usize)| match (
            VARIABLES[output].value_reference,
            VARIABLES[input].value_reference,
        ) {
            (vr::F, vr::V) => force.dforce_dvelocity + force.dforce_dpeak_velocity * dvm_dv,
            (vr::F, vr::I) => force.dforce_dcurrent,
            (vr::V_M, vr::V) => dvm_dv,
            _ => 0.0,
        };
        for (slot, pair) in partials.iter_mut().zip(pairs) {
            *slot = partial(pair);
        }
        Ok(())
    }

    /// Along the inputs' supplied derivatives, or else `v` changing at the
    /// damper's own acceleration and `i` held (as the model holds it).
    fn output_derivatives_into(
        &self,
        vars: &Variables,
        _time: f64,
        outputs: &[usize],
        rates: &mut [f64],
    ) -> Result<(), String> {
        let sensitivity = self.sensitivity(vars, &self.point(vars));
        let force = &sensitivity.force;
        let rate = |&output: &usize| match VARIABLES[output].value_reference {
            vr::F => Ok(force.dforce_dvelocity * sensitivity.velocity_rate
                + force.dforce_dcurrent * self.current_derivative.unwrap_or(0.0)
                + force.dforce_dpeak_velocity * sensitivity.peak_velocity_rate),
            vr::V_M => Ok(sensitivity.peak_velocity_rate),
            _ => Err(format!(
                "{} has no time derivative here",
                VARIABLES[output].name
            )),
        };
        for (slot, output) in rates.iter_mut().zip(outputs) {
            *slot = rate(output)?;
        }
        Ok(())
    }

    fn set_input_derivative(&mut self, index: usize, value: f64) -> Result<(), String> {
        match VARIABLES[index].value_reference {
            vr::V => {
                self.velocity_derivative = Some(value);
                Ok(())
            }
            // No hidden state depends on the current between communication
            // points (the force uses `i` at the point only); its derivative
            // only enters df/dt.
            vr::I => {
                self.current_derivative = Some(value);
                Ok(())
            }
            // Co-Simulation does not use a_in, nor so its derivative; an
            // importer may still give one for every continuous input.
            vr::A_IN => Ok(()),
            _ => Err(format!("{} takes no derivative", VARIABLES[index].name)),
        }
    }

    fn set_continuous_states(&mut self, vars: &Variables, states: &[f64]) -> Result<(), String> {
        self.set_states(vars, states)
    }

    fn nominal_continuous_states(&self, _vars: &Variables, nominals: &mut [f64]) {
        Self::nominals(nominals);
    }

    fn event_indicators(
        &self,
        vars: &Variables,
        _time: f64,
        indicators: &mut [f64],
    ) -> Result<(), String> {
        self.indicators(vars, indicators);
        Ok(())
    }

    fn update_discrete_states(
        &mut self,
        vars: &Variables,
        time: f64,
        events: &mut Events,
    ) -> Result<DiscreteUpdate, String> {
        Ok(self.event_update(vars, time, events))
    }

    fn completed_integrator_step(
        &mut self,
        vars: &Variables,
        time: f64,
        events: &mut Events,
    ) -> Result<bool, String> {
        Ok(self.integrator_step(vars, time, events))
    }

    fn save(&self, out: &mut StateWriter) {
        out.bool(self.last.is_some());
        if let Some((point, h)) = &self.last {
            write_point(out, point);
            out.f64(*h);
        }
        out.option_f64(self.velocity_derivative);
        out.option_f64(self.current_derivative);
        self.excursions.write(out);
        out.bool(self.exchange.is_some());
        if let Some(s) = &self.exchange {
            out.f64(s.stroke);
            out.f64(s.filter.value);
            out.f64(s.filter.rate);
            out.u8(branch_code(s.branch));
            out.bool(s.armed);
        }
    }

    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        self.last = if input.bool()? {
            let point = read_point(input)?;
            let h = input.finite_f64()?;
            if h <= 0.0 {
                return Err(StateError::Invalid("step size"));
            }
            Some((point, h))
        } else {
            None
        };
        self.velocity_derivative = input.option_f64()?;
        self.current_derivative = input.option_f64()?;
        self.excursions = Excursions::read(input)?;
        self.exchange = if input.bool()? {
            Some(Exchange {
                stroke: input.finite_f64()?,
                filter: PeakVelocityFilter {
                    value: input.finite_f64()?,
                    rate: input.finite_f64()?,
                },
                branch: read_branch(input)?,
                armed: input.bool()?,
            })
        } else {
            None
        };
        Ok(())
    }
}
