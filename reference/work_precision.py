"""Work-precision comparison of QuarterCar.fmu with the reference solution.

    .venv/bin/python reference/work_precision.py                     # all runs, ~2 min
    .venv/bin/python reference/work_precision.py skyhook_25mm_10Hz \\
        --rtols 1e-6 1e-8 --tolerances 1e-6 1e-9 --repeat 3 --json target/work_precision.json

Why. Issue 3 asks the FMU to be at least 1000 times faster per run than the
reference solution *at the same accuracy*. The model is ill-conditioned at its
hysteresis-branch switches (a local error is amplified ~1e4, see REFERENCE_TOLERANCE
in tests/python/test_quarter_car.py), so a solver's tolerance says little about the
accuracy it achieves. This script measures the achieved accuracy of both solvers
against the same data and compares their times at matched achieved accuracy.

What, for each run of quarter_car_reference.RUNS:
  1. the reference (scipy Radau with located switches, quarter_car_reference.simulate,
     timed by time_reference.time_reference, best of --repeat) at each --rtols:
     its CPU time and its achieved error;
  2. QuarterCar.fmu at each --tolerances, 1 ms communication steps on the built-in
     road: its achieved error (qc_support.run_fmu, the tests' fmpy master, which
     reads the states after every doStep) and its own CPU time (below);
  3. per FMU tolerance, the reference's time at the FMU's achieved error, by log-log
     interpolation on the reference's points, and the ratio of the two times.

Achieved error: the tests' definition (state_errors in test_quarter_car.py, imported):
per state x_s, v_s, x_u, v_u, v_m, max |y - data| / amplitude of the data at the
1 ms points of reference/data/<run>.csv; "error" is the worst state. The data was
made by Radau at rtol 1e-10; its own error (its difference to a re-run at rtol
1e-11, from <run>_accuracy.json) is printed with each run, and an error within 10
times of it is marked '~' (it measures the data as much as the solver). The
reference's states at the 1 ms points come from its dense output through
Result.sample at quarter_car_reference.grid, as the data files were written.

Times are process CPU time throughout (time.process_time in Python,
CLOCK_PROCESS_CPUTIME_ID in C): the reference's is what time_reference.py reports,
and CPU time is less disturbed than wall time by other work on the machine.

The FMU's own time. A doStep of 1 ms costs the FMU only a few microseconds, and a
call from Python costs about as much: through fmpy's FMU2Slave.doStep (Python
wrapper + ctypes) or even a bare ctypes call. So the timed loop is not run in Python:
the script compiles a short C function (C_HARNESS below, with the system's cc, in
a temporary directory) that calls the FMU's fmi2DoStep through a function pointer
n times and returns the CPU time of the loop. The instance is created and
initialized by fmpy exactly as for the error runs; only the stepping loop is in C,
so the measured time is the FMU's own (plus a C indirect call, ~ns). As a check,
the same instance setup is also stepped (a) by fmpy's doStep loop, as
time_reference.time_fmu does, and (b) by a bare ctypes loop over fmi2DoStep, and the
ctypes call overhead is measured with a no-op C function of fmi2DoStep's signature
in the same loop; (b) minus that overhead should match the C loop. The table
"FMU time, how it was isolated" prints all of these; the correction (fmpy loop
minus C loop) is its last column.
Size of the correction, measured (two runs, 2 cores at load ~2.5-3.7): fmpy's loop
takes 1.6-3.2 us per doStep more than the C loop (mostly 2.1-2.9 us), i.e. it
overstates the FMU's time by 12 % (10 Hz, tolerance 1e-10, 24 us per step) to
135 % (skyhook 1.2 Hz, 1e-5, 1.9 us per step). A bare ctypes call costs 1.3-1.6 us
(the no-op); ctypes minus no-op is within -0.3..+0.9 us per step of the C loop,
mostly above it (presumably the Python loop between the calls evicts the FMU's
cache lines), so subtracting the no-op alone would slightly overstate the FMU's
time. The C loop agrees with target/release/examples/fmi_timing (the Rust
importer, wall time, best of 5, same internal step counts) at its tolerances 1e-6
and 1e-9 to within 4 % (once 12 %).

Matching. The reference's points (error, time) are reduced to their Pareto front
(a point costing more than a more accurate one is dropped) and interpolated
linearly in log(error)-log(time). Outside the front's error range the end
segment's slope extrapolates by at most one decade of error ('extrap' in the
table); beyond that no ratio is given.

Nothing in the repository is written (only --json PATH, if given).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(REPO / "tests" / "python"))

import quarter_car_reference as q  # noqa: E402
import qc_support as qs  # noqa: E402
import time_reference  # noqa: E402
from slave import Slave  # noqa: E402
from test_quarter_car import state_errors  # noqa: E402  (the tests' error measure)

COMMUNICATION_STEP = 1e-3
DEFAULT_RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
DEFAULT_TOLERANCES = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
# the accuracy (REQUIRED_ACCURACY of the tests), for the summary line
REQUIRED_ACCURACY = 1e-4
# errors closer than this factor to the data's own error are marked '~'
DATA_ERROR_MARGIN = 10.0
# at most this many decades of error are extrapolated beyond the reference's points
MAX_EXTRAPOLATION_DECADES = 1.0

# The timed stepping loop of the FMU, in C so that no Python call overhead is in it.
# noop_do_step has fmi2DoStep's signature: called through ctypes it measures what a
# ctypes call of fmi2DoStep costs on top of the FMU's own work.
C_HARNESS = r"""
#include <time.h>
typedef int (*do_step_fn)(void *, double, double, int);
static double cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
/* n steps of h from t = 0 (as the masters do); CPU seconds, or -1 - k if step k failed */
double timed_steps(do_step_fn do_step, void *component, int n, double h) {
    double start = cpu_seconds();
    for (int k = 0; k < n; k++)
        if (do_step(component, k * h, h, 1) > 1) return -1.0 - k; /* > fmi2Warning */
    return cpu_seconds() - start;
}
int noop_do_step(void *component, double t, double h, int no_set_prior) {
    (void)component; (void)t; (void)h; (void)no_set_prior;
    return 0;
}
"""


class Harness:
    """C_HARNESS compiled into a temporary shared library."""

    def __init__(self):
        cc = shutil.which(os.environ.get("CC", "cc"))
        if cc is None:
            raise SystemExit("work_precision.py needs a C compiler (cc or $CC) to time the FMU without Python overhead")
        self._dir = tempfile.TemporaryDirectory(prefix="work_precision_")
        src = Path(self._dir.name) / "harness.c"
        lib = Path(self._dir.name) / "harness.so"
        src.write_text(C_HARNESS)
        subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(lib), str(src)], check=True)
        self.lib = ctypes.CDLL(str(lib))
        self.timed_steps = self.lib.timed_steps
        self.timed_steps.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_double]
        self.timed_steps.restype = ctypes.c_double
        self.noop_do_step = self.lib.noop_do_step
        self.noop_do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        self.noop_do_step.restype = ctypes.c_int
        self.compiler = cc


# ---- achieved error --------------------------------------------------------------------


def worst_state(errors: dict):
    """(state, error) of the largest of state_errors' per-state errors."""
    name = max(errors, key=lambda k: errors[k][0])
    return name, errors[name][0]


