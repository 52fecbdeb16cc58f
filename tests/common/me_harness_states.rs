//! The FMU-state operations of the Model Exchange fuzzer (get, set, free,
//! serialize, deserialize, with handles and bytes good and bad) and the
//! checks after a sequence: a state round trip, recovery by fmi2Reset or a
//! new instance, and a normal Model Exchange run equal to a fresh one's.
#![allow(dead_code)]

use crate::common::{OK, Sim, Status, fmi, state_code_offset};
use crate::me_description::Kind;
use crate::me_harness::{Expect, Harness, counters, error, ok};
use crate::me_ops::Corruption;
use crate::me_reference::{MeState, allowed};
use crate::me_spec::{Snapshot, Spec};
use crate::model_exchange::{Count, MeArray};
use proptest::test_runner::TestCaseError;
use std::ffi::{c_char, c_void};
use std::ptr::{null, null_mut};

type R = Result<(), TestCaseError>;

/// A snapshot of a state that came from a Co-Simulation instance: the FMU
/// may refuse it when deserializing or when setting it, never take it.
fn is_co_simulation(snapshot: &Snapshot) -> bool {
    snapshot.time.is_nan()
}

impl Harness {
    /// A handle for slot `slot`: the slot's own (with its snapshot) or, by
    /// `how`, NULL or a pointer this instance never handed out.
    fn handle(&self, slot: usize, how: u8) -> (*mut c_void, Option<Snapshot>) {
        static FOREIGN: u64 = 0;
        match (how, &self.slots[slot]) {
            (0..=7, Some((h, snapshot))) => (*h, Some(snapshot.clone())),
            (8, _) => (&FOREIGN as *const u64 as *mut c_void, None),
            (9, _) => (std::ptr::dangling_mut::<c_void>(), None),
            _ => (null_mut(), None),
        }
    }

    pub fn get_state(&mut self, slot: usize, reuse: bool) -> R {
        // Read the states first, so the snapshot knows what to restore.
        if self.model.st != MeState::Error {
            self.current_states()?;
        }
        let existing = if reuse {
            self.slots[slot].as_ref().map(|(h, _)| *h)
        } else {
            None
        };
        let expect = self.sequence("fmi2GetFMUstate", ok());
        let mut handle = existing.unwrap_or(null_mut());
        let status = self.call("fmi2GetFMUstate", expect, |s| s.get_state(&mut handle))?;
        if status == OK {
            if existing.is_some_and(|old| old != handle) || handle.is_null() {
                return Err(self.fail(format!("fmi2GetFMUstate gave the handle {handle:?}")));
            }
            self.slots[slot] = Some((handle, self.model.clone()));
        }
        Ok(())
    }

    pub fn set_state(&mut self, slot: usize, how: u8) -> R {
        let (handle, snapshot) = self.handle(slot, how);
        let then = match &snapshot {
            Some(s) if !is_co_simulation(s) => ok(),
            _ => error(),
        };
        let expect = self.sequence("fmi2SetFMUstate", then);
        if self.call("fmi2SetFMUstate", expect, |s| s.set_state(handle))? != OK {
            return Ok(());
        }
        self.model = snapshot.unwrap();
        self.indicators = None;
        // The restored states must read back at once.
        if self.model.states.is_some() && allowed("fmi2GetContinuousStates", self.model.st) {
            let st = self.model.st;
            let read = self.read_array(MeArray::States, Count::Right)?;
            if read.is_some() {
                counters(|n| n.restores_checked += 1);
            } else if st != MeState::Error {
                return Err(self.fail("the states of a restored FMU state cannot be read".into()));
            }
        }
        Ok(())
    }

