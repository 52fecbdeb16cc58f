//! The derivative functions of Co-Simulation: directional derivatives of the
//! outputs with respect to the inputs, the inputs' time derivatives for the
//! next step, and the outputs' time derivatives at the communication point.

use super::{Call, Instance, Status};
use crate::model::Model;
use crate::variables::{Causality, Variability, VariableInfo, VariableType};

impl<M: Model + Clone> Instance<M> {
    /// A Real output, for the derivative calls (FMI 2.0 CS: their unknowns are outputs).
    fn real_output(vr: u32) -> Result<(usize, &'static VariableInfo), String> {
        let (index, info) = Self::lookup(VariableType::Real, vr)?;
        if info.causality != Causality::Output {
            return Err(format!("{} is not an output", Self::describe(info)));
        }
        Ok((index, info))
    }

    /// Refuses a derivative call the FMU does not offer, unless it asks for nothing.
    fn unless_empty(empty: bool, missing: &str) -> Result<Status, String> {
        if empty {
            Ok(Status::Ok)
        } else {
            Err(missing.to_string())
        }
    }

    /// The model's derivatives for `outputs`, each finite, into `out`.
    fn finite_into(
        outputs: &[(usize, &'static VariableInfo)],
        values: Vec<f64>,
        what: &str,
        out: &mut [f64],
    ) -> Result<Status, String> {
        if values.len() != outputs.len() {
            return Err(format!(
                "the model gave {} {what}s for {} outputs",
                values.len(),
                outputs.len()
            ));
        }
        if let Some(((_, info), value)) = outputs.iter().zip(&values).find(|(_, v)| !v.is_finite())
        {
            return Err(format!(
                "the {what} of {} is not finite ({value})",
                Self::describe(info)
            ));
        }
        out.copy_from_slice(&values);
        Ok(Status::Ok)
    }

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
        Self::check_counts(knowns.len(), seed.len())?;
        Self::check_counts(unknowns.len(), out.len())?;
        let mut inputs = Vec::with_capacity(knowns.len());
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
        let outputs = unknowns
            .iter()
            .map(|&vr| Self::real_output(vr))
            .collect::<Result<Vec<_>, _>>()?;
        self.calculate_unless_error()?;
        // The pairs the dependencies allow, with the slot and seed they add to.
        let mut pairs = Vec::new();
        let mut terms = Vec::new();
        for (slot, (output, info)) in outputs.iter().enumerate() {
            for &(input, input_vr, direction) in &inputs {
                if direction != 0.0 && info.depends_on.contains(&input_vr) {
                    pairs.push((*output, input));
                    terms.push((slot, direction));
                }
            }
        }
        let partials = if pairs.is_empty() {
            Vec::new()
        } else {
            self.model.output_partials(&self.vars, self.time, &pairs)?
        };
        if partials.len() != pairs.len() {
            return Err(format!(
                "the model gave {} partials for {} pairs",
                partials.len(),
                pairs.len()
            ));
        }
        let mut sums = vec![0.0; outputs.len()];
        for ((slot, direction), partial) in terms.into_iter().zip(partials) {
            sums[slot] += partial * direction;
        }
        Self::finite_into(&outputs, sums, "directional derivative", out)
    }

    /// First derivatives of outputs at the current communication point.
    fn output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<Status, String> {
        let max_order = M::INFO.capabilities.max_output_derivative_order;
        if max_order == 0 {
            return Self::unless_empty(
                vrs.is_empty(),
                "maxOutputDerivativeOrder is 0: this FMU gives no output derivatives",
            );
        }
        Self::check_counts(vrs.len(), orders.len())?;
        Self::check_counts(vrs.len(), values.len())?;
        let mut outputs = Vec::with_capacity(vrs.len());
        for (&vr, &order) in vrs.iter().zip(orders) {
            let (index, info) = Self::real_output(vr)?;
            if order < 1 || order as u32 > max_order {
                return Err(format!(
                    "derivative order {order} of {}: maxOutputDerivativeOrder is {max_order}",
                    Self::describe(info)
                ));
            }
            outputs.push((index, info));
        }
        self.calculate_unless_error()?;
        if outputs.is_empty() {
            return Ok(Status::Ok);
        }
        let indices: Vec<usize> = outputs.iter().map(|(index, _)| *index).collect();
        let rates = self
            .model
            .output_derivatives(&self.vars, self.time, &indices)?;
        Self::finite_into(&outputs, rates, "time derivative", values)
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

    pub(super) fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        self.run(
            Call::SetRealInputDerivatives,
            || format!("vr={vrs:?}, order={orders:?}, value={values:?}"),
            |s| {
                Self::check_counts(vrs.len(), values.len())?;
                Self::check_counts(vrs.len(), orders.len())?;
                let mut indices = Vec::with_capacity(vrs.len());
                for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
                    let (index, info) = Self::lookup(VariableType::Real, vr)?;
                    if info.causality != Causality::Input
                        || info.variability != Variability::Continuous
                    {
                        return Err(format!(
                            "{} is not a continuous input",
                            Self::describe(info)
                        ));
                    }
                    if order != 1 {
                        return Err(format!(
                            "derivative order {order} of {}: only order 1 is supported",
                            Self::describe(info)
                        ));
                    }
                    if !value.is_finite() {
                        return Err(format!(
                            "derivative of {} = {value} refused: values must be finite",
                            Self::describe(info)
                        ));
                    }
                    indices.push(index);
                }
                for (index, &value) in indices.into_iter().zip(values) {
                    s.model.set_input_derivative(index, value)?;
                }
                if !vrs.is_empty() {
                    s.dirty = true;
                }
                Ok(Status::Ok)
            },
        )
    }

    pub(super) fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Status {
        self.run(
            Call::GetRealOutputDerivatives,
            || format!("vr={vrs:?}, order={orders:?}"),
            |s| s.output_derivatives(vrs, orders, values),
        )
    }
}
