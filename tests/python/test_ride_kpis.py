"""QuarterCar.fmu's ride KPIs (docs/MODEL.md, "Ride comfort and road holding") against
independent computations from the FMU's own densely sampled outputs.

Run from the repository root after `cargo fmu`:
    .venv/bin/python -m pytest tests/python/test_ride_kpis.py -q -s

The Wk weighting is written here again from the standard's parameters (ISO 2631-1 via
ISO 8041: f1 0.4 Hz, f2 100 Hz, f3 = f4 12.5 Hz, Q4 0.63, f5 2.37 Hz, Q5 0.91, f6 3.35 Hz,
Q6 0.91, Q1 = Q2 = 1/sqrt 2) as polynomials, and applied to the sampled v_s by
scipy.signal.lsim through Wk(s) s, with a first-order hold between samples.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy import signal

import qc_support as qs

G = 9.80665
STATIC_LOAD = (qs.M_S + qs.M_U) * G
KPIS = ("a_s_wk_rms", "tire_load_ratio_rms", "x_rel_rms", "x_rel_max_abs", "lift_off_time")


def wk_polynomials(extra_s: int = 0):
    """Numerator and denominator of Wk(s) s^extra_s, from the four factors."""
    w = {k: 2 * np.pi * f for k, f in dict(w1=0.4, w2=100.0, w3=12.5, w4=12.5, w5=2.37, w6=3.35).items()}
    q1 = q2 = 1 / np.sqrt(2)
    q4, q5, q6 = 0.63, 0.91, 0.91
    num = [1.0, 0.0, 0.0]                                   # Hh: s^2 / (s^2 + w1 s / Q1 + w1^2)
    den = [1.0, w["w1"] / q1, w["w1"] ** 2]
    num = np.polymul(num, [w["w2"] ** 2])                   # Hl
    den = np.polymul(den, [1.0, w["w2"] / q2, w["w2"] ** 2])
    num = np.polymul(num, [1 / w["w3"], 1.0])               # Ht
    den = np.polymul(den, [1 / w["w4"] ** 2, 1 / (q4 * w["w4"]), 1.0])
    num = np.polymul(num, np.array([1 / w["w5"] ** 2, 1 / (q5 * w["w5"]), 1.0]) * (w["w5"] / w["w6"]) ** 2)
    den = np.polymul(den, [1 / w["w6"] ** 2, 1 / (q6 * w["w6"]), 1.0])
    num = np.polymul(num, [1.0] + [0.0] * extra_s)
    return num, den


def wk_magnitude(f: float) -> float:
    num, den = wk_polynomials()
    s = 2j * np.pi * f
    return abs(np.polyval(num, s) / np.polyval(den, s))


def test_the_independent_weighting_has_the_table_values():
    for f, table in [(0.5, 0.418), (1.0, 0.482), (6.3, 1.054), (12.5, 0.902), (80.0, 0.132)]:
        assert abs(wk_magnitude(f) - table) <= 5e-4, f


def run(start_values: dict, stop: float, step: float, fmi_type="CoSimulation", outputs=None, **kw):
    values = dict(start_values)
    return simulate_fmu(
        str(qs.fmu_path()),
        stop_time=stop,
        output_interval=step,
        fmi_type=fmi_type,
        start_values=values,
        output=outputs or ["a_s", "v_s", "x_rel", "v_rel", "f_tire", "a_s_wk", *KPIS],
        **kw,
    )


def fundamental(t, y, f):
    """The complex amplitude of y's component at f over a whole number of periods."""
    return 2 * np.mean(y * np.exp(-2j * np.pi * f * t))


@pytest.mark.parametrize("frequency", [1.2, 6.0])
def test_a_s_wk_in_steady_state_is_the_fundamental_weighted(frequency):
    # Passive, on the built-in sine: the filter is linear, so the fundamental of a_s_wk is
    # Wk(f) times that of a_s. Over the last 5 s of 20 (whole periods; the 0.4 Hz band
    # limit's transient has decayed by e^-27, the peak-velocity filter's by e^-24), sampled
    # at 1 ms, the DFT coefficient is off by the aliases of harmonics above 500 Hz, which
    # the weighting suppresses. Bound: 2e-3 of the amplitude.
    r = run(dict(control=0, i_passive=0.5, road_amplitude=0.01, road_frequency=frequency), 20.0, 1e-3)
    t = r["time"]
    last = t > 15.0 + 1e-9
    a = fundamental(t[last], r["a_s"][last], frequency)
    aw = fundamental(t[last], r["a_s_wk"][last], frequency)
    ratio = abs(aw) / abs(a)
    print(f"{frequency} Hz: |a_s_wk| / |a_s| = {ratio:.6f}, |Wk| = {wk_magnitude(frequency):.6f}")
    assert abs(ratio / wk_magnitude(frequency) - 1) < 2e-3


