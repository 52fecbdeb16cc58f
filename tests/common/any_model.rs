//! Any model of the registry through its C ABI: instances of it, a normal run
//! driven as its declaration's `[testing]` drive says, the states a test
//! starts from, and the contract every refused call must keep.

use super::declaration::{Declared, declared};
use super::{ERROR, OK, STATE_ERROR, STATE_INSTANTIATED, Sim, Status, Values};
use super::{assert_error_logged, state_code, state_code_offset};
use fmu_runtime::variables::{Causality, Variability, VariableInfo, VariableType};
use std::sync::OnceLock;

impl Declared {
    /// A new instance named `name`.
    pub fn sim(&self, name: &str) -> Sim {
        Sim::of_model(name, self.guid())
    }

    pub fn var(&self, name: &str) -> &'static VariableInfo {
        self.model
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.identifier()))
    }

    /// The first variable of `kind` for which `wanted` holds, if any.
    pub fn find(
        &self,
        kind: VariableType,
        wanted: impl Fn(&VariableInfo) -> bool,
    ) -> Option<&'static VariableInfo> {
        self.model
            .variables
            .iter()
            .find(|v| v.kind == kind && wanted(v))
    }

    /// The first variable of `kind` with `causality`.
    pub fn first(&self, kind: VariableType, causality: Causality) -> &'static VariableInfo {
        self.find(kind, |v| v.causality == causality)
            .unwrap_or_else(|| panic!("{}: no {kind:?} {causality:?}", self.identifier()))
    }

    /// The first Real input.
    pub fn input(&self) -> &'static VariableInfo {
        self.first(VariableType::Real, Causality::Input)
    }

    /// The first Real output.
    pub fn output(&self) -> &'static VariableInfo {
        self.first(VariableType::Real, Causality::Output)
    }

    /// The first fixed Real parameter.
    pub fn fixed_parameter(&self) -> &'static VariableInfo {
        self.find(VariableType::Real, |v| {
            v.causality == Causality::Parameter && v.variability == Variability::Fixed
        })
        .unwrap_or_else(|| panic!("{}: no fixed Real parameter", self.identifier()))
    }

    /// The largest value reference of `kind`, if the model declares any.
    pub fn largest_vr(&self, kind: VariableType) -> Option<u32> {
        self.model
            .variables
            .iter()
            .filter(|v| v.kind == kind)
            .map(|v| v.value_reference)
            .max()
    }

    /// The driven inputs and their values at time `t`, scaled by `scale`.
    pub fn drive_at(&self, t: f64, scale: f64) -> (Vec<u32>, Vec<f64>) {
        self.testing
            .drive
            .iter()
            .map(|d| (self.var(&d.input).value_reference, scale * d.at(t)))
            .unzip()
    }

    /// Instantiated -> StepComplete at `start`: the experiment, the driven
    /// inputs at `start` in initialization mode, the end of initialization.
    pub fn init(&self, sim: &mut Sim, start: f64, stop: Option<f64>) {
        let s = sim.setup(start, stop);
        sim.ok(s, "fmi2SetupExperiment");
        let s = sim.enter();
        sim.ok(s, "fmi2EnterInitializationMode");
        let (vrs, values) = self.drive_at(start, 1.0);
        sim.set(&vrs, &values);
        let s = sim.exit();
        sim.ok(s, "fmi2ExitInitializationMode");
    }

    /// From time `t`, for each step size: set the driven inputs (scaled by
    /// `scale`) at the current point, record every variable, step. Returns
    /// the end time and the records.
    pub fn run_scaled(
        &self,
        sim: &mut Sim,
        mut t: f64,
        steps: &[f64],
        scale: f64,
    ) -> (f64, Vec<Values>) {
        let mut rows = Vec::with_capacity(steps.len());
        for &h in steps {
            let (vrs, values) = self.drive_at(t, scale);
            sim.set(&vrs, &values);
            rows.push(sim.values());
            let s = sim.step(t, h);
            sim.ok(s, &format!("{}: fmi2DoStep({t}, {h})", self.identifier()));
            t += h;
        }
        (t, rows)
    }

    /// [`Declared::run_scaled`] with the drive as declared.
    pub fn run(&self, sim: &mut Sim, t: f64, steps: &[f64]) -> (f64, Vec<Values>) {
        self.run_scaled(sim, t, steps, 1.0)
    }

    /// The run every recovered instance must reproduce: init at 0 and 20
    /// steps of 1 ms.
    pub fn reference_run(&self) -> &'static Vec<Values> {
        static RUNS: OnceLock<Vec<OnceLock<Vec<Values>>>> = OnceLock::new();
        let runs = RUNS.get_or_init(|| super::models().iter().map(|_| OnceLock::new()).collect());
        let index = super::models()
            .iter()
            .position(|m| m.guid() == self.guid())
            .expect("a model of the registry");
        runs[index].get_or_init(|| {
            let mut sim = self.sim("reference");
            self.init(&mut sim, 0.0, None);
            self.run(&mut sim, 0.0, &[1e-3; 20]).1
        })
    }
}

