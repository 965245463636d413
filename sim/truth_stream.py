"""Truth written while the simulation runs, so generation memory does not grow with duration.

* :class:`ChunkedParquet` — rows of one parquet file, buffered as small Arrow record
  batches and written in row groups (``pyarrow`` ``ParquetWriter``) with the layout the
  files had when they were written whole: trajectories in groups of 250,000 rows (plus a
  tick's overshoot), boxes as ``pq.write_table`` cuts them (1 Mi rows). A file of fewer
  rows is one row group, byte-identical to a single ``pq.write_table`` of all its rows.
* :class:`LeftLuggageSummary` — the compact per-bag summary the PETS left-luggage truth
  (:func:`sim.truth_events.luggage_truth`) is computed from: per camera frame at which a
  bag lies on the floor, its position and the positions of the people within
  :data:`NEAR_M` of it. Every PETS distance rule is at most 3 m, so people farther away
  change no rule's outcome and are not kept; the truth is identical to the one computed
  from the whole trajectory table. Memory: O(frames a bag is left × people near it).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from sim import truth_events

__all__ = ["NEAR_M", "ROW_GROUP_ROWS", "WRITE_TABLE_ROWS", "ChunkedParquet", "LeftLuggageSummary"]

#: rows per parquet row group of the streamed trajectory files
ROW_GROUP_ROWS = 250_000
#: the largest row group of ``pq.write_table`` (pyarrow's default, 1 Mi rows)
WRITE_TABLE_ROWS = 1024 * 1024
#: rows buffered as Python lists before they become an Arrow record batch
BATCH_ROWS = 4_096
#: people farther than this from a left bag (m) are not kept: above every PETS radius
NEAR_M = (
    max(
        truth_events.WARNING_M,
        truth_events.ALARM_M,
        truth_events.ATTEND_RADIUS_M,
        truth_events.INVOLVED_RADIUS_M,
    )
    + 1.0
)


class ChunkedParquet:
    """One parquet file written in row groups while its rows arrive.

    Rows are appended column-wise into :attr:`cols` (lists, one per schema field) and
    :meth:`rows_added` is called after each append (of one tick's or one frame's rows);
    every :data:`BATCH_ROWS` rows the lists become one Arrow record batch (about 10×
    smaller than the lists). Row groups:

    * ``exact=True``: groups of exactly ``row_group_rows`` rows and the rest — with
      :data:`WRITE_TABLE_ROWS` the layout (and bytes) of one ``pq.write_table`` of all
      rows, whatever their number;
    * ``exact=False``: once ``row_group_rows`` rows are pending after a call of
      :meth:`rows_added`, all pending rows form one group (the layout of the trajectory
      files since streaming began: groups of ``row_group_rows`` plus the last tick's
      overshoot).

    A file with fewer than ``row_group_rows`` rows is written by one ``write_table`` call
    at :meth:`close` — also when it has no rows (one empty row group).

    Args:
        path: the file to write (created on the first row group).
        schema: the Arrow schema of the rows.
        row_group_rows: rows per row group.
        exact: cut row groups at exactly ``row_group_rows`` rows.
        compression: parquet codec.
    """

    def __init__(
        self,
        path: Path,
        schema: pa.Schema,
        row_group_rows: int = ROW_GROUP_ROWS,
        exact: bool = False,
        compression: str = "zstd",
    ) -> None:
        self.path = Path(path)
        self.exact = bool(exact)
        self.schema = schema
        self.row_group_rows = int(row_group_rows)
        self.compression = compression
        self.cols: dict[str, list[Any]] = {f.name: [] for f in schema}
        self._batches: list[pa.RecordBatch] = []
        self._batched = 0
        self._writer: pq.ParquetWriter | None = None
        self.rows = 0

    def _pending(self) -> int:
        return len(self.cols[self.schema[0].name])

    def rows_added(self) -> None:
        """Move full buffers on: a record batch per :data:`BATCH_ROWS` rows, row groups
        once ``row_group_rows`` rows are pending (see the class doc)."""
        n = self._pending()
        if n >= BATCH_ROWS or self._batched + n >= self.row_group_rows:
            self._to_batch()
        if self.exact:
            while self._batched >= self.row_group_rows:
                self._write_group(self.row_group_rows)
        elif self._batched >= self.row_group_rows:
            self._write_group(self._batched)

    def _to_batch(self) -> None:
        n = self._pending()
        if n:
            self._batches.append(pa.RecordBatch.from_pydict(self.cols, schema=self.schema))
            self._batched += n
            self.rows += n
            self.cols = {f.name: [] for f in self.schema}

    def _table(self) -> pa.Table:
        # written as is: the parquet bytes do not depend on the Arrow chunking (tested),
        # and combining the chunks would copy a whole row group
        return pa.Table.from_batches(self._batches, schema=self.schema)

    def _write_group(self, n: int) -> None:
        table = self._table()
        if self._writer is None:
            self._writer = pq.ParquetWriter(self.path, self.schema, compression=self.compression)
        self._writer.write_table(table.slice(0, n), row_group_size=n)
        rest = table.slice(n)
        self._batches = rest.to_batches() if rest.num_rows else []
        self._batched = rest.num_rows

    def close(self) -> None:
        """Write the remaining rows and close the file."""
        self._to_batch()
        if self._writer is None:
            pq.write_table(self._table(), self.path, compression=self.compression)
            return
        if self._batched:
            self._write_group(self._batched)
        self._writer.close()


class LeftLuggageSummary:
    """Per-frame positions of left bags and of the people near them (see module doc).

    Feed it every tick in order (:meth:`add`); a camera frame that several ticks fall on
    keeps the last tick's positions (as a per-frame series built from the trajectory
    table would). :meth:`truths` then applies the PETS rules.

    Args:
        n_frames: frames of the session, ``round(duration · fps) + 1``; later frames are
            dropped.
        luggage_ids: the bags of the scene.
    """

    def __init__(self, n_frames: int, luggage_ids: list[int]) -> None:
        self.n_frames = int(n_frames)
        self.luggage_ids = list(luggage_ids)
        self._frame = -1
        self._persons: dict[int, tuple[float, float]] = {}
        self._bags: dict[int, tuple[float, float]] = {}
        #: luggage id → frame → (x, y) while left
        self.bag_xy: dict[int, dict[int, tuple[float, float]]] = {i: {} for i in luggage_ids}
        #: luggage id → person id → frame → (x, y) while within NEAR_M of the left bag
        self.near: dict[int, dict[int, dict[int, tuple[float, float]]]] = {
            i: {} for i in luggage_ids
        }

    def add(self, state: Any, frame: int) -> None:
        """One tick's :class:`~sim.simulate.TickState` at camera frame ``frame``."""
        if frame != self._frame:
            self._close_frame()
            self._frame = frame
            self._persons = {}
            self._bags = {}
        for p in state.persons:
            if p.kind == "person":  # movers neither attend nor leave bags
                self._persons[p.id] = (p.x, p.y)
        for lg in state.luggage:
            if lg.carried_by is None:
                self._bags[lg.id] = (float(lg.pose[0, 3]), float(lg.pose[1, 3]))

    def _close_frame(self) -> None:
        f = self._frame
        if f < 0 or f >= self.n_frames or not self._bags:
            return
        pids = list(self._persons)
        pxy = np.array([self._persons[p] for p in pids], dtype=float).reshape(-1, 2)
        for lid, (bx, by) in self._bags.items():
            self.bag_xy[lid][f] = (bx, by)
            d = np.hypot(pxy[:, 0] - bx, pxy[:, 1] - by)
            for j in np.flatnonzero(d <= NEAR_M):
                self.near[lid].setdefault(pids[j], {})[f] = self._persons[pids[j]]

    def truths(self, owners: dict[int, int], fps: float) -> list[truth_events.LuggageTruth]:
        """The PETS truth of every bag (sorted by id); ``owners`` maps bag → first
        carrier."""
        self._close_frame()
        self._frame = -1
        out = []
        for lid in sorted(self.luggage_ids):
            left = self.bag_xy[lid]
            f0 = min(left) if left else 0
            f1 = max(left) + 1 if left else 0
            frames = np.arange(f0, f1)
            owner = owners.get(lid)
            series = {pid: _series(xy, f0, f1) for pid, xy in sorted(self.near[lid].items())}
            owner_xy = series.pop(owner, None) if owner is not None else None
            if owner is not None and owner_xy is None:
                owner_xy = np.full((len(frames), 2), math.nan)
            out.append(
                truth_events.luggage_truth(
                    lid, frames, _series(left, f0, f1), owner, owner_xy, series, fps
                )
            )
        return out


def _series(xy: dict[int, tuple[float, float]], f0: int, f1: int) -> np.ndarray:
    """(f1 − f0, 2) positions at frames ``f0..f1-1`` (NaN where absent), m."""
    out = np.full((f1 - f0, 2), math.nan)
    for f, v in xy.items():
        out[f - f0] = v
    return out
