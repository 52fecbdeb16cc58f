//! Road.fmu's model without the C API: the outputs against the profile, the
//! time events, the refusals.

use super::*;
use crate::physics::road_profile::spectrum;

fn initialised(vars: &Variables, interface: Interface) -> Road {
    let mut road = Road::new(interface);
    road.exit_initialization(vars, 0.0).unwrap();
    road
}

#[test]
fn outputs_are_the_profile_at_speed_times_time() {
    let vars = Variables {
        bump_height: 0.04,
        bump_position: 30.0,
        ..Variables::default()
    };
    let road = initialised(&vars, Interface::CoSimulation);
    let profile = RoadProfile::new(road_parameters(&vars).unwrap()).unwrap();
    for i in 0..300 {
        let t = i as f64 * 0.01;
        let c = road.calculate(&vars, t).unwrap();
        let (z, slope) = profile.at(20.0 * t);
        assert_eq!((c.x_r, c.v_r, c.distance), (z, 20.0 * slope, 20.0 * t));
    }
    let c = road.calculate(&vars, 0.0).unwrap();
    assert_eq!(c.components, 257);
    assert_eq!(c.Gd_n0_used, 256e-6, "class C by default");
    let variance = spectrum::band_power(256e-6, 2.0, 0.011, 2.83);
    assert!((c.x_r_rms / variance.sqrt() - 1.0).abs() < 1e-12);
}

#[test]
fn road_class_zero_takes_gd_n0() {
    let vars = Variables {
        road_class: 0,
        Gd_n0: 5e-5,
        ..Variables::default()
    };
    let c = initialised(&vars, Interface::CoSimulation).calculate(&vars, 1.0).unwrap();
    assert_eq!(c.Gd_n0_used, 5e-5);
    for (class, gd) in [(1, 16e-6), (8, 262_144e-6)] {
        let vars = Variables {
            road_class: class,
            Gd_n0: 5e-5,
            ..Variables::default()
        };
        let c = initialised(&vars, Interface::CoSimulation).calculate(&vars, 1.0).unwrap();
        assert!((c.Gd_n0_used / gd - 1.0).abs() < 1e-15, "class {class}");
    }
}

#[test]
fn a_step_changes_nothing() {
    let vars = Variables::default();
    let mut road = initialised(&vars, Interface::CoSimulation);
    let before = road.calculate(&vars, 2.5).unwrap();
    road.do_step(&vars, 0.0, 1.0, &mut Events::new(false)).unwrap();
    assert_eq!(road.calculate(&vars, 2.5).unwrap(), before);
}

#[test]
fn the_bumps_edges_are_time_events() {
    let vars = Variables {
        bump_height: 0.05,
        bump_length: 2.0,
        bump_position: 100.0,
        speed: 13.0,
        ..Variables::default()
    };
    let mut road = initialised(&vars, Interface::ModelExchange);
    let mut events = Events::new(true);
    let start = Bump::edge_time(100.0, 13.0);
    let end = Bump::edge_time(102.0, 13.0);
    let next = |road: &mut Road, t: f64, events: &mut Events| {
        road.update_discrete_states(&vars, t, events).unwrap()
    };
    assert_eq!(next(&mut road, 0.0, &mut events).next_event_time, Some(start));
    // Arrived at the start, before event mode: the value from before the edge.
    let plain_vars = Variables {
        bump_height: 0.0,
        ..vars
    };
    let flat_road = initialised(&plain_vars, Interface::ModelExchange);
    let before = road.calculate(&vars, start).unwrap().v_r;
    assert_eq!(before, flat_road.calculate(&plain_vars, start).unwrap().v_r);
    assert!(events.messages().is_empty());
    assert_eq!(next(&mut road, start, &mut events).next_event_time, Some(end));
    assert_eq!(events.messages().len(), 1, "the start logged");
    assert_eq!(next(&mut road, end, &mut events).next_event_time, None);
    // At each edge the value is the one beyond it: v_r jumps by speed height pi / length.
    let jump = 13.0 * 0.05 * std::f64::consts::PI / 2.0;
    let plain = Variables {
        bump_height: 0.0,
        ..vars
    };
    let flat = initialised(&plain, Interface::ModelExchange);
    let bumped_v = |t| road.calculate(&vars, t).unwrap().v_r - flat.calculate(&plain, t).unwrap().v_r;
    assert!((bumped_v(start) - jump).abs() < 1e-12);
    assert_eq!(bumped_v(start - 1e-9), 0.0);
    assert_eq!(bumped_v(end), 0.0);
    assert!((bumped_v(end - 1e-9) + jump).abs() < 1e-6);
    // No bump, or standing still: no events.
    let mut flat = Road::new(Interface::ModelExchange);
    flat.exit_initialization(&plain, 0.0).unwrap();
    assert_eq!(flat.update_discrete_states(&plain, 0.0, &mut events).unwrap(), DiscreteUpdate::default());
    let still = Variables { speed: 0.0, ..vars };
    let mut parked = initialised(&still, Interface::ModelExchange);
    assert_eq!(parked.update_discrete_states(&still, 0.0, &mut events).unwrap().next_event_time, None);
}

