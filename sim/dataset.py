"""Dataset directories: atomic writing with checksums, reading and verification.

Layout (see DESIGN.md)::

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
import hashlib
import json
import os
import shutil
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from contracts.errors import VigilError

FORMAT_VERSION = "vigil-dataset/1"
MANIFEST = "manifest.json"


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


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


def read_json(path: str | Path) -> dict[str, Any]:
    """Read a JSON object file.

    Raises:
        VigilError: the file is missing, is not valid JSON, or is not a JSON object.
    """
    path = Path(path)
    if not path.is_file():
        raise VigilError("missing file", file=path)
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise VigilError(f"invalid JSON ({exc.msg}, line {exc.lineno})", file=path) from None
    if not isinstance(doc, dict):
        raise VigilError("expected a JSON object", file=path)
    return doc


def read_npz(path: str | Path, members: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Read the arrays ``members`` of an ``.npz`` file (no pickles).

    A truncated or overwritten archive, a missing member, or a file that is not an
    ``.npz`` at all are reported, never raised as zip/zlib/numpy internals.

    Raises:
        VigilError: ``missing file`` or ``corrupt (...)`` naming the file.
    """
    path = Path(path)
    if not path.is_file():
        raise VigilError("missing file", file=path)
    try:
        obj = np.load(path, allow_pickle=False)
        if not isinstance(obj, np.lib.npyio.NpzFile):
            raise ValueError("not an .npz archive")
        with obj as z:
            absent = [m for m in members if m not in z.files]
            if absent:
                raise ValueError(f"no array {absent[0]!r}")
            return {m: np.asarray(z[m]) for m in members}
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise VigilError(f"corrupt ({detail[:120]})", file=path) from None


def read_manifest(dataset: str | Path) -> dict[str, Any]:
    """Read and check a dataset's manifest.

    Raises:
        VigilError: if the directory is not a complete vigil dataset.
    """
    root = Path(dataset)
    m = root / MANIFEST
    if not root.is_dir():
        raise VigilError("not a directory", file=root)
    if not m.is_file():
        raise VigilError("no manifest.json: not a complete vigil dataset", file=root)
    doc = read_json(m)
    if doc.get("format_version") != FORMAT_VERSION:
        raise VigilError(
            f"unsupported format {doc.get('format_version')!r} (expected {FORMAT_VERSION!r})",
            file=m,
            field="format_version",
        )
    return doc


def verify_dataset(dataset: str | Path) -> list[str]:
    """Check every file against the manifest; return the problems (empty if intact)."""
    root = Path(dataset)
    doc = read_manifest(root)
    problems = []
    listed = doc.get("files", {})
    for rel, digest in sorted(listed.items()):
        p = root / rel
        if not p.is_file():
            problems.append(f"{rel}: missing")
        elif sha256_file(p) != digest:
            problems.append(f"{rel}: changed (sha256 mismatch)")
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if p.is_file() and rel != MANIFEST and rel not in listed:
            problems.append(f"{rel}: not in the manifest")
    return problems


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
