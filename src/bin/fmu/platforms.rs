//! The binaries every `.fmu` carries: the library cargo built for this Linux
//! host (linux64), and the Windows (win64) and macOS (darwin64) builds where
//! their cross toolchains are present. docs/PLATFORMS.md says how each one is
//! built and checked.

use fmu_runtime::packaging::Platform;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The library's name as cargo writes it, without prefix and extension.
const CRATE_LIBRARY: &str = "mr_suspension";

/// A platform built from this host by cross-compiling.
struct Cross {
    platform: Platform,
    /// The cargo subcommand that builds it.
    subcommand: &'static str,
    /// The `--target` of that build.
    cargo_target: &'static str,
    /// Rust targets it needs installed, and the command that installs them.
    rust_targets: &'static [&'static str],
    rustup: &'static str,
    /// Programs it needs on the PATH, each with the way to get it.
    programs: &'static [Program],
    /// The library's file name in `target/<cargo_target>/release/`.
    library: &'static str,
    /// Extra environment of the build.
    env: &'static [(&'static str, &'static str)],
}

struct Program {
    /// What is looked for: a program on the PATH, or a Python module.
    need: Need,
    how: &'static str,
}

enum Need {
    OnPath(&'static str),
    /// A program on the PATH or, failing that, a module of the PATH's python3.
    OnPathOrPythonModule(&'static str, &'static str),
}

/// The install name of the macOS library: without one, the linker records the
/// absolute path it wrote the file to, a folder of this build machine.
const DARWIN_INSTALL_NAME: &str = "-C link-arg=-Wl,-install_name,@rpath/libmr_suspension.dylib";

const DARWIN_DEPLOYMENT_TARGET: &str = "11.0";

const CROSS: [Cross; 2] = [
    Cross {
        platform: Platform::Win64,
        subcommand: "build",
        cargo_target: "x86_64-pc-windows-gnu",
        rust_targets: &["x86_64-pc-windows-gnu"],
        rustup: "rustup target add x86_64-pc-windows-gnu",
        programs: &[Program {
            need: Need::OnPath("x86_64-w64-mingw32-gcc"),
            how: "apt-get install gcc-mingw-w64-x86-64",
        }],
        library: "mr_suspension.dll",
        env: &[],
    },
    Cross {
        platform: Platform::Darwin64,
        subcommand: "zigbuild",
        // cargo-zigbuild builds both Apple targets and merges them into one
        // universal (fat) library.
        cargo_target: "universal2-apple-darwin",
        rust_targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        rustup: "rustup target add x86_64-apple-darwin aarch64-apple-darwin",
        programs: &[
            Program {
                need: Need::OnPath("cargo-zigbuild"),
                how: "pip install cargo-zigbuild",
            },
            Program {
                need: Need::OnPathOrPythonModule("zig", "ziglang"),
                how: "pip install ziglang",
            },
        ],
        library: "libmr_suspension.dylib",
        env: &[
            // The oldest macOS the library loads on. Without it zig's linker
            // records its own default, a recent release. 11.0 is the first
            // with Apple Silicon, and the oldest zig links for.
            ("MACOSX_DEPLOYMENT_TARGET", DARWIN_DEPLOYMENT_TARGET),
            (
                "CARGO_TARGET_X86_64_APPLE_DARWIN_RUSTFLAGS",
                DARWIN_INSTALL_NAME,
            ),
            (
                "CARGO_TARGET_AARCH64_APPLE_DARWIN_RUSTFLAGS",
                DARWIN_INSTALL_NAME,
            ),
        ],
    },
];

/// A platform left out: what of its toolchain is missing, each with the
/// command that installs it.
pub struct Skipped {
    pub platform: Platform,
    pub missing: Vec<(String, &'static str)>,
}

impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let missing: Vec<String> = self
            .missing
            .iter()
            .map(|(what, how)| format!("{what} (`{how}`)"))
            .collect();
        write!(
            f,
            "skipped {}: missing {}; tests/platforms/install.sh installs every cross toolchain (docs/PLATFORMS.md)",
            self.platform.folder(),
            missing.join(", ")
        )
    }
}

pub struct Binaries {
    pub libraries: Vec<(Platform, PathBuf)>,
    pub skipped: Vec<Skipped>,
}

