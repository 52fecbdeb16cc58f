//! What a Model Exchange importer reads from a modelDescription.xml, parsed
//! here from the XML text (not taken from the runtime's tables): the
//! variables, the interfaces with their flags, the number of event indicators
//! and the continuous states, which are the variables the `derivative`
//! attributes of the `<Derivatives>` unknowns point at, in that order
//! (FMI 2.0 sections 2.2.7 and 2.2.8).
#![allow(dead_code)]

use crate::fuzz_support::{attributes, kind_of, number_attribute};
use std::collections::HashMap;

pub use crate::fuzz_support::Kind;

#[derive(Clone, Debug)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub kind: Kind,
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub start: Option<f64>,
    pub min: f64,
    pub max: f64,
    /// The 1-based index of the state variable this one is the derivative of.
    pub derivative: Option<usize>,
}

#[derive(Debug)]
pub struct MeDescription {
    pub guid: String,
    /// In the order of `<ModelVariables>` (index k - 1 is the XML's index k).
    pub vars: Vec<Var>,
    pub model_exchange: bool,
    pub co_simulation: bool,
    /// canGetAndSetFMUstate of `<ModelExchange>`.
    pub me_can_get_and_set_state: bool,
    pub event_indicators: usize,
    /// The value references of the continuous states, in state-vector order.
    pub states: Vec<u32>,
    /// The value references of their derivatives, in the same order.
    pub derivatives: Vec<u32>,
}

impl MeDescription {
    pub fn parse(xml: &str) -> Self {
        use quick_xml::events::Event;
        let mut reader = quick_xml::Reader::from_str(xml);
        let mut d = MeDescription {
            guid: String::new(),
            vars: Vec::new(),
            model_exchange: false,
            co_simulation: false,
            me_can_get_and_set_state: false,
            event_indicators: 0,
            states: Vec::new(),
            derivatives: Vec::new(),
        };
        let mut open: Option<HashMap<String, String>> = None;
        let mut in_derivatives = false;
        let mut derivative_indices = Vec::new();
        loop {
            let event = reader.read_event().unwrap();
            let (e, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    match e.name().as_ref() {
                        "ScalarVariable" => open = None,
                        "Derivatives" => in_derivatives = false,
                        _ => {}
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let a = attributes(e);
            match e.name().as_ref() {
                "fmiModelDescription" => {
                    d.guid = a["guid"].clone();
                    d.event_indicators = a
                        .get("numberOfEventIndicators")
                        .map_or(0, |n| n.parse().unwrap());
                }
                "ModelExchange" => {
                    d.model_exchange = true;
                    d.me_can_get_and_set_state =
                        a.get("canGetAndSetFMUstate").is_some_and(|v| v == "true");
                }
                "CoSimulation" => d.co_simulation = true,
                "Derivatives" if !empty => in_derivatives = true,
                "Unknown" if in_derivatives => {
                    derivative_indices.push(a["index"].parse::<usize>().unwrap())
                }
                "ScalarVariable" if !empty => open = Some(a),
                name @ ("Real" | "Integer" | "Boolean" | "String") => {
                    let Some(sv) = &open else { continue };
                    let kind = kind_of(name);
                    let number = |key: &str, default: f64| number_attribute(&a, key, default);
                    d.vars.push(Var {
                        name: sv["name"].clone(),
                        vr: sv["valueReference"].parse().unwrap(),
                        kind,
                        causality: sv.get("causality").cloned().unwrap_or("local".into()),
                        variability: sv
                            .get("variability")
                            .cloned()
                            .unwrap_or("continuous".into()),
                        initial: sv.get("initial").cloned(),
                        start: a.contains_key("start").then(|| number("start", 0.0)),
                        min: number("min", f64::NEG_INFINITY),
                        max: number("max", f64::INFINITY),
                        derivative: a.get("derivative").map(|k| k.parse().unwrap()),
                    });
                }
                _ => {}
            }
        }
        for index in derivative_indices {
            let der = &d.vars[index - 1];
            let state = der
                .derivative
                .unwrap_or_else(|| panic!("the derivative {} has no derivative=", der.name));
            d.derivatives.push(der.vr);
            d.states.push(d.vars[state - 1].vr);
        }
        assert!(!d.guid.is_empty() && !d.vars.is_empty());
        d
    }

    /// Number of continuous states.
    pub fn nx(&self) -> usize {
        self.states.len()
    }

    pub fn of(&self, kind: Kind) -> Vec<&Var> {
        self.vars.iter().filter(|v| v.kind == kind).collect()
    }

    pub fn find(&self, kind: Kind, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| v.kind == kind && v.vr == vr)
    }

    pub fn named(&self, name: &str) -> &Var {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// The position of a Real in the state vector, if it is a state.
    pub fn state_index(&self, vr: u32) -> Option<usize> {
        self.states.iter().position(|&s| s == vr)
    }

    /// The position of a Real among the derivatives, if it is one.
    pub fn derivative_index(&self, vr: u32) -> Option<usize> {
        self.derivatives.iter().position(|&s| s == vr)
    }
}
