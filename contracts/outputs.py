"""Output paths: checked before any work, replaced only when they are vigil's, created
exclusively.

Every command that writes (``generate --out``, ``run --out``, ``bench --out``,
``view --rrd``, and new commands' ``--out``) calls :func:`check_output` first, so that an
unusable target fails at once with one line (exit status 2) instead of after the work:

* a path ending in ``.`` or ``..`` (``x/../..``), or a dangling symbolic link;
* a parent that is a file, or a nearest existing ancestor where a file cannot be created
  (read-only directory or mount: probed by creating and removing a hidden file);
* an existing target of the wrong kind: a file where a directory goes, a directory where a
  file goes, a non-empty directory without ``--force``, and — even with ``--force`` — a
  directory that is not a vigil one. A vigil directory is recognised by its marker:
  ``manifest.json`` (dataset), ``run.json`` or ``.vigil-run`` (run, complete or being
  written), ``bench.json`` or ``results.json`` (bench; an existing bench directory is
  resumed, not replaced).

:class:`OutputLock` makes creation exclusive (an ``fcntl`` lock on ``.NAME.lock`` beside
the target, held for the whole write), and :func:`rename_noreplace` moves a finished
partial directory into place only if nothing appeared there meanwhile (Linux
``renameat2(RENAME_NOREPLACE)``), so two writers never both "succeed".
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from contracts import paths
from contracts.errors import VigilError

__all__ = [
    "MARKERS",
    "OutputLock",
    "check_output",
    "clean_stale_siblings",
    "is_vigil_dir",
    "rename_noreplace",
]

#: the files that mark a directory as vigil's, per kind of output directory
MARKERS: dict[str, tuple[str, ...]] = {
    "dataset": (paths.MANIFEST,),
    "run": (paths.RUN, paths.RUN_MARKER),
    "bench": ("bench.json", "results.json"),
}


def is_vigil_dir(path: Path, kind: str) -> bool:
    """True if directory ``path`` holds one of the marker files of ``kind``. A bench
    directory is also recognised by its ``cells/`` (an interrupted older bench) or by its
    dataset cache ``datasets/`` alone (a cache seeded or shared, e.g. as a symbolic link,
    before the first bench runs in it)."""
    if kind == "bench" and any((path / d).is_dir() for d in ("cells", "datasets")):
        return True
    return any((path / m).is_file() for m in MARKERS[kind])


def _nearest_existing(path: Path) -> Path:
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _probe_writable(directory: Path, target: Path) -> None:
    """Create and remove a hidden file in ``directory`` (read-only mounts, permissions)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".vigil-probe-", dir=directory)
    except OSError as exc:
        raise VigilError(
            f"cannot write in {directory} ({exc.strerror or exc})", file=target
        ) from None
    os.close(fd)
    os.unlink(name)


def _check_existing_dir(p: Path, kind: str, force: bool) -> None:
    if not p.is_dir():
        raise VigilError(f"exists and is not a directory; refusing to replace it ({kind})", file=p)
    if not any(p.iterdir()):
        return
    marked = is_vigil_dir(p, kind)
    if kind == "bench":
        if not marked:
            raise VigilError(
                "exists and is not a vigil bench directory (no bench.json or results.json)",
                file=p,
            )
        return
    if not force:
        raise VigilError("already exists; use --force to replace it", file=p)
    if not marked:
        raise VigilError(
            f"refusing to replace a directory that is not a vigil {kind} "
            f"(no {' or '.join(MARKERS[kind])})",
            file=p,
        )


