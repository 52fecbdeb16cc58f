"""A ride study file (studies/*.toml) read with the keys, defaults and refusals of `cargo fmu ride`
(src/bin/fmu/ride/study.rs), and its runs in the same order: road class outermost, seed innermost."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

# The QuarterCar outputs a study reports unless it names its own `kpis`.
DEFAULT_KPIS = ("a_s_wk_rms", "tire_load_ratio_rms", "x_rel_rms", "x_rel_max_abs", "lift_off_time")
# ISO 8608's class letters, A = Road's `road_class` 1.
CLASS_LETTERS = "ABCDEFGH"

STUDY_KEYS = {
    "duration": True,
    "kpi_start_time": True,
    "communication_step": True,
    "road_classes": True,
    "speeds": True,
    "seeds": True,
    "controllers": True,
    "kpis": False,
    "road": False,
    "quarter_car": False,
}
CONTROLLER_KEYS = {"name": True, "control": True, "parameters": False}

# A parameter value keeps its TOML type (bool, int or float): the FMI type must match the variable's.
Value = bool | int | float


class StudyError(ValueError):
    """A study file that `cargo fmu ride` refuses too; the message names the key."""


@dataclass(frozen=True)
class Controller:
    name: str
    control: int
    parameters: dict[str, Value] = field(default_factory=dict)


@dataclass(frozen=True)
class RunPoint:
    """One run of a study: indices into its lists."""

    road_class: int
    speed: int
    controller: int
    seed: int


@dataclass(frozen=True)
class Study:
    duration: float
    kpi_start_time: float
    communication_step: float
    road_classes: list[str]
    speeds: list[float]
    seeds: list[int]
    controllers: list[Controller]
    kpis: list[str] = field(default_factory=lambda: list(DEFAULT_KPIS))
    road: dict[str, Value] = field(default_factory=dict)
    quarter_car: dict[str, Value] = field(default_factory=dict)

    @staticmethod
    def read(path: str | Path) -> Study:
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as e:
            raise StudyError(f"{path}: {e}") from None
        try:
            return Study.parse(text)
        except StudyError as e:
            raise StudyError(f"{path}: {e}") from None

    @staticmethod
    def parse(text: str) -> Study:
        try:
            table = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise StudyError(str(e)) from None
        _known_keys("the study", table, STUDY_KEYS)
        controllers = _list(table, "controllers", _controller)
        study = Study(
            duration=_real("duration", table["duration"]),
            kpi_start_time=_real("kpi_start_time", table["kpi_start_time"]),
            communication_step=_real("communication_step", table["communication_step"]),
            road_classes=_list(table, "road_classes", lambda k, v: _string(k, v)),
            speeds=_list(table, "speeds", _real),
            seeds=_list(table, "seeds", _integer),
            controllers=controllers,
            kpis=_list(table, "kpis", lambda k, v: _string(k, v)) if "kpis" in table else list(DEFAULT_KPIS),
            road=_parameters("road", table.get("road", {})),
            quarter_car=_parameters("quarter_car", table.get("quarter_car", {})),
        )
        study.check()
        return study

    def road_class_number(self, index: int) -> int:
        return CLASS_LETTERS.index(self.road_classes[index]) + 1

    def runs(self) -> list[RunPoint]:
        """Every combination in the order of the CSV's rows, whatever order the runs finish in."""
        return [
            RunPoint(c, s, k, e)
            for c in range(len(self.road_classes))
            for s in range(len(self.speeds))
            for k in range(len(self.controllers))
            for e in range(len(self.seeds))
        ]

    def steps(self) -> int:
        # Rust's f64::round rounds half away from zero; Python's round() to even.
        x = self.duration / self.communication_step
        return int(math.floor(x + 0.5))

    def describe(self, p: RunPoint) -> str:
        """The run's coordinates in words, for an error (as cargo fmu ride words them)."""
        speed = _rust_float(self.speeds[p.speed])
        if speed.endswith(".0"):
            speed = speed[:-2]  # Rust's Display of a whole f64 has no ".0"
        return (
            f"class {self.road_classes[p.road_class]} at {speed} m/s, "
            f"{self.controllers[p.controller].name}, seed {self.seeds[p.seed]}"
        )

    def check(self) -> None:
        for key in ("duration", "communication_step"):
            x = getattr(self, key)
            if not (x > 0.0 and math.isfinite(x)):
                raise StudyError(f"{key} = {_rust_float(x)}: must be a finite number > 0")
        steps = self.duration / self.communication_step
        if abs(steps - math.floor(steps + 0.5)) > 1e-9 * steps:
            raise StudyError(
                f"duration = {_rust_float(self.duration)} s is not a whole number of "
                f"communication_step = {_rust_float(self.communication_step)} s"
            )
        if not (0.0 <= self.kpi_start_time < self.duration):
            raise StudyError(
                f"kpi_start_time = {_rust_float(self.kpi_start_time)} s: must lie in [0, duration = "
                f"{_rust_float(self.duration)} s)"
            )
        for key in ("road_classes", "speeds", "seeds", "controllers", "kpis"):
            if not getattr(self, key):
                raise StudyError(f"{key}: the list is empty")
        for c in self.road_classes:
            if len(c) != 1 or c not in CLASS_LETTERS:
                raise StudyError(f'road_classes: "{c}" is not an ISO 8608 class ("A" to "H")')
        for s in self.speeds:
            if not (s > 0.0 and math.isfinite(s)):
                raise StudyError(f"speeds: {_rust_float(s)} m/s must be a finite number > 0")
        if any(b <= a for a, b in zip(self.speeds, self.speeds[1:])):
            raise StudyError("speeds: must increase (the plots draw lines through them)")
        for seed in self.seeds:
            if not -(2**31) <= seed < 2**31:
                raise StudyError(f"seeds: {seed} does not fit Road's 32-bit Integer")
        for c in self.controllers:
            if not -(2**31) <= c.control < 2**31:
                raise StudyError(f'controllers: "{c.name}": control = {c.control} does not fit a 32-bit Integer')
            if "control" in c.parameters:
                raise StudyError(f'controllers: "{c.name}": give control as its own key, not in parameters')
        _unique("road_classes", self.road_classes)
        _unique("controllers", [c.name for c in self.controllers])
        _unique("kpis", self.kpis)
        _unique("seeds", self.seeds)
        for key, owned in (("road_class", "road_classes"), ("speed", "speeds"), ("seed", "seeds")):
            if key in self.road:
                raise StudyError(f"road: {key} is set by the study's {owned}")
        for key in ("control", "kpi_start_time"):
            if key in self.quarter_car:
                raise StudyError(f"quarter_car: {key} is set by the study itself")

    def road_parameters(self, p: RunPoint) -> list[tuple[str, Value]]:
        """Road's parameters of a run, in the order cargo fmu ride sets them: the study's common ones
        by name, then the run's class, speed and seed."""
        return sorted(self.road.items()) + [
            ("road_class", self.road_class_number(p.road_class)),
            ("speed", float(self.speeds[p.speed])),
            ("seed", self.seeds[p.seed]),
        ]

    def car_parameters(self, p: RunPoint) -> list[tuple[str, Value]]:
        """QuarterCar's: the common ones a controller does not override, its own, then control and
        the KPI window."""
        c = self.controllers[p.controller]
        common = [(k, v) for k, v in sorted(self.quarter_car.items()) if k not in c.parameters]
        return (
            common
            + sorted(c.parameters.items())
            + [("control", c.control), ("kpi_start_time", float(self.kpi_start_time))]
        )


