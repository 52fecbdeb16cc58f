//! Road.fmu: the road profile of `physics::road_profile` at the distance
//! `s = speed t`. The outputs are a function of time alone, so Co-Simulation's
//! steps change nothing (the value at a communication point is the function
//! there, whatever steps led to it) and Model Exchange has no continuous state;
//! the bump's ends, where `v_r` jumps, are its time events.
//!
//! Conventions: docs/MODEL.md#road.

use crate::physics::road_profile::bump::Bump;
use crate::physics::road_profile::spectrum::class_gd_n0;
use crate::physics::road_profile::{RoadParameters, RoadProfile};
use fmu_runtime::model::{DiscreteUpdate, Events, Interface, Model, ModelInfo};
use fmu_runtime::state::{StateError, StateReader, StateWriter};

mod declaration {
    include!(concat!(env!("OUT_DIR"), "/road_declaration.rs"));
}
pub use declaration::{
    Calculated, DOCUMENTATION_HTML, GUID, MODEL_DESCRIPTION_XML, VARIABLES, Variables, vr,
};

/// The profile's parameters as the variables give them.
fn road_parameters(vars: &Variables) -> Result<RoadParameters, String> {
    let gd_n0 = match vars.road_class {
        0 => vars.Gd_n0,
        class => class_gd_n0(class)
            .ok_or_else(|| format!("road_class = {class}: 1 (A) to 8 (H), or 0 for Gd_n0"))?,
    };
    if !(vars.bump_length > 0.0 && vars.bump_length.is_finite()) {
        return Err(format!("bump_length = {} m must be > 0", vars.bump_length));
    }
    if !(vars.speed >= 0.0 && vars.speed.is_finite()) {
        return Err(format!("speed = {} m/s must be >= 0", vars.speed));
    }
    let bump = (vars.bump_height != 0.0).then_some(Bump {
        height: vars.bump_height,
        length: vars.bump_length,
        position: vars.bump_position,
    });
    Ok(RoadParameters {
        gd_n0,
        waviness: vars.waviness,
        n_min: vars.n_min,
        n_max: vars.n_max,
        seed: vars.seed,
        bump,
    })
}

/// The one prefix of every refusal, which the declaration's `[testing]` names.
fn unusable(reason: String) -> String {
    format!("unusable road parameters: {reason}")
}

#[derive(Clone, Debug)]
pub struct Road {
    /// The profile built when initialization ended; a `calculate` with other
    /// parameters (during initialization, or after restoring a state saved
    /// before it) builds its own.
    profile: Option<RoadProfile>,
    interface: Interface,
    /// Model Exchange: the time of the last event-mode update. At a bump's edge
    /// the outputs are the limit from before the edge until event mode has been
    /// there (FMI's values before and after a time event); Co-Simulation, and
    /// Model Exchange once the event is handled, give the value beyond it.
    updated_at: Option<f64>,
}

impl Road {
    fn with_profile<T>(
        &self,
        vars: &Variables,
        f: impl FnOnce(&RoadProfile) -> T,
    ) -> Result<T, String> {
        let parameters = road_parameters(vars).map_err(unusable)?;
        match &self.profile {
            Some(p) if *p.parameters() == parameters => Ok(f(p)),
            _ => Ok(f(&RoadProfile::new(parameters).map_err(unusable)?)),
        }
    }

    /// Whether the outputs at `time` are the limit from below: under Model
    /// Exchange, at an edge's time before event mode has handled it.
    fn before_event(&self, vars: &Variables, profile: &RoadProfile, time: f64) -> bool {
        let Some(bump) = profile.parameters().bump else {
            return false;
        };
        self.interface == Interface::ModelExchange
            && vars.speed > 0.0
            && self.updated_at.is_none_or(|t| t < time)
            && bump
                .edges()
                .iter()
                .any(|&edge| Bump::edge_time(edge, vars.speed) == time)
    }

    /// The first of the bump's edges strictly after `time`, as a time.
    fn next_edge_time(vars: &Variables, profile: &RoadProfile, time: f64) -> Option<f64> {
        let bump = profile.parameters().bump?;
        if vars.speed <= 0.0 {
            return None;
        }
        bump.edges()
            .into_iter()
            .map(|edge| Bump::edge_time(edge, vars.speed))
            .find(|&t| t > time)
    }
}

