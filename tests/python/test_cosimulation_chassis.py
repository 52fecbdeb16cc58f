"""MRDamper.fmu co-simulated with a damper-less quarter car (Chassis.fmu, built here with PythonFMU)
and the skyhook law, against QuarterCar.fmu (the same model in one FMU with its own stiff solver).

Road 2.5 cm; 1.2 Hz for 3 s, 10 Hz for 0.5 s (at 10 Hz the peak-velocity filter drives the
damper's slope near v = 0 from 3e5 N.s/m at 0.5 s to 2.6e7 N.s/m at 2 s, so the explicit step
would have to shrink to microseconds; 0.5 s keeps the run affordable for a Python chassis).
QuarterCar.fmu runs at tolerance 1e-9 (its documentation: trajectories right to about 1e-4).

Error measures (coupling.errors), relative to each reference signal's amplitude:
- max: largest difference at the communication points, for the smooth states x_s, v_s, x_u.
- rms: root mean square difference, for x_s, v_s, x_u, v_u, a_s, f. v_u, a_s and f jump at the
  damper's switches (hysteresis branch, skyhook current, lock), by up to 650 N in 0.1 ms; a switch
  moved by one step changes their maximum difference by the whole jump, so their maximum measures
  switch timing, not the trajectory (it is printed, not asserted).
See docs/COSIMULATION.md for the numbers and the reasoning behind each tolerance.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import chassis_support
import coupling as cpl

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]


def _fmu(env, name):
    p = Path(os.environ.get(env, f"fmu/{name}"))
    p = p if p.is_absolute() else REPO / p
    if not p.is_file():
        pytest.fail(f"{p} not found: run `cargo fmu` first", pytrace=False)
    return p


@pytest.fixture(scope="session")
def damper():
    return _fmu("MRDAMPER_FMU", "MRDamper.fmu")


@pytest.fixture(scope="session")
def quarter_car():
    return _fmu("QUARTERCAR_FMU", "QuarterCar.fmu")


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    d = tmp_path_factory.mktemp("pythonfmu")
    return dict(chassis=chassis_support.build_chassis(d), skyhook=chassis_support.build_skyhook(d), dir=d)


@pytest.fixture(scope="session")
def chassis(built):
    return built["chassis"]


REF_H = 2.5e-5  # reference communication step: divides every step below
RUNS = {1.2: 3.0, 10.0: 0.5}  # road frequency -> simulated time


@pytest.fixture(scope="session")
def reference(quarter_car):
    cache = {}

    def get(freq):
        if freq not in cache:
            cache[freq] = cpl.run_quarter_car(quarter_car, REF_H, RUNS[freq], road_frequency=freq)
        return cache[freq]

    return get


def report(label, run, err):
    line = " ".join(f"{k} {m:.1e}/{r:.1e}" for k, (m, r) in err.items())
    print(f"\n{label}: h = {run.h:g} s, {len(run.t) - 1} steps, {run.wall:.1f} s wall; max/rms: {line}")


def dfdv_mode(damper):
    md = fmpy.read_model_description(str(damper))
    assert md.coSimulation.providesDirectionalDerivative, "MRDamper.fmu must provide directional derivatives"
    return "directional"


# ---- (i) the chassis FMU -------------------------------------------------------------------------


def test_chassis_and_skyhook_fmus_validate_clean(built):
    for name in ("chassis", "skyhook"):
        assert validate_fmu(str(built[name])) == [], name
    md = fmpy.read_model_description(str(built["chassis"]))
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {u.variable.name for u in md.initialUnknowns} == outputs
    feedthrough = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    assert feedthrough["v_rel"] == set() and feedthrough["v_s"] == set()
    assert feedthrough["a_s"] == {"f"}


def test_chassis_is_exact_for_a_held_force(chassis):
    """One step of the chassis against scipy's solve_ivp at rtol 1e-12 (force held, sine road)."""
    from scipy.integrate import solve_ivp

    A, fr, F, h = 0.025, 10.0, 800.0, 2e-3
    w = 2 * math.pi * fr
    s = cpl.Slave(chassis, dict(road_amplitude=A, road_frequency=fr, x_s_start=0.01, v_u_start=-0.3))
    s.fmu.setReal(s.vr("f"), [F])
    s.fmu.doStep(0.0, h)
    got = s.fmu.getReal(s.vr("x_s", "v_s", "x_u", "v_u"))
    s.free()

    def rhs(t, y):
        x_s, v_s, x_u, v_u = y
        x_i, v_i = A * math.sin(w * t), A * w * math.cos(w * t)
        a_s = (-cpl.K_S * (x_s - x_u) + F) / cpl.M_S
        a_u = (-cpl.C_T * (v_u - v_i) - cpl.K_T * (x_u - x_i) + cpl.K_S * (x_s - x_u) - F) / cpl.M_U
        return [v_s, a_s, v_u, a_u]

    ref = solve_ivp(rhs, (0, h), [0.01, 0.0, 0.0, -0.3], rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


# ---- (ii) explicit coupling at a small step reproduces QuarterCar.fmu ----------------------------

# Tolerances (see docs/COSIMULATION.md): the explicit coupling is first order in h; at h = 0.1 ms
# the force held over a step differs from the continuous one by about h |df/dt| / 2 and a switch is
# located only to within one step, which moves the wheel by (jump / m_u) h = 650 N / 28.6 kg x 0.1 ms
# = 2.3 mm/s, 1 % of the relative velocity's amplitude. Smooth states: 1 %; RMS of every signal: 3 %.
SMOOTH_TOL, RMS_TOL = 1e-2, 3e-2


@pytest.mark.parametrize("freq,h", [(1.2, 1e-4), (10.0, 5e-5)])
def test_explicit_small_step_reproduces_quarter_car(chassis, damper, reference, freq, h):
    run = cpl.run_explicit(chassis, damper, h, RUNS[freq], road_frequency=freq)
    err = cpl.errors(run, reference(freq))
    report(f"explicit {freq} Hz", run, err)
    smooth, rms = cpl.summary(err)
    assert smooth < SMOOTH_TOL and rms < RMS_TOL


# ---- (iii) the largest stable explicit step -------------------------------------------------------

H_STABLE = 1.75e-4  # largest step of the scan 1e-4, 1.25e-4, 1.5e-4, 1.75e-4, 2e-4 that passes (ii)'s tolerances


def test_explicit_stability_limit(chassis, damper, reference):
    ref = reference(1.2)
    T = RUNS[1.2]
    # Theory: near v = 0 the force is f ~ f0 + c v; explicit coupling holds f(v_k) over the step,
    # so the relative velocity obeys v_{k+1} - v* = (1 + c S)(v_k - v*) with S = dv_{k+1}/dF
    # ~ -h / m_eff (m_eff = m_s m_u / (m_s + m_u) = 26.0 kg: the force accelerates both masses
    # apart). Stable while c h / m_eff < 2, h < 2 m_eff / c_max.
    probe = cpl.run_explicit(chassis, damper, 1e-4, T, dfdv=dfdv_mode(damper))
    c_max = float(np.nanmax(probe["dfdv"]))
    h_theory = 2 * cpl.M_EFF / c_max
    print(f"\nc_max = {c_max:.3g} N.s/m from fmi2GetDirectionalDerivative; 2 m_eff / c_max = {h_theory * 1e3:.3f} ms")
    assert 2.0e5 < c_max < 4.0e5

    results = {}
    for h in (H_STABLE, 2e-4, 2 * H_STABLE, 4 * H_STABLE):
        run = cpl.run_explicit(chassis, damper, h, T)
        err = cpl.errors(run, ref)
        report("explicit 1.2 Hz scan", run, err)
        results[h] = cpl.summary(err)
    ok = lambda h: results[h][0] < SMOOTH_TOL and results[h][1] < RMS_TOL  # noqa: E731
    assert ok(H_STABLE)
    for h in (2e-4, 2 * H_STABLE, 4 * H_STABLE):
        assert not ok(h)
        # Beyond the limit the loop does not blow up (tanh saturates): it settles on limit
        # cycles near v = 0 whose error is ten times larger.
        assert results[h][0] > 5 * results[H_STABLE][0]
    # The limit found lies between the last stable and the first unstable step, and agrees with theory.
    assert H_STABLE <= h_theory * 1.1 and 2e-4 >= h_theory * 0.9


# ---- (iv) implicit coupling with the damper's directional derivative -----------------------------

# Convergence measure: the RMS error of the smooth states x_s, v_s, x_u over the whole 3 s (their
# maximum also contains a step-independent 3e-3 from MRDamper's branch relay at 2.946 s, see
# docs/COSIMULATION.md). Backward Euler is first order: the observed order between consecutive
# halvings must lie in [0.6, 1.5] (measured 1.12, 1.01, 0.83, 1.04: switches that move by a
# fraction of a step make single ratios scatter), and a 16-fold step reduction must cut the error
# at least 8-fold (measured 16x).
ORDER_RANGE = (0.6, 1.5)


def test_implicit_coupling(chassis, damper, reference):
    ref = reference(1.2)
    dfdv_mode(damper)
    steps = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)
    full, states = {}, {}
    for h in steps:
        run = cpl.run_implicit(chassis, damper, h, RUNS[1.2])
        # S from the chassis' trial steps agrees with the free-mass estimate -h / m_eff
        assert run.info["S"] == pytest.approx(-h / cpl.M_EFF, rel=0.05)
        err = cpl.errors(run, ref)
        full[h] = cpl.summary(err)
        states[h] = max(err[n][1] for n in cpl.SMOOTH)
        report("implicit 1.2 Hz", run, err)
        it = run.info["iterations"]
        print(f"    states rms {states[h]:.2e}; Newton iterations mean {it.mean():.1f}, max {it.max()}; "
              f"locked steps {int(run.info['locked'].sum())}")
        if h == 1e-3:
            assert run.info["locked"].any()  # the skyhook lock (discrete Filippov) is exercised
    # 1 ms, 5.4 times the explicit limit: as accurate as the explicit coupling at 0.1 ms (same
    # tolerances: 1 % for the smooth states, 3 % rms for every signal; measured 2.2e-3 / 1.7e-2).
    assert full[1e-3][0] < SMOOTH_TOL and full[1e-3][1] < RMS_TOL
    orders = [math.log(states[a] / states[b]) / math.log(a / b) for a, b in zip(steps, steps[1:])]
    print(f"observed orders (states rms, 3 s): {[round(p, 2) for p in orders]}")
    assert all(ORDER_RANGE[0] < p < ORDER_RANGE[1] for p in orders)
    assert states[2.5e-4] < states[4e-3] / 8

    # The same step linearized at t_k (one Newton step from v_k with the current of t_k) is stable
    # but overshoots through the steep transition and the skyhook switch: about 6 % at 1 ms.
    lin = cpl.run_linearized(chassis, damper, 1e-3, RUNS[1.2])
    lin_err = cpl.summary(cpl.errors(lin, ref))
    report("linearized at t_k 1.2 Hz", lin, cpl.errors(lin, ref))
    assert lin_err[0] > 10 * full[1e-3][0]


