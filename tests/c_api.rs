//! The FMUs through their C ABI only: the shared library cargo built, loaded
//! and called as an importer does. What FMI requires of every FMU is checked
//! for each model of the registry (`mr_suspension::models::MODELS`), driven as
//! the `[testing]` table of its declaration says; MRDamper's own behaviour
//! (its equations, its branch memory, its input derivatives) for MRDamper.
//! The rlib is linked only for constants (GUIDs, value references, the
//! variable tables) and for the independent evaluation of the damper
//! equations.

mod common;

use common::*;
use fmu_runtime::log_categories::LOG_CATEGORIES;
use fmu_runtime::variables::{Causality, Variability, VariableInfo, VariableType};
use mr_suspension::physics::mr_damper::{Branch, DamperParameters, damper_force};
use mr_suspension::physics::peak_velocity::instantaneous_peak_velocity;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr::{null, null_mut};

/// MRDamper, the model of the damper-specific tests.
fn damper() -> &'static Declared {
    declared(GUID)
}

fn branch_of(code: i32) -> Branch {
    match code {
        1 => Branch::Accelerating,
        -1 => Branch::Decelerating,
        other => panic!("branch must be +1 or -1, got {other}"),
    }
}

// ---- the legal walk ----------------------------------------------------------------

/// Instantiated -> InitializationMode -> StepComplete -> Terminated with
/// parameters and inputs set wherever FMI allows them, variable step sizes
/// that end exactly at the stop time; returns every row.
fn legal_run(sim: &mut Sim) -> Vec<Row> {
    // Instantiated: a parameter and an input.
    sim.set(&[vr::K5], &[0.6]);
    sim.set(&[vr::V], &[0.05]);
    assert_eq!(sim.setup(0.0, Some(0.01)), OK);
    assert_eq!(sim.enter(), OK);
    // InitializationMode: another input and a parameter; getters work here.
    sim.set(&[vr::I], &[1.2]);
    sim.set(&[vr::K6], &[0.1]);
    assert_eq!(
        sim.get_real(&[vr::V, vr::I, vr::K5, vr::K6]),
        (OK, vec![0.05, 1.2, 0.6, 0.1])
    );
    assert!(sim.real(vr::F).is_finite());
    assert_eq!(sim.exit(), OK, "{:?}", sim.log.all());

    let mut steps = vec![1e-3, 0.3e-3, 2.5e-3, 1e-3, 0.3e-3, 2.5e-3];
    let used: f64 = steps.iter().sum();
    steps.push(0.01 - used); // lands on the stop time
    let mut rows = Vec::new();
    let mut t = 0.0;
    let mut previous: Option<(f64, f64, f64)> = None; // (v, x, h) of the last point
    for &h in &steps {
        let v = stroke_velocity(t);
        sim.set(&[vr::V], &[v]);
        let row = sim.row();
        let (x, a) = (f64::from_bits(row[2]), f64::from_bits(row[3]));
        if let Some((v0, x0, h0)) = previous {
            // The step size of each step is the one used: a = dv/h, x by the trapezoid.
            let expected_a = (v - v0) / h0;
            assert!(
                (a - expected_a).abs() <= 1e-12 * expected_a.abs(),
                "a = {a}, expected {expected_a}"
            );
            let expected_x = x0 + 0.5 * h0 * (v0 + v);
            assert!(
                (x - expected_x).abs() <= 1e-12 * expected_x.abs().max(1e-9),
                "x = {x}, expected {expected_x}"
            );
        }
        previous = Some((v, x, h));
        rows.push(row);
        assert_eq!(
            sim.step(t, h),
            OK,
            "fmi2DoStep({t}, {h}): {:?}",
            sim.log.all()
        );
        t += h;
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t));
    }
    // At the stop time: outputs are still readable, then terminate.
    rows.push(sim.row());
    assert_eq!(sim.terminate(), OK);
    assert!(
        sim.real(vr::F).is_finite(),
        "getters work after fmi2Terminate"
    );
    rows
}

#[test]
fn legal_walk_with_variable_steps_reset_and_identical_second_run() {
    // SAFETY: both return static strings.
    let (version, platform) = unsafe {
        (
            CStr::from_ptr((fmi().fmi2GetVersion)()),
            CStr::from_ptr((fmi().fmi2GetTypesPlatform)()),
        )
    };
    assert_eq!(version.to_str(), Ok("2.0"));
    assert_eq!(platform.to_str(), Ok("default"));

    let mut sim = Sim::new();
    let first = legal_run(&mut sim);
    assert!(
        first.windows(2).all(|w| w[0] != w[1]),
        "every step changes the outputs"
    );
    assert_eq!(sim.reset(), OK);
    // After fmi2Reset the parameters are back at their start values.
    let s = sim.enter();
    assert_eq!(s, OK);
    assert_eq!(
        sim.get_real(&[vr::K5, vr::K6, vr::V, vr::I]),
        (OK, vec![0.65, 0.12, 0.0, 0.0])
    );
    assert_eq!(sim.reset(), OK);
    let second = legal_run(&mut sim);
    assert_eq!(
        first, second,
        "a run after fmi2Reset equals the first run bit for bit"
    );
    let third = legal_run(&mut Sim::named("fresh"));
    assert_eq!(first, third, "and equals a fresh instance's run");
    assert!(sim.errors().is_empty(), "{:?}", sim.errors());
}

#[test]
fn time_starts_at_the_experiment_start_time() {
    for model in models() {
        let mut sim = model.sim("instance");
        assert_eq!(sim.setup(1.5, Some(1.52)), OK);
        assert_eq!(sim.enter(), OK);
        assert_eq!(sim.exit(), OK);
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, 1.5));
        assert_eq!(
            sim.step(0.0, 1e-3),
            ERROR,
            "the first step starts at startTime"
        );
        assert_error_logged(
            &sim.log.take(),
            "instance",
            "fmi2DoStep",
            "does not continue from the last communication point 1.5",
        );
        assert_eq!(sim.reset(), OK);
        assert_eq!(sim.setup(1.5, Some(1.52)), OK);
        assert_eq!(sim.enter(), OK);
        assert_eq!(sim.exit(), OK);
        let (t, _) = model.run(&mut sim, 1.5, &[1e-2, 1e-2]);
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t));
        assert_eq!(sim.step(t, 1e-3), ERROR, "1.52 is the stop time");
        // A stop time before the start time is refused.
        check_refusal(
            model,
            "stop before start",
            "fmi2SetupExperiment",
            "stopTime 1 is before startTime 2",
            |_| {},
            |s| s.setup(2.0, Some(1.0)),
        );
        check_refusal(
            model,
            "NaN start",
            "fmi2SetupExperiment",
            "startTime must be finite",
            |_| {},
            |s| s.setup(f64::NAN, None),
        );
    }
}

// ---- direct feedthrough ------------------------------------------------------------

#[test]
fn outputs_follow_v_and_i_immediately_and_match_the_equations() {
    // The declared start values are Table 1 of the paper.
    assert_eq!(
        mr_suspension::models::mr_damper::parameters(&Variables::default()),
        DamperParameters::TABLE_1
    );
    let p = DamperParameters::TABLE_1;

    let mut sim = Sim::new();
    sim.init(None, 1.0);
    let (t, _) = sim.stroke(0.0, &[1e-3; 30]);
    let v1 = stroke_velocity(t);
    sim.set(&[vr::V], &[v1]);
    let f1 = sim.real(vr::F);

    let check = |sim: &mut Sim, v: f64, i: f64| {
        let (s, y) = sim.get_real(&[vr::F, vr::V_M, vr::F_T, vr::V_H, vr::X, vr::A, vr::V_M_RAW]);
        assert_eq!(s, OK);
        let branch = branch_of(sim.integer(vr::BRANCH));
        let expected = damper_force(&p, v, i, y[1], branch);
        assert_eq!(
            y[0].to_bits(),
            expected.force.to_bits(),
            "f = {} but eq. 1 gives {}",
            y[0],
            expected.force
        );
        assert_eq!(y[2].to_bits(), expected.transition_force.to_bits(), "f_t");
        assert_eq!(
            y[3].to_bits(),
            expected.hysteresis_velocity.to_bits(),
            "v_h"
        );
        assert_eq!(
            y[6].to_bits(),
            instantaneous_peak_velocity(y[4], v, y[5]).to_bits(),
            "v_m_raw is eq. 6 of x, v, a"
        );
        y
    };
    let y1 = check(&mut sim, v1, 1.0);
    assert_eq!(y1[0], f1);

    // v changes: f and v_m follow at once, without a step.
    let v2 = 0.5 * v1 - 0.02;
    sim.set(&[vr::V], &[v2]);
    let y2 = check(&mut sim, v2, 1.0);
    assert_ne!(y2[0], y1[0], "f depends directly on v");
    assert_ne!(y2[1], y1[1], "v_m depends directly on v");

    // i changes at fixed v: f follows, v_m does not (v_m depends on v only).
    sim.set(&[vr::I], &[0.4]);
    let y3 = check(&mut sim, v2, 0.4);
    assert_ne!(y3[0], y2[0], "f depends directly on i");
    assert_eq!(y3[1].to_bits(), y2[1].to_bits(), "v_m does not depend on i");
    assert!(y3[0].abs() < y2[0].abs(), "less current, less force");

    // Away from the transition the force has the sign of v.
    sim.set(&[vr::V], &[0.1]);
    assert!(sim.real(vr::F) > 0.0);
    sim.set(&[vr::V], &[-0.1]);
    assert!(sim.real(vr::F) < 0.0);

    // Setting v back gives back exactly the same outputs: nothing was committed.
    sim.set(&[vr::V, vr::I], &[v1, 1.0]);
    assert_eq!(check(&mut sim, v1, 1.0), y1);

    // Also in initialization mode.
    let mut init = Sim::new();
    to_initialization_mode(&mut init);
    init.set(&[vr::V, vr::I], &[0.1, 1.0]);
    let fa = check(&mut init, 0.1, 1.0)[0];
    init.set(&[vr::V], &[-0.1]);
    let fb = check(&mut init, -0.1, 1.0)[0];
    assert!(fa > 0.0 && fb < 0.0);
}

// ---- refused calls -----------------------------------------------------------------

