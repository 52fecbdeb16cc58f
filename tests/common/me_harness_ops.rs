//! The operations of the Model Exchange fuzzer on its harness: each random
//! `Op` as C calls with the reference model's prediction, the legal calls
//! that lead to a state where an operation is allowed, and the checks after
//! a sequence (a state round trip, recovery, a normal run).
#![allow(dead_code)]

use crate::common::{OK, Sim, fmi};
use crate::me_description::{Kind, Var};
use crate::me_harness::{Expect, Harness, counters, error, ok};
use crate::me_ops::{Arrays, Op, STEP_SIZES, StatesPick, TimePick, Val, VrPick};
use crate::me_reference::{CS_ONLY, MeState, MeState::*, allowed};
use crate::me_spec::Snapshot;
use crate::model_exchange::{Count, MeArray};
use proptest::test_runner::TestCaseError;
use std::ffi::{c_char, c_int};
use std::ptr::null;

type R = Result<(), TestCaseError>;

impl Harness {
    pub fn run(&mut self, op: &Op) -> R {
        self.trace.push(format!("  op {op:?}"));
        match op {
            Op::Setup { tolerance, start } => {
                let starts = &self.spec.model.testing.start_times;
                let start = match start {
                    Val::Legal(k) => starts[k % starts.len()],
                    Val::Nan => f64::NAN,
                    Val::Inf => f64::INFINITY,
                    _ => 0.0,
                };
                let good = start.is_finite() && tolerance.is_none_or(|t| t.is_finite() && t > 0.0);
                let expect =
                    self.sequence("fmi2SetupExperiment", if good { ok() } else { error() });
                let (defined, tol) = (tolerance.is_some() as c_int, tolerance.unwrap_or(0.0));
                let status = self.call("fmi2SetupExperiment", expect, |s| unsafe {
                    // SAFETY: a live instance.
                    (fmi().fmi2SetupExperiment)(s.c, defined, tol, start, 0, 0.0)
                })?;
                if status == OK {
                    self.model.start = start;
                    self.model.time = start;
                }
            }
            Op::Enter => {
                let expect = self.sequence("fmi2EnterInitializationMode", ok());
                if self.call("fmi2EnterInitializationMode", expect, |s| s.enter())? == OK {
                    self.model.time = self.model.start;
                    self.model.states = None;
                }
            }
            Op::Exit => {
                let then = if self.spec.exit_check(&self.model.values) {
                    Expect::OkOrPhysical
                } else {
                    error()
                };
                let expect = self.sequence("fmi2ExitInitializationMode", then);
                if self.call("fmi2ExitInitializationMode", expect, |s| s.exit())? == OK {
                    self.model.states = None;
                }
            }
            Op::Terminate => {
                let expect = self.sequence("fmi2Terminate", ok());
                self.call("fmi2Terminate", expect, |s| s.terminate())?;
            }
            Op::Reset => {
                let expect = self.sequence("fmi2Reset", ok());
                if self.call("fmi2Reset", expect, |s| s.reset())? == OK {
                    self.model = Snapshot::fresh(self.spec);
                    self.indicators = None;
                }
            }
            Op::Reinstantiate => self.reinstantiate(),
            Op::Parameters(picks) => {
                let params: Vec<&Var> = self
                    .spec
                    .desc
                    .vars
                    .iter()
                    .filter(|v| v.causality == "parameter" && self.spec.legal.contains_key(&v.name))
                    .collect();
                for &(which, value) in picks {
                    let v = params[which % params.len()];
                    let x = self.spec.value(v, Val::Legal(value));
                    self.set(v.kind, &[(v.vr, x)], Arrays::Valid)?;
                }
            }
            Op::SetReal(picks, arrays) => {
                let pairs = self.pairs(Kind::Real, picks);
                self.set(Kind::Real, &pairs, *arrays)?;
            }
            Op::SetInteger(picks, arrays) => {
                let pairs = self.pairs(Kind::Integer, picks);
                self.set(Kind::Integer, &pairs, *arrays)?;
            }
            Op::SetBoolean(picks, arrays) => {
                let pairs: Vec<(u32, f64)> = picks
                    .iter()
                    .map(|&(p, b)| (self.resolve(Kind::Boolean, p), b as f64))
                    .collect();
                self.set(Kind::Boolean, &pairs, *arrays)?;
            }
            Op::GetReal(picks, arrays) => self.get(Kind::Real, picks, *arrays)?,
            Op::GetInteger(picks, arrays) => self.get(Kind::Integer, picks, *arrays)?,
            Op::GetBoolean(picks, arrays) => self.get(Kind::Boolean, picks, *arrays)?,
            Op::SetTime(pick) => {
                let step = |k: &usize| STEP_SIZES[k % STEP_SIZES.len()];
                let t = self.model.time;
                let t = match pick {
                    TimePick::Ahead(k) => t + step(k),
                    TimePick::Same => t,
                    TimePick::Back(k) => t - step(k),
                    TimePick::Nan => f64::NAN,
                    TimePick::Inf => f64::INFINITY,
                    TimePick::NegInf => f64::NEG_INFINITY,
                };
                self.set_time(t)?;
            }
            Op::SetStates(pick, count) => {
                let nx = self.spec.nx();
                let mut x = self.current_states()?.unwrap_or_else(|| vec![0.0; nx]);
                match *pick {
                    StatesPick::Near(seed) => {
                        for (k, xk) in x.iter_mut().enumerate() {
                            let r = (seed.rotate_left(7 * k as u32) % 2001) as f64 - 1000.0;
                            *xk *= 1.0 + 1e-6 * r;
                        }
                    }
                    // No states: nothing to spoil.
                    StatesPick::Same
                    | StatesPick::Nan(_)
                    | StatesPick::Inf(_)
                    | StatesPick::NegInf(_)
                        if nx == 0 => {}
                    StatesPick::Same => {}
                    StatesPick::Nan(k) => x[k % nx] = f64::NAN,
                    StatesPick::Inf(k) => x[k % nx] = f64::INFINITY,
                    StatesPick::NegInf(k) => x[k % nx] = f64::NEG_INFINITY,
                }
                self.set_states(x, *count)?;
            }
            Op::GetArray(which, count) => {
                self.read_array(*which, *count)?;
            }
            Op::EnterEventMode => {
                let expect = self.sequence("fmi2EnterEventMode", Expect::OkOrPhysical);
                self.call("fmi2EnterEventMode", expect, |s| s.enter_event_mode())?;
            }
            Op::NewDiscreteStates(null_info) => {
                self.new_discrete_states(*null_info)?;
            }
            Op::EnterContinuousTimeMode => {
                let expect = self.sequence("fmi2EnterContinuousTimeMode", Expect::OkOrPhysical);
                self.call("fmi2EnterContinuousTimeMode", expect, |s| {
                    s.enter_continuous_time_mode()
                })?;
            }
            Op::CompletedIntegratorStep(no_prior, null_flags) => {
                self.completed_step(*no_prior, *null_flags)?;
            }
            Op::Integrate(h, n) => self.integrate(STEP_SIZES[h % STEP_SIZES.len()], *n)?,
            Op::CoSimulationCall(k) => self.co_simulation_call(CS_ONLY[k % CS_ONLY.len()])?,
            Op::GetState(slot, reuse) => self.get_state(*slot, *reuse)?,
            Op::SetState(slot, how) => self.set_state(*slot, *how)?,
            Op::FreeState(slot, how) => self.free_state(*slot, *how)?,
            Op::Serialize(slot, how) => self.serialize(*slot, *how)?,
            Op::Deserialize(which, corruption, into) => {
                self.deserialize(*which, *corruption, *into)?
            }
            Op::Heal(how) => self.heal(*how)?,
        }
        Ok(())
    }

