"""Fixtures for the fmpy tests: MRDamper.fmu's, and `qc_fmu`, QuarterCar.fmu's path.

The FMU is taken from the environment variable MRDAMPER_FMU, default
<repo>/fmu/MRDamper.fmu, where <repo> is found from this file's location
(tests/python/ -> two levels up), not from the working directory. A relative
MRDAMPER_FMU is taken relative to <repo> as well.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import fmpy
import pytest

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parents[1]

# The helper modules (mr_model, cosim) live next to the tests.
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))


def _fmu_path() -> Path:
    configured = os.environ.get("MRDAMPER_FMU")
    path = Path(configured) if configured else Path("fmu") / "MRDamper.fmu"
    if not path.is_absolute():
        path = REPO_ROOT / path
    return path


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = _fmu_path()
    if not path.is_file():
        pytest.fail(
            f"MRDamper.fmu not found at {path}. Build it first with `cd {REPO_ROOT} && cargo fmu` "
            "(writes fmu/MRDamper.fmu), or point MRDAMPER_FMU at an existing FMU.",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def unzip_dir(fmu_path, tmp_path_factory) -> Path:
    return Path(fmpy.extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("MRDamper"))))


@pytest.fixture(scope="session")
def model_description(fmu_path):
    return fmpy.read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def qc_fmu() -> Path:
    """QuarterCar.fmu: environment variable QUARTERCAR_FMU, default <repo>/fmu/QuarterCar.fmu."""
    import qc_support

    path = qc_support.fmu_path()
    if not path.is_file():
        pytest.fail(
            f"QuarterCar.fmu not found at {path}. Build it with `cd {REPO_ROOT} && cargo fmu`, "
            "or point QUARTERCAR_FMU at an existing FMU.",
            pytrace=False,
        )
    return path