#[test]
fn refused_illegal_call_sequences() {
    for model in models_with_real_inputs() {
        let (input, output) = (
            model.input().value_reference,
            model.output().value_reference,
        );
        let step = |s: &mut Sim| s.step(0.0, 1e-3);
        check_refusal(
            model,
            "doStep before init",
            "fmi2DoStep",
            "not allowed in state Instantiated",
            |_| {},
            step,
        );
        check_refusal(
            model,
            "doStep in init mode",
            "fmi2DoStep",
            "not allowed in state InitializationMode",
            to_initialization_mode,
            step,
        );
        check_refusal(
            model,
            "exitInit in Instantiated",
            "fmi2ExitInitializationMode",
            "not allowed in state Instantiated",
            |_| {},
            |s| s.exit(),
        );
        check_refusal(
            model,
            "enterInit twice",
            "fmi2EnterInitializationMode",
            "not allowed in state InitializationMode",
            to_initialization_mode,
            |s| s.enter(),
        );
        check_refusal(
            model,
            "setupExperiment in init mode",
            "fmi2SetupExperiment",
            "not allowed in state InitializationMode",
            to_initialization_mode,
            |s| s.setup(0.0, None),
        );
        check_refusal(
            model,
            "setupExperiment after init",
            "fmi2SetupExperiment",
            "not allowed in state StepComplete",
            to_step_complete,
            |s| s.setup(0.0, None),
        );
        check_refusal(
            model,
            "terminate in Instantiated",
            "fmi2Terminate",
            "not allowed in state Instantiated",
            |_| {},
            |s| s.terminate(),
        );
        check_refusal(
            model,
            "terminate twice",
            "fmi2Terminate",
            "not allowed in state Terminated",
            to_terminated,
            |s| s.terminate(),
        );
        check_refusal(
            model,
            "doStep after terminate",
            "fmi2DoStep",
            "not allowed in state Terminated",
            to_terminated,
            |s| s.step(t3(), 1e-3),
        );
        check_refusal(
            model,
            "setReal after terminate",
            "fmi2SetReal",
            "not allowed in state Terminated",
            to_terminated,
            |s| s.set_real(&[input], &[0.1]),
        );
        check_refusal(
            model,
            "getReal in Instantiated",
            "fmi2GetReal",
            "not allowed in state Instantiated",
            |_| {},
            |s| s.get_real(&[output]).0,
        );
        check_refusal(
            model,
            "cancelStep",
            "fmi2CancelStep",
            "not allowed in state StepComplete",
            to_step_complete,
            |s| s.cancel_step(),
        );
        check_refusal(
            model,
            "cancelStep in Instantiated",
            "fmi2CancelStep",
            "not allowed in state Instantiated",
            |_| {},
            |s| s.cancel_step(),
        );
        check_refusal(
            model,
            "getStatus in init mode",
            "fmi2GetRealStatus",
            "not allowed in state InitializationMode",
            to_initialization_mode,
            |s| s.real_status(LAST_SUCCESSFUL_TIME).0,
        );
        check_refusal(
            model,
            "input derivative after terminate",
            "fmi2SetRealInputDerivatives",
            "not allowed in state Terminated",
            to_terminated,
            |s| s.set_input_derivatives(&[input], &[1], &[1.0]),
        );
        check_refusal(
            model,
            "output derivatives in init mode",
            "fmi2GetRealOutputDerivatives",
            "not allowed in state InitializationMode",
            to_initialization_mode,
            |s| {
                // SAFETY: empty arrays.
                unsafe { (fmi().fmi2GetRealOutputDerivatives)(s.c, null(), 0, null(), null_mut()) }
            },
        );
    }
}

