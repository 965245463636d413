"""Opening dataset files safely: only regular files inside the dataset.

A dataset is a directory a user may have received from anywhere. Its readers must never
follow a symbolic link out of it (a frame linked to ``/etc/passwd`` would be embedded in a
recording), read a device (``/dev/zero`` is endless), block on a FIFO, or accept a manifest
entry such as ``../../etc/passwd``. Every dataset reader goes through :func:`dataset_file`
(the check) or :func:`read_dataset_bytes` / :func:`open_dataset_file` (check + open):

* the relative part must not be absolute and must not contain ``..``;
* the real path (all symbolic links resolved) must lie inside the dataset's real path
  (links that stay inside are allowed);
* ``stat`` (which never blocks) must say *regular file* before anything is opened; the
  file is then opened with ``O_NONBLOCK`` and checked again with ``fstat`` (the same inode:
  no swap between the check and the open).

Each refusal is a :class:`~contracts.errors.VigilError` naming the file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path, PurePosixPath
from typing import BinaryIO

from contracts import paths
from contracts.errors import VigilError

__all__ = [
    "check_listed_files",
    "dataset_file",
    "file_problem",
    "open_dataset_file",
    "read_dataset_bytes",
    "read_dataset_text",
]

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def file_problem(root: str | Path, rel: str | Path) -> str | None:
    """Why ``root/rel`` must not be read, or None if it is a regular file inside ``root``.

    Returns one of: ``"unsafe path (absolute or '..')"``, ``"missing"``, ``"symbolic link
    out of the dataset (→ TARGET)"``, ``"not a regular file (a FIFO)"`` (device, socket,
    directory, ...).
    """
    return _problem_and_real(root, rel)[0]


def _problem_and_real(root: str | Path, rel: str | Path) -> tuple[str | None, str]:
    """:func:`file_problem` and the real path of ``root/rel`` (``""`` when the path is
    refused before it is resolved)."""
    rel_s = os.fspath(rel)
    parts = PurePosixPath(rel_s.replace(os.sep, "/")).parts
    if not parts or os.path.isabs(rel_s) or ".." in parts:
        return "unsafe path (absolute or '..')", ""
    root_real = os.path.realpath(root)
    path = os.path.join(root, rel_s)
    if not os.path.lexists(path):
        return "missing", ""
    real = os.path.realpath(path)
    if os.path.commonpath([root_real, real]) != root_real:
        return f"symbolic link out of the dataset (→ {real})", real
    try:
        st = os.stat(real)
    except OSError:
        return "missing (dangling symbolic link)", real
    if not stat.S_ISREG(st.st_mode):
        return f"not a regular file ({_kind(st.st_mode)})", real
    return None, real


def _split(path: str | Path, root: str | Path | None) -> tuple[Path, str]:
    """(root, path relative to it); ``path`` is ``root / rel`` (``..`` survives and is refused)."""
    if root is None:
        return Path(path).parent, Path(path).name
    return Path(root), os.path.relpath(os.path.abspath(path), os.path.abspath(root))


def dataset_file(path: str | Path, root: str | Path | None = None) -> Path:
    """Check that ``path`` (``root / rel``, a file of dataset ``root``) is a regular file
    inside ``root`` and return its real path. ``root`` None = the file's own
    directory (still refuses devices, FIFOs and dangling links).

    Raises:
        VigilError: ``missing file``, ``unsafe path``, ``symbolic link out of the dataset``
            or ``not a regular file (...)``, naming ``path``.
    """
    base, rel = _split(path, root)
    problem, real = _problem_and_real(base, rel)
    shown = Path(base) / rel
    if problem == "missing":
        raise VigilError("missing file", file=shown)
    if problem is not None:
        raise VigilError(f"refused: {problem}", file=shown)
    return Path(real)  # resolved once, by the check


def open_dataset_file(path: str | Path, root: str | Path | None = None) -> BinaryIO:
    """:func:`dataset_file`, then open for reading (``O_NONBLOCK``; re-checked by ``fstat``)."""
    real = dataset_file(path, root)
    before = os.stat(real)
    fd = os.open(real, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or (st.st_ino, st.st_dev) != (before.st_ino, before.st_dev):
        os.close(fd)
        raise VigilError("refused: changed while being opened", file=path)
    os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


def read_dataset_bytes(path: str | Path, root: str | Path | None = None) -> bytes:
    """All bytes of a dataset file (see :func:`open_dataset_file`)."""
    with open_dataset_file(path, root) as f:
        return f.read()


def read_dataset_text(path: str | Path, root: str | Path | None = None) -> str:
    """A dataset file decoded as UTF-8.

    Raises:
        VigilError: as :func:`dataset_file`, or ``not UTF-8 text``.
    """
    data = read_dataset_bytes(path, root)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise VigilError(f"not UTF-8 text (offset {exc.start})", file=path) from None


def check_listed_files(root: str | Path, files: object) -> None:
    """Refuse a dataset any of whose manifest entries (``files``: {relative path: sha256})
    is unsafe: ``..``/absolute, a link out of it, a FIFO, a device (``stat`` only; a missing
    file is left to the reader that needs it).

    Raises:
        VigilError: naming the first such file.
    """
    if not isinstance(files, dict):
        raise VigilError("expected an object {path: sha256}", file=Path(root) / paths.MANIFEST,
                         field="files")  # fmt: skip
    for rel in sorted(map(str, files)):
        problem = file_problem(root, rel)
        if problem is not None and not problem.startswith("missing"):
            raise VigilError(f"refused: {problem}", file=Path(root) / rel)
