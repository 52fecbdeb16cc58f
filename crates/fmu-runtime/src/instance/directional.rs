//! Directional derivatives (fmi2GetDirectionalDerivative): the outputs'
//! response to a change of the inputs, from the model's partials where the
//! declared dependencies allow one.

use super::{Call, Instance, Scratch, Status};
use crate::model::{Interface, Model};
use crate::variables::{Causality, VariableType};

impl<M: Model + Clone> Instance<M> {
    /// `dvUnknown = (∂outputs/∂inputs) dvKnown` at the current point (FMI 2.0
    /// section 2.1.9: in Co-Simulation the unknowns are outputs and the knowns
    /// inputs). The ModelStructure's dependencies decide the structural zeros,
    /// the model gives the rest analytically.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<Status, String> {
        if !M::INFO.capabilities.provides_directional_derivative {
            return Self::unless_empty(
                unknowns.is_empty(),
                "providesDirectionalDerivative is false: this FMU gives no directional derivatives",
            );
        }
        // The XML's ModelExchange element declares none: the knowns of Model
        // Exchange include the states, whose partials no model gives.
        if self.interface == Interface::ModelExchange {
            return Self::unless_empty(
                unknowns.is_empty(),
                "providesDirectionalDerivative is false for Model Exchange: this instance gives no directional derivatives",
            );
        }
        Self::check_counts(knowns.len(), seed.len())?;
        Self::check_counts(unknowns.len(), out.len())?;
        let inputs = &mut self.scratch.inputs;
        inputs.clear();
        for (&vr, &direction) in knowns.iter().zip(seed) {
            let (index, info) = Self::lookup(VariableType::Real, vr)?;
            if info.causality != Causality::Input {
                return Err(format!(
                    "{} is not an input: the knowns of a Co-Simulation directional derivative are inputs",
                    Self::describe(info)
                ));
            }
            if !direction.is_finite() {
                return Err(format!(
                    "seed {direction} for {} refused: seeds must be finite",
                    Self::describe(info)
                ));
            }
            inputs.push((index, info.value_reference, direction));
        }
        let outputs = &mut self.scratch.outputs;
        outputs.clear();
        for &vr in unknowns {
            outputs.push(Self::real_output(vr)?);
        }
        self.calculate_unless_error()?;
        let Scratch {
            inputs,
            outputs,
            pairs,
            terms,
            computed: partials,
            sums,
            ..
        } = &mut self.scratch;
        // The pairs the dependencies allow, with the slot and seed they add to.
        pairs.clear();
        terms.clear();
        for (slot, (output, info)) in outputs.iter().enumerate() {
            for &(input, input_vr, direction) in inputs.iter() {
                if direction != 0.0 && info.depends_on.contains(&input_vr) {
                    pairs.push((*output, input));
                    terms.push((slot, direction));
                }
            }
        }
        partials.clear();
        partials.resize(pairs.len(), 0.0);
        if !pairs.is_empty() {
            self.model
                .output_partials_into(&self.vars, self.time, pairs, partials)?;
        }
        sums.clear();
        sums.resize(outputs.len(), 0.0);
        for (&(slot, direction), &partial) in terms.iter().zip(partials.iter()) {
            sums[slot] += partial * direction;
        }
        Self::finite_into(outputs, sums, "directional derivative", out)
    }

    pub(super) fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.run(
            Call::GetDirectionalDerivative,
            || format!("unknowns={unknowns:?}, knowns={knowns:?}, seed={seed:?}"),
            |s| s.directional_derivative(unknowns, knowns, seed, out),
        )
    }
}