#[test]
fn refused_unknown_value_references() {
    let set_string = |s: &mut Sim, vrs: &[u32]| {
        let text = CString::new("text").unwrap();
        let values: Vec<*const c_char> = vrs.iter().map(|_| text.as_ptr()).collect();
        // SAFETY: arrays of the length passed.
        unsafe { (fmi().fmi2SetString)(s.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    };
    let get_string = |s: &mut Sim, vrs: &[u32]| {
        let mut values: Vec<*const c_char> = vec![null(); vrs.len()];
        // SAFETY: arrays of the length passed.
        unsafe { (fmi().fmi2GetString)(s.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    };
    for model in models_with_real_inputs() {
        let (input, output) = (
            model.input().value_reference,
            model.output().value_reference,
        );
        // One past the largest value reference of a type is none of its variables.
        let unknown = |kind| model.largest_vr(kind).map_or(0, |vr| vr + 1);
        let (integer, boolean) = (
            unknown(VariableType::Integer),
            unknown(VariableType::Boolean),
        );
        // A Real parameter whose value reference no Boolean has.
        let real_only = model
            .find(VariableType::Real, |v| {
                v.causality == Causality::Parameter
                    && model
                        .find(VariableType::Boolean, |b| {
                            b.value_reference == v.value_reference
                        })
                        .is_none()
            })
            .expect("a Real parameter")
            .value_reference;
        check_refusal(
            model,
            "getReal 999",
            "fmi2GetReal",
            "unknown value reference 999 for a Real",
            to_step_complete,
            |s| s.get_real(&[999]).0,
        );
        check_refusal(
            model,
            "getReal max",
            "fmi2GetReal",
            "unknown value reference 4294967295",
            to_step_complete,
            |s| s.get_real(&[output, u32::MAX]).0,
        );
        check_refusal(
            model,
            "setReal 999",
            "fmi2SetReal",
            "unknown value reference 999",
            to_step_complete,
            |s| s.set_real(&[999], &[0.0]),
        );
        check_refusal(
            model,
            "setReal 999 in Instantiated",
            "fmi2SetReal",
            "unknown value reference 999",
            |_| {},
            |s| s.set_real(&[999], &[0.0]),
        );
        // A valid first element is not applied when a later one is refused.
        check_refusal(
            model,
            "setReal an input and 999",
            "fmi2SetReal",
            "unknown value reference 999",
            to_step_complete,
            |s| s.set_real(&[input, 999], &[0.2, 0.0]),
        );
        check_refusal(
            model,
            "getInteger unknown",
            "fmi2GetInteger",
            &format!("unknown value reference {integer} for a Integer"),
            to_step_complete,
            |s| s.get_integer(&[integer]).0,
        );
        check_refusal(
            model,
            "setInteger unknown",
            "fmi2SetInteger",
            &format!("unknown value reference {integer}"),
            to_step_complete,
            |s| s.set_integer(&[integer], &[1]),
        );
        check_refusal(
            model,
            "getBoolean unknown",
            "fmi2GetBoolean",
            &format!("unknown value reference {boolean} for a Boolean"),
            to_step_complete,
            |s| s.get_boolean(&[boolean]).0,
        );
        check_refusal(
            model,
            "setBoolean unknown",
            "fmi2SetBoolean",
            &format!("unknown value reference {boolean}"),
            |_| {},
            |s| s.set_boolean(&[boolean], &[true]),
        );
        // A Real's value reference is not a Boolean's.
        check_refusal(
            model,
            "getBoolean of a Real parameter",
            "fmi2GetBoolean",
            &format!("unknown value reference {real_only}"),
            to_step_complete,
            |s| s.get_boolean(&[real_only]).0,
        );
        for vrs in [[0u32], [1], [999]] {
            check_refusal(
                model,
                "getString",
                "fmi2GetString",
                "this FMU has no String variables",
                to_step_complete,
                |s| get_string(s, &vrs),
            );
            check_refusal(
                model,
                "setString",
                "fmi2SetString",
                "this FMU has no String variables",
                |_| {},
                |s| set_string(s, &vrs),
            );
        }
    }
}

/// How the runtime names what a variable is when it refuses to set it.
fn role(v: &VariableInfo) -> &'static str {
    match (v.causality, v.variability) {
        (Causality::Output, _) => "an output",
        (Causality::Local, _) => "a calculated value",
        (Causality::Parameter, Variability::Fixed) => "a fixed parameter",
        (causality, _) => panic!("{}: no refusal for a {causality:?}", v.name),
    }
}

fn described(v: &VariableInfo) -> String {
    format!(
        "variable {} (valueReference {}) is {}",
        v.name,
        v.value_reference,
        role(v)
    )
}

#[test]
fn refused_writes_to_outputs_locals_and_fixed_parameters() {
    for model in models_with_real_inputs() {
        let (input, output) = (model.input(), model.output());
        let parameter = model.fixed_parameter();
        // A value inside the parameter's range: only the state refuses it.
        let x = 1000.0f64.clamp(parameter.min, parameter.max);
        let f = output.value_reference;
        check_refusal(
            model,
            "set an output",
            "fmi2SetReal",
            &format!(
                "{} and may not be set in state StepComplete",
                described(output)
            ),
            to_step_complete,
            |s| s.set_real(&[f], &[1.0]),
        );
        check_refusal(
            model,
            "set an output in Instantiated",
            "fmi2SetReal",
            "is an output and may not be set in state Instantiated",
            |_| {},
            |s| s.set_real(&[f], &[1.0]),
        );
        check_refusal(
            model,
            "set an output in init mode",
            "fmi2SetReal",
            "is an output",
            to_initialization_mode,
            |s| s.set_real(&[f], &[1.0]),
        );
        if let Some(local) = model.find(VariableType::Real, |v| v.causality == Causality::Local) {
            let x = local.value_reference;
            check_refusal(
                model,
                "set a local",
                "fmi2SetReal",
                &described(local),
                to_step_complete,
                |s| s.set_real(&[x], &[0.0]),
            );
            check_refusal(
                model,
                "set a local in init mode",
                "fmi2SetReal",
                &described(local),
                to_initialization_mode,
                |s| s.set_real(&[x], &[0.0]),
            );
        }
        if let Some(calculated) = model.find(VariableType::Integer, |v| {
            matches!(v.causality, Causality::Local | Causality::Output)
        }) {
            let branch = calculated.value_reference;
            check_refusal(
                model,
                "set a calculated Integer",
                "fmi2SetInteger",
                &described(calculated),
                to_step_complete,
                |s| s.set_integer(&[branch], &[-1]),
            );
        }
        let a0 = parameter.value_reference;
        check_refusal(
            model,
            "set a fixed parameter after init",
            "fmi2SetReal",
            &format!(
                "{} and may not be set in state StepComplete",
                described(parameter)
            ),
            to_step_complete,
            |s| s.set_real(&[a0], &[x]),
        );
        check_refusal(
            model,
            "set a fixed parameter after terminate",
            "fmi2SetReal",
            "not allowed in state Terminated",
            to_terminated,
            |s| s.set_real(&[a0], &[x]),
        );
        if let Some(flag) = model.find(VariableType::Boolean, |v| {
            v.causality == Causality::Parameter && v.variability == Variability::Fixed
        }) {
            let hysteresis = flag.value_reference;
            check_refusal(
                model,
                "set a fixed Boolean parameter after init",
                "fmi2SetBoolean",
                &described(flag),
                to_step_complete,
                |s| s.set_boolean(&[hysteresis], &[false]),
            );
        }
        let v = input.value_reference;
        check_refusal(
            model,
            "set an input and a fixed parameter after init",
            "fmi2SetReal",
            "is a fixed parameter",
            to_step_complete,
            |s| s.set_real(&[v, a0], &[0.3, x]),
        );
    }

    // Where FMI allows it, the same writes are accepted.
    let mut sim = Sim::new();
    sim.set(&[vr::A0, vr::V], &[1200.0, 0.01]);
    assert_eq!(sim.set_boolean(&[vr::HYSTERESIS], &[false]), OK);
    to_initialization_mode(&mut sim);
    sim.set(&[vr::A0, vr::I], &[1100.0, 0.5]);
    assert_eq!(
        sim.get_real(&[vr::A0, vr::V, vr::I]),
        (OK, vec![1100.0, 0.01, 0.5])
    );
    assert_eq!(sim.get_boolean(&[vr::HYSTERESIS]), (OK, vec![false]));
    assert_eq!(sim.exit(), OK);
    sim.set(&[vr::V, vr::I], &[0.02, 0.7]);
    assert_eq!(
        sim.get_real(&[vr::V, vr::I, vr::A0]),
        (OK, vec![0.02, 0.7, 1100.0])
    );
}

#[test]
fn refused_non_finite_and_out_of_range_values() {
    for model in models_with_real_inputs() {
        let v = model.input().value_reference;
        // The last Real input (MRDamper: i).
        let i = model
            .model
            .variables
            .iter()
            .rfind(|x| x.kind == VariableType::Real && x.causality == Causality::Input)
            .expect("a Real input")
            .value_reference;
        let a0 = model.fixed_parameter().value_reference;
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            check_refusal(
                model,
                "input non-finite",
                "fmi2SetReal",
                "values must be finite",
                to_step_complete,
                |s| s.set_real(&[v], &[x]),
            );
            check_refusal(
                model,
                "input non-finite in Instantiated",
                "fmi2SetReal",
                "values must be finite",
                |_| {},
                |s| s.set_real(&[v], &[x]),
            );
            check_refusal(
                model,
                "last input non-finite",
                "fmi2SetReal",
                "values must be finite",
                to_initialization_mode,
                |s| s.set_real(&[i], &[x]),
            );
            check_refusal(
                model,
                "parameter non-finite",
                "fmi2SetReal",
                "values must be finite",
                |_| {},
                |s| s.set_real(&[a0], &[x]),
            );
        }
    }
    let damper = damper();
    for i in [2.0000001, 2.5, -0.1, -1e-300] {
        check_refusal(
            damper,
            "i out of range",
            "fmi2SetReal",
            "outside its range [0, 2] A",
            to_step_complete,
            |s| s.set_real(&[vr::I], &[i]),
        );
    }
    check_refusal(
        damper,
        "i out of range in init mode",
        "fmi2SetReal",
        "variable i (valueReference 2) = 3 refused: outside its range [0, 2] A",
        to_initialization_mode,
        |s| s.set_real(&[vr::I], &[3.0]),
    );
    check_refusal(
        damper,
        "a0 negative",
        "fmi2SetReal",
        "outside its range [0, inf] s/m",
        |_| {},
        |s| s.set_real(&[vr::A0], &[-1.0]),
    );
    check_refusal(
        damper,
        "f_c negative",
        "fmi2SetReal",
        "outside its range [0, inf] Hz",
        |_| {},
        |s| s.set_real(&[vr::F_C], &[-0.5]),
    );
    check_refusal(
        damper,
        "deadband negative",
        "fmi2SetReal",
        "outside its range",
        |_| {},
        |s| s.set_real(&[vr::BRANCH_DEADBAND], &[-1e-4]),
    );

    // The bounds themselves are inside the range.
    let mut sim = Sim::new();
    sim.init(None, 0.0);
    sim.set(&[vr::I], &[2.0]);
    assert!(sim.real(vr::F).is_finite());
    sim.set(&[vr::I], &[0.0]);
    assert!(sim.real(vr::F).is_finite());
    assert!(sim.errors().is_empty());
}

#[test]
fn a_non_finite_result_is_an_error_and_reset_recovers() {
    // v is unbounded, but f_t grows like exp(a1 v_m): at 1e6 m/s it overflows.
    let mut sim = Sim::new();
    sim.init(None, 1.0);
    sim.set(&[vr::V], &[1e6]);
    assert_eq!(sim.get_real(&[vr::F]).0, ERROR);
    assert_error_logged(
        &sim.log.take(),
        "damper",
        "fmi2GetReal",
        "the model computed a non-finite",
    );
    assert_eq!(state_code(&sim.state_bytes()), STATE_ERROR);
    assert_eq!(sim.reset(), OK);
    sim.init(None, 1.0);
    assert!(sim.stroke(0.0, &[1e-3; 20]).1 == *reference_rows());
}

#[test]
fn refused_null_arrays_and_accepted_empty_ones() {
    let f = fmi();
    for model in models_with_real_inputs() {
        let one = [model.input().value_reference];
        let integer = [first_vr(model, VariableType::Integer)];
        let boolean = [first_vr(model, VariableType::Boolean)];
        let value = [0.1];
        let int_value = [1];
        // SAFETY (all closures below): the FMU must refuse NULL arrays with n > 0
        // before reading them; every non-NULL pointer is valid.
        check_refusal(
            model,
            "setReal vr NULL",
            "fmi2SetReal",
            "vrs is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2SetReal)(s.c, null(), 1, value.as_ptr()) },
        );
        check_refusal(
            model,
            "setReal value NULL",
            "fmi2SetReal",
            "values is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2SetReal)(s.c, one.as_ptr(), 1, null()) },
        );
        check_refusal(
            model,
            "setReal value NULL in Instantiated",
            "fmi2SetReal",
            "values is NULL",
            |_| {},
            |s| unsafe { (f.fmi2SetReal)(s.c, one.as_ptr(), 1, null()) },
        );
        check_refusal(
            model,
            "getReal vr NULL",
            "fmi2GetReal",
            "vrs is NULL",
            to_step_complete,
            |s| {
                let mut out = [0.0];
                unsafe { (f.fmi2GetReal)(s.c, null(), 1, out.as_mut_ptr()) }
            },
        );
        check_refusal(
            model,
            "getReal value NULL",
            "fmi2GetReal",
            "values is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetReal)(s.c, one.as_ptr(), 1, null_mut()) },
        );
        check_refusal(
            model,
            "getInteger value NULL",
            "fmi2GetInteger",
            "values is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetInteger)(s.c, integer.as_ptr(), 1, null_mut()) },
        );
        check_refusal(
            model,
            "setInteger vr NULL",
            "fmi2SetInteger",
            "vrs is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2SetInteger)(s.c, null(), 1, int_value.as_ptr()) },
        );
        check_refusal(
            model,
            "getBoolean value NULL",
            "fmi2GetBoolean",
            "values is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetBoolean)(s.c, boolean.as_ptr(), 1, null_mut()) },
        );
        check_refusal(
            model,
            "setBoolean value NULL",
            "fmi2SetBoolean",
            "values is NULL",
            |_| {},
            |s| unsafe { (f.fmi2SetBoolean)(s.c, boolean.as_ptr(), 1, null()) },
        );
        check_refusal(
            model,
            "getString value NULL",
            "fmi2GetString",
            "is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetString)(s.c, one.as_ptr(), 1, null_mut()) },
        );
        check_refusal(
            model,
            "setString vr NULL",
            "fmi2SetString",
            "is NULL",
            to_step_complete,
            |s| {
                let text = c"x".as_ptr();
                unsafe { (f.fmi2SetString)(s.c, null(), 1, &text) }
            },
        );
        check_refusal(
            model,
            "setDebugLogging categories NULL",
            "fmi2SetDebugLogging",
            "categories is NULL with nCategories > 0",
            to_step_complete,
            |s| unsafe { (f.fmi2SetDebugLogging)(s.c, 1, 2, null()) },
        );
        check_refusal(
            model,
            "setDebugLogging a category NULL",
            "fmi2SetDebugLogging",
            "a category is NULL",
            |_| {},
            |s| {
                let categories = [c"logCalls".as_ptr(), null()];
                unsafe { (f.fmi2SetDebugLogging)(s.c, 1, 2, categories.as_ptr()) }
            },
        );
        check_refusal(
            model,
            "input derivative order NULL",
            "fmi2SetRealInputDerivatives",
            "orders is NULL",
            to_step_complete,
            |s| unsafe {
                (f.fmi2SetRealInputDerivatives)(s.c, one.as_ptr(), 1, null(), value.as_ptr())
            },
        );
        check_refusal(
            model,
            "getFMUstate NULL",
            "fmi2GetFMUstate",
            "FMUstate is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetFMUstate)(s.c, null_mut()) },
        );
        check_refusal(
            model,
            "setFMUstate NULL",
            "fmi2SetFMUstate",
            "FMUstate is NULL",
            to_step_complete,
            |s| s.set_state(null_mut()),
        );
        check_refusal(
            model,
            "state size NULL",
            "fmi2SerializedFMUstateSize",
            "size is NULL",
            to_step_complete,
            |s| {
                let state = s.save();
                unsafe { (f.fmi2SerializedFMUstateSize)(s.c, state, null_mut()) }
            },
        );
        check_refusal(
            model,
            "serialize into NULL",
            "fmi2SerializeFMUstate",
            "is NULL",
            to_step_complete,
            |s| {
                let state = s.save();
                unsafe { (f.fmi2SerializeFMUstate)(s.c, state, null_mut(), 100) }
            },
        );
        check_refusal(
            model,
            "deserialize NULL bytes",
            "fmi2DeSerializeFMUstate",
            "bytes is NULL",
            to_step_complete,
            |s| {
                let mut state = null_mut();
                unsafe { (f.fmi2DeSerializeFMUstate)(s.c, null(), 100, &mut state) }
            },
        );
        check_refusal(
            model,
            "deserialize to NULL",
            "fmi2DeSerializeFMUstate",
            "FMUstate is NULL",
            to_step_complete,
            |s| {
                let bytes = s.state_bytes();
                unsafe {
                    (f.fmi2DeSerializeFMUstate)(
                        s.c,
                        bytes.as_ptr() as *const c_char,
                        bytes.len(),
                        null_mut(),
                    )
                }
            },
        );
        check_refusal(
            model,
            "status value NULL",
            "fmi2GetRealStatus",
            "value is NULL",
            to_step_complete,
            |s| unsafe { (f.fmi2GetRealStatus)(s.c, LAST_SUCCESSFUL_TIME, null_mut()) },
        );
        check_refusal(
            model,
            "misaligned values",
            "fmi2SetReal",
            "misaligned",
            to_step_complete,
            |s| {
                let storage = [0.0f64; 3];
                let misaligned = (storage.as_ptr() as *const u8).wrapping_add(1) as *const f64;
                unsafe { (f.fmi2SetReal)(s.c, one.as_ptr(), 1, misaligned) }
            },
        );

        // nvr = 0 with NULL arrays is a legal no-op for every array function.
        let mut sim = model.sim("instance");
        // SAFETY: empty arrays are never read.
        unsafe {
            assert_eq!((f.fmi2SetReal)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetInteger)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetBoolean)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetString)(sim.c, null(), 0, null()), OK);
            assert_eq!(
                (f.fmi2SetRealInputDerivatives)(sim.c, null(), 0, null(), null()),
                OK
            );
            assert_eq!((f.fmi2SetDebugLogging)(sim.c, 0, 0, null()), OK);
        }
        to_step_complete(&mut sim);
        let values = sim.values();
        let before = sim.state_bytes();
        // SAFETY: empty arrays are never read or written.
        unsafe {
            assert_eq!((f.fmi2GetReal)(sim.c, null(), 0, null_mut()), OK);
            assert_eq!((f.fmi2GetInteger)(sim.c, null(), 0, null_mut()), OK);
            assert_eq!((f.fmi2GetBoolean)(sim.c, null(), 0, null_mut()), OK);
            assert_eq!((f.fmi2GetString)(sim.c, null(), 0, null_mut()), OK);
            assert_eq!((f.fmi2SetReal)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetInteger)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetBoolean)(sim.c, null(), 0, null()), OK);
            assert_eq!((f.fmi2SetString)(sim.c, null(), 0, null()), OK);
            assert_eq!(
                (f.fmi2SetRealInputDerivatives)(sim.c, null(), 0, null(), null()),
                OK
            );
            assert_eq!(
                (f.fmi2GetRealOutputDerivatives)(sim.c, null(), 0, null(), null_mut()),
                OK
            );
            assert_eq!(
                (f.fmi2GetDirectionalDerivative)(sim.c, null(), 0, null(), 0, null(), null_mut()),
                OK
            );
        }
        assert_eq!(sim.values(), values);
        let after = sim.state_bytes();
        assert_eq!(
            state_code(&after),
            STATE_STEP_COMPLETE,
            "empty calls leave the instance stepping"
        );
        assert_eq!(
            before, after,
            "nothing changed, not even the need to recalculate"
        );
        assert_eq!(sim.step(t3(), 1e-3), OK);
        assert!(sim.errors().is_empty(), "{:?}", sim.errors());
    }
}