def _rust_float(x: float) -> str:
    from .csv_text import rust_float

    return rust_float(x)


def _known_keys(where: str, table: dict, keys: dict[str, bool]) -> None:
    for key in table:
        if key not in keys:
            raise StudyError(f"{where}: unknown field `{key}`, expected one of {', '.join(keys)}")
    for key, required in keys.items():
        if required and key not in table:
            raise StudyError(f"{where}: missing field `{key}`")


def _real(key: str, v) -> float:
    # As serde's f64: an integer is taken, a boolean or string is not.
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected a number")
    return float(v)


def _integer(key: str, v) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected an integer")
    if not -(2**63) <= v < 2**63:
        raise StudyError(f"{key}: {v} does not fit a 64-bit integer")
    return v


def _string(key: str, v) -> str:
    if not isinstance(v, str):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected a string")
    return v


def _list(table: dict, key: str, item) -> list:
    v = table[key]
    if not isinstance(v, list):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected a list")
    return [item(key, x) for x in v]


def _controller(key: str, v) -> Controller:
    if not isinstance(v, dict):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected a table")
    _known_keys(key, v, CONTROLLER_KEYS)
    return Controller(
        name=_string(f"{key}: name", v["name"]),
        control=_integer(f"{key}: control", v["control"]),
        parameters=_parameters(f"{key}: parameters", v.get("parameters", {})),
    )


def _parameters(key: str, v) -> dict[str, Value]:
    if not isinstance(v, dict):
        raise StudyError(f"{key}: invalid type {type(v).__name__}, expected a table")
    for name, x in v.items():
        if not isinstance(x, (bool, int, float)):
            raise StudyError(f"{key}: {name}: a parameter is a boolean, an integer or a number")
        if isinstance(x, int) and not isinstance(x, bool):
            _integer(f"{key}: {name}", x)
    return dict(v)


def _unique(key: str, items: list) -> None:
    for k, a in enumerate(items):
        if a in items[:k]:
            raise StudyError(f"{key}: {a!r} appears twice")
