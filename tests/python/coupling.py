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

implicit, end-of-step force (`run_implicit`, the recommended one)
    Backward Euler on the coupling: the force held over [t_k, t_{k+1}] is the damper's force at
    the *end* of the step, F = f(v_{k+1}, i(v_{k+1})), with the skyhook current evaluated there too.
    Order: the damper steps first (its outputs at t_{k+1} are then functions of the inputs set at
    t_{k+1}, so the master may iterate on them); the chassis is linear in its held force, so one
    rolled-back trial step with the last force F_{k-1} gives v_pred, v_s_pred and
        v_{k+1}(F) = v_pred + S (F - F_{k-1}),   v_s,{k+1}(F) = v_s_pred + S_s (F - F_{k-1})
    (S, S_s from two trial steps, once per step size). The master then solves the scalar equation
        g(V) = V - v_pred - S (f(V, i(V)) - F_{k-1}) = 0
    for the end-of-step velocity V by Newton's method with df/dv from the damper's directional
    derivative (each Newton step is a linearly implicit step), safeguarded by bisection. Because
    the damper dissipates (df/dv > 0, S < 0), g increases with V except where the damper switches:
    - the skyhook current jumps *up* in force across V = 0 (semi-active: on on the side that
      opposes v_s). If the bracket closes on that jump, no velocity balances the force: the
      damper is locked (discrete Filippov sliding, as QuarterCar.fmu's lock): V = 0 and the chassis
      gets the force that holds V = 0, F = F_{k-1} - v_pred / S, which lies between the forces of
      the two sides; the recorded current is the duty-cycle weight of an on-off switch giving F.
    - the hysteresis branch jumps *down* in force where the damper's relay flips (V turning back
      from its last extreme). Newton from the predicted velocity can then land on a spurious
      sign change. So the bracket is anchored at V = v_k (where, the velocity unchanged, the relay
      keeps its branch): g(v_k) says on which side of v_k the solution lies, and the search stays
      on that side. Downward jumps cannot be the limit of a closing bracket, so what it converges
      to is a root or the skyhook lock.
    Then the chassis steps with F. Cost per step: two chassis steps and 2-6 damper evaluations
    (fmi2SetReal, fmi2GetReal, fmi2GetDirectionalDerivative). For f = c v against a free mass m
    this is v_{k+1} = v_k / (1 + c h / m): stable for any h, first order.

linearly implicit at t_k (`run_linearized`, kept for comparison)
    As explicit, but the force held over the step is linearized at t_k:  F = f_k + c (v_{k+1} - v_k),
    c = df/dv(v_k, i_k), i.e. F = f_k + c (v_pred - v_k) / (1 - c S). One Newton step from the
    start of the step, with the current of t_k: stable, but it overshoots where the step crosses
    the steep transition of the force or the skyhook switch (see docs/COSIMULATION.md).

The skyhook law is QuarterCar.fmu's eq. 8, evaluated at each communication point:
i = min(k_sky |v_s|, i_max) while v_s (v_s - v_u) >= 0, i.e. v_s v_rel <= 0, else 0.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from slave import Slave  # noqa: F401  (also the name docs/COSIMULATION.md imports from here)

# The paper's quarter car (QuarterCar.toml defaults).
M_S, M_U, K_S, K_T, C_T = 288.9, 28.6, 19960.0, 155900.0, 100.0
M_EFF = M_S * M_U / (M_S + M_U)  # mass the damper force accelerates the relative motion with
K_SKY, I_MAX = 7.0, 1.0

CHASSIS_OUT = ("x_s", "v_s", "x_u", "v_u", "v_rel", "a_s", "a_u")
RECORD = CHASSIS_OUT + ("f", "i", "dfdv", "v_m", "branch")


def skyhook_current(v_s: float, v_rel: float, k_sky: float = K_SKY, i_max: float = I_MAX) -> float:
    """Eq. 8 as QuarterCar.fmu implements it: on while v_s (v_s - v_u) >= 0 (v_rel = v_u - v_s)."""
    return min(k_sky * abs(v_s), i_max) if -v_s * v_rel >= 0.0 else 0.0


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


def _diverged(rec, k) -> bool:
    """Whether row k left the physical range (non-finite, or |v_rel| over 1e3 m/s);
    the rows after it are then marked NaN."""
    if np.isfinite(rec[k][:8]).all() and abs(rec[k][4]) <= 1e3:
        return False
    rec[k + 1 :] = np.nan
    return True


def _result(rec, h, n, wall, info) -> "Result":
    return Result(h, np.arange(n + 1) * h, {name: rec[:, j] for j, name in enumerate(RECORD)}, wall, info)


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
            if _diverged(rec, k):
                break
    finally:
        wall = _time.perf_counter() - t0
        cp.free()
    return _result(rec, h, n, wall, dict(S=S, implicit=implicit))


def run_explicit(chassis_path, damper_path, h, stop_time, road_amplitude=0.025, road_frequency=1.2, dfdv="none",
                 record_branch=False, input_derivative=False):
    """Explicit coupling; `dfdv` ("none", "fd", "directional") records df/dv as well."""
    return _run(chassis_path, damper_path, h, stop_time, road_amplitude, road_frequency, False, dfdv,
                record_branch=record_branch, input_derivative=input_derivative)


def run_linearized(chassis_path, damper_path, h, stop_time, road_amplitude=0.025, road_frequency=1.2, dfdv="directional",
                   theta=1.0, input_derivative=False, record_branch=False):
    """Linearly implicit coupling linearized at t_k, with df/dv from the damper (directional derivative or "fd")."""
    return _run(chassis_path, damper_path, h, stop_time, road_amplitude, road_frequency, True, dfdv, theta,
                record_branch=record_branch, input_derivative=input_derivative)


