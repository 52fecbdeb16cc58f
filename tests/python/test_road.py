"""Road.fmu through fmpy: the ISO 8608 spectrum of a long run, its RMS, v_r as the time
derivative of x_r, the same values at every communication step and under Model Exchange,
and the bump with its time events.

Run from the repository root after `cargo fmu`:
    .venv/bin/python -m pytest tests/python/test_road.py -q -s
(-s prints the measured errors next to their bounds).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.signal import welch

from conftest import REPO_ROOT

ROAD = REPO_ROOT / "fmu" / "Road.fmu"
N0 = 0.1
CLASS_C = 256e-6
BAND = (0.011, 2.83)


@pytest.fixture(scope="module")
def road():
    if not ROAD.is_file():
        pytest.fail(f"{ROAD} not found: build it with `cargo fmu`", pytrace=False)
    return str(ROAD)


def band_power(gd_n0, w, a, b):
    """The integral of Gd(n0) (n/n0)^-w from a to b, in closed form."""
    if w == 1.0:
        return gd_n0 * N0 * np.log(b / a)
    e = 1.0 - w
    return gd_n0 * N0 * ((b / N0) ** e - (a / N0) ** e) / e


def run(road, stop, step, fmi_type="CoSimulation", **start):
    return simulate_fmu(road, fmi_type=fmi_type, stop_time=stop, output_interval=step,
                        start_values=start, output=["x_r", "v_r", "distance"],
                        **({"solver": "CVode"} if fmi_type == "ModelExchange" else {}))


def test_validates_and_has_both_interfaces(road):
    assert validate_fmu(road) == []
    md = read_model_description(road)
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.numberOfEventIndicators == 0
    assert not md.derivatives, "no continuous states"


@pytest.mark.parametrize("waviness", [2.0, 3.0])
def test_octave_bands_of_a_long_run_follow_iso_8608(road, waviness):
    # 20 km at 40 m/s sampled every 0.1 m (Nyquist 5 cycles/m, above n_max). Welch's
    # segments of 2^15 samples (3.3 km) resolve 3e-4 cycles/m, 36 bins in the lowest
    # octave band.
    speed, dx, length = 40.0, 0.1, 20_000.0
    r = run(road, length / speed, dx / speed, speed=speed, waviness=waviness, seed=11)
    assert np.allclose(np.diff(r["distance"]), dx, rtol=1e-9)
    n, psd = welch(r["x_r"], fs=1.0 / dx, nperseg=2**15, window="hann", detrend=False)
    dn = n[1] - n[0]
    print()
    worst = 0.0
    for j in range(-6, 2):  # octave bands centred on 2^j cycles/m: 0.011 to 2.83
        a, b = 2.0**j / np.sqrt(2.0), 2.0**j * np.sqrt(2.0)
        assert BAND[0] <= a and b <= BAND[1]
        inside = (n >= a) & (n < b)
        measured = psd[inside].sum() * dn
        expected = band_power(CLASS_C, waviness, a, b)
        error = measured / expected - 1.0
        worst = max(worst, abs(error))
        print(f"w = {waviness}: band {a:.4f}-{b:.4f} cycles/m: PSD {error:+.2%} from ISO 8608")
        assert abs(error) < 0.10
    print(f"w = {waviness}: worst band {worst:.2%} (bound 10%)")


def test_rms_is_the_integral_of_the_psd(road):
    expected = np.sqrt(band_power(CLASS_C, 2.0, *BAND))  # 15.2 mm
    r = simulate_fmu(road, stop_time=0.0, output=["x_r_rms"])
    assert r["x_r_rms"][-1] == pytest.approx(expected, rel=1e-9)
    # Over 20 km the cross terms of the lowest cosines (2.4e-4 cycles/m apart) average to
    # about 1 / (pi L dn) = 7% of the mean square at most; 4 seeds are checked.
    for seed in [1, 2, 3, 4]:
        x = run(road, 500.0, 2.5e-3, speed=40.0, seed=seed)["x_r"]
        rms = np.sqrt(np.mean(x**2))
        print(f"seed {seed}: RMS over 20 km {rms * 1e3:.2f} mm, integral of the PSD {expected * 1e3:.2f} mm")
        assert abs(rms / expected - 1.0) < 0.05


def test_v_r_is_the_time_derivative_of_x_r(road):
    h = 1e-5
    r = run(road, 2.0, h, speed=30.0, seed=5)
    difference = (r["x_r"][2:] - r["x_r"][:-2]) / (2 * h)
    v = r["v_r"][1:-1]
    # Central differences err by h^2/6 |x'''|; the fastest cosine is at 2.83 cycles/m x
    # 30 m/s = 85 Hz, (2 pi 85 h)^2 / 6 = 5e-7 of its part, plus rounding 2e-16 x / h.
    error = np.abs(difference - v).max() / np.abs(v).max()
    print(f"\nmax |dx_r/dt - v_r| / max |v_r| = {error:.1e}")
    assert error < 1e-5


def test_the_same_values_at_every_step_and_under_model_exchange(road):
    start = dict(speed=25.0, seed=3, bump_height=0.03, bump_length=1.0, bump_position=20.0)
    fine = run(road, 2.0, 1e-3, **start)
    coarse = run(road, 2.0, 4e-2, **start)
    me = run(road, 2.0, 1e-3, fmi_type="ModelExchange", **start)
    by_time = {t: (x, v) for t, x, v in zip(fine["time"], fine["x_r"], fine["v_r"])}
    # Model Exchange records a time event twice: before it (the limit from before the
    # bump's edge) and after (the value Co-Simulation gives there); the second is compared.
    after_events = np.append(np.diff(me["time"]) != 0, True)
    matched = 0
    for result in (coarse, me[after_events]):
        for t, x, v in zip(result["time"], result["x_r"], result["v_r"]):
            if t in by_time:
                assert (x, v) == by_time[t], t
                matched += 1
    assert matched > len(fine) + len(coarse) - 10


def test_bump_shape_and_time_events(road):
    speed, height, length, position = 20.0, 0.05, 2.0, 30.0
    start = dict(road_class=0, Gd_n0=0.0, speed=speed, bump_height=height,
                 bump_length=length, bump_position=position)
    r = run(road, 3.0, 1e-3, **start)
    s = r["distance"]
    u = (s - position) / length
    on = (u >= 0) & (u < 1)
    assert np.abs(r["x_r"] - np.where(on, height * np.sin(np.pi * u), 0.0)).max() < 1e-15
    v = np.where(on, speed * height * np.pi / length * np.cos(np.pi * u), 0.0)
    assert np.abs(r["v_r"] - v).max() < 1e-14
    # Under Model Exchange the two edges (s = 30 m and 32 m: t = 1.5 s and 1.6 s) are time
    # events: fmpy stops there and records the values before and after.
    me = run(road, 3.0, 1e-3, fmi_type="ModelExchange", **start)
    t = me["time"]
    repeated = sorted(set(t[1:][np.diff(t) == 0]))
    assert repeated == [pytest.approx(1.5, abs=1e-12), pytest.approx(1.6, abs=1e-12)]
    # v_r rises by speed height pi / length at both: from 0 at the start, from the falling
    # slope back to 0 at the end.
    jump = speed * height * np.pi / length
    for edge, after in zip(repeated, (jump, 0.0)):
        k = np.flatnonzero(t == edge)
        assert len(k) == 2
        assert me["v_r"][k[1]] - me["v_r"][k[0]] == pytest.approx(jump, rel=1e-12)
        assert me["v_r"][k[1]] == pytest.approx(after, abs=1e-12)