def data_accuracy(name: str) -> dict:
    """How accurate the data itself is (written by quarter_car_reference.py)."""
    acc = qs.reference_accuracy(name)
    own = {k: acc["max_diff_rel_amplitude"][k] for k in qs.STATES}
    state = max(own, key=own.get)
    cross = acc.get("cross_method", {})
    cross_own = {k: cross["max_diff_rel_amplitude"][k] for k in qs.STATES} if cross else {}
    return dict(
        rtol=acc["rtol"],
        rtol_check=acc["rtol_check"],
        own_error=own[state],
        own_error_state=state,
        cross_method=cross.get("method"),
        cross_method_rtol=cross.get("rtol"),
        cross_method_error=max(cross_own.values()) if cross_own else None,
    )


def reference_point(name: str, rtol: float, repeat: int, data) -> dict:
    p, t_end = q.RUNS[name]
    try:
        cpu, res = time_reference.time_reference(name, p, t_end, rtol, repeat)
    except RuntimeError as exc:  # solve_ivp failed: no point at this rtol
        return dict(rtol=rtol, failed=str(exc))
    t_grid = q.grid(t_end)
    states, _, _ = res.sample(t_grid)  # the dense output at the data's 1 ms points
    run = {"time": t_grid, **{k: states[:, q.OUT.index(k)] for k in qs.STATES}}
    errors = state_errors(run, data)
    state, error = worst_state(errors)
    return dict(
        rtol=rtol,
        cpu_s=cpu,
        s_per_simulated_s=cpu / t_end,
        steps=res.n_steps,
        switches=len(res.events),
        errors={k: dict(error=e, time=t) for k, (e, t) in errors.items()},
        error=error,
        worst_state=state,
    )