#[test]
fn refused_bad_steps() {
    for model in models() {
        check_refusal(
            model,
            "wrong communication point",
            "fmi2DoStep",
            "does not continue from the last communication point",
            to_step_complete,
            |s| s.step(0.0, 1e-3),
        );
        check_refusal(
            model,
            "communication point ahead",
            "fmi2DoStep",
            "does not continue",
            to_step_complete,
            |s| s.step(t3() + 1e-6, 1e-3),
        );
        check_refusal(
            model,
            "communication point behind",
            "fmi2DoStep",
            "does not continue",
            to_step_complete,
            |s| s.step(t3() - 1e-6, 1e-3),
        );
        check_refusal(
            model,
            "NaN communication point",
            "fmi2DoStep",
            "currentCommunicationPoint must be finite",
            to_step_complete,
            |s| s.step(f64::NAN, 1e-3),
        );
        for h in [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            check_refusal(
                model,
                "bad step size",
                "fmi2DoStep",
                "communicationStepSize must be finite and > 0",
                to_step_complete,
                |s| s.step(t3(), h),
            );
        }
        let with_stop = |s: &mut Sim| {
            model.init(s, 0.0, Some(0.004));
            model.run(s, 0.0, &[1e-3; 3]);
        };
        check_refusal(
            model,
            "past the stop time",
            "fmi2DoStep",
            "would pass the stop time 0.004",
            with_stop,
            |s| s.step(t3(), 2e-3),
        );
        check_refusal(
            model,
            "one step past the stop time",
            "fmi2DoStep",
            "would pass the stop time",
            |s| model.init(s, 0.0, Some(0.01)),
            |s| s.step(0.0, 0.02),
        );

        // A master's rounding of the communication point is tolerated, and a
        // step may end exactly at the stop time; none after it.
        let mut sim = model.sim("instance");
        model.init(&mut sim, 0.0, Some(0.004));
        model.run(&mut sim, 0.0, &[1e-3; 3]);
        assert_eq!(
            sim.step(t3() * (1.0 + 1e-12), 1e-3),
            OK,
            "{:?}",
            sim.errors()
        );
        assert_eq!(sim.step(0.004, 1e-6), ERROR, "no step after the stop time");
    }
}

#[test]
fn refused_bad_parameters_at_exit_initialization() {
    let with = |vr: u32, x: f64| {
        move |s: &mut Sim| {
            s.set(&[vr], &[x]);
            to_initialization_mode(s);
        }
    };
    check_refusal(
        damper(),
        "f_c = 0",
        "fmi2ExitInitializationMode",
        "f_c = 0 Hz",
        with(vr::F_C, 0.0),
        |s| s.exit(),
    );
    check_refusal(
        damper(),
        "a0 = 0",
        "fmi2ExitInitializationMode",
        "a0 = 0 s/m",
        with(vr::A0, 0.0),
        |s| s.exit(),
    );
    check_refusal(
        damper(),
        "f_c = 0 set in init mode",
        "fmi2ExitInitializationMode",
        "f_c = 0 Hz",
        |s| {
            to_initialization_mode(s);
            s.set(&[vr::F_C], &[0.0]);
        },
        |s| s.exit(),
    );
    // Without the filter f_c is unused, so 0 is accepted.
    let mut sim = Sim::new();
    sim.set(&[vr::F_C], &[0.0]);
    assert_eq!(sim.set_boolean(&[vr::FILTER], &[false]), OK);
    sim.init(None, 1.0);
    sim.stroke(0.0, &[1e-3; 5]);
    assert!(sim.errors().is_empty());
}

/// The value reference of the first variable of `kind` (any one if the model
/// has none: the NULL array is refused before the reference is looked up).
fn first_vr(model: &Declared, kind: VariableType) -> u32 {
    model.find(kind, |_| true).map_or(1, |v| v.value_reference)
}

#[test]
fn refused_unknown_status_kinds_and_unsupported_queries() {
    for model in models_with_real_inputs() {
        for kind in [-1, 4, 99, c_int::MAX] {
            check_refusal(
                model,
                "real status",
                "fmi2GetRealStatus",
                "unknown fmi2StatusKind",
                to_step_complete,
                |s| s.real_status(kind).0,
            );
            check_refusal(
                model,
                "status",
                "fmi2GetStatus",
                "unknown fmi2StatusKind",
                to_step_complete,
                |s| s.status(kind).0,
            );
            check_refusal(
                model,
                "boolean status",
                "fmi2GetBooleanStatus",
                "unknown fmi2StatusKind",
                to_terminated,
                |s| s.boolean_status(kind).0,
            );
            check_refusal(
                model,
                "integer status",
                "fmi2GetIntegerStatus",
                "unknown fmi2StatusKind",
                to_step_complete,
                |s| s.integer_status(kind).0,
            );
            check_refusal(
                model,
                "string status",
                "fmi2GetStringStatus",
                "unknown fmi2StatusKind",
                to_step_complete,
                |s| s.string_status(kind).0,
            );
        }
        let v = model.input().value_reference;
        let f = model.output().value_reference;
        let a0 = model.fixed_parameter().value_reference;
        for (what, needle, unknown, known, seed) in [
            ("of an input", "is not an output", v, v, 1.0),
            ("with respect to a parameter", "is not an input", f, a0, 1.0),
            ("with a NaN seed", "seeds must be finite", f, v, f64::NAN),
        ] {
            check_refusal(
                model,
                &format!("directional derivative {what}"),
                "fmi2GetDirectionalDerivative",
                needle,
                to_step_complete,
                |s| s.directional_derivative(&[unknown], &[known], &[seed]).0,
            );
        }
        let max_order = model.model.info.capabilities.max_output_derivative_order;
        for (what, needle, output, order) in [
            (
                "second output derivative",
                format!("maxOutputDerivativeOrder is {max_order}"),
                f,
                max_order as i32 + 1,
            ),
            (
                "output derivative of an input",
                "is not an output".to_string(),
                v,
                1,
            ),
        ] {
            check_refusal(
                model,
                what,
                "fmi2GetRealOutputDerivatives",
                &needle,
                to_step_complete,
                |s| s.output_derivatives(&[output], &[order]).0,
            );
        }
        check_refusal(
            model,
            "serialize with a wrong size",
            "fmi2SerializeFMUstate",
            "ask fmi2SerializedFMUstateSize",
            to_step_complete,
            |s| {
                let state = s.save();
                let mut buffer = vec![0u8; 8];
                // SAFETY: a buffer of the size passed.
                unsafe {
                    (fmi().fmi2SerializeFMUstate)(
                        s.c,
                        state,
                        buffer.as_mut_ptr() as *mut c_char,
                        buffer.len(),
                    )
                }
            },
        );
    }
}

// ---- instantiation ---------------------------------------------------------------------

fn refused_instantiation(options: Options, edit: impl FnOnce(&mut Callbacks)) -> Vec<LogEntry> {
    match Sim::instantiate(options, edit) {
        Ok(_) => panic!("fmi2Instantiate must return NULL"),
        Err(log) => log,
    }
}

fn assert_instantiate_error(log: &[LogEntry], instance: &str, needle: &str) {
    assert_error_logged(log, instance, "fmi2Instantiate", needle);
}

