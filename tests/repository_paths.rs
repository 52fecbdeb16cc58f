//! Every tracked text file names only paths inside the repository.
//!
//! A clone holds the repository and nothing else, so no file may cite a build machine's trees
//! (home, work or temporary trees, see `MACHINE_ROOTS`), the source documents the model
//! was read from (the paper's OCR text and the reading notes live outside the repository; their
//! reading is `docs/MODEL.md`), or a relative link, `#[path]` or `include!` that climbs out of the
//! repository root. Citations of a tracked markdown file's sections (`docs/MODEL.md#k0`) must
//! name a heading that exists.
//!
//! The files are those `git ls-files` lists from `CARGO_MANIFEST_DIR`. Outside a git checkout
//! (a packaged crate) the test says so and checks nothing.

use std::collections::{BTreeSet, HashSet};
use std::path::Path;
use std::process::Command;

/// Roots of directory trees that exist on a build or developer machine, never in a clone.
/// System paths that every machine has and that scripts legitimately name (`/usr/bin/env` in a
/// shebang, `/dev/null`, `/usr/lib/...` in a library search) are not among them.
const MACHINE_ROOTS: &[&str] = &[
    "/work/",
    "/root/",
    "/home/",
    "/Users/",
    "/tmp/",
    "/var/tmp/",
    "/var/folders/",
    "/private/",
    "/mnt/",
    "/media/",
    "/scratch/",
];

/// The root that `file:` URIs may point into: the tests of resource-location parsing use
/// `file:///tmp/...` as a well-formed URI, and the FMUs need no resources there.
const URI_FIXTURE_ROOT: &str = "/tmp/";

/// Names (lower case) of source documents that live outside the repository.
const OUTSIDE_SOURCES: &[&str] = &[
    "model-notes",
    "ride-standards",
    "shared/seed",
    "1dc1c7384f587a1d",
];

/// A machine path allowed on one kind of line, with the reason.
struct Allowance {
    /// The file's name (its last path component), so that the allowance survives a move.
    file_name: &'static str,
    /// Text that must contain the path's occurrence.
    text: &'static str,
    why: &'static str,
}

const ALLOWANCES: &[Allowance] = &[Allowance {
    file_name: "uri.rs",
    text: "PathBuf::from(\"/tmp/",
    why: "the decoded path a test of file-URI parsing expects",
}];

/// This file: it spells out what it looks for, in its constants and sample lines.
const THIS_FILE: &str = "tests/repository_paths.rs";

#[derive(Debug, PartialEq)]
struct Finding {
    line: usize,
    what: String,
}

/// Characters that continue a relative path or a variable expansion before a `/`: a root
/// preceded by one of them (`target/tmp/`, `./tmp/`, `${DIR}/tmp/`) is not absolute.
fn continues_path(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-' | '~' | '}' | ')' | '$' | '%')
}

fn ends_token(c: char) -> bool {
    c.is_whitespace()
        || matches!(
            c,
            '"' | '\'' | '`' | ')' | '(' | '<' | '>' | ',' | ']' | '['
        )
}

/// Byte ranges of the URIs on a line (`scheme:...` up to the next delimiter), with the path
/// part of each `file:` URI.
fn uris(line: &str) -> Vec<(usize, usize, Option<&str>)> {
    let mut found = Vec::new();
    let mut search = 0;
    while let Some(offset) = line[search..].find(':') {
        let colon = search + offset;
        search = colon + 1;
        let start = line[..colon]
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '+' | '.' | '-')))
            .map_or(0, |p| p + 1);
        let scheme = &line[start..colon];
        if !scheme.starts_with(|c: char| c.is_ascii_alphabetic()) {
            continue;
        }
        let end = line[colon..]
            .find(ends_token)
            .map_or(line.len(), |p| colon + p);
        let rest = &line[colon + 1..end];
        if scheme.eq_ignore_ascii_case("file") {
            // file:/path, file:///path or file://host/path.
            let path = match rest.strip_prefix("//") {
                Some(authority_and_path) => authority_and_path
                    .find('/')
                    .map_or("", |p| &authority_and_path[p..]),
                None => rest,
            };
            found.push((start, end, Some(path)));
        } else if rest.starts_with("//") {
            found.push((start, end, None));
        }
    }
    found
}

