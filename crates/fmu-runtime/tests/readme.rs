//! The README's example is the example crate: each of its code blocks must be
//! the file it presents, so the tested code and the documented code are one.

fn block_after(readme: &str, caption: &str) -> String {
    let at = readme
        .find(caption)
        .unwrap_or_else(|| panic!("README: no caption {caption:?}"));
    let rest = &readme[at..];
    let open = rest.find("```").expect("a code block after the caption");
    let body = &rest[open..];
    let start = body.find('\n').unwrap() + 1;
    let end = body[start..].find("\n```").expect("the block is closed") + start;
    body[start..end].to_string()
}

#[test]
fn the_readme_shows_the_example_crate_as_it_is() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    if !root.join("example").is_dir() {
        eprintln!("SKIPPED: example/ is not part of the published package");
        return;
    }
    for (caption, file) in [
        ("`Cargo.toml`:", "Cargo.toml"),
        ("`modelDescription/Lag.toml`", "modelDescription/Lag.toml"),
        ("`build.rs`:", "build.rs"),
        ("`src/lib.rs` includes", "src/lib.rs"),
        ("`src/models/lag.rs`, the model", "src/models/lag.rs"),
    ] {
        let text = std::fs::read_to_string(root.join("example").join(file)).unwrap();
        assert_eq!(
            block_after(&readme, caption),
            text.trim_end(),
            "README block {caption} differs from example/{file}"
        );
    }
}
