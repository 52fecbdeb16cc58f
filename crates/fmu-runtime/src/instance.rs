//! One FMU instance: the FMI 2.0 Co-Simulation state machine, every argument
//! and access check, status escalation and logging. This is the only place
//! where FMI's rules live; models never see them, and `ffi.rs` only turns raw
//! C arguments into the Rust values used here.

use super::log_categories::{LOG_CATEGORIES, LogCategory};
use super::model::{Events, Model};
use super::state::{StateError, StateReader, StateWriter};
use super::variables::{
    CalculatedValues, Causality, Initial, Variability, VariableInfo, VariableStore, VariableType,
};
use std::collections::HashMap;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// The states of FMI 2.0 Co-Simulation (section 4.2.4) that this synchronous
/// implementation can be in; `StepInProgress` and `StepCanceled` never occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl FmiState {
    const ALL: [FmiState; 7] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepFailed,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];
    fn bit(self) -> u8 {
        1 << (self as u8)
    }
    fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "InitializationMode",
            FmiState::StepComplete => "StepComplete",
            FmiState::StepFailed => "StepFailed",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
            FmiState::Fatal => "Fatal",
        };
        f.write_str(name)
    }
}

/// Every FMI function that takes an instance, with the states it is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    pub fn name(self) -> &'static str {
        use Call::*;
        match self {
            SetDebugLogging => "fmi2SetDebugLogging",
            FreeInstance => "fmi2FreeInstance",
            SetupExperiment => "fmi2SetupExperiment",
            EnterInitializationMode => "fmi2EnterInitializationMode",
            ExitInitializationMode => "fmi2ExitInitializationMode",
            Terminate => "fmi2Terminate",
            Reset => "fmi2Reset",
            GetReal => "fmi2GetReal",
            GetInteger => "fmi2GetInteger",
            GetBoolean => "fmi2GetBoolean",
            GetString => "fmi2GetString",
            SetReal => "fmi2SetReal",
            SetInteger => "fmi2SetInteger",
            SetBoolean => "fmi2SetBoolean",
            SetString => "fmi2SetString",
            GetFMUstate => "fmi2GetFMUstate",
            SetFMUstate => "fmi2SetFMUstate",
            FreeFMUstate => "fmi2FreeFMUstate",
            SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            SerializeFMUstate => "fmi2SerializeFMUstate",
            DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            DoStep => "fmi2DoStep",
            CancelStep => "fmi2CancelStep",
            GetStatus => "fmi2GetStatus",
            GetRealStatus => "fmi2GetRealStatus",
            GetIntegerStatus => "fmi2GetIntegerStatus",
            GetBooleanStatus => "fmi2GetBooleanStatus",
            GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The calling-sequence table of FMI 2.0 section 4.2.4 (Co-Simulation).
    pub fn allowed_in(self, state: FmiState) -> bool {
        use Call::*;
        use FmiState as S;
        let states: &[FmiState] = match self {
            SetDebugLogging
            | FreeInstance
            | Reset
            | GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => &[
                S::Instantiated,
                S::InitializationMode,
                S::StepComplete,
                S::StepFailed,
                S::Terminated,
                S::Error,
            ],
            SetupExperiment | EnterInitializationMode => &[S::Instantiated],
            ExitInitializationMode => &[S::InitializationMode],
            Terminate => &[S::StepComplete, S::StepFailed],
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => &[
                S::InitializationMode,
                S::StepComplete,
                S::StepFailed,
                S::Terminated,
                S::Error,
            ],
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                &[S::Instantiated, S::InitializationMode, S::StepComplete]
            }
            GetRealOutputDerivatives => &[S::StepComplete, S::StepFailed, S::Terminated, S::Error],
            DoStep => &[S::StepComplete],
            // Only while a step is in progress, which never happens here.
            CancelStep => &[],
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                &[S::StepComplete, S::StepFailed, S::Terminated]
            }
        };
        states.iter().fold(0u8, |mask, s| mask | s.bit()) & state.bit() != 0
    }
}

/// What `fmi2Get*Status` is asked for (the C enum fmi2StatusKind).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

/// Receives each log message: status, category name, text.
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

/// A saved FMU state is referred to from C by an opaque handle; the instance
/// owns every state it handed out, so a handle it does not know is refused
/// rather than dereferenced.
pub type StateHandle = usize;

