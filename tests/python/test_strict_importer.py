"""Both FMUs under what strict importers do, through fmpy's FMU2Slave: an
unzip directory with spaces and percent signs (so the resource URI is
percent-encoded), inputs set before fmi2SetupExperiment, stopTimeDefined =
false, fmi2Terminate then fmi2Reset then a new run, instantiate-free loops,
and two instances stepped on two threads at once (ctypes releases the GIL
during each call) with results equal to the sequential run."""

from __future__ import annotations

import threading
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import REPO_ROOT

CASES = {
    # FMU, parameters, outputs, input law
    "MRDamper": ("MRDamper.fmu", {}, ("f", "v_m"),
                 lambda t: {"v": 0.1 * np.sin(2 * np.pi * 2.5 * t), "i": 0.5}),
    "QuarterCar": ("QuarterCar.fmu", {"control": 1}, ("x_s", "a_s", "f", "i", "f_tire"),
                   lambda t: {"x_r": 0.025 * np.sin(2 * np.pi * 1.2 * t),
                              "v_r": 0.025 * 2 * np.pi * 1.2 * np.cos(2 * np.pi * 1.2 * t)}),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request, tmp_path_factory):
    fmu_name, parameters, outputs, inputs = CASES[request.param]
    path = REPO_ROOT / "fmu" / fmu_name
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo fmu` first", pytrace=False)
    unzip = tmp_path_factory.mktemp("strict") / "a dir with spaces, 100% and %20 in it"
    with zipfile.ZipFile(path) as z:
        z.extractall(unzip)
    md = read_model_description(str(path))
    return dict(md=md, unzip=unzip, parameters=parameters, outputs=outputs, inputs=inputs)


def new_slave(case, name):
    md = case["md"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(case["unzip"]),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu


def vrs(case, names):
    by_name = {v.name: v for v in case["md"].modelVariables}
    return [by_name[n].valueReference for n in names], by_name


def run(fmu, case, steps=300, h=1e-3):
    """Inputs and parameters set before fmi2SetupExperiment, no stop time."""
    input_names = list(case["inputs"](0.0))
    in_vr, by_name = vrs(case, input_names)
    out_vr, _ = vrs(case, case["outputs"])
    for pname, value in case["parameters"].items():
        fmu.setInteger([by_name[pname].valueReference], [value])
    fmu.setReal(in_vr, list(case["inputs"](0.0).values()))
    fmu.setupExperiment(tolerance=None, startTime=0.0, stopTime=None)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows = []
    for k in range(steps):
        t = k * h
        fmu.setReal(in_vr, list(case["inputs"](t).values()))
        rows.append(fmu.getReal(out_vr))
        fmu.doStep(t, h)
    return np.array(rows)


def test_terminate_reset_and_run_again(case):
    fmu = new_slave(case, "again")
    first = run(fmu, case)
    fmu.terminate()
    fmu.reset()
    second = run(fmu, case)
    fmu.terminate()
    fmu.freeInstance()
    assert np.all(np.isfinite(first))
    np.testing.assert_array_equal(second, first)


def test_instantiate_free_loops(case):
    reference = None
    for _ in range(25):
        fmu = new_slave(case, "loop")
        rows = run(fmu, case, steps=40)
        fmu.terminate()
        fmu.freeInstance()
        if reference is None:
            reference = rows
        np.testing.assert_array_equal(rows, reference)


def test_two_threads_equal_the_sequential_run(case):
    sequential = run(new_slave(case, "sequential"), case, steps=1500)
    results = {}
    barrier = threading.Barrier(2)

    def worker(name):
        fmu = new_slave(case, name)
        barrier.wait()
        results[name] = run(fmu, case, steps=1500)
        fmu.terminate()
        fmu.freeInstance()

    threads = [threading.Thread(target=worker, args=(n,)) for n in ("left", "right")]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for name in ("left", "right"):
        np.testing.assert_array_equal(results[name], sequential)
