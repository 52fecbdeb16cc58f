//! Build script: generates each model's modelDescription.xml, GUID,
//! documentation and variable store from `modelDescription/*.toml`, and the
//! registry of the models in `src/models/` (fmu-runtime's code generator).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    fmu_runtime::codegen::generate(&fmu_runtime::codegen::Layout::default());
}
