fn main() {
    // modelDescription/*.toml -> modelDescription.xml, GUID, docs, Rust; src/models/ -> registry
    fmu_runtime::codegen::generate(&fmu_runtime::codegen::Layout::default());
}
