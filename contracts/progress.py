"""Progress reports of long loops, on stderr only (never stdout, never a dataset file).

Library code reports progress unconditionally and cheaply::

    from contracts import progress

    with progress.group("generate pets-s1"):            # a prefix for the tasks inside
        with progress.task("render cam3", total=3001, unit="frame") as p:
            for ...:
                p.advance(1)

Nothing is shown until a program calls :func:`configure` (the ``vigil`` CLI does): a
library user, a test or a worker process sees no output. Modes:

* ``auto`` — a rich bar per task (count, percentage, rate, ETA) when stderr is a
  terminal, otherwise ``plain``;
* ``plain`` — one line per task and period, plus a final line, e.g.
  ``generate pets-s1: render cam3 750/3001 frames (25 %) 36.2 frames/s ETA 62 s``;
* ``quiet`` (and ``off``, the unconfigured state) — nothing.

Plain lines come at most every ``period`` seconds (:data:`DEFAULT_PERIOD_S`, or the
``VIGIL_PROGRESS_PERIOD`` environment variable) *and* at most every 10 % of a task's
total, whichever is rarer; a task that lasted at least ``min(2 s, period)`` (or already
printed a line) ends with a final ``done`` line. A task left by an exception prints no
final line (the error line says what happened). ``VIGIL_PROGRESS=auto|plain|quiet``
overrides the mode given to :func:`configure` (``quiet`` from ``--quiet`` always wins).

Rates are means since a task's first count (a start-up such as spawning renderers does
not drag them); the ETA is the rest of the total at that rate.

Worker processes start unconfigured, hence silent. Either the parent counts their results
as they come back (the render workers of ``generate``), or a process pool's workers call
:func:`forward_to` with the queue of the parent's :func:`relay`, and the parent shows
their tasks as its own (``bench --workers N``). Ray tasks stay silent.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import Any, TextIO, TypeVar

from contracts.errors import VigilError

__all__ = [
    "DEFAULT_PERIOD_S",
    "MODES",
    "Task",
    "close_all",
    "configure",
    "format_eta",
    "forward_to",
    "group",
    "iterate",
    "mode",
    "relay",
    "task",
]

#: seconds between two plain lines of one task (at least)
DEFAULT_PERIOD_S = 5.0
#: fraction of a task's total between two plain lines (at least)
STEP_FRACTION = 0.1
#: a task shorter than this (s; or than the period, if smaller) prints no final line
FINAL_LINE_MIN_S = 2.0
MODES = ("auto", "plain", "quiet", "off")

_T = TypeVar("_T")
_lock = threading.RLock()
_mode = "off"  # effective: "rich", "plain", "off" or "forward" (a worker, see relay)
_period = DEFAULT_PERIOD_S
_stream: TextIO | None = None  # None: sys.stderr at the time of writing
_groups: list[str] = []
_open: list[Task] = []
_rich: Any = None  # the shared rich.progress.Progress while a task is open
_forward: Any = None  # in a worker: the queue of the parent's relay (mode "forward")
_ids = itertools.count()
#: a forwarding worker sends a task's count at most this often (s)
FORWARD_INTERVAL_S = 0.25


def _env_period() -> float:
    raw = os.environ.get("VIGIL_PROGRESS_PERIOD")
    if raw is None or not raw.strip():
        return DEFAULT_PERIOD_S
    try:
        value = float(raw)
    except ValueError:
        value = -1.0
    if not 0.0 <= value < 1e6:
        raise VigilError(
            f"{raw!r} is not a number of seconds (0 or more)", field="VIGIL_PROGRESS_PERIOD"
        )
    return value


def configure(
    mode: str = "auto", *, stream: TextIO | None = None, period: float | None = None
) -> str:
    """Switch progress output on (``auto``, ``plain``) or off (``quiet``, ``off``).

    Args:
        mode: one of :data:`MODES`; ``VIGIL_PROGRESS`` overrides it unless it is
            ``quiet``.
        stream: where to write (default: ``sys.stderr`` at the time of each write).
        period: seconds between plain lines (default: ``VIGIL_PROGRESS_PERIOD`` or
            :data:`DEFAULT_PERIOD_S`).

    Returns:
        The effective mode: ``"rich"``, ``"plain"`` or ``"off"``.

    Raises:
        VigilError: an unknown mode, or a bad ``VIGIL_PROGRESS``/``VIGIL_PROGRESS_PERIOD``.
    """
    global _mode, _period, _stream
    env = os.environ.get("VIGIL_PROGRESS", "").strip()
    if env and env not in MODES:
        raise VigilError(f"{env!r} is not one of {', '.join(MODES)}", field="VIGIL_PROGRESS")
    if mode not in MODES:
        raise VigilError(f"{mode!r} is not one of {', '.join(MODES)}", field="progress mode")
    if env and mode != "quiet":
        mode = env
    with _lock:
        _period = _env_period() if period is None else max(0.0, float(period))
        _stream = stream
        if mode in ("quiet", "off"):
            _mode = "off"
        elif mode == "plain":
            _mode = "plain"
        else:
            out = stream or sys.stderr
            tty = bool(getattr(out, "isatty", lambda: False)())
            _mode = "rich" if tty and os.environ.get("TERM") != "dumb" else "plain"
    return _mode


def mode() -> str:
    """The effective mode: ``"rich"``, ``"plain"`` or ``"off"``."""
    return _mode


def _plural(unit: str) -> str:
    return unit if not unit or unit.endswith("s") else unit + "s"


def format_eta(seconds: float) -> str:
    """``"62 s"``, ``"4 min 12 s"``, ``"2 h 05 min"`` (rounded to whole seconds)."""
    s = max(0, round(seconds))
    if s < 100:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class Task:
    """One counted loop (see :func:`task`): ``completed`` of ``total`` ``unit``s.

    Thread-safe; :meth:`advance` costs a clock read when progress is off.
    """

    def __init__(self, label: str, total: float | None, unit: str, prefix: str) -> None:
        self.label = label
        self.total = total
        self.unit = unit
        self.prefix = prefix
        self.completed = 0.0
        self.note = ""
        self.t0 = time.monotonic()
        #: the first count update (time, count after it): the rate is measured from it
        self._first: tuple[float, float] | None = None
        self._last_t = self.t0
        self._last_done = 0.0
        self._lines = 0
        self._rich_id: Any = None
        self._closed = False
        self._key = (os.getpid(), next(_ids))
        #: opened inside another task's work (its rich bar is dropped when it ends)
        self.inner = False

    # -- counting ---------------------------------------------------------------------
    def advance(self, n: float = 1, note: str | None = None) -> None:
        """Count ``n`` more units done (``note``: a short status shown after the count)."""
        self.update(completed=self.completed + n, note=note)

    def update(
        self,
        completed: float | None = None,
        total: float | None = None,
        note: str | None = None,
    ) -> None:
        """Set the count, the total or the note."""
        with _lock:
            if completed is not None:
                self.completed = completed
                if self._first is None:
                    self._first = (time.monotonic(), completed)
            if total is not None:
                self.total = total
            if note is not None:
                self.note = note
            if _mode == "off" or self._closed:
                return
            if _mode == "forward":
                now = time.monotonic()
                if now - self._last_t >= FORWARD_INTERVAL_S:
                    self._last_t = now
                    self._send("update")
            elif _mode == "rich":
                _rich_update(self)
            elif self._due(time.monotonic()):
                self._write(self.line())

    def _due(self, now: float) -> bool:
        if now - self._last_t < _period:
            return False
        if self.total:
            if self.completed >= self.total:
                return False  # the final line follows
            return self.completed - self._last_done >= STEP_FRACTION * self.total
        return True

    # -- text -------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The label with the group prefix (``"generate pets-s1: render cam3"``)."""
        return f"{self.prefix}: {self.label}" if self.prefix else self.label

    def rate(self, now: float | None = None) -> float:
        """Mean units per second since the first count update (so that a start-up, such
        as spawning renderers, does not drag it); before a second update, since the start
        of the task; 0 if no time has passed."""
        now = time.monotonic() if now is None else now
        if self._first is not None:
            t1, c1 = self._first
            if now > t1 and self.completed != c1:
                return (self.completed - c1) / (now - t1)
        return self.completed / (now - self.t0) if now > self.t0 else 0.0

    def line(self, now: float | None = None) -> str:
        """The plain progress line of the current state."""
        now = time.monotonic() if now is None else now
        units = _plural(self.unit)
        done = _num(self.completed)
        parts = [self.name]
        if self.total:
            pct = 100.0 * self.completed / self.total
            parts.append(f"{done}/{_num(self.total)} {units} ({pct:.0f} %)")
        else:
            parts.append(f"{done} {units}")
        if self.note:
            parts.append(f"[{self.note}]")
        rate = self.rate(now)
        if rate > 0:
            parts.append(f"{_rate(rate)} {units}/s")
            if self.total and self.completed < self.total:
                parts.append(f"ETA {format_eta((self.total - self.completed) / rate)}")
        return " ".join(parts)

    def final_line(self, now: float | None = None) -> str:
        """The plain ``done`` line (count, seconds, mean rate)."""
        now = time.monotonic() if now is None else now
        units = _plural(self.unit)
        text = f"{self.name} done: {_num(self.completed)} {units} in {now - self.t0:.1f} s"
        if self.completed and now > self.t0:  # the mean over the whole task, as "in T s"
            text += f" ({_rate(self.completed / (now - self.t0))} {units}/s)"
        return text + (f" [{self.note}]" if self.note else "")

    def _write(self, text: str) -> None:
        out = _stream or sys.stderr
        try:
            out.write(text + "\n")
            out.flush()
        except (OSError, ValueError):  # a closed or broken stderr must not end the work
            pass
        self._lines += 1
        self._last_t = time.monotonic()
        self._last_done = self.completed

    def _send(self, kind: str, ok: bool = True) -> None:
        """Forwarding worker: one message to the parent's :func:`relay`."""
        msg = (kind, self._key, self.label, self.prefix, self.completed, self.total,
               self.unit, self.note, ok)  # fmt: skip
        with contextlib.suppress(OSError, ValueError, AttributeError):  # parent gone: work on
            _forward.put(msg)

    # -- lifetime ---------------------------------------------------------------------
    def close(self, ok: bool = True) -> None:
        """End the task: a final plain line if it was long (and ``ok``); idempotent."""
        with _lock:
            if self._closed:
                return
            self._closed = True
            if self in _open:
                _open.remove(self)
            if _mode == "forward":
                self._send("close", ok)
            elif _mode == "plain" and ok:
                now = time.monotonic()
                if self._lines or now - self.t0 >= min(FINAL_LINE_MIN_S, _period):
                    self._write(self.final_line(now))
            elif _mode == "rich":
                _rich_close(self)

    def __enter__(self) -> Task:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self.close(ok=exc_type is None)


