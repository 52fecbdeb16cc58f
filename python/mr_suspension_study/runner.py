"""A study's runs as tasks on a dask.distributed cluster: one task per run, the two .fmu files
scattered once to the workers as bytes, each task retried where its worker dies, and the results
gathered back into the study's order. A run that fails returns its error instead of KPIs, so the
CSV keeps its row. A task runs its run through one of two engines: fmpy in the worker's process
(coupling.py), or, where the `fmu` executable's bytes are given, that executable (rust_engine.py)."""

from __future__ import annotations

import time
from dataclasses import dataclass

from . import coupling, fmus, rust_engine
from .study import RunPoint, Study

# How often a run whose worker died is started again elsewhere.
RETRIES = 2


@dataclass
class RunResult:
    point: RunPoint
    kpis: list[float] | None
    error: str | None
    seconds: float  # the run's own time on its worker


def run_one(study: Study, point: RunPoint, road: bytes, car: bytes, binary: bytes | None = None) -> RunResult:
    """One run, on a worker: its FMUs unpacked there once, then the coupling through fmpy; or, given
    `binary`, through that `fmu` executable."""
    started = time.perf_counter()
    if binary is not None:
        try:
            kpis, seconds = rust_engine.run(study, point, binary, road, car)
            return RunResult(point, kpis, None, seconds)
        except rust_engine.RunError as e:
            return RunResult(point, None, str(e), time.perf_counter() - started)
    try:
        c = coupling.Coupling(
            road_parameters=study.road_parameters(point),
            car_parameters=study.car_parameters(point),
            steps=study.steps(),
            step=study.communication_step,
            outputs=study.kpis,
        )
        kpis = coupling.run(fmus.unpacked(road), fmus.unpacked(car), c)
        return RunResult(point, kpis, None, time.perf_counter() - started)
    except coupling.RunError as e:
        return RunResult(point, None, f"run {study.describe(point)}: {e}", time.perf_counter() - started)


def run_local(study: Study, fmu_bytes: dict[str, bytes], binary: bytes | None = None) -> list[RunResult]:
    """The runs one after the other in this process, without Dask (with fmpy: the plain fmpy loop)."""
    return [run_one(study, p, fmu_bytes["Road"], fmu_bytes["QuarterCar"], binary) for p in study.runs()]


def run_all(
    client, study: Study, fmu_bytes: dict[str, bytes], binary: bytes | None = None, progress=None
) -> list[RunResult]:
    """Every run of `study` as a task on `client`'s cluster, in the study's order; `binary`: the
    `fmu` executable's bytes for the rust engine, None for fmpy."""
    # Keys of their own (hash=False): with content-hashed keys, a second study on the same client
    # scatters the same key while the first study's futures release it, and the scheduler can
    # drop the data under the new tasks ("lost dependencies").
    road = client.scatter(fmu_bytes["Road"], broadcast=True, hash=False)
    car = client.scatter(fmu_bytes["QuarterCar"], broadcast=True, hash=False)
    exe = None if binary is None else client.scatter(binary, broadcast=True, hash=False)
    points = study.runs()
    futures = [
        client.submit(
            run_one, study, p, road, car, exe, retries=RETRIES, pure=False, key=f"run-{k}-{time.time_ns()}"
        )
        for k, p in enumerate(points)
    ]
    if progress is not None:
        from distributed import as_completed

        for done, _ in enumerate(as_completed(futures), 1):
            progress(done, len(futures))
    return client.gather(futures)