def independent_kpis(r, window_start):
    """The KPIs from the sampled outputs: a_s_wk from v_s by lsim, the RMS values by the
    trapezoid over [window_start, end], the largest |x_rel| and the lift-off time from the
    samples."""
    t = r["time"]
    num, den = wk_polynomials(extra_s=1)
    _, a_s_wk, _ = signal.lsim((num, den), r["v_s"], t, interp=True)
    inside = t >= window_start - 1e-12
    span = t[-1] - window_start
    rms = lambda y: np.sqrt(np.trapezoid(y[inside] ** 2, t[inside]) / span)
    ratio = r["f_tire"] / STATIC_LOAD
    lifted = (1 + ratio[inside]) < 0
    return dict(
        a_s_wk=a_s_wk,
        a_s_wk_rms=rms(a_s_wk),
        tire_load_ratio_rms=rms(ratio),
        x_rel_rms=rms(r["x_rel"]),
        x_rel_max_abs=np.max(np.abs(r["x_rel"][inside])),
        lift_off_time=np.count_nonzero(lifted) * (t[1] - t[0]),
    )


def hold_error_bound(t, v_s):
    """How far lsim's first-order hold of v_s can move a_s_wk: the hold is off by at most
    T^2/8 max|v_s''| (from the sampled second differences, where v_s'' = a_s' is bounded;
    the switches' kinks count as one sample each), and the response to an input error e is
    at most max|e| times the L1 norm of the impulse response of Wk(s) s."""
    T = t[1] - t[0]
    second = np.abs(np.diff(v_s, 2)) / T**2
    num, den = wk_polynomials(extra_s=1)
    ti = np.arange(0, 20.0, 1e-5)
    _, g = signal.impulse((num, den), T=ti)
    l1 = np.trapezoid(np.abs(g), ti)
    return T**2 / 8 * np.max(second) * l1


CASES = {
    # 2.5 cm at 10 Hz under skyhook: near wheel hop, so the tire lifts off.
    "skyhook_10Hz": dict(control=1, road_amplitude=0.025, road_frequency=10.0),
    "passive_1.2Hz": dict(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=1.2),
}


@pytest.mark.parametrize("case", CASES)
def test_the_kpis_are_the_independent_computation(case):
    start = dict(CASES[case], kpi_start_time=1.0, tolerance=1e-9)
    step = 1e-4
    r = run(start, 3.0, step)
    ref = independent_kpis(r, 1.0)
    t = r["time"]
    bound = hold_error_bound(t, r["v_s"])
    err = np.max(np.abs(r["a_s_wk"] - ref["a_s_wk"]))
    scale = np.max(np.abs(ref["a_s_wk"]))
    print(f"{case}: max |a_s_wk - lsim| = {err:.3e} (bound {bound:.3e}) of {scale:.3f} m/s2")
    assert err <= bound + 1e-9 * scale
    # The RMS of a signal known to within `bound` is known to within `bound`; the
    # trapezoid over 1e-4 s samples adds h^2/12 max|(y^2)''| relatively, under 1e-5 here.
    got = {k: r[k][-1] for k in KPIS}
    print(case, {k: (float(got[k]), float(ref[k])) for k in KPIS})
    assert abs(got["a_s_wk_rms"] - ref["a_s_wk_rms"]) <= bound + 1e-5 * ref["a_s_wk_rms"]
    for k in ("tire_load_ratio_rms", "x_rel_rms"):
        assert abs(got[k] / ref[k] - 1) < 1e-5, k
    # The FMU locates extrema between the samples, so it finds at least the samples'
    # largest, and at most T^2/8 max|a_rel| more (max|a_rel| < 2000 m/s2 here).
    assert ref["x_rel_max_abs"] <= got["x_rel_max_abs"] <= ref["x_rel_max_abs"] + step**2 / 8 * 2000
    # Lift-off: each crossing is located to within a sample by the sampled count.
    crossings = np.count_nonzero(np.diff(np.sign(1 + r["f_tire"] / STATIC_LOAD)))
    assert abs(got["lift_off_time"] - ref["lift_off_time"]) <= (crossings + 1) * step
    if case == "skyhook_10Hz":
        assert got["lift_off_time"] > 0.01, "the case is meant to lift off"