/// Machine paths on a line: `(byte offset, root)` of each, and the `file:` URIs that point into
/// a machine tree other than [`URI_FIXTURE_ROOT`].
fn machine_paths(line: &str) -> Vec<(usize, String)> {
    let uris = uris(line);
    let mut found = Vec::new();
    for &(start, _, path) in &uris {
        if let Some(path) = path {
            for root in MACHINE_ROOTS {
                if path.starts_with(root) && *root != URI_FIXTURE_ROOT {
                    found.push((start, format!("a file: URI into {root}")));
                }
            }
        }
    }
    for root in MACHINE_ROOTS {
        for (at, _) in line.match_indices(root) {
            let absolute = !line[..at].chars().next_back().is_some_and(continues_path);
            let in_uri = uris.iter().any(|&(s, e, _)| s <= at && at < e);
            // `/var/tmp/` also contains `/tmp/`: report the longer root only.
            let inside_longer = MACHINE_ROOTS.iter().any(|longer| {
                longer.len() > root.len()
                    && longer.ends_with(root)
                    && at >= longer.len() - root.len()
                    && line[at - (longer.len() - root.len())..].starts_with(longer)
            });
            if absolute && !in_uri && !inside_longer {
                found.push((at, format!("an absolute path into {root}")));
            }
        }
    }
    found.sort();
    found
}

fn outside_sources(lower_line: &str) -> Vec<String> {
    OUTSIDE_SOURCES
        .iter()
        .filter(|name| lower_line.contains(*name))
        .map(|name| format!("the outside source document {name:?}"))
        .collect()
}

/// Link targets on a line of a markdown or HTML file: `[text](target)`, `[id]: target`,
/// `href="target"` and `src="target"`.
fn link_targets(line: &str, markdown: bool) -> Vec<&str> {
    let mut targets = Vec::new();
    if markdown {
        for (at, _) in line.match_indices("](") {
            let rest = &line[at + 2..];
            let rest = rest.strip_prefix('<').unwrap_or(rest);
            let end = rest.find([')', ' ', '>', '\t']).unwrap_or(rest.len());
            targets.push(&rest[..end]);
        }
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            if let Some(close) = trimmed.find("]:") {
                if let Some(target) = trimmed[close + 2..].split_whitespace().next() {
                    targets.push(target);
                }
            }
        }
    }
    for attribute in ["href=", "src="] {
        for (at, _) in line.match_indices(attribute) {
            if line[..at]
                .chars()
                .next_back()
                .is_some_and(|c| c.is_ascii_alphanumeric())
            {
                continue;
            }
            let rest = &line[at + attribute.len()..];
            let Some(quote) = rest.chars().next().filter(|c| matches!(c, '"' | '\'')) else {
                continue;
            };
            let rest = &rest[1..];
            targets.push(&rest[..rest.find(quote).unwrap_or(rest.len())]);
        }
    }
    targets
}

/// String-literal paths of `#[path = "..."]`, `include!("...")`, `include_str!("...")` and
/// `include_bytes!("...")` on a line of Rust (a computed argument is skipped).
fn rust_source_paths(line: &str) -> Vec<&str> {
    let mut paths = Vec::new();
    if let Some(at) = line.find("#[path") {
        let rest = line[at + "#[path".len()..].trim_start();
        paths.extend(rest.strip_prefix('=').and_then(string_literal));
    }
    for macro_name in ["include!(", "include_str!(", "include_bytes!("] {
        for (at, _) in line.match_indices(macro_name) {
            paths.extend(string_literal(&line[at + macro_name.len()..]));
        }
    }
    paths
}

