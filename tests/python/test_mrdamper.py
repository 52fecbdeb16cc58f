"""fmpy tests of MRDamper.fmu (FMI 2.0 Co-Simulation).

Run from the repository root: .venv/bin/python -m pytest tests/python -q
(add -s to see the measured errors next to their tolerances).

The reference is mr_model.py, an independent NumPy implementation of eqs. 1-5
of the paper. Every force tolerance is per sample and derived from the numerics
(see mr_model.vm_error_bound_* and mr_model.rounding_floor):

    tol_k = 2 * |f(v_k, A w +- B) - f(v_k, A w)|   (peak-velocity error B)
          + rounding_floor_k                       (64 ulp of the force scale)
          + |f(s=+1) - f(s=-1)| only at samples where the FMU's branch relay may
            legitimately still be on the previous branch (within the deadband of a
            velocity extreme, where the force is saturated and this term is ~0).

B is a rigorous bound on |v_m - A w| for the documented reconstruction of the
stroke; it is itself asserted against the FMU's v_m output. The factor 2 on the
first term is a margin for the second-order term of f in v_m over +-B, which is
below 1e-3 of the first-order term (B <= 1.2e-6 m/s against the ~4 mm/s scale
on which df/dv_m changes).
"""

from __future__ import annotations

import functools
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import mr_model as m
from cosim import ALL_OUTPUTS, Damper, advance, run

HERE = Path(__file__).resolve().parent

AMPLITUDE = 6.25e-3  # m, Fig. 3
N_PER_PERIOD = 4000  # communication points per period: phi = w h = 2 pi / 4000
FIG3A_CURRENTS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)  # A, at 5 Hz
FIG3B_FREQUENCIES = (1.0, 2.5, 5.0, 7.5, 10.0)  # Hz, at 0.75 A
HYSTERESIS_VELOCITIES = (0.05, 0.0, -0.03, -0.05)  # m/s


def default_start(model_description, name):
    var = next(v for v in model_description.modelVariables if v.name == name)
    return float(var.start) if var.type == "Real" else var.start


# ---- 1. validation and packaging ------------------------------------------------


def test_validate_fmu(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], f"fmpy.validation.validate_fmu reported: {problems}"


def test_zip_layout(fmu_path, model_description):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
        binary = z.read("binaries/linux64/MRDamper.so") if "binaries/linux64/MRDamper.so" in names else b""
    for required in ("modelDescription.xml", "binaries/linux64/MRDamper.so", "documentation/index.html"):
        assert required in names, f"{required} missing from the FMU; it holds {sorted(names)}"
    # FMI 2.0: the binary is <modelIdentifier>.so, with no "lib" prefix.
    assert not any(Path(n).name.startswith("lib") for n in names if n.startswith("binaries/")), sorted(names)
    assert model_description.coSimulation is not None
    assert model_description.coSimulation.modelIdentifier == "MRDamper"
    # Model Exchange too, from the same binary.
    assert model_description.modelExchange is not None
    assert model_description.modelExchange.modelIdentifier == "MRDamper"
    # A 64-bit ELF shared object (e_ident: 0x7f 'ELF', EI_CLASS = 2).
    assert binary[:4] == b"\x7fELF" and binary[4] == 2


# ---- fmpy's simulate_fmu: timing ------------------------------------------------


@functools.lru_cache(maxsize=None)
def simulate_loop(fmu_path: str, frequency: float, current: float):
    """One period of the Fig. 3 stroke from mid-stroke, through simulate_fmu.

    Input: a structured array (time, v, i) with one row per communication point
    t_k = k h (h = output_interval = T / N_PER_PERIOD). fmpy interpolates the
    table linearly (Input.interpolate); at t = t_k exactly it finds the row with
    searchsorted and returns w0 * v_{k-1} + 1 * v_k with w0 = 0, i.e. v_k
    bit-for-bit, and fmpy's own time is start_time + k * output_interval, the same
    product as Stroke.t. So the FMU sees the exact samples of the sine.
    """
    stroke = m.Stroke(AMPLITUDE, frequency, N_PER_PERIOD)
    t = stroke.t
    signals = np.zeros(len(t), dtype=[("time", np.float64), ("v", np.float64), ("i", np.float64)])
    signals["time"] = t
    signals["v"] = stroke.v()
    signals["i"] = current
    result = simulate_fmu(
        fmu_path,
        start_time=0.0,
        stop_time=stroke.stop_time,
        output_interval=stroke.h,
        input=signals,
        output=["v", "i", "f", "v_m", "a", "x", "branch", "f_t", "v_h"],
    )
    return stroke, result


