//! The FMUs this binary implements. Each model is one file here plus its
//! declaration in `modelDescription/`; instantiation picks the model by GUID.

/// The damper parameters of eqs. 1-5 from a model's variables: both FMUs
/// declare them with the same names, and `hysteresis = false` is the mean
/// model (`k4 = 0`).
macro_rules! damper_parameters {
    ($vars:expr) => {{
        let vars = $vars;
        let p = $crate::physics::mr_damper::DamperParameters {
            a0: vars.a0,
            a1: vars.a1,
            a2: vars.a2,
            a3: vars.a3,
            a4: vars.a4,
            i0: vars.I0,
            i1: vars.I1,
            f0: vars.f0,
            k1c: vars.k1c,
            k1e: vars.k1e,
            k2: vars.k2,
            k3: vars.k3,
            k4: vars.k4,
            k5: vars.k5,
            k6: vars.k6,
        };
        if vars.hysteresis { p } else { p.mean() }
    }};
}

pub mod mr_damper;
pub mod quarter_car;

use crate::fmi::instance::{Api, Instance, LogSink};
use crate::fmi::model::{Model, ModelInfo};
use crate::fmi::variables::VariableInfo;

pub struct Registered {
    pub info: ModelInfo,
    pub variables: &'static [VariableInfo],
    pub new_instance: fn(&str, bool, LogSink) -> Box<dyn Api>,
}

fn new_instance<M: Model + Clone>(name: &str, logging_on: bool, sink: LogSink) -> Box<dyn Api> {
    Box::new(Instance::<M>::new(name, logging_on, sink))
}

pub const MODELS: &[Registered] = &[
    Registered {
        info: mr_damper::MrDamper::INFO,
        variables: &mr_damper::VARIABLES,
        new_instance: new_instance::<mr_damper::MrDamper>,
    },
    Registered {
        info: quarter_car::QuarterCarModel::INFO,
        variables: &quarter_car::VARIABLES,
        new_instance: new_instance::<quarter_car::QuarterCarModel>,
    },
];

pub fn find(guid: &str) -> Option<&'static Registered> {
    MODELS.iter().find(|m| m.info.guid == guid)
}
