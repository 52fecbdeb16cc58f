"""The ride study on Dask (python/, `mr-suspension-study`) against `cargo fmu ride` on the same study
file: the same rows in the same order with the same KPIs, on a LocalCluster of 2 worker processes,
through either engine (the `fmu` executable, or fmpy), also when one worker is killed in the middle of
the study, and with a failing run kept in the CSV with its error."""

from __future__ import annotations

import csv
import io
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from distributed import Client, LocalCluster
from distributed.diagnostics.plugin import WorkerPlugin

# Installed by ./test.sh (`pip install ./python`), as a user installs it.
from mr_suspension_study import cli, csv_text, fmus, runner, rust_engine
from mr_suspension_study.study import Study, StudyError

REPO_ROOT = Path(__file__).resolve().parents[2]
# The executable the cargo_ride fixture's `cargo fmu` builds, for the rust engine.
BINARY = REPO_ROOT / rust_engine.DEFAULT_BINARY
ENGINES = ("rust", "fmpy")

# 2 classes x 1 speed x 2 controllers x 2 seeds of 5 s: small, but every coordinate varies.
TINY = """
duration = 5.0
kpi_start_time = 1.0
communication_step = 1e-3
road_classes = ["C", "D"]
speeds = [20.0]
seeds = [1, 2]
controllers = [
    { name = "passive", control = 0, parameters = { i_passive = 0.5 } },
    { name = "sky, hook", control = 1, parameters = { k_sky = 7.0 } },
]
"""


@pytest.fixture(scope="module")
def cargo_ride(tmp_path_factory):
    """`cargo fmu ride` on TINY: (the folder of the FMUs it packaged, its CSV's rows)."""
    cargo = shutil.which("cargo")
    assert cargo, "cargo not on PATH"
    tmp = tmp_path_factory.mktemp("cargo_ride")
    study = tmp / "tiny.toml"
    study.write_text(TINY)
    run = subprocess.run(
        [cargo, "fmu", "--host-only", "--out", str(tmp / "fmu"), "ride", str(study), "--results", str(tmp / "ride")],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return tmp / "fmu", rows((tmp / "ride" / "ride.csv").read_text())


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        with Client(cluster) as c:
            yield c


def rows(text: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(text)))


def assert_same_runs(ours: list[dict], theirs: list[dict], kpis: list[str]) -> None:
    """The same coordinates as text in the same order, and every KPI to 1e-12."""
    assert len(ours) == len(theirs)
    for a, b in zip(ours, theirs):
        coordinates = list(csv_text.COORDINATES)
        assert [a[k] for k in coordinates] == [b[k] for k in coordinates]
        assert a["error"] == "", a["error"]
        for k in kpis:
            assert abs(float(a[k]) - float(b[k])) <= 1e-12, (k, a[k], b[k])


def study_csv(client, study: Study, fmu_dir: Path, engine: str = cli.DEFAULT_ENGINE) -> str:
    binary = BINARY.read_bytes() if engine == "rust" else None
    results = runner.run_all(client, study, fmus.read_fmus(fmu_dir), binary)
    return csv_text.text(study, [(r.point, r.kpis, r.error) for r in results])


@pytest.mark.parametrize("engine", ENGINES)
def test_the_csv_equals_cargo_fmu_rides(cargo_ride, client, engine):
    fmu_dir, theirs = cargo_ride
    study = Study.parse(TINY)
    text = study_csv(client, study, fmu_dir, engine)
    header = text.splitlines()[0].split(",")
    assert header == [*csv_text.COORDINATES, *study.kpis, "error"]
    assert_same_runs(rows(text), theirs, study.kpis)
    # The same binaries and calls give the same doubles: the numbers are cargo's text exactly.
    assert [[r[k] for k in study.kpis] for r in rows(text)] == [[r[k] for k in study.kpis] for r in theirs]


