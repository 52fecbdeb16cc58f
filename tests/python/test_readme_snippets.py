"""The README's Python snippets run as written (paths and run lengths aside), so a
user who copies them gets working code. The chassis snippet runs against the
PythonFMU chassis the co-simulation tests build (inputs f, outputs v_s, v_rel)."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import chassis_support
from conftest import REPO_ROOT

README = (REPO_ROOT / "README.md").read_text()


def python_blocks():
    return re.findall(r"```python\n(.*?)```", README, flags=re.S)


def run(code: str) -> dict:
    namespace: dict = {}
    cwd = os.getcwd()
    os.chdir(REPO_ROOT)  # the snippets name fmu/... relative to the repository
    try:
        exec(compile(code, "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace


def test_fmpy_snippets_run():
    blocks = python_blocks()
    simulate = [b for b in blocks if "simulate_fmu(" in b]
    assert len(simulate) >= 2, "the README shows simulate_fmu for both FMUs"
    namespace = run("\n".join(simulate))
    result = namespace["result"]
    assert {"x_s", "a_s", "f_tire"} <= set(result.dtype.names)
    assert np.all(np.isfinite(result["a_s"]))


def test_chassis_snippet_runs(tmp_path):
    blocks = [b for b in python_blocks() if "Chassis.fmu" in b]
    assert len(blocks) == 1
    chassis = chassis_support.build_chassis(tmp_path)
    code = blocks[0].replace("'Chassis.fmu'", repr(str(chassis))).replace("range(20000)", "range(500)")
    namespace = run(code)
    # The loop ran to its end with a finite force and the steep slope the text warns about
    # (the chassis starts at rest, so v = 0 and df/dv is at its largest).
    assert namespace["t"] == pytest.approx(500 * 1e-4)
    assert np.isfinite(namespace["f"])
    assert namespace["slope"] > 1e4
