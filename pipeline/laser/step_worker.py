"""Run the per-step detection of the laser pipeline in a second process.

Reading the scan chunks, the foreground test, the world transform and the blob (or leg)
detection of each step do not depend on the tracker, so they can run ahead in another
process while this one tracks: on a machine with two free cores the tracking stage takes
about the time of the slower half instead of the sum. :func:`iter_in_worker` forks a
child that runs a generator of ``(scans, t, detections)`` per step and sends the steps
back in batches through a pipe (a full pipe blocks the child, so it runs at most a few
batches ahead: memory stays bounded). Detections are frozen dataclasses of arrays and
scalars (:class:`.blobs.Blob`); a batch sends each field as one stacked array (pickling
one small array per blob costs more than the detection) and rebuilds the objects here,
field by field, with the same values (arrays row by row, scalars as Python scalars), so
the tracker sees the same input as in one process and the tracks are the same bits.

The generator's side outputs (the gap lists of :func:`.scans.iter_chunks`) are sent
back at the end and copied into the caller's lists. An exception in the child is
raised here as a :class:`RuntimeError` naming it (a :class:`~contracts.errors.VigilError`
keeps its type; an interrupt in the child is a :class:`KeyboardInterrupt` here). Needs
the ``fork`` start method (Linux); elsewhere, and with one worker, the caller runs the
generator itself.
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing as mp
import pickle
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from contracts.errors import VigilError

__all__ = [
    "BATCH_STEPS",
    "Deferred",
    "call_in_worker",
    "can_fork",
    "iter_in_worker",
    "pack",
    "unpack",
]

BATCH_STEPS = 256
"""Steps sent per message."""

Step = tuple[int, float, list[Any]]


def can_fork() -> bool:
    """Whether a worker can be forked here."""
    return "fork" in mp.get_all_start_methods()


def pack(batch: list[Step]) -> tuple[Any, ...]:
    """A batch of steps ``(scans, t, detections)`` as a few arrays: scan counts, times,
    detections per step, and the detections' fields stacked (one array per field), or
    the detection lists themselves when they are not all one dataclass type."""
    scans = np.array([s for s, _, _ in batch], dtype=np.int64)
    ts = np.array([t for _, t, _ in batch], dtype=np.float64)
    counts = np.array([len(d) for _, _, d in batch], dtype=np.int64)
    flat = [x for _, _, d in batch for x in d]
    kind = type(flat[0]) if flat else None
    if kind is None or not dataclasses.is_dataclass(kind) or any(type(x) is not kind for x in flat):
        return scans, ts, counts, None, [d for _, _, d in batch]
    fields: dict[str, Any] = {}
    for f in dataclasses.fields(kind):
        vals = [getattr(x, f.name) for x in flat]
        if isinstance(vals[0], np.ndarray):
            shapes = {(v.shape, v.dtype) for v in vals}
            if len(shapes) != 1:
                return scans, ts, counts, None, [d for _, _, d in batch]
            fields[f.name] = ("array", np.stack(vals))
        elif all(type(v) is type(vals[0]) and type(v) in (int, float, bool) for v in vals):
            fields[f.name] = ("scalar", np.array(vals))
        else:
            fields[f.name] = ("object", vals)
    return scans, ts, counts, (kind, fields), None


def unpack(packed: tuple[Any, ...]) -> list[Step]:
    """Inverse of :func:`pack` (same values, the same types of scalars)."""
    scans, ts, counts, stacked, lists = packed
    if stacked is None:
        return list(zip(scans.tolist(), ts.tolist(), lists, strict=True))
    kind, fields = stacked
    cols = {}
    for name, (how, v) in fields.items():
        cols[name] = list(v) if how == "array" else (v.tolist() if how == "scalar" else v)
    names = list(cols)
    rows = zip(*cols.values(), strict=True)
    objs = [kind(**dict(zip(names, vals, strict=True))) for vals in rows]
    out: list[Step] = []
    k = 0
    for s, t, n in zip(scans.tolist(), ts.tolist(), counts.tolist(), strict=True):
        out.append((s, t, objs[k : k + n]))
        k += n
    return out


def _child(conn: Any, make: Callable[[], tuple[Iterator[Step], Any]]) -> None:
    """Worker body: run the generator, send packed batches, then ``("end", side)``."""
    try:
        steps, side = make()
        batch: list[Step] = []
        for step in steps:
            batch.append(step)
            if len(batch) >= BATCH_STEPS:
                conn.send_bytes(pickle.dumps(("steps", pack(batch)), protocol=5))
                batch = []
        if batch:
            conn.send_bytes(pickle.dumps(("steps", pack(batch)), protocol=5))
        conn.send_bytes(pickle.dumps(("end", side), protocol=5))
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent too
        with contextlib.suppress(OSError):
            conn.send_bytes(pickle.dumps(("interrupt", None), protocol=5))
    except BaseException as exc:  # reported to the parent, which raises it
        try:
            conn.send_bytes(pickle.dumps(("error", exc), protocol=5))
        except Exception:  # an exception that does not pickle
            conn.send_bytes(pickle.dumps(("error", RuntimeError(repr(exc))), protocol=5))
    finally:
        conn.close()


def iter_in_worker(
    make: Callable[[], tuple[Iterator[Step], Any]], on_side: Callable[[Any], None]
) -> Iterator[Step]:
    """Steps of the generator ``make()`` builds in a forked child (``make`` returns the
    generator and its side-output object, e.g. the gap lists it fills); ``on_side``
    receives that object from the child when the generator has ended."""
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, make), daemon=True)
    proc.start()
    send.close()
    try:
        while True:
            try:
                kind, payload = pickle.loads(recv.recv_bytes())
            except EOFError:
                raise RuntimeError(
                    f"laser detection worker ended without a result (exit {proc.exitcode})"
                ) from None
            if kind == "steps":
                yield from unpack(payload)
            elif kind == "end":
                on_side(payload)
                return
            elif kind == "interrupt":
                raise KeyboardInterrupt
            else:
                if isinstance(payload, VigilError):
                    raise payload
                raise RuntimeError(f"laser detection worker failed: {payload!r}") from payload
    finally:
        recv.close()
        proc.join(timeout=5)
        if proc.is_alive():
            proc.kill()
            proc.join()


class Deferred:
    """The result of a function running in a forked child (:func:`call_in_worker`)."""

    def __init__(self, fn: Callable[[], Any]):
        ctx = mp.get_context("fork")
        self._recv, send = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_call_child, args=(send, fn), daemon=True)
        self._proc.start()
        send.close()

    def result(self) -> Any:
        """Wait for the function's return value (its exception is raised here, as in
        :func:`iter_in_worker`)."""
        try:
            kind, payload = pickle.loads(self._recv.recv_bytes())
        except EOFError:
            raise RuntimeError(
                f"worker ended without a result (exit {self._proc.exitcode})"
            ) from None
        finally:
            self._recv.close()
            self._proc.join(timeout=5)
            if self._proc.is_alive():
                self._proc.kill()
                self._proc.join()
        if kind == "interrupt":
            raise KeyboardInterrupt
        if kind == "error":
            if isinstance(payload, VigilError):
                raise payload
            raise RuntimeError(f"worker failed: {payload!r}") from payload
        return payload


def _call_child(conn: Any, fn: Callable[[], Any]) -> None:
    """Worker body of :class:`Deferred`: ``("result", fn())`` or the error."""
    try:
        conn.send_bytes(pickle.dumps(("result", fn()), protocol=5))
    except KeyboardInterrupt:
        with contextlib.suppress(OSError):
            conn.send_bytes(pickle.dumps(("interrupt", None), protocol=5))
    except BaseException as exc:  # reported to the parent, which raises it
        try:
            conn.send_bytes(pickle.dumps(("error", exc), protocol=5))
        except Exception:  # an exception that does not pickle
            conn.send_bytes(pickle.dumps(("error", RuntimeError(repr(exc))), protocol=5))
    finally:
        conn.close()


def call_in_worker(fn: Callable[[], Any]) -> Deferred:
    """Start ``fn()`` in a forked child (it sees this process's state at the fork) and
    return at once; :meth:`Deferred.result` waits for its (picklable) return value."""
    return Deferred(fn)