/// The contents of the string literal `rest` opens with, after any whitespace.
fn string_literal(rest: &str) -> Option<&str> {
    let body = rest.trim_start().strip_prefix('"')?;
    Some(&body[..body.find('"').unwrap_or(body.len())])
}

/// Whether `target`, relative to the directory of `file` (both relative to the repository
/// root), leaves the root. `#[path]` inside an inline module resolves deeper than the file's
/// directory, so resolving from the directory can only over-report.
fn escapes_root(file: &str, target: &str) -> bool {
    let mut depth = Path::new(file).components().count().saturating_sub(1);
    for part in target.split('/') {
        match part {
            "" | "." => {}
            ".." if depth == 0 => return true,
            ".." => depth -= 1,
            _ => depth += 1,
        }
    }
    false
}

/// A link target that names a file by a relative path (no scheme, no fragment-only link, no
/// root-relative or template path), without its fragment and query.
fn relative_file_target(target: &str) -> Option<&str> {
    let target = target.split(['#', '?']).next().unwrap_or("");
    let has_scheme = target
        .find(':')
        .is_some_and(|colon| !target[..colon].contains('/'));
    let template = target.starts_with(['{', '$', '%', '<']);
    (!target.is_empty() && !has_scheme && !target.starts_with('/') && !template).then_some(target)
}

fn is_markdown(file: &str) -> bool {
    file.ends_with(".md") || file.ends_with(".markdown")
}

fn is_html(file: &str) -> bool {
    [".html", ".htm", ".svg", ".xml"]
        .iter()
        .any(|ext| file.ends_with(ext))
}

/// Everything on the lines of one file that names a path outside the repository; and which
/// allowances were used.
fn scan(file: &str, text: &str, used: &mut [bool]) -> Vec<Finding> {
    let markdown = is_markdown(file);
    let html = is_html(file);
    let rust = file.ends_with(".rs");
    let name = file.rsplit('/').next().unwrap_or(file);
    let lower = text.to_ascii_lowercase();
    let mut findings = Vec::new();
    for (index, (line, lower_line)) in text.lines().zip(lower.lines()).enumerate() {
        let mut report = |what: String| {
            findings.push(Finding {
                line: index + 1,
                what,
            })
        };
        for (at, what) in machine_paths(line) {
            let allowance = ALLOWANCES.iter().position(|a| {
                a.file_name == name
                    && line
                        .match_indices(a.text)
                        .any(|(start, _)| start <= at && at < start + a.text.len())
            });
            match allowance {
                Some(k) => used[k] = true,
                None => report(what),
            }
        }
        outside_sources(lower_line)
            .into_iter()
            .for_each(&mut report);
        if markdown || html {
            for target in link_targets(line, markdown) {
                if relative_file_target(target).is_some_and(|t| escapes_root(file, t)) {
                    report(format!("a link to {target:?} outside the repository"));
                }
            }
        }
        if rust {
            for path in rust_source_paths(line) {
                if escapes_root(file, path) {
                    report(format!("a source path {path:?} outside the repository"));
                }
            }
        }
    }
    findings
}

/// GitHub's anchors of a markdown file's headings (outside code fences): lower case, spaces to
/// hyphens, punctuation other than `-` and `_` dropped, repeats numbered `-1`, `-2`, ...
fn heading_anchors(markdown: &str) -> HashSet<String> {
    let mut anchors = HashSet::new();
    let mut fenced = false;
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        let Some(heading) = line.strip_prefix('#') else {
            continue;
        };
        if fenced {
            continue;
        }
        let heading = heading.trim_start_matches('#');
        if !heading.starts_with(' ') {
            continue;
        }
        let slug: String = heading
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let mut unique = slug.clone();
        let mut n = 0;
        while anchors.contains(&unique) {
            n += 1;
            unique = format!("{slug}-{n}");
        }
        anchors.insert(unique);
    }
    anchors
}