def _bracketed_newton(g_of, v_start, v_guess, xtol=1e-10, gtol=1e-10, maxiter=100):
    """Zero of g (increasing but for jumps) on the side of v_start that g(v_start) points to.

    g_of(V) -> (g, dg/dV). Returns (V, converged, iterations, lo, hi); converged is False when the
    bracket [lo, hi] closed (to xtol) on a jump of g rather than on a root."""
    lo, hi = -np.inf, np.inf
    V, it = v_start, 0
    while True:
        it += 1
        g, dg = g_of(V)
        if abs(g) <= gtol:
            return V, True, it, lo, hi
        if g < 0.0:
            lo = V
        else:
            hi = V
        if hi - lo <= xtol or it >= maxiter:
            return V, False, it, lo, hi
        if it == 1 and lo < v_guess < hi:
            Vn = v_guess  # the chassis' prediction with the last force, if on the right side
        else:
            Vn = V - g / dg if dg > 0.0 else np.nan
        if not (lo < Vn < hi):  # Newton left the bracket: bisect (or step out of an open one)
            if np.isfinite(lo) and np.isfinite(hi):
                Vn = 0.5 * (lo + hi)
            else:
                Vn = V + (1e-3 if np.isinf(hi) else -1e-3) * max(1.0, abs(V))
        V = Vn


def run_implicit(chassis_path, damper_path, h, stop_time, road_amplitude=0.025, road_frequency=1.2,
                 record_branch=True):
    """Implicit (backward-Euler) coupling: the force held over each step is the damper's force at
    the end of the step, found by bracketed Newton on the end-of-step velocity with df/dv from
    fmi2GetDirectionalDerivative; skyhook current at the end of the step; discrete lock at the
    skyhook switch. See the module docstring. info: S, S_s, Newton iterations, lock steps."""
    n = int(round(stop_time / h))
    cp = _Coupled(chassis_path, damper_path, road_amplitude, road_frequency, stop_time, "directional")
    cf, df = cp.chassis.fmu, cp.damper.fmu
    c_pred = cp.chassis.vr("v_s", "v_rel")
    rec = np.empty((n + 1, len(RECORD)))
    iterations, locked = np.zeros(n, dtype=int), np.zeros(n, dtype=bool)
    t0 = _time.perf_counter()
    try:
        # sensitivities of (v_s, v_rel) at t + h to the force held over the step (the chassis is
        # linear and time invariant: once per step size)
        state = cf.getFMUstate()
        probe = []
        for trial in (0.0, 1000.0):
            cf.setReal(cp.c_f, [trial])
            cf.doStep(0.0, h)
            probe.append(np.array(cf.getReal(c_pred)))
            cf.setFMUstate(state)
        cf.freeFMUstate(state)
        S_s, S = (probe[1] - probe[0]) / 1000.0

        def damper_at(V, v_s):
            i = skyhook_current(v_s, V)
            df.setReal(cp.d_in, [V, i])
            f = df.getReal(cp.d_f)[0]
            c = float(df.getDirectionalDerivative(cp.d_f, cp.d_v, [1.0])[0])
            return f, c, i

        x_s, v_s, x_u, v_u, v, a_s, a_u = cf.getReal(cp.c_out)
        f, c, i = damper_at(v, v_s)
        F = f
        cf.setReal(cp.c_f, [F])

        def record(k, F, i, c):
            _, v_m = df.getReal(cp.d_fvm)
            rec[k] = cf.getReal(cp.c_out) + [F, i, c, v_m, df.getInteger(cp.d_branch)[0] if record_branch else 0]

        record(0, F, i, c)
        for k in range(n):
            t = k * h
            v_k = cf.getReal(cp.c_vrel)[0]
            state = cf.getFMUstate()  # trial step with the last force, rolled back
            cf.doStep(t, h)
            vs_pred, v_pred = cf.getReal(c_pred)
            cf.setFMUstate(state)
            cf.freeFMUstate(state)
            df.doStep(t, h)  # the damper's outputs at t + h now follow the inputs set there
            F_last = F
            last = {}

            def g_of(V):
                F_V = F_last + (V - v_pred) / S  # the force that ends the step at V
                f, c, i = damper_at(V, vs_pred + S_s * (F_V - F_last))
                last.update(f=f, c=c, i=i)
                return V - v_pred - S * (f - F_last), 1.0 - S * c

            V, converged, iterations[k], lo, hi = _bracketed_newton(g_of, v_k, v_pred)
            F = F_last + (V - v_pred) / S  # = f(V) at a root; the holding force on a jump
            i, c = last["i"], last["c"]
            if not converged:  # the bracket closed on a jump of f: the skyhook switch at V = 0
                locked[k] = True
                side = [damper_at(x, vs_pred + S_s * (F_last + (x - v_pred) / S - F_last)) for x in (lo, hi)]
                (f_lo, _, i_lo), (f_hi, _, i_hi) = side
                w = min(max((F - f_lo) / (f_hi - f_lo), 0.0), 1.0) if f_hi != f_lo else 0.5
                i = (1.0 - w) * i_lo + w * i_hi  # duty cycle of an on-off switch that holds the lock
            cf.setReal(cp.c_f, [F])
            cf.doStep(t, h)
            record(k + 1, F, i, c)
            if _diverged(rec, k + 1):
                break
    finally:
        wall = _time.perf_counter() - t0
        cp.free()
    return _result(rec, h, n, wall, dict(S=S, S_s=S_s, implicit=True, iterations=iterations, locked=locked))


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