def _rate(r: float) -> str:
    """``36.2``, ``1234``, ``0.042``: one decimal, none from 1000, two digits below 1."""
    return f"{r:.0f}" if r >= 1000 else f"{r:.1f}" if r >= 1 else f"{r:.2g}"


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:.1f}"


def task(label: str, total: float | None = None, unit: str = "item") -> Task:
    """Open a counted task (use as a context manager, or call :meth:`Task.close`).

    Args:
        label: what is counted, e.g. ``"render cam3"``; the open :func:`group` labels
            are its prefix.
        total: the number of units when known (None: a running count without ETA).
        unit: the singular unit name (``"frame"``; shown as ``frames``).
    """
    return _open_task(label, total, unit, ": ".join(_groups))


def _open_task(label: str, total: float | None, unit: str, prefix: str) -> Task:
    with _lock:
        t = Task(label, total, unit, prefix)
        t.inner = any(o.prefix != t.prefix for o in _open)
        _open.append(t)
        if _mode == "rich":
            _rich_add(t)
        elif _mode == "forward":
            t._send("open")
    return t


# ------------------------------------------------------- worker processes → the parent


def _mirror(mirrors: dict[Any, Task], msg: tuple[Any, ...]) -> None:
    """Apply one worker message to its mirror task (opened on ``open``)."""
    kind, key, label, prefix, completed, total, unit, note, ok = msg
    with _lock:
        t = mirrors.get(key)
        if kind == "open" and t is None:
            t = mirrors[key] = _open_task(label, total, unit, prefix)
        if t is None:
            return
        t.update(completed=completed, total=total, note=note)
        if kind == "close":
            t.close(ok=ok)
            del mirrors[key]