def test_fmpy_records_outputs_one_interval_late(fmu_path, model_description):
    """What fmpy 0.3.32's simulate_fmu does for an FMI 2.0 Co-Simulation FMU
    (fmpy/simulation.py, simulateCS):

        input.apply(t0); exitInitializationMode(); recorder.sample(t0)   # row 0
        loop: input.apply(t_k)            # fmi2SetReal of v(t_k), i(t_k)
              doStep(t_k, h)
              time = t_{k+1}; recorder.sample(t_{k+1})   # fmi2GetReal -> row k+1

    So row k+1 (time t_{k+1}) is read after the step and *before* the input of
    t_{k+1} is set: the FMU still holds v(t_k). f depends directly on v (it is
    declared so in the ModelStructure), hence row k+1 shows the force for
    v(t_k), one output interval behind its time stamp. Row 0 is the only row that
    matches its own time. The FMU evaluates the held input as a step with no change
    of v, so its local a reads exactly 0 in those rows. Rows must therefore be
    compared as f_row[k+1] <-> model(t_k).
    """
    stroke, r = simulate_loop(str(fmu_path), 5.0, 0.75)
    v_in = stroke.v()
    assert np.array_equal(r["time"], stroke.t)
    assert r["v"][0] == v_in[0]
    assert np.array_equal(r["v"][1:], v_in[:-1]), "recorded v is not the input of the previous point"
    assert np.all(r["a"][1:] == 0.0), "a should read 0 while the input is held"

    # Naive comparison (same row) against the aligned one: near the force's zero
    # crossing v changes by A w^2 h ~ 3e-4 m/s per interval, and df/dv ~ 3e5 N s/m,
    # so the naive error is tens of N, far beyond the aligned tolerance.
    aw = stroke.peak_velocity
    s = stroke.branch()
    p = m.params()
    naive = np.max(np.abs(r["f"] - m.force(v_in, 0.75, aw, s, p)))
    aligned = np.max(np.abs(r["f"][1:] - m.force(v_in[:-1], 0.75, aw, s[:-1], p)))
    f_c = default_start(model_description, "f_c")
    b_vm = m.vm_error_bound_finite_difference(stroke, f_c, lagged_readout=True)
    window = relay_window(stroke, v_in[:-1], default_start(model_description, "branch_deadband"))
    tol = loop_tolerance(stroke, v_in[:-1], 0.75, s[:-1], b_vm, p, window).max()
    print(f"\nfmpy timing: same-row max error {naive:.3g} N, aligned (row k+1 <-> t_k) {aligned:.3g} N, "
          f"aligned tolerance {tol:.3g} N")
    assert aligned <= tol
    assert naive > 10.0 * tol


# ---- 3. Fig. 3 force loops --------------------------------------------------------


def relay_window(stroke, v, deadband):
    """Samples where the FMU's documented branch relay (switch once v has turned
    back by more than branch_deadband from its last extreme; +1 at the start) may
    legitimately differ from s = sgn(dv/dt): within 2 deadbands of a velocity
    extreme (the sampled extremes are +-A w within A w phi^2/8 = 6e-8 m/s)."""
    return stroke.peak_velocity - np.abs(v) <= 2.0 * deadband


def loop_tolerance(stroke, v, current, s, b_vm, p, window=None):
    aw = stroke.peak_velocity
    tol = 2.0 * m.sensitivity_to_vm(v, current, aw, s, b_vm, p) + m.rounding_floor(v, current, aw, s, p)
    if window is not None:
        other = np.abs(m.force(v, current, aw, 1.0, p) - m.force(v, current, aw, -1.0, p))
        tol = tol + np.where(window, other, 0.0)
    return tol


