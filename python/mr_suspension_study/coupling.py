"""One coupled run of Road.fmu into QuarterCar.fmu through fmpy's FMU2Slave, with the calls of
`cargo fmu ride` (src/bin/fmu/ride/coupling.rs) in the same order and with the same arguments, so
the same binaries give the same KPIs bit for bit: Road's `x_r`, `v_r` into QuarterCar's inputs of
the same names at every communication point, and Road's `dv_r/dt` as the derivative of `v_r`.

The FMI functions are fmpy's (its loaded library and call checks); the value arrays are made once
per run instead of once per call, which is most of fmpy's cost per step. Any status other than OK
fails the run, as in cargo fmu ride."""

from __future__ import annotations

import threading
from ctypes import byref, c_double, c_int, c_uint
from dataclasses import dataclass

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CoSimulation,
    free,
)
from fmpy.logging import addLoggerProxy

from .fmus import Unpacked
from .study import Value



class RunError(RuntimeError):
    """A run that cannot complete: a bad parameter or an FMI call that did not return OK."""


class Model:
    """One FMU's loaded library and an FMI callback set that records its log, reused for the
    instances of the runs of one thread."""

    def __init__(self, fmu: Unpacked, instance_name: str):
        self.fmu = fmu
        self.slave = FMU2Slave(
            guid=fmu.guid,
            unzipDirectory=fmu.dir,
            modelIdentifier=fmu.model_identifier,
            instanceName=instance_name,
        )
        self.log: list[str] = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._record)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))

    def _record(self, component, instance_name, status, category, message):
        if status >= 3:
            self.log.append(message.decode("utf-8", "replace"))

    def instantiate(self):
        self.log.clear()
        s = self.slave
        uri = (self.fmu.dir / "resources").as_uri()
        # The arguments of cargo fmu ride's importer: co-simulation, not visible, logging off.
        s.component = s.fmi2Instantiate(
            s.instanceName.encode(), fmi2CoSimulation, self.fmu.guid.encode(), uri.encode(),
            byref(self.callbacks), 0, 0,
        )
        if not s.component:
            raise RunError(f"{self.fmu.model_identifier}: fmi2Instantiate failed: {self.log}")

    def free(self):
        if self.slave.component:
            self.slave.fmi2FreeInstance(self.slave.component)
            self.slave.component = None

    def check(self, what: str, call, *args) -> None:
        try:
            status = call(self.slave.component, *args)
        except FMICallException as e:
            status = e.status
        if status != 0:
            raise RunError(f"{self.fmu.model_identifier}: {what} returned status {status}: {self.log}")

    def set(self, name: str, value: Value) -> None:
        """Sets parameter `name` with the type its modelDescription declares."""
        who = self.fmu.model_identifier
        v = self.fmu.variables.get(name)
        if v is None:
            raise RunError(f"{who} has no variable {name} (its modelDescription.xml)")
        if v.causality != "parameter":
            raise RunError(f"{who}: {name} is a {v.causality} variable, not a parameter")
        vr = (c_uint * 1)(v.valueReference)
        s = self.slave
        if v.type == "Real" and not isinstance(value, bool):
            self.check(f"setting {name} = {value!r}", s.fmi2SetReal, vr, 1, (c_double * 1)(float(value)))
        elif v.type == "Integer" and isinstance(value, int) and not isinstance(value, bool):
            if not -(2**31) <= value < 2**31:
                raise RunError(f"{who}: {name} = {value} does not fit an Integer")
            self.check(f"setting {name} = {value!r}", s.fmi2SetInteger, vr, 1, (c_int * 1)(value))
        elif v.type == "Boolean" and isinstance(value, bool):
            self.check(f"setting {name} = {value!r}", s.fmi2SetBoolean, vr, 1, (c_int * 1)(int(value)))
        else:
            raise RunError(f"{who}: {name} is {v.type}, given {value!r}")

    def real(self, name: str) -> int:
        v = self.fmu.variables.get(name)
        if v is None:
            raise RunError(f"{self.fmu.model_identifier} has no variable {name} (its modelDescription.xml)")
        if v.type != "Real":
            raise RunError(f"{self.fmu.model_identifier}: {name} is not a Real")
        return v.valueReference


@dataclass
class Coupling:
    road_parameters: list[tuple[str, Value]]
    car_parameters: list[tuple[str, Value]]
    steps: int
    step: float
    outputs: list[str]


_models = threading.local()


