//! fmi2Set* and fmi2Get* of the Model Exchange fuzzer: value references
//! picked among the declared ones (settable in the current state or not),
//! values legal and bad, the arrays passed right or NULL, each status
//! predicted by the notes of the calling-sequence table, and what is read
//! checked against what was set.
#![allow(dead_code)]

use crate::common::OK;
use crate::fuzz_support::{Read, get_values, getter, set_values, setter};
use crate::me_description::{Kind, Var};
use crate::me_harness::{Expect, Harness, error, ok};
use crate::me_ops::{Arrays, Val, VrPick};
use crate::me_reference::{MeState::*, allowed, settable};
use proptest::test_runner::TestCaseError;

type R = Result<(), TestCaseError>;

impl Harness {
    pub fn resolve(&self, kind: Kind, pick: VrPick) -> u32 {
        let d = &self.spec.desc;
        match pick {
            VrPick::Settable(k) => {
                let of: Vec<&Var> = d
                    .of(kind)
                    .into_iter()
                    .filter(|v| settable(v, self.model.st))
                    .collect();
                if of.is_empty() {
                    self.resolve(kind, VrPick::Declared(k))
                } else {
                    of[k % of.len()].vr
                }
            }
            VrPick::Declared(k) => {
                let of = d.of(kind);
                if of.is_empty() {
                    7
                } else {
                    of[k % of.len()].vr
                }
            }
            VrPick::StateOrDerivative(k) => {
                let both: Vec<u32> = d.states.iter().chain(&d.derivatives).copied().collect();
                // A model without states: any variable.
                if both.is_empty() {
                    d.vars[k % d.vars.len()].vr
                } else {
                    both[k % both.len()]
                }
            }
            VrPick::AnyType(k) => d.vars[k % d.vars.len()].vr,
            VrPick::Raw(vr) => vr,
        }
    }

    pub fn pairs(&self, kind: Kind, picks: &[(VrPick, Val)]) -> Vec<(u32, f64)> {
        picks
            .iter()
            .map(|&(p, x)| {
                let vr = self.resolve(kind, p);
                let x = match (self.spec.desc.find(kind, vr), kind, x) {
                    (_, Kind::Integer, Val::Huge | Val::Inf) => i32::MAX as f64,
                    (_, Kind::Integer, Val::NegInf) => i32::MIN as f64,
                    (Some(v), Kind::Integer, x) => {
                        (self.spec.value(v, x).clamp(-1e9, 1e9).round() as i32) as f64
                    }
                    (Some(v), _, x) => self.spec.value(v, x),
                    (None, _, _) => 0.5,
                };
                (vr, x)
            })
            .collect()
    }

    fn expect_set(&self, kind: Kind, pairs: &[(u32, f64)], arrays: Arrays) -> Expect {
        let function = setter(kind);
        if !allowed(function, self.model.st) {
            return error();
        }
        match arrays {
            Arrays::EmptyNull => return ok(),
            Arrays::NullVr | Arrays::NullValue => return error(),
            Arrays::Valid => {}
        }
        for &(vr, x) in pairs {
            let Some(v) = self.spec.desc.find(kind, vr) else {
                return error();
            };
            let bad_value = (kind == Kind::Real && !x.is_finite())
                || (kind != Kind::Boolean && (x < v.min || x > v.max));
            if !settable(v, self.model.st) || bad_value {
                return error();
            }
        }
        ok()
    }

    pub fn set(&mut self, kind: Kind, pairs: &[(u32, f64)], arrays: Arrays) -> R {
        let function = setter(kind);
        let expect = self.expect_set(kind, pairs, arrays);
        let status = self.call(function, expect, |s| set_values(s, kind, pairs, arrays))?;
        let n = arrays.n(pairs.len());
        if status == OK && n > 0 {
            for &(vr, x) in pairs {
                let x = if kind == Kind::Boolean {
                    (x != 0.0) as i32 as f64
                } else {
                    x
                };
                self.model.values.insert((kind, vr), x);
            }
            // Before the end of initialization a parameter may set the
            // initial states.
            if matches!(self.model.st, Instantiated | InitializationMode) {
                self.model.states = None;
            }
        }
        Ok(())
    }

    pub fn get(&mut self, kind: Kind, picks: &[VrPick], arrays: Arrays) -> R {
        let function = getter(kind);
        let vrs: Vec<u32> = picks.iter().map(|&p| self.resolve(kind, p)).collect();
        let then = match arrays {
            _ if !allowed(function, self.model.st) => error(),
            Arrays::EmptyNull => ok(),
            Arrays::NullVr | Arrays::NullValue => error(),
            Arrays::Valid
                if vrs
                    .iter()
                    .any(|&vr| self.spec.desc.find(kind, vr).is_none()) =>
            {
                error()
            }
            // In the Error state the getters return the last values without
            // a recalculation.
            Arrays::Valid if self.model.st == Error => ok(),
            Arrays::Valid => Expect::OkOrPhysical,
        };
        let n = arrays.n(vrs.len());
        let mut read = Read::new(n);
        let status = self.call(function, then, |s| {
            get_values(s, kind, &vrs, arrays, &mut read)
        })?;
        let Read { reals, ints } = read;
        if status != OK || n == 0 {
            return Ok(());
        }
        match kind {
            Kind::Real => self.check_reals(&vrs, &reals)?,
            _ => {
                for (vr, x) in vrs.iter().zip(&ints) {
                    if kind == Kind::Boolean && !(*x == 0 || *x == 1) {
                        return Err(self.fail(format!("Boolean vr {vr} reads {x}")));
                    }
                    let set = self.model.values.get(&(kind, *vr)).copied();
                    if let Some(set) = set.filter(|set| *set != *x as f64) {
                        return Err(
                            self.fail(format!("{kind:?} vr {vr} reads {x}, but was set to {set}"))
                        );
                    }
                }
            }
        }
        Ok(())
    }
}
