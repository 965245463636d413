"""Interrupt requests (Ctrl-C, SIGTERM) that long loops check between their steps.

Python raises :class:`KeyboardInterrupt` in the main thread at the next bytecode after
the signal arrives. An exception raised inside a C callback or a finaliser, however, is
printed and dropped ("Exception ignored in …"), so an interrupt that lands there would be
lost and the work would run to its end. The ``vigil`` CLI's signal handlers therefore
also record the signal here (:func:`request`), and the long loops (the simulation's tick
loop) call :func:`check`, which raises it again.
"""

from __future__ import annotations

import signal

__all__ = ["check", "clear", "request", "requested"]

_requested: int | None = None


def request(signum: int) -> None:
    """Record that signal ``signum`` asked this process to stop."""
    global _requested
    _requested = int(signum)


def requested() -> int | None:
    """The signal that asked this process to stop, or None."""
    return _requested


def clear() -> None:
    """Forget a recorded request (tests; a process that handled it and goes on)."""
    global _requested
    _requested = None


def check() -> None:
    """Raise :class:`KeyboardInterrupt` if a stop was requested (cheap: one global read)."""
    if _requested is not None:
        name = signal.Signals(_requested).name
        raise KeyboardInterrupt(f"{name} received")
