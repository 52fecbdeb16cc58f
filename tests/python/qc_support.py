"""Helpers for the fmpy tests of QuarterCar.fmu (test_quarter_car.py).

- the FMU path: environment variable QUARTERCAR_FMU, default <repo>/fmu/QuarterCar.fmu;
- the reference data written by reference/quarter_car_reference.py (an
  independent scipy Radau solution of the model, see reference/README.md);
- a minimal co-simulation master on fmpy's FMU2Slave that reads every output
  after each doStep (the built-in road needs no inputs, so nothing is read late).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slave import Slave

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parents[1]
REFERENCE_DATA = REPO_ROOT / "reference" / "data"

STATES = ("x_s", "v_s", "x_u", "v_u", "v_m")

# The runs of reference/quarter_car_reference.py (RUNS there): FMU start values
# and duration. Everything else is at its default (modelDescription/QuarterCar.toml).
RUNS = {
    "passive_0.5A_12.5mm_1.2Hz": (dict(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=1.2), 4.0),
    "skyhook_25mm_1.2Hz": (dict(control=1, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "skyhook_25mm_10Hz": (dict(control=1, road_amplitude=0.025, road_frequency=10.0), 2.0),
}

# Defaults of QuarterCar.toml used in the derivations of the tests.
M_S, M_U, K_S, K_T, C_T = 288.9, 28.6, 19960.0, 155900.0, 100.0
I_MAX = 1.0
DEFAULT_TOLERANCE = 1e-6
# QuarterCar.html: the local error of every step is kept below `tolerance` relative
# to each state, absolute below these floors.
ERROR_FLOOR = dict(x_s=0.01, x_u=0.01, v_s=0.1, v_u=0.1, v_m=0.1)


def fmu_path() -> Path:
    configured = os.environ.get("QUARTERCAR_FMU")
    path = Path(configured) if configured else Path("fmu") / "QuarterCar.fmu"
    return path if path.is_absolute() else REPO_ROOT / path


def amplitude(y) -> float:
    """Response amplitude of a signal: max(max |y|, half its peak-to-peak)."""
    y = np.asarray(y, dtype=float)
    return float(max(np.max(np.abs(y)), 0.5 * (np.max(y) - np.min(y))))


# ---- reference data --------------------------------------------------------------


def load_csv(path: Path) -> np.ndarray:
    """A CSV of reference/data: '# ' comment lines, the last of which names the columns."""
    names = None
    with open(path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            names = line[1:].strip().split(",")
    data = np.loadtxt(path, delimiter=",", comments="#")
    return np.rec.fromarrays(data.T, names=names)


def reference(name: str) -> np.ndarray:
    return load_csv(REFERENCE_DATA / f"{name}.csv")


def reference_held_input(name: str) -> np.ndarray:
    return load_csv(REFERENCE_DATA / f"{name}_held_input_1ms.csv")


def reference_events(name: str):
    times, kinds = [], []
    with open(REFERENCE_DATA / f"{name}_events.csv") as fh:
        for line in fh:
            if line.startswith("#") or line.startswith("time"):
                continue
            t, kind, *_ = line.strip().split(",")
            times.append(float(t))
            kinds.append(kind)
    return np.array(times), kinds


def reference_accuracy(name: str) -> dict:
    """The reference's own accuracy (its difference to a re-run at rtol/10 and to BDF)."""
    return json.loads((REFERENCE_DATA / f"{name}_accuracy.json").read_text())


# ---- co-simulation master -----------------------------------------------------------

REAL_OUT = (
    "x_s",
    "v_s",
    "x_u",
    "v_u",
    "a_s",
    "a_u",
    "f",
    "i",
    "v_m",
    "x_rel",
    "v_rel",
    "f_tire",
    "x_road",
    "a_s_max",
    "a_s_min",
    "work_road",
    "dissipated_damper",
    "dissipated_tire",
    "energy",
)
INT_OUT = ("control_state", "branch", "internal_steps", "events")


@dataclass
class Run:
    t: np.ndarray
    out: dict

    def __getitem__(self, key):
        return self.t if key == "time" else self.out[key]


class QuarterCar(Slave):
    """One instance of QuarterCar.fmu with the given start values."""

    def __init__(self, path: Path, start_values: dict, name="qc"):
        super().__init__(path, start_values, name)
        self._real = self.vr(*REAL_OUT)
        self._int = self.vr(*INT_OUT)

    def read(self):
        vals = dict(zip(REAL_OUT, self.fmu.getReal(self._real)))
        vals.update(zip(INT_OUT, self.fmu.getInteger(self._int)))
        return vals


def run_fmu(start_values: dict, stop_time: float, h: float, path: Path | None = None) -> Run:
    """Built-in road, no inputs: outputs at t_k = k h (row 0 after initialization,
    row k+1 right after doStep(t_k, h))."""
    qc = QuarterCar(path or fmu_path(), start_values)
    n = int(round(stop_time / h))
    rows = [qc.read()]
    for k in range(n):
        qc.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        rows.append(qc.read())
    qc.free()
    out = {name: np.array([r[name] for r in rows]) for name in REAL_OUT + INT_OUT}
    return Run(np.arange(n + 1) * h, out)
