"""Dataset directories: atomic, exclusive writing with checksums.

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
import functools
import json
import os
import shutil
from pathlib import Path
from typing import Any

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


class DatasetWriter:
    """Write a dataset atomically and exclusively.

    Use as a context manager; :meth:`commit` writes the manifest and renames the
    directory into place. Leaving the block without committing (an exception, Ctrl-C,
    SIGTERM) deletes the partial directory. The target is checked before anything is
    written (:func:`contracts.outputs.check_output`), locked for the whole write
    (:class:`contracts.outputs.OutputLock`: a second writer fails at once), and the final
    rename never replaces a directory that appeared meanwhile.

    Args:
        out: final dataset directory.
        force: replace an existing *dataset* at ``out`` (never another directory or a file).
    """

    def __init__(self, out: str | Path, force: bool = False):
        from contracts.outputs import OutputLock, check_output, clean_stale_siblings

        self.out = check_output(out, "dataset", force=force)
        self.force = force
        self.committed = False
        self._lock = OutputLock(self.out)
        try:
            check_output(self.out, "dataset", force=force)  # again, now that we hold the lock
            clean_stale_siblings(self.out)
            self.tmp = self.out.parent / f".{self.out.name}.partial-{os.getpid()}"
            if self.tmp.exists():
                shutil.rmtree(self.tmp)
            self.tmp.mkdir()
        except BaseException:
            self._lock.release()
            raise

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
        from contracts.outputs import check_output, rename_noreplace

        old = None
        if self.out.exists():  # --force over a dataset (checked again: it may have changed)
            check_output(self.out, "dataset", force=self.force)
            old = self.out.parent / f".{self.out.name}.old-{os.getpid()}"
            self.out.rename(old)
        try:
            rename_noreplace(self.tmp, self.out)
        except BaseException:
            if old is not None and not os.path.lexists(self.out):
                old.rename(self.out)  # put the previous dataset back
            raise
        self.committed = True
        self._lock.release()
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.out

    def abort(self) -> None:
        """Delete the partial directory and release the lock."""
        shutil.rmtree(self.tmp, ignore_errors=True)
        self._lock.release()


@functools.cache
def _versions() -> tuple[tuple[str, str], ...]:
    return tuple(_read_versions().items())


def software_versions() -> dict[str, str]:
    """Versions of the packages that shape a dataset's bytes (read once per process:
    the package metadata lookups cost ~70 ms per dataset otherwise)."""
    return dict(_versions())


def _read_versions() -> dict[str, str]:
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
