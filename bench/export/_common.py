"""Shared pieces of ``vigil export``: staging, camera lookup, sequence names, frame links.

An export is written into a hidden sibling ``.OUT.partial-<pid>`` of ``--out`` and
renamed into place only when every file is written, so a failed or interrupted export
leaves nothing that looks complete. Every export holds ``OUT/export.json`` (format,
dataset, the dataset manifest's sha256, what was written); ``--force`` replaces only
an empty directory or a previous export (a directory with ``export.json``).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import shutil
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from contracts import paths
from contracts.errors import VigilError
from contracts.outputs import OutputLock, check_output, clean_stale_siblings, rename_noreplace
from contracts.safe_open import file_problem

EXPORT_MARKER = "export.json"


def sequence_name(manifest: dict[str, Any], sensor: str | None = None) -> str:
    """``<scenario>-seed<seed>[-<sensor>]`` with every character outside
    ``[A-Za-z0-9._-]`` replaced by ``_`` (safe in file names and TrackEval seqmaps)."""
    name = f"{manifest.get('scenario', 'dataset')}-seed{manifest.get('seed', 0)}"
    if sensor:
        name += f"-{sensor}"
    return re.sub(r"[^A-Za-z0-9._-]", "_", name)


def cameras_of(manifest: dict[str, Any]) -> list[dict[str, Any]]:
    """The camera sensor entries of a manifest (name, width, height, fps, frames)."""
    return [s for s in manifest.get("sensors", []) if s.get("type") == "camera"]


def lasers_of(manifest: dict[str, Any]) -> list[dict[str, Any]]:
    """The laser sensor entries of a manifest (name, meta, scans)."""
    return [s for s in manifest.get("sensors", []) if s.get("type") == "laser"]


def select_cameras(
    manifest: dict[str, Any], wanted: Sequence[str] | None, dataset: Path
) -> list[dict[str, Any]]:
    """The camera entries named in ``wanted`` (all when empty), in manifest order.

    Raises:
        VigilError: an unknown camera name, or a dataset without cameras.
    """
    cams = cameras_of(manifest)
    names = [c["name"] for c in cams]
    if not cams:
        raise VigilError("the dataset has no cameras", file=dataset / "manifest.json")
    for w in wanted or ():
        if w not in names:
            raise VigilError(
                f"unknown camera {w!r} (the dataset has: {', '.join(names)})", field="--camera"
            )
    return [c for c in cams if not wanted or c["name"] in wanted]


def check_out(out: Path, dataset: Path, force: bool) -> None:
    """Refuse an ``--out`` that would change the dataset or replace something else.

    Raises:
        VigilError: ``out`` is inside the dataset or contains it, is a file, or is a
            non-empty directory that is not a previous export (or is one, without
            ``force``).
    """
    o, d = out.absolute().resolve(), dataset.absolute().resolve()
    if o == d or d in o.parents or o in d.parents:
        raise VigilError("must not be the dataset, inside it or contain it", field="--out")
    if out.exists() and not out.is_dir():
        raise VigilError("exists and is not a directory", file=out)
    if out.is_dir() and any(out.iterdir()):
        if not (out / EXPORT_MARKER).is_file():
            raise VigilError("exists, is not empty and is not a vigil export", file=out)
        if not force:
            raise VigilError("already exists; pass --force to replace it", file=out)
    else:  # the checks every --out gets: '..', a dangling link, a file on the way, unwritable
        check_output(out, "run")


@contextlib.contextmanager
def staged(out: Path, recheck: Callable[[], None] | None = None) -> Iterator[Path]:
    """Yield a fresh hidden sibling directory of ``out``; on success move it to ``out``
    (replacing an existing ``out``, already vetted by :func:`check_out`), on any error
    or interruption delete it.

    The whole write holds :class:`contracts.outputs.OutputLock` on ``out``, so a second
    export into the same ``out`` fails at once; ``recheck`` (:func:`check_out` again) runs
    under the lock just before the rename, and a new ``out`` is moved into place with
    :func:`contracts.outputs.rename_noreplace`, so two exports never both "succeed"."""
    out = out.absolute()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise VigilError(f"cannot create ({exc.strerror})", file=out.parent) from None
    with OutputLock(out):
        clean_stale_siblings(out)
        tmp = out.parent / f".{out.name}.partial-{os.getpid()}"
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            tmp.mkdir()
        except OSError as exc:
            raise VigilError(f"cannot write here ({exc.strerror})", file=out.parent) from None
        try:
            yield tmp
            if recheck is not None:
                recheck()
            if not os.path.lexists(out):
                rename_noreplace(tmp, out)
                return
            old = out.parent / f".{out.name}.old-{os.getpid()}"
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old, ignore_errors=True)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def read_objects(dataset: Path) -> dict[int, dict[str, Any]]:
    """``truth/objects.json`` as id → object (type, appearance, luggage kind and size)."""
    from contracts.io import read_json

    doc = read_json(dataset / paths.OBJECTS, dataset)
    return {int(o["id"]): o for o in doc.get("objects", []) if isinstance(o, dict) and "id" in o}


def write_json(path: Path, doc: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")


class FrameLinker:
    """Place dataset frames into an export: hard links while the file system allows
    them (same device, links permitted), otherwise copies from the first failure on.

    Attributes:
        linked, copied: how many files were hard-linked / copied.
        reason: why copying was needed (``None`` while every file is linked).
    """

    def __init__(self, dataset: Path) -> None:
        self.dataset = dataset
        self.linked = 0
        self.copied = 0
        self.reason: str | None = None

    def place(self, src: Path, dst: Path) -> None:
        """Link (or copy) ``src`` to ``dst`` (parent directory must exist).

        Raises:
            VigilError: ``src`` is missing or cannot be read, or is not a regular file
                inside the dataset (:func:`contracts.safe_open.file_problem`).
        """
        problem = file_problem(self.dataset, os.path.relpath(src, self.dataset))
        if problem is not None:
            raise VigilError(
                "missing frame file" if problem == "missing" else f"refused: {problem}", file=src
            )
        if self.reason is None:
            try:
                os.link(src, dst)
                self.linked += 1
                return
            except FileNotFoundError:
                raise VigilError("missing frame file", file=src) from None
            except OSError as exc:
                if exc.errno not in (errno.EXDEV, errno.EPERM, errno.EMLINK, errno.ENOTSUP):
                    raise VigilError(f"cannot link ({exc.strerror})", file=src) from None
                self.reason = os.strerror(exc.errno or 0)
        try:
            shutil.copyfile(src, dst)
        except FileNotFoundError:
            raise VigilError("missing frame file", file=src) from None
        except OSError as exc:
            raise VigilError(f"cannot copy ({exc.strerror})", file=src) from None
        self.copied += 1

    def summary(self) -> dict[str, Any]:
        """``{"mode": "hard links"|"copies"|"hard links + copies", "linked", "copied",
        "reason"}`` for ``export.json`` and the command's output."""
        if self.copied == 0:
            mode = "hard links"
        elif self.linked == 0:
            mode = "copies"
        else:
            mode = "hard links + copies"
        return {"mode": mode, "linked": self.linked, "copied": self.copied, "reason": self.reason}
