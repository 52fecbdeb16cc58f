"""What both FMUs give a master for coupling, through fmpy's FMU2Slave:

- fmi2GetDirectionalDerivative (providesDirectionalDerivative): the partials of
  the outputs with respect to the inputs at a communication point, against
  central finite differences of fmi2SetReal/fmi2GetReal at the same point;
- fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder = 1), with and
  without fmi2SetRealInputDerivatives (canInterpolateInputs), against the time
  derivative of a smooth run;
- fmi2GetFMUstate/fmi2SetFMUstate for a master that retries a step with a
  smaller size: the retried run is the run of the smaller steps, bit for bit.

The finite differences only judge where they are themselves accurate: a
central difference is compared only where halving its step changes it by less
than the tolerance (Richardson's test), and a time stencil only where the 3- and
5-point stencils agree, i.e. where the signal is smooth at the scale of the
step. Switches and the steep force transition at v = 0 fail that test and are
left out, and the share of points kept is asserted so the test cannot pass by
keeping none.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description

import qc_support as qs
from slave import Slave

DAMPER_OUTPUTS = ("f", "v_m")
CAR_OUTPUTS = (
    "x_s", "x_u", "v_s", "v_u", "a_s", "a_u", "f", "i", "v_m", "x_rel", "v_rel", "f_tire", "x_road",
    "v_m_raw", "work_road", "dissipated_damper", "dissipated_tire", "energy",
)


@pytest.fixture(scope="module")
def damper_path(fmu_path):
    return fmu_path


@pytest.fixture(scope="module")
def car_path():
    path = qs.fmu_path()
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo fmu` first", pytrace=False)
    return path


def test_capabilities_are_declared(damper_path, car_path):
    for path in (damper_path, car_path):
        cs = read_model_description(str(path)).coSimulation
        assert cs.providesDirectionalDerivative
        assert cs.canInterpolateInputs
        assert cs.maxOutputDerivativeOrder == 1
        assert cs.canGetAndSetFMUstate


# ---- directional derivatives against central differences ----------------------------


def central_difference(slave, outputs, name, at, step):
    """d outputs / d input `name` at the current point by a central difference,
    and the same with half the step (for Richardson's accuracy test)."""
    def derivative(h):
        slave.set(**{name: at + h})
        plus = slave.get(outputs)
        slave.set(**{name: at - h})
        minus = slave.get(outputs)
        slave.set(**{name: at})
        return (plus - minus) / (2 * h)
    return derivative(step), derivative(step / 2)


def check_partials(slave, outputs, inputs, values, steps, tolerance, record):
    for name in inputs:
        analytic = np.array(slave.fmu.getDirectionalDerivative(
            slave.vr(*outputs), slave.vr(name), [1.0]))
        fd, fd_half = central_difference(slave, outputs, name, values[name], steps[name])
        scale = np.maximum(np.abs(fd_half), 1.0)
        judged = np.abs(fd - fd_half) <= 0.1 * tolerance * scale
        bad = judged & (np.abs(analytic - fd_half) > tolerance * scale)
        assert not bad.any(), (
            f"d/d{name} of {[o for o, b in zip(outputs, bad) if b]}: analytic "
            f"{analytic[bad]} vs finite differences {fd_half[bad]}")
        record.append(judged.mean())
    # A seed vector: the derivative is linear in the seed.
    seed = [0.3, -2.0][: len(inputs)]
    combined = np.array(slave.fmu.getDirectionalDerivative(slave.vr(*outputs), slave.vr(*inputs), seed))
    parts = sum(s * np.array(slave.fmu.getDirectionalDerivative(slave.vr(*outputs), slave.vr(n), [1.0]))
                for s, n in zip(seed, inputs))
    np.testing.assert_allclose(combined, parts, rtol=1e-14, atol=1e-300)


@pytest.mark.parametrize("filter_on", [True, False])
def test_damper_partials_match_finite_differences(damper_path, filter_on):
    """df/dv, df/di and dv_m/dv along a 2.5 Hz stroke: both branches, both
    sides of v = 0, with and without the peak-velocity filter (without it v_m
    moves with v through the backward-difference acceleration, 1/h)."""
    d = Slave(damper_path, {"filter": filter_on})
    h, w, amplitude = 1e-3, 2 * np.pi * 2.5, 0.1
    judged = []
    for k in range(400):
        t = k * h
        values = dict(v=amplitude * np.sin(w * t), i=0.5 + 0.3 * np.sin(7 * t))
        d.set(**values)
        if k % 7 == 3:
            check_partials(d, DAMPER_OUTPUTS, ("v", "i"), values, dict(v=1e-7, i=1e-5), 1e-6, judged)
        d.fmu.doStep(t, h)
    d.free()
    assert np.mean(judged) > 0.9, f"finite differences judged accurate at only {np.mean(judged):.0%}"


@pytest.mark.parametrize("name", list(qs.RUNS))
def test_quarter_car_partials_match_finite_differences(car_path, name):
    """The road inputs reach the tire force, the accelerations and (while the
    damper is locked) the force holding the lock and the current, without delay."""
    start, _ = qs.RUNS[name]
    car = Slave(car_path, start)
    h = 1e-3
    judged, locked = [], 0
    for k in range(1000):
        state = car.fmu.getInteger(car.vr("control_state"))[0]
        if k % 13 == 5 or (state == 2 and k % 2 == 0):
            locked += state == 2
            check_partials(car, CAR_OUTPUTS, ("x_r", "v_r"), dict(x_r=0.0, v_r=0.0),
                           dict(x_r=1e-7, v_r=1e-6), 1e-6, judged)
        car.fmu.doStep(k * h, h)
    car.free()
    assert np.mean(judged) > 0.9
    if name == "skyhook_25mm_1.2Hz":
        assert locked > 0, "the skyhook run passes through locked points"


# ---- output derivatives against the time derivative of a smooth run ---------------


def smooth_points(y, h, tolerance):
    """The 5-point stencil dy/dt, where it agrees with the same stencil on twice
    the spacing within a tenth of `tolerance` of the signal's derivative scale
    (so its own error is far below that), and the mask of those points."""
    five = np.full_like(y, np.nan)
    five[2:-2] = (-y[4:] + 8 * y[3:-1] - 8 * y[1:-3] + y[:-4]) / (12 * h)
    wide = np.full_like(y, np.nan)
    wide[4:-4] = (-y[8:] + 8 * y[6:-2] - 8 * y[2:-6] + y[:-8]) / (24 * h)
    scale = np.nanmax(np.abs(five), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    agree = np.abs(five - wide) <= 0.1 * tolerance * scale
    # A kink at the centre can make the two agree by symmetry; the stencils of
    # its neighbours straddle it off-centre and do not, so keep a point only
    # when its whole window agrees.
    smooth = agree.copy()
    for shift in range(1, 5):
        smooth[shift:] &= agree[:-shift]
        smooth[:-shift] &= agree[shift:]
    return five, smooth, scale


def check_rates(values, rates, h, tolerance, names, min_share=0.85, correction=0.0):
    five, smooth, scale = smooth_points(values, h, tolerance)
    error = np.abs(rates - (five + correction)) / scale
    for j, name in enumerate(names):
        kept = smooth[:, j]
        assert kept.mean() >= min_share, f"{name}: only {kept.mean():.0%} of the run is smooth at h = {h}"
        worst = np.max(error[kept, j])
        assert worst <= tolerance, f"{name}: output derivative off by {worst:.2e} of its scale"


@pytest.mark.parametrize("with_input_derivatives", [True, False])
def test_damper_output_derivatives(damper_path, with_input_derivatives):
    """df/dt and dv_m/dt. With dv/dt and di/dt supplied they are exact. Without,
    the FMU takes i as held and dv/dt as the change of v over the last step (as
    its model does), so df/dt is off from the true one by exactly
    df/dv (dv/dt_estimated - dv/dt); that term, with df/dv from the FMU's
    directional derivative, is added to the run's derivative before comparing."""
    d = Slave(damper_path)
    h, w, amplitude = 1e-4, 2 * np.pi * 2.5, 0.1
    n = 8000
    values, rates, correction = [], [], []
    previous_v = None
    for k in range(n):
        t = k * h
        v = amplitude * np.sin(w * t)
        current = 0.5 + 0.2 * np.sin(3 * t) if with_input_derivatives else 0.5
        d.set(v=v, i=current)
        if with_input_derivatives:
            d.fmu.setRealInputDerivatives(d.vr("v", "i"), [1, 1],
                                          [amplitude * w * np.cos(w * t), 0.6 * np.cos(3 * t)])
            correction.append([0.0, 0.0])
        else:
            estimated = 0.0 if previous_v is None else (v - previous_v) / h
            df_dv = d.fmu.getDirectionalDerivative(d.vr("f"), d.vr("v"), [1.0])[0]
            correction.append([df_dv * (estimated - amplitude * w * np.cos(w * t)), 0.0])
        previous_v = v
        values.append(d.get(DAMPER_OUTPUTS))
        rates.append(d.fmu.getRealOutputDerivatives(d.vr(*DAMPER_OUTPUTS), [1, 1]))
        d.fmu.doStep(t, h)
    d.free()
    # After the filter's start-up (its time constant is 1/wc = 32 ms).
    values, rates, correction = (np.array(x)[2000:] for x in (values, rates, correction))
    check_rates(values, rates, h, 2e-4, DAMPER_OUTPUTS, correction=correction)


@pytest.mark.parametrize("name", list(qs.RUNS))
def test_quarter_car_output_derivatives(car_path, name):
    """Every continuous output's time derivative, from the analytic Jacobian
    (d2y/dt2 = J dy/dt + df/dt), against the run's own time derivative, at a
    tolerance the integration (1e-10) resolves at h = 0.1 ms."""
    start, _ = qs.RUNS[name]
    car = Slave(car_path, dict(start, tolerance=1e-10))
    h, n = 1e-4, 10000
    vrs = car.vr(*CAR_OUTPUTS)
    values, rates = [], []
    for k in range(n):
        values.append(car.fmu.getReal(vrs))
        rates.append(car.fmu.getRealOutputDerivatives(vrs, [1] * len(vrs)))
        car.fmu.doStep(k * h, h)
    car.free()
    values, rates = np.array(values), np.array(rates)
    smooth_names = [c for c in CAR_OUTPUTS if c != "i" or start["control"] == 1]
    columns = [CAR_OUTPUTS.index(c) for c in smooth_names]
    check_rates(values[:, columns], rates[:, columns], h, 1e-5, smooth_names, min_share=0.8)


# ---- retried steps ------------------------------------------------------------------


@pytest.mark.parametrize("which", ["damper", "car"])
def test_retried_steps_give_the_smaller_steps_answer(damper_path, car_path, which):
    """A master tries 10 ms, rejects it, restores the state and takes two 5 ms
    steps: the result is bit for bit that of 5 ms steps from the start."""
    h = 5e-3
    w = 2 * np.pi * 1.2

    def make():
        if which == "damper":
            return Slave(damper_path, name="retry")
        return Slave(car_path, dict(control=1, road_amplitude=0.0), name="retry")

    def drive(slave, t):
        if which == "damper":
            slave.set(v=0.2 * np.sin(w * t), i=0.8)
        else:
            slave.set(x_r=0.025 * np.sin(w * t), v_r=0.025 * w * np.cos(w * t))

    outputs = DAMPER_OUTPUTS if which == "damper" else CAR_OUTPUTS
    plain, retried = make(), make()
    a, b = [], []
    for k in range(0, 400, 2):
        t = k * h
        drive(retried, t)
        saved = retried.fmu.getFMUstate()
        retried.fmu.doStep(t, 2 * h)          # the rejected attempt
        retried.fmu.setFMUstate(saved)
        retried.fmu.freeFMUstate(saved)
        for j in (0, 1):
            drive(plain, t + j * h)
            drive(retried, t + j * h)
            plain.fmu.doStep(t + j * h, h)
            retried.fmu.doStep(t + j * h, h)
            a.append(plain.get(outputs))
            b.append(retried.get(outputs))
    plain.free()
    retried.free()
    np.testing.assert_array_equal(np.array(b), np.array(a))
