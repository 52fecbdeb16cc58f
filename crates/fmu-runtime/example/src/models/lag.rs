//! The lag's model: its hidden state is the output, advanced exactly per step.
use fmu_runtime::model::{Events, Interface, Model, ModelInfo};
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

    fn calculate(&self, _vars: &Variables, _time: f64) -> Result<Calculated, String> {
        Ok(Calculated { y: self.y })
    }

    fn do_step(&mut self, vars: &Variables, _t: f64, h: f64, _: &mut Events) -> Result<(), String> {
        // Exact for u held over the step.
        self.y = vars.u + (self.y - vars.u) * (-h / vars.time_constant).exp();
        Ok(())
    }

    fn save(&self, out: &mut StateWriter) {
        out.f64(self.y);
    }

    fn restore(&mut self, input: &mut StateReader) -> Result<(), StateError> {
        self.y = input.finite_f64()?;
        Ok(())
    }
}
