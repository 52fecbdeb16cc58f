"""The two .fmu files as bytes, shipped to the workers with the tasks (no shared filesystem), and
each worker's copy of them unpacked once per content: a folder named by the SHA-256 of the bytes in
the worker's temporary directory, made under a scratch name and renamed, so the worker processes of
one machine share it and never see half of it."""

from __future__ import annotations

import hashlib
import io
import os
import shutil
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path

from fmpy import read_model_description

NAMES = ("Road", "QuarterCar")


@dataclass(frozen=True)
class Unpacked:
    digest: str
    dir: Path
    guid: str
    model_identifier: str
    variables: dict
    max_output_derivative_order: int


def read_fmus(folder: str | Path) -> dict[str, bytes]:
    folder = Path(folder)
    fmus = {}
    for name in NAMES:
        path = folder / f"{name}.fmu"
        if not path.is_file():
            raise FileNotFoundError(f"{path} not found: build the FMUs with `cargo fmu` (or give --fmus)")
        fmus[name] = path.read_bytes()
    return fmus


_unpacked: dict[str, Unpacked] = {}
_lock = threading.Lock()


def unpacked(data: bytes) -> Unpacked:
    """This process's unpacked copy of the FMU `data`."""
    digest = hashlib.sha256(data).hexdigest()
    with _lock:
        if digest not in _unpacked:
            _unpacked[digest] = _unpack(digest, data)
        return _unpacked[digest]


def _unpack(digest: str, data: bytes) -> Unpacked:
    folder = Path(tempfile.gettempdir()) / f"mr-suspension-study-{digest[:32]}"
    if not (folder / "modelDescription.xml").is_file():
        scratch = Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=folder.parent))
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            z.extractall(scratch)
        try:
            os.rename(scratch, folder)
        except OSError:
            shutil.rmtree(scratch, ignore_errors=True)  # another process was first
    md = read_model_description(str(folder), validate=False)
    return Unpacked(
        digest=digest,
        dir=folder,
        guid=md.guid,
        model_identifier=md.coSimulation.modelIdentifier,
        variables={v.name: v for v in md.modelVariables},
        max_output_derivative_order=int(md.coSimulation.maxOutputDerivativeOrder or 0),
    )