/// The model of an instance.
pub fn model_of(sim: &Sim) -> &'static Declared {
    declared(&sim.guid)
}

/// Instantiated, then fmi2SetupExperiment (start 0, no stop) and fmi2EnterInitializationMode.
pub fn to_initialization_mode(sim: &mut Sim) {
    let s = sim.setup(0.0, None);
    sim.ok(s, "fmi2SetupExperiment");
    let s = sim.enter();
    sim.ok(s, "fmi2EnterInitializationMode");
}

/// StepComplete after init at 0 and three driven steps of 1 ms (t = 3 ms).
pub fn to_step_complete(sim: &mut Sim) {
    let model = model_of(sim);
    model.init(sim, 0.0, None);
    model.run(sim, 0.0, &[1e-3; 3]);
}

pub fn to_terminated(sim: &mut Sim) {
    to_step_complete(sim);
    let s = sim.terminate();
    sim.ok(s, "fmi2Terminate");
}

/// Time after three steps of 1 ms, summed as the runs and the FMU do.
pub fn t3() -> f64 {
    1e-3 + 1e-3 + 1e-3
}

/// The contract of every refused call, for an instance of `model`. `setup`
/// brings a fresh instance to the state under test; `act` makes the call. The
/// call must return fmi2Error, log why under logStatusError, change nothing
/// (the serialized state, which holds time, every variable and the hidden
/// state, differs only in the FMI state code, and every getter returns what
/// it did before), leave the instance in the Error state (fmi2DoStep is then
/// refused as illegal there), and fmi2Reset must recover it for a normal run.
pub fn check_refusal(
    model: &Declared,
    what: &str,
    call: &str,
    needle: &str,
    setup: impl FnOnce(&mut Sim),
    act: impl FnOnce(&mut Sim) -> Status,
) {
    let what = format!("{}: {what}", model.identifier());
    let mut sim = model.sim("refusal");
    setup(&mut sim);
    let code = state_code(&sim.state_bytes());
    let getters_allowed = code != STATE_INSTANTIATED;
    let values_before = getters_allowed.then(|| sim.values());
    let before = sim.state_bytes();
    sim.log.take();

    let status = act(&mut sim);
    let entries = sim.log.take();
    assert_eq!(
        status, ERROR,
        "{what}: expected fmi2Error, log {entries:#?}"
    );
    assert_error_logged(&entries, "refusal", call, needle);

    let after = sim.state_bytes();
    assert_eq!(
        state_code(&after),
        STATE_ERROR,
        "{what}: the instance is in the Error state"
    );
    let offset = state_code_offset(&after);
    assert_eq!(
        before.len(),
        after.len(),
        "{what}: the saved state changed size"
    );
    for (k, (b, a)) in before.iter().zip(&after).enumerate() {
        if k != offset {
            assert_eq!(
                b, a,
                "{what}: byte {k} of the saved state changed (time, a variable or the hidden state)"
            );
        }
    }
    if let Some(values) = values_before {
        assert_eq!(sim.values(), values, "{what}: a variable changed");
    }

    let s = sim.step(0.0, 1e-3);
    assert_eq!(s, ERROR, "{what}: fmi2DoStep in the Error state");
    assert_error_logged(
        &sim.log.take(),
        "refusal",
        "fmi2DoStep",
        "not allowed in state Error",
    );

    assert_eq!(
        sim.reset(),
        OK,
        "{what}: fmi2Reset recovers from the Error state: {:?}",
        sim.log.all()
    );
    model.init(&mut sim, 0.0, None);
    let rows = model.run(&mut sim, 0.0, &[1e-3; 20]).1;
    assert!(
        rows == *model.reference_run(),
        "{what}: the run after fmi2Reset differs from a fresh instance's"
    );
}