def check_fig3_loop(fmu_path, model_description, frequency, current):
    stroke, r = simulate_loop(str(fmu_path), frequency, current)
    n = stroke.n_steps
    rec = r[1:]  # row k+1 <-> input at t_k (see the timing test)
    t = stroke.t[:n]
    v = stroke.v(t)
    s = stroke.branch(t)
    aw = stroke.peak_velocity
    p = m.params()
    f_c = default_start(model_description, "f_c")
    deadband = default_start(model_description, "branch_deadband")
    assert np.array_equal(rec["v"], v) and np.all(rec["i"] == current)

    # Peak velocity: eq. 6 gives A w exactly; the FMU's reconstruction stays within B.
    b_vm = m.vm_error_bound_finite_difference(stroke, f_c, lagged_readout=True)
    vm_err = np.max(np.abs(rec["v_m"] - aw))
    assert vm_err <= b_vm, f"|v_m - A w| = {vm_err:.3g} m/s exceeds the bound {b_vm:.3g}"

    # Stroke: the documented trapezoid sum of v gives x_k = A (phi/2) cot(phi/2) sin(w t_k)
    # exactly; the held-input row adds h v_k. Rounding: N additions of terms <= A phi,
    # 8 N eps A bounds it.
    phi = stroke.w * stroke.h
    x_expected = AMPLITUDE * (phi / 2.0) / math.tan(phi / 2.0) * np.sin(stroke.w * t) + stroke.h * v
    assert np.max(np.abs(rec["x"] - x_expected)) <= 8 * n * m.EPS * AMPLITUDE

    # Branch: equals sgn(dv/dt) everywhere but in the relay windows at the extremes.
    window = relay_window(stroke, v, deadband)
    assert np.all(rec["branch"][~window] == s[~window]), "branch differs from sgn(dv/dt) away from the extremes"

    # Eqs. 1-5 at the FMU's own v_m and branch: identical up to rounding.
    own = m.terms(v, current, rec["v_m"], rec["branch"], p)
    floor = m.rounding_floor(v, current, rec["v_m"], rec["branch"], p)
    assert np.all(np.abs(rec["f"] - own.f) <= floor), np.max(np.abs(rec["f"] - own.f) - floor)
    assert np.allclose(rec["f_t"], own.f_t, rtol=64 * m.EPS, atol=0)
    assert np.allclose(rec["v_h"], own.v_h, rtol=64 * m.EPS, atol=1e-300)

    # The loop against the independent computation with v_m = A w and s = sgn(dv/dt).
    f_ref = m.force(v, current, aw, s, p)
    tol = loop_tolerance(stroke, v, current, s, b_vm, p, window)
    err = np.abs(rec["f"] - f_ref)
    peak = np.max(np.abs(f_ref))
    worst = np.argmax(err - tol)
    print(
        f"\nloop {frequency:g} Hz {current:g} A: peak {peak:.1f} N, max |f - f_ref| {err.max():.3g} N "
        f"({err.max() / peak:.2e} of peak), max tol {tol.max():.3g} N ({tol.max() / peak:.2e}); "
        f"|v_m - A w| {vm_err:.2e} <= {b_vm:.2e} m/s"
    )
    assert np.all(err <= tol), (
        f"force off by {err[worst]:.4g} N > tol {tol[worst]:.4g} N at t = {t[worst]:.6f} s, v = {v[worst]:.6f} m/s"
    )

    # Hysteresis: at the same velocity the accelerating branch (second half of the
    # period, t = T - t_m) and the decelerating branch (t_m) differ by what the
    # independent model predicts; the force lags the velocity, so the accelerating
    # branch is never above the decelerating one.
    diffs = []
    half = n // 2
    for v_star in HYSTERESIS_VELOCITIES:
        if abs(v_star) >= aw:
            continue
        k_dec = 1 + int(np.argmin(np.abs(v[1:half] - v_star)))
        k_acc = n - k_dec
        assert s[k_dec] == -1 and s[k_acc] == 1
        fmu_diff = rec["f"][k_acc] - rec["f"][k_dec]
        predicted = m.force(v[k_acc], current, aw, 1.0, p) - m.force(v[k_dec], current, aw, -1.0, p)
        assert abs(fmu_diff - predicted) <= tol[k_acc] + tol[k_dec], (v_star, fmu_diff, predicted)
        assert fmu_diff <= tol[k_acc] + tol[k_dec]
        diffs.append((v_star, fmu_diff, predicted))
    print("  hysteresis f_acc - f_dec: " + ", ".join(f"v={a:+.2f}: {b:.2f} N (model {c:.2f})" for a, b, c in diffs))
    assert max(abs(d[1]) for d in diffs) > 0.5 * peak, "no hysteresis loop"

    # Asymmetry: the rebound peak is larger than the compression peak, by the predicted ratio.
    k_max, k_min = np.argmax(rec["f"]), np.argmin(rec["f"])
    ratio = -rec["f"][k_min] / rec["f"][k_max]
    ratio_ref = -f_ref.min() / f_ref.max()
    ratio_tol = ratio_ref * (tol.max() / -f_ref.min() + tol.max() / f_ref.max())
    assert ratio > 1.0
    assert abs(ratio - ratio_ref) <= ratio_tol, (ratio, ratio_ref)
    return rec