#[test]
fn instantiate_refuses_what_it_cannot_serve_and_accepts_file_uris() {
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    let log = refused_instantiation(
        Options {
            guid: Some(wrong),
            ..Options::default()
        },
        |_| {},
    );
    assert_instantiate_error(
        &log,
        "instance",
        &format!("GUID {wrong} matches none of this binary's FMUs"),
    );
    for model in models() {
        assert!(
            log[0].message.contains(model.guid()),
            "the message lists the GUIDs this binary serves: {log:?}"
        );
    }
    let log = refused_instantiation(
        Options {
            guid: None,
            ..Options::default()
        },
        |_| {},
    );
    assert_instantiate_error(&log, "instance", "fmuGUID is NULL");

    for model in models() {
        let options = || Options {
            guid: Some(model.guid()),
            ..Options::default()
        };
        let as_model_exchange = Options {
            fmu_type: MODEL_EXCHANGE,
            ..options()
        };
        if model.model.info.model_exchange.is_some() {
            let sim = Sim::instantiate(as_model_exchange, |_| {});
            assert!(
                sim.is_ok(),
                "{} declares Model Exchange",
                model.identifier()
            );
        } else {
            let log = refused_instantiation(as_model_exchange, |_| {});
            assert_instantiate_error(
                &log,
                "instance",
                "fmuType 0 requested, but this FMU implements only Co-Simulation",
            );
        }
        let log = refused_instantiation(
            Options {
                fmu_type: 7,
                ..options()
            },
            |_| {},
        );
        assert_instantiate_error(&log, "instance", "fmuType 7");
        let log = refused_instantiation(
            Options {
                name: None,
                ..options()
            },
            |_| {},
        );
        assert_instantiate_error(&log, "", "instanceName is NULL");
        let log = refused_instantiation(options(), |c| c.allocate_memory = None);
        assert_instantiate_error(
            &log,
            "instance",
            "allocateMemory and freeMemory must not be NULL",
        );
        let log = refused_instantiation(options(), |c| c.free_memory = None);
        assert_instantiate_error(
            &log,
            "instance",
            "allocateMemory and freeMemory must not be NULL",
        );
        // Without a logger there is nobody to tell.
        let log = refused_instantiation(options(), |c| c.logger = None);
        assert!(log.is_empty());

        // NULL callbacks struct, and one that is misaligned.
        let guid = CString::new(model.guid()).unwrap();
        // SAFETY: the FMU must refuse these pointers without reading through them.
        let c = unsafe {
            (fmi().fmi2Instantiate)(
                c"x".as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                null(),
                null(),
                0,
                0,
            )
        };
        assert!(c.is_null());
        let storage = [0u64; 8];
        let misaligned = (storage.as_ptr() as *const u8).wrapping_add(1) as *const _;
        // SAFETY: as above.
        let c = unsafe {
            (fmi().fmi2Instantiate)(
                c"x".as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                null(),
                misaligned,
                0,
                0,
            )
        };
        assert!(c.is_null());

        // Resource locations in every file-URI form, and none: accepted silently.
        for resources in [
            Some("file:///tmp/a%20b/res"),
            Some("file:/tmp/a b/res"),
            Some("file://localhost/tmp/x"),
            Some("file:///tmp/100%25/r"),
            None,
        ] {
            let mut sim = Sim::instantiate(
                Options {
                    resources,
                    ..options()
                },
                |_| {},
            )
            .unwrap_or_else(|log| panic!("{resources:?} refused: {log:?}"));
            assert!(
                sim.log.all().is_empty(),
                "{resources:?}: {:?}",
                sim.log.all()
            );
            model.init(&mut sim, 0.0, Some(0.01));
            model.run(&mut sim, 0.0, &[1e-3; 5]);
        }
        // A location that is not a local file URI is not needed: a warning, and the instance works.
        for resources in [
            "http://example.org/res",
            "file://otherhost/x",
            "relative/path",
        ] {
            let mut sim = Sim::instantiate(
                Options {
                    resources: Some(resources),
                    ..options()
                },
                |_| {},
            )
            .expect("instantiated");
            let log = sim.log.take();
            assert!(
                log.iter().any(|e| e.status == WARNING
                    && e.category == "logStatusWarning"
                    && e.message.contains("is not a file URI")),
                "{resources}: {log:?}"
            );
            model.init(&mut sim, 0.0, None);
            model.run(&mut sim, 0.0, &[1e-3; 2]);
        }
    }
}

#[test]
fn null_and_foreign_instances_are_refused_by_every_function() {
    every_function_refuses(null_mut(), "NULL");
    // Not an instance at all: aligned, zeroed memory the FMU never handed out.
    let mut foreign = [0u64; 16];
    let c = foreign.as_mut_ptr() as Component;
    every_function_refuses(c, "a foreign pointer");
    // SAFETY: the FMU must recognise that this is not one of its instances.
    unsafe { (fmi().fmi2FreeInstance)(c) };
    assert_eq!(
        foreign, [0u64; 16],
        "nothing was written through the foreign pointer"
    );
    // SAFETY: freeing NULL is a no-op by FMI 2.0.
    unsafe { (fmi().fmi2FreeInstance)(null_mut()) };
}

fn every_function_refuses(n: Component, what: &str) {
    let f = fmi();
    let (vrs, reals, ints) = ([vr::V], [0.0f64], [0 as c_int]);
    let (mut real_out, mut int_out, mut str_out) = ([0.0f64], [0 as c_int], [null::<c_char>()]);
    let mut state: *mut c_void = null_mut();
    let mut size = 0usize;
    let mut bytes = [0u8; 16];
    let text = [c"x".as_ptr()];
    let mut status_out = 0;
    // SAFETY: the FMU must refuse the pointer before touching anything else.
    let statuses: Vec<(&str, Status)> = unsafe {
        vec![
            (
                "fmi2SetDebugLogging",
                (f.fmi2SetDebugLogging)(n, 1, 0, null()),
            ),
            (
                "fmi2SetupExperiment",
                (f.fmi2SetupExperiment)(n, 0, 0.0, 0.0, 0, 0.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (f.fmi2EnterInitializationMode)(n),
            ),
            (
                "fmi2ExitInitializationMode",
                (f.fmi2ExitInitializationMode)(n),
            ),
            ("fmi2Terminate", (f.fmi2Terminate)(n)),
            ("fmi2Reset", (f.fmi2Reset)(n)),
            (
                "fmi2GetReal",
                (f.fmi2GetReal)(n, vrs.as_ptr(), 1, real_out.as_mut_ptr()),
            ),
            (
                "fmi2GetInteger",
                (f.fmi2GetInteger)(n, vrs.as_ptr(), 1, int_out.as_mut_ptr()),
            ),
            (
                "fmi2GetBoolean",
                (f.fmi2GetBoolean)(n, vrs.as_ptr(), 1, int_out.as_mut_ptr()),
            ),
            (
                "fmi2GetString",
                (f.fmi2GetString)(n, vrs.as_ptr(), 1, str_out.as_mut_ptr()),
            ),
            (
                "fmi2SetReal",
                (f.fmi2SetReal)(n, vrs.as_ptr(), 1, reals.as_ptr()),
            ),
            (
                "fmi2SetInteger",
                (f.fmi2SetInteger)(n, vrs.as_ptr(), 1, ints.as_ptr()),
            ),
            (
                "fmi2SetBoolean",
                (f.fmi2SetBoolean)(n, vrs.as_ptr(), 1, ints.as_ptr()),
            ),
            (
                "fmi2SetString",
                (f.fmi2SetString)(n, vrs.as_ptr(), 1, text.as_ptr()),
            ),
            ("fmi2GetFMUstate", (f.fmi2GetFMUstate)(n, &mut state)),
            ("fmi2SetFMUstate", (f.fmi2SetFMUstate)(n, state)),
            ("fmi2FreeFMUstate", (f.fmi2FreeFMUstate)(n, &mut state)),
            (
                "fmi2SerializedFMUstateSize",
                (f.fmi2SerializedFMUstateSize)(n, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                (f.fmi2SerializeFMUstate)(n, state, bytes.as_mut_ptr() as *mut c_char, 16),
            ),
            (
                "fmi2DeSerializeFMUstate",
                (f.fmi2DeSerializeFMUstate)(n, bytes.as_ptr() as *const c_char, 16, &mut state),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (f.fmi2GetDirectionalDerivative)(
                    n,
                    vrs.as_ptr(),
                    1,
                    vrs.as_ptr(),
                    1,
                    reals.as_ptr(),
                    real_out.as_mut_ptr(),
                ),
            ),
            (
                "fmi2SetRealInputDerivatives",
                (f.fmi2SetRealInputDerivatives)(n, vrs.as_ptr(), 1, ints.as_ptr(), reals.as_ptr()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (f.fmi2GetRealOutputDerivatives)(
                    n,
                    vrs.as_ptr(),
                    1,
                    ints.as_ptr(),
                    real_out.as_mut_ptr(),
                ),
            ),
            ("fmi2DoStep", (f.fmi2DoStep)(n, 0.0, 1e-3, 0)),
            ("fmi2CancelStep", (f.fmi2CancelStep)(n)),
            (
                "fmi2GetStatus",
                (f.fmi2GetStatus)(n, DO_STEP_STATUS, &mut status_out),
            ),
            (
                "fmi2GetRealStatus",
                (f.fmi2GetRealStatus)(n, LAST_SUCCESSFUL_TIME, real_out.as_mut_ptr()),
            ),
            (
                "fmi2GetIntegerStatus",
                (f.fmi2GetIntegerStatus)(n, LAST_SUCCESSFUL_TIME, int_out.as_mut_ptr()),
            ),
            (
                "fmi2GetBooleanStatus",
                (f.fmi2GetBooleanStatus)(n, TERMINATED, int_out.as_mut_ptr()),
            ),
            (
                "fmi2GetStringStatus",
                (f.fmi2GetStringStatus)(n, PENDING_STATUS, str_out.as_mut_ptr()),
            ),
        ]
    };
    assert_eq!(
        statuses.len(),
        30,
        "every function that takes an instance and returns a status"
    );
    for (name, status) in statuses {
        assert_eq!(status, ERROR, "{name}({what}, ...)");
    }
    assert_eq!(
        (real_out[0], int_out[0], size, status_out),
        (0.0, 0, 0, 0),
        "nothing written"
    );
    assert!(state.is_null() && str_out[0].is_null());
}

// ---- logging -------------------------------------------------------------------------

#[test]
fn messages_with_percent_signs_arrive_intact() {
    // User text in a refusal: the GUID.
    let guid = "{%s%n%d 100%}";
    let log = refused_instantiation(
        Options {
            name: Some("inst%s%n"),
            guid: Some(guid),
            ..Options::default()
        },
        |_| {},
    );
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].format, "%s", "the message is never used as a format");
    assert_eq!(log[0].instance, "inst%s%n");
    assert!(
        log[0]
            .message
            .starts_with(&format!("fmi2Instantiate: GUID {guid} matches none")),
        "{log:?}"
    );

    for model in models() {
        // User text in a warning: an unknown log category.
        let mut sim = model.sim("100% instance");
        assert_eq!(sim.set_debug_logging(true, &["log%s%n%x"]), WARNING);
        let log = sim.log.take();
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!(
            (
                log[0].status,
                log[0].category.as_str(),
                log[0].format.as_str()
            ),
            (WARNING, "logStatusWarning", "%s")
        );
        assert_eq!(log[0].instance, "100% instance");
        assert!(
            log[0]
                .message
                .contains(r#"unknown log categories ["log%s%n%x"] ignored"#),
            "{log:?}"
        );

        // User text in a resource location.
        let sim = Sim::instantiate(
            Options {
                resources: Some("http://h/%s%n"),
                guid: Some(model.guid()),
                ..Options::default()
            },
            |_| {},
        )
        .unwrap();
        let log = sim.log.all();
        assert!(
            log.iter()
                .any(|e| e.format == "%s" && e.message.contains("\"http://h/%s%n\"")),
            "{log:?}"
        );
    }
}

#[test]
fn debug_logging_switches_categories() {
    let categories: Vec<&str> = LOG_CATEGORIES.iter().map(|(name, _)| *name).collect();
    let calls = |log: &[LogEntry]| {
        log.iter()
            .filter(|e| e.category == "logCalls")
            .cloned()
            .collect::<Vec<_>>()
    };

    for model in models_with_real_inputs() {
        // loggingOn = false: no call logging.
        let mut sim = model.sim("instance");
        to_step_complete(&mut sim);
        assert_eq!(sim.step(t3(), 1e-3), OK);
        assert!(sim.log.take().is_empty());

        // logCalls on: the next fmi2DoStep is logged with its arguments.
        assert_eq!(sim.set_debug_logging(true, &["logCalls"]), OK);
        sim.log.take();
        let t = t3() + 1e-3;
        assert_eq!(sim.step(t, 1e-3), OK);
        let log = sim.log.take();
        let logged = calls(&log);
        assert_eq!(logged.len(), 1, "{log:?}");
        assert_eq!(logged[0].status, OK);
        assert_eq!(logged[0].format, "%s");
        assert_eq!(
            logged[0].message,
            format!(
                "fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize=0.001, noSetFMUStatePriorToCurrentPoint=false)"
            )
        );
        let input = model.input().value_reference;
        sim.set(&[input], &[0.25]);
        let set = format!("fmi2SetReal(vr=[{input}], value=[0.25])");
        assert!(calls(&sim.log.take()).iter().any(|e| e.message == set));

        // An unknown category: fmi2Warning, and the known ones still apply.
        assert_eq!(
            sim.set_debug_logging(false, &["logCalls", "noSuchCategory"]),
            WARNING
        );
        let log = sim.log.take();
        assert!(
            log.iter().any(|e| e.status == WARNING
                && e.category == "logStatusWarning"
                && e.message.contains("noSuchCategory")),
            "{log:?}"
        );
        assert_eq!(sim.step(t + 1e-3, 1e-3), OK);
        assert!(
            calls(&sim.log.take()).is_empty(),
            "logCalls was switched off"
        );

        // loggingOn = false with no categories: everything optional off, errors still arrive.
        assert_eq!(sim.set_debug_logging(true, &[]), OK);
        assert_eq!(sim.set_debug_logging(false, &[]), OK);
        sim.log.take();
        assert_eq!(sim.step(t + 2e-3, 1e-3), OK);
        assert!(sim.log.take().is_empty());
        assert_eq!(sim.get_real(&[12345]).0, ERROR);
        assert_error_logged(
            &sim.log.take(),
            "instance",
            "fmi2GetReal",
            "unknown value reference 12345",
        );

        // loggingOn at instantiation turns on calls and events; every category
        // used is a declared one.
        let mut sim = Sim::instantiate(
            Options {
                logging_on: true,
                guid: Some(model.guid()),
                ..Options::default()
            },
            |_| {},
        )
        .unwrap();
        model.init(&mut sim, 0.0, None);
        model.run(&mut sim, 0.0, &[1e-3; 250]);
        let log = sim.log.take();
        assert!(
            log.iter().any(|e| e.category == "logCalls"
                && e.message.starts_with("fmi2ExitInitializationMode("))
        );
        for e in &log {
            assert!(
                categories.contains(&e.category.as_str()),
                "undeclared category {e:?}"
            );
            assert_eq!(e.format, "%s");
        }
        // logAll off leaves only errors.
        assert_eq!(sim.set_debug_logging(false, &["logAll"]), OK);
        sim.log.take();
        model.run(&mut sim, 0.25, &[1e-3; 100]);
        assert!(sim.log.take().is_empty());
    }

    // MRDamper's events: the hysteresis branch switches within a cycle.
    let mut sim = Sim::instantiate(
        Options {
            logging_on: true,
            ..Options::default()
        },
        |_| {},
    )
    .unwrap();
    sim.init(None, 1.0);
    sim.stroke(0.0, &[1e-3; 250]); // more than a cycle: the branch switches
    let log = sim.log.take();
    let events: Vec<_> = log.iter().filter(|e| e.category == "logEvents").collect();
    assert!(
        events.len() >= 2,
        "branch switches are logged under logEvents: {events:?}"
    );
    assert!(
        events
            .iter()
            .all(|e| e.status == OK && e.message.contains("hysteresis branch now"))
    );
}

// ---- FMU states ------------------------------------------------------------------------

fn steps_a() -> Vec<f64> {
    [1e-3, 0.3e-3, 2.5e-3]
        .iter()
        .copied()
        .cycle()
        .take(30)
        .collect()
}

/// Continue from t over `steps` with the inputs of the drive at 0.3 of their
/// size; the records.
fn continue_run(model: &Declared, sim: &mut Sim, t: f64, steps: &[f64]) -> (f64, Vec<Values>) {
    model.run_scaled(sim, t, steps, 0.3)
}

#[test]
fn fmu_state_restores_time_inputs_and_hidden_state_exactly() {
    for model in models() {
        let mut sim = model.sim("instance");
        model.init(&mut sim, 0.0, None);
        let (t1, _) = model.run(&mut sim, 0.0, &steps_a());
        let (inputs, inputs_t1) = model.drive_at(t1, 1.0);
        sim.set(&inputs, &inputs_t1);
        let values_t1 = sim.values();
        let state = sim.save();

        let (t2, rows_a) = continue_run(model, &mut sim, t1, &steps_a());
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t2));
        assert_ne!(sim.values(), values_t1);

        for _ in 0..2 {
            assert_eq!(sim.set_state(state), OK);
            assert_eq!(
                sim.real_status(LAST_SUCCESSFUL_TIME),
                (OK, t1),
                "time restored"
            );
            assert_eq!(
                sim.get_real(&inputs),
                (OK, inputs_t1.clone()),
                "inputs restored"
            );
            assert_eq!(
                sim.values(),
                values_t1,
                "every variable restored bit for bit"
            );
            let (t2b, rows_b) = continue_run(model, &mut sim, t1, &steps_a());
            assert_eq!(t2b, t2);
            assert!(rows_a == rows_b, "the continued run is bit-identical");
        }

        // fmi2GetFMUstate into an existing state updates it in place.
        let mut same = state;
        assert_eq!(sim.get_state(&mut same), OK);
        assert_eq!(same, state, "the handle is reused");
        assert_eq!(sim.step(t2, 1e-3), OK);
        assert_eq!(sim.set_state(state), OK);
        assert_eq!(
            sim.real_status(LAST_SUCCESSFUL_TIME),
            (OK, t2),
            "the state now holds t2"
        );

        // States work in every state but Fatal, and restore the FMI state too.
        let mut fresh = model.sim("fresh");
        let instantiated = fresh.save();
        to_step_complete(&mut fresh);
        assert_eq!(fresh.set_state(instantiated), OK);
        assert_eq!(state_code(&fresh.state_bytes()), STATE_INSTANTIATED);
        assert_eq!(
            fresh.step(0.0, 1e-3),
            ERROR,
            "back in Instantiated, stepping is illegal"
        );
    }
}