/// The instance as the C layer sees it, independent of the model type.
pub trait Api: Send {
    fn model_identifier(&self) -> &'static str;
    fn set_debug_logging(&mut self, logging_on: bool, categories: &[String]) -> Status;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status;
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Status;
    fn get_string(&mut self, vrs: &[u32]) -> Status;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_string(&mut self, vrs: &[u32]) -> Status;
    fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> Result<StateHandle, Status>;
    fn set_fmu_state(&mut self, handle: StateHandle) -> Status;
    fn free_fmu_state(&mut self, handle: Option<StateHandle>) -> Status;
    fn serialized_fmu_state_size(&mut self, handle: StateHandle) -> Result<usize, Status>;
    fn serialize_fmu_state(&mut self, handle: StateHandle, out: &mut [u8]) -> Status;
    fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: Option<StateHandle>,
    ) -> Result<StateHandle, Status>;
    fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status;
    fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64])
    -> Status;
    fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status;
    fn do_step(&mut self, current_time: f64, step_size: f64, no_set_state_prior: bool) -> Status;
    fn cancel_step(&mut self) -> Status;
    fn get_status(&mut self, call: Call, kind: Option<StatusKind>) -> Result<StatusValue, Status>;
    /// Refuses a call whose raw arguments `ffi.rs` found unusable (NULL, bad UTF-8).
    fn refuse(&mut self, call: Call, why: &str) -> Status;
    /// Records a panic caught at the C boundary; the instance is then in the Error state.
    fn panicked(&mut self, call: Call, message: &str) -> Status;
}

/// The answer of an `fmi2Get*Status` call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatusValue {
    Real(f64),
    Boolean(bool),
}

pub struct Instance<M: Model> {
    name: String,
    state: FmiState,
    vars: M::Variables,
    model: M,
    /// Inputs or parameters changed since the calculated variables were computed.
    dirty: bool,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    log_enabled: [bool; 4],
    sink: LogSink,
    // Boxed so that each state has an address of its own for the life of the
    // state: the handle is that address, unique across all instances.
    #[allow(clippy::box_collection)]
    saved_states: HashMap<StateHandle, Box<Vec<u8>>>,
}

/// The relative slack allowed between the master's communication point and
/// ours: masters accumulate time in their own rounding.
const TIME_SLACK: f64 = 1e-9;

fn time_slack(t: f64) -> f64 {
    TIME_SLACK * t.abs().max(1.0)
}

impl<M: Model + Clone> Instance<M> {
    pub fn new(name: &str, logging_on: bool, sink: LogSink) -> Self {
        Self {
            name: name.to_owned(),
            state: FmiState::Instantiated,
            vars: M::Variables::default(),
            model: M::new(),
            dirty: true,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            log_enabled: [true, true, logging_on, logging_on],
            sink,
            saved_states: HashMap::new(),
        }
    }

    pub fn state(&self) -> FmiState {
        self.state
    }

    pub fn instance_name(&self) -> &str {
        &self.name
    }

    fn log(&self, status: Status, category: LogCategory, message: &str) {
        if status >= Status::Error || self.log_enabled[category as usize] {
            (self.sink)(status, LOG_CATEGORIES[category as usize].0, message);
        }
    }

    fn log_call(&self, call: Call, args: impl FnOnce() -> String) {
        if self.log_enabled[LogCategory::Calls as usize] {
            self.log(
                Status::Ok,
                LogCategory::Calls,
                &format!("{}({})", call.name(), args()),
            );
        }
    }