@pytest.mark.parametrize("current", FIG3A_CURRENTS)
def test_fig3a_loops_5hz(fmu_path, model_description, current):
    check_fig3_loop(fmu_path, model_description, 5.0, current)


@pytest.mark.parametrize("frequency", FIG3B_FREQUENCIES)
def test_fig3b_loops_075a(fmu_path, model_description, frequency):
    check_fig3_loop(fmu_path, model_description, frequency, 0.75)


def test_fig3a_force_increases_with_current(fmu_path):
    peaks = []
    for current in FIG3A_CURRENTS:
        _, r = simulate_loop(str(fmu_path), 5.0, current)
        peaks.append((r["f"][1:].max(), -r["f"][1:].min(), r["f_t"][1:].mean()))
    compression, rebound, f_t = map(np.array, zip(*peaks))
    print("\npeak compression / rebound force by current: "
          + ", ".join(f"{i:g} A: {c:.1f} / {r:.1f} N" for i, c, r in zip(FIG3A_CURRENTS, compression, rebound)))
    assert np.all(np.diff(compression) > 0)
    assert np.all(np.diff(rebound) > 0)
    assert np.all(np.diff(f_t) > 0)


# ---- 4. two instances at once ------------------------------------------------------


def test_two_instances_interleaved(unzip_dir, model_description):
    stroke = m.Stroke(AMPLITUDE, 2.5, 400, periods=1.5)
    t = stroke.t
    v = stroke.v()
    current = 0.75 + 0.5 * np.sin(2 * np.pi * 1.3 * t)
    configs = {"A": {"k5": 0.65}, "B": {"k5": 0.0, "hysteresis": False}}

    dampers = {name: Damper(unzip_dir, f"inst{name}", cfg) for name, cfg in configs.items()}
    assert dampers["A"].fmu.component != dampers["B"].fmu.component  # two fmi2Component pointers
    together = {name: {k: [] for k in ALL_OUTPUTS} for name in dampers}
    for k in range(len(t)):
        for d in dampers.values():
            d.set_inputs(v[k], current[k])
        for name, d in dampers.items():
            for key, value in d.read().items():
                together[name][key].append(value)
        if k + 1 < len(t):
            for d in dampers.values():
                d.step(t[k], t[k + 1] - t[k])
    for d in dampers.values():
        d.free()

    for name, cfg in configs.items():
        d = Damper(unzip_dir, f"solo{name}", cfg)
        solo = run(d, t, v, current)
        d.free()
        for key in ALL_OUTPUTS:
            assert np.array_equal(np.array(together[name][key]), solo[key]), f"instance {name}: {key} differs from solo"
        # Each follows eqs. 1-5 with its own parameters (at its own v_m and branch).
        p = m.params(**cfg)
        f_own = m.force(v, current, solo["v_m"], solo["branch"], p)
        assert np.all(np.abs(solo["f"] - f_own) <= m.rounding_floor(v, current, solo["v_m"], solo["branch"], p))

    f_a, f_b = np.array(together["A"]["f"]), np.array(together["B"]["f"])
    # k5 = 0.65 shifts the force by -k5 f_t (1 + k_v |v|) ~ -0.65 f_t: hundreds of N.
    assert np.max(np.abs(f_a - f_b)) > 0.3 * np.max(np.abs(f_a))


# ---- 5. saved and restored state --------------------------------------------------


