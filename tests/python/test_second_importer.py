"""Both FMUs through a second, independent importer, compared with fmpy.

The second importer is tests/importers/rust_fmi (the CLI `rust_fmi_run`), a
small co-simulation master on the third-party Rust `fmi` crate (jondo2010/
rust-fmi): its own unzip, XML parser, library loading and C calls, nothing
shared with fmpy or with this repository's own importer. Its binary comes from
the environment variable RUST_FMI_RUN (set by ./test.sh) or else from
tests/importers/rust_fmi/run.sh, which builds it (installing libclang-dev
if needed).

Both importers load the same shared library and make the same calls with the
same doubles, so every number must be equal to the last bit. The two masters do
differ on purpose in one respect the FMI standard leaves to the master: the CLI
sets parameters before fmi2EnterInitializationMode (as fmpy's simulate_fmu does),
the fmpy masters of cosim.py and qc_support.py in Initialization Mode; the FMU
must not care.
"""

from __future__ import annotations

import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

import cosim
import qc_support

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parents[1]
RUN_SH = REPO_ROOT / "tests" / "importers" / "rust_fmi" / "run.sh"

H = 1e-3  # communication step of every run here


@pytest.fixture(scope="session")
def rust_fmi_run() -> Path:
    """The second importer's binary: $RUST_FMI_RUN, or built by run.sh."""
    configured = os.environ.get("RUST_FMI_RUN")
    if configured:
        path = Path(configured)
        if not path.is_absolute():
            path = REPO_ROOT / path
        if not os.access(path, os.X_OK):
            pytest.fail(f"RUST_FMI_RUN={configured} is not an executable", pytrace=False)
        return path
    proc = subprocess.run([str(RUN_SH)], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.fail(f"{RUN_SH} failed (exit {proc.returncode}):\n{proc.stderr}", pytrace=False)
    return Path(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="session")
def qc_path() -> Path:
    path = qc_support.fmu_path()
    if not path.is_file():
        pytest.fail(f"QuarterCar.fmu not found at {path}: build it with `cargo fmu`", pytrace=False)
    return path


def run_cli(binary: Path, fmu: Path, *args: str) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(binary), str(fmu), *args], capture_output=True, text=True)
    assert proc.returncode == 0, f"rust_fmi_run {fmu.name} {' '.join(args)} failed:\n{proc.stderr}"
    return proc


def read_result(text: str) -> dict[str, np.ndarray]:
    """The CLI's CSV: a header, then Reals in shortest round-trip form and Integers."""
    rows = list(csv.reader(text.splitlines()))
    header, body = rows[0], rows[1:]
    columns = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        is_int = all(c.lstrip("-").isdigit() for c in cells)
        columns[name] = np.array([int(c) for c in cells] if is_int else [float(c) for c in cells])
    return columns


def assert_identical(name: str, ours: np.ndarray, fmpy_values: np.ndarray) -> None:
    """Equal to the last bit (NaN equal to NaN); on failure say how far apart."""
    a = np.asarray(ours)
    b = np.asarray(fmpy_values)
    assert a.shape == b.shape, f"{name}: {a.shape} rows against fmpy's {b.shape}"
    same = a == b
    if a.dtype.kind == "f" and b.dtype.kind == "f":
        same |= np.isnan(a) & np.isnan(b)
    if same.all():
        return
    bad = np.flatnonzero(~same)
    k = bad[0]
    scale = np.maximum(np.abs(b[bad]).astype(float), 1e-300)
    rel = np.max(np.abs(a[bad] - b[bad]) / scale)
    pytest.fail(
        f"{name}: {bad.size} of {a.size} points differ from fmpy (first at row {k}: "
        f"{a[k].item()!r} against {b[k].item()!r}; max relative difference {rel:.3g})"
    )


# ---- the model description as each importer reads it ---------------------------

# FMI 2.0 default of `initial` where the XML leaves it out (the standard's table,
# which fmpy fills in and the `fmi` crate does not).
INITIAL_DEFAULT = {("input", "continuous"): "exact", ("input", "discrete"): "exact"}


@pytest.mark.parametrize("model", ["MRDamper", "QuarterCar"])
def test_model_description_read_alike(rust_fmi_run, fmu_path, qc_path, model):
    fmu = fmu_path if model == "MRDamper" else qc_path
    md = read_model_description(str(fmu))
    lines = [line.split("\t") for line in run_cli(rust_fmi_run, fmu, "--describe").stdout.splitlines()]
    head = {line[0]: line[1:] for line in lines if line[0] != "variable"}
    assert head["fmiVersion"] == [md.fmiVersion]
    assert head["modelName"] == [md.modelName] == [model]
    assert head["guid"] == [md.guid]
    assert head["coSimulation.modelIdentifier"] == [md.coSimulation.modelIdentifier]
    de = md.defaultExperiment
    expected_de = [None if x is None else float(x) for x in (de.startTime, de.stopTime, de.tolerance, de.stepSize)]
    assert [float(x) if x else None for x in head["defaultExperiment"]] == expected_de

    ours = [line[1:] for line in lines if line[0] == "variable"]
    assert [v[0] for v in ours] == [v.name for v in md.modelVariables], "variable list or order differs"
    for (name, vr, type_, causality, variability, initial, start), v in zip(ours, md.modelVariables):
        assert (int(vr), type_, causality, variability) == (v.valueReference, v.type, v.causality, v.variability), name
        assert (initial or INITIAL_DEFAULT.get((causality, variability))) == v.initial, name
        if v.start is None:
            assert start == "", name
        elif v.type == "Real":
            assert float(start) == float(v.start), name
        elif v.type == "Integer":
            assert int(start) == int(v.start), name
        else:
            assert start == v.start, name