def forward_to(queue: Any) -> None:
    """In a worker process: send every task's progress to the parent's :func:`relay`
    (``queue``, the one :func:`relay` yields; a process-pool initializer calls this)."""
    global _mode, _forward
    with _lock:
        _forward, _mode = queue, "forward"


@contextmanager
def relay(mp_context: Any) -> Iterator[Any]:
    """In the parent of worker processes: yield a queue for :func:`forward_to` (None if
    progress is off) and show the workers' tasks as if they ran here until the block
    ends; their tasks still open then are closed without a final line.

    Args:
        mp_context: the multiprocessing context the workers are started with (a spawn
            context: the queue is handed to them when they start).
    """
    if _mode not in ("plain", "rich"):
        yield None
        return
    queue = mp_context.Queue()
    mirrors: dict[Any, Task] = {}

    def pump() -> None:
        while True:
            msg = queue.get()
            if msg is None:
                return
            try:
                _mirror(mirrors, msg)
            except Exception:  # a display problem must not stop the relay (or the work)
                continue

    thread = threading.Thread(target=pump, name="vigil-progress-relay", daemon=True)
    thread.start()
    try:
        yield queue
    finally:
        queue.put(None)
        thread.join(timeout=5.0)
        with _lock:
            for t in mirrors.values():
                t.close(ok=False)
            mirrors.clear()