    /// Legal calls that bring the instance to a state in which `op` is
    /// allowed (most operations are directed so, to reach the deep states).
    pub fn prepare(&mut self, op: &Op) -> R {
        let function = match op {
            Op::Setup { .. } => "fmi2SetupExperiment",
            Op::Enter => "fmi2EnterInitializationMode",
            Op::Exit => "fmi2ExitInitializationMode",
            Op::Terminate => "fmi2Terminate",
            Op::SetStates(..) | Op::CompletedIntegratorStep(..) | Op::Integrate(..) => {
                "fmi2SetContinuousStates"
            }
            Op::SetTime(_) => "fmi2SetTime",
            Op::NewDiscreteStates(_) | Op::EnterContinuousTimeMode => "fmi2NewDiscreteStates",
            Op::EnterEventMode => "fmi2EnterEventMode",
            Op::GetArray(which, _) => which.name(),
            Op::GetReal(..) | Op::GetInteger(..) | Op::GetBoolean(..) => "fmi2GetReal",
            Op::SetReal(..) => "fmi2SetReal",
            Op::SetInteger(..) | Op::SetBoolean(..) | Op::Parameters(_) => "fmi2SetInteger",
            _ => return Ok(()),
        };
        for _ in 0..6 {
            if allowed(function, self.model.st) {
                return Ok(());
            }
            let wants = |s: MeState| allowed(function, s);
            match self.model.st {
                Error | Terminated => self.run(&Op::Reset)?,
                Instantiated => {
                    self.run(&Op::Setup {
                        tolerance: None,
                        start: Val::Legal(0),
                    })?;
                    self.run(&Op::Enter)?;
                }
                InitializationMode if wants(Instantiated) => self.run(&Op::Reset)?,
                InitializationMode => self.run(&Op::Exit)?,
                ContinuousTimeMode if wants(EventMode) => self.run(&Op::EnterEventMode)?,
                EventMode if wants(ContinuousTimeMode) => {
                    self.run(&Op::NewDiscreteStates(false))?;
                    self.run(&Op::EnterContinuousTimeMode)?;
                }
                EventMode | ContinuousTimeMode => self.run(&Op::Reset)?,
            }
        }
        Ok(())
    }