def test_state_restore_same_and_other_process(unzip_dir, fmu_path, model_description, tmp_path):
    stroke = m.Stroke(AMPLITUDE, 5.0, 400, periods=2.0)
    t = stroke.t
    v = stroke.v()
    current = 0.6 + 0.4 * np.sin(2 * np.pi * 3.0 * t)
    # Non-default parameters: the fresh instance in the other process is left at
    # the defaults, so they must come back with the state.
    cfg = {"k5": 0.3, "f_c": 0.5, "branch_deadband": 2e-4}
    n1 = 260  # t1 = 0.13 s = 0.65 T: on the accelerating half, in rebound

    d = Damper(unzip_dir, "saved", cfg)
    advance(d, t, v, current, n1)
    state = d.fmu.getFMUstate()
    blob = d.fmu.serializeFMUstate(state)
    snapshot = d.read()
    uninterrupted = run(d, t, v, current, k_start=n1)

    # (a) same instance: back to t1 and again.
    d.fmu.setFMUstate(state)
    assert d.read() == snapshot
    again = run(d, t, v, current, k_start=n1)
    d.fmu.freeFMUstate(state)
    d.free()
    for key in ALL_OUTPUTS:
        assert np.array_equal(again[key], uninterrupted[key]), f"{key} differs after setFMUstate"

    # (b) a separate Python process: fresh instance, deSerialize + setFMUstate.
    state_file = tmp_path / "state.bin"
    state_file.write_bytes(blob)
    inputs = tmp_path / "inputs.npz"
    np.savez(inputs, t=t[n1:], v=v[n1:], i=current[n1:])
    out = tmp_path / "out.npz"
    proc = subprocess.run(
        [sys.executable, str(HERE / "restore_worker.py"), str(fmu_path), str(state_file), str(inputs), str(out)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    other = np.load(out)
    for key in ALL_OUTPUTS:
        assert other[f"snapshot_{key}"] == snapshot[key], key
        assert np.array_equal(other[key], uninterrupted[key]), f"{key} differs in the other process"

    # The check has teeth: a fresh instance (defaults, no restored state) driven
    # over t1..t2 behaves differently.
    fresh = Damper(unzip_dir, "fresh", None, start_time=t[n1])
    unrestored = run(fresh, t[n1:], v[n1:], current[n1:])
    fresh.free()
    assert not np.array_equal(unrestored["f"], uninterrupted["f"])
    print(f"\nstate: {len(blob)} bytes; restored runs identical over {len(t) - n1} points")


# ---- 6./7. runs with exact input derivatives --------------------------------------


def run_with_derivatives(unzip_dir, model_description, stroke, v, dvdt, current, cfg=None):
    d = Damper(unzip_dir, "derivatives", cfg)
    rec = run(d, stroke.t, v, current, dvdt=dvdt)
    d.free()
    return rec


@pytest.mark.parametrize("frequency,current", [(1.0, 0.75), (5.0, 0.0), (5.0, 0.75), (5.0, 1.5), (10.0, 0.75)])
def test_input_derivatives(unzip_dir, model_description, frequency, current):
    stroke = m.Stroke(AMPLITUDE, frequency, N_PER_PERIOD)
    t, v, dvdt = stroke.t, stroke.v(), stroke.dvdt()
    rec = run_with_derivatives(unzip_dir, model_description, stroke, v, dvdt, current)
    aw = stroke.peak_velocity
    n = len(t)
    p = m.params()

    # a is the supplied derivative itself.
    assert np.array_equal(rec["a"], dvdt)
    # The branch is its sign; at t = 0 (dv/dt = 0) it is held at the documented start, +1.
    s = np.sign(dvdt)
    s[s == 0] = 1.0
    assert np.all(rec["branch"] == s)
    # Hermite stroke: x_k = rho A sin(w t_k), rho = 1 - phi^4/720 + ..., plus rounding.
    phi = stroke.w * stroke.h
    rho = (phi / 2.0) / math.tan(phi / 2.0) + phi**2 / 12.0
    x_err = np.max(np.abs(rec["x"] - AMPLITUDE * np.sin(stroke.w * t)))
    assert x_err <= AMPLITUDE * (abs(1.0 - rho) + 8 * n * m.EPS)
    b_vm = m.vm_error_bound_with_derivative(stroke)
    vm_err = np.max(np.abs(rec["v_m"] - aw))
    assert vm_err <= b_vm, (vm_err, b_vm)
    assert np.max(np.abs(rec["v_m_raw"] - aw)) <= b_vm

    f_ref = m.force(v, current, aw, s, p)
    tol = loop_tolerance(stroke, v, current, s, b_vm, p)
    err = np.abs(rec["f"] - f_ref)
    peak = np.max(np.abs(f_ref))
    print(
        f"\nderivatives {frequency:g} Hz {current:g} A: max |f - f_ref| {err.max():.3g} N "
        f"({err.max() / peak:.2e} of peak), max tol {tol.max():.3g} N; |v_m - A w| {vm_err:.2e} <= {b_vm:.2e}"
    )
    assert np.all(err <= tol), (err.max(), tol[np.argmax(err - tol)])


def test_mean_model_has_no_loop(unzip_dir, model_description):
    """hysteresis = false: f(t_k) = f(T - t_k), where v is the same and dv/dt opposite."""
    stroke = m.Stroke(AMPLITUDE, 5.0, N_PER_PERIOD)
    n = stroke.n_steps
    v, dvdt = stroke.v(), stroke.dvdt()
    k = np.arange(1, n // 2)
    v[n - k] = v[k]  # the same velocity bit for bit on both branches
    dvdt[n - k] = -dvdt[k]
    current = 0.75
    aw = stroke.peak_velocity
    b_vm = m.vm_error_bound_with_derivative(stroke)

    for hysteresis in (False, True):
        p = m.params(hysteresis=hysteresis)
        rec = run_with_derivatives(unzip_dir, model_description, stroke, v, dvdt, current, {"hysteresis": hysteresis})
        assert np.all(rec["branch"][k] == -1) and np.all(rec["branch"][n - k] == 1)
        fmu_diff = rec["f"][n - k] - rec["f"][k]
        predicted = m.force(v[n - k], current, aw, 1.0, p) - m.force(v[k], current, aw, -1.0, p)
        tol = loop_tolerance(stroke, v[k], current, -1.0, b_vm, p) + loop_tolerance(
            stroke, v[n - k], current, 1.0, b_vm, p
        )
        assert np.all(np.abs(fmu_diff - predicted) <= tol)
        print(f"\nhysteresis={hysteresis}: max |f_acc - f_dec| at equal v = {np.max(np.abs(fmu_diff)):.3g} N "
              f"(tol {tol.max():.3g} N)")
        if hysteresis:
            assert np.max(np.abs(fmu_diff)) > 0.5 * np.max(np.abs(rec["f"]))
        else:
            assert np.all(predicted == 0.0)
            assert np.all(np.abs(fmu_diff) <= tol)


def test_symmetric_reduction_is_odd(unzip_dir, model_description):
    """k5 = k6 = 0, k1e = k1c: f(-v) = -f(v) on the opposite branch (t and t + T/2)."""
    stroke = m.Stroke(AMPLITUDE, 5.0, N_PER_PERIOD)
    n = stroke.n_steps
    half = n // 2
    v, dvdt = stroke.v(), stroke.dvdt()
    k = np.arange(0, half + 1)
    v[half + k] = -v[k]
    dvdt[half + k] = -dvdt[k]
    k = np.arange(1, half)  # dv/dt = 0 at k = 0 and k = n/2: branch held there
    current = 0.75
    aw = stroke.peak_velocity
    b_vm = m.vm_error_bound_with_derivative(stroke)
    symmetric = {"k5": 0.0, "k6": 0.0, "k1e": m.TABLE_1["k1c"]}

    for cfg, expect_odd in ((symmetric, True), ({}, False)):
        p = m.params(**cfg)
        rec = run_with_derivatives(unzip_dir, model_description, stroke, v, dvdt, current, cfg)
        assert np.all(rec["branch"][half + k] == -rec["branch"][k])
        s = np.sign(dvdt)
        fmu_sum = rec["f"][half + k] + rec["f"][k]
        predicted = m.force(v[half + k], current, aw, s[half + k], p) + m.force(v[k], current, aw, s[k], p)
        tol = loop_tolerance(stroke, v[k], current, s[k], b_vm, p) + loop_tolerance(
            stroke, v[half + k], current, s[half + k], b_vm, p
        )
        assert np.all(np.abs(fmu_sum - predicted) <= tol)
        print(f"\n{'symmetric' if expect_odd else 'Table 1'}: max |f(t + T/2) + f(t)| = {np.max(np.abs(fmu_sum)):.3g} N "
              f"(tol {tol.max():.3g} N)")
        if expect_odd:
            assert np.all(predicted == 0.0)
            assert np.all(np.abs(fmu_sum) <= tol)
        else:
            assert np.max(np.abs(fmu_sum)) > 0.3 * np.max(np.abs(rec["f"]))
