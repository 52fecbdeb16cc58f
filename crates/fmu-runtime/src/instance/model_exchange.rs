//! Model Exchange (FMI 2.0 chapter 3): the importer integrates the continuous
//! states. It sets the time and the states, reads the states, derivatives and
//! event indicators (all of them at once, each call checking its count), and
//! switches between continuous-time mode and event mode, where the model
//! changes its discrete state. The states and derivatives are variables, so
//! they are read from what `Model::calculate` computed.

use super::lifecycle::finite_or;
use super::{Call, FmiState, Instance, Status};
use crate::model::{DiscreteUpdate, Model, ModelExchangeInfo};
use crate::variables::{VariableInfo, VariableStore};

impl<M: Model + Clone> Instance<M> {
    /// The model's Model Exchange interface (an instance is created for Model
    /// Exchange only when the model has one).
    fn model_exchange() -> Result<ModelExchangeInfo, String> {
        M::INFO
            .model_exchange
            .ok_or_else(|| "this model has no Model Exchange interface".into())
    }

    fn check_count(what: &str, given: usize, expected: usize) -> Result<(), String> {
        if given == expected {
            Ok(())
        } else {
            Err(format!("{what} = {given}, but the model has {expected}"))
        }
    }

    /// Reads the Reals at `indices` (states or derivatives) into `out`, the
    /// calculated variables brought up to date first.
    fn read_reals(&mut self, indices: &[usize], out: &mut [f64]) -> Result<Status, String> {
        self.calculate_unless_error()?;
        for (slot, &index) in out.iter_mut().zip(indices) {
            *slot = self.vars.real(index);
        }
        Ok(Status::Ok)
    }

    /// The index of the first value that is not finite, with why, naming the
    /// state it belongs to when there is one.
    fn first_non_finite(values: &[f64], what: &str, of: Option<&[usize]>) -> Result<(), String> {
        let Some(k) = values.iter().position(|x| !x.is_finite()) else {
            return Ok(());
        };
        let variable = of.map_or(String::new(), |indices| {
            let info: &VariableInfo = &M::Variables::TABLE[indices[k]];
            format!(" ({})", Self::describe(info))
        });
        Err(format!(
            "{what} {k}{variable} is {}: values must be finite",
            values[k]
        ))
    }

    pub(super) fn set_time(&mut self, time: f64) -> Status {
        self.run(
            Call::SetTime,
            || format!("time={time}"),
            |s| {
                s.time = finite_or(time, "time")?;
                s.dirty = true;
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        self.run(
            Call::SetContinuousStates,
            || format!("x={x:?}"),
            |s| {
                let me = Self::model_exchange()?;
                Self::check_count("nx", x.len(), me.states.len())?;
                Self::first_non_finite(x, "continuous state", Some(me.states))?;
                s.model.set_continuous_states(&s.vars, x)?;
                // The state variables hold what was set even where nothing is
                // calculated again (the Error state reads values as they are).
                for (&index, &value) in me.states.iter().zip(x) {
                    s.vars.set_real(index, value);
                }
                s.dirty = true;
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        let nx = x.len();
        self.run(
            Call::GetContinuousStates,
            || format!("nx={nx}"),
            |s| {
                let me = Self::model_exchange()?;
                Self::check_count("nx", nx, me.states.len())?;
                s.read_reals(me.states, x)
            },
        )
    }

    pub(super) fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        let nx = dx.len();
        self.run(
            Call::GetDerivatives,
            || format!("nx={nx}"),
            |s| {
                let me = Self::model_exchange()?;
                Self::check_count("nx", nx, me.states.len())?;
                s.read_reals(me.derivatives, dx)
            },
        )
    }

    pub(super) fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        let ni = z.len();
        self.run(
            Call::GetEventIndicators,
            || format!("ni={ni}"),
            |s| {
                let me = Self::model_exchange()?;
                Self::check_count("ni (event indicators)", ni, me.event_indicators)?;
                if ni == 0 {
                    return Ok(Status::Ok);
                }
                s.calculate_unless_error()?;
                s.model.event_indicators(&s.vars, s.time, z)?;
                Self::first_non_finite(z, "event indicator", None)?;
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Status {
        let nx = nominals.len();
        self.run(
            Call::GetNominalsOfContinuousStates,
            || format!("nx={nx}"),
            |s| {
                let me = Self::model_exchange()?;
                Self::check_count("nx", nx, me.states.len())?;
                s.model.nominal_continuous_states(&s.vars, nominals);
                Self::first_non_finite(nominals, "nominal of state", Some(me.states))?;
                if let Some(k) = nominals.iter().position(|&n| n <= 0.0) {
                    return Err(format!(
                        "the model gave nominal {} <= 0 for state {k}",
                        nominals[k]
                    ));
                }
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn enter_event_mode(&mut self) -> Status {
        self.run(Call::EnterEventMode, String::new, |s| {
            s.state = FmiState::EventMode;
            Ok(Status::Ok)
        })
    }

    pub(super) fn enter_continuous_time_mode(&mut self) -> Status {
        self.run(Call::EnterContinuousTimeMode, String::new, |s| {
            s.state = FmiState::ContinuousTimeMode;
            Ok(Status::Ok)
        })
    }

    /// One event-mode update; the model's events are logged as a step's are.
    pub(super) fn new_discrete_states(&mut self) -> Result<DiscreteUpdate, Status> {
        self.run_value(Call::NewDiscreteStates, String::new, |s| {
            s.scratch.events.restart(&s.log_enabled);
            let update = s
                .model
                .update_discrete_states(&s.vars, s.time, &mut s.scratch.events)?;
            s.dirty = true;
            if let Some(next) = update.next_event_time {
                if !(next.is_finite() && next > s.time) {
                    return Err(format!(
                        "the model's next time event {next} is not after the current time {}",
                        s.time
                    ));
                }
            }
            s.log_events();
            Ok(update)
        })
    }

    /// The importer accepted its step; whether the model needs event mode now.
    pub(super) fn completed_integrator_step(
        &mut self,
        no_set_state_prior: bool,
    ) -> Result<bool, Status> {
        self.run_value(
            Call::CompletedIntegratorStep,
            || format!("noSetFMUStatePriorToCurrentPoint={no_set_state_prior}"),
            |s| {
                s.calculate()?;
                s.scratch.events.restart(&s.log_enabled);
                let enter_event_mode =
                    s.model
                        .completed_integrator_step(&s.vars, s.time, &mut s.scratch.events)?;
                s.dirty = true;
                s.log_events();
                Ok(enter_event_mode)
            },
        )
    }
}