impl Model for Road {
    type Variables = Variables;
    const INFO: ModelInfo = declaration::INFO;

    fn new(interface: Interface) -> Self {
        Self {
            profile: None,
            interface,
            updated_at: None,
        }
    }

    fn exit_initialization(&mut self, vars: &Variables, _time: f64) -> Result<(), String> {
        let parameters = road_parameters(vars).map_err(unusable)?;
        self.profile = Some(RoadProfile::new(parameters).map_err(unusable)?);
        Ok(())
    }

    fn calculate(&self, vars: &Variables, time: f64) -> Result<Calculated, String> {
        let s = vars.speed * time;
        self.with_profile(vars, |p| {
            let (z, slope) = p.at_side(s, self.before_event(vars, p, time));
            Calculated {
                x_r: z,
                v_r: vars.speed * slope,
                distance: s,
                Gd_n0_used: p.parameters().gd_n0,
                x_r_rms: p.rms(),
                components: p.components() as i32,
            }
        })
    }

    /// `dx_r/dt = v_r` and `dv_r/dt = speed^2 d2z/ds2`, closed forms as the
    /// outputs are; a master passes `dv_r/dt` to a consumer that interpolates
    /// its inputs. The curvature is continuous at a bump's edges, so only
    /// `dx_r/dt` (which is `v_r`) has a side there.
    fn output_derivatives_into(
        &self,
        vars: &Variables,
        time: f64,
        outputs: &[usize],
        rates: &mut [f64],
    ) -> Result<(), String> {
        let s = vars.speed * time;
        self.with_profile(vars, |p| {
            for (&index, rate) in outputs.iter().zip(rates.iter_mut()) {
                *rate = match VARIABLES[index].value_reference {
                    vr::X_R => vars.speed * p.at_side(s, self.before_event(vars, p, time)).1,
                    vr::V_R => vars.speed * vars.speed * p.curvature(s),
                    _ => return Err(format!("{} has no time derivative", VARIABLES[index].name)),
                };
            }
            Ok(())
        })?
    }

    /// Nothing to advance: the outputs at `time + h` are the profile there.
    fn do_step(&mut self, _: &Variables, _: f64, _: f64, _: &mut Events) -> Result<(), String> {
        Ok(())
    }

    fn set_continuous_states(&mut self, _vars: &Variables, states: &[f64]) -> Result<(), String> {
        match states {
            [] => Ok(()),
            _ => Err(format!("{} continuous states given, 0 expected", states.len())),
        }
    }

    fn event_indicators(&self, _: &Variables, _: f64, indicators: &mut [f64]) -> Result<(), String> {
        match indicators {
            [] => Ok(()),
            _ => Err(format!("{} event indicators asked, 0 exist", indicators.len())),
        }
    }

    /// No discrete state; the next time event is the bump's next edge.
    fn update_discrete_states(
        &mut self,
        vars: &Variables,
        time: f64,
        events: &mut Events,
    ) -> Result<DiscreteUpdate, String> {
        let next_event_time = self.with_profile(vars, |p| Self::next_edge_time(vars, p, time))?;
        if let Some(bump) = self.profile.as_ref().and_then(|p| p.parameters().bump) {
            let s = vars.speed * time;
            let at_edge = vars.speed > 0.0
                && bump
                    .edges()
                    .iter()
                    .any(|&edge| Bump::edge_time(edge, vars.speed) == time);
            if at_edge {
                events.record(|| format!("t = {time}: a bump edge at s = {s} m"));
            }
        }
        self.updated_at = Some(time);
        Ok(DiscreteUpdate {
            next_event_time,
            ..DiscreteUpdate::default()
        })
    }

    /// The profile is rebuilt from the parameters; only the time of the last
    /// event-mode update is hidden.
    fn save(&self, out: &mut StateWriter) {
        out.option_f64(self.updated_at);
    }

    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        self.updated_at = input.option_f64()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