/// The branch relay remembers the velocity extreme it measures from. Saved
/// while v has turned back less than the deadband (extreme != v), a state must
/// restore that memory: the next velocity crosses the deadband only as
/// measured from the true extreme.
#[test]
fn fmu_state_restores_the_branch_memory() {
    let mut sim = Sim::new();
    sim.init(None, 1.0);
    let (mut t, _) = sim.stroke(0.0, &[1e-3; 50]); // decelerating to v = 0
    for v in [-3e-5, 3e-5] {
        sim.set(&[vr::V], &[v]);
        assert_eq!(sim.step(t, 1e-3), OK);
        t += 1e-3;
    }
    let state = sim.save();
    let bytes = sim.serialize(state).1;
    // -3e-5 is the extreme; 8e-5 is more than 1e-4 above it, not above 3e-5.
    let continuation = |sim: &mut Sim| {
        let mut branches = Vec::new();
        let mut t = t;
        for v in [8e-5, 9e-5, 1e-4] {
            sim.set(&[vr::V], &[v]);
            branches.push(sim.integer(vr::BRANCH));
            assert_eq!(sim.step(t, 1e-3), OK);
            t += 1e-3;
        }
        branches
    };
    let first = continuation(&mut sim);
    assert_eq!(
        first,
        [1, 1, 1],
        "8e-5 is beyond the deadband from the extreme -3e-5"
    );
    assert_eq!(sim.set_state(state), OK);
    assert_eq!(continuation(&mut sim), first, "restored in place");
    let mut other = Sim::named("other");
    let mut restored = null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(continuation(&mut other), first, "restored from bytes");
}

#[test]
fn serialized_state_round_trips_within_and_across_instances() {
    for model in models() {
        let mut sim = model.sim("instance");
        model.init(&mut sim, 0.0, None);
        let (t1, _) = model.run(&mut sim, 0.0, &steps_a());
        let state = sim.save();
        let (_, bytes) = sim.serialize(state);
        let (_, rows_a) = continue_run(model, &mut sim, t1, &steps_a());

        // Back into the same instance, as a new state.
        let mut copy = null_mut();
        assert_eq!(sim.deserialize(&bytes, &mut copy), OK);
        assert!(!copy.is_null() && copy != state);
        assert_eq!(
            sim.serialize(copy),
            (OK, bytes.clone()),
            "serialize(deserialize(b)) == b"
        );
        assert_eq!(sim.set_state(copy), OK);
        assert!(continue_run(model, &mut sim, t1, &steps_a()).1 == rows_a);

        // Into an existing state in place.
        let mut target = sim.save();
        let before = target;
        assert_eq!(sim.deserialize(&bytes, &mut target), OK);
        assert_eq!(target, before);
        assert_eq!(sim.set_state(target), OK);
        assert!(continue_run(model, &mut sim, t1, &steps_a()).1 == rows_a);

        // Into another instance that has only been instantiated.
        let mut other = model.sim("other");
        let mut restored = null_mut();
        assert_eq!(other.deserialize(&bytes, &mut restored), OK);
        assert_eq!(other.set_state(restored), OK);
        assert_eq!(other.real_status(LAST_SUCCESSFUL_TIME), (OK, t1));
        assert!(continue_run(model, &mut other, t1, &steps_a()).1 == rows_a);
        assert!(other.errors().is_empty() && sim.errors().is_empty());
    }
}

