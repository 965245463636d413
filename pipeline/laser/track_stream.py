"""Track rows in bounded memory: streaming clean-up, incremental parquet, per-track reading.

The laser tracker emits one row per live track per step (``frame, t, id, x, y,
observed``). The clean-up rule of the pipeline (:func:`clean_tracks`, one-shot over all
rows) is: cut each track's unobserved tail (rows after its last observed step) and drop
tracks observed in fewer than ``min_observed`` steps. :class:`StreamingCleaner` applies
the same rule while the steps arrive and hands out the kept rows in the same order
(frame, then id) as soon as they are decided, so only undecided rows are held:

* a row ``(f, id)`` is kept iff the track's observed count reaches ``min_observed`` and
  ``f`` is at or before its last observed step;
* it is decided once the track has ended (it is absent from a step's output: the
  tracker never reuses an id), or once the track has ``min_observed`` observations and
  ``f`` is at or before its last observed step (later observations only extend it).

So at any time the held rows are those from the oldest undecided row on: a track's
unobserved tail (at most ``max_unseen_s`` of coasting) or a young track not yet
observed ``min_observed`` times. Memory is bounded by the live tracks, not by the
session length.

:class:`TrackWriter` writes the kept rows to ``tracks_ground.parquet`` in row groups of
``row_group_rows`` rows (:class:`pyarrow.parquet.ParquetWriter`); a file of at most one
row group is byte-identical to :func:`pyarrow.parquet.write_table` of the same rows.
:func:`iter_tracks` reads such a file back one track at a time: a first pass over the
``id`` and ``frame`` columns finds each track's last row group, a second pass reads row
group by row group and yields a track once its last row group has been read.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from numpy.typing import NDArray

from contracts import io as contracts_io
from contracts import schemas

__all__ = [
    "COLUMNS",
    "ROW_GROUP_ROWS",
    "StreamingCleaner",
    "TrackWriter",
    "clean_tracks",
    "iter_tracks",
    "track_arrays",
]

COLUMNS = ("frame", "t", "id", "x", "y", "observed")
"""Track row columns (``tracks_ground.parquet`` of the laser pipeline minus ``type``)."""

ROW_GROUP_ROWS = 1 << 17
"""Rows per parquet row group written by :class:`TrackWriter` (131,072 rows ≈ 5 MB)."""

_DTYPES = {"frame": np.int64, "t": np.float64, "id": np.int64, "x": np.float64,
           "y": np.float64, "observed": bool}  # fmt: skip


def track_arrays(cols: dict[str, list[Any]]) -> dict[str, NDArray[Any]]:
    """Track rows ``frame, t, id, x, y, observed`` (lists or arrays) as typed arrays."""
    return {k: np.asarray(cols[k], dtype=_DTYPES[k]) for k in COLUMNS}


def _empty() -> dict[str, NDArray[Any]]:
    return {k: np.zeros(0, dtype=_DTYPES[k]) for k in COLUMNS}


def clean_tracks(cols: dict[str, NDArray[Any]], min_observed: int) -> dict[str, NDArray[Any]]:
    """One-shot clean-up of all track rows: cut each track's unobserved tail, drop
    tracks observed in fewer than ``min_observed`` steps; rows sorted by (frame, id).
    The reference for :class:`StreamingCleaner`."""
    ids, obs, frame = cols["id"], cols["observed"], cols["frame"]
    if ids.size == 0:
        return cols
    keep = np.zeros(ids.size, dtype=bool)
    order = np.lexsort((frame, ids))
    cuts = np.flatnonzero(np.diff(ids[order])) + 1
    for seg in np.split(order, cuts):
        o = obs[seg]
        if o.sum() < min_observed or not o.any():
            continue
        last = int(np.flatnonzero(o)[-1])
        keep[seg[: last + 1]] = True
    sel = np.flatnonzero(keep)
    sel = sel[np.lexsort((ids[sel], frame[sel]))]
    return {k: v[sel] for k, v in cols.items()}


@dataclass
class _State:
    """Clean-up state of one track: observed steps so far, last observed frame (−1:
    none), first frame, whether it has ended and its last frame."""

    n_obs: int
    last_obs: int
    first: int
    ended: bool = False
    last: int = -1


class StreamingCleaner:
    """The clean-up of :func:`clean_tracks`, step by step (see module docstring).

    Usage::

        cleaner = StreamingCleaner(min_observed=15)
        for frame, t, rows in steps:            # rows: [(id, x, y, observed), ...]
            cleaner.add(frame, t, rows)
            for block in cleaner.pop():         # decided rows, frame then id order
                writer.write(block)
        for block in cleaner.finish():
            writer.write(block)

    Args:
        min_observed: tracks observed in fewer steps are dropped.
        flush_steps: decided rows are gathered into arrays every this many steps.

    Raises:
        ValueError: from :meth:`add`, when an id comes back after its track ended or
            frames do not increase (the rule needs ids that are never reused).
    """

    def __init__(self, min_observed: int, flush_steps: int = 256):
        self.min_observed = int(min_observed)
        self.flush_steps = max(1, int(flush_steps))
        self._state: dict[int, _State] = {}
        self._live: set[int] = set()
        self._rows: dict[str, list[Any]] = {k: [] for k in COLUMNS}
        self._held = _empty()
        self._last_frame = -1
        self._since_flush = 0
        self.n_held_max = 0
        """Largest number of rows held at once (a measure of the bounded state)."""

    @property
    def n_held(self) -> int:
        """Rows currently held (undecided, or decided but not yet popped)."""
        return int(self._held["id"].size) + len(self._rows["id"])

    def add(self, frame: int, t: float, rows: list[tuple[int, float, float, bool]]) -> None:
        """The rows of step ``frame`` (time ``t`` s): ``(id, x, y, observed)`` per live
        track (world m). Tracks live at the previous step and absent here have ended."""
        if frame <= self._last_frame:
            raise ValueError(f"frames must increase: {frame} after {self._last_frame}")
        now = {r[0] for r in rows}
        for tid in self._live - now:
            st = self._state[tid]
            st.ended, st.last = True, self._last_frame
        self._last_frame = frame
        self._live = now
        cols = self._rows
        for tid, x, y, obs in sorted(rows, key=lambda r: r[0]):
            st = self._state.get(tid)
            if st is None:
                st = self._state[tid] = _State(0, -1, frame)
            elif st.ended:
                raise ValueError(f"track id {tid} came back at frame {frame} after it ended")
            if obs:
                st.n_obs += 1
                st.last_obs = frame
            cols["frame"].append(frame)
            cols["t"].append(t)
            cols["id"].append(tid)
            cols["x"].append(x)
            cols["y"].append(y)
            cols["observed"].append(bool(obs))
        self._since_flush += 1

    def _frontier(self) -> int:
        """First frame with a row that is not decided yet (rows before it are)."""
        front = self._last_frame + 1
        for tid in self._live:
            st = self._state[tid]
            front = min(front, st.last_obs + 1 if st.n_obs >= self.min_observed else st.first)
        return front

    def _gather(self) -> None:
        """Move the row lists into the held arrays."""
        if self._rows["id"]:
            new = track_arrays(self._rows)
            self._held = {k: np.concatenate([self._held[k], new[k]]) for k in COLUMNS}
            self._rows = {k: [] for k in COLUMNS}
        self.n_held_max = max(self.n_held_max, int(self._held["id"].size))

    def _release(self, front: int) -> dict[str, NDArray[Any]]:
        """Kept rows of the held frames before ``front``; forgets ended tracks whose
        rows are all released."""
        held = self._held
        n = int(np.searchsorted(held["frame"], front, side="left"))
        out = {k: v[:n] for k, v in held.items()}
        self._held = {k: v[n:] for k, v in held.items()}
        if n:
            uid, inv = np.unique(out["id"], return_inverse=True)
            st = [self._state[int(i)] for i in uid]
            ok = np.array([s.n_obs >= self.min_observed for s in st], bool)[inv]
            last = np.array([s.last_obs for s in st], np.int64)[inv]
            keep = ok & (out["frame"] <= last)
            out = {k: v[keep] for k, v in out.items()}
        for tid in [k for k, s in self._state.items() if s.ended and s.last < front]:
            del self._state[tid]
        return out

    def pop(self) -> Iterator[dict[str, NDArray[Any]]]:
        """Every ``flush_steps`` steps: the kept rows decided so far (one block of
        columns, frame then id order; nothing if none)."""
        if self._since_flush < self.flush_steps:
            return
        self._since_flush = 0
        self._gather()
        out = self._release(self._frontier())
        if out["id"].size:
            yield out

    def finish(self) -> Iterator[dict[str, NDArray[Any]]]:
        """End of the session: every track ends; the remaining kept rows."""
        for tid in self._live:
            st = self._state[tid]
            st.ended, st.last = True, self._last_frame
        self._live = set()
        self._gather()
        out = self._release(self._last_frame + 1)
        if out["id"].size:
            yield out


class TrackWriter:
    """``tracks_ground.parquet`` (laser schema) written row group by row group.

    Args:
        path: the file (replaced).
        row_group_rows: rows per row group; rows are buffered until a group is full.
    """

    def __init__(self, path: str | Path, row_group_rows: int = ROW_GROUP_ROWS):
        self.path = Path(path)
        self.row_group_rows = max(1, int(row_group_rows))
        self._buf: list[dict[str, NDArray[Any]]] = []
        self._n_buf = 0
        self._writer: pq.ParquetWriter | None = None
        self.n_rows = 0
        self.ids: set[int] = set()
        """Distinct track ids written."""

    def write(self, cols: dict[str, NDArray[Any]]) -> None:
        """Append rows (columns ``frame, t, id, x, y, observed``)."""
        n = int(cols["id"].size)
        if n == 0:
            return
        self._buf.append(cols)
        self._n_buf += n
        self.n_rows += n
        self.ids.update(np.unique(cols["id"]).tolist())
        while self._n_buf >= self.row_group_rows:
            self._flush(self.row_group_rows)

    def _flush(self, n: int) -> None:
        """Write the first ``n`` buffered rows as one row group."""
        cols = {k: np.concatenate([b[k] for b in self._buf]) for k in COLUMNS}
        head = {k: v[:n] for k, v in cols.items()}
        rest = {k: v[n:] for k, v in cols.items()}
        self._buf = [rest] if rest["id"].size else []
        self._n_buf = int(rest["id"].size)
        self._open().write_table(_table(head), row_group_size=n)

    def _open(self) -> pq.ParquetWriter:
        if self._writer is None:
            self._writer = pq.ParquetWriter(self.path, schemas.TRACKS_GROUND_LASER)
        return self._writer

    def close(self) -> None:
        """Write the last (partial) row group and the footer."""
        if self._n_buf:
            self._flush(self._n_buf)
        if self._writer is None:  # no rows: as pq.write_table of the empty table
            pq.write_table(_table(_empty()), self.path)
        else:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> TrackWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None:
            self.close()
        elif self._writer is not None:
            self._writer.close()


def _table(cols: dict[str, NDArray[Any]]) -> pa.Table:
    """Arrow table (laser ``tracks_ground`` schema) of track columns."""
    return pa.table(
        {
            "frame": pa.array(cols["frame"], pa.int64()),
            "t": pa.array(cols["t"], pa.float64()),
            "id": pa.array(cols["id"], pa.int64()),
            "type": pa.array(["human"] * cols["id"].size, pa.string()),
            "x": pa.array(cols["x"], pa.float64()),
            "y": pa.array(cols["y"], pa.float64()),
            "observed": pa.array(cols["observed"], pa.bool_()),
        },
        schema=schemas.TRACKS_GROUND_LASER,
    )


def write_tracks(cols: dict[str, NDArray[Any]], path: str | Path) -> None:
    """One-shot ``tracks_ground.parquet`` of cleaned-up track columns (the reference
    for :class:`TrackWriter`)."""
    pq.write_table(_table(cols), Path(path))


Track = tuple[NDArray[np.float64], NDArray[np.float64]]


def iter_tracks(path: str | Path) -> Iterator[tuple[int, Track]]:
    """Tracks of a ``tracks_ground.parquet``, one at a time: ``(id, (t (N,), xy (N, 2)))``
    in time order (t in s, xy world m), in the order their last row group is read (ids
    ascending within one row group). Holds the rows of the tracks that span the current
    row group only. Schema checked (:func:`contracts.io.open_table`)."""
    pf = contracts_io.open_table(path, "tracks_ground")
    n_groups = pf.metadata.num_row_groups
    last_group: dict[int, int] = {}
    for g in range(n_groups):
        ids = contracts_io.read_row_group(pf, path, g, ["id"]).column("id").to_numpy()
        for i in np.unique(ids).tolist():
            last_group[i] = g
    parts: dict[int, list[tuple[NDArray[np.float64], NDArray[np.float64]]]] = {}
    for g in range(n_groups):
        table = contracts_io.read_row_group(pf, path, g, ["t", "id", "x", "y"])
        t = table.column("t").to_numpy()
        ids = table.column("id").to_numpy()
        xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=1)
        order = np.argsort(ids, kind="stable")
        sid = ids[order]
        cuts = np.flatnonzero(np.diff(sid)) + 1
        for seg in np.split(order, cuts) if sid.size else []:
            parts.setdefault(int(ids[seg[0]]), []).append((t[seg], xy[seg]))
        for i in sorted(k for k in parts if last_group[k] == g):
            got = parts.pop(i)
            tt = np.concatenate([p[0] for p in got])
            pp = np.concatenate([p[1] for p in got])
            o = np.argsort(tt, kind="stable")
            yield i, (tt[o], pp[o])
