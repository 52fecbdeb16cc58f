"""Co-simulation of MRDamper.fmu with the damper-less quarter car Chassis.fmu (PythonFMU) and a
skyhook current law on the master side, on fmpy's FMU2Slave API.

Two coupling schemes, both with a constant communication step h, t_k = k h:

explicit (`run_explicit`)
    At t_k: read the chassis outputs (v_s, v_rel), compute the skyhook current i_k (eq. 8),
    set the damper's v = v_rel(t_k) and i_k, read its force f_k = f(v_k, i_k), set the chassis'
    f = f_k, then step both FMUs from t_k to t_{k+1}. Both FMUs step from the same data of t_k
    (Jacobi, i.e. parallel, stepping); the damper's direct feedthrough v -> f is resolved at the
    communication point, in causal order (chassis output -> damper -> chassis input). Because the
    damper's outputs at t_k depend only on its inputs at t_k and its state committed at t_k, this
    is the same as Gauss-Seidel with the damper first. The chassis holds f_k over the step.

linearly implicit (`run_implicit`)
    As explicit, but the force held over the step is the damper's force at the *end* of the step,
    linearized at t_k:  F = f_k + c (v_{k+1} - v_k),  c = df/dv from the damper's directional
    derivative (fmi2GetDirectionalDerivative(f; v)). The chassis is linear in its force input, so
    v_{k+1}(F) = v_pred + S (F - f_k), where v_pred is the chassis' v_rel after a step with f_k and
    S = dv_{k+1}/dF its sensitivity over one step. Solving the linear equation gives
        F = f_k + c (v_pred - v_k) / (1 - c S).
    v_pred comes from a trial step of the chassis that is rolled back with fmi2GetFMUstate /
    fmi2SetFMUstate; S from two such trial steps (once per step size: the chassis is linear and
    time invariant; for a nonlinear chassis one would probe at every step). For f = c v against
    a free mass m this is the backward-Euler step v_{k+1} = v_k / (1 + c h / m): stable for any h.

The skyhook law is QuarterCar.fmu's eq. 8, evaluated at each communication point:
i = min(k_sky |v_s|, i_max) while v_s (v_s - v_u) >= 0, i.e. v_s v_rel <= 0, else 0.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

# The paper's quarter car (QuarterCar.toml defaults).
M_S, M_U, K_S, K_T, C_T = 288.9, 28.6, 19960.0, 155900.0, 100.0
M_EFF = M_S * M_U / (M_S + M_U)  # mass the damper force accelerates the relative motion with
K_SKY, I_MAX = 7.0, 1.0

CHASSIS_OUT = ("x_s", "v_s", "x_u", "v_u", "v_rel", "a_s", "a_u")
RECORD = CHASSIS_OUT + ("f", "i", "dfdv", "v_m", "branch")


def skyhook_current(v_s: float, v_rel: float, k_sky: float = K_SKY, i_max: float = I_MAX) -> float:
    """Eq. 8 as QuarterCar.fmu implements it: on while v_s (v_s - v_u) >= 0 (v_rel = v_u - v_s)."""
    return min(k_sky * abs(v_s), i_max) if -v_s * v_rel >= 0.0 else 0.0


class Slave:
    """One FMU2Slave instance, initialized with the given start values; variables by name."""

    _unzipped: dict = {}

    def __init__(self, path, start_values=None, name=None, start_time=0.0, stop_time=None):
        key = str(path)
        if key not in Slave._unzipped:
            Slave._unzipped[key] = (read_model_description(key), extract(key))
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

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


@dataclass
class Result:
    h: float
    t: np.ndarray
    out: dict
    wall: float = 0.0
    info: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.t if key == "time" else self.out[key]


def chassis_parameters(road_amplitude, road_frequency):
    return dict(road_amplitude=road_amplitude, road_frequency=road_frequency)


# MRDamper.fmu's filter starts at rest at zero, as QuarterCar.fmu's (v_m_start = 0).
DAMPER_PARAMETERS = dict(filter_start_steady=False)


class _Coupled:
    def __init__(self, chassis_path, damper_path, road_amplitude, road_frequency, stop_time, dfdv="directional"):
        self.chassis = Slave(chassis_path, chassis_parameters(road_amplitude, road_frequency), "chassis")
        self.damper = Slave(damper_path, DAMPER_PARAMETERS, "damper", stop_time=None)
        self.c_out = self.chassis.vr(*CHASSIS_OUT)
        self.c_f = self.chassis.vr("f")
        self.c_vrel = self.chassis.vr("v_rel")
        self.d_in = self.damper.vr("v", "i")
        self.d_v = self.damper.vr("v")
        self.d_f = self.damper.vr("f")
        self.d_fvm = self.damper.vr("f", "v_m")
        self.d_branch = self.damper.vr("branch")
        if dfdv == "directional" and not self.damper.md.coSimulation.providesDirectionalDerivative:
            raise RuntimeError("MRDamper.fmu does not declare providesDirectionalDerivative")
        self.dfdv_mode = dfdv

    def slope(self, v, f):
        """df/dv of the damper at its inputs now set."""
        if self.dfdv_mode == "directional":
            return float(self.damper.fmu.getDirectionalDerivative(self.d_f, self.d_v, [1.0])[0])
        if self.dfdv_mode == "fd":  # central difference on the inputs; state untouched (outputs are
            dv = 1e-7  # functions of the inputs set and the committed state)
            fmu = self.damper.fmu
            fmu.setReal(self.d_v, [v + dv])
            fp = fmu.getReal(self.d_f)[0]
            fmu.setReal(self.d_v, [v - dv])
            fm = fmu.getReal(self.d_f)[0]
            fmu.setReal(self.d_v, [v])
            return (fp - fm) / (2 * dv)
        return float("nan")

    def free(self):
        self.chassis.free()
        self.damper.free()


def _run(chassis_path, damper_path, h, stop_time, road_amplitude, road_frequency, implicit, dfdv, theta=1.0,
         record_branch=False, input_derivative=False):
    n = int(round(stop_time / h))
    cp = _Coupled(chassis_path, damper_path, road_amplitude, road_frequency, stop_time, dfdv)
    cf, df = cp.chassis.fmu, cp.damper.fmu
    rec = np.empty((n + 1, len(RECORD)))
    S = None
    t0 = _time.perf_counter()
    try:
        for k in range(n + 1):
            t = k * h
            x_s, v_s, x_u, v_u, v, a_s, a_u = cf.getReal(cp.c_out)
            i = skyhook_current(v_s, v)
            df.setReal(cp.d_in, [v, i])
            if input_derivative and k > 0:  # dv/dt at t_k from the chassis, with the force of the last step
                df.setRealInputDerivatives(cp.d_v, [1], [a_u - a_s])
            f, v_m = df.getReal(cp.d_fvm)
            c = cp.slope(v, f) if (implicit or dfdv != "none") else float("nan")
            F = f
            if implicit and k < n:
                state = cf.getFMUstate()
                if S is None:  # sensitivity of v_rel(t + h) to the held force, once per h
                    probe = []
                    for trial in (0.0, 1000.0):
                        cf.setReal(cp.c_f, [trial])
                        cf.doStep(t, h)
                        probe.append(cf.getReal(cp.c_vrel)[0])
                        cf.setFMUstate(state)
                    S = (probe[1] - probe[0]) / 1000.0
                cf.setReal(cp.c_f, [f])
                cf.doStep(t, h)
                v_pred = cf.getReal(cp.c_vrel)[0]
                cf.setFMUstate(state)
                cf.freeFMUstate(state)
                F = f + theta * c * (v_pred - v) / (1.0 - theta * c * S)
            cf.setReal(cp.c_f, [F])
            rec[k] = cf.getReal(cp.c_out) + [F, i, c, v_m, df.getInteger(cp.d_branch)[0] if record_branch else 0]
            if k < n:
                cf.doStep(t, h)
                df.doStep(t, h)
            if not np.isfinite(rec[k][:8]).all() or abs(rec[k][4]) > 1e3:  # diverged
                rec[k + 1 :] = np.nan
                break
    finally:
        wall = _time.perf_counter() - t0
        cp.free()
    out = {name: rec[:, j] for j, name in enumerate(RECORD)}
    return Result(h, np.arange(n + 1) * h, out, wall, dict(S=S, implicit=implicit))


def run_explicit(chassis_path, damper_path, h, stop_time, road_amplitude=0.025, road_frequency=1.2, dfdv="none",
                 record_branch=False, input_derivative=False):
    """Explicit coupling; `dfdv` ("none", "fd", "directional") records df/dv as well."""
    return _run(chassis_path, damper_path, h, stop_time, road_amplitude, road_frequency, False, dfdv,
                record_branch=record_branch, input_derivative=input_derivative)


def run_implicit(chassis_path, damper_path, h, stop_time, road_amplitude=0.025, road_frequency=1.2, dfdv="directional",
                 theta=1.0, input_derivative=False, record_branch=False):
    """Linearly implicit coupling with df/dv from the damper (directional derivative or "fd")."""
    return _run(chassis_path, damper_path, h, stop_time, road_amplitude, road_frequency, True, dfdv, theta,
                record_branch=record_branch, input_derivative=input_derivative)


# ---- the reference: QuarterCar.fmu on its built-in road ---------------------------------------

COMPARED = ("x_s", "v_s", "x_u", "v_u", "a_s", "f")


def run_quarter_car(path, h, stop_time, road_amplitude=0.025, road_frequency=1.2, tolerance=1e-9):
    """QuarterCar.fmu (skyhook, k_sky 7, i_max 1) with outputs at t_k = k h."""
    qc = Slave(path, dict(control=1, k_sky=K_SKY, i_max=I_MAX, road_amplitude=road_amplitude,
                          road_frequency=road_frequency, tolerance=tolerance), "qc")
    names = COMPARED + ("v_rel", "i", "v_m", "branch", "control_state")
    vrs = qc.vr(*names[:-2])
    vr_cs = qc.vr("branch", "control_state")
    n = int(round(stop_time / h))
    rows = np.empty((n + 1, len(names)))
    for k in range(n + 1):
        rows[k, :-2] = qc.fmu.getReal(vrs)
        rows[k, -2:] = qc.fmu.getInteger(vr_cs)
        if k < n:
            qc.fmu.doStep(k * h, h)
    qc.free()
    return Result(h, np.arange(n + 1) * h, {name: rows[:, j] for j, name in enumerate(names)})


def amplitude(y) -> float:
    y = np.asarray(y, dtype=float)
    return float(max(np.max(np.abs(y)), 0.5 * (np.max(y) - np.min(y))))


SMOOTH = ("x_s", "v_s", "x_u")  # continuously differentiable through the switches


def errors(run: Result, ref: Result, names=COMPARED, t_from=0.0) -> dict:
    """Differences at the common communication points (t >= t_from), relative to the reference's
    amplitude of each signal: {name: (max, rms)}. `ref` may have a finer step (an integer divisor
    of run.h). The maximum of v_u, a_s and f measures only how far a switch has moved (they jump
    there); their RMS measures the trajectory."""
    ratio = int(round(run.h / ref.h))
    n = len(run.t)
    out = {}
    for name in names:
        r = ref[name][::ratio][:n]
        y = run[name][: len(r)]
        sel = run.t[: len(r)] >= t_from - 1e-12
        e = np.abs(y - r)[sel]
        amp = amplitude(r)
        if not np.isfinite(e).all():
            out[name] = (float("inf"), float("inf"))
        else:
            out[name] = (float(np.max(e) / amp), float(np.sqrt(np.mean(e**2)) / amp))
    return out


def summary(err: dict) -> tuple:
    """(largest max error of the smooth states, largest RMS error of all signals)."""
    return max(err[n][0] for n in SMOOTH if n in err), max(e[1] for e in err.values())