    pub fn free_state(&mut self, slot: usize, how: u8) -> R {
        let (mut handle, snapshot) = self.handle(slot, how);
        let null_pointer = how == 11;
        // Freeing NULL (or a pointer to NULL) is a no-op.
        let good = snapshot.is_some() || handle.is_null() || null_pointer;
        let expect = self.sequence("fmi2FreeFMUstate", if good { ok() } else { error() });
        let status = self.call("fmi2FreeFMUstate", expect, |s| unsafe {
            // SAFETY: a valid place for the handle, or NULL.
            let p = if null_pointer {
                null_mut()
            } else {
                &mut handle as *mut *mut c_void
            };
            (fmi().fmi2FreeFMUstate)(s.c, p)
        })?;
        if status == OK && snapshot.is_some() {
            if !handle.is_null() {
                return Err(self.fail("fmi2FreeFMUstate left the handle set".into()));
            }
            self.slots[slot] = None;
        }
        Ok(())
    }

    pub fn serialize(&mut self, slot: usize, how: u8) -> R {
        let (handle, snapshot) = self.handle(slot, if how == 10 { 0 } else { how });
        let null_size = how == 10;
        let good = snapshot.is_some() && !null_size;
        let expect = self.sequence(
            "fmi2SerializedFMUstateSize",
            if good { ok() } else { error() },
        );
        let mut size = 0usize;
        let status = self.call("fmi2SerializedFMUstateSize", expect, |s| unsafe {
            // SAFETY: a valid out pointer, or NULL.
            let p = if null_size { null_mut() } else { &mut size };
            (fmi().fmi2SerializedFMUstateSize)(s.c, handle, p)
        })?;
        if status != OK {
            return Ok(());
        }
        // A wrong buffer size is refused (how 1: too small, 2: too large).
        let wrong = match how {
            1 => Some(size - 1),
            2 => Some(size + 1),
            _ => None,
        };
        let mut bytes = vec![0u8; wrong.unwrap_or(size)];
        let n = bytes.len();
        let expect = self.sequence(
            "fmi2SerializeFMUstate",
            if wrong.is_none() { ok() } else { error() },
        );
        let status = self.call("fmi2SerializeFMUstate", expect, |s| unsafe {
            // SAFETY: a buffer of n bytes.
            (fmi().fmi2SerializeFMUstate)(s.c, handle, bytes.as_mut_ptr() as *mut c_char, n)
        })?;
        if status == OK {
            if self.pool.len() >= 8 {
                self.pool.remove(0);
            }
            self.pool.push((bytes, snapshot.unwrap()));
        }
        Ok(())
    }

    pub fn deserialize(&mut self, which: usize, corruption: Corruption, into: Option<usize>) -> R {
        let (mut bytes, mut snapshot) = match self.pool.len() {
            0 => (self.co_simulation_state.clone(), Snapshot::fresh(self.spec)),
            n => self.pool[which % n].clone(),
        };
        if self.pool.is_empty() {
            // The Co-Simulation donor's state stands in for a missing one.
            snapshot.time = f64::NAN;
        }
        let mut then = if self.pool.is_empty() {
            Expect::OkOrError
        } else {
            ok()
        };
        let (mut null_bytes, n_null) = (false, 16);
        match corruption {
            Corruption::None => {}
            Corruption::Truncated(k) => {
                bytes.truncate(k % bytes.len());
                then = error();
            }
            Corruption::BadMagic => {
                bytes[0] ^= 0x20;
                then = error();
            }
            Corruption::OtherModel => {
                bytes = self.foreign_state.clone();
                then = error();
            }
            Corruption::CoSimulation => {
                bytes = self.co_simulation_state.clone();
                snapshot.time = f64::NAN;
                then = Expect::OkOrError;
            }
            Corruption::NullBytes => {
                null_bytes = true;
                then = error();
            }
            Corruption::Empty => {
                bytes.clear();
                then = error();
            }
        }
        // Into an existing state (reused in place) or a new one.
        let existing = into.and_then(|k| self.slots[k].as_ref().map(|(h, _)| *h));
        let expect = self.sequence("fmi2DeSerializeFMUstate", then);
        let mut handle = existing.unwrap_or(null_mut());
        let n = if null_bytes { n_null } else { bytes.len() };
        let status = self.call("fmi2DeSerializeFMUstate", expect, |s| unsafe {
            // SAFETY: a byte array of n bytes (or NULL), a valid place for the handle.
            let p = if null_bytes {
                null()
            } else {
                bytes.as_ptr() as *const c_char
            };
            (fmi().fmi2DeSerializeFMUstate)(s.c, p, n, &mut handle as *mut *mut c_void)
        })?;
        if status == OK {
            if existing.is_some_and(|old| old != handle) {
                return Err(self.fail("deserializing into a state moved its handle".into()));
            }
            self.slots[into.unwrap_or(which % 3)] = Some((handle, snapshot));
        }
        Ok(())
    }

