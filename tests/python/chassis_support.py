"""Builds the PythonFMU test FMUs (Chassis.fmu, Skyhook.fmu) and the FMU container of
Skyhook + MRDamper + Chassis with fmu-manipulation-toolbox, into a given directory.

PythonFMU FMUs run Python inside the importing process: they need a Python built with a shared
libpython, and numpy/scipy importable from it (the test virtual environment)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCES = HERE / "chassis_fmu"
BIN = Path(sys.executable).parent


def pythonfmu_build(script: Path, dest: Path, *options) -> Path:
    """`pythonfmu build -f script -d dest [options]`; returns the FMU path."""
    exe = BIN / "pythonfmu"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pythonfmu"]
    subprocess.run(cmd + ["build", "-f", str(script), "-d", str(dest), *options], check=True,
                   capture_output=True, text=True)
    model = {"chassis.py": "Chassis.fmu", "skyhook.py": "Skyhook.fmu"}[script.name]
    return dest / model


def build_chassis(dest: Path) -> Path:
    # --handle-state: fmi2Get/SetFMUstate, used by the implicit master's trial steps.
    return pythonfmu_build(SOURCES / "chassis.py", dest, "--handle-state")


def build_skyhook(dest: Path) -> Path:
    return pythonfmu_build(SOURCES / "skyhook.py", dest)


def container_description(step_size: float, road_amplitude: float, road_frequency: float) -> dict:
    """Sequential container: Skyhook, then MRDamper, then Chassis step one after the other, each
    with the outputs the previous ones have just computed (see docs/COSIMULATION.md)."""
    return {
        "name": "QuarterCarContainer.fmu",
        "sequential": True,
        "step_size": step_size,
        "auto_link": False,
        "auto_input": False,
        "auto_output": False,
        "fmu": ["Skyhook.fmu", "MRDamper.fmu", "Chassis.fmu"],
        "link": [
            ["Chassis.fmu", "v_s", "Skyhook.fmu", "v_s"],
            ["Chassis.fmu", "v_rel", "Skyhook.fmu", "v_rel"],
            ["Chassis.fmu", "v_rel", "MRDamper.fmu", "v"],
            ["Skyhook.fmu", "i", "MRDamper.fmu", "i"],
            ["MRDamper.fmu", "f", "Chassis.fmu", "f"],
        ],
        "output": [
            ["Chassis.fmu", "x_s", "x_s"],
            ["Chassis.fmu", "v_s", "v_s"],
            ["Chassis.fmu", "x_u", "x_u"],
            ["Chassis.fmu", "v_u", "v_u"],
            ["Chassis.fmu", "v_rel", "v_rel"],
            ["Chassis.fmu", "a_s", "a_s"],
            ["MRDamper.fmu", "f", "f"],
            ["MRDamper.fmu", "v_m", "v_m"],
            ["Skyhook.fmu", "i", "i"],
        ],
        "start": [
            ["Chassis.fmu", "road_amplitude", road_amplitude],
            ["Chassis.fmu", "road_frequency", road_frequency],
            ["MRDamper.fmu", "filter_start_steady", False],
        ],
    }


def build_container(dest: Path, chassis: Path, skyhook: Path, damper: Path, step_size: float,
                    road_amplitude: float, road_frequency: float, name="QuarterCarContainer") -> Path:
    """Build the container with the `fmucontainer` CLI in `dest` (which receives copies of the
    three FMUs and the JSON description)."""
    dest.mkdir(parents=True, exist_ok=True)
    for fmu in (chassis, skyhook, damper):
        if fmu.parent.resolve() != dest.resolve():
            shutil.copy(fmu, dest / fmu.name)
    desc = container_description(step_size, road_amplitude, road_frequency)
    desc["name"] = f"{name}.fmu"
    (dest / f"{name}.json").write_text(json.dumps(desc, indent=2))
    exe = BIN / "fmucontainer"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "fmu_manipulation_toolbox.cli.fmucontainer"]
    proc = subprocess.run(cmd + ["-fmu-directory", str(dest), "-container", f"{name}.json"],
                          capture_output=True, text=True)
    out = dest / f"{name}.fmu"
    if proc.returncode != 0 or not out.exists():
        raise RuntimeError(f"fmucontainer failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return out