    /// A call that returns fmi2Error leaves the instance in the Error state
    /// (FMI 2.0 section 2.1.3): only fmi2Reset, fmi2SetFMUstate, getters and
    /// fmi2FreeInstance are then allowed.
    fn fail(&mut self, call: Call, why: &str) -> Status {
        self.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("{}: {why}", call.name()),
        );
        if self.state != FmiState::Fatal {
            self.state = FmiState::Error;
        }
        Status::Error
    }

    fn warn(&self, call: Call, status: Status, why: &str) -> Status {
        self.log(
            status,
            LogCategory::StatusWarning,
            &format!("{}: {why}", call.name()),
        );
        status
    }

    /// Checks the calling sequence, then runs `body`; an `Err` from the body is
    /// an fmi2Error with that explanation.
    fn run(
        &mut self,
        call: Call,
        args: impl FnOnce() -> String,
        body: impl FnOnce(&mut Self) -> Result<Status, String>,
    ) -> Status {
        self.log_call(call, args);
        if self.state == FmiState::Fatal {
            self.log(
                Status::Fatal,
                LogCategory::StatusError,
                &format!("{}: the instance is in the Fatal state", call.name()),
            );
            return Status::Fatal;
        }
        if !call.allowed_in(self.state) {
            let why = format!(
                "not allowed in state {} (illegal call sequence)",
                self.state
            );
            return self.fail(call, &why);
        }
        match body(self) {
            Ok(status) => status,
            Err(why) => self.fail(call, &why),
        }
    }

    fn describe(info: &VariableInfo) -> String {
        format!(
            "variable {} (valueReference {})",
            info.name, info.value_reference
        )
    }

    fn lookup(kind: VariableType, vr: u32) -> Result<(usize, &'static VariableInfo), String> {
        match M::Variables::index(kind, vr) {
            Some(index) => Ok((index, &M::Variables::TABLE[index])),
            None => Err(format!(
                "unknown value reference {vr} for a {kind:?} variable"
            )),
        }
    }

    /// Which variables may be set in which state (FMI 2.0 section 4.2.4, notes 6-8).
    fn check_settable(&self, info: &VariableInfo) -> Result<(), String> {
        let allowed = match self.state {
            FmiState::Instantiated => {
                info.variability != Variability::Constant
                    && (info.causality == Causality::Input
                        || matches!(info.initial, Some(Initial::Exact | Initial::Approx)))
            }
            FmiState::InitializationMode => {
                info.variability != Variability::Constant
                    && (info.causality == Causality::Input || info.initial == Some(Initial::Exact))
            }
            FmiState::StepComplete => {
                info.causality == Causality::Input
                    || (info.causality == Causality::Parameter
                        && info.variability == Variability::Tunable)
            }
            _ => false,
        };
        if allowed {
            Ok(())
        } else {
            let what = match (info.causality, info.variability) {
                (Causality::Output, _) => "an output",
                (Causality::Local, _) => "a calculated value",
                (Causality::CalculatedParameter, _) => "a calculated parameter",
                (Causality::Parameter, Variability::Fixed) => "a fixed parameter",
                (Causality::Parameter, _) => "a tunable parameter",
                (Causality::Input, _) => "an input",
            };
            Err(format!(
                "{} is {what} and may not be set in state {}",
                Self::describe(info),
                self.state
            ))
        }
    }

    fn check_counts(vrs: usize, values: usize) -> Result<(), String> {
        if vrs == values {
            Ok(())
        } else {
            Err(format!("{vrs} value references but {values} values"))
        }
    }

    fn calculate(&mut self) -> Result<(), String> {
        if !self.dirty {
            return Ok(());
        }
        let values = self.model.calculate(&self.vars, self.time)?;
        if let Some(index) = values.first_non_finite() {
            return Err(format!(
                "the model computed a non-finite {} at t = {}; the instance keeps its last good values",
                Self::describe(&M::Variables::TABLE[index]),
                self.time
            ));
        }
        self.vars.set_calculated(&values);
        self.dirty = false;
        Ok(())
    }

    /// A Real output, for the derivative calls (FMI 2.0 CS: their unknowns are outputs).
    fn real_output(vr: u32) -> Result<(usize, &'static VariableInfo), String> {
        let (index, info) = Self::lookup(VariableType::Real, vr)?;
        if info.causality != Causality::Output {
            return Err(format!("{} is not an output", Self::describe(info)));
        }
        Ok((index, info))
    }

    /// Outputs are brought up to date with the inputs, except in the Error
    /// state, where the getters and derivatives use the last good values as
    /// they are: recalculating could only fail again.
    fn calculate_unless_error(&mut self) -> Result<(), String> {
        if self.state == FmiState::Error {
            Ok(())
        } else {
            self.calculate()
        }
    }

    /// Refuses a derivative call the FMU does not offer, unless it asks for nothing.
    fn unless_empty(empty: bool, missing: &str) -> Result<Status, String> {
        if empty {
            Ok(Status::Ok)
        } else {
            Err(missing.to_string())
        }
    }

    /// The model's derivatives for `outputs`, each finite, into `out`.
    fn finite_into(
        outputs: &[(usize, &'static VariableInfo)],
        values: Vec<f64>,
        what: &str,
        out: &mut [f64],
    ) -> Result<Status, String> {
        if values.len() != outputs.len() {
            return Err(format!(
                "the model gave {} {what}s for {} outputs",
                values.len(),
                outputs.len()
            ));
        }
        if let Some(((_, info), value)) = outputs.iter().zip(&values).find(|(_, v)| !v.is_finite())
        {
            return Err(format!(
                "the {what} of {} is not finite ({value})",
                Self::describe(info)
            ));
        }
        out.copy_from_slice(&values);
        Ok(Status::Ok)
    }

    /// `dvUnknown = (∂outputs/∂inputs) dvKnown` at the current point (FMI 2.0
    /// section 2.1.9: in Co-Simulation the unknowns are outputs and the knowns
    /// inputs). The ModelStructure's dependencies decide the structural zeros,
    /// the model gives the rest analytically.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<Status, String> {
        if !M::INFO.capabilities.provides_directional_derivative {
            return Self::unless_empty(
                unknowns.is_empty(),
                "providesDirectionalDerivative is false: this FMU gives no directional derivatives",
            );
        }
        Self::check_counts(knowns.len(), seed.len())?;
        Self::check_counts(unknowns.len(), out.len())?;
        let mut inputs = Vec::with_capacity(knowns.len());
        for (&vr, &direction) in knowns.iter().zip(seed) {
            let (index, info) = Self::lookup(VariableType::Real, vr)?;
            if info.causality != Causality::Input {
                return Err(format!(
                    "{} is not an input: the knowns of a Co-Simulation directional derivative are inputs",
                    Self::describe(info)
                ));
            }
            if !direction.is_finite() {
                return Err(format!(
                    "seed {direction} for {} refused: seeds must be finite",
                    Self::describe(info)
                ));
            }
            inputs.push((index, info.value_reference, direction));
        }
        let outputs = unknowns
            .iter()
            .map(|&vr| Self::real_output(vr))
            .collect::<Result<Vec<_>, _>>()?;
        self.calculate_unless_error()?;
        // The pairs the dependencies allow, with the slot and seed they add to.
        let mut pairs = Vec::new();
        let mut terms = Vec::new();
        for (slot, (output, info)) in outputs.iter().enumerate() {
            for &(input, input_vr, direction) in &inputs {
                if direction != 0.0 && info.depends_on.contains(&input_vr) {
                    pairs.push((*output, input));
                    terms.push((slot, direction));
                }
            }
        }
        let partials = if pairs.is_empty() {
            Vec::new()
        } else {
            self.model.output_partials(&self.vars, self.time, &pairs)?
        };
        if partials.len() != pairs.len() {
            return Err(format!(
                "the model gave {} partials for {} pairs",
                partials.len(),
                pairs.len()
            ));
        }
        let mut sums = vec![0.0; outputs.len()];
        for ((slot, direction), partial) in terms.into_iter().zip(partials) {
            sums[slot] += partial * direction;
        }
        Self::finite_into(&outputs, sums, "directional derivative", out)
    }

    /// First derivatives of outputs at the current communication point.
    fn output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<Status, String> {
        let max_order = M::INFO.capabilities.max_output_derivative_order;
        if max_order == 0 {
            return Self::unless_empty(
                vrs.is_empty(),
                "maxOutputDerivativeOrder is 0: this FMU gives no output derivatives",
            );
        }
        Self::check_counts(vrs.len(), orders.len())?;
        Self::check_counts(vrs.len(), values.len())?;
        let mut outputs = Vec::with_capacity(vrs.len());
        for (&vr, &order) in vrs.iter().zip(orders) {
            let (index, info) = Self::real_output(vr)?;
            if order < 1 || order as u32 > max_order {
                return Err(format!(
                    "derivative order {order} of {}: maxOutputDerivativeOrder is {max_order}",
                    Self::describe(info)
                ));
            }
            outputs.push((index, info));
        }
        self.calculate_unless_error()?;
        if outputs.is_empty() {
            return Ok(Status::Ok);
        }
        let indices: Vec<usize> = outputs.iter().map(|(index, _)| *index).collect();
        let rates = self
            .model
            .output_derivatives(&self.vars, self.time, &indices)?;
        Self::finite_into(&outputs, rates, "time derivative", values)
    }

    fn set_values<T: Copy>(
        &mut self,
        kind: VariableType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&VariableInfo, T) -> Result<(), String>,
        store: impl Fn(&mut M::Variables, usize, T),
    ) -> Result<Status, String> {
        Self::check_counts(vrs.len(), values.len())?;
        // Check everything before changing anything, so a refused call leaves
        // every value as it was.
        let mut indices = Vec::with_capacity(vrs.len());
        for (&vr, &value) in vrs.iter().zip(values) {
            let (index, info) = Self::lookup(kind, vr)?;
            self.check_settable(info)?;
            check(info, value)?;
            indices.push(index);
        }
        for (index, &value) in indices.into_iter().zip(values) {
            store(&mut self.vars, index, value);
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Ok(Status::Ok)
    }

    fn get_values<T>(
        &mut self,
        kind: VariableType,
        vrs: &[u32],
        values: &mut [T],
        load: impl Fn(&M::Variables, usize) -> T,
    ) -> Result<Status, String> {
        Self::check_counts(vrs.len(), values.len())?;
        let mut indices = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            indices.push(Self::lookup(kind, vr)?.0);
        }
        if !vrs.is_empty() {
            self.calculate_unless_error()?;
        }
        for (slot, index) in values.iter_mut().zip(indices) {
            *slot = load(&self.vars, index);
        }
        Ok(Status::Ok)
    }

    fn save(&self) -> Vec<u8> {
        let mut w = StateWriter::new(M::INFO.guid);
        w.u8(self.state as u8);
        w.f64(self.time);
        w.f64(self.start_time);
        w.option_f64(self.stop_time);
        w.option_f64(self.tolerance);
        w.bool(self.dirty);
        for (index, info) in M::Variables::TABLE.iter().enumerate() {
            match info.kind {
                VariableType::Real => w.f64(self.vars.real(index)),
                VariableType::Integer => w.i32(self.vars.integer(index)),
                VariableType::Boolean => w.bool(self.vars.boolean(index)),
            }
        }
        self.model.save(&mut w);
        w.finish()
    }

    /// Parses a saved state completely before anything is replaced.
    fn parse_state(bytes: &[u8]) -> Result<ParsedState<M>, StateError> {
        let mut r = StateReader::new(bytes, M::INFO.guid)?;
        let state = FmiState::from_code(r.u8()?).ok_or(StateError::Invalid("FMI state"))?;
        if state == FmiState::Fatal {
            return Err(StateError::Invalid("FMI state"));
        }
        let time = r.finite_f64()?;
        let start_time = r.finite_f64()?;
        let stop_time = r.option_f64()?;
        let tolerance = r.option_f64()?;
        let dirty = r.bool()?;
        let mut vars = M::Variables::default();
        for (index, info) in M::Variables::TABLE.iter().enumerate() {
            match info.kind {
                VariableType::Real => vars.set_real(index, r.finite_f64()?),
                VariableType::Integer => vars.set_integer(index, r.i32()?),
                VariableType::Boolean => vars.set_boolean(index, r.bool()?),
            }
        }
        let mut model = M::new();
        model.restore(&mut r)?;
        r.finish()?;
        Ok(ParsedState {
            state,
            time,
            start_time,
            stop_time,
            tolerance,
            dirty,
            vars,
            model,
        })
    }

    fn known_state(&self, handle: StateHandle) -> Result<&[u8], String> {
        self.saved_states
            .get(&handle)
            .map(|b| b.as_slice())
            .ok_or_else(|| {
                format!("FMU state {handle:#x} was not created by this instance or was freed")
            })
    }

    /// Stores `bytes` in the state `existing` (reused in place) or in a new one.
    fn store_state(
        &mut self,
        bytes: Vec<u8>,
        existing: Option<StateHandle>,
    ) -> Result<StateHandle, String> {
        match existing {
            Some(handle) => {
                let slot = self.saved_states.get_mut(&handle).ok_or_else(|| {
                    format!("FMU state {handle:#x} was not created by this instance or was freed")
                })?;
                **slot = bytes;
                Ok(handle)
            }
            None => {
                let boxed = Box::new(bytes);
                let handle = &*boxed as *const Vec<u8> as StateHandle;
                self.saved_states.insert(handle, boxed);
                Ok(handle)
            }
        }
    }

    /// Runs `body`, returning its value or the failed status.
    fn run_value<T>(
        &mut self,
        call: Call,
        args: impl FnOnce() -> String,
        body: impl FnOnce(&mut Self) -> Result<T, String>,
    ) -> Result<T, Status> {
        let mut value = None;
        let status = self.run(call, args, |s| {
            value = Some(body(s)?);
            Ok(Status::Ok)
        });
        value.ok_or(status)
    }
}

