//! The declaration's checks of dependencies and of Model Exchange: what an
//! output's or a derivative's `depends_on` and `depends_on_states` may name,
//! and what makes a legal continuous state and derivative.

use super::declaration::{Causality, Declaration, Initial, Variability, Variable, VariableType};
use std::collections::HashSet;

/// `depends_on` and `depends_on_states`: an output lists the inputs it depends
/// on directly (and, under Model Exchange, optionally the states); a local
/// derivative may list the states and inputs it depends on.
pub(super) fn check_dependencies(decl: &Declaration, v: &Variable) -> Result<(), String> {
    let what = |msg: &str| Err(format!("variable {}: {msg}", v.name));
    let find = |name: &String| decl.variables.iter().find(|w| &w.name == name);
    let is_state = |name: &String| {
        decl.variables
            .iter()
            .any(|w| w.derivative_of.as_ref() == Some(name))
    };
    let output = v.causality == Causality::Output;
    match &v.depends_on {
        None if output => {
            return what("an output must declare depends_on (inputs it depends on directly)");
        }
        Some(_) if !output && v.derivative_of.is_none() => {
            return what("only outputs and derivatives declare depends_on");
        }
        Some(deps) => {
            for dep in deps {
                let Some(known) = find(dep) else {
                    return what("depends_on names an unknown variable");
                };
                let input = known.causality == Causality::Input;
                if output && !input {
                    return what(
                        "an output can depend directly only on inputs (states go in depends_on_states)",
                    );
                }
                if !input && !is_state(dep) {
                    return what("a derivative can depend only on continuous states and inputs");
                }
            }
        }
        None => {}
    }
    if let Some(states) = &v.depends_on_states {
        if !output || decl.model_exchange.is_none() {
            return what("only outputs of a model with [model_exchange] declare depends_on_states");
        }
        if let Some(bad) = states.iter().find(|s| !is_state(s)) {
            return what(&format!(
                "depends_on_states names {bad}, which is no continuous state"
            ));
        }
    }
    Ok(())
}

/// The continuous states and their derivatives: each derivative is a
/// calculated continuous Real of its own, the derivative of exactly one state,
/// which is a calculated continuous Real too (not an input or parameter).
pub(super) fn check_model_exchange(decl: &Declaration) -> Result<(), String> {
    let mut states = HashSet::new();
    for v in &decl.variables {
        let Some(state) = &v.derivative_of else {
            continue;
        };
        let what = |msg: &str| Err(format!("variable {}: {msg}", v.name));
        if decl.model_exchange.is_none() {
            return what("derivative_of needs a [model_exchange] table");
        }
        if !(v.kind == VariableType::Real
            && v.variability == Variability::Continuous
            && matches!(v.causality, Causality::Local | Causality::Output)
            && v.initial == Some(Initial::Calculated))
        {
            return what(
                "a derivative is a Real local or output, continuous, initial = \"calculated\"",
            );
        }
        let Some(x) = decl.variables.iter().find(|w| &w.name == state) else {
            return what("derivative_of names an unknown variable");
        };
        if !(x.kind == VariableType::Real
            && x.variability == Variability::Continuous
            && matches!(x.causality, Causality::Local | Causality::Output))
        {
            return what("derivative_of must name a continuous Real local or output");
        }
        if x.name == v.name {
            return what("a variable cannot be its own derivative");
        }
        if !states.insert(state.clone()) {
            return what("that state already has a derivative");
        }
    }
    Ok(())
}
