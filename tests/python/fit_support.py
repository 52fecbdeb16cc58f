"""Fig. 3-like test-rig data from MRDamper.fmu at known parameters, and `cargo fmu fit` over it.

The data come from the packaged FMU (fmpy, set the inputs of a sample, read f, then step), with the
damper parameters set as start values and Gaussian noise added to the force: what a rig would record
of a damper that follows the model exactly. test_fit.py and the README's study use it.
"""

from __future__ import annotations

import csv
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO_ROOT = Path(__file__).resolve().parents[2]

# Another damper of this form: Table 1 moved by 5-25 %.
TRUTH = {"a1": 1.5, "a2": 3.2, "a3": 1.3, "a4": 4.0, "I0": 0.07, "I1": -0.1, "f0": 21.0,
         "k1c": 2.2, "k1e": 5.8, "k2": 17.0, "k3": 2.5, "k4": 0.11, "k5": 0.6, "k6": 0.1}
RATE = 2000.0      # Hz, the rig's sampling rate
SIGMA = 5.0        # N, the force noise

# (amplitude m, frequency Hz, current A): Fig. 3a's currents at 6.25 mm / 5 Hz, Fig. 3b's
# frequencies at 0.75 A, and a larger stroke, so the peak velocity takes several values.
TESTS = [(6.25e-3, 5.0, i) for i in (0.0, 0.25, 0.5, 1.0, 1.5)] \
    + [(6.25e-3, f, 0.75) for f in (1.5, 3.0, 5.0)] + [(12.5e-3, 3.0, 1.25)]


def drive(fmu_path, time, velocity, current, start_values):
    """The FMU's force at each sample: set v and i of the sample, read f, step to the next sample
    (by the difference of the sample times, as `cargo fmu fit` steps)."""
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="rig")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    names = list(start_values)
    fmu.setReal([vr[n] for n in names], [start_values[n] for n in names])
    fmu.exitInitializationMode()
    force = np.empty(len(velocity))
    for k, (v, i) in enumerate(zip(velocity, current)):
        fmu.setReal([vr["v"], vr["i"]], [v, i])
        force[k] = fmu.getReal([vr["f"]])[0]
        if k + 1 < len(time):
            fmu.doStep(time[k], time[k + 1] - time[k])
    fmu.terminate()
    fmu.freeInstance()
    return force


def write_rig_data(fmu_path, path, cycles=1.5, seed=7):
    """Writes the CSV of the tests above and returns the number of samples."""
    rng = np.random.default_rng(seed)
    rows = 0
    with open(path, "w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(["test", "time", "v", "i", "f"])
        for amplitude, frequency, current in TESTS:
            name = f"{amplitude * 1e3:g}mm {frequency:g}Hz {current:g}A"
            t = np.arange(round(cycles / frequency * RATE)) / RATE
            w = 2 * np.pi * frequency
            v = amplitude * w * np.cos(w * t)
            i = np.full_like(t, current)
            f = drive(fmu_path, t, v, i, TRUTH) + SIGMA * rng.standard_normal(len(t))
            for row in zip(t, v, i, f):
                writer.writerow([name, *(repr(float(x)) for x in row)])
            rows += len(t)
    return rows


def run_fit(data, out, *extra):
    """`cargo fmu fit DATA --out OUT`; returns (completed process, wall seconds)."""
    started = time.perf_counter()
    done = subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "fmu", "--", "fit",
                           str(data), "--out", str(out), *extra],
                          cwd=REPO_ROOT, capture_output=True, text=True)
    return done, time.perf_counter() - started


def read_fit(out):
    with open(Path(out) / "fitted_parameters.toml", "rb") as f:
        return tomllib.load(f)


if __name__ == "__main__":
    # The README's study: python tests/python/fit_support.py OUT_DIR
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "fit-study")
    out.mkdir(parents=True, exist_ok=True)
    samples = write_rig_data(REPO_ROOT / "fmu" / "MRDamper.fmu", out / "rig.csv")
    print(f"{samples} samples in {out / 'rig.csv'}")
    done, seconds = run_fit(out / "rig.csv", out, "--no-fmus")
    print(done.stdout, done.stderr)
    print(f"cargo fmu fit took {seconds:.2f} s (wall, with cargo's up-to-date check)")