@pytest.mark.parametrize(
    "where, said",
    [
        (["--workers", "2"], "8 runs on 2 workers"),
        (["--in-process", "--engine", "fmpy"], "8 runs on 1 process"),
        (["--in-process", "--engine-binary", str(BINARY)], "8 runs on 1 process"),
    ],
)
def test_the_console_command_writes_the_same_csv(cargo_ride, tmp_path, where, said):
    fmu_dir, theirs = cargo_ride
    (tmp_path / "tiny.toml").write_text(TINY)
    run = subprocess.run(
        [sys.executable, "-m", "mr_suspension_study.cli", str(tmp_path / "tiny.toml"), "--fmus", str(fmu_dir),
         "--out", str(tmp_path / "out"), *where],
        cwd=REPO_ROOT,  # where the default --engine-binary is
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert said in run.stdout, run.stdout
    assert_same_runs(rows((tmp_path / "out" / "ride.csv").read_text()), theirs, Study.parse(TINY).kpis)


def test_a_study_the_tool_refuses_writes_nothing(tmp_path):
    (tmp_path / "bad.toml").write_text(TINY.replace('["C", "D"]', '["C", "J"]'))
    run = subprocess.run(
        [sys.executable, "-m", "mr_suspension_study.cli", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 1
    assert 'road_classes: "J" is not an ISO 8608 class' in run.stderr, run.stderr
    assert not (tmp_path / "out").exists()


class KillOnceWhileRunning(WorkerPlugin):
    """Kills its worker process (SIGKILL, as the OOM killer or a lost node would) when the task of
    the study's third run starts executing there, once in the cluster's life: the marker file says
    it happened."""

    def __init__(self, marker: str):
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        if finish == "executing" and str(key).startswith("run-2-"):
            try:
                fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return
            os.write(fd, str(os.getpid()).encode())
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)


def test_a_worker_killed_mid_study_loses_no_run(cargo_ride, tmp_path):
    fmu_dir, theirs = cargo_ride
    marker = tmp_path / "killed"
    study = Study.parse(TINY)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        with Client(cluster) as c:
            c.register_plugin(KillOnceWhileRunning(str(marker)))
            before = set(c.run(os.getpid).values())
            text = study_csv(c, study, fmu_dir)
            after = set(c.run(os.getpid).values())
    assert marker.is_file(), "no worker was killed"
    killed = int(marker.read_text())
    assert killed in before and killed not in after
    assert_same_runs(rows(text), theirs, study.kpis)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_failing_run_keeps_its_row_with_its_error(cargo_ride, client, engine):
    fmu_dir, theirs = cargo_ride
    bad = TINY.replace("seeds = [1, 2]", "seeds = [1]").replace(
        '{ name = "sky, hook", control = 1, parameters = { k_sky = 7.0 } },',
        '{ name = "out of range", control = 0, parameters = { i_passive = -1.0 } },\n'
        '    { name = "unknown", control = 1, parameters = { k_skyy = 7.0 } },',
    )
    study = Study.parse(bad)
    got = rows(study_csv(client, study, fmu_dir, engine))
    assert [(r["road_class"], r["controller"]) for r in got] == [
        (c, k) for c in "CD" for k in ("passive", "out of range", "unknown")
    ]
    passive_seed_1 = [r for r in theirs if r["controller"] == "passive" and r["seed"] == "1"]
    assert_same_runs([got[0], got[3]], passive_seed_1, study.kpis)
    for r in got[1::3]:
        assert all(r[k] == "" for k in study.kpis)
        assert "out of range, seed 1" in r["error"] and "i_passive" in r["error"], r["error"]
        assert "outside its range" in r["error"], r["error"]
    for r in got[2::3]:
        assert all(r[k] == "" for k in study.kpis)
        assert "QuarterCar has no variable k_skyy" in r["error"], r["error"]


@pytest.mark.parametrize(
    "edit, key",
    [
        (("duration = 5.0", "duration = -5.0"), "duration"),
        (("duration = 5.0", "duration = 5.0005"), "communication_step"),
        (("kpi_start_time = 1.0", "kpi_start_time = 5.0"), "kpi_start_time"),
        (('["C", "D"]', '["C", "J"]'), "road_classes"),
        (('["C", "D"]', "[]"), "road_classes"),
        (("[20.0]", "[20.0, 10.0]"), "speeds"),
        (("seeds = [1, 2]", "seeds = [1, 1]"), "seeds"),
        (("seeds = [1, 2]", "seeds = [1, 4294967296]"), "seeds"),
        (("seeds = [1, 2]", "seeds = [1, 2]\nspeed = 3.0"), "speed"),
        (('name = "sky, hook"', 'name = "passive"'), "controllers"),
        (("control = 1,", "contrl = 1,"), "contrl"),
        (("duration = 5.0", 'duration = "long"'), "duration"),
        (("duration = 5.0", ""), "duration"),
        (("seeds = [1, 2]", "seeds = [1, 2]\nroad = { seed = 3 }"), "seed"),
        (("seeds = [1, 2]", "seeds = [1, 2]\nquarter_car = { control = 3 }"), "control"),
    ],
)
def test_bad_studies_are_refused_naming_the_key_as_cargo_fmu_ride_does(edit, key):
    assert edit[0] in TINY
    with pytest.raises(StudyError, match=key):
        Study.parse(TINY.replace(*edit))


def test_a_runs_own_study_file_reads_back_as_that_run_with_the_studys_keys():
    study = Study.parse(
        TINY.replace("seeds = [1, 2]", 'seeds = [1, 2]\nkpis = ["x_rel_rms"]\nroad = { c_1 = 1.5e-7 }\n'
                     'quarter_car = { i_passive = 0.25, m_s = 300 }')
    )
    p = study.runs()[-1]
    one = Study.parse(rust_engine.one_run_study(study, p))
    c = study.controllers[p.controller]
    assert (one.road_classes, one.speeds, one.seeds, one.controllers) == ([study.road_classes[p.road_class]],
                                                                           [study.speeds[p.speed]],
                                                                           [study.seeds[p.seed]], [c])
    assert (one.duration, one.kpi_start_time, one.communication_step, one.kpis) == (
        study.duration, study.kpi_start_time, study.communication_step, study.kpis)
    assert one.road == study.road and one.quarter_car == study.quarter_car
    assert type(one.quarter_car["m_s"]) is int and c.name == "sky, hook"
    assert one.car_parameters(one.runs()[0]) == study.car_parameters(p)
    assert one.road_parameters(one.runs()[0]) == study.road_parameters(p)


def test_the_default_study_reads_with_cargo_fmu_rides_runs():
    study = Study.read(REPO_ROOT / "studies" / "default.toml")
    assert len(study.runs()) == 3 * 5 * 5 * 2
    assert study.steps() == 25000
    assert [c.control for c in study.controllers] == [0, 1, 2, 3, 4]
    assert study.runs()[1].seed == 1 and study.runs()[2].controller == 1


def test_numbers_are_written_in_rusts_notation():
    assert [csv_text.rust_float(x) for x in (0.1 + 0.2, 1e-300, 1e-5, 1.5e-7, 1e16, 20.0, 0.0001, -0.0)] == [
        "0.30000000000000004", "1e-300", "1e-5", "1.5e-7", "1e16", "20.0", "0.0001", "-0.0",
    ]