# ---- MRDamper.fmu driven by a velocity table -------------------------------------

MR_RECORDED = cosim.ALL_OUTPUTS  # the outputs f, v_m and every calculated local
MR_CASES = {
    # the defaults
    "defaults": {},
    # a Real and two Booleans off their defaults: the setters of both types
    "mean_model_filter_from_zero": {"k4": 0.0, "hysteresis": False, "filter_start_steady": False, "f_c": 0.5},
}


@pytest.mark.parametrize("case", MR_CASES)
def test_mrdamper_sine_identical_to_fmpy(rust_fmi_run, fmu_path, unzip_dir, model_description, tmp_path, case):
    """2 s of v = 0.1 m/s sin(2 pi 2.5 Hz t) at i = 0.5 A in 1 ms steps."""
    parameters = MR_CASES[case]
    n = 2000
    t = np.arange(n + 1) * H
    v = 0.1 * np.sin(2 * np.pi * 2.5 * t)
    i = np.full_like(t, 0.5)
    table = tmp_path / "inputs.csv"
    # repr of a Python float: the shortest text that reads back as the same double
    rows = (",".join(repr(float(x)) for x in row) for row in zip(t, v, i))
    table.write_text("time,v,i\n" + "".join(f"{row}\n" for row in rows))

    def text(value):
        return str(value).lower() if isinstance(value, bool) else repr(float(value))

    args = [f"{name}={text(value)}" for name, value in parameters.items()]
    args += ["--step", repr(H), "--stop", repr(float(n * H)), "--input-csv", str(table), "--record", ",".join(MR_RECORDED)]
    ours = read_result(run_cli(rust_fmi_run, fmu_path, *args).stdout)

    damper = cosim.Damper(unzip_dir, parameters=parameters)
    rec = cosim.empty_record(n + 1)
    for k in range(n + 1):
        damper.set_inputs(v[k], i[k])
        cosim.store(rec, k, damper.read())
        if k < n:
            damper.step(k * H, H)  # t_k = k h and a constant h, as the CLI computes them
    damper.free()

    assert_identical("time", ours["time"], t)
    for name in MR_RECORDED:
        assert_identical(name, ours[name], rec[name])
    # not a trivial run: the force swings through the rebound and compression branches
    assert rec["f"].min() < -100.0 < 10.0 < rec["f"].max()
    assert np.unique(rec["branch"]).size == 2


# ---- QuarterCar.fmu alone on its built-in sine road -------------------------------


QC_CASES = {
    # skyhook (control = 1, its default) on a 25 mm / 1.2 Hz road
    "skyhook_25mm_1.2Hz": dict(road_amplitude=0.025, road_frequency=1.2, control=1),
    # an Integer and a Boolean off their defaults: passive 0.5 A, mean damper model
    "passive_mean_model": dict(road_amplitude=0.0125, road_frequency=2.5, control=0, i_passive=0.5, hysteresis=False),
}


@pytest.mark.parametrize("case", QC_CASES)
def test_quarter_car_builtin_road_identical_to_fmpy(rust_fmi_run, qc_path, case):
    """3 s on the built-in sine road in 1 ms steps."""
    start_values = QC_CASES[case]
    n = 3000

    def text(value):
        return str(value).lower() if isinstance(value, bool) else repr(value)

    args = [f"{name}={text(value)}" for name, value in start_values.items()]
    args += ["--step", repr(H), "--stop", repr(n * H)]
    ours = read_result(run_cli(rust_fmi_run, qc_path, *args).stdout)

    # fmpy: qc_support's instance (parameters set in Initialization Mode), every
    # variable of causality output read after initialization and after each step.
    qc = qc_support.QuarterCar(qc_path, start_values, name="fmpy")
    outputs = [v for v in qc.md.modelVariables if v.causality == "output"]
    assert list(ours)[1:] == [v.name for v in outputs], "the CLI's default columns are all outputs, in order"
    getters = {"Real": qc.fmu.getReal, "Integer": qc.fmu.getInteger, "Boolean": qc.fmu.getBoolean}
    rows = []
    for k in range(n + 1):
        rows.append([getters[v.type]([v.valueReference])[0] for v in outputs])
        if k < n:
            qc.fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    qc.free()
    theirs = np.array(rows, dtype=object).T

    assert_identical("time", ours["time"], np.arange(n + 1) * H)
    for v, column in zip(outputs, theirs):
        dtype = float if v.type == "Real" else int
        assert_identical(v.name, ours[v.name], column.astype(dtype))
    # not a trivial run: the road moved the car, the solver took at least a step per step
    assert np.ptp(ours["x_s"]) > 1e-3 and ours["internal_steps"][-1] >= n