def fmu_error(name: str, tolerance: float, path: Path, data) -> dict:
    start, t_end = qs.RUNS[name]
    run = qs.run_fmu({**start, "tolerance": tolerance}, t_end, COMMUNICATION_STEP, path)
    errors = state_errors(run, data)
    state, error = worst_state(errors)
    return dict(
        errors={k: dict(error=e, time=t) for k, (e, t) in errors.items()},
        error=error,
        worst_state=state,
        internal_steps=int(run["internal_steps"][-1]),
        events=int(run["events"][-1]),
    )


# ---- the FMU's own time ------------------------------------------------------------


def fmu_times(name: str, tolerance: float, path: Path, harness: Harness, repeat: int) -> dict:
    """CPU seconds of the whole run's doStep loop (best of `repeat`, each on a fresh
    instance) stepped by C, by bare ctypes and by fmpy; and of the same bare ctypes
    loop over a no-op of fmi2DoStep's signature (the call overhead)."""
    start, t_end = qs.RUNS[name]
    n = int(round(t_end / COMMUNICATION_STEP))
    h = COMMUNICATION_STEP
    best = dict(c_loop=math.inf, ctypes_loop=math.inf, fmpy_loop=math.inf, ctypes_noop=math.inf)
    for _ in range(repeat):
        # the loops take turns, so that a disturbance of the machine hits them alike
        for loop in ("c_loop", "ctypes_loop", "fmpy_loop"):
            slave = Slave(path, {**start, "tolerance": tolerance}, name="work_precision")
            fmu = slave.fmu
            if loop == "c_loop":
                do_step_address = ctypes.cast(fmu.dll.fmi2DoStep, ctypes.c_void_p).value
                cpu = harness.timed_steps(do_step_address, fmu.component, n, h)
                if cpu < 0:
                    raise RuntimeError(f"{name}, tolerance {tolerance:g}: doStep {int(-1 - cpu)} failed")
            elif loop == "ctypes_loop":
                # fmpy set argtypes/restype on the library's function: a bare ctypes call
                cpu = ctypes_loop(fmu.dll.fmi2DoStep, fmu.component, n, h)
            else:
                t0 = time.process_time()
                for k in range(n):
                    fmu.doStep(k * h, h)
                cpu = time.process_time() - t0
            best[loop] = min(best[loop], cpu)
            slave.free()
        best["ctypes_noop"] = min(best["ctypes_noop"], ctypes_loop(harness.noop_do_step, None, n, h))
    return dict(steps=n, **best)


def ctypes_loop(do_step, component, n: int, h: float) -> float:
    """The Python loop of fmpy's masters without fmpy's wrapper; the same body for
    the FMU and the no-op, so that their difference is the FMU's work."""
    t0 = time.process_time()
    for k in range(n):
        if do_step(component, k * h, h, 1) > 1:
            raise RuntimeError(f"doStep {k} failed")
    return time.process_time() - t0


# ---- matching ----------------------------------------------------------------------


def pareto_front(points):
    """(error, time) pairs, sorted by error, without those dominated by a more
    accurate and cheaper one: along the front the time falls as the error grows."""
    front = []
    for error, cost in sorted(points):
        if not front or cost < front[-1][1]:
            front.append((error, cost))
    return front