/// Where cargo put this executable's build: `<target dir>/release/fmu`.
fn target_dir() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .ok_or_else(|| format!("{} has no target directory", exe.display()))
}

/// The shared library cargo built next to this executable.
fn host_library() -> Result<PathBuf, String> {
    // cargo writes the library a binary depends on into deps/ and copies it
    // up beside the binary only on `cargo build`: the copy beside it can be stale.
    let lib = target_dir()?.join("release").join("deps").join(format!(
        "{}{CRATE_LIBRARY}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
    if lib.exists() {
        Ok(lib)
    } else {
        Err(format!(
            "{} is missing: run this through `cargo fmu`, which builds it",
            lib.display()
        ))
    }
}

/// The PATH of the cross builds: the project's Python environment first,
/// where ./test.sh installs zig and cargo-zigbuild.
fn search_path() -> OsString {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(".venv")
        .join("bin");
    let mut dirs = vec![venv];
    if let Some(path) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&path));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

fn on_path(program: &str, path: &OsString) -> bool {
    std::env::split_paths(path).any(|dir| dir.join(program).is_file())
}

fn python_has(module: &str, path: &OsString) -> bool {
    Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .env("PATH", path)
        .output()
        .is_ok_and(|out| out.status.success())
}

fn installed_rust_targets() -> Vec<String> {
    let sysroot = Command::new("rustc")
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
    let Some(rustlib) = sysroot.map(|s| s.join("lib").join("rustlib")) else {
        return Vec::new();
    };
    std::fs::read_dir(rustlib)
        .map(|dir| {
            dir.filter_map(Result::ok)
                .filter(|e| e.path().join("lib").is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// What of `cross`'s toolchain is missing here.
fn missing(cross: &Cross, targets: &[String], path: &OsString) -> Skipped {
    let mut missing = Vec::new();
    for target in cross.rust_targets {
        if !targets.iter().any(|have| have == target) {
            missing.push((format!("the Rust target {target}"), cross.rustup));
        }
    }
    for program in cross.programs {
        match program.need {
            Need::OnPath(name) => {
                if !on_path(name, path) {
                    missing.push((name.to_owned(), program.how));
                }
            }
            Need::OnPathOrPythonModule(name, module) => {
                if !on_path(name, path) && !python_has(module, path) {
                    missing.push((format!("{name} (or Python's {module})"), program.how));
                }
            }
        }
    }
    Skipped {
        platform: cross.platform,
        missing,
    }
}

fn build(cross: &Cross, target_dir: &Path, path: &OsString) -> Result<PathBuf, String> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    println!(
        "building {} ({}) ...",
        cross.platform.folder(),
        cross.cargo_target
    );
    let started = Instant::now();
    let out = Command::new(cargo)
        .arg(cross.subcommand)
        .args([
            "--release",
            "--lib",
            "--quiet",
            "--target",
            cross.cargo_target,
        ])
        .arg("--manifest-path")
        .arg(&manifest)
        .arg("--target-dir")
        .arg(target_dir)
        .envs(cross.env.iter().copied())
        .env("PATH", path)
        .output()
        .map_err(|e| format!("{}: {e}", cross.platform.folder()))?;
    if !out.status.success() {
        return Err(format!(
            "the {} build failed:\n{}",
            cross.platform.folder(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let library = target_dir
        .join(cross.cargo_target)
        .join("release")
        .join(cross.library);
    if !library.is_file() {
        return Err(format!("{} was not built", library.display()));
    }
    println!(
        "built {} in {:.0} s",
        library.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(library)
}

/// The host's library, and the cross builds unless `host_only` (each where
/// its toolchain is present; the others are reported as skipped).
pub fn build_all(host_only: bool) -> Result<Binaries, String> {
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        return Err("cargo fmu packages from an x86_64 Linux host".into());
    }
    let mut binaries = Binaries {
        libraries: vec![(Platform::Linux64, host_library()?)],
        skipped: Vec::new(),
    };
    if host_only {
        return Ok(binaries);
    }
    let target_dir = target_dir()?;
    let path = search_path();
    let targets = installed_rust_targets();
    for cross in &CROSS {
        let skipped = missing(cross, &targets, &path);
        if skipped.missing.is_empty() {
            let library = build(cross, &target_dir, &path)?;
            binaries.libraries.push((cross.platform, library));
        } else {
            binaries.skipped.push(skipped);
        }
    }
    Ok(binaries)
}