/// `(path, anchor)` of each `<path>.md#<anchor>` on a line.
fn section_citations(line: &str) -> Vec<(&str, &str)> {
    let mut citations = Vec::new();
    for (at, _) in line.match_indices(".md#") {
        let start = line[..at]
            .rfind(|c: char| !(c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '/')))
            .map_or(0, |p| p + 1);
        let rest = &line[at + 4..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || matches!(c, '_' | '-')))
            .unwrap_or(rest.len());
        citations.push((&line[start..at + 3], &rest[..end]));
    }
    citations
}

/// The tracked markdown file a citation names: relative to the citing file's directory (a
/// markdown link) or to the repository root (a citation in prose or code).
fn cited_file<'a>(file: &str, path: &str, tracked: &'a BTreeSet<String>) -> Option<&'a String> {
    let directory = Path::new(file).parent().unwrap_or(Path::new(""));
    [normalize(&directory.join(path)), normalize(Path::new(path))]
        .into_iter()
        .flatten()
        .find_map(|c| tracked.get(&c))
}

fn normalize(path: &Path) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.to_str()?.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            _ => parts.push(part),
        }
    }
    Some(parts.join("/"))
}

/// Whether `dir` or a directory above it holds a `.git`.
fn inside_git_checkout(dir: &Path) -> bool {
    dir.ancestors().any(|d| d.join(".git").exists())
}

fn tracked_files(root: &Path) -> Vec<String> {
    let output = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root)
        .output()
        .expect("git is needed to list the tracked files");
    assert!(
        output.status.success(),
        "git ls-files failed in {}: {}",
        root.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout)
        .expect("tracked file names are UTF-8")
        .split('\0')
        .filter(|name| !name.is_empty())
        .map(str::to_owned)
        .collect()
}

