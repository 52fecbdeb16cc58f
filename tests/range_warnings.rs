//! Range warnings (logRangeWarnings): an input or result leaving the range the
//! damper was fitted on, or the force passing its physical bound, is logged
//! once per excursion with status fmi2OK, with the time, the value and the
//! range; none while it stays out, again once it has come back and leaves
//! again; none when the category is switched off; and a restored FMU state
//! neither repeats nor loses one.

mod common;

use common::*;
use mr_suspension::models::fitted_range::{CURRENT, FORCE, PEAK_VELOCITY, Range, VELOCITY};
use mr_suspension::models::{mr_damper, quarter_car};

const CATEGORY: &str = "logRangeWarnings";
const RANGES: [Range; 4] = [VELOCITY, CURRENT, PEAK_VELOCITY, FORCE];

/// The values of the watched variables at each communication point.
type Record = (f64, [f64; 4]);

/// The messages a record should give: one for each point where a quantity is
/// out of its range and was in it at the point before (or is the first).
fn expected(names: &[&str; 4], records: &[Record]) -> Vec<(f64, &'static str, String)> {
    let mut out = [false; 4];
    let mut messages = Vec::new();
    for &(t, values) in records {
        for k in 0..4 {
            let r = RANGES[k];
            let outside = !(r.low..=r.high).contains(&values[k]);
            if outside && !out[k] {
                messages.push((
                    t,
                    r.unit,
                    format!("t = {t} s: {} = {} {}", names[k], values[k], r.unit),
                ));
            }
            out[k] = outside;
        }
    }
    messages
}

fn check_messages(names: &[&str; 4], records: &[Record], log: &[LogEntry]) {
    let warnings: Vec<&LogEntry> = log.iter().filter(|e| e.category == CATEGORY).collect();
    let wanted = expected(names, records);
    assert_eq!(
        warnings.len(),
        wanted.len(),
        "{warnings:#?}\nwanted {wanted:#?}"
    );
    for (e, (_, unit, start)) in warnings.iter().zip(&wanted) {
        assert_eq!(e.status, OK, "{e:?}");
        assert_eq!(e.format, "%s");
        assert!(
            e.message.starts_with(start.as_str()),
            "{e:?}, wanted {start}"
        );
        assert!(e.message.contains(" left "), "{e:?}");
        assert!(e.message.contains(&format!("] {unit}")), "{e:?}");
    }
}

fn damper() -> Sim {
    let mut sim = Sim::of_model("damper", mr_damper::GUID);
    let s = sim_setup(&mut sim);
    sim.ok(s, "initialization");
    sim
}

fn sim_setup(sim: &mut Sim) -> Status {
    for s in [sim.setup(0.0, None), sim.enter()] {
        if s != OK {
            return s;
        }
    }
    sim.set(&[mr_damper::vr::V, mr_damper::vr::I], &[0.0, 0.5]);
    sim.exit()
}

/// MRDamper through `inputs` (v, i) from `t`, 1 ms steps; the records.
fn drive_damper(sim: &mut Sim, t0: f64, inputs: &[(f64, f64)]) -> Vec<Record> {
    use mr_damper::vr;
    let h = 1e-3;
    let mut records = Vec::new();
    for (k, &(v, i)) in inputs.iter().enumerate() {
        let t = t0 + k as f64 * h;
        sim.set(&[vr::V, vr::I], &[v, i]);
        let (s, values) = sim.get_real(&[vr::V, vr::I, vr::V_M, vr::F]);
        sim.ok(s, "fmi2GetReal");
        records.push((t, [values[0], values[1], values[2], values[3]]));
        let s = sim.step(t, h);
        assert_eq!(s, OK, "fmi2DoStep at {t}: {:?}", sim.log.all());
    }
    records
}

/// v = 20 m/s twice and i = 1.8 A once, each excursion back in range between.
fn excursions() -> Vec<(f64, f64)> {
    let mut inputs = vec![(0.1, 0.5); 5];
    inputs.extend([(20.0, 0.5); 5]);
    inputs.extend([(0.1, 0.5); 5]);
    inputs.extend([(20.0, 0.5); 3]);
    inputs.extend([(0.1, 0.5); 5]);
    inputs.extend([(0.1, 1.8); 4]);
    inputs.extend([(0.1, 0.5); 5]);
    inputs
}