#[test]
fn no_states_and_no_indicators() {
    let vars = Variables::default();
    let mut road = initialised(&vars, Interface::ModelExchange);
    road.set_continuous_states(&vars, &[]).unwrap();
    assert!(road.set_continuous_states(&vars, &[1.0]).is_err());
    road.event_indicators(&vars, 0.0, &mut []).unwrap();
}

#[test]
fn unusable_parameters_are_refused_at_exit() {
    let refused = |vars: Variables, fragment: &str| {
        let e = Road::new(Interface::CoSimulation).exit_initialization(&vars, 0.0).unwrap_err();
        assert!(e.contains(fragment), "{e}");
    };
    let d = Variables::default();
    refused(Variables { road_class: 9, ..d }, "road_class = 9");
    refused(Variables { road_class: -1, ..d }, "road_class = -1");
    refused(Variables { bump_length: 0.0, ..d }, "bump_length");
    refused(Variables { n_min: 0.0, ..d }, "n_min");
    refused(Variables { road_class: 0, Gd_n0: -1.0, ..d }, "Gd(n0)");
    refused(Variables { speed: -1.0, ..d }, "speed");
}

#[test]
fn a_calculation_with_other_parameters_builds_their_profile() {
    let vars = Variables::default();
    let road = initialised(&vars, Interface::CoSimulation);
    let other = Variables { seed: 77, ..vars };
    let fresh = initialised(&other, Interface::CoSimulation);
    assert_eq!(road.calculate(&other, 1.3).unwrap(), fresh.calculate(&other, 1.3).unwrap());
    assert_ne!(road.calculate(&vars, 1.3).unwrap().x_r, fresh.calculate(&other, 1.3).unwrap().x_r);
}

#[test]
fn output_derivatives_are_v_r_and_speed_squared_times_the_curvature() {
    let vars = Variables {
        speed: 17.0,
        bump_height: 0.04,
        bump_position: 30.0,
        ..Variables::default()
    };
    let road = initialised(&vars, Interface::CoSimulation);
    let profile = RoadProfile::new(road_parameters(&vars).unwrap()).unwrap();
    let index = |vr: u32| {
        VARIABLES
            .iter()
            .position(|v| v.value_reference == vr && v.kind == fmu_runtime::variables::VariableType::Real)
            .unwrap()
    };
    let outputs = [index(vr::X_R), index(vr::V_R)];
    let mut rates = [f64::NAN; 2];
    for i in 0..300 {
        let t = i as f64 * 0.01;
        road.output_derivatives_into(&vars, t, &outputs, &mut rates)
            .unwrap();
        let c = road.calculate(&vars, t).unwrap();
        assert_eq!(rates[0], c.v_r, "t = {t}");
        assert_eq!(rates[1], 17.0 * 17.0 * profile.curvature(17.0 * t), "t = {t}");
        // Against a central difference of v_r in time.
        let h = 1e-6;
        let difference = (road.calculate(&vars, t + h).unwrap().v_r
            - road.calculate(&vars, t - h).unwrap().v_r)
            / (2.0 * h);
        // (not across the bump's edges, where v_r jumps)
        let near_edge = [30.0, 32.0].iter().any(|e| (17.0 * t - e).abs() < 1e-3);
        if !near_edge {
            assert!((difference - rates[1]).abs() < 1e-3 * rates[1].abs().max(1.0), "t = {t}");
        }
    }
    let other = [index(vr::DISTANCE)];
    let error = road
        .output_derivatives_into(&vars, 1.0, &other, &mut rates[..1])
        .unwrap_err();
    assert!(error.contains("distance"), "{error}");
}