#[test]
fn corrupt_serialized_states_are_refused() {
    for model in models() {
        let mut sim = model.sim("instance");
        to_step_complete(&mut sim);
        let good = sim.state_bytes();
        let offset = state_code_offset(&good);

        let deserialize = |bytes: Vec<u8>| {
            move |s: &mut Sim| {
                let mut state = null_mut();
                let status = s.deserialize(&bytes, &mut state);
                assert!(state.is_null(), "no state is handed out for refused bytes");
                status
            }
        };
        let with = |k: usize, byte: u8| {
            let mut b = good.clone();
            b[k] = byte;
            b
        };
        let call = "fmi2DeSerializeFMUstate";
        check_refusal(
            model,
            "garbage",
            call,
            "not a serialized FMU state of ours",
            to_step_complete,
            deserialize(b"definitely not a state".to_vec()),
        );
        check_refusal(
            model,
            "empty",
            call,
            "truncated",
            to_step_complete,
            deserialize(Vec::new()),
        );
        check_refusal(
            model,
            "truncated",
            call,
            "truncated",
            to_step_complete,
            deserialize(good[..good.len() / 2].to_vec()),
        );
        let next_version = fmu_runtime::state::FORMAT_VERSION + 1;
        check_refusal(
            model,
            "other version",
            call,
            &format!("format version {next_version} is not supported"),
            to_step_complete,
            deserialize(with(8, next_version as u8)),
        );
        let mut other_guid = good.clone();
        let hex = 16 + 1; // first hex digit of the GUID, after "{"
        other_guid[hex] = if other_guid[hex] == b'0' { b'1' } else { b'0' };
        let foreign = String::from_utf8(other_guid[16..offset].to_vec()).unwrap();
        check_refusal(
            model,
            "other GUID",
            call,
            &format!(
                "belongs to the FMU with GUID {foreign}, not {}",
                model.guid()
            ),
            to_step_complete,
            deserialize(other_guid),
        );
        let mut trailing = good.clone();
        trailing.push(0);
        check_refusal(
            model,
            "trailing byte",
            call,
            "1 unexpected bytes",
            to_step_complete,
            deserialize(trailing),
        );
        check_refusal(
            model,
            "Fatal state code",
            call,
            "invalid FMI state",
            to_step_complete,
            deserialize(with(offset, 6)),
        );
        check_refusal(
            model,
            "unknown state code",
            call,
            "invalid FMI state",
            |_| {},
            deserialize(with(offset, 9)),
        );
        // The interface follows the state code: 0 is Model Exchange's fmi2Type.
        check_refusal(
            model,
            "Model Exchange state",
            call,
            "saved by a Model Exchange instance; this instance is Co-Simulation",
            to_step_complete,
            deserialize(with(offset + 1, 0)),
        );
        let mut nan_time = good.clone();
        nan_time[offset + 2..offset + 10].copy_from_slice(&f64::NAN.to_le_bytes());
        check_refusal(
            model,
            "NaN time",
            call,
            "non-finite Real",
            to_step_complete,
            deserialize(nan_time),
        );

        // Every truncation is refused (the instance stays in the Error state,
        // where deserializing is still allowed), and a good state then recovers it.
        let saved = sim.save();
        for n in 0..good.len() {
            let mut state = null_mut();
            assert_eq!(
                sim.deserialize(&good[..n], &mut state),
                ERROR,
                "truncation to {n} bytes accepted"
            );
            assert!(state.is_null());
        }
        assert_eq!(state_code(&sim.state_bytes()), STATE_ERROR);
        assert_eq!(
            sim.set_state(saved),
            OK,
            "fmi2SetFMUstate recovers from the Error state"
        );
        assert_eq!(sim.state_bytes(), good);
        let rows = model.run(&mut sim, t3(), &[1e-3; 5]).1;
        let mut fresh = model.sim("fresh");
        to_step_complete(&mut fresh);
        assert!(rows == model.run(&mut fresh, t3(), &[1e-3; 5]).1);
    }
}

#[test]
fn foreign_state_pointers_are_refused_and_double_free_is_fine() {
    for model in models() {
        let mut other = model.sim("other");
        to_step_complete(&mut other);
        let others_state = other.save() as usize;

        let not_created = "was not created by this instance or was freed";
        // The instance under test holds states of its own, so a foreign handle
        // could be mistaken for one of them.
        let holding_states = |s: &mut Sim| {
            to_step_complete(s);
            s.save();
            s.save();
        };
        check_refusal(
            model,
            "state of another instance",
            "fmi2SetFMUstate",
            not_created,
            holding_states,
            |s| s.set_state(others_state as *mut c_void),
        );
        check_refusal(
            model,
            "freed state",
            "fmi2SetFMUstate",
            not_created,
            holding_states,
            |s| {
                let mut state = s.save();
                let handle = state;
                assert_eq!(s.free_state(&mut state), OK);
                s.set_state(handle)
            },
        );
        check_refusal(
            model,
            "pointer to a local",
            "fmi2SetFMUstate",
            not_created,
            holding_states,
            |s| {
                let mut local = [0u64; 64];
                s.set_state(local.as_mut_ptr() as *mut c_void)
            },
        );
        check_refusal(
            model,
            "small integer",
            "fmi2SetFMUstate",
            not_created,
            |s| {
                s.save();
            },
            |s| s.set_state(0x1234 as *mut c_void),
        );
        check_refusal(
            model,
            "free a foreign state",
            "fmi2FreeFMUstate",
            not_created,
            holding_states,
            |s| {
                let mut state = others_state as *mut c_void;
                s.free_state(&mut state)
            },
        );
        check_refusal(
            model,
            "size of a foreign state",
            "fmi2SerializedFMUstateSize",
            not_created,
            holding_states,
            |s| s.serialize(others_state as *mut c_void).0,
        );
        check_refusal(
            model,
            "deserialize into a foreign state",
            "fmi2DeSerializeFMUstate",
            not_created,
            holding_states,
            |s| {
                let bytes = s.state_bytes();
                let mut state = others_state as *mut c_void;
                s.deserialize(&bytes, &mut state)
            },
        );

        // Freeing twice: the first free sets the handle to NULL, the second is a no-op.
        let mut sim = model.sim("instance");
        let mut state = sim.save();
        assert_eq!(sim.free_state(&mut state), OK);
        assert!(state.is_null());
        assert_eq!(sim.free_state(&mut state), OK);
        // SAFETY: NULL pointer to the handle: nothing to free.
        assert_eq!(unsafe { (fmi().fmi2FreeFMUstate)(sim.c, null_mut()) }, OK);
        assert!(sim.errors().is_empty());
        // The other instance's state is untouched by all of this.
        assert_eq!(other.set_state(others_state as *mut c_void), OK);
    }
}

const STATE_FILE_VAR: &str = "MR_SUSPENSION_STATE_FILE";
const CHILD_TEST: &str = "child_process_continues_a_serialized_state";

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Vec<u8> {
    (0..text.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(&text[k..k + 2], 16).unwrap())
        .collect()
}

/// Every variable as numbers: Reals as bit patterns, then Integers, then Booleans.
fn record(values: &Values) -> Vec<u64> {
    values
        .reals
        .iter()
        .copied()
        .chain(values.integers.iter().map(|&n| n as u32 as u64))
        .chain(values.booleans.iter().map(|&b| b as u64))
        .collect()
}

#[test]
fn serialized_state_restores_in_another_process() {
    for model in models() {
        let mut sim = model.sim("instance");
        model.init(&mut sim, 0.0, None);
        let (t1, _) = model.run(&mut sim, 0.0, &steps_a());
        let state = sim.save();
        let (_, bytes) = sim.serialize(state);

        // The expected continuation, recorded here: per step t, h, the
        // inputs, every variable.
        let mut lines = vec![format!("{} {} {}", model.guid(), hex(&bytes), t1.to_bits())];
        let mut t = t1;
        for h in steps_a() {
            let (vrs, inputs) = model.drive_at(t, 0.7);
            sim.set(&vrs, &inputs);
            let values = sim.values();
            let fields: Vec<String> = [t.to_bits(), h.to_bits()]
                .into_iter()
                .chain(inputs.iter().map(|x| x.to_bits()))
                .chain(record(&values))
                .map(|x| x.to_string())
                .collect();
            lines.push(fields.join(" "));
            assert_eq!(sim.step(t, h), OK);
            t += h;
        }
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        let file = dir.join(format!(
            "state-{}-{}.txt",
            std::process::id(),
            model.identifier()
        ));
        let done = file.with_extension("done");
        let _ = std::fs::remove_file(&done);
        std::fs::write(&file, lines.join("\n")).unwrap();

        let output = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                CHILD_TEST,
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(STATE_FILE_VAR, &file)
            .output()
            .expect("spawning the test executable");
        let stdout = String::from_utf8_lossy(&output.stdout);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "child failed:\n{stdout}\n{stderr}");
        assert!(
            stdout.contains(&format!("test {CHILD_TEST} ... ok")),
            "the child test did not run:\n{stdout}"
        );
        let report = std::fs::read_to_string(&done).expect("the child reports what it verified");
        assert_eq!(report, format!("verified {} steps", steps_a().len()));
        let _ = std::fs::remove_file(&file);
        let _ = std::fs::remove_file(&done);
    }
}

/// Run by `serialized_state_restores_in_another_process` in a child process.
#[test]
#[ignore = "runs only as the child of serialized_state_restores_in_another_process"]
fn child_process_continues_a_serialized_state() {
    let Some(file) = std::env::var_os(STATE_FILE_VAR) else {
        eprintln!("{STATE_FILE_VAR} is not set: nothing to do outside the parent test");
        return;
    };
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(' ').collect();
    let model = declared(head[0]);
    let bytes = unhex(head[1]);
    let t1 = f64::from_bits(head[2].parse().unwrap());

    let mut sim = model.sim("child");
    let mut state = null_mut();
    assert_eq!(
        sim.deserialize(&bytes, &mut state),
        OK,
        "{:?}",
        sim.log.all()
    );
    assert_eq!(sim.set_state(state), OK);
    assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t1));
    let inputs = model.drive_at(0.0, 1.0).0;
    let mut count = 0;
    for line in lines {
        let x: Vec<u64> = line.split(' ').map(|f| f.parse().unwrap()).collect();
        let (t, h) = (f64::from_bits(x[0]), f64::from_bits(x[1]));
        let n = inputs.len();
        let values: Vec<f64> = x[2..2 + n].iter().map(|&b| f64::from_bits(b)).collect();
        sim.set(&inputs, &values);
        assert_eq!(
            record(&sim.values())[..],
            x[2 + n..],
            "row {count} differs from the parent's"
        );
        assert_eq!(sim.step(t, h), OK);
        count += 1;
    }
    assert!(count > 0);
    std::fs::write(
        std::path::Path::new(&file).with_extension("done"),
        format!("verified {count} steps"),
    )
    .unwrap();
}

// ---- many instances ----------------------------------------------------------------------

fn solo(name: &str, k5: f64, steps: usize) -> Vec<Row> {
    let mut sim = Sim::named(name);
    sim.set(&[vr::K5], &[k5]);
    sim.init(None, 1.0);
    sim.stroke(0.0, &vec![1e-3; steps]).1
}