def matched_time(front, error: float):
    """The reference's time at `error` by log-log interpolation on its front:
    (time or None, note)."""
    if not front or not error > 0:
        return None, "no reference points"
    x = [math.log10(e) for e, _ in front]
    y = [math.log10(c) for _, c in front]
    target = math.log10(error)
    if x[0] <= target <= x[-1]:
        return 10.0 ** float(np.interp(target, x, y)), ""
    if len(front) < 2:
        return None, "out of range"
    if target < x[0]:
        decades, (x0, y0, x1, y1) = x[0] - target, (x[0], y[0], x[1], y[1])
    else:
        decades, (x0, y0, x1, y1) = target - x[-1], (x[-2], y[-2], x[-1], y[-1])
    if decades > MAX_EXTRAPOLATION_DECADES:
        return None, f"out of range ({decades:.1f} decades)"
    slope = (y1 - y0) / (x1 - x0)
    anchor_x, anchor_y = (x0, y0) if target < x[0] else (x1, y1)
    return 10.0 ** (anchor_y + slope * (target - anchor_x)), f"extrap {decades:.1f} dec"


# ---- output -------------------------------------------------------------------------


def marked(error: float, data_error: float) -> str:
    return f"{error:8.1e}{'~' if error < DATA_ERROR_MARGIN * data_error else ' '}"


