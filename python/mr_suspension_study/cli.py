"""`mr-suspension-study STUDY.toml [--scheduler tcp://HOST:PORT] [--out DIR] [--fmus DIR]
[--engine rust|fmpy] [--engine-binary PATH]`: the ride study of `cargo fmu ride` on Dask, writing
the same `ride.csv` (plus its `error` column)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import csv_text, fmus, runner, rust_engine
from .study import Study, StudyError


# The engine of the tasks unless --engine says otherwise: the faster one, measured (README, "Scaling out").
DEFAULT_ENGINE = "rust"


def arguments(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="mr-suspension-study", description=__doc__.split("\n\n")[0])
    p.add_argument("study", type=Path, help="a study file, as `cargo fmu ride` reads it")
    p.add_argument("--scheduler", help="a Dask scheduler's address (default: a LocalCluster here)")
    p.add_argument("--out", type=Path, default=Path("results/ride"), help="folder of ride.csv")
    p.add_argument("--fmus", type=Path, default=Path("fmu"), help="folder of Road.fmu and QuarterCar.fmu")
    p.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    p.add_argument(
        "--engine",
        choices=("rust", "fmpy"),
        default=DEFAULT_ENGINE,
        help="run each task through the `fmu` executable of cargo fmu ride (rust) or through fmpy "
        f"(default: {DEFAULT_ENGINE}, the faster)",
    )
    p.add_argument(
        "--engine-binary",
        type=Path,
        default=rust_engine.DEFAULT_BINARY,
        help="the `fmu` executable for --engine rust, sent to the workers (default: "
        f"{rust_engine.DEFAULT_BINARY}, where `cargo fmu` builds it, when run from the repository)",
    )
    p.add_argument(
        "--in-process",
        action="store_true",
        help="no Dask: the runs one after the other here (with --engine fmpy: the plain fmpy loop)",
    )
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = arguments(argv)
    try:
        study = Study.read(args.study)
        fmu_bytes = fmus.read_fmus(args.fmus)
        binary = read_binary(args.engine_binary) if args.engine == "rust" else None
    except (StudyError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    runs = len(study.runs())
    print(
        f"ride study {args.study}: {len(study.road_classes)} road classes x {len(study.speeds)} speeds x "
        f"{len(study.controllers)} controllers x {len(study.seeds)} seeds = {runs} runs of "
        f"{csv_text.rust_float(study.duration)} s, through {args.engine}"
    )
    started = time.perf_counter()
    if args.in_process:
        results = runner.run_local(study, fmu_bytes, binary)
        return finish(args, study, results, "1 process", 1, time.perf_counter() - started, 0.0)
    from distributed import Client, LocalCluster

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        workers = len(client.scheduler_info()["workers"])
        ready = time.perf_counter()
        results = runner.run_all(client, study, fmu_bytes, binary)
        finished = time.perf_counter()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return finish(args, study, results, f"{workers} workers", workers, finished - ready, ready - started)


def read_binary(path: Path) -> bytes:
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} not found: build it with `cargo fmu` (or give --engine-binary, or --engine fmpy)"
        )
    return path.read_bytes()


def finish(
    args, study: Study, results: list[runner.RunResult], where: str, parallel: int, wall: float, start: float
) -> int:
    """Writes the CSV and says what the runs took, and what a task costs beyond its run: the time
    of the `parallel` workers over the study less the runs' own; status 1 where a run failed."""
    runs = len(results)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / csv_text.FILE
    path.write_text(csv_text.text(study, [(r.point, r.kpis, r.error) for r in results]))
    task_seconds = sum(r.seconds for r in results)
    failed = [r for r in results if r.error]
    print(
        f"{runs} runs on {where}: {wall:.1f} s wall ({runs / wall:.2f} runs/s; cluster start {start:.1f} s), "
        f"{task_seconds:.1f} s in the runs ({task_seconds / runs:.4f} s per run, "
        f"{(parallel * wall - task_seconds) / runs * 1e3:.2f} ms more per task)"
    )
    for r in failed:
        print(f"failed: {r.error}", file=sys.stderr)
    print(f"wrote {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