    /// Towards continuous-time mode by legal calls; from Error by fmi2Reset,
    /// fmi2SetFMUstate or a new instance.
    pub fn heal(&mut self, how: u8) -> R {
        match self.model.st {
            Error => {
                let good = self
                    .slots
                    .iter()
                    .position(|s| s.as_ref().is_some_and(|(_, snap)| snap.st != Error));
                match (how % 4, good) {
                    (2, Some(slot)) => self.run(&Op::SetState(slot, 0)),
                    (3, _) => {
                        self.reinstantiate();
                        Ok(())
                    }
                    _ => self.run(&Op::Reset),
                }
            }
            Instantiated => {
                self.run(&Op::Setup {
                    tolerance: None,
                    start: Val::Legal(how as usize),
                })?;
                self.run(&Op::Enter)?;
                self.run(&Op::Exit)
            }
            InitializationMode => self.run(&Op::Exit),
            EventMode => {
                self.event_iteration(false)?;
                Ok(())
            }
            Terminated => self.run(&Op::Reset),
            ContinuousTimeMode => Ok(()),
        }
    }

    pub fn reinstantiate(&mut self) {
        self.sim = Sim::model_exchange(
            &crate::me_harness::instance_name(self.spec),
            self.spec.model.guid(),
        );
        counters(|n| n.calls += 2);
        self.trace.push("fmi2FreeInstance + fmi2Instantiate".into());
        self.model = Snapshot::fresh(self.spec);
        self.derivatives = None;
        self.indicators = None;
        self.slots = [None, None, None];
    }

    // ---- Model Exchange ----

    pub fn set_time(&mut self, t: f64) -> R {
        let expect = self.sequence("fmi2SetTime", if t.is_finite() { ok() } else { error() });
        if self.call("fmi2SetTime", expect, |s| s.set_time(t))? == OK {
            self.model.time = t;
        }
        Ok(())
    }

