"""`cargo fmu fit` on data from MRDamper.fmu at known parameters (fit_support.py), and the FMUs it writes.

- The fit recovers the parameters within their reported intervals and reaches the noise floor.
- Its MRDamper.fmu and QuarterCar.fmu validate, carry the fitted start values and a GUID of their own,
  say in their documentation where the parameters came from, and simulate; the fitted MRDamper.fmu
  gives the fit's own fitted force on the measured samples, bit for bit.
"""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fit_support import SIGMA, TRUTH, drive, read_fit, run_fit, write_rig_data

# A joint 95 % statement over the 14 free parameters (Bonferroni): z(1 - 0.05 / 28).
JOINT_Z = 3.19


@pytest.fixture(scope="module")
def fitted(fmu_path, tmp_path_factory):
    folder = tmp_path_factory.mktemp("fit")
    samples = write_rig_data(fmu_path, folder / "rig.csv")
    done, _ = run_fit(folder / "rig.csv", folder / "out")
    assert done.returncode == 0, done.stdout + done.stderr
    return folder / "out", samples, read_fit(folder / "out"), done.stdout


def test_parameters_come_back_within_their_intervals(fitted):
    _, samples, fit, _ = fitted
    assert fit["fit"]["converged"] and fit["fit"]["samples"] == samples
    assert fit["fit"]["fixed"] == ["a0"] and fit["fit"]["poorly_determined"] == []
    for name, true_value in TRUTH.items():
        value, se = fit["parameters"][name], fit["standard_error"][name]
        assert abs(value - true_value) < JOINT_Z * se, (name, value, true_value, se)
        lo, hi = fit["interval"][name]
        t = fit["fit"]["t_quantile"]
        assert math.isclose(hi - lo, 2 * t * se, rel_tol=1e-12)
    # The noise floor: the rms of n normal deviates lies within sqrt(1 / (2 n)) (one standard
    # deviation, relative) of sigma, the fit below it by about p / (2 n); four deviations:
    n, p = samples, len(fit["fit"]["free"])
    tolerance = 4 * math.sqrt(1 / (2 * n)) + p / (2 * n)
    assert abs(fit["fit"]["rms_error_N"] / SIGMA - 1) < tolerance
    assert abs(fit["fit"]["sigma_N"] / SIGMA - 1) < tolerance


def fmu_start_values(path):
    md = read_model_description(str(path))
    return md, {v.name: v.start for v in md.modelVariables}


@pytest.mark.parametrize("model", ["MRDamper", "QuarterCar"])
def test_fitted_fmus_validate_and_carry_the_fit(fitted, fmu_path, model):
    out, _, fit, _ = fitted
    path = out / f"{model}.fmu"
    assert validate_fmu(str(path)) == []
    md, starts = fmu_start_values(path)
    default_md, default_starts = fmu_start_values(fmu_path.parent / f"{model}.fmu")
    assert md.guid != default_md.guid
    for name, value in fit["parameters"].items():
        assert float(starts[name]) == value, name
    # Everything else is the default FMU's.
    for name, value in default_starts.items():
        if name not in fit["parameters"]:
            assert starts[name] == value, name
    assert "fitted by cargo fmu fit to rig.csv" in md.description
    with zipfile.ZipFile(path) as z:
        html = z.read("documentation/index.html").decode()
        assert "Fitted damper parameters" in html and "<code>rig.csv</code>" in html
        assert z.read("documentation/fit_loops.svg").startswith(b"<svg ")


def test_fitted_mrdamper_gives_the_fitted_force_bit_for_bit(fitted):
    out, _, fit, _ = fitted
    rows = np.genfromtxt(out / "fitted_force.csv", delimiter=",", names=True, dtype=None, encoding=None)
    compared = 0
    for name, test in fit["tests"].items():
        mine = rows[rows["test"] == name]
        assert len(mine) == test["samples"]
        force = drive(out / "MRDamper.fmu", mine["time"], mine["v"], mine["i"], {"x_start": test["x_start"]})
        assert np.array_equal(force, mine["f_fitted"]), name
        compared += len(mine)
    assert compared == fit["fit"]["samples"]


def test_fitted_quarter_car_simulates(fitted):
    out, _, _, _ = fitted
    result = simulate_fmu(str(out / "QuarterCar.fmu"), stop_time=2.0, output_interval=1e-3,
                          start_values={"control": 1}, output=["x_s", "a_s", "f"])
    assert np.all(np.isfinite(result["a_s"])) and np.ptp(result["f"]) > 10.0


@pytest.mark.parametrize("row, fragment", [
    ("b,0.002,0.1,0.5,nan", "line 4, column f: `nan` is not a finite number"),
    ("b,0.0005,0.1,0.5,1.0", "line 4: time 0.0005 s is not after 0.001 s on line 3"),
    ("b,0.002,0.1,2.5,1.0", "line 4: current i = 2.5 A is outside MRDamper's range 0 to 2 A"),
])
def test_bad_rows_end_the_command_with_their_line(tmp_path, row, fragment):
    data = tmp_path / "bad.csv"
    data.write_text("test,time,v,i,f\nb,0.0,0.1,0.5,1.0\nb,0.001,0.1,0.5,1.0\n" + row + "\n")
    done, _ = run_fit(data, tmp_path / "out", "--no-fmus")
    assert done.returncode != 0 and fragment in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def test_a_missing_column_is_named(tmp_path):
    data = tmp_path / "bad.csv"
    data.write_text("test,time,v,f\nb,0.0,0.1,1.0\n")
    done, _ = run_fit(data, tmp_path / "out", "--no-fmus")
    assert done.returncode != 0 and "line 1: no column `i`" in done.stderr, done.stderr
