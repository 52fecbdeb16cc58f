//! The FMUs this library exports. Each model is one file here plus its
//! declaration in `modelDescription/`; the generated `models.rs` declares the
//! files' modules and the registry `MODELS`, which instantiation searches by GUID.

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

include!(concat!(env!("OUT_DIR"), "/models.rs"));

/// The registered model whose GUID is `guid`.
pub fn find(guid: &str) -> Option<&'static fmu_runtime::Registered> {
    fmu_runtime::registry::find(MODELS, guid)
}
