"""fmpy tests of QuarterCar.fmu's controllers beyond eq. 8: groundhook (control 2),
hybrid skyhook-groundhook (3, hybrid_alpha 0.5) and continuous skyhook (4), under
Co-Simulation against the independent reference and under Model Exchange against
Co-Simulation, and what each controller is for.

Run from the repository root:
    .venv/bin/python -m pytest tests/python/test_controllers.py -q -s

The reference is reference/data/<run>.csv, written by reference/quarter_car_reference.py
with the control laws of reference/controllers.py (scipy Radau, every switch and kink
located); the accuracy asked is the one test_quarter_car.py asks of eq. 8: every state at
every 1 ms point within 1e-4 of its amplitude at the FMU's tolerance 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

import qc_support as qs
from test_model_exchange import CS_TOLERANCE, cs_run, me_run, worst_difference
from test_quarter_car import REFERENCE_TOLERANCE, REQUIRED_ACCURACY, nearest_switch, state_errors

SKYHOOK, GROUNDHOOK, HYBRID, CONTINUOUS_SKYHOOK = 1, 2, 3, 4

# The reference runs of the controllers (reference/controllers.py, RUNS there): FMU
# start values and duration; the laws' parameters at their defaults.
RUNS = {
    "groundhook_25mm_1.2Hz": (dict(control=GROUNDHOOK, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "groundhook_25mm_10Hz": (dict(control=GROUNDHOOK, road_amplitude=0.025, road_frequency=10.0), 2.0),
    "hybrid_0.5_25mm_1.2Hz": (dict(control=HYBRID, hybrid_alpha=0.5, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "hybrid_0.5_25mm_10Hz": (dict(control=HYBRID, hybrid_alpha=0.5, road_amplitude=0.025, road_frequency=10.0), 2.0),
    "continuous_skyhook_25mm_1.2Hz": (dict(control=CONTINUOUS_SKYHOOK, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "continuous_skyhook_25mm_10Hz": (dict(control=CONTINUOUS_SKYHOOK, road_amplitude=0.025, road_frequency=10.0), 2.0),
}
ON_OFF_RUNS = [n for n, (start, _) in RUNS.items() if start["control"] in (GROUNDHOOK, HYBRID)]
# The runs with committed reference data: the continuous skyhook at 10 Hz has none,
# because the reference's own accuracy check (its re-run at rtol/10) did not finish
# in over 30 min of CPU (reference/README.md); the other tests still run it.
REFERENCE_RUNS = [n for n in RUNS if n != "continuous_skyhook_25mm_10Hz"]
G = 9.80665


_cache: dict = {}


def fmu_run(name, **overrides):
    """The FMU on the built-in road for run `name` at 1 ms communication steps (cached)."""
    key = (name, tuple(sorted(overrides.items())))
    if key not in _cache:
        start, duration = RUNS[name]
        _cache[key] = qs.run_fmu({**start, **overrides}, duration, 1e-3)
    return _cache[key]


# ---- against the reference ------------------------------------------------------------


@pytest.mark.parametrize("name", REFERENCE_RUNS)
def test_reference_is_accurate_enough(name):
    """The reference's own error (its difference to a re-run at rtol/10, same switch
    sequence) is at most a tenth of what is asked of the FMU, and BDF agrees."""
    acc = qs.reference_accuracy(name)
    assert acc["same_switch_sequence"], name
    worst = max(acc["max_diff_rel_amplitude"][k] for k in qs.STATES)
    cross = max(acc["cross_method"]["max_diff_rel_amplitude"][k] for k in qs.STATES)
    print(f"\nreference {name}: own error <= {worst:.1e} of amplitude, BDF within {cross:.1e}")
    assert worst <= 0.1 * REQUIRED_ACCURACY, acc["max_diff_rel_amplitude"]
    assert cross <= 0.1 * REQUIRED_ACCURACY, acc["cross_method"]


@pytest.mark.parametrize("name", REFERENCE_RUNS)
def test_against_reference(qc_fmu, name):
    """Every state at every 1 ms point within 1e-4 of its amplitude, at tolerance 1e-9
    (the outputs read after doStep(t_k, h) belong to t_k + h, as the reference's rows)."""
    ref = qs.load_csv(qs.REFERENCE_DATA / f"{name}.csv")
    run = fmu_run(name, tolerance=REFERENCE_TOLERANCE)
    errs = state_errors(run, ref)
    n_ref = int(ref["n_branch"][-1] + ref["n_side"][-1] + ref["n_lock"][-1] + ref["n_unlock"][-1])
    print(
        f"\n{name}: FMU vs reference, max error / amplitude: "
        + ", ".join(f"{k} {e:.1e} (t = {t:.3f} s)" for k, (e, t) in errs.items())
        + f"; switches FMU {run['events'][-1]}, reference {n_ref} (lock {int(ref['n_lock'][-1])})"
    )
    bad = {k: v for k, v in errs.items() if v[0] > REQUIRED_ACCURACY}
    assert not bad, "; ".join(f"{k} {e:.2e} at t = {t:.3f} s ({nearest_switch(name, t)})" for k, (e, t) in bad.items())


@pytest.mark.parametrize("name", ON_OFF_RUNS)
def test_on_off_locks_where_the_reference_does(qc_fmu, name):
    """Groundhook and hybrid switch their current where v changes sign, so the damper
    can lock there (Filippov, docs/MODEL.md#sliding-lock): locked (control_state 2) at
    the reference's lock times, except within 1 ms of a lock or unlock; v_rel held at 0
    while locked; the current, also the duty-cycle average while locked, in [0, i_max]."""
    r = fmu_run(name)
    ref = qs.load_csv(qs.REFERENCE_DATA / f"{name}.csv")
    locked_fmu = np.asarray(r["control_state"]) == 2
    locked_ref = np.asarray(ref["locked"]) == 1
    times, kinds = qs.reference_events(name)
    t = np.asarray(ref["time"])
    near = np.zeros(len(t), dtype=bool)
    for ts in times[[k in ("lock", "unlock") for k in kinds]]:
        near |= np.abs(t - ts) <= 1e-3
    mismatch = (locked_fmu[: len(t)] != locked_ref) & ~near
    print(f"\n{name}: locked at {locked_fmu.sum()} samples (reference {locked_ref.sum()}); i in [{r['i'].min():.4f}, {r['i'].max():.4f}] A")
    assert not mismatch.any(), f"lock state differs from the reference at t = {t[mismatch][:10]}"
    assert np.all(np.abs(r["v_rel"][locked_fmu]) <= 1e-12)
    assert np.all((r["i"] >= 0.0) & (r["i"] <= qs.I_MAX))


@pytest.mark.parametrize("name", [n for n in RUNS if n.startswith("continuous")])
def test_continuous_skyhook_never_locks_and_follows_its_law(qc_fmu, name):
    """The continuous skyhook's current is continuous in the state, so the force is
    continuous at v = 0 and the damper cannot lock; at every sample
    i = clamp(k_sky_c v_s (v_s - v_u), 0, i_max) with the default k_sky_c = 50."""
    r = fmu_run(name)
    assert not np.any(r["control_state"] == 2)
    law = np.clip(50.0 * r["v_s"] * (r["v_s"] - r["v_u"]), 0.0, qs.I_MAX)
    assert np.max(np.abs(r["i"] - law)) <= 1e-12, np.max(np.abs(r["i"] - law))


# ---- what each controller is for ----------------------------------------------------------


def rms_after(run, key, t_from):
    y = np.asarray(run[key])[np.asarray(run["time"]) >= t_from]
    return float(np.sqrt(np.mean(y**2)))


def sine_run(control, frequency):
    duration = 4.0 if frequency < 5 else 2.0
    return qs.run_fmu(dict(control=control, road_amplitude=0.025, road_frequency=frequency), duration, 1e-3)


def test_groundhook_holds_the_road_at_wheel_hop_and_the_hybrid_lies_between(qc_fmu):
    """At 10 Hz (near the wheel-hop resonance, 12.5 Hz) on 25 mm the groundhook, which
    damps the wheel against the ground, makes the tire load vary less than eq. 8's
    skyhook, which leaves the wheel undamped whenever the body's condition is off; the
    hybrid (alpha 0.5) lies between. Measure: RMS of f_tire / ((m_s + m_u) g) over the
    second second. Measured: skyhook 1.97, hybrid 1.09, groundhook 1.07."""
    ratio = {c: rms_after(sine_run(c, 10.0), "f_tire", 1.0) / ((qs.M_S + qs.M_U) * G) for c in (SKYHOOK, HYBRID, GROUNDHOOK)}
    print(f"\ntire-load ratio RMS at 10 Hz: skyhook {ratio[SKYHOOK]:.3f}, hybrid {ratio[HYBRID]:.3f}, groundhook {ratio[GROUNDHOOK]:.3f}")
    assert ratio[GROUNDHOOK] < ratio[HYBRID] < ratio[SKYHOOK], ratio


def test_skyhook_isolates_the_body_at_its_resonance_and_the_hybrid_lies_between(qc_fmu):
    """At 1.2 Hz (body resonance) the skyhook laws, which damp the body against the sky,
    give the smallest sprung acceleration, the groundhook by far the largest, and the
    hybrid lies between. Measure: RMS of a_s over the last 2 s of 4. Measured: eq. 8
    1.51, continuous skyhook 1.47, hybrid 1.56, groundhook 7.50 m/s2."""
    a = {c: rms_after(sine_run(c, 1.2), "a_s", 2.0) for c in (SKYHOOK, CONTINUOUS_SKYHOOK, HYBRID, GROUNDHOOK)}
    print(f"\na_s RMS at 1.2 Hz: " + ", ".join(f"control {c} {v:.3f}" for c, v in a.items()))
    assert a[SKYHOOK] < a[HYBRID] < a[GROUNDHOOK], a
    assert a[CONTINUOUS_SKYHOOK] < a[HYBRID], a


# ---- Model Exchange ------------------------------------------------------------------------

# CVode's tolerances of test_model_exchange.py: the 1e-4 at rtol 1e-8 where the
# relay's switch times are well conditioned, and convergence to Co-Simulation as CVode
# tightens everywhere.
ME_TOLERANCES = (1e-6, 1e-8, 1e-11)


# The continuous skyhook at 10 Hz: where v crosses 0 with |v_s| ~ 0.2 m/s its current
# rises from 0 to i_max within ~0.1 m/s of v (~0.3 ms), a kink no indicator locates;
# CVode exceeds its step limit there (1.18 s) at every rtol from 1e-6 to 1e-11
# (docs/MODEL.md#continuous-skyhook), while Co-Simulation matches the reference.
CVODE_FAILS = {"continuous_skyhook_25mm_10Hz"}


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.xfail(strict=True, raises=RuntimeError, reason="CVode exceeds its step limit at the kink"))
        if n in CVODE_FAILS
        else n
        for n in RUNS
    ],
)
def test_model_exchange_converges_to_co_simulation(qc_fmu, name):
    """fmpy's CVode on the Model Exchange interface (event indicators: the physics'
    switch functions) approaches the Co-Simulation run as its tolerance falls, to
    within 1e-4 of each state's amplitude; at 1.2 Hz already at rtol 1e-8."""
    start, stop = RUNS[name]
    cs = cs_run(start, stop)
    worst = {}
    for rtol in ME_TOLERANCES:
        diff = worst_difference(me_run(qc_fmu, start, stop, rtol, qs.STATES), cs, qs.STATES)
        worst[rtol] = max(diff.values())
    print(f"\n{name}: ME - CS (tolerance {CS_TOLERANCE:g}), worst of amplitude: " + ", ".join(f"rtol {r:g}: {w:.1e}" for r, w in worst.items()))
    assert worst[1e-6] > worst[1e-8] > worst[1e-11], worst
    assert worst[1e-11] < REQUIRED_ACCURACY, worst
    if start["road_frequency"] < 5:
        assert worst[1e-8] < REQUIRED_ACCURACY, worst