def models(road: Unpacked, car: Unpacked) -> tuple[Model, Model]:
    """This thread's two models of these FMUs, loaded once."""
    key = (road.digest, car.digest)
    cached = getattr(_models, "by_fmus", None)
    if cached is None:
        cached = _models.by_fmus = {}
    if key not in cached:
        cached[key] = (Model(road, "road"), Model(car, "quarter car"))
    return cached[key]


def run(road_fmu: Unpacked, car_fmu: Unpacked, coupling: Coupling) -> list[float]:
    """The QuarterCar `outputs` at the end of the coupled run; RunError where it fails."""
    road, car = models(road_fmu, car_fmu)
    try:
        return _run(road, car, coupling)
    finally:
        car.free()
        road.free()


def _run(road: Model, car: Model, coupling: Coupling) -> list[float]:
    rs, cs = road.slave, car.slave
    rates = road_fmu_rates(road)
    road_y = (c_uint * 2)(road.real("x_r"), road.real("v_r"))
    car_u = (c_uint * 2)(car.real("x_r"), car.real("v_r"))
    v_r = (c_uint * 1)(road_y[1])
    car_v_r = (c_uint * 1)(car_u[1])
    order = (c_int * 1)(1)
    outputs = [car.real(name) for name in coupling.outputs]
    out_vr = (c_uint * len(outputs))(*outputs)
    y = (c_double * 2)()
    a = (c_double * 1)()
    n, h = coupling.steps, coupling.step
    stop = float(n) * h

    def initialize(model: Model, parameters):
        model.instantiate()
        for name, value in parameters:
            model.set(name, value)
        model.check("fmi2SetupExperiment", model.slave.fmi2SetupExperiment, 0, 0.0, 0.0, 1, stop)
        model.check("fmi2EnterInitializationMode", model.slave.fmi2EnterInitializationMode)

    initialize(road, coupling.road_parameters)
    initialize(car, coupling.car_parameters)
    # The road under the tire from the start, so the initial state sees it.
    road.check("fmi2GetReal", rs.fmi2GetReal, road_y, 2, y)
    car.check("fmi2SetReal", cs.fmi2SetReal, car_u, 2, y)
    road.check("fmi2ExitInitializationMode", rs.fmi2ExitInitializationMode)
    car.check("fmi2ExitInitializationMode", cs.fmi2ExitInitializationMode)
    # The loop calls the C functions fmpy loaded directly (its methods build arrays and wrap each
    # call) and checks each status itself.
    get_real, set_real = rs._functions["fmi2GetReal"], cs._functions["fmi2SetReal"]
    get_rate = rs._functions["fmi2GetRealOutputDerivatives"]
    set_rate = cs._functions["fmi2SetRealInputDerivatives"]
    car_step, road_step = cs._functions["fmi2DoStep"], rs._functions["fmi2DoStep"]
    rc, cc = rs.component, cs.component
    for k in range(n + 1):
        t = float(k) * h
        if get_real(rc, road_y, 2, y) != 0:
            raise _failed(road, "fmi2GetReal", t)
        if rates and get_rate(rc, v_r, 1, order, a) != 0:
            raise _failed(road, "fmi2GetRealOutputDerivatives", t)
        if set_real(cc, car_u, 2, y) != 0:
            raise _failed(car, "fmi2SetReal", t)
        if rates and set_rate(cc, car_v_r, 1, order, a) != 0:
            raise _failed(car, "fmi2SetRealInputDerivatives", t)
        if k == n:
            break
        if car_step(cc, t, h, 0) != 0:
            raise _failed(car, f"fmi2DoStep from t = {t!r} s", t)
        if road_step(rc, t, h, 0) != 0:
            raise _failed(road, f"fmi2DoStep from t = {t!r} s", t)
    values = (c_double * len(outputs))()
    car.check("fmi2GetReal", cs.fmi2GetReal, out_vr, len(outputs), values)
    car.check("fmi2Terminate", cs.fmi2Terminate)
    road.check("fmi2Terminate", rs.fmi2Terminate)
    return list(values)


def road_fmu_rates(road: Model) -> bool:
    """Whether Road gives output derivatives, which cargo fmu ride then passes on."""
    return road.fmu.max_output_derivative_order >= 1


def _failed(model: Model, what: str, t: float) -> RunError:
    return RunError(f"t = {t!r} s: {model.fmu.model_identifier}: {what} failed: {model.log}")