    /// The state must survive a serialize/deserialize round trip (which
    /// refuses NaN or infinite Reals anywhere in it); then recover with
    /// fmi2Reset or a new instance, and a normal run must equal a fresh one.
    pub fn recover(&mut self, by_reset: bool) -> R {
        self.trace.push("---- recovery ----".into());
        let mut handle: *mut c_void = null_mut();
        self.call("fmi2GetFMUstate", ok(), |s| s.get_state(&mut handle))?;
        let mut bytes = Vec::new();
        self.call("fmi2SerializeFMUstate", ok(), |s| {
            let (status, b) = s.serialize(handle);
            bytes = b;
            status
        })?;
        let mut copy: *mut c_void = null_mut();
        self.call("fmi2DeSerializeFMUstate", ok(), |s| {
            s.deserialize(&bytes, &mut copy)
        })?;
        for mut h in [handle, copy] {
            self.call("fmi2FreeFMUstate", ok(), |s| s.free_state(&mut h))?;
        }
        if by_reset {
            self.run(&crate::me_ops::Op::Reset)?;
        } else {
            self.reinstantiate();
        }
        if self.model.st != MeState::Instantiated {
            return Err(self.fail("recovery did not reach Instantiated".into()));
        }
        let rows = normal_run(self.spec, &mut self.sim);
        counters(|n| n.calls += rows.1);
        if rows.0 != *fresh_run(self.spec) {
            return Err(
                self.fail("after recovery a normal run differs from a fresh instance's".into())
            );
        }
        let errors = self.sim.errors();
        if !errors.is_empty() {
            return Err(self.fail(format!("the normal run logged errors: {errors:?}")));
        }
        Ok(())
    }
}

/// Every variable's value, bit for bit, then the states and the derivatives.
fn all_values(spec: &Spec, sim: &mut Sim) -> Vec<u64> {
    let ids = |k| spec.desc.of(k).iter().map(|v| v.vr).collect::<Vec<_>>();
    let (s1, reals) = sim.get_real(&ids(Kind::Real));
    let (s2, ints) = sim.get_integer(&ids(Kind::Integer));
    let (s3, bools) = sim.get_boolean(&ids(Kind::Boolean));
    let (s4, x) = sim.me_array(MeArray::States, Count::Right, spec.nx());
    let (s5, dx) = sim.me_array(MeArray::Derivatives, Count::Right, spec.nx());
    let (s6, z) = sim.me_array(MeArray::Indicators, Count::Right, spec.nz());
    assert_eq!(
        (s1, s2, s3, s4, s5, s6),
        (OK, OK, OK, OK, OK, OK),
        "{:?}",
        sim.errors()
    );
    reals
        .into_iter()
        .chain(x)
        .chain(dx)
        .chain(z)
        .map(f64::to_bits)
        .chain(ints.into_iter().map(|i| i as u64))
        .chain(bools.into_iter().map(|b| b as u64))
        .collect()
}