#[test]
fn mr_damper_warns_once_per_excursion() {
    let names = ["v", "i", "v_m", "f"];
    let mut sim = damper();
    let records = drive_damper(&mut sim, 0.0, &excursions());
    let log = sim.log.take();
    check_messages(&names, &records, &log);
    let count = |name: &str| {
        log.iter()
            .filter(|e| e.category == CATEGORY && e.message.contains(&format!(": {name} = ")))
            .count()
    };
    assert_eq!(count("v"), 2, "{log:#?}");
    assert_eq!(count("i"), 1, "{log:#?}");
    let v = log.iter().find(|e| e.message.contains(": v = ")).unwrap();
    assert_eq!(
        v.message,
        "t = 0.005 s: v = 20 m/s left the range the damper was fitted on, [-0.2, 0.2] m/s; reported again once it has come back"
    );
    let i = log.iter().find(|e| e.message.contains(": i = ")).unwrap();
    assert!(i.message.contains("i = 1.8 A left") && i.message.contains("[0, 1.5] A"));
    assert!(log.iter().all(|e| e.status == OK), "{log:#?}");
}

#[test]
fn mr_damper_range_warnings_switch_off_and_on() {
    let mut sim = damper();
    assert_eq!(sim.set_debug_logging(false, &[CATEGORY]), OK);
    drive_damper(&mut sim, 0.0, &excursions());
    assert!(sim.log.take().is_empty());

    // Switched on again: only excursions that start from then on.
    assert_eq!(sim.set_debug_logging(true, &[CATEGORY]), OK);
    let t = excursions().len() as f64 * 1e-3;
    let inputs = [(0.1, 0.5), (20.0, 0.5), (20.0, 0.5), (0.1, 0.5)];
    let records = drive_damper(&mut sim, t, &inputs);
    check_messages(&["v", "i", "v_m", "f"], &records, &sim.log.take());
}

#[test]
fn mr_damper_restored_state_keeps_its_excursions() {
    let mut sim = damper();
    drive_damper(&mut sim, 0.0, &[(0.1, 0.5)]);
    let inside = sim.save();
    drive_damper(&mut sim, 1e-3, &[(0.1, 1.8)]);
    let outside = sim.save();
    let first = sim.log.take();
    assert_eq!(first.len(), 1, "{first:?}");

    // Back to the state inside the range: the same excursion is reported again.
    assert_eq!(sim.set_state(inside), OK);
    drive_damper(&mut sim, 1e-3, &[(0.1, 1.8)]);
    let again = sim.log.take();
    assert_eq!(again.len(), 1, "{again:?}");
    assert_eq!(again[0].message, first[0].message);

    // Back to the state outside: staying out reports nothing.
    assert_eq!(sim.set_state(outside), OK);
    drive_damper(&mut sim, 2e-3, &[(0.1, 1.8)]);
    assert!(sim.log.take().is_empty());
}

#[test]
fn quarter_car_warns_on_a_large_bump() {
    use quarter_car::vr;
    let mut sim = Sim::of_model("car", quarter_car::GUID);
    assert_eq!(sim.setup(0.0, None), OK);
    assert_eq!(sim.enter(), OK);
    assert_eq!(sim.set_integer(&[vr::CONTROL], &[0]), OK);
    sim.set(&[vr::ROAD_AMPLITUDE], &[0.0]);
    assert_eq!(sim.exit(), OK);

    // A 5 cm (1 - cos) bump 0.5 m long at 10 m/s, then flat road.
    let (height, duration) = (0.05, 0.05);
    let w = std::f64::consts::TAU / duration;
    let h = 1e-3;
    let mut records = Vec::new();
    for k in 0..1000 {
        let t = k as f64 * h;
        let (x_r, v_r) = if t < duration {
            (
                0.5 * height * (1.0 - (w * t).cos()),
                0.5 * height * w * (w * t).sin(),
            )
        } else {
            (0.0, 0.0)
        };
        sim.set(&[vr::X_R, vr::V_R], &[x_r, v_r]);
        let (s, values) = sim.get_real(&[vr::V_REL, vr::I, vr::V_M, vr::F]);
        sim.ok(s, "fmi2GetReal");
        records.push((t, [values[0], values[1], values[2], values[3]]));
        assert_eq!(sim.step(t, h), OK, "{:?}", sim.log.all());
    }
    let log = sim.log.take();
    let names = ["v_rel", "i", "v_m", "f"];
    check_messages(&names, &records, &log);
    assert!(
        log.iter().any(|e| e.message.contains(": v_rel = ")),
        "the bump drives v_rel out of the fitted range: {log:#?}"
    );
    assert!(log.iter().all(|e| e.status == OK && e.category == CATEGORY));
}
