"""One FMU instance on fmpy's FMU2Slave, initialized with start values of any
type and addressed by variable names: the slave the co-simulation masters and
the derivative tests drive."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Slave:
    """One FMU2Slave instance, initialized with the given start values; variables by name.
    `path` is the .fmu (unzipped once per process) or a directory it was unzipped to."""

    _unzipped: dict = {}

    def __init__(self, path, start_values=None, name=None, start_time=0.0, stop_time=None):
        key = str(path)
        if key not in Slave._unzipped:
            unzip = key if Path(key).is_dir() else extract(key)
            Slave._unzipped[key] = (read_model_description(key), unzip)
        self.md, unzip = Slave._unzipped[key]
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name or self.md.modelName,
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=float(start_time), stopTime=stop_time)
        self.fmu.enterInitializationMode()
        for pname, value in (start_values or {}).items():
            var = self.vars[pname]
            if var.type == "Real":
                self.fmu.setReal([var.valueReference], [float(value)])
            elif var.type == "Integer":
                self.fmu.setInteger([var.valueReference], [int(value)])
            elif var.type == "Boolean":
                self.fmu.setBoolean([var.valueReference], [bool(value)])
            else:
                raise TypeError(var.type)
        self.fmu.exitInitializationMode()

    def vr(self, *names):
        return [self.vars[n].valueReference for n in names]

    def get(self, names):
        """The Real variables `names`, as an array."""
        return np.array(self.fmu.getReal(self.vr(*names)))

    def set(self, **values):
        """Real variables by name."""
        self.fmu.setReal(self.vr(*values), [float(v) for v in values.values()])

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
