"""A minimal co-simulation master for MRDamper.fmu on fmpy's FMU2Slave.

Unlike fmpy's simulate_fmu, this master reads the outputs at a communication
point *after* it has set the inputs of that point (and, optionally, their
derivatives), so row k of a result belongs to t_k and to the inputs at t_k.
"""

from __future__ import annotations

import numpy as np

from slave import Slave

REAL_OUTPUTS = ("f", "v_m", "x", "a", "v_m_raw", "f_t", "v_h")
ALL_OUTPUTS = REAL_OUTPUTS + ("branch",)


class Damper(Slave):
    """One instance of MRDamper.fmu, initialized with the given parameters."""

    def __init__(self, unzip_dir, name="damper", parameters=None, start_time=0.0):
        super().__init__(unzip_dir, parameters, name, start_time=start_time)
        self._vr_in = self.vr("v", "i")
        self._vr_v = self.vr("v")
        self._vr_real = self.vr(*REAL_OUTPUTS)
        self._vr_branch = self.vr("branch")

    def set_inputs(self, v, i, dvdt=None):
        self.fmu.setReal(self._vr_in, [float(v), float(i)])
        if dvdt is not None:
            self.fmu.setRealInputDerivatives(self._vr_v, [1], [float(dvdt)])

    def read(self):
        values = dict(zip(REAL_OUTPUTS, self.fmu.getReal(self._vr_real)))
        values["branch"] = self.fmu.getInteger(self._vr_branch)[0]
        return values

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=float(t), communicationStepSize=float(h))

def empty_record(n):
    rec = {name: np.empty(n) for name in REAL_OUTPUTS}
    rec["branch"] = np.empty(n, dtype=int)
    return rec


def store(rec, k, values):
    for name, value in values.items():
        rec[name][k] = value


def run(damper, t, v, i, dvdt=None, k_start=0, k_stop=None):
    """Drive `damper` over the communication points t[k_start..k_stop-1]:
    at each t_k set v[k], i[k] (and dv/dt), read the outputs, then step to
    t_{k+1} (no step after the last point). Returns arrays of the outputs."""
    k_stop = len(t) if k_stop is None else k_stop
    i = np.broadcast_to(np.asarray(i, dtype=float), np.shape(t))
    rec = empty_record(k_stop - k_start)
    for n, k in enumerate(range(k_start, k_stop)):
        damper.set_inputs(v[k], i[k], None if dvdt is None else dvdt[k])
        store(rec, n, damper.read())
        if k + 1 < k_stop:
            damper.step(t[k], t[k + 1] - t[k])
    return rec


def advance(damper, t, v, i, k_stop, dvdt=None):
    """Set inputs and step from t_0 up to t_{k_stop} without recording."""
    i = np.broadcast_to(np.asarray(i, dtype=float), np.shape(t))
    for k in range(k_stop):
        damper.set_inputs(v[k], i[k], None if dvdt is None else dvdt[k])
        damper.step(t[k], t[k + 1] - t[k])
