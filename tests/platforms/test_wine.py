"""The win64 binaries run under wine through master.c built for Windows, against
the linux64 binaries run through the same master built for Linux, on the same
inputs (cases.py), from an FMU unpacked into a folder whose path has spaces and
non-ASCII characters, with a percent-encoded file:///C:/... resource URI.

MRDamper must agree to 1e-12 of each output's amplitude. QuarterCar's states
must agree to its solver tolerance as test_quarter_car.py's step-independence
test bounds two runs whose internal steps may differ: every step keeps its
local error below tol * max(|y|, floor) per state (QuarterCar.html), so
|y_win - y_linux| <= (N_win + N_linux) * tol * max(amplitude, floor), N the
internal steps of each run. Its other outputs are reported: the force and what
follows from it are a stiff function of the states (the damper's slope df/dv
reaches 1e5 N s/m near v_rel = 0), so they differ by more, relative to their
amplitudes, than the states do. The switch counts and control states must be
the same. Road's outputs must be bit-identical: it evaluates no function of
the C runtime (its sine, cosine and power are its own; docs/PLATFORMS.md).

What differs between the platforms is the C runtime's elementary functions
(docs/PLATFORMS.md). The measured differences are printed at the end of the
run and written to target/platforms/wine_vs_linux.txt."""

from __future__ import annotations

import os
import subprocess
import urllib.parse
import zipfile

import numpy as np
import pytest

import qc_support as qs
from cases import Case, cases, parse_output, variables
from conftest import MODELS, REPO_ROOT, WINE_REPORT, WORK, require, run, tool, windows_path

# Spaces and characters outside ASCII (and outside any ANSI code page together).
UNUSUAL_FOLDER = "FMU platform tests é ü Ω ✓"
MR_DAMPER_RELATIVE = 1e-12
CASES = cases()


@pytest.fixture(scope="session")
def unpacked(wine) -> dict:
    """Each FMU unpacked under C:\\<UNUSUAL_FOLDER>\\<model>, with an (empty) resources folder."""
    out = {}
    for model in MODELS:
        fmu = REPO_ROOT / "fmu" / f"{model}.fmu"
        if not fmu.is_file():
            pytest.fail(f"{fmu} is missing: run `cargo fmu` first", pytrace=False)
        folder = wine.drive_c / UNUSUAL_FOLDER / model
        with zipfile.ZipFile(fmu) as z:
            if f"binaries/win64/{model}.dll" not in z.namelist():
                require(f"{fmu.name} has no win64 binary (its cross toolchain was missing at `cargo fmu`)")
            z.extractall(folder)
        (folder / "resources").mkdir(exist_ok=True)
        out[model] = folder
    return out


def windows_uri(folder, wine) -> str:
    path = windows_path(folder, wine).replace("\\", "/")
    return "file:///" + urllib.parse.quote(path, safe="/:")


def linux_uri(folder) -> str:
    return "file://" + urllib.parse.quote(str(folder.resolve()), safe="/")


def run_master(command, case_file, env=None) -> str:
    done = subprocess.run(command + [str(case_file)], capture_output=True, text=True, env=env)
    assert done.returncode == 0, f"{command[0]} failed ({done.returncode}): {done.stderr[-2000:]}"
    return done.stdout


