"""The studies behind the user guidance in README.md and the FMUs' documentation
(modelDescription/<Model>.html): what fmpy records for the direct-feedthrough
outputs, how the result of a transient road depends on v_m_start, how x_start
and noise on v change MRDamper's v_m. test_guidance.py checks that the numbers
the documents quote are the ones these studies give on the packaged FMUs.

Print every number the documents quote (from the repository root, after
`cargo fmu`):

    .venv/bin/python tests/python/guidance_studies.py

The FMUs are fmu/MRDamper.fmu and fmu/QuarterCar.fmu, or those that
MRDAMPER_FMU and QUARTERCAR_FMU name (relative paths from the repository root).
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from scipy.signal import butter, filtfilt

REPO_ROOT = Path(__file__).resolve().parents[1].parent


def fmu(name: str) -> str:
    configured = os.environ.get(f"{name.upper()}_FMU")
    path = Path(configured) if configured else Path("fmu") / f"{name}.fmu"
    return str(path if path.is_absolute() else REPO_ROOT / path)


# ---- the bump road: a (1 - cos) bump, 5 cm high and 2 m long, at 10 m/s -------------

BUMP_HEIGHT, BUMP_LENGTH, SPEED, BUMP_START = 0.05, 2.0, 10.0, 0.5  # m, m, m/s, s
BUMP_STOP = 3.0  # s


def bump_road(t):
    """Road displacement and velocity (x_r, v_r) at times t."""
    s = SPEED * (np.asarray(t, dtype=float) - BUMP_START)
    on = (s > 0) & (s < BUMP_LENGTH)
    phase = 2 * np.pi * s / BUMP_LENGTH
    x_r = np.where(on, BUMP_HEIGHT / 2 * (1 - np.cos(phase)), 0.0)
    v_r = np.where(on, BUMP_HEIGHT / 2 * 2 * np.pi * SPEED / BUMP_LENGTH * np.sin(phase), 0.0)
    return x_r, v_r


def times(stop: float, h: float):
    return np.arange(0.0, stop + h / 2, h)


def quarter_car_recorded(h: float, start_values: dict, outputs: list[str]):
    """The bump run as fmpy's simulate_fmu records it (outputs read after fmi2DoStep,
    before the next input is set)."""
    t = times(BUMP_STOP, h)
    x_r, v_r = bump_road(t)
    road = np.array(list(zip(t, x_r, v_r)), dtype=[("time", float), ("x_r", float), ("v_r", float)])
    return simulate_fmu(fmu("QuarterCar"), stop_time=BUMP_STOP, output_interval=h, input=road,
                        start_values=start_values, output=outputs)


class Slave:
    """An FMU driven directly through fmpy's FMU2Slave: the caller sets the inputs of a
    communication point, reads the outputs there, then steps."""

    def __init__(self, name: str, reals: dict | None = None, integers: dict | None = None):
        path = fmu(name)
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, value in (reals or {}).items():
            self.fmu.setReal([self.vr[k]], [value])
        for k, value in (integers or {}).items():
            self.fmu.setInteger([self.vr[k]], [value])
        self.fmu.exitInitializationMode()

    def run(self, t, inputs: dict, outputs: list[str], derivatives: dict | None = None):
        """Rows of the outputs at each t[k], read after the inputs of t[k] are set."""
        names = list(inputs)
        rows = []
        for k, tk in enumerate(t):
            self.fmu.setReal([self.vr[n] for n in names], [float(inputs[n][k]) for n in names])
            for n, d in (derivatives or {}).items():
                self.fmu.setRealInputDerivatives([self.vr[n]], [1], [float(d[k])])
            rows.append(self.fmu.getReal([self.vr[o] for o in outputs]))
            if k + 1 < len(t):
                self.fmu.doStep(tk, t[k + 1] - tk)
        self.fmu.terminate()
        self.fmu.freeInstance()
        return {o: np.array([r[j] for r in rows]) for j, o in enumerate(outputs)}


def quarter_car_lag_free(h: float, integers: dict, outputs: list[str]):
    t = times(BUMP_STOP, h)
    x_r, v_r = bump_road(t)
    return t, Slave("QuarterCar", integers=integers).run(t, {"x_r": x_r, "v_r": v_r}, outputs)


@dataclass
class TireLag:
    h: float
    recorded_peak: float  # N, largest f_tire simulate_fmu records
    true_peak: float  # N, largest f_tire read after setting the inputs
    worst: float  # N, largest difference at one time
    a_s_worst: float  # m/s2, the same for a_s (no direct dependence unless locked)
    post_computed_worst: float  # N, f_tire computed from the recorded states against the true one


def tire_lag(h: float) -> TireLag:
    """f_tire of the passive car on the bump: recorded by simulate_fmu and read without lag."""
    outputs = ["f_tire", "a_s", "x_u", "v_u"]
    recorded = quarter_car_recorded(h, {"control": 0}, outputs)
    t, true = quarter_car_lag_free(h, {"control": 0}, outputs)
    n = min(len(t), len(recorded))
    # The tire force from the recorded states and the road at the same time.
    x_r, v_r = bump_road(recorded["time"][:n])
    k_t, c_t = 155900.0, 100.0
    post = k_t * (x_r - recorded["x_u"][:n]) + c_t * (v_r - recorded["v_u"][:n])
    return TireLag(
        h=h,
        recorded_peak=float(recorded["f_tire"].max()),
        true_peak=float(true["f_tire"].max()),
        worst=float(np.abs(recorded["f_tire"][:n] - true["f_tire"][:n]).max()),
        a_s_worst=float(np.abs(recorded["a_s"][:n] - true["a_s"][:n]).max()),
        post_computed_worst=float(np.abs(post - true["f_tire"][:n]).max()),
    )


@dataclass
class BumpRun:
    v_m_start: float
    peak_a_s: float  # m/s2, largest |a_s| at the solver's own points
    v_m_after_bump: float  # m/s, v_m as the wheel leaves the bump
    peak_v_rel: float  # m/s, largest |v_rel|


def bump_v_m_start(v_m_start: float) -> BumpRun:
    """The passive car (i_passive 0.5 A) over the bump, from rest, with this filter start."""
    r = quarter_car_recorded(1e-3, {"control": 0, "v_m_start": v_m_start},
                             ["a_s_max", "a_s_min", "v_m", "v_rel"])
    after = int(round((BUMP_START + BUMP_LENGTH / SPEED) / 1e-3))
    return BumpRun(
        v_m_start=v_m_start,
        peak_a_s=float(max(r["a_s_max"].max(), -r["a_s_min"].min())),
        v_m_after_bump=float(r["v_m"][after]),
        peak_v_rel=float(np.abs(r["v_rel"]).max()),
    )


# ---- MRDamper: what simulate_fmu records for f, a and v_m_raw ---------------------------


@dataclass
class DamperLag:
    same_row_worst: float  # N, recorded f against f read after setting v, same time
    shifted_worst: float  # N, recorded f at t_k+1 against f read at t_k
    peak_force: float  # N
    recorded_a_max: float  # m/s2, largest |a| simulate_fmu records
    true_a_max: float  # m/s2, largest |a| read after setting v
    v_m_raw_minus_abs_v: float  # largest |v_m_raw(t_k+1) - |v(t_k)|| as recorded


def damper_lag() -> DamperLag:
    """The README's stroke (6.25 mm, 5 Hz, 0.75 A) at 1 ms, recorded and read without lag."""
    h, stop = 1e-3, 2.0
    t = times(stop, h)
    v = 6.25e-3 * 2 * np.pi * 5 * np.cos(2 * np.pi * 5 * t)
    i = np.full_like(t, 0.75)
    signal = np.array(list(zip(t, v, i)), dtype=[("time", float), ("v", float), ("i", float)])
    outputs = ["f", "a", "v_m_raw"]
    recorded = simulate_fmu(fmu("MRDamper"), stop_time=stop, output_interval=h, input=signal,
                            output=outputs)
    true = Slave("MRDamper").run(t, {"v": v, "i": i}, outputs)
    n = len(t)
    return DamperLag(
        same_row_worst=float(np.abs(recorded["f"][:n] - true["f"]).max()),
        shifted_worst=float(np.abs(recorded["f"][1:n] - true["f"][: n - 1]).max()),
        peak_force=float(np.abs(true["f"]).max()),
        recorded_a_max=float(np.abs(recorded["a"]).max()),
        true_a_max=float(np.abs(true["a"]).max()),
        v_m_raw_minus_abs_v=float(np.abs(recorded["v_m_raw"][1:n] - np.abs(v[: n - 1])).max()),
    )


