"""The start defaults that decide a transient: QuarterCar's `v_m_start` and MRDamper's `x_start`.

- QuarterCar: the default `v_m_start = 0` is eq. 6 at the start of every run from rest at
  equilibrium (the rule MRDamper's `filter_start_steady` follows), so deriving it would change
  nothing there; a release from a displaced start is where the two differ, and the FMU's eq. 6 at
  that start is checked against the equations evaluated by hand.
- MRDamper: the FMU does not estimate the stroke centre, because an estimate from the stroke seen
  so far moves a centred stroke off centre; how far, for the running mean and for a low-pass at
  the filter's 0.25 Hz, is computed here from the strokes alone.

Each number the documents quote is looked for in the documents that quote it.
"""

from __future__ import annotations

import functools

import numpy as np
from fmpy import read_model_description, simulate_fmu
from scipy.signal import lsim, lti

import guidance_studies as studies
import mr_model
from test_guidance import CAR_HTML, DAMPER_HTML, README, quoted

RELEASE = 0.02  # m: the sprung mass released 2 cm above equilibrium, wheel at rest on the road
RELEASE_STOP = 3.0  # s
RELEASE_CURRENT = 0.5  # A, passive (i_passive's default)


def release(v_m_start: float | None):
    start = {"control": 0, "x_s_start": RELEASE, "road_amplitude": 0.0}
    if v_m_start is not None:
        start["v_m_start"] = v_m_start
    return simulate_fmu(studies.fmu("QuarterCar"), stop_time=RELEASE_STOP, output_interval=1e-3,
                        start_values=start, output=["a_s_max", "a_s_min", "v_m", "v_m_raw", "x_s"])


def peak_a_s(r) -> float:
    return float(max(r["a_s_max"].max(), -r["a_s_min"].min()))


@functools.cache
def release_runs():
    default = release(None)
    eq6_start = float(default["v_m_raw"][0])
    return default, eq6_start, release(eq6_start)


def test_from_rest_the_default_is_eq6_at_the_start():
    """On the bump and on the built-in road, from rest at equilibrium: eq. 6 at the start is 0,
    the default v_m_start, so a default derived from the start would leave these runs as they are."""
    bump = studies.quarter_car_recorded(1e-3, {"control": 0}, ["v_m", "v_m_raw"])
    road = simulate_fmu(studies.fmu("QuarterCar"), stop_time=0.01, output_interval=1e-3,
                        output=["v_m", "v_m_raw"])
    for r in (bump, road):
        assert r["v_m_raw"][0] == 0.0 and r["v_m"][0] == 0.0


def test_release_eq6_at_the_start_by_hand():
    """Released 2 cm up: eq. 6 at the start is sqrt(-x a) with x = x_u - x_s and a = a_u - a_s
    from eq. 7 (springs, and the damper's force at v = 0 on the accelerating branch at v_m = 0)."""
    md = read_model_description(studies.fmu("QuarterCar"))
    start = {v.name: float(v.start) for v in md.modelVariables
             if v.causality == "parameter" and v.type == "Real"}
    default, eq6_start, _ = release_runs()
    f = float(mr_model.force(0.0, RELEASE_CURRENT, 0.0, +1.0))
    spring = start["k_s"] * (RELEASE - 0.0)  # k_s (x_s - x_u)
    a_s = (-spring + f) / start["m_s"]
    a_u = (spring - f) / start["m_u"]  # the tire is at rest at its equilibrium
    x = 0.0 - RELEASE
    by_hand = np.sqrt(max(-x * (a_u - a_s), 0.0))
    assert default["v_m"][0] == 0.0
    assert abs(eq6_start - by_hand) <= 1e-12 * by_hand, (eq6_start, by_hand)


def test_release_depends_on_the_filter_start():
    """The numbers the guidance quotes for the release: peak |a_s| and the overshoot of x_s."""
    default, eq6_start, derived = release_runs()
    assert 0.5 < eq6_start < 0.8
    assert peak_a_s(derived) > 2 * peak_a_s(default)
    phrases = [
        f"{eq6_start:.2f} m/s",
        f"{peak_a_s(default):.2f} m/s2",
        f"{peak_a_s(derived):.2f} m/s2",
        f"{-default['x_s'].min() * 1e3:.1f} mm",
        f"{-derived['x_s'].min() * 1e3:.1f} mm",
    ]
    quoted({"README.md": README, "QuarterCar.html": CAR_HTML}, phrases)


def low_pass(x, t, f_c=0.25):
    """H(s) = 1/(s/wc + 1)^2 from rest at 0, the peak-velocity filter's form."""
    wc = 2 * np.pi * f_c
    return lsim(lti([wc**2], [1.0, 2 * wc, wc**2]), x, t)[1]


def running_mean(x):
    return np.cumsum(x) / np.arange(1, len(x) + 1)


def test_a_causal_centre_estimate_moves_a_centred_stroke():
    """Fig. 3's stroke (6.25 mm, 5 Hz, from mid-stroke, its third cycle kept) is centred with the
    default x_start = 0; the three-sine stroke starts 5.38 mm off centre. What an estimate of the
    centre from the stroke so far gives on each."""
    amplitude, frequency = 6.25e-3, 5.0
    t3 = np.arange(0.0, 3 / frequency + 1e-12, 1 / frequency / 500)
    x3 = amplitude * np.sin(2 * np.pi * frequency * t3)
    third = t3 >= 2 / frequency - 1e-12
    mean_offset = np.abs(running_mean(x3)[third]).max()
    filtered = low_pass(x3, t3)[third]

    h = studies.STROKE_H
    t = studies.times(studies.STROKE_STOP, h)
    x, v, _ = studies.stroke(t)
    integrated = np.concatenate([[0.0], np.cumsum(0.5 * h * (v[1:] + v[:-1]))])
    offset = -x[0]  # the true centre of the integrated stroke
    estimate = low_pass(integrated, t)
    after = {s: -estimate[int(round(s / h))] for s in (1.0, 4.0)}
    assert abs(after[4.0] - -offset) < 0.05 * abs(offset)
    phrases = [
        f"{mean_offset * 1e3:.2f} mm",
        f"{filtered.min() * 1e3:.2f} to {filtered.max() * 1e3:.2f} mm",
        f"{after[1.0] * 1e3:.2f} mm after 1 s",
        f"{after[4.0] * 1e3:.2f} mm after 4 s",
    ]
    quoted({"README.md": README, "MRDamper.html": DAMPER_HTML}, phrases)
