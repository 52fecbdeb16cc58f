"""FMI 2.0 Model Exchange: fmpy's own CVode integrates the FMUs, and the answer is the one
the FMUs give under Co-Simulation, where their own solver or stroke reconstruction runs.

Run from the repository root:
    .venv/bin/python -m pytest tests/python/test_model_exchange.py -q -s
(-s prints the measured differences next to their bounds).

The measure is the one of the issue: for each state, max |ME - CS| over the run divided by
the state's amplitude (qc_support.amplitude), on the same time grid. The Co-Simulation run
is taken at tolerance 1e-10, far tighter than CVode's, so that the difference measures
the Model Exchange run. fmpy's CVode takes each state's absolute tolerance as the relative
tolerance times the FMU's nominal value of that state (fmi2GetNominalsOfContinuousStates).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import qc_support as qs

# The bound: every state within 1e-4 of its amplitude at CVode rtol 1e-8.
REQUIRED_AGREEMENT = 1e-4
ME_TOLERANCE = 1e-8
LOOSE_ME_TOLERANCE = 1e-6
CS_TOLERANCE = 1e-10
OUTPUT_INTERVAL = 1e-3

QC_CASES = {
    "passive_1.2Hz": (dict(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=1.2), 4.0),
    "skyhook_1.2Hz": (dict(control=1, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "passive_10Hz": (dict(control=0, i_passive=0.5, road_amplitude=0.0125, road_frequency=10.0), 2.0),
    "skyhook_10Hz": (dict(control=1, road_amplitude=0.025, road_frequency=10.0), 2.0),
}

_cache: dict = {}


def me_run(path, start, stop, rtol, outputs):
    key = (str(path), tuple(sorted(start.items())), stop, rtol, tuple(outputs))
    if key not in _cache:
        _cache[key] = simulate_fmu(
            str(path),
            fmi_type="ModelExchange",
            solver="CVode",
            relative_tolerance=rtol,
            start_values=start,
            stop_time=stop,
            output_interval=OUTPUT_INTERVAL,
            record_events=False,
            output=list(outputs),
        )
    return _cache[key]


def cs_run(start, stop):
    key = ("cs", tuple(sorted(start.items())), stop)
    if key not in _cache:
        _cache[key] = qs.run_fmu({**start, "tolerance": CS_TOLERANCE}, stop, OUTPUT_INTERVAL)
    return _cache[key]


def worst_difference(me, cs, names):
    """Per name: max |ME - CS| / amplitude of the CS signal, on the CS grid."""
    t = np.asarray(cs["time"])
    out = {}
    for n in names:
        y_cs = np.asarray(cs[n], dtype=float)
        y_me = np.interp(t, me["time"], me[n])
        out[n] = float(np.max(np.abs(y_me - y_cs)) / qs.amplitude(y_cs))
    return out


@pytest.fixture(scope="module")
def qc_fmu():
    path = qs.fmu_path()
    if not path.is_file():
        pytest.fail(f"QuarterCar.fmu not found at {path}; build it with `cargo fmu`.", pytrace=False)
    return path


def test_both_interfaces_are_declared_and_valid(qc_fmu):
    md = read_model_description(str(qc_fmu))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert validate_fmu(str(qc_fmu)) == []
    derivatives = {d.variable.name for d in md.derivatives}
    assert {f"der({x})" for x in qs.STATES} <= derivatives
    assert md.numberOfEventIndicators >= 2


@pytest.mark.parametrize("case", list(QC_CASES))
def test_quarter_car_model_exchange_reproduces_co_simulation(qc_fmu, case):
    start, stop = QC_CASES[case]
    cs = cs_run(start, stop)
    tight = worst_difference(me_run(qc_fmu, start, stop, ME_TOLERANCE, qs.STATES), cs, qs.STATES)
    loose = worst_difference(me_run(qc_fmu, start, stop, LOOSE_ME_TOLERANCE, qs.STATES), cs, qs.STATES)
    print(f"\n{case}: ME (CVode rtol 1e-8) - CS (tolerance 1e-10), of amplitude: "
          + ", ".join(f"{k} {v:.2e}" for k, v in tight.items())
          + f"; at rtol 1e-6 the worst is {max(loose.values()):.2e}")
    assert max(tight.values()) < REQUIRED_AGREEMENT, tight
    # Tightening CVode brings the two interfaces together: the difference is CVode's
    # error, not a difference of the models.
    assert max(tight.values()) < max(loose.values()), (tight, loose)


# ---- MRDamper: the force loop of Fig. 3 under CVode ----------------------------------

# The demonstration stroke: x = A sin(w t) (centred, so x_start = 0), v = A w cos(w t),
# a_in = dv/dt, at 1 A.
STROKE_AMPLITUDE = 6.25e-3
STROKE_FREQUENCY = 5.0
STROKE_CURRENT = 1.0
STROKE_STOP = 2.0
# fmpy interpolates inputs linearly between their samples; this fine a table keeps that
# interpolation's error (A w^3 dt^2 / 8 in v) far below the bound.
INPUT_SAMPLE = 1e-5
# The Co-Simulation run's communication step, with dv/dt given as the input derivative
# (the stroke is then integrated to fourth order).
CS_STEP = 1e-4


def stroke(t):
    w = 2 * np.pi * STROKE_FREQUENCY
    return STROKE_AMPLITUDE * w * np.cos(w * t), -STROKE_AMPLITUDE * w * w * np.sin(w * t)


@pytest.fixture(scope="module")
def damper_fmu():
    from conftest import _fmu_path

    path = _fmu_path()
    if not path.is_file():
        pytest.fail(f"MRDamper.fmu not found at {path}; build it with `cargo fmu`.", pytrace=False)
    return path


def damper_me(path, rtol):
    t = np.arange(0.0, STROKE_STOP + INPUT_SAMPLE / 2, INPUT_SAMPLE)
    v, a = stroke(t)
    signal = np.array(list(zip(t, v, a)), dtype=[("time", float), ("v", float), ("a_in", float)])
    return simulate_fmu(
        str(path),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=rtol,
        start_values={"i": STROKE_CURRENT},
        input=signal,
        stop_time=STROKE_STOP,
        output_interval=OUTPUT_INTERVAL,
        record_events=False,
        output=["f", "v_m", "x"],
    )


def damper_cs(path):
    from cosim import Damper, run

    t = np.arange(0.0, STROKE_STOP + CS_STEP / 2, CS_STEP)
    v, a = stroke(t)
    damper = Damper(str(path))
    rec = run(damper, t, v, STROKE_CURRENT, dvdt=a)
    damper.free()
    stride = int(round(OUTPUT_INTERVAL / CS_STEP))
    return {"time": t[::stride], **{k: rec[k][::stride] for k in ("f", "v_m", "x")}}


def test_damper_model_exchange_reproduces_co_simulation(damper_fmu):
    md = read_model_description(str(damper_fmu))
    assert md.modelExchange is not None and validate_fmu(str(damper_fmu)) == []
    cs = damper_cs(damper_fmu)
    tight = worst_difference(damper_me(damper_fmu, ME_TOLERANCE), cs, ("f", "v_m"))
    loose = worst_difference(damper_me(damper_fmu, LOOSE_ME_TOLERANCE), cs, ("f", "v_m"))
    print(f"\nMRDamper force loop: ME (CVode rtol 1e-8) - CS (0.1 ms, dv/dt given), of amplitude: "
          + ", ".join(f"{k} {v:.2e}" for k, v in tight.items())
          + f"; at rtol 1e-6: " + ", ".join(f"{k} {v:.2e}" for k, v in loose.items()))
    assert max(tight.values()) < REQUIRED_AGREEMENT, tight