def test_model_exchange_agrees_with_co_simulation():
    # fmpy's CVode on the Model Exchange interface (the filter and the integrals are
    # continuous states there, lift-off an event indicator, the window's start a time
    # event) against Co-Simulation at a tight tolerance: the states agree to 1e-4 of
    # their amplitude (test_model_exchange.py); the KPIs, integrals of them, to 1e-3.
    # The trace is compared at 0.1 ms Co-Simulation steps: a switch inside a sample period
    # moves the Co-Simulation a_s_wk by about 1e3 s^-2 |jump of a_s| T^2 (docs/MODEL.md),
    # 2.5e-3 m/s2 at 1 ms for this run's 2.2 m/s2 skyhook jumps, 2.5e-5 at 0.1 ms.
    start = dict(control=1, road_amplitude=0.025, road_frequency=1.2, kpi_start_time=0.5)
    cs = run(dict(start, tolerance=1e-10), 3.0, 1e-4)
    me = run(start, 3.0, 1e-3, fmi_type="ModelExchange", relative_tolerance=1e-8)
    for k in ("a_s_wk_rms", "tire_load_ratio_rms", "x_rel_rms", "x_rel_max_abs"):
        print(f"{k}: CS {cs[k][-1]:.6g}, ME {me[k][-1]:.6g}")
        assert abs(me[k][-1] / cs[k][-1] - 1) < 1e-3, k
    # fmpy adds rows at events: compare the rows on the output grid (the last at a time).
    amp = qs.amplitude(cs["a_s_wk"])
    grid = np.round(me["time"] / 1e-3)
    on_grid = np.abs(me["time"] - grid * 1e-3) < 1e-12
    last = np.append(grid[1:] != grid[:-1], True)
    rows = on_grid & last
    index = 10 * grid[rows].astype(int)
    diff = np.max(np.abs(me["a_s_wk"][rows] - cs["a_s_wk"][index]))
    print(f"a_s_wk: max |ME - CS| = {diff:.3e} of {amp:.3f} m/s2 at {np.count_nonzero(rows)} points")
    assert diff < 1e-4 * amp
    assert np.all(me["a_s_wk_rms"][me["time"] < 0.5 - 1e-9] == 0)


def test_kpis_off_gives_zeros_and_the_same_other_outputs():
    outputs = ["x_s", "x_u", "v_s", "v_u", "a_s", "a_u", "f", "i", "v_m", "f_tire", "a_s_max", "a_s_min",
               "work_road", "dissipated_damper", "dissipated_tire", "energy", "internal_steps", "events"]
    start = dict(control=1, road_amplitude=0.025, road_frequency=10.0)
    on = run(start, 1.0, 1e-3, outputs=outputs + ["a_s_wk", *KPIS])
    off = run(dict(start, kpis=False), 1.0, 1e-3, outputs=outputs + ["a_s_wk", *KPIS])
    for k in outputs:
        assert np.array_equal(on[k], off[k]), k
    for k in ["a_s_wk", *KPIS]:
        assert np.all(off[k] == 0), k
        assert np.any(on[k] != 0), k


def test_kpi_start_time_excludes_the_earlier_part():
    start = dict(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=1.2)
    whole = run(start, 4.0, 1e-3)
    late = run(dict(start, kpi_start_time=2.0), 4.0, 1e-3)
    t = late["time"]
    for k in ("a_s_wk_rms", "tire_load_ratio_rms", "x_rel_rms", "x_rel_max_abs"):
        assert np.all(late[k][t < 2.0] == 0), k
    # The filter itself runs from the start either way.
    assert np.array_equal(whole["a_s_wk"], late["a_s_wk"])
    ref = independent_kpis(late, 2.0)
    for k in ("tire_load_ratio_rms", "x_rel_rms"):
        assert abs(late[k][-1] / ref[k] - 1) < 1e-4, k
        assert abs(whole[k][-1] / late[k][-1] - 1) > 1e-3, k