@pytest.mark.parametrize("case", CASES, ids=[f"{c.model}-{c.name}" for c in CASES])
def test_win64_under_wine_agrees_with_linux64(case: Case, masters, wine, unpacked):
    folder = unpacked[case.model]
    model_description = (folder / "modelDescription.xml").read_text()
    table = variables(model_description)
    reals = Case.outputs(table, "Real")
    integers = Case.outputs(table, "Integer")
    cases_dir = WORK / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    linux_case = cases_dir / f"{case.model}-{case.name}.linux.txt"
    windows_case = cases_dir / f"{case.model}-{case.name}.windows.txt"
    linux_case.write_text(case.file(model_description, linux_uri(folder / "resources")))
    windows_case.write_text(case.file(model_description, windows_uri(folder / "resources", wine)))

    so = folder / "binaries" / "linux64" / f"{case.model}.so"
    dll = windows_path(folder / "binaries" / "win64" / f"{case.model}.dll", wine)
    linux_out = run_master([str(masters["linux64"]), str(so)], linux_case)
    windows_out = run_master(
        [wine.loader, str(masters["win64"]), dll], windows_path(windows_case, wine), env=wine.env
    )
    lr, li = parse_output(linux_out, len(reals))
    wr, wi = parse_output(windows_out, len(reals))
    assert lr.shape == wr.shape == (case.steps + 1, len(reals)), (lr.shape, wr.shape)

    names = [v.name for v in reals]
    if case.model == "MRDamper":
        groups = {"outputs": {n: MR_DAMPER_RELATIVE for n in names}}
    elif case.model == "Road":
        groups = {"outputs (bit-identical)": {n: 0.0 for n in names}}
    else:
        tolerance = case.start_values.get("tolerance", float(table["tolerance"].start))
        steps = [v.name for v in integers].index("internal_steps")
        n_steps = int(li[-1, steps] + wi[-1, steps])
        groups = {"states": {}, "other outputs (reported)": {n: np.inf for n in names if n not in qs.STATES}}
        for k in qs.STATES:
            scale = qs.amplitude(lr[:, names.index(k)])
            groups["states"][k] = n_steps * tolerance * max(scale, qs.ERROR_FLOOR[k]) / scale
    relative = {}
    for j, name in enumerate(names):
        scale = qs.amplitude(lr[:, j])
        diff = float(np.max(np.abs(wr[:, j] - lr[:, j])))
        relative[name] = diff / scale if scale > 0 else (0.0 if diff == 0 else np.inf)
    identical = int(np.sum(np.all(wr == lr, axis=1)))
    line = f"{case.model} {case.name}: {identical}/{len(lr)} rows bit-identical"
    too_far = {}
    for label, bounds in groups.items():
        worst = max(bounds, key=relative.get)
        line += f"; {label}: worst {worst} {relative[worst]:.1e} of its amplitude"
        if np.isfinite(bounds[worst]):
            line += f" (bound {bounds[worst]:.1e})"
        too_far.update({n: relative[n] for n, bound in bounds.items() if relative[n] > bound})
    differing = [(v.name, li[-1, j], wi[-1, j]) for j, v in enumerate(integers)
                 if not np.array_equal(wi[:, j], li[:, j])]
    if differing:
        line += "; integers that differ: " + ", ".join(f"{n} (last {a} vs {b})" for n, a, b in differing)
    WINE_REPORT.append(line)
    print("\n" + line)
    assert not too_far, f"win64 off linux64 by more than the bound: {too_far} ({line})"
    if case.model == "Road":
        # Every bit, the sign of a zero included.
        same = lr.view(np.uint64) == wr.view(np.uint64)
        assert same.all(), f"{line}; first rows that differ: {np.flatnonzero(~same.all(axis=1))[:5]}"
        # The case is what it says: a profile that varies from row to row.
        x_r = lr[:, names.index("x_r")]
        assert np.unique(x_r).size > len(x_r) // 2, line
    # Switch counts and control states are the same on both; internal_steps is reported only.
    assert not [n for n, _, _ in differing if n != "internal_steps"], line


def test_resource_uri_decoding_runs_on_windows(masters, wine):
    """fmu-runtime's URI tests built for Windows and run under wine: among them one
    that makes a folder with spaces and non-ASCII characters and finds it through
    its percent-encoded file:///C:/... URI (crates/fmu-runtime/src/uri.rs)."""
    cargo = tool("cargo")
    targets = run("rustc", "--print", "target-libdir", "--target", "x86_64-pc-windows-gnu").stdout.strip()
    if not os.path.isdir(targets):
        require("the Rust target x86_64-pc-windows-gnu is not installed")
    env = dict(wine.env)
    env["CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUNNER"] = wine.loader
    # The stand-in of bcryptprimitives.dll (conftest.masters) on wine's DLL search path.
    env["WINEPATH"] = windows_path(masters["stand_in"].parent, wine)
    done = subprocess.run(
        [cargo, "test", "--release", "-p", "fmu-runtime", "--lib",
         "--target", "x86_64-pc-windows-gnu", "--", "uri", "--test-threads=1"],
        cwd=REPO_ROOT, env=env, capture_output=True, text=True,
    )
    output = done.stdout + done.stderr
    assert done.returncode == 0, output[-3000:]
    assert "uri::tests::a_windows_resource_uri_names_the_directory ... ok" in output, output