# ---- MRDamper: a measured-looking stroke of three sines ---------------------------------

STROKE_AMPLITUDES = np.array([4e-3, 3e-3, 2e-3])  # m
STROKE_FREQUENCIES = np.array([1.3, 2.9, 4.7])  # Hz
STROKE_PHASES = np.radians([60.0, 120.0, 200.0])
STROKE_H, STROKE_STOP, STROKE_SETTLED = 1e-3, 10.0, 4.0  # s; v_m is averaged from STROKE_SETTLED on
STROKE_CURRENT = 1.0  # A
NOISE = 5e-3  # m/s, standard deviation of white noise on each 1 ms sample
NOISE_SEED = 1
PREFILTER_ORDER, PREFILTER_CUTOFF = 4, 20.0  # Butterworth, Hz, applied forwards and backwards


def stroke(t):
    """Displacement, velocity and acceleration of the three-sine stroke about its centre."""
    arg = 2 * np.pi * STROKE_FREQUENCIES * np.asarray(t)[..., None] + STROKE_PHASES
    w = 2 * np.pi * STROKE_FREQUENCIES
    a = STROKE_AMPLITUDES
    return ((a * np.sin(arg)).sum(-1), (a * w * np.cos(arg)).sum(-1),
            (-a * w**2 * np.sin(arg)).sum(-1))