    /// fmi2SetContinuousStates of `x` (the model's count of states), passed
    /// as `count` says.
    pub fn set_states(&mut self, mut x: Vec<f64>, count: Count) -> R {
        let nx = self.spec.nx();
        let good = count.is_right(nx) && x.iter().all(|v| v.is_finite());
        let expect = self.sequence(
            "fmi2SetContinuousStates",
            if good { Expect::OkOrPhysical } else { error() },
        );
        x.push(0.25);
        let status = self.call("fmi2SetContinuousStates", expect, |s| {
            s.set_states(&x, count, nx)
        })?;
        if status == OK {
            self.model.states = Some(x[..nx].iter().map(|v| v.to_bits()).collect());
        }
        Ok(())
    }

    /// fmi2NewDiscreteStates; the event info on fmi2OK.
    pub fn new_discrete_states(
        &mut self,
        null_info: bool,
    ) -> Result<Option<crate::model_exchange::EventInfo>, TestCaseError> {
        let then = if null_info {
            error()
        } else {
            Expect::OkOrPhysical
        };
        let expect = self.sequence("fmi2NewDiscreteStates", then);
        let mut info = None;
        let status = self.call("fmi2NewDiscreteStates", expect, |s| {
            let (status, i) = s.new_discrete_states(null_info);
            info = Some(i);
            status
        })?;
        if status != OK {
            return Ok(None);
        }
        let info = info.unwrap();
        if !info.booleans_valid() {
            return Err(self.fail(format!("fmi2NewDiscreteStates wrote {info:?}")));
        }
        if info.terminate_simulation != 0 {
            return Err(self.fail("fmi2NewDiscreteStates asks to terminate".into()));
        }
        if info.next_event_time_defined != 0
            && (info.next_event_time.is_nan() || info.next_event_time < self.model.time)
        {
            return Err(self.fail(format!(
                "a next event time {} before t = {}",
                info.next_event_time, self.model.time
            )));
        }
        if info.values_of_continuous_states_changed != 0 {
            self.model.states = None;
        }
        Ok(Some(info))
    }

    /// fmi2CompletedIntegratorStep; whether it asks for event mode.
    pub fn completed_step(
        &mut self,
        no_prior: bool,
        null_flags: u8,
    ) -> Result<bool, TestCaseError> {
        let then = if null_flags != 0 {
            error()
        } else {
            Expect::OkOrPhysical
        };
        let expect = self.sequence("fmi2CompletedIntegratorStep", then);
        let mut flags = (0, 0);
        let status = self.call("fmi2CompletedIntegratorStep", expect, |s| {
            let (status, enter, terminate) = s.completed_integrator_step(no_prior, null_flags);
            flags = (enter, terminate);
            status
        })?;
        if status != OK {
            return Ok(false);
        }
        if !(flags.0 == 0 || flags.0 == 1) || flags.1 != 0 {
            return Err(self.fail(format!(
                "fmi2CompletedIntegratorStep: enterEventMode {}, terminateSimulation {}",
                flags.0, flags.1
            )));
        }
        Ok(flags.0 == 1)
    }

    /// The event iteration of an importer: (fmi2EnterEventMode if `enter`),
    /// fmi2NewDiscreteStates until no more are needed, then
    /// fmi2EnterContinuousTimeMode.
    pub fn event_iteration(&mut self, enter: bool) -> R {
        if enter {
            self.run(&Op::EnterEventMode)?;
        }
        counters(|n| n.event_iterations += 1);
        for _ in 0..20 {
            if self.model.st != EventMode {
                return Ok(());
            }
            match self.new_discrete_states(false)? {
                Some(info) if info.new_discrete_states_needed != 0 => continue,
                Some(_) => {
                    self.run(&Op::EnterContinuousTimeMode)?;
                    self.indicators = None;
                    return Ok(());
                }
                None => return Ok(()),
            }
        }
        Err(self.fail("the event iteration did not end in 20 fmi2NewDiscreteStates".into()))
    }

