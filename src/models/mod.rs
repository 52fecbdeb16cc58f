//! The FMUs this library exports. Each model is one file here plus its
//! declaration in `modelDescription/`; the generated `models.rs` declares the
//! files' modules and the registry `MODELS`, which instantiation searches by GUID.
//!
//! Conventions: docs/MODEL.md#mean-and-symmetric-models, docs/MODEL.md#k0.

include!(concat!(env!("OUT_DIR"), "/models.rs"));

pub mod fitted_range;
pub mod switch_rule;

/// The registered model whose GUID is `guid`.
pub fn find(guid: &str) -> Option<&'static fmu_runtime::Registered> {
    fmu_runtime::registry::find(MODELS, guid)
}