#[test]
fn tracked_files_name_no_path_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    if !inside_git_checkout(root) {
        eprintln!(
            "skipped: {} is not a git checkout, so there is no list of tracked files to check",
            root.display()
        );
        return;
    }
    let files = tracked_files(root);
    let tracked: BTreeSet<String> = files.iter().cloned().collect();
    let mut texts = Vec::new();
    for file in &files {
        let bytes = match std::fs::read(root.join(file)) {
            Ok(bytes) => bytes,
            // Tracked but deleted in the working tree: nothing to check.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => panic!("reading {file}: {e}"),
        };
        // Binary files (a NUL byte, or not UTF-8) name no paths a reader follows.
        if bytes.contains(&0) {
            continue;
        }
        if let Ok(text) = String::from_utf8(bytes) {
            texts.push((file.as_str(), text));
        }
    }
    assert!(
        texts.iter().any(|(f, _)| *f == THIS_FILE),
        "{THIS_FILE} is not tracked"
    );

    let mut used = vec![false; ALLOWANCES.len()];
    let mut problems = Vec::new();
    let mut anchors_of = std::collections::HashMap::new();
    for (file, text) in &texts {
        if *file == THIS_FILE {
            continue;
        }
        for finding in scan(file, text, &mut used) {
            problems.push(format!("{file}:{}: {}", finding.line, finding.what));
        }
        for (index, line) in text.lines().enumerate() {
            for (path, anchor) in section_citations(line) {
                let Some(cited) = cited_file(file, path, &tracked) else {
                    continue;
                };
                let anchors = anchors_of.entry(cited.clone()).or_insert_with(|| {
                    let text = texts.iter().find(|(f, _)| *f == cited.as_str());
                    text.map_or_else(HashSet::new, |(_, t)| heading_anchors(t))
                });
                if !anchors.contains(anchor) {
                    problems.push(format!(
                        "{file}:{}: cites {path}#{anchor}, a section {cited} does not have",
                        index + 1
                    ));
                }
            }
        }
    }
    for (allowance, used) in ALLOWANCES.iter().zip(&used) {
        if !used {
            problems.push(format!(
                "the allowance for {:?} in files named {} ({}) matches nothing any more: remove it",
                allowance.text, allowance.file_name, allowance.why
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "{} place(s) name a path outside the repository (cite docs/MODEL.md instead of outside \
         sources):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[cfg(test)]
mod matcher {
    use super::*;

    fn roots(line: &str) -> Vec<String> {
        machine_paths(line).into_iter().map(|(_, w)| w).collect()
    }

    #[test]
    fn finds_absolute_paths_into_machine_trees() {
        // The sample paths are put together here, so that this file names no
        // machine's path itself.
        for (before, root, after) in [
            ("It was written from the paper (`", "/work/", "x/000.txt`)"),
            ("Run: cd ", "/work/", "checkout && cargo test"),
            ("    --json ", "/tmp/", "wp.json"),
            ("see ", "/home/", "alice/notes.md"),
            ("PATH=/usr/bin:", "/root/", "bin"),
            ("let p = \"", "/Users/", "me/x\";"),
            ("", "/mnt/", "data/runs.csv is the input"),
        ] {
            let line = format!("{before}{root}{after}");
            assert_eq!(roots(&line).len(), 1, "{line}");
        }
        assert_eq!(
            roots("cp /var/tmp/a /tmp/b"),
            [
                "an absolute path into /var/tmp/",
                "an absolute path into /tmp/"
            ]
        );
    }

    #[test]
    fn leaves_relative_and_system_paths_alone() {
        for line in [
            "#!/usr/bin/env bash",
            "command -v apt-get >/dev/null ||",
            "candidates+=(/usr/lib/llvm-*/lib/libclang.so*)",
            "cat target/tmp/fuzz-*.txt",
            "ls ./tmp/ ../work/x ${OUT_DIR}/tmp/y $(pwd)/tmp/z",
            "https://example.com/home/index.html and git://host/work/repo",
            "reference/data/skyhook_25mm_10Hz.csv",
        ] {
            assert!(roots(line).is_empty(), "{line}: {:?}", roots(line));
        }
    }

    #[test]
    fn allows_file_uris_into_tmp_only() {
        for line in [
            "resource_directory(\"file:///tmp/my%20dir/100%25/resources\"),",
            "resource_directory(\"file:/tmp/a%2\"),",
            "Some(\"file://localhost/tmp/x\"),",
            "accepts the resource location as <code>file:///</code>",
        ] {
            assert!(roots(line).is_empty(), "{line}: {:?}", roots(line));
        }
        assert_eq!(
            roots(&format!("\"file://{}x/fmu\"", MACHINE_ROOTS[0])),
            ["a file: URI into /work/"]
        );
        assert_eq!(
            roots("file://localhost/home/x"),
            ["a file: URI into /home/"]
        );
    }

    #[test]
    fn allowances_cover_only_their_text_in_their_file() {
        let line = "        let expect = Some(PathBuf::from(\"/tmp/my dir/100%/resources\"));";
        let mut used = vec![false; ALLOWANCES.len()];
        assert!(scan("crates/fmu-runtime/src/uri.rs", line, &mut used).is_empty());
        assert!(used[0]);
        let mut used = vec![false; ALLOWANCES.len()];
        assert_eq!(scan("src/fmi/model.rs", line, &mut used).len(), 1);
        assert!(!used[0]);
        let other = "PathBuf::from(\"/tmp/x\"); let y = \"/tmp/y\";";
        let mut used = vec![false; ALLOWANCES.len()];
        assert_eq!(
            scan("crates/fmu-runtime/src/uri.rs", other, &mut used).len(),
            1
        );
    }

    #[test]
    fn finds_names_of_outside_sources_in_any_case() {
        let text = format!(
            "A\n{}x/Model-Notes.md\nfrom shared/seed/ and the ride-standards\n",
            MACHINE_ROOTS[0]
        );
        let mut used = vec![false; ALLOWANCES.len()];
        let findings = scan("reference/README.md", &text, &mut used);
        let lines: Vec<usize> = findings.iter().map(|f| f.line).collect();
        assert_eq!(lines, [2, 2, 3, 3], "{findings:?}");
        assert!(findings[1].what.contains("model-notes"));
        assert!(scan("a.py", "# from ../../000_1dc1c7384f587a1d.txt", &mut used).len() == 1);
    }

    #[test]
    fn finds_links_that_leave_the_repository() {
        let mut used = vec![false; ALLOWANCES.len()];
        let bad = [
            (
                "reference/README.md",
                "see [the notes](../../shared/notes.md#eq-1)",
            ),
            ("README.md", "[paper](../paper.txt)"),
            ("docs/MODEL.md", "[n]: ../../x.md"),
            (
                "modelDescription/X.html",
                "<a href=\"../../outside.html\">x</a>",
            ),
            ("docs/a.md", "<img src='../../../fig.svg'>"),
        ];
        for (file, line) in bad {
            assert_eq!(scan(file, line, &mut used).len(), 1, "{file}: {line}");
        }
        let good = [
            (
                "reference/README.md",
                "[Conventions](../docs/MODEL.md#conventions)",
            ),
            (
                "README.md",
                "![Fig. 3a](docs/figures/fig3a_force_velocity.svg)",
            ),
            (
                "README.md",
                "[docs](https://example.org/../x) and [top](#layout)",
            ),
            (
                "docs/a.md",
                "[root](/docs/MODEL.md) and [x](<../README.md>)",
            ),
            (
                "src/lib.rs",
                "/// [`advanced`](Self::advanced) and [x](../../../y)",
            ),
        ];
        for (file, line) in good {
            assert!(scan(file, line, &mut used).is_empty(), "{file}: {line}");
        }
    }

    #[test]
    fn finds_rust_source_paths_that_leave_the_repository() {
        let mut used = vec![false; ALLOWANCES.len()];
        for (file, line) in [
            (
                "benches/fig9_sweep.rs",
                "#[path = \"../../outside/importer.rs\"]",
            ),
            ("tests/a.rs", "let t = include_str!(\"../../notes.toml\");"),
            ("build.rs", "include!(\"../x.rs\");"),
            (
                "src/a.rs",
                "const B: &[u8] = include_bytes!( \"../../data.bin\");",
            ),
        ] {
            assert_eq!(scan(file, line, &mut used).len(), 1, "{file}: {line}");
        }
        for (file, line) in [
            (
                "benches/fig9_sweep.rs",
                "#[path = \"../src/bin/fmu/importer.rs\"]",
            ),
            (
                "examples/common/mod.rs",
                "#[path = \"../../src/bin/fmu/importer.rs\"]",
            ),
            (
                "tests/model_description.rs",
                "include_str!(\"../build.rs\")",
            ),
            (
                "src/m.rs",
                "include!(concat!(env!(\"OUT_DIR\"), \"/decl.rs\"));",
            ),
            (
                "build/codegen.rs",
                "\"pub const X: &str = include_str!({xml_file:?});\"",
            ),
        ] {
            assert!(scan(file, line, &mut used).is_empty(), "{file}: {line}");
        }
    }

    #[test]
    fn heading_anchors_follow_github() {
        let markdown = "# The model\n## Eq. 6: peak velocity and its filter\n### k0\n\
                        ```\n# not a heading\n```\n## Symbols, units and signs\n### k0\n";
        let anchors = heading_anchors(markdown);
        for anchor in [
            "the-model",
            "eq-6-peak-velocity-and-its-filter",
            "k0",
            "k0-1",
            "symbols-units-and-signs",
        ] {
            assert!(anchors.contains(anchor), "{anchor} in {anchors:?}");
        }
        assert!(!anchors.contains("not-a-heading"));
        assert_eq!(
            section_citations("//! Conventions: docs/MODEL.md#hysteresis-sign."),
            [("docs/MODEL.md", "hysteresis-sign")]
        );
        let tracked: BTreeSet<String> = ["docs/MODEL.md".to_owned()].into();
        assert!(cited_file("src/physics/mr_damper.rs", "docs/MODEL.md", &tracked).is_some());
        assert!(cited_file("reference/README.md", "../docs/MODEL.md", &tracked).is_some());
        assert!(cited_file("README.md", "results/summary.md", &tracked).is_none());
    }
}