def check_output(
    path: str | Path,
    kind: str,
    force: bool = False,
    accept_file: Callable[[Path], bool] | None = None,
) -> Path:
    """Check that ``path`` can be written as a ``kind`` output before any work starts.

    Args:
        path: the user's ``--out`` / ``--rrd``.
        kind: ``"dataset"``, ``"run"``, ``"bench"`` (directories) or ``"file"``.
        force: replace an existing vigil directory of that kind.
        accept_file: for ``"file"``: returns True if an existing file may be overwritten
            (e.g. it is a recording); None = never overwrite an existing file.

    Returns:
        The absolute target path (a symbolic link to an existing target is resolved).

    Raises:
        VigilError: one line naming the path and the problem (exit status 2).
    """
    raw = Path(path)
    if raw.name in ("", ".", ".."):
        raise VigilError("not a usable output path (it ends in '.' or '..')", file=path)
    if raw.is_symlink():
        if not raw.exists():
            raise VigilError("is a dangling symbolic link", file=path)
        raw = raw.resolve()
    p = Path(os.path.realpath(raw.parent)) / raw.name
    anc = _nearest_existing(p.parent)
    if not anc.is_dir():
        raise VigilError(f"cannot be created: {anc} is not a directory", file=path)
    if kind == "file":
        if p.is_dir():
            raise VigilError("is a directory (expected a file name)", file=path)
        if not p.parent.is_dir():
            raise VigilError(f"the directory {p.parent} does not exist", file=path)
        if p.exists():
            if not p.is_file():
                raise VigilError("exists and is not a regular file", file=path)
            if accept_file is None or not accept_file(p):
                raise VigilError("exists and is not a file vigil wrote; remove it first", file=path)
    elif p.exists():
        _check_existing_dir(p, kind, force)
    _probe_writable(p if kind == "bench" and p.is_dir() else anc, Path(path))
    return p


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - another user's live process
        return True
    return True


def clean_stale_siblings(target: Path, tags: tuple[str, ...] = ("partial", "old")) -> None:
    """Remove ``.NAME.<tag>-<pid>`` siblings of ``target`` whose process is dead (left by
    SIGKILL or a power cut; SIGTERM and Ctrl-C clean up themselves)."""
    for tag in tags:
        for p in target.parent.glob(f".{target.name}.{tag}-*"):
            try:
                pid = int(p.name.rsplit("-", 1)[1])
            except ValueError:
                continue
            if pid != os.getpid() and not _pid_alive(pid):
                if p.is_dir() and not p.is_symlink():
                    shutil.rmtree(p, ignore_errors=True)
                else:
                    p.unlink(missing_ok=True)


class OutputLock:
    """An exclusive ``fcntl.flock`` on ``.NAME.lock`` beside ``target`` (parent created).

    Held from before the existence check until the final rename; a second writer of the
    same target fails at once. The lock file is removed on release.

    Raises:
        VigilError: another process holds the lock (its pid is named).
    """

    def __init__(self, target: Path):
        self.target = Path(target)
        self.path = self.target.parent / f".{self.target.name}.lock"
        self.fd: int | None = None
        self.target.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise VigilError(
                    f"another vigil process (pid {holder}) is writing it right now", file=target
                ) from None
            try:  # the file we locked may have been unlinked by a releasing holder: retry
                same = os.fstat(fd).st_ino == os.stat(self.path, follow_symlinks=False).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd

    def release(self) -> None:
        """Remove the lock file and release the lock (idempotent)."""
        if self.fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        os.close(self.fd)
        self.fd = None

    def __enter__(self) -> OutputLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


_RENAME_NOREPLACE = 1
_AT_FDCWD = -100


def _renameat2() -> Callable[..., int] | None:
    name = ctypes.util.find_library("c")
    try:
        fn = ctypes.CDLL(name, use_errno=True).renameat2
    except (OSError, AttributeError):  # pragma: no cover - old glibc / not Linux
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn  # type: ignore[no-any-return]


def rename_noreplace(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst`` only if ``dst`` does not exist (atomically where the
    kernel and file system support ``RENAME_NOREPLACE``, else check then rename).

    Raises:
        VigilError: ``dst`` appeared meanwhile.
    """
    fn = _renameat2()
    if fn is not None:
        rc = fn(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), _RENAME_NOREPLACE)
        if rc == 0:
            return
        err = ctypes.get_errno()
        if err == errno.EEXIST:
            raise VigilError("appeared while this was being written; left alone", file=dst)
        if err not in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            raise OSError(err, os.strerror(err), str(dst))
    if os.path.lexists(dst):
        raise VigilError("appeared while this was being written; left alone", file=dst)
    os.rename(src, dst)
