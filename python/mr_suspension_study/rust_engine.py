"""The rust engine: a run as `fmu ride ONE.toml --fmus DIR --threads 1`, the executable of
`cargo fmu ride` itself (the same C-API master in Rust), on a study file of that one run. The
executable and the two .fmu files come to the worker as bytes with the tasks (no shared filesystem)
and are written once per content into its temporary directory, as fmus.py unpacks the FMUs."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path

from .csv_text import FILE
from .study import RunPoint, Study, Value

# Where `cargo fmu` (or `cargo build --release --bin fmu`) leaves the executable, from the repository.
DEFAULT_BINARY = Path("target/release/fmu")
EXECUTABLE = "fmu"

_folders: dict[str, Path] = {}
_lock = threading.Lock()


def cached(files: dict[str, bytes], executable: str | None = None) -> Path:
    """A folder of this machine's temporary directory holding `files` (name: bytes), named by their
    SHA-256, made under a scratch name and renamed so the worker processes of one machine share it
    and never see half of it; `executable`: the one file made executable."""
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode() + b"\0" + hashlib.sha256(files[name]).digest())
    digest = h.hexdigest()
    with _lock:
        if digest not in _folders:
            folder = Path(tempfile.gettempdir()) / f"mr-suspension-study-{digest[:32]}"
            if not folder.is_dir():
                scratch = Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=folder.parent))
                for name, data in files.items():
                    (scratch / name).write_bytes(data)
                if executable is not None:
                    os.chmod(scratch / executable, 0o755)
                try:
                    os.rename(scratch, folder)
                except OSError:
                    shutil.rmtree(scratch, ignore_errors=True)  # another process was first
            _folders[digest] = folder
        return _folders[digest]


def _toml_value(v: Value | str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)  # the shortest digits that read back to the same double; inf and nan as TOML's
    # JSON's escapes of a string without ensure_ascii are TOML's basic string's.
    return json.dumps(v, ensure_ascii=False)


def _inline_table(table: dict[str, Value]) -> str:
    return "{ " + ", ".join(f"{_toml_value(k)} = {_toml_value(v)}" for k, v in table.items()) + " }"


def one_run_study(study: Study, p: RunPoint) -> str:
    """The study file of run `p` alone: its class, speed, controller and seed, and the study's other
    keys, each value with its TOML type, so cargo fmu ride sets the run's parameters as in the study."""
    c = study.controllers[p.controller]
    controller = {"name": c.name, "control": c.control}
    lines = [
        f"duration = {_toml_value(study.duration)}",
        f"kpi_start_time = {_toml_value(study.kpi_start_time)}",
        f"communication_step = {_toml_value(study.communication_step)}",
        f"road_classes = [{_toml_value(study.road_classes[p.road_class])}]",
        f"speeds = [{_toml_value(study.speeds[p.speed])}]",
        f"seeds = [{_toml_value(study.seeds[p.seed])}]",
        "kpis = [" + ", ".join(_toml_value(k) for k in study.kpis) + "]",
        f"road = {_inline_table(study.road)}",
        f"quarter_car = {_inline_table(study.quarter_car)}",
        "controllers = [{ "
        + ", ".join(f"{k} = {_toml_value(v)}" for k, v in controller.items())
        + f", parameters = {_inline_table(c.parameters)} }}]",
    ]
    return "\n".join(lines) + "\n"


class RunError(Exception):
    """A run cargo fmu ride stopped at; the message is its own."""


def run(study: Study, p: RunPoint, binary: bytes, road: bytes, car: bytes) -> tuple[list[float], float]:
    """Run `p` through the executable `binary`: its KPIs and the seconds the process took."""
    exe = cached({EXECUTABLE: binary}, executable=EXECUTABLE) / EXECUTABLE
    fmu_dir = cached({"Road.fmu": road, "QuarterCar.fmu": car})
    with tempfile.TemporaryDirectory(prefix="mr-suspension-study-run.") as tmp:
        study_file = Path(tmp) / "run.toml"
        study_file.write_text(one_run_study(study, p))
        results = Path(tmp) / "ride"
        started = time.perf_counter()
        done = subprocess.run(
            [str(exe), "ride", str(study_file), "--fmus", str(fmu_dir), "--results", str(results), "--threads", "1"],
            cwd=tmp,
            capture_output=True,
            text=True,
        )
        seconds = time.perf_counter() - started
        if done.returncode != 0:
            lines = [line for line in done.stderr.splitlines() if line.strip()]
            message = lines[-1] if lines else f"fmu ride exited with status {done.returncode}"
            raise RunError(message.removeprefix("error: "))
        with open(results / FILE, newline="") as f:
            (row,) = list(csv.DictReader(f))
        return [float(row[k]) for k in study.kpis], seconds
