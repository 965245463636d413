"""Worker processes that do not outlive their parent.

``vigil bench --workers N`` (:mod:`bench.suite`) and ``vigil generate --workers N``
(:mod:`sim.camera_job`) run their work in spawned worker processes. If the parent is
killed with SIGKILL (an OOM kill, ``kill -9``, a scheduler pre-empting the job) nothing
tells those workers: a busy one goes on simulating or rendering for hours into a
directory nobody will commit, an idle one blocks on its task queue forever (its
siblings hold the queue's pipe open, so it never sees end-of-file).

:func:`die_with_parent` — run first in every worker, see :func:`process_pool` and
:func:`spawn_pool` — asks the Linux kernel to send the worker ``SIGTERM`` when its
parent dies (``prctl(PR_SET_PDEATHSIG)``, through :mod:`ctypes`), then checks that the
parent is still the one that started it (it may have died before the request took
effect, and then no signal would ever come). On other systems it does nothing.

Caveat from prctl(2): the signal follows the *thread* that created the worker. Both
pools are created, used and shut down by one thread of the parent, which outlives
them, so the signal comes only when the parent process dies.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import multiprocessing.pool
import os
import signal
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

__all__ = ["die_with_parent", "libc_prctl", "process_pool", "spawn_pool"]

#: ``<sys/prctl.h>``: set the parent-death signal of the calling process
PR_SET_PDEATHSIG = 1


def libc_prctl() -> Callable[..., int] | None:
    """libc's ``prctl(option, arg2, arg3, arg4, arg5)`` through :mod:`ctypes`; None off
    Linux or without the symbol."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):  # pragma: no cover - no libc symbol
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                      ctypes.c_ulong]  # fmt: skip
    prctl.restype = ctypes.c_int
    return prctl  # type: ignore[no-any-return]


def die_with_parent(parent_pid: int | None = None, sig: int = signal.SIGTERM) -> bool:
    """Make the calling process receive ``sig`` when its parent dies (Linux only).

    Args:
        parent_pid: the pid of the process that started this one; if the current parent
            is already someone else (the parent died first), exit at once.
        sig: the signal to receive (SIGTERM: the default action ends the process).

    Returns:
        True if the kernel will send the signal, False where this is not supported.
    """
    prctl = libc_prctl()
    if prctl is None:
        return False
    if prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) != 0:  # pragma: no cover
        return False
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(128 + int(sig))  # orphaned before the request took effect
    return True


def _init(
    parent_pid: int, initializer: Callable[..., Any] | None, initargs: tuple[Any, ...]
) -> None:
    die_with_parent(parent_pid)
    if initializer is not None:
        initializer(*initargs)


def process_pool(
    workers: int,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> ProcessPoolExecutor:
    """A ``spawn`` :class:`~concurrent.futures.ProcessPoolExecutor` whose workers die with
    this process (then run ``initializer(*initargs)``, as the executor's own would)."""
    return ProcessPoolExecutor(
        workers,
        mp_context=mp.get_context("spawn"),
        initializer=_init,
        initargs=(os.getpid(), initializer, tuple(initargs)),
    )


def spawn_pool(
    workers: int,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple[Any, ...] = (),
) -> multiprocessing.pool.Pool:
    """A ``spawn`` :class:`multiprocessing.pool.Pool` whose workers die with this process."""
    return mp.get_context("spawn").Pool(
        workers, initializer=_init, initargs=(os.getpid(), initializer, tuple(initargs))
    )
