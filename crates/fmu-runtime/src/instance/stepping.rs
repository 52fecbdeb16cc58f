//! Co-Simulation stepping: fmi2DoStep, which commits a step only when the
//! model and its outputs at the end are good, fmi2CancelStep, and the status
//! queries of a step (which always completes synchronously here).

use super::lifecycle::finite_or;
use super::{Call, Instance, Status, StatusKind, StatusValue};
use crate::model::Model;

/// The relative slack allowed between the master's communication point and
/// ours: masters accumulate time in their own rounding.
const TIME_SLACK: f64 = 1e-9;

fn time_slack(t: f64) -> f64 {
    TIME_SLACK * t.abs().max(1.0)
}

impl<M: Model + Clone> Instance<M> {
    pub(super) fn do_step(
        &mut self,
        current_time: f64,
        step_size: f64,
        no_set_state_prior: bool,
    ) -> Status {
        self.run(
            Call::DoStep,
            || format!("currentCommunicationPoint={current_time}, communicationStepSize={step_size}, noSetFMUStatePriorToCurrentPoint={no_set_state_prior}"),
            |s| {
                finite_or(current_time, "currentCommunicationPoint")?;
                if !(step_size.is_finite() && step_size > 0.0) {
                    return Err(format!("communicationStepSize must be finite and > 0, got {step_size}"));
                }
                if (current_time - s.time).abs() > time_slack(s.time) {
                    return Err(format!(
                        "currentCommunicationPoint {current_time} does not continue from the last communication point {}",
                        s.time
                    ));
                }
                let end = current_time + step_size;
                if let Some(stop) = s.stop_time {
                    if end > stop + time_slack(stop) {
                        return Err(format!("a step to {end} would pass the stop time {stop}"));
                    }
                }
                s.calculate()?;
                let before = s.model.clone();
                let events = &mut s.scratch.events;
                events.restart(&s.log_enabled);
                if let Err(why) = s.model.do_step(&s.vars, current_time, step_size, events) {
                    s.model = before;
                    return Err(why);
                }
                let time_before = s.time;
                s.time = end;
                s.dirty = true;
                if let Err(why) = s.calculate() {
                    s.model = before;
                    s.time = time_before;
                    return Err(why);
                }
                s.log_events();
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn cancel_step(&mut self) -> Status {
        self.run(Call::CancelStep, String::new, |_| Ok(Status::Ok))
    }

    pub(super) fn get_status(
        &mut self,
        call: Call,
        kind: Option<StatusKind>,
    ) -> Result<StatusValue, Status> {
        let mut answer = None;
        let status = self.run(
            call,
            || format!("kind={kind:?}"),
            |s| {
                let Some(kind) = kind else {
                    return Err("unknown fmi2StatusKind".into());
                };
                let value = match (call, kind) {
                    (Call::GetRealStatus, StatusKind::LastSuccessfulTime) => {
                        Some(StatusValue::Real(s.time))
                    }
                    (Call::GetBooleanStatus, StatusKind::Terminated) => {
                        Some(StatusValue::Boolean(false))
                    }
                    _ => None,
                };
                match value {
                    Some(v) => {
                        answer = Some(v);
                        Ok(Status::Ok)
                    }
                    None => Ok(s.warn(
                        call,
                        Status::Discard,
                        &format!(
                            "{kind:?} is not available: fmi2DoStep always completes synchronously"
                        ),
                    )),
                }
            },
        );
        answer.ok_or(status)
    }
}