def test_implicit_coupling_at_10_hz(chassis, damper, quarter_car):
    """At 10 Hz the damper's slope near v = 0 grows with v_m to 1e7 N.s/m by 1 s, far past any
    explicit step; the implicit step stays stable and converges with the step. Over 1 s
    (measured: 3.0e-2 at 1 ms, 1.0e-2 at 0.25 ms, 5.5e-3 at 0.1 ms) it reaches the 1 % of the
    smooth states at 0.1 ms. Runs near the wheel-hop resonance are sensitive (the error of every
    scheme grows with time, QuarterCar's own documentation), so the run is 1 s, not 3."""
    T = 1.0
    errors = {}
    for h in (1e-3, 2.5e-4, 1e-4):
        ref = cpl.run_quarter_car(quarter_car, h, T, road_frequency=10.0)
        run = cpl.run_implicit(chassis, damper, h, T, road_frequency=10.0)
        err = cpl.errors(run, ref)
        report("implicit 10 Hz", run, err)
        errors[h] = cpl.summary(err)
    assert errors[1e-4][0] < SMOOTH_TOL and errors[1e-4][1] < RMS_TOL
    assert errors[1e-4][0] < errors[2.5e-4][0] < errors[1e-3][0]
    assert errors[1e-4][0] < errors[1e-3][0] / 4