def centring_x_start(v, h):
    """The x_start that centres a stroke known only by its velocity samples: minus the mean
    of the stroke integrated from 0 (by the trapezoid, as the FMU integrates it)."""
    integral = np.concatenate([[0.0], np.cumsum(0.5 * h * (v[1:] + v[:-1]))])
    return float(-integral.mean())


def damper_run(v, x_start, derivative=None):
    """v_m, x and f of MRDamper on the stroke v, read after setting each input."""
    t = times(STROKE_STOP, STROKE_H)
    slave = Slave("MRDamper", reals={"x_start": x_start})
    derivatives = None if derivative is None else {"v": derivative}
    return slave.run(t, {"v": v, "i": np.full_like(t, STROKE_CURRENT)}, ["v_m", "x", "f"], derivatives)


@dataclass
class Centring:
    x_start: float  # m
    x_min: float  # m
    x_max: float  # m
    v_m: float  # m/s, mean after the filter settled
    v_m_ratio: float  # against the stroke started at its true position


@functools.cache
def stroke_centring() -> dict[str, Centring]:
    t = times(STROKE_STOP, STROKE_H)
    x, v, _ = stroke(t)
    settled = t >= STROKE_SETTLED
    cases = {"zero": 0.0, "centred": centring_x_start(v, STROKE_H), "true": float(x[0])}
    runs = {name: damper_run(v, x0) for name, x0 in cases.items()}
    reference = runs["true"]["v_m"][settled].mean()
    return {
        name: Centring(x_start=cases[name], x_min=float(r["x"].min()), x_max=float(r["x"].max()),
                       v_m=float(r["v_m"][settled].mean()),
                       v_m_ratio=float(r["v_m"][settled].mean() / reference))
        for name, r in runs.items()
    }