    /// `n` explicit Euler steps of `h` from continuous-time mode, the inputs
    /// as the declaration's drive at each point, an event iteration where an
    /// indicator changes sign or the FMU asks for one.
    fn integrate(&mut self, h: f64, n: u8) -> R {
        for _ in 0..n {
            if self.model.st != ContinuousTimeMode {
                return Ok(());
            }
            let t = self.model.time;
            let (vrs, values) = self.spec.model.drive_at(t, 1.0);
            let pairs: Vec<(u32, f64)> = vrs.into_iter().zip(values).collect();
            self.set(Kind::Real, &pairs, Arrays::Valid)?;
            if self.indicators.is_none() {
                self.read_array(MeArray::Indicators, Count::Right)?;
            }
            // As an importer does, the states and derivatives read at each
            // point (checked against those set, and against fmi2GetReal).
            let Some(x) = self.read_array(MeArray::States, Count::Right)? else {
                return Ok(());
            };
            let Some(dx) = self.read_array(MeArray::Derivatives, Count::Right)? else {
                return Ok(());
            };
            let d = &self.spec.desc;
            let vrs: Vec<u32> = d.states.iter().chain(&d.derivatives).copied().collect();
            let picks: Vec<VrPick> = (0..vrs.len()).map(VrPick::StateOrDerivative).collect();
            self.get(Kind::Real, &picks, Arrays::Valid)?;
            let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
            self.set_time(t + h)?;
            self.set_states(next, Count::Right)?;
            let before = self.indicators.clone();
            let Some(z) = self.read_array(MeArray::Indicators, Count::Right)? else {
                return Ok(());
            };
            let crossed =
                before.is_some_and(|b| b.iter().zip(&z).any(|(b, z)| (*b > 0.0) != (*z > 0.0)));
            let asks = self.completed_step(true, 0)?;
            counters(|n| n.euler_steps += 1);
            if (crossed || asks) && self.model.st == ContinuousTimeMode {
                self.event_iteration(true)?;
            }
        }
        Ok(())
    }

    /// A Co-Simulation function with legal arguments: refused everywhere.
    fn co_simulation_call(&mut self, function: &str) -> R {
        let input = self
            .spec
            .desc
            .vars
            .iter()
            .find(|v| v.causality == "input")
            .map_or(1, |v| v.vr);
        let output = self
            .spec
            .desc
            .vars
            .iter()
            .find(|v| v.causality == "output")
            .map_or(1, |v| v.vr);
        let t = self.model.time;
        self.call(function, error(), |s| {
            let (mut real, mut int, mut text) = (0.0, 0 as c_int, null::<c_char>());
            let order: c_int = 1;
            // SAFETY: arrays of one element and valid out pointers.
            unsafe {
                match function {
                    "fmi2SetRealInputDerivatives" => {
                        (fmi().fmi2SetRealInputDerivatives)(s.c, &input, 1, &order, &0.1)
                    }
                    "fmi2GetRealOutputDerivatives" => {
                        (fmi().fmi2GetRealOutputDerivatives)(s.c, &output, 1, &order, &mut real)
                    }
                    "fmi2DoStep" => (fmi().fmi2DoStep)(s.c, t, 1e-3, 0),
                    "fmi2CancelStep" => (fmi().fmi2CancelStep)(s.c),
                    "fmi2GetStatus" => (fmi().fmi2GetStatus)(s.c, 0, &mut int),
                    "fmi2GetRealStatus" => (fmi().fmi2GetRealStatus)(s.c, 2, &mut real),
                    "fmi2GetIntegerStatus" => (fmi().fmi2GetIntegerStatus)(s.c, 0, &mut int),
                    "fmi2GetBooleanStatus" => (fmi().fmi2GetBooleanStatus)(s.c, 3, &mut int),
                    _ => (fmi().fmi2GetStringStatus)(s.c, 0, &mut text),
                }
            }
        })?;
        Ok(())
    }
}
