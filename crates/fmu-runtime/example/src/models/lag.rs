//! The lag's model: its hidden state is the output. Co-Simulation advances it
//! exactly per step; under Model Exchange the importer integrates it from its
//! derivative.
use fmu_runtime::model::{DiscreteUpdate, Events, Interface, Model, ModelInfo};
use fmu_runtime::state::{StateError, StateReader, StateWriter};

mod declaration {
    include!(concat!(env!("OUT_DIR"), "/lag_declaration.rs"));
}
pub use declaration::{Calculated, Variables, vr};

#[derive(Clone, Debug)]
pub struct Lag {
    y: f64,
}

impl Model for Lag {
    type Variables = Variables;
    const INFO: ModelInfo = declaration::INFO;

    fn new(_interface: Interface) -> Self {
        Self { y: 0.0 }
    }

    fn exit_initialization(&mut self, vars: &Variables, _time: f64) -> Result<(), String> {
        if vars.time_constant > 0.0 {
            Ok(())
        } else {
            Err(format!("time_constant = {} must be > 0", vars.time_constant))
        }
    }

    fn calculate(&self, vars: &Variables, _time: f64) -> Result<Calculated, String> {
        Ok(Calculated {
            y: self.y,
            der_y: (vars.u - self.y) / vars.time_constant,
        })
    }

    fn do_step(&mut self, vars: &Variables, _t: f64, h: f64, _: &mut Events) -> Result<(), String> {
        // Exact for u held over the step.
        self.y = vars.u + (self.y - vars.u) * (-h / vars.time_constant).exp();
        Ok(())
    }

    // Model Exchange: the state is y, its derivative the calculated der(y).
    fn set_continuous_states(&mut self, _vars: &Variables, states: &[f64]) -> Result<(), String> {
        self.y = states[0];
        Ok(())
    }

    fn update_discrete_states(
        &mut self,
        _vars: &Variables,
        _time: f64,
        _events: &mut Events,
    ) -> Result<DiscreteUpdate, String> {
        // No discrete state, so an event changes nothing.
        Ok(DiscreteUpdate::default())
    }

    fn save(&self, out: &mut StateWriter) {
        out.f64(self.y);
    }

    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        self.y = input.finite_f64()?;
        Ok(())
    }
}