# ---- (v) the FMU container (fmu-manipulation-toolbox, sequential) -------------------------------

CONTAINER_RUNS = [(1.2, 1e-4, 2.0), (10.0, 5e-5, 0.5)]


@pytest.mark.parametrize("freq,h,T", CONTAINER_RUNS)
def test_container_reproduces_quarter_car(built, damper, reference, freq, h, T):
    d = built["dir"] / f"container_{freq:g}Hz"
    fmu = chassis_support.build_container(d, built["chassis"], built["skyhook"], damper, h, 0.025, freq)
    assert validate_fmu(str(fmu)) == []
    t0 = time.perf_counter()
    res = fmpy.simulate_fmu(str(fmu), stop_time=T, step_size=h, output_interval=h,
                            output=["x_s", "v_s", "x_u", "v_u", "a_s", "f", "i"])
    wall = time.perf_counter() - t0
    n = int(round(T / h)) + 1
    res = res[:n]
    # The container reads the damper's f after its step (sequential mode): f at t_k is the one the
    # chassis held over [t_{k-1}, t_k]; the states at t_k are as in the fmpy master.
    run = cpl.Result(h, res["time"], {k: res[k] for k in ("x_s", "v_s", "x_u", "v_u", "a_s", "f")}, wall)
    ref = reference(freq)
    err = cpl.errors(run, ref, names=cpl.SMOOTH)
    report(f"container {freq} Hz", run, err)
    smooth = max(e[0] for e in err.values())
    rms = max(e[1] for e in err.values())
    assert smooth < SMOOTH_TOL and rms < RMS_TOL