struct ParsedState<M: Model> {
    state: FmiState,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    dirty: bool,
    vars: M::Variables,
    model: M,
}

fn finite_or(value: f64, what: &str) -> Result<f64, String> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("{what} must be finite, got {value}"))
    }
}

impl<M: Model + Clone> Api for Instance<M> {
    fn model_identifier(&self) -> &'static str {
        M::INFO.model_identifier
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[String]) -> Status {
        self.run(
            Call::SetDebugLogging,
            || format!("loggingOn={logging_on}, categories={categories:?}"),
            |s| {
                // logStatusError and logStatusWarning are always on, as their
                // declared descriptions say: a refused call or an fmi2Discard
                // is never left unexplained (and loggingOn = false here gives
                // the same categories as at fmi2Instantiate).
                if categories.is_empty() {
                    s.log_enabled = [true, true, logging_on, logging_on];
                    return Ok(Status::Ok);
                }
                let mut unknown = Vec::new();
                for name in categories {
                    if name == "logAll" {
                        s.log_enabled = [true, true, logging_on, logging_on];
                    } else if let Some(i) = LOG_CATEGORIES[..4].iter().position(|(n, _)| n == name)
                    {
                        s.log_enabled[i] = logging_on;
                    } else {
                        unknown.push(name.as_str());
                    }
                }
                s.log_enabled[LogCategory::StatusError as usize] = true;
                s.log_enabled[LogCategory::StatusWarning as usize] = true;
                if unknown.is_empty() {
                    Ok(Status::Ok)
                } else {
                    let declared: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    let why = format!(
                        "unknown log categories {unknown:?} ignored; declared: {declared:?}"
                    );
                    Ok(s.warn(Call::SetDebugLogging, Status::Warning, &why))
                }
            },
        )
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        self.run(
            Call::SetupExperiment,
            || format!("tolerance={tolerance:?}, startTime={start_time}, stopTime={stop_time:?}"),
            |s| {
                finite_or(start_time, "startTime")?;
                if let Some(tol) = tolerance {
                    if !(tol.is_finite() && tol > 0.0) {
                        return Err(format!("tolerance must be finite and > 0, got {tol}"));
                    }
                }
                if let Some(stop) = stop_time {
                    finite_or(stop, "stopTime")?;
                    if stop < start_time {
                        return Err(format!("stopTime {stop} is before startTime {start_time}"));
                    }
                }
                s.start_time = start_time;
                s.time = start_time;
                s.stop_time = stop_time;
                s.tolerance = tolerance;
                s.dirty = true;
                Ok(Status::Ok)
            },
        )
    }

    fn enter_initialization_mode(&mut self) -> Status {
        self.run(Call::EnterInitializationMode, String::new, |s| {
            s.state = FmiState::InitializationMode;
            s.time = s.start_time;
            s.dirty = true;
            Ok(Status::Ok)
        })
    }

    fn exit_initialization_mode(&mut self) -> Status {
        self.run(Call::ExitInitializationMode, String::new, |s| {
            s.model.exit_initialization(&s.vars, s.time)?;
            s.dirty = true;
            s.calculate()?;
            s.state = FmiState::StepComplete;
            Ok(Status::Ok)
        })
    }

    fn terminate(&mut self) -> Status {
        self.run(Call::Terminate, String::new, |s| {
            s.state = FmiState::Terminated;
            Ok(Status::Ok)
        })
    }

    fn reset(&mut self) -> Status {
        self.run(Call::Reset, String::new, |s| {
            s.state = FmiState::Instantiated;
            s.vars = M::Variables::default();
            s.model = M::new();
            s.dirty = true;
            s.time = 0.0;
            s.start_time = 0.0;
            s.stop_time = None;
            s.tolerance = None;
            Ok(Status::Ok)
        })
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.run(
            Call::GetReal,
            || format!("vr={vrs:?}"),
            |s| s.get_values(VariableType::Real, vrs, values, |v, i| v.real(i)),
        )
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.run(
            Call::GetInteger,
            || format!("vr={vrs:?}"),
            |s| s.get_values(VariableType::Integer, vrs, values, |v, i| v.integer(i)),
        )
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.run(
            Call::GetBoolean,
            || format!("vr={vrs:?}"),
            |s| {
                s.get_values(VariableType::Boolean, vrs, values, |v, i| {
                    v.boolean(i) as i32
                })
            },
        )
    }

    fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.run(
            Call::GetString,
            || format!("vr={vrs:?}"),
            |_| match vrs.first() {
                None => Ok(Status::Ok),
                Some(vr) => Err(format!(
                    "unknown value reference {vr}: this FMU has no String variables"
                )),
            },
        )
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.run(
            Call::SetReal,
            || format!("vr={vrs:?}, value={values:?}"),
            |s| {
                s.set_values(
                    VariableType::Real,
                    vrs,
                    values,
                    |info, x| {
                        if !x.is_finite() {
                            return Err(format!(
                                "{} = {x} refused: values must be finite",
                                Self::describe(info)
                            ));
                        }
                        if x < info.min || x > info.max {
                            return Err(format!(
                                "{} = {x} refused: outside its range [{}, {}]{}",
                                Self::describe(info),
                                info.min,
                                info.max,
                                info.unit.map(|u| format!(" {u}")).unwrap_or_default()
                            ));
                        }
                        Ok(())
                    },
                    |v, i, x| v.set_real(i, x),
                )
            },
        )
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.run(
            Call::SetInteger,
            || format!("vr={vrs:?}, value={values:?}"),
            |s| {
                s.set_values(
                    VariableType::Integer,
                    vrs,
                    values,
                    |info, n| {
                        if (n as f64) < info.min || (n as f64) > info.max {
                            return Err(format!(
                                "{} = {n} refused: outside its range [{}, {}]",
                                Self::describe(info),
                                info.min,
                                info.max
                            ));
                        }
                        Ok(())
                    },
                    |v, i, n| v.set_integer(i, n),
                )
            },
        )
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.run(
            Call::SetBoolean,
            || format!("vr={vrs:?}, value={values:?}"),
            |s| {
                s.set_values(
                    VariableType::Boolean,
                    vrs,
                    values,
                    |_, _| Ok(()),
                    |v, i, b| v.set_boolean(i, b != 0),
                )
            },
        )
    }

    fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.run(
            Call::SetString,
            || format!("vr={vrs:?}"),
            |_| match vrs.first() {
                None => Ok(Status::Ok),
                Some(vr) => Err(format!(
                    "unknown value reference {vr}: this FMU has no String variables"
                )),
            },
        )
    }

    fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> Result<StateHandle, Status> {
        self.run_value(
            Call::GetFMUstate,
            || format!("existing={existing:?}"),
            |s| {
                let bytes = s.save();
                s.store_state(bytes, existing)
            },
        )
    }

    fn set_fmu_state(&mut self, handle: StateHandle) -> Status {
        self.run(
            Call::SetFMUstate,
            || format!("state={handle:#x}"),
            |s| {
                let parsed =
                    Self::parse_state(s.known_state(handle)?).map_err(|e| e.to_string())?;
                s.state = parsed.state;
                s.time = parsed.time;
                s.start_time = parsed.start_time;
                s.stop_time = parsed.stop_time;
                s.tolerance = parsed.tolerance;
                s.dirty = parsed.dirty;
                s.vars = parsed.vars;
                s.model = parsed.model;
                Ok(Status::Ok)
            },
        )
    }

    fn free_fmu_state(&mut self, handle: Option<StateHandle>) -> Status {
        self.run(
            Call::FreeFMUstate,
            || format!("state={handle:?}"),
            |s| {
                // Freeing NULL is a no-op (FMI 2.0 section 2.1.8).
                if let Some(handle) = handle {
                    s.known_state(handle)?;
                    s.saved_states.remove(&handle);
                }
                Ok(Status::Ok)
            },
        )
    }

    fn serialized_fmu_state_size(&mut self, handle: StateHandle) -> Result<usize, Status> {
        self.run_value(
            Call::SerializedFMUstateSize,
            || format!("state={handle:#x}"),
            |s| Ok(s.known_state(handle)?.len()),
        )
    }

    fn serialize_fmu_state(&mut self, handle: StateHandle, out: &mut [u8]) -> Status {
        let size = out.len();
        self.run(Call::SerializeFMUstate, || format!("state={handle:#x}, size={size}"), |s| {
            let bytes = s.known_state(handle)?;
            if bytes.len() != out.len() {
                return Err(format!(
                    "size is {} but the serialized state has {} bytes (ask fmi2SerializedFMUstateSize)",
                    out.len(),
                    bytes.len()
                ));
            }
            out.copy_from_slice(bytes);
            Ok(Status::Ok)
        })
    }

    fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: Option<StateHandle>,
    ) -> Result<StateHandle, Status> {
        self.run_value(
            Call::DeSerializeFMUstate,
            || format!("size={}, existing={existing:?}", bytes.len()),
            |s| {
                Self::parse_state(bytes).map_err(|e| e.to_string())?;
                s.store_state(bytes.to_vec(), existing)
            },
        )
    }

    fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run(
            Call::GetDirectionalDerivative,
            || format!("unknowns={unknowns:?}, knowns={knowns:?}, seed={seed:?}"),
            |s| s.directional_derivative(unknowns, knowns, seed, out),
        )
    }

    fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        self.run(
            Call::SetRealInputDerivatives,
            || format!("vr={vrs:?}, order={orders:?}, value={values:?}"),
            |s| {
                Self::check_counts(vrs.len(), values.len())?;
                Self::check_counts(vrs.len(), orders.len())?;
                let mut indices = Vec::with_capacity(vrs.len());
                for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
                    let (index, info) = Self::lookup(VariableType::Real, vr)?;
                    if info.causality != Causality::Input
                        || info.variability != Variability::Continuous
                    {
                        return Err(format!(
                            "{} is not a continuous input",
                            Self::describe(info)
                        ));
                    }
                    if order != 1 {
                        return Err(format!(
                            "derivative order {order} of {}: only order 1 is supported",
                            Self::describe(info)
                        ));
                    }
                    if !value.is_finite() {
                        return Err(format!(
                            "derivative of {} = {value} refused: values must be finite",
                            Self::describe(info)
                        ));
                    }
                    indices.push(index);
                }
                for (index, &value) in indices.into_iter().zip(values) {
                    s.model.set_input_derivative(index, value)?;
                }
                if !vrs.is_empty() {
                    s.dirty = true;
                }
                Ok(Status::Ok)
            },
        )
    }

    fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        self.run(
            Call::GetRealOutputDerivatives,
            || format!("vr={vrs:?}, order={orders:?}"),
            |s| s.output_derivatives(vrs, orders, values),
        )
    }

    fn do_step(&mut self, current_time: f64, step_size: f64, no_set_state_prior: bool) -> Status {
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
                let mut events = Events::new(s.log_enabled[LogCategory::Events as usize]);
                if let Err(why) = s.model.do_step(&s.vars, current_time, step_size, &mut events) {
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
                for message in &events.into_messages() {
                    s.log(Status::Ok, LogCategory::Events, message);
                }
                Ok(Status::Ok)
            },
        )
    }

    fn cancel_step(&mut self) -> Status {
        self.run(Call::CancelStep, String::new, |_| Ok(Status::Ok))
    }

    fn get_status(&mut self, call: Call, kind: Option<StatusKind>) -> Result<StatusValue, Status> {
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

    fn refuse(&mut self, call: Call, why: &str) -> Status {
        if self.state == FmiState::Fatal {
            return Status::Fatal;
        }
        self.fail(call, why)
    }

    fn panicked(&mut self, call: Call, message: &str) -> Status {
        let why = format!(
            "internal error (panic: {message}); the instance is now in the Error state, fmi2Reset recovers it"
        );
        self.fail(call, &why)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calling_sequence_table() {
        use Call::*;
        use FmiState as S;
        assert!(DoStep.allowed_in(S::StepComplete));
        for s in [
            S::Instantiated,
            S::InitializationMode,
            S::StepFailed,
            S::Terminated,
            S::Error,
            S::Fatal,
        ] {
            assert!(!DoStep.allowed_in(s), "{s}");
        }
        assert!(GetReal.allowed_in(S::Error) && !GetReal.allowed_in(S::Instantiated));
        assert!(SetReal.allowed_in(S::Instantiated) && !SetReal.allowed_in(S::Terminated));
        assert!(Reset.allowed_in(S::Error) && !Reset.allowed_in(S::Fatal));
        for s in FmiState::ALL {
            assert!(!CancelStep.allowed_in(s));
        }
    }
}
