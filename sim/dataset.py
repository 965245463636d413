"""Dataset directories: atomic writing with checksums.

Layout and file formats: ``docs/formats.md`` (file templates in :mod:`contracts.paths`,
models in :mod:`contracts.models`); the readers and ``verify_dataset`` are in
:mod:`contracts.io`::

    DIR/manifest.json            written last: format version, scenario, seed, sensors,
                                 software versions, sha256 of every other file
    DIR/spec.json                the fully resolved scenario spec
    DIR/truth/trajectories.parquet, objects.json, events.json, boxes_<cam>.parquet
    DIR/<camera>/calibration.json, frames/NNNNNN.jpg, masks/NNNNNN.png

A dataset is assembled in a hidden sibling directory ``.DIR.partial-<pid>`` and
renamed into place only after ``manifest.json`` is written, so a killed run
never leaves a directory that looks complete.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from pathlib import Path
from typing import Any

from contracts.errors import VigilError

# the readers moved to contracts.io; re-exported here for existing callers
from contracts.io import (  # noqa: F401
    FORMAT_VERSION,
    MANIFEST,
    read_json,
    read_manifest,
    read_npz,
    sha256_file,
    verify_dataset,
)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover
        return True
    return True


class DatasetWriter:
    """Write a dataset atomically.

    Use as a context manager; :meth:`commit` writes the manifest and renames the
    directory into place. Leaving the block without committing (an exception)
    deletes the partial directory.

    Args:
        out: final dataset directory.
        force: replace an existing dataset at ``out``.
    """

    def __init__(self, out: str | Path, force: bool = False):
        self.out = Path(out).absolute()
        if self.out.exists() and not force and (not self.out.is_dir() or any(self.out.iterdir())):
            raise VigilError("already exists; pass --force to replace it", file=self.out)
        self.force = force
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self._clean_stale_partials()
        self.tmp = self.out.parent / f".{self.out.name}.partial-{os.getpid()}"
        if self.tmp.exists():
            shutil.rmtree(self.tmp)
        self.tmp.mkdir()
        self.committed = False

    def _clean_stale_partials(self) -> None:
        for p in self.out.parent.glob(f".{self.out.name}.partial-*"):
            try:
                pid = int(p.name.rsplit("-", 1)[1])
            except ValueError:
                continue
            if not _pid_alive(pid):
                shutil.rmtree(p, ignore_errors=True)

    def __enter__(self) -> DatasetWriter:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if not self.committed:
            self.abort()

    def path(self, rel: str) -> Path:
        """Absolute path of ``rel`` inside the partial dataset (parents created)."""
        p = self.tmp / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def write_bytes(self, rel: str, data: bytes) -> None:
        self.path(rel).write_bytes(data)

    def write_json(self, rel: str, obj: Any) -> None:
        self.path(rel).write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")

    def commit(self, manifest: dict[str, Any]) -> Path:
        """Hash every file, write ``manifest.json`` last, and move the dataset into place."""
        files = {}
        for p in sorted(self.tmp.rglob("*")):
            if p.is_file():
                files[p.relative_to(self.tmp).as_posix()] = sha256_file(p)
        doc = {"format_version": FORMAT_VERSION, **manifest, "files": files}
        mpath = self.tmp / MANIFEST
        with mpath.open("w") as f:
            f.write(json.dumps(doc, indent=2, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())
        old = None
        if self.out.exists():
            old = self.out.parent / f".{self.out.name}.old-{os.getpid()}"
            self.out.rename(old)
        self.tmp.rename(self.out)
        self.committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.out

    def abort(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


def software_versions() -> dict[str, str]:
    """Versions of the packages that shape a dataset's bytes."""
    from importlib import metadata

    out = {}
    for name in (
        "vigil",
        "numpy",
        "pybullet",
        "pyrender-maintained",
        "trimesh",
        "opencv-python-headless",
        "pyarrow",
    ):
        with contextlib.suppress(metadata.PackageNotFoundError):
            out[name] = metadata.version(name)
    import platform

    out["python"] = platform.python_version()
    return out
