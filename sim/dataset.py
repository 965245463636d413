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


def read_json(path: str | Path, root: str | Path | None = None) -> dict[str, Any]:
    """Read a JSON object file (of dataset ``root``: only a regular file inside it,
    :func:`contracts.safe_open.dataset_file`).

    Raises:
        VigilError: the file is missing, refused, not valid JSON, or not a JSON object.
    """
    from contracts.safe_open import read_dataset_text

    path = Path(path)
    try:
        doc = json.loads(read_dataset_text(path, root))
    except json.JSONDecodeError as exc:
        raise VigilError(f"invalid JSON ({exc.msg}, line {exc.lineno})", file=path) from None
    if not isinstance(doc, dict):
        raise VigilError("expected a JSON object", file=path)
    return doc


def read_npz(
    path: str | Path, members: tuple[str, ...], root: str | Path | None = None
) -> dict[str, np.ndarray]:
    """Read the arrays ``members`` of an ``.npz`` file (no pickles).

    A truncated or overwritten archive, a missing member, or a file that is not an
    ``.npz`` at all are reported, never raised as zip/zlib/numpy internals.

    Raises:
        VigilError: ``missing file`` or ``corrupt (...)`` naming the file.
    """
    from contracts.safe_open import open_dataset_file

    path = Path(path)
    try:
        obj = np.load(open_dataset_file(path, root), allow_pickle=False)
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
    if not os.path.lexists(m):
        raise VigilError("no manifest.json: not a complete vigil dataset", file=root)
    doc = read_json(m, root)
    if doc.get("format_version") != FORMAT_VERSION:
        raise VigilError(
            f"unsupported format {doc.get('format_version')!r} (expected {FORMAT_VERSION!r})",
            file=m,
            field="format_version",
        )
    return doc


def verify_dataset(dataset: str | Path) -> list[str]:
    """Check every file against the manifest; return the problems (empty if intact).

    Besides changed, missing and unlisted files it reports entries that must not be read:
    ``..`` or absolute paths, symbolic links out of the dataset, FIFOs and devices
    (:func:`contracts.safe_open.file_problem`); nothing of those is opened.
    """
    from contracts.safe_open import file_problem, open_dataset_file

    root = Path(dataset)
    doc = read_manifest(root)
    problems = []
    listed = doc.get("files", {})
    if not isinstance(listed, dict):
        raise VigilError("expected an object {path: sha256}", file=root / MANIFEST, field="files")
    for rel, digest in sorted(listed.items()):
        problem = file_problem(root, rel)
        if problem is not None:
            problems.append(f"{rel}: {problem}")
            continue
        h = hashlib.sha256()
        with open_dataset_file(root / rel, root) as f:
            for chunk in iter(lambda f=f: f.read(1 << 20), b""):
                h.update(chunk)
        if h.hexdigest() != digest:
            problems.append(f"{rel}: changed (sha256 mismatch)")
    for dirpath, dirnames, filenames in os.walk(root):  # never follows directory links
        for name in sorted(dirnames + filenames):
            p = Path(dirpath) / name
            rel = p.relative_to(root).as_posix()
            if rel == MANIFEST or rel in listed:
                continue
            if p.is_symlink() or not (p.is_dir() or p.is_file()):
                problem = file_problem(root, rel) or "not in the manifest"
                if not problem.endswith("(a directory)"):
                    problems.append(f"{rel}: {problem}")
            elif p.is_file():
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
