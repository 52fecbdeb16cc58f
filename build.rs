//! Build script: generates each model's modelDescription.xml, GUID,
//! documentation and variable store from the declarations (`modelDescription/*.toml`,
//! or the folder `MR_SUSPENSION_DECLARATIONS` names), and the registry of the
//! models in `src/models/` (fmu-runtime's code generator).

/// The variable that points the build at another folder of declarations: `cargo fmu fit`
/// builds a library whose start values are fitted parameters from a copy it writes.
const DECLARATIONS_VARIABLE: &str = "MR_SUSPENSION_DECLARATIONS";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed={DECLARATIONS_VARIABLE}");
    let mut layout = fmu_runtime::codegen::Layout::default();
    if let Some(folder) = std::env::var_os(DECLARATIONS_VARIABLE).filter(|f| !f.is_empty()) {
        layout.declarations = folder.into();
    }
    fmu_runtime::codegen::generate(&layout);
}