@dataclass
class NoisyStroke:
    v_m_ratio: float  # mean v_m after settling, against the clean stroke's
    force_rms_error: float  # N, against the clean stroke's force


@functools.cache
def stroke_noise() -> dict[str, NoisyStroke]:
    """The stroke, started at its true position, with noise on v, pre-filtered, and with
    dv/dt supplied through fmi2SetRealInputDerivatives."""
    t = times(STROKE_STOP, STROKE_H)
    x, v, _ = stroke(t)
    noisy = v + np.random.default_rng(NOISE_SEED).normal(0.0, NOISE, v.shape)
    b, a = butter(PREFILTER_ORDER, PREFILTER_CUTOFF, fs=1 / STROKE_H)
    filtered = filtfilt(b, a, noisy)
    settled = t >= STROKE_SETTLED
    clean = damper_run(v, float(x[0]))
    cases = {
        "noisy": damper_run(noisy, float(x[0])),
        "noisy with dv/dt": damper_run(noisy, float(x[0]), np.gradient(noisy, STROKE_H)),
        "pre-filtered": damper_run(filtered, float(x[0])),
        "pre-filtered with dv/dt": damper_run(filtered, float(x[0]), np.gradient(filtered, STROKE_H)),
    }
    reference = clean["v_m"][settled].mean()
    return {
        name: NoisyStroke(
            v_m_ratio=float(r["v_m"][settled].mean() / reference),
            force_rms_error=float(np.sqrt(((r["f"] - clean["f"])[settled] ** 2).mean())),
        )
        for name, r in cases.items()
    }


def main() -> None:
    print("QuarterCar, passive (0.5 A), 5 cm x 2 m (1 - cos) bump at 10 m/s, 0.5 s after the start:")
    for h in (1e-3, 1e-2):
        lag = tire_lag(h)
        print(f"  step {h * 1e3:g} ms: peak f_tire recorded by simulate_fmu {lag.recorded_peak:.0f} N, "
              f"read after setting the inputs {lag.true_peak:.0f} N (worst difference {lag.worst:.0f} N; "
              f"a_s {lag.a_s_worst:.1e} m/s2; f_tire from the recorded states {lag.post_computed_worst:.1e} N)")
    for v_m_start in (0.0, 0.1, 0.3):
        run = bump_v_m_start(v_m_start)
        print(f"  v_m_start {v_m_start:g} m/s: peak |a_s| {run.peak_a_s:.2f} m/s2, v_m after the bump "
              f"{run.v_m_after_bump:.3f} m/s, peak |v_rel| {run.peak_v_rel:.2f} m/s")
    lag = damper_lag()
    print("MRDamper, 6.25 mm / 5 Hz stroke at 0.75 A, 1 ms steps, recorded by simulate_fmu:")
    print(f"  f against f read after setting v: {lag.same_row_worst:.0f} N worst (peak {lag.peak_force:.0f} N); "
          f"one row later: {lag.shifted_worst:.1e} N")
    print(f"  recorded |a| at most {lag.recorded_a_max:g} (read after setting v: {lag.true_a_max:.2f} m/s2); "
          f"recorded v_m_raw - |v| one row earlier: {lag.v_m_raw_minus_abs_v:g}")
    print("MRDamper, three-sine stroke (4, 3, 2 mm at 1.3, 2.9, 4.7 Hz) at 1 A:")
    for name, c in stroke_centring().items():
        print(f"  x_start {name} ({c.x_start * 1e3:.2f} mm): x {c.x_min * 1e3:.1f} to {c.x_max * 1e3:.1f} mm, "
              f"mean v_m {c.v_m:.4f} m/s ({(c.v_m_ratio - 1) * 100:+.1f} %)")
    for name, n in stroke_noise().items():
        print(f"  {name} (5 mm/s noise): v_m {(n.v_m_ratio - 1) * 100:+.1f} %, "
              f"rms force error {n.force_rms_error:.0f} N")


if __name__ == "__main__":
    main()