/// A short legal Model Exchange run from Instantiated, as an importer with
/// an explicit Euler method makes it, the inputs as the declaration's drive
/// says: every value at every point, and the number of calls made.
pub fn normal_run(spec: &Spec, sim: &mut Sim) -> (Vec<Vec<u64>>, u64) {
    let nx = spec.nx();
    let calls = std::cell::Cell::new(0u64);
    let must = |s: Status, what: &str| {
        calls.set(calls.get() + 1);
        assert_eq!(s, OK, "{what}");
    };
    let h = 1e-5;
    must(sim.setup(0.0, None), "setup");
    must(sim.enter(), "enter");
    let (vrs, values) = spec.model.drive_at(0.0, 1.0);
    must(sim.set_real(&vrs, &values), "inputs");
    must(sim.exit(), "exit");
    let event_iteration = |sim: &mut Sim| {
        for _ in 0..20 {
            let (s, info) = sim.new_discrete_states(false);
            must(s, "fmi2NewDiscreteStates");
            if info.new_discrete_states_needed == 0 {
                break;
            }
        }
        must(
            sim.enter_continuous_time_mode(),
            "fmi2EnterContinuousTimeMode",
        );
    };
    event_iteration(sim);
    let mut rows = Vec::new();
    let mut t = 0.0;
    let (_, mut z) = sim.me_array(MeArray::Indicators, Count::Right, spec.nz());
    for _ in 0..30 {
        let (vrs, values) = spec.model.drive_at(t, 1.0);
        must(sim.set_real(&vrs, &values), "inputs");
        rows.push(all_values(spec, sim));
        let (s1, x) = sim.me_array(MeArray::States, Count::Right, nx);
        let (s2, dx) = sim.me_array(MeArray::Derivatives, Count::Right, nx);
        must(s1.max(s2), "states and derivatives");
        t += h;
        must(sim.set_time(t), "fmi2SetTime");
        let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
        must(
            sim.set_states(&next, Count::Right, nx),
            "fmi2SetContinuousStates",
        );
        let (s, z_next) = sim.me_array(MeArray::Indicators, Count::Right, spec.nz());
        must(s, "fmi2GetEventIndicators");
        let (s, enter, _) = sim.completed_integrator_step(true, 0);
        must(s, "fmi2CompletedIntegratorStep");
        let crossed = z.iter().zip(&z_next).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        if crossed || enter == 1 {
            must(sim.enter_event_mode(), "fmi2EnterEventMode");
            event_iteration(sim);
        }
        z = z_next;
    }
    rows.push(all_values(spec, sim));
    must(sim.terminate(), "terminate");
    (rows, calls.get() + 6 * 31 + 2 * 30)
}

/// The normal run of a fresh instance, once per model.
pub fn fresh_run(spec: &'static Spec) -> &'static Vec<Vec<u64>> {
    spec.fresh
        .get_or_init(|| normal_run(spec, &mut Sim::model_exchange("fresh", spec.model.guid())).0)
}

/// A serialized state of a Co-Simulation instance of `spec`'s model just
/// after initialization.
pub fn co_simulation_state(spec: &Spec) -> Vec<u8> {
    let mut sim = Sim::co_simulation("donor-cs", spec.model.guid());
    assert_eq!(
        (sim.setup(0.0, None), sim.enter(), sim.exit()),
        (OK, OK, OK)
    );
    sim.state_bytes()
}

/// A serialized Model Exchange state of another model of the registry, or
/// with only one model its own state under another GUID.
pub fn foreign_state(spec: &Spec) -> Vec<u8> {
    let models = crate::common::models();
    let other = &models[(spec.index + 1) % models.len()];
    let mut sim = Sim::instantiate(
        crate::common::Options {
            name: Some("donor"),
            guid: Some(other.guid()),
            fmu_type: if crate::me_description::MeDescription::parse(
                other.model.info.model_description_xml,
            )
            .model_exchange
            {
                crate::common::MODEL_EXCHANGE
            } else {
                crate::common::CO_SIMULATION
            },
            ..Default::default()
        },
        |_| {},
    )
    .expect("a donor instance");
    assert_eq!(
        (sim.setup(0.0, None), sim.enter(), sim.exit()),
        (OK, OK, OK)
    );
    let mut bytes = sim.state_bytes();
    if other.guid() == spec.model.guid() {
        let hex = state_code_offset(&bytes) - 2; // the last GUID digit, before "}"
        bytes[hex] = if bytes[hex] == b'0' { b'1' } else { b'0' };
    }
    bytes
}
