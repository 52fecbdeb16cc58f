//! Generates the model code: modelDescription/*.toml -> XML, GUID, docs, Rust; src/models/ -> registry.
fn main() {
    fmu_runtime::codegen::generate(&fmu_runtime::codegen::Layout::default());
}