def print_run(r: dict):
    d = r["data"]
    print(f"\n== {r['name']}  ({r['duration_s']:g} s simulated) ==")
    print(
        f"data: Radau rtol {d['rtol']:g}; its own error (difference to rtol {d['rtol_check']:g}) "
        f"{d['own_error']:.1e} ({d['own_error_state']})"
        + (f", to {d['cross_method']} rtol {d['cross_method_rtol']:g} {d['cross_method_error']:.1e}" if d["cross_method"] else "")
        + f"; '~' = error within {DATA_ERROR_MARGIN:g}x of the data's own"
    )
    print("reference (scipy Radau, located switches):")
    print(f"  {'rtol':>7s} {'error':>9s} {'worst':>5s} {'s CPU/sim s':>12s} {'steps':>7s} {'switches':>8s}")
    for pt in r["reference"]:
        if "failed" in pt:
            print(f"  {pt['rtol']:7.0e}  failed: {pt['failed']}")
            continue
        print(
            f"  {pt['rtol']:7.0e} {marked(pt['error'], d['own_error'])} {pt['worst_state']:>5s} "
            f"{pt['s_per_simulated_s']:12.3f} {pt['steps']:7d} {pt['switches']:8d}"
        )
    dropped = r["reference_dominated_rtols"]
    if dropped:
        print("  (dominated by a more accurate, cheaper rtol, not interpolated on: " + ", ".join(f"{x:g}" for x in dropped) + ")")
    print("QuarterCar.fmu, 1 ms communication steps (time: C loop over fmi2DoStep):")
    print(
        f"  {'tol':>7s} {'error':>9s} {'worst':>5s} {'steps':>6s} {'ms CPU/sim s':>12s} "
        f"{'ref s/sim s':>11s} {'ratio':>8s}  note"
    )
    for pt in r["fmu"]:
        ref = f"{pt['matched_reference_s_per_simulated_s']:11.3f}" if pt["matched_reference_s_per_simulated_s"] else f"{'-':>11s}"
        ratio = f"{pt['ratio']:8.0f}" if pt["ratio"] else f"{'-':>8s}"
        print(
            f"  {pt['tolerance']:7.0e} {marked(pt['error'], d['own_error'])} {pt['worst_state']:>5s} "
            f"{pt['internal_steps']:6d} {pt['ms_per_simulated_s']:12.3f} {ref} {ratio}  {pt['match_note']}"
        )
    print("FMU time, how it was isolated (ms CPU per simulated s = us per 1 ms doStep):")
    print(
        f"  {'tol':>7s} {'C loop':>8s} {'ctypes':>8s} {'no-op':>8s} {'ctypes-no-op':>12s} {'fmpy':>8s} {'fmpy-C':>8s}"
    )
    for pt in r["fmu"]:
        t = pt["timing"]
        per = 1e3 / r["duration_s"]
        print(
            f"  {pt['tolerance']:7.0e} {t['c_loop'] * per:8.3f} {t['ctypes_loop'] * per:8.3f} {t['ctypes_noop'] * per:8.3f} "
            f"{(t['ctypes_loop'] - t['ctypes_noop']) * per:12.3f} {t['fmpy_loop'] * per:8.3f} "
            f"{(t['fmpy_loop'] - t['c_loop']) * per:8.3f}"
        )
    meeting = [pt for pt in r["fmu"] if pt["error"] <= REQUIRED_ACCURACY]
    if meeting:
        cheapest = min(meeting, key=lambda pt: pt["ms_per_simulated_s"])
        ratio = f"ratio {cheapest['ratio']:.0f}" if cheapest["ratio"] else "no matched reference"
        print(
            f"  cheapest FMU tolerance with error <= {REQUIRED_ACCURACY:g}: {cheapest['tolerance']:g} "
            f"({cheapest['error']:.1e}, {cheapest['ms_per_simulated_s']:.3f} ms/sim s), {ratio}"
        )
    else:
        print(f"  no FMU tolerance reaches error <= {REQUIRED_ACCURACY:g}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="*", default=list(q.RUNS), help="runs of quarter_car_reference.RUNS (default all)")
    ap.add_argument("--rtols", type=float, nargs="+", default=list(DEFAULT_RTOLS), help="reference rtols")
    ap.add_argument("--tolerances", type=float, nargs="+", default=list(DEFAULT_TOLERANCES), help="FMU tolerances")
    ap.add_argument("--repeat", type=int, default=1, help="reference: best of N")
    ap.add_argument("--fmu-repeat", type=int, default=5, help="FMU timing: best of N (cheap)")
    ap.add_argument("--json", type=Path, help="write all numbers to this file")
    args = ap.parse_args(argv)

    # the tests' runs and the reference's must be the same ones
    for name in args.runs:
        assert qs.RUNS[name][1] == q.RUNS[name][1], name
    path = qs.fmu_path()
    harness = Harness()
    load_before = os.getloadavg()
    print(f"QuarterCar work-precision: {path.relative_to(REPO) if path.is_relative_to(REPO) else path} vs the reference")
    print(
        "error = worst over x_s, v_s, x_u, v_u, v_m of max |y - data| / amplitude at the 1 ms points "
        "(the tests' state_errors)"
    )
    print(
        f"times = process CPU; reference best of {args.repeat}, FMU best of {args.fmu_repeat}; "
        f"load average before {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}, {os.cpu_count()} CPUs"
    )

    results = []
    for name in args.runs:
        p, t_end = q.RUNS[name]
        data = qs.reference(name)
        run = dict(name=name, duration_s=t_end, data=data_accuracy(name))
        run["reference"] = [reference_point(name, rtol, args.repeat, data) for rtol in args.rtols]
        ok = [pt for pt in run["reference"] if "failed" not in pt]
        front = pareto_front([(pt["error"], pt["s_per_simulated_s"]) for pt in ok])
        run["reference_front"] = front
        run["reference_dominated_rtols"] = [pt["rtol"] for pt in ok if (pt["error"], pt["s_per_simulated_s"]) not in front]
        run["fmu"] = []
        for tolerance in args.tolerances:
            pt = dict(tolerance=tolerance, **fmu_error(name, tolerance, path, data))
            pt["timing"] = fmu_times(name, tolerance, path, harness, args.fmu_repeat)
            pt["ms_per_simulated_s"] = pt["timing"]["c_loop"] / t_end * 1e3
            matched, note = matched_time(front, pt["error"])
            pt["matched_reference_s_per_simulated_s"] = matched
            pt["match_note"] = note
            pt["ratio"] = matched / (pt["ms_per_simulated_s"] * 1e-3) if matched else None
            run["fmu"].append(pt)
        print_run(run)
        sys.stdout.flush()
        results.append(run)

    load_after = os.getloadavg()
    print(f"\nload average after {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")
    if args.json:
        out = dict(
            fmu=str(path),
            communication_step_s=COMMUNICATION_STEP,
            clock="process CPU time",
            reference_repeat=args.repeat,
            fmu_repeat=args.fmu_repeat,
            compiler=harness.compiler,
            load_average_before=load_before,
            load_average_after=load_after,
            runs=results,
        )
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