def iterate(
    items: Iterable[_T], label: str, total: float | None = None, unit: str = "item"
) -> Iterator[_T]:
    """Yield ``items``, counting each as one ``unit`` of a :func:`task` (``for x in
    progress.iterate(xs, "track cam3", n, "frame")``); the task ends with the loop."""
    t = task(label, total, unit)
    ok = False
    try:
        for item in items:
            yield item
            t.advance(1)
        ok = True
    finally:
        t.close(ok=ok)


@contextmanager
def group(label: str) -> Iterator[None]:
    """Prefix the tasks opened inside with ``label`` (nested groups join with ``: ``).

    Tasks opened inside and still open when the group ends (their loop raised) are
    closed without a final line."""
    with _lock:
        _groups.append(label)
        prefix = ": ".join(_groups)
    try:
        yield
    finally:
        with _lock:
            for t in [o for o in _open if o.prefix == prefix or o.prefix.startswith(prefix + ": ")]:
                t.close(ok=False)
            if label in _groups:
                del _groups[len(_groups) - 1 - _groups[::-1].index(label)]


# ---------------------------------------------------------------------------- rich bars


def _rich_progress() -> Any:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        Progress,
        ProgressColumn,
        TaskProgressColumn,
        TextColumn,
        TimeRemainingColumn,
    )
    from rich.table import Column
    from rich.text import Text

    class RateColumn(ProgressColumn):
        """``36.2 frames/s`` (rich's own estimate over the last 30 s)."""

        def render(self, task: Any) -> Any:
            speed = task.finished_speed or task.speed
            unit = task.fields.get("units", "")
            text = "" if speed is None else f"{speed:.1f} {unit}/s"
            return Text(text, style="cyan", no_wrap=True, overflow="ignore")

    console = Console(file=_stream or sys.stderr, stderr=_stream is None)
    fixed = {"no_wrap": True}
    desc = Column(no_wrap=True, overflow="ellipsis")
    return Progress(  # the description gives way (ellipsis) on a narrow terminal
        TextColumn("[bold]{task.description}", table_column=desc),
        BarColumn(bar_width=12),
        TextColumn("{task.fields[count]}", table_column=Column(**fixed)),
        TaskProgressColumn(table_column=Column(**fixed)),
        RateColumn(table_column=Column(**fixed)),
        TextColumn("ETA", table_column=Column(**fixed)),
        TimeRemainingColumn(table_column=Column(**fixed)),
        console=console,
        transient=False,
    )


#: terminal columns the bar, count, percentage, rate and ETA of a rich row take
_RICH_FIXED_COLUMNS = 58


def _describe(t: Task) -> str:
    """The row's label, with as much of the group prefix as the terminal leaves (its end:
    ``…s0__default__default: run laser: track scans``)."""
    from rich.markup import escape

    own = t.label + (f" [{t.note}]" if t.note else "")
    width = _rich.console.width if _rich is not None else 80
    room = max(20, width - _RICH_FIXED_COLUMNS)
    text = f"{t.prefix}: {own}" if t.prefix else own
    if len(text) > room:
        keep = room - len(own) - 3  # "…" + ": "
        text = f"…{t.prefix[-keep:]}: {own}" if t.prefix and keep > 0 else own[: room - 1] + "…"
    return escape(text)


def _count(t: Task) -> str:
    total = f"/{_num(t.total)}" if t.total else ""
    return f"{_num(t.completed)}{total} {_plural(t.unit)}"


def _rich_add(t: Task) -> None:
    global _rich
    if _rich is None:
        _rich = _rich_progress()
        _rich.start()
    t._rich_id = _rich.add_task(_describe(t), total=t.total, count=_count(t), units=_plural(t.unit))


def _rich_update(t: Task) -> None:
    if _rich is not None and t._rich_id is not None:
        _rich.update(
            t._rich_id,
            completed=t.completed,
            total=t.total,
            description=_describe(t),
            count=_count(t),
        )


def _rich_close(t: Task) -> None:
    """Keep a finished bar, unless the task ran inside another task's work (then drop
    it); stop the display when no task is open."""
    global _rich
    if _rich is None or t._rich_id is None:
        return
    _rich_update(t)
    if t.inner:
        _rich.remove_task(t._rich_id)
    if not _open:
        _rich.stop()
        _rich = None


def close_all() -> None:
    """End every open task without a final line and stop the bars (a program about to
    print its error line and exit)."""
    global _rich
    with _lock:
        for t in list(_open):
            t.close(ok=False)
        if _rich is not None:
            _rich.stop()
            _rich = None


def _reset() -> None:
    """Back to the unconfigured state (tests)."""
    global _mode, _period, _stream, _rich, _forward
    with _lock:
        if _rich is not None:
            _rich.stop()
        _mode, _period, _stream, _rich, _forward = "off", DEFAULT_PERIOD_S, None, None, None
        _groups.clear()
        _open.clear()
