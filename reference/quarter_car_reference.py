"""Independent high-accuracy reference solution of QuarterCar.fmu.

The model of the paper (Wang, Ma, Rakheja, Su; eqs. 1-8 and Table 1) as
docs/MODEL.md specifies it (docs/MODEL.md#conventions) and
modelDescription/QuarterCar.{toml,html} documents it, written independently of the
Rust sources. Run it from the repository root:

    .venv/bin/python reference/quarter_car_reference.py             # all runs, ~3 min
    .venv/bin/python reference/quarter_car_reference.py skyhook_25mm_10Hz --no-check

It writes reference/data/<run>.csv (states every 1 ms), <run>_events.csv (every
located switch), <run>_accuracy.json (the difference to a re-run at rtol/10 and
to BDF at rtol/10) and, for the 1.2 Hz runs, <run>_held_input_1ms.csv (the model
driven through the inputs x_r, v_r as an importer does). See reference/README.md.

Model (QuarterCar.html, "Equations and signs"):

    m_s a_s = -k_s (x_s - x_u) + f
    m_u a_u = -c_t (v_u - v_i) - k_t (x_u - x_i) + k_s (x_s - x_u) - f
    x_i = A sin(2 pi f_r t),  v_i = A 2 pi f_r cos(2 pi f_r t)

f from eqs. 1-5 at the piston velocity v = v_u - v_s, with the peak velocity v_m
of eq. 6, sqrt(max(v^2 - x a, 0)) with x = x_u - x_s and a = a_u - a_s, through
H(s) = 1/(s/wc + 1)^2 (state v_m, dv_m/dt; start at rest at v_m_start = 0).

Discrete state (held between located switches):
  side   +1 compression (v > 0), -1 rebound (v < 0): selects k_vc/k_ve, |v| = side v
         and, under the on-off controllers, the current of that side (controllers.py);
  branch +1/-1: the sign s of eq. 2 (v_h = -s k4 v_m (...)), a relay that flips
         when the acceleration a computed on the current branch turns against it;
  locked Filippov sliding on v = 0 (below).

Switches, each located by solve_ivp's terminal events and followed by a restart:
  relay   a(branch) = 0, crossing against the branch            -> branch = -branch
  side    v = 0, leaving the current side. There, with the current branch:
          a_reb  = a at v = 0 with the rebound side's current,
          a_comp = a at v = 0 with the compression side's current.
          a_reb > 0 and a_comp < 0 -> lock (both sides push v back to 0);
          otherwise                 -> side = -side.
  unlock  while locked (masses move together, damper force m_s a + k_s (x_s - x_u),
          eq. 6 input 0, branch held): a_reb falling through 0 -> rebound side,
          branch -1; a_comp rising through 0 -> compression side, branch +1.
The right-hand side is also only piecewise smooth at the kinks of eq. 8
(v_s = 0, k_sky |v_s| = i_max; the other controllers' in controllers.py) and of
eq. 6's clamp (v^2 - x a = 0); those points
are located as well (the solver restarts there; they change no discrete state and
are not counted as switches), so that no Radau step straddles a kink.

Numerics. scipy.integrate.solve_ivp, method Radau (Radau IIA, order 5, L-stable):
near v = 0 the damper's slope df/dv reaches 1e5 to 1.5e7 N.s/m against the 28.6 kg
wheel (stiffness up to ~5e5 1/s), so an explicit method is out, and Radau is the
most accurate stiff method scipy has at tight tolerances (BDF, order <= 5 with a
variable-order error estimate, is used as an independent cross-check).
rtol 1e-10 with atol = rtol * SCALE per state (SCALE ~ the response amplitudes:
1 cm, 0.1 m/s, 0.1 m/s, 0.1 m/s^2). The Jacobian is scipy's finite-difference one
(num_jac): it only steers the Newton iteration, whose convergence test is tied to
the tolerance, so it does not limit the accuracy. Each switch is a terminal event
(brentq on the dense output to 4 eps); the integration restarts from the event
state in the new mode. Event directions are chosen so that an event function
that is 0 at a restart point cannot fire again at once: relay -branch, side
-side, unlock fixed, kinks by the sign just after the restart.
The own accuracy is measured, not assumed: a re-run at rtol/10 (and with BDF)
must give the same switch sequence, and the differences are stored in
data/<run>_accuracy.json.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time as _time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO / "tests" / "python"))
import mr_model  # noqa: E402  (Table 1 and the numpy eqs. 1-5, for a cross-check)

sys.path.insert(0, str(HERE))
import controllers  # noqa: E402  (the control laws: eq. 8 and the other controllers)

DATA = HERE / "data"
G = 9.80665

# ---- parameters -------------------------------------------------------------------


@dataclass(frozen=True)
class Params:
    # vehicle (paper, section 3)
    m_s: float = 288.9
    m_u: float = 28.6
    k_s: float = 19960.0
    k_t: float = 155900.0
    c_t: float = 100.0
    # damper: Table 1
    damper: dict = field(default_factory=lambda: dict(mr_model.TABLE_1))
    # filter, control
    f_c: float = 0.25
    v_m_start: float = 0.0
    control: int = 1  # 0 passive, 1 skyhook, 2 groundhook, 3 hybrid, 4 continuous skyhook
    i_passive: float = 0.5
    k_sky: float = 7.0
    i_max: float = 1.0
    k_gnd: float = 7.0
    hybrid_alpha: float = 0.5
    k_sky_c: float = 50.0
    # built-in road
    road_amplitude: float = 0.0
    road_frequency: float = 1.2


RUNS = {
    # name: (parameters, duration in s)
    "passive_0.5A_12.5mm_1.2Hz": (Params(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=1.2), 4.0),
    "skyhook_25mm_1.2Hz": (Params(control=1, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "skyhook_25mm_10Hz": (Params(control=1, road_amplitude=0.025, road_frequency=10.0), 2.0),
}
RUNS.update({name: (Params(**overrides), t_end) for name, (overrides, t_end) in controllers.RUNS.items()})

# Per-state scale for the absolute tolerance: atol = rtol * SCALE. Of the order of
# each state's response amplitude at the paper's test conditions (1-3 cm,
# 0.1-1 m/s, v_m 0.1-3 m/s, dv_m/dt ~ 0.1-1 m/s^2), so that atol is a tolerance
# relative to the amplitude even where a state passes through zero.
SCALE = np.array([1e-2, 1e-1, 1e-2, 1e-1, 1e-1, 1e-1])

# ---- eqs. 1-5 and 8 -----------------------------------------------------------------


def _logistic(z):
    return 1.0 / (1.0 + math.exp(-z))


class Model:
    """Right-hand sides and switching functions for one parameter set."""

    def __init__(self, p: Params):
        self.p = p
        d = p.damper
        self.d = d
        self.wc = 2.0 * math.pi * p.f_c
        self.M = p.m_s + p.m_u
        self.w_r = 2.0 * math.pi * p.road_frequency
        self._l2_0 = _logistic(d["a2"] * d["I0"])
        self._l3_0 = _logistic(d["a3"] * d["I1"])
        self._cache_key = None
        self._cache_val = None

    # road
    def road(self, t):
        ph = self.w_r * t
        return self.p.road_amplitude * math.sin(ph), self.p.road_amplitude * self.w_r * math.cos(ph)

    # the control law (eq. 8, the other controllers or the passive current) on a given side of v = 0
    def current(self, v_s, v_u, side):
        return controllers.current(self.p, v_s, v_u, side)

    # eqs. 1-5 on side `side` (k_v and |v| = side v of that side)
    def force(self, v, i, v_m, s, side):
        d = self.d
        f_t = d["f0"] * (1.0 + math.exp(d["a1"] * v_m)) * (1.0 + d["k2"] * _logistic(d["a2"] * (i + d["I0"])) - d["k2"] * self._l2_0)
        v_h = -s * d["k4"] * v_m * (1.0 + d["k3"] * _logistic(d["a3"] * (i + d["I1"])) - d["k3"] * self._l3_0)
        v_d = d["k6"] * v_m
        f_d = d["k5"] * f_t
        k_v = (d["k1c"] if side > 0 else d["k1e"]) * math.exp(-d["a4"] * v_m)
        y = d["a0"] * (v + v_h + v_d)
        return (f_t * math.tanh(0.5 * y) - f_d) * (1.0 + k_v * side * v)

    # free motion (not locked): accelerations
    def free_acc(self, t, y, side, branch):
        p = self.p
        x_s, v_s, x_u, v_u, v_m, _ = y
        x_i, v_i = self.road(t)
        v = v_u - v_s
        i = self.current(v_s, v_u, side)
        f = self.force(v, i, v_m, branch, side)
        a_s = (-p.k_s * (x_s - x_u) + f) / p.m_s
        a_u = (-p.c_t * (v_u - v_i) - p.k_t * (x_u - x_i) + p.k_s * (x_s - x_u) - f) / p.m_u
        return a_s, a_u, f, i

    def rel_acc(self, t, y, side, branch):
        a_s, a_u, _, _ = self.free_acc(t, y, side, branch)
        return a_u - a_s

    def rhs_free(self, side, branch):
        p = self.p
        wc = self.wc

        def rhs(t, y):
            a_s, a_u, _, _ = self.free_acc(t, y, side, branch)
            x = y[2] - y[0]
            v = y[3] - y[1]
            arg = v * v - x * (a_u - a_s)
            raw = math.sqrt(arg) if arg > 0.0 else 0.0
            return np.array([y[1], a_s, y[3], a_u, y[5], wc * wc * (raw - y[4]) - 2.0 * wc * y[5]])

        return rhs

    def lock_acc(self, t, y):
        """Common acceleration of the locked masses (the damper and spring forces
        are internal) and their common velocity."""
        p = self.p
        v_c = (p.m_s * y[1] + p.m_u * y[3]) / self.M
        x_i, v_i = self.road(t)
        return (-p.c_t * (v_c - v_i) - p.k_t * (y[2] - x_i)) / self.M, v_c

    def rhs_locked(self):
        wc = self.wc

        def rhs(t, y):
            a_c, v_c = self.lock_acc(t, y)
            return np.array([v_c, a_c, v_c, a_c, y[5], -wc * wc * y[4] - 2.0 * wc * y[5]])

        return rhs

    def lock_force(self, t, y):
        a_c, _ = self.lock_acc(t, y)
        return self.p.m_s * a_c + self.p.k_s * (y[0] - y[2])

    def side_accs(self, t, y, branch):
        """(a_reb, a_comp): relative acceleration at v = 0 with the rebound / the
        compression side's current, on `branch`. Evaluated with both velocities at
        the common (momentum-weighted) velocity, so v = 0 exactly."""
        p = self.p
        v_c = (p.m_s * y[1] + p.m_u * y[3]) / self.M
        yy = (y[0], v_c, y[2], v_c, y[4], y[5])
        return self.rel_acc(t, yy, -1, branch), self.rel_acc(t, yy, +1, branch)


# ---- the integration with located switches -------------------------------------------


@dataclass
class Mode:
    side: int
    branch: int
    locked: bool = False


@dataclass
class Result:
    name: str
    params: Params
    rtol: float
    segments: list  # (t0, t1, dense, mode, counts at t0)
    events: list  # (t, kind, side, branch, locked after)
    n_steps: int
    n_fev: int
    n_jev: int
    n_restarts: int
    cpu: float
    y_end: np.ndarray = None
    mode_end: Mode = None

    def counts(self):
        c = {"branch": 0, "side": 0, "lock": 0, "unlock": 0}
        for e in self.events:
            if e[1] in c:
                c[e[1]] += 1
        return c

    def sample(self, t_grid):
        """States at t_grid from the dense output, and per point the mode and the
        switch counts (switches at times <= t count)."""
        out = np.empty((len(t_grid), 6))
        modes = np.empty((len(t_grid), 3), dtype=int)  # side, branch, locked
        cnt = np.zeros((len(t_grid), 4), dtype=int)
        starts = np.array([s[0] for s in self.segments])
        idx = np.searchsorted(starts, t_grid, side="right") - 1
        idx = np.clip(idx, 0, len(self.segments) - 1)
        for j, (tg, k) in enumerate(zip(t_grid, idx)):
            t0, t1, dense, mode, c, y0 = self.segments[k]
            out[j] = dense(min(max(tg, t0), t1)) if (dense is not None and t1 > t0) else y0
            modes[j] = (mode.side, mode.branch, int(mode.locked))
            cnt[j] = c
        return out, modes, cnt


def _probe_sign(g, rhs, t0, y0, dt=1e-9):
    """Sign of the switching function g just after t0 (one explicit Euler probe
    of dt), used to pick the crossing direction of the kink events at a restart
    where g(t0) may be 0 to rounding."""
    g0 = g(t0, y0)
    g1 = g(t0 + dt, y0 + dt * rhs(t0, y0))
    if abs(g1 - g0) < 1e-3 * abs(g0):
        return 1.0 if g0 > 0 else -1.0
    return 1.0 if g1 > 0 else -1.0


def simulate(
    name: str,
    p: Params,
    t_end: float,
    rtol: float = 1e-10,
    scale=SCALE,
    verbose=False,
    t0: float = 0.0,
    y0=None,
    mode0: "Mode | None" = None,
    method: str = "Radau",
    max_step: float = np.inf,
    road=None,
) -> Result:
    """Integrate from t0 (default: at rest at t = 0, v_m = v_m_start) to t_end.
    y0 = [x_s, v_s, x_u, v_u, v_m, dv_m/dt] and mode0 allow a restart from any
    state (used to measure the local error of one FMU communication step).
    road: optional callable t -> (x_i, v_i) replacing the built-in sine (it must
    be smooth on [t0, t_end]; used to model an importer's input within a step)."""
    model = Model(p)
    if road is not None:
        model.road = road
    atol = rtol * np.asarray(scale)
    y = np.array([0.0, 0.0, 0.0, 0.0, p.v_m_start, 0.0]) if y0 is None else np.array(y0, dtype=float)
    t = float(t0)

    # Initial discrete state. At rest v = 0: both sides' accelerations decide
    # (as at any arrival on v = 0).
    a_reb, a_comp = model.side_accs(t, y, +1)
    if mode0 is not None:
        mode = replace(mode0)
    elif a_reb > 0.0 and a_comp < 0.0:
        mode = Mode(side=+1, branch=+1, locked=True)
    elif a_comp > 0.0:
        mode = Mode(side=+1, branch=+1)
    else:
        mode = Mode(side=-1, branch=-1)
    # the branch is the sign of the acceleration on it (at v_m = v_m_start the two
    # branches coincide when v_m_start = 0)
    if mode0 is None and not mode.locked:
        a0 = model.rel_acc(t, y, mode.side, mode.branch)
        if a0 * mode.branch < 0.0:
            mode.branch = -mode.branch

    counts = [0, 0, 0, 0]  # branch, side, lock, unlock
    segments = []
    events = []
    n_steps = n_fev = n_jev = n_restarts = 0
    cpu0 = _time.process_time()

    while t < t_end * (1.0 - 1e-15):
        if mode.locked:
            rhs = model.rhs_locked()
            br = mode.branch

            def ev_reb(tt, yy, br=br):
                return model.side_accs(tt, yy, br)[0]

            def ev_comp(tt, yy, br=br):
                return model.side_accs(tt, yy, br)[1]

            ev_reb.terminal = True
            ev_reb.direction = -1.0
            ev_comp.terminal = True
            ev_comp.direction = +1.0
            evs = [ev_reb, ev_comp]
            tags = ["unlock_reb", "unlock_comp"]
        else:
            side, br = mode.side, mode.branch
            rhs = model.rhs_free(side, br)

            def ev_relay(tt, yy, side=side, br=br):
                return model.rel_acc(tt, yy, side, br)

            def ev_side(tt, yy):
                return yy[3] - yy[1]

            ev_relay.terminal = True
            ev_relay.direction = -float(br)
            ev_side.terminal = True
            ev_side.direction = -float(side)
            evs = [ev_relay, ev_side]
            tags = ["relay", "side"]

            # kinks: eq. 6 clamp, and the control law's (eq. 8: |v_s| and saturation) on this side
            def ev_clamp(tt, yy, side=side, br=br):
                a = model.rel_acc(tt, yy, side, br)
                v = yy[3] - yy[1]
                return v * v - (yy[2] - yy[0]) * a

            kinks = [ev_clamp] + controllers.kinks(p, side)
            for g in kinks:
                g.terminal = True
                g.direction = -_probe_sign(g, rhs, t, y)
            evs += kinks
            tags += ["kink"] * len(kinks)

        sol = solve_ivp(
            rhs,
            (t, t_end),
            y,
            method=method,
            max_step=max_step,
            rtol=rtol,
            atol=atol,
            events=evs,
            dense_output=True,
        )
        if sol.status < 0:
            raise RuntimeError(f"{name}: solve_ivp failed at t = {t}: {sol.message}")
        n_steps += len(sol.t) - 1
        n_fev += sol.nfev
        n_jev += sol.njev
        n_restarts += 1
        t1 = float(sol.t[-1])
        segments.append((t, t1, sol.sol, replace(mode), tuple(counts), y.copy()))
        y = sol.y[:, -1].copy()
        t = t1
        if sol.status == 0:
            break

        fired = [k for k, te in enumerate(sol.t_events) if len(te) > 0 and te[-1] == t1]
        if not fired:
            fired = [min(range(len(evs)), key=lambda k: abs(sol.t_events[k][-1] - t1) if len(sol.t_events[k]) else 1e300)]
        tag = tags[fired[0]]
        if tag == "kink":
            continue
        if tag == "relay":
            mode.branch = -mode.branch
            counts[0] += 1
            kind = "branch"
        elif tag == "side":
            a_reb, a_comp = model.side_accs(t, y, mode.branch)
            if a_reb > 0.0 and a_comp < 0.0:
                # lock: momentum-conserving projection onto v = 0
                v_c = (p.m_s * y[1] + p.m_u * y[3]) / model.M
                y[1] = y[3] = v_c
                mode.locked = True
                counts[2] += 1
                kind = "lock"
            else:
                mode.side = -mode.side
                counts[1] += 1
                kind = "side"
        else:
            mode.locked = False
            if tag == "unlock_reb":
                mode.side, mode.branch = -1, -1
            else:
                mode.side, mode.branch = +1, +1
            counts[3] += 1
            kind = "unlock"
        events.append((t, kind, mode.side, mode.branch, int(mode.locked)))
        # consistency of the relay after a switch (a on the branch must not point
        # against it); a mismatch would be an immediate relay switch
        if not mode.locked:
            a_now = model.rel_acc(t, y, mode.side, mode.branch)
            if a_now * mode.branch < -1e-9 * (1.0 + abs(a_now)):
                mode.branch = -mode.branch
                counts[0] += 1
                events.append((t, "branch", mode.side, mode.branch, 0))
        if verbose and len(events) % 200 == 0:
            print(f"  {name}: t = {t:.6f} s, {len(events)} switches", flush=True)

    cpu = _time.process_time() - cpu0
    return Result(name, p, rtol, segments, events, n_steps, n_fev, n_jev, n_restarts, cpu, y.copy(), replace(mode))


def simulate_held_input(name, p: Params, t_end: float, h: float = 1e-3, rtol: float = 1e-10):
    """The model driven the way a co-simulation master drives QuarterCar.fmu
    through its inputs with road_amplitude = 0: at t_k = k h it sets x_r(t_k),
    v_r(t_k) of the sine A sin(2 pi f t); inside the step the FMU extrapolates
    v_r(t) = v_r(t_k) + a_k (t - t_k), x_r(t) = x_r(t_k) + v_r(t_k) (t - t_k)
    + a_k (t - t_k)^2 / 2 with a_k = (v_r(t_k) - v_r(t_k-1)) / h (QuarterCar.html,
    no input derivatives). Integrated step by step (the road
    has a kink at every t_k). Returns the states at t_k (rows k = 0..N) and
    the cumulative switch counts."""
    A, w = p.road_amplitude, 2.0 * math.pi * p.road_frequency
    n = int(round(t_end / h))
    ys = np.zeros((n + 1, 6))
    v_previous = None
    cnt = np.zeros((n + 1, 4), dtype=int)
    y = np.array([0.0, 0.0, 0.0, 0.0, p.v_m_start, 0.0])
    ys[0] = y
    mode = None
    total = np.zeros(4, dtype=int)
    cpu = 0.0
    for k in range(n):
        tk = k * h
        xk, vk = A * math.sin(w * tk), A * w * math.cos(w * tk)
        # The road acceleration the FMU extrapolates with: the change of v_r over
        # the last communication step (0 for the first step).
        ak = 0.0 if v_previous is None else (vk - v_previous) / h
        v_previous = vk
        r = simulate(
            name,
            p,
            (k + 1) * h,
            rtol=rtol,
            t0=tk,
            y0=y,
            mode0=mode,
            road=lambda t, xk=xk, vk=vk, ak=ak, tk=tk: (
                xk + vk * (t - tk) + 0.5 * ak * (t - tk) ** 2,
                vk + ak * (t - tk),
            ),
        )
        y, mode = r.y_end, r.mode_end
        c = r.counts()
        total += (c["branch"], c["side"], c["lock"], c["unlock"])
        ys[k + 1] = y
        cnt[k + 1] = total
        cpu += r.cpu
    return ys, cnt, cpu


# ---- output ----------------------------------------------------------------------

STATES = ("x_s", "v_s", "x_u", "v_u", "v_m", "dv_m")
OUT = STATES[:5]  # written to the CSV files (dv_m/dt is internal to the filter)
COLUMNS = ("time",) + OUT + ("side", "branch", "locked", "n_branch", "n_side", "n_lock", "n_unlock")
# 9 significant digits: rounding <= 5e-9 of each value (so of its amplitude), 2e4 times
# below the 1e-4 the tests check and below the reference's own error where that matters
FLOAT_FMT = "%.9g"


def grid(t_end, dt=1e-3):
    n = int(round(t_end / dt))
    return np.arange(n + 1) * dt


def write_csv(path: Path, header: str, columns, data, n_float):
    fmt = ["%.4f"] + [FLOAT_FMT] * n_float + ["%d"] * (len(columns) - 1 - n_float)
    np.savetxt(path, data, fmt=fmt, delimiter=",", header=header + "\n" + ",".join(columns), comments="# ")


def write_run(res: Result, t_end: float, path: Path, accuracy: str = ""):
    tg = grid(t_end)
    ys, modes, cnt = res.sample(tg)
    c = res.counts()
    header = (
        f"QuarterCar reference '{res.name}', {t_end:g} s from rest ({params_summary(res.params)}); "
        f"scipy solve_ivp Radau, rtol {res.rtol:g}, atol rtol*{[float(x) for x in SCALE]} for {list(STATES)}, "
        f"{res.n_steps} steps, {len(res.events)} located switches (branch {c['branch']}, side {c['side']}, "
        f"lock {c['lock']}, unlock {c['unlock']}); states every 1 ms from the dense output. {accuracy}\n"
        "side +1 compression/-1 rebound, branch = s of eq. 2, locked 1 = Filippov lock; n_* = switches at times <= t"
    )
    write_csv(path, header, COLUMNS, np.column_stack([tg, ys[:, :5], modes, cnt]), 5)


def write_events(res: Result, path: Path):
    with open(path, "w") as fh:
        fh.write(f"# located switches of the reference '{res.name}' (side, branch, locked after the switch)\n")
        fh.write("time,kind,side,branch,locked\n")
        for t, kind, side, branch, locked in res.events:
            fh.write(f"{t:.15e},{kind},{side},{branch},{locked}\n")


def params_summary(p: Params):
    return (
        f"control={p.control} i_passive={p.i_passive} road_amplitude={p.road_amplitude} "
        f"road_frequency={p.road_frequency} k_sky={p.k_sky} i_max={p.i_max} k_gnd={p.k_gnd} "
        f"hybrid_alpha={p.hybrid_alpha} k_sky_c={p.k_sky_c} f_c={p.f_c}; other parameters default"
    )


def self_check_damper():
    """The scalar eqs. 1-5 here against mr_model.force (numpy, written separately)."""
    m = Model(Params())
    rng = np.random.default_rng(1)
    with np.errstate(over="ignore"):  # cosh overflow in mr_model.rounding_floor far out on the tanh: slope 0
        for _ in range(2000):
            v = rng.uniform(-1.5, 1.5) * rng.choice([1e-3, 1e-2, 1.0])
            i = rng.uniform(0, 1.5)
            vm = rng.uniform(0, 3)
            s = rng.choice([-1, 1])
            side = 1 if v >= 0 else -1
            f1 = m.force(v, i, vm, s, side)
            f2 = float(mr_model.force(v, i, vm, s))
            tol = 1e-11 * (1 + abs(f2)) + float(mr_model.rounding_floor(v, i, vm, s))
            assert abs(f1 - f2) <= tol, (v, i, vm, s, f1, f2)


def amplitude(y):
    """Response amplitude per column: max(max |y|, half peak-to-peak)."""
    return np.maximum(np.max(np.abs(y), axis=0), 0.5 * (np.max(y, axis=0) - np.min(y, axis=0)))


def compare(a: Result, b: Result, t_end):
    tg = grid(t_end)
    ya, _, _ = a.sample(tg)
    yb, _, _ = b.sample(tg)
    err = np.max(np.abs(ya - yb), axis=0)
    return err, err / amplitude(ya)


HELD_INPUT_RUNS = ("passive_0.5A_12.5mm_1.2Hz", "skyhook_25mm_1.2Hz")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--no-check", action="store_true", help="skip the re-run at rtol/10")
    ap.add_argument("--no-held-input", action="store_true", help="skip the held-input (input table) runs")
    ap.add_argument(
        "--cross-method", default="BDF", help="also solve with this solve_ivp method at rtol/10 and compare ('' to skip)"
    )
    ap.add_argument("runs", nargs="*", default=list(RUNS))
    args = ap.parse_args(argv)
    self_check_damper()
    DATA.mkdir(parents=True, exist_ok=True)
    for name in args.runs:
        p, t_end = RUNS[name]
        res = simulate(name, p, t_end, rtol=args.rtol)
        c = res.counts()
        print(
            f"{name}: {t_end:g} s in {res.cpu:.1f} s CPU ({res.cpu / t_end:.2f} s per simulated s), "
            f"{res.n_steps} steps, {res.n_fev} f-evals, {res.n_restarts} restarts, switches {c}",
            flush=True,
        )
        note = ""
        if not args.no_check:
            tight = simulate(name, p, t_end, rtol=args.rtol / 10.0)
            err, rel = compare(res, tight, t_end)
            ta = np.array([e[0] for e in res.events])
            tb = np.array([e[0] for e in tight.events])
            same = [e[1] for e in res.events] == [e[1] for e in tight.events]
            dt_sw = float(np.max(np.abs(ta - tb))) if same and len(ta) else float("nan")
            entry = dict(
                rtol=args.rtol,
                rtol_check=args.rtol / 10.0,
                max_abs_diff=dict(zip(STATES, map(float, err))),
                max_diff_rel_amplitude=dict(zip(STATES, map(float, rel))),
                same_switch_sequence=same,
                max_switch_time_diff=dt_sw,
                steps=res.n_steps,
                cpu_s=res.cpu,
            )
            if args.cross_method:
                other = simulate(name, p, t_end, rtol=args.rtol / 10.0, method=args.cross_method)
                err2, rel2 = compare(res, other, t_end)
                same2 = [e[1] for e in res.events] == [e[1] for e in other.events]
                entry["cross_method"] = dict(
                    method=args.cross_method,
                    rtol=args.rtol / 10.0,
                    max_diff_rel_amplitude=dict(zip(STATES, map(float, rel2))),
                    same_switch_sequence=same2,
                    max_switch_time_diff=float(np.max(np.abs(np.array([e[0] for e in res.events]) - np.array([e[0] for e in other.events]))))
                    if same2 and res.events
                    else float("nan"),
                    cpu_s=other.cpu,
                )
                print(f"  vs {args.cross_method} rtol {args.rtol / 10:g}: {entry['cross_method']}", flush=True)
            (DATA / f"{name}_accuracy.json").write_text(json.dumps(entry, indent=2, sort_keys=True) + "\n")
            print(
                f"  vs rtol {args.rtol / 10:g}: same switch sequence {same}, max switch-time difference {dt_sw:.1e} s; "
                + ", ".join(f"{n} {r:.1e}" for n, r in zip(STATES, rel))
                + " of amplitude",
                flush=True,
            )
            note = (
                f"Own accuracy: max |difference| to a run at rtol {args.rtol / 10:g}, relative to the amplitude: "
                + ", ".join(f"{n} {r:.1e}" for n, r in zip(STATES, rel))
                + f"; switch times within {dt_sw:.1e} s."
            )
        write_run(res, t_end, DATA / f"{name}.csv", note)
        write_events(res, DATA / f"{name}_events.csv")

        if name in HELD_INPUT_RUNS and not args.no_held_input:
            ys, cnt, cpu = simulate_held_input(name, p, t_end, h=1e-3, rtol=args.rtol)
            tg = grid(t_end)
            header = (
                f"QuarterCar reference '{name}' driven through the inputs x_r, v_r as fmpy's simulate_fmu does with an "
                f"input table sampled every 1 ms and road_amplitude = 0: x_r and v_r extrapolated with the last change of v_r inside each "
                f"step ({params_summary(p)}); Radau rtol {args.rtol:g}, integrated step by step; states at the "
                f"communication points; n_switches = all located switches (branch, side, lock, unlock) so far."
            )
            cols = ("time",) + OUT + ("n_switches",)
            write_csv(DATA / f"{name}_held_input_1ms.csv", header, cols, np.column_stack([tg, ys[:, :5], cnt.sum(axis=1)]), 5)
            print(f"  held-input run: {cpu:.1f} s CPU, switches {cnt[-1].tolist()}", flush=True)


if __name__ == "__main__":
    main()
