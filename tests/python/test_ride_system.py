"""fmu/RideSystem.ssp (Road.fmu driving QuarterCar.fmu) through fmpy's SSP importer,
`fmpy.ssp.simulation.simulate_ssp`, against the same coupling written here with fmpy's
FMU2Slave directly: both step each FMU with the inputs of the last exchange and then pass
Road's x_r, v_r on, so the results must agree bit for bit.

Run from the repository root after `cargo fmu`:
    .venv/bin/python -m pytest tests/python/test_ride_system.py -q
"""

from __future__ import annotations

import shutil
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import read_ssd
from fmpy.ssp.simulation import simulate_ssp

from conftest import REPO_ROOT

SSP = REPO_ROOT / "fmu" / "RideSystem.ssp"
STOP = 1.0
STEP = 1e-3


@pytest.fixture(scope="module")
def ssp():
    if not SSP.is_file():
        pytest.fail(f"{SSP} not found: build it with `cargo fmu`", pytrace=False)
    return str(SSP)


def test_the_system_validates_and_carries_the_packaged_fmus(ssp):
    ssd = read_ssd(ssp, validate=True)
    names = [e.name for e in ssd.system.elements]
    assert names == ["Road", "QuarterCar"]
    pairs = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
             for c in ssd.system.connections}
    assert pairs == {("Road", "x_r", "QuarterCar", "x_r"), ("Road", "v_r", "QuarterCar", "v_r")}
    with zipfile.ZipFile(ssp) as z:
        for name in ["Road.fmu", "QuarterCar.fmu"]:
            assert z.read(f"resources/{name}") == (REPO_ROOT / "fmu" / name).read_bytes()


class Direct:
    """One FMU of the system, stepped through fmpy's FMU2Slave."""

    def __init__(self, name, fmu, tmp):
        md = read_model_description(str(fmu))
        self.variables = {v.name: v for v in md.modelVariables}
        self.unzipdir = extract(str(fmu), unzipdir=str(tmp / name))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def vr(self, name):
        return self.variables[name].valueReference


def direct_coupling(tmp):
    """Road's outputs after each step become QuarterCar's inputs for the next (0 before
    the first), as a system of two co-simulation FMUs without feedback runs."""
    road = Direct("Road", REPO_ROOT / "fmu" / "Road.fmu", tmp)
    car = Direct("QuarterCar", REPO_ROOT / "fmu" / "QuarterCar.fmu", tmp)
    car_inputs = [car.vr("x_r"), car.vr("v_r")]
    road_outputs = [road.vr("x_r"), road.vr("v_r")]
    car_outputs = ["x_s", "a_s", "f_tire", "x_road"]
    rows = []
    exchanged = [0.0, 0.0]
    time = 0.0
    # The same loop and time arithmetic as simulate_ssp.
    while time < STOP:
        road.fmu.doStep(currentCommunicationPoint=time, communicationStepSize=STEP)
        x_r, v_r = road.fmu.getReal(road_outputs)
        car.fmu.setReal(car_inputs, exchanged)
        car.fmu.doStep(currentCommunicationPoint=time, communicationStepSize=STEP)
        outputs = car.fmu.getReal([car.vr(n) for n in car_outputs])
        exchanged = [x_r, v_r]
        rows.append((time, x_r, v_r, *outputs))
        time += STEP
    for part in (road, car):
        part.fmu.terminate()
        part.fmu.freeInstance()
        shutil.rmtree(part.unzipdir, ignore_errors=True)
    return np.array(rows), car_outputs


def test_simulate_ssp_matches_the_coupling_through_the_fmus_directly(ssp, tmp_path):
    result = simulate_ssp(ssp, stop_time=STOP, step_size=STEP)
    direct, car_outputs = direct_coupling(tmp_path)
    assert len(result) == len(direct) == round(STOP / STEP)
    columns = ["time", "Road.x_r", "Road.v_r"] + [f"QuarterCar.{n}" for n in car_outputs]
    for k, column in enumerate(columns):
        np.testing.assert_array_equal(result[column], direct[:, k], err_msg=column)
    # The road reaches the car: its x_road is Road's x_r of the exchange before.
    np.testing.assert_array_equal(result["QuarterCar.x_road"][1:], result["Road.x_r"][:-1])
    assert result["QuarterCar.x_road"][0] == 0.0
    # A class C road at 20 m/s moves the car.
    assert np.std(result["QuarterCar.x_s"][len(result) // 2:]) > 1e-4