#[test]
fn instances_side_by_side_keep_their_own_parameters_state_and_log() {
    let mut a = Sim::named("a");
    let mut b = Sim::named("b");
    b.set(&[vr::K5], &[0.3]);
    a.init(None, 1.0);
    b.init(None, 1.0);
    let (mut rows_a, mut rows_b) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for k in 0..200 {
        let v = stroke_velocity(t);
        a.set(&[vr::V], &[v]);
        b.set(&[vr::V], &[v]);
        rows_a.push(a.row());
        rows_b.push(b.row());
        // Interleave in both orders.
        if k % 2 == 0 {
            assert_eq!((a.step(t, 1e-3), b.step(t, 1e-3)), (OK, OK));
        } else {
            assert_eq!((b.step(t, 1e-3), a.step(t, 1e-3)), (OK, OK));
        }
        t += 1e-3;
    }
    let differing = rows_a
        .iter()
        .zip(&rows_b)
        .filter(|(x, y)| row_force(x) != row_force(y))
        .count();
    assert!(
        differing > 150,
        "k5 changes the force: {differing} of 200 differ"
    );
    assert!(rows_a == solo("solo-a", 0.65, 200), "a equals its solo run");
    assert!(rows_b == solo("solo-b", 0.3, 200), "b equals its solo run");

    // An error in b is b's: logged to b's logger with b's name, a keeps stepping.
    assert_eq!(b.get_real(&[999]).0, ERROR);
    assert!(a.log.all().is_empty());
    assert_error_logged(&b.log.take(), "b", "fmi2GetReal", "999");
    assert_eq!(a.step(t, 1e-3), OK);
    assert_eq!(b.step(t, 1e-3), ERROR);
}

#[test]
fn instances_on_threads_at_once_equal_sequential_runs() {
    let k5s = [0.65, 0.3, 0.0, 1.0];
    let sequential: Vec<Vec<Row>> = k5s.iter().map(|&k5| solo("sequential", k5, 500)).collect();
    let barrier = std::sync::Barrier::new(k5s.len());
    let parallel: Vec<Vec<Row>> = std::thread::scope(|scope| {
        let handles: Vec<_> = k5s
            .iter()
            .map(|&k5| {
                let barrier = &barrier;
                scope.spawn(move || {
                    let mut sim = Sim::named("threaded");
                    sim.set(&[vr::K5], &[k5]);
                    sim.init(None, 1.0);
                    barrier.wait();
                    sim.stroke(0.0, &[1e-3; 500]).1
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, (p, s)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p == s, "thread {k} differs from its sequential run");
    }
    assert!(sequential[0] != sequential[1]);
}

// ---- status queries ------------------------------------------------------------------

#[test]
fn status_queries() {
    for model in models() {
        let mut sim = model.sim("instance");
        to_step_complete(&mut sim);
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t3()));
        assert_eq!(sim.boolean_status(TERMINATED), (OK, 0));
        sim.log.take();
        assert_eq!(
            sim.status(DO_STEP_STATUS),
            (DISCARD, -1),
            "fmi2DoStep never returns fmi2Pending: nothing to report"
        );
        let log = sim.log.take();
        assert!(
            log.iter().any(|e| e.status == DISCARD
                && e.category == "logStatusWarning"
                && e.message.starts_with("fmi2GetStatus: ")),
            "{log:?}"
        );
        assert_eq!(sim.status(PENDING_STATUS), (DISCARD, -1));
        assert_eq!(sim.real_status(DO_STEP_STATUS).0, DISCARD);
        assert_eq!(sim.integer_status(LAST_SUCCESSFUL_TIME), (DISCARD, -1));
        assert_eq!(sim.string_status(PENDING_STATUS), (DISCARD, null()));
        assert_eq!(sim.boolean_status(DO_STEP_STATUS), (DISCARD, -1));
        // fmi2Discard from a status query is not an error: stepping goes on.
        assert_eq!(state_code(&sim.state_bytes()), STATE_STEP_COMPLETE);
        let (t, _) = model.run(&mut sim, t3(), &[0.3e-3, 2.5e-3]);
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t));
        assert_eq!(sim.terminate(), OK);
        assert_eq!(sim.real_status(LAST_SUCCESSFUL_TIME), (OK, t));
        assert_eq!(sim.boolean_status(TERMINATED), (OK, 0));
        assert!(sim.errors().is_empty());
    }
}

// ---- input derivatives -----------------------------------------------------------------

/// Runs the stroke for `n` steps of `h`, supplying dv/dt of the stroke at
/// every point if `derivatives`; returns the largest error of x against the
/// exact displacement A sin(w t).
fn displacement_error(derivatives: bool, n: usize, h: f64) -> f64 {
    let w = std::f64::consts::TAU * FREQUENCY;
    let mut sim = Sim::new();
    sim.init(None, 1.0);
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    for _ in 0..n {
        sim.set(&[vr::V], &[stroke_velocity(t)]);
        if derivatives {
            let dvdt = -AMPLITUDE * w * w * (w * t).sin();
            assert_eq!(sim.set_input_derivatives(&[vr::V], &[1], &[dvdt]), OK);
            assert_eq!(sim.real(vr::A), dvdt, "a is the supplied derivative");
        }
        worst = worst.max((sim.real(vr::X) - AMPLITUDE * (w * t).sin()).abs());
        assert_eq!(sim.step(t, h), OK);
        t += h;
    }
    worst
}

#[test]
fn input_derivatives() {
    let mut sim = Sim::new();
    to_step_complete(&mut sim);
    let v = stroke_velocity(t3());
    sim.set(&[vr::V], &[v]);
    let a_plain = sim.real(vr::A);
    assert_eq!(sim.set_input_derivatives(&[vr::V], &[1], &[2.5]), OK);
    assert_eq!(sim.real(vr::A), 2.5, "a is the derivative at once");
    assert_ne!(a_plain, 2.5);
    assert_eq!(sim.step(t3(), 1e-3), OK);
    // The derivative belonged to that communication point only.
    let v_next = stroke_velocity(t3() + 1e-3);
    sim.set(&[vr::V], &[v_next]);
    assert_eq!(sim.real(vr::A), (v_next - v) / 1e-3);

    // Set before initialization it applies to the start point.
    let mut early = Sim::new();
    assert_eq!(early.set_input_derivatives(&[vr::V], &[1], &[-4.0]), OK);
    early.init(None, 1.0);
    assert_eq!(early.real(vr::A), -4.0);

    // The derivatives are used: x follows the stroke far more closely.
    let (with, without) = (
        displacement_error(true, 200, 2e-3),
        displacement_error(false, 200, 2e-3),
    );
    assert!(
        with < without / 10.0,
        "x error {with} with derivatives, {without} without"
    );

    // i is a continuous input, and canInterpolateInputs is true, so its
    // derivative is accepted; the current enters no hidden state (x, a, the
    // filter and the branch depend on v only, the force on i at the point),
    // so interpolating it changes nothing: the run is bit-identical.
    let run = |di: Option<f64>| {
        let mut sim = Sim::new();
        sim.init(None, 1.0);
        let mut t = 0.0;
        let mut rows = Vec::new();
        for k in 0..50 {
            sim.set(
                &[vr::V, vr::I],
                &[stroke_velocity(t), 1.0 + 0.01 * k as f64],
            );
            if let Some(di) = di {
                assert_eq!(
                    sim.set_input_derivatives(&[vr::I], &[1], &[di]),
                    OK,
                    "{:?}",
                    sim.log.all()
                );
            }
            rows.push(sim.row());
            assert_eq!(sim.step(t, 1e-3), OK);
            t += 1e-3;
        }
        assert!(sim.errors().is_empty());
        rows
    };
    assert!(
        run(Some(10.0)) == run(None),
        "a derivative of i has no effect on any variable"
    );

    let call = "fmi2SetRealInputDerivatives";
    check_refusal(
        damper(),
        "order 2",
        call,
        "derivative order 2 of variable v",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::V], &[2], &[1.0]),
    );
    check_refusal(
        damper(),
        "order 0",
        call,
        "derivative order 0",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::V], &[0], &[1.0]),
    );
    check_refusal(
        damper(),
        "order 2 of i",
        call,
        "derivative order 2 of variable i",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::I], &[2], &[1.0]),
    );
    check_refusal(
        damper(),
        "of f",
        call,
        "variable f (valueReference 3) is not a continuous input",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::F], &[1], &[1.0]),
    );
    check_refusal(
        damper(),
        "of a parameter",
        call,
        "is not a continuous input",
        |_| {},
        |s| s.set_input_derivatives(&[vr::A0], &[1], &[1.0]),
    );
    check_refusal(
        damper(),
        "unknown",
        call,
        "unknown value reference 77",
        to_step_complete,
        |s| s.set_input_derivatives(&[77], &[1], &[1.0]),
    );
    check_refusal(
        damper(),
        "NaN",
        call,
        "values must be finite",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::V], &[1], &[f64::NAN]),
    );
    check_refusal(
        damper(),
        "v then f",
        call,
        "is not a continuous input",
        to_step_complete,
        |s| s.set_input_derivatives(&[vr::V, vr::F], &[1, 1], &[3.0, 1.0]),
    );
}

// ---- the hysteresis branch under co-simulation chatter -----------------------------------

/// A real stroke to the zero crossing of v (a quarter cycle, decelerating),
/// then 200 steps on which v chatters by +/- 0.03 mm/s around 0, so the finite
/// difference changes sign every step. The branch at every chatter point.
fn chatter_branches(deadband: Option<f64>) -> Vec<i32> {
    let mut sim = Sim::new();
    if let Some(d) = deadband {
        sim.set(&[vr::BRANCH_DEADBAND], &[d]);
    }
    sim.init(None, 1.0);
    let (mut t, rows) = sim.stroke(0.0, &[1e-3; 50]);
    assert!(
        rows.iter().any(|r| r[7] as u32 as i32 == -1),
        "the stroke decelerates"
    );
    let mut branches = Vec::new();
    for k in 0..200 {
        let v = if k % 2 == 0 { -3e-5 } else { 3e-5 };
        sim.set(&[vr::V], &[v]);
        branches.push(sim.integer(vr::BRANCH));
        assert_eq!(sim.step(t, 1e-3), OK);
        t += 1e-3;
    }
    branches
}

fn flips(branches: &[i32]) -> usize {
    branches.windows(2).filter(|w| w[0] != w[1]).count()
}

#[test]
fn branch_does_not_chatter_within_the_deadband() {
    let with_deadband = chatter_branches(None);
    assert_eq!(
        flips(&with_deadband),
        0,
        "the default 0.1 mm/s deadband holds the branch: {with_deadband:?}"
    );
    let without = chatter_branches(Some(0.0));
    assert_eq!(
        flips(&without),
        199,
        "without a deadband the branch flips on every step: {without:?}"
    );
    // Just above the chatter amplitude (0.06 mm/s peak to peak) it holds as well.
    assert_eq!(flips(&chatter_branches(Some(0.7e-4))), 0);
    assert!(flips(&chatter_branches(Some(0.5e-4))) >= 199);
}
