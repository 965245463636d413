"""Streamed truth: row groups of ChunkedParquet, the left-luggage summary vs whole series."""

from __future__ import annotations

import hashlib
from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from sim import truth_stream
from sim.truth_events import luggage_truth
from sim.truth_stream import ChunkedParquet, LeftLuggageSummary

SCHEMA = pa.schema([("a", pa.int32()), ("s", pa.string()), ("v", pa.float64())])


def _fill(cp: ChunkedParquet, n: int) -> list[tuple]:
    rows = [(i, "xy"[i % 2], i / 7 if i % 5 else None) for i in range(n)]
    for r in rows:
        for k, v in zip(("a", "s", "v"), r, strict=True):
            cp.cols[k].append(v)
        cp.rows_added()
    cp.close()
    return rows


def _sha(p) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_small_file_is_one_write_table(tmp_path, monkeypatch):
    """Fewer rows than a row group: byte-identical to one pq.write_table of all rows,
    also when the rows pass through several record batches."""
    monkeypatch.setattr(truth_stream, "BATCH_ROWS", 3)
    rows = _fill(ChunkedParquet(tmp_path / "a.parquet", SCHEMA, row_group_rows=100), 20)
    table = pa.table({k: [r[i] for r in rows] for i, k in enumerate("asv")}, schema=SCHEMA)
    pq.write_table(table, tmp_path / "b.parquet", compression="zstd")
    assert _sha(tmp_path / "a.parquet") == _sha(tmp_path / "b.parquet")


def test_empty_file_has_one_empty_row_group(tmp_path):
    ChunkedParquet(tmp_path / "e.parquet", SCHEMA).close()
    f = pq.ParquetFile(tmp_path / "e.parquet")
    assert (f.metadata.num_rows, f.metadata.num_row_groups) == (0, 1)


@pytest.mark.parametrize("batch", [2, 4, 7])
def test_row_groups_of_fixed_size(tmp_path, monkeypatch, batch):
    """23 rows in groups of 5: groups 5, 5, 5, 5, 3 whatever the batch size, rows kept."""
    monkeypatch.setattr(truth_stream, "BATCH_ROWS", batch)
    rows = _fill(ChunkedParquet(tmp_path / "g.parquet", SCHEMA, row_group_rows=5, exact=True), 23)
    f = pq.ParquetFile(tmp_path / "g.parquet")
    sizes = [f.metadata.row_group(i).num_rows for i in range(f.metadata.num_row_groups)]
    assert sizes == [5, 5, 5, 5, 3]
    back = f.read().to_pylist()
    assert [(r["a"], r["s"], r["v"]) for r in back] == rows


def _state(persons, bags):
    """A TickState-like object: persons (id, x, y), bags (id, x, y, carried_by)."""
    ps = [SimpleNamespace(id=i, x=x, y=y, kind="person") for i, x, y in persons]
    lgs = []
    for i, x, y, c in bags:
        pose = np.eye(4)
        pose[:2, 3] = (x, y)
        lgs.append(SimpleNamespace(id=i, pose=pose, carried_by=c))
    return SimpleNamespace(persons=ps, luggage=lgs)


def _whole_series_truth(ticks, n_frames, fps, owner):
    """The reference: dense (F, 2) series of every object over every frame (last tick of
    a frame wins), as the trajectory table gives them."""
    frames = np.arange(n_frames)
    lug = np.full((n_frames, 2), np.nan)
    persons: dict[int, np.ndarray] = {}
    for frame, st in ticks:
        if frame >= n_frames:
            continue
        for p in st.persons:
            persons.setdefault(p.id, np.full((n_frames, 2), np.nan))[frame] = (p.x, p.y)
        for lg in st.luggage:
            if lg.carried_by is None:
                lug[frame] = lg.pose[:2, 3]
    others = {p: v for p, v in persons.items() if p != owner}
    return luggage_truth(9, frames, lug, owner, persons.get(owner), others, fps)


def test_left_luggage_summary_matches_whole_series():
    """A random walk of 6 people around a bag set down at frame 40 and picked up at 700,
    two ticks per frame: the summary's truth equals the whole-series truth."""
    rng = np.random.default_rng(3)
    fps, n_frames, owner = 10.0, 800, 1
    pos = rng.uniform(-3, 3, (6, 2))
    ticks = []
    for k in range(2 * n_frames + 10):
        frame = round(k / 2)
        pos += rng.normal(0, 0.05, pos.shape)
        if k == 300:
            pos[0] = (20.0, 20.0)  # the owner walks far away
        on_floor = 80 <= k < 1400
        persons = [(i + 1, float(pos[i, 0]), float(pos[i, 1])) for i in range(6) if k % 97 != i]
        bags = [(9, 0.1, -0.2, None if on_floor else owner)]
        ticks.append((frame, _state(persons, bags)))
    summary = LeftLuggageSummary(n_frames, [9])
    for frame, st in ticks:
        summary.add(st, frame)
    (got,) = summary.truths({9: owner}, fps)
    want = _whole_series_truth(ticks, n_frames, fps, owner)
    assert got == want
    assert got.warning_frame is not None and got.drop_frame == 40


def test_row_groups_bytes_do_not_depend_on_batching(tmp_path, monkeypatch):
    """The same 23 rows in groups of 5, batched by 2 or by 7: byte-identical files, equal
    to a ParquetWriter fed contiguous 5-row tables."""
    shas = []
    for batch in (2, 7):
        monkeypatch.setattr(truth_stream, "BATCH_ROWS", batch)
        cp = ChunkedParquet(tmp_path / f"b{batch}.parquet", SCHEMA, row_group_rows=5, exact=True)
        rows = _fill(cp, 23)
        shas.append(_sha(tmp_path / f"b{batch}.parquet"))
    table = pa.table({k: [r[i] for r in rows] for i, k in enumerate("asv")}, schema=SCHEMA)
    with pq.ParquetWriter(tmp_path / "ref.parquet", SCHEMA, compression="zstd") as w:
        for i in range(0, 23, 5):
            w.write_table(table.slice(i, 5))
    assert shas == [_sha(tmp_path / "ref.parquet")] * 2


def test_tick_row_groups_keep_the_overshoot(tmp_path, monkeypatch):
    """exact=False (trajectories): ticks of 3 rows, groups of at least 5 rows cut after the
    tick that reaches 5: 6, 6, 6, then the rest (2 rows of 20)."""
    monkeypatch.setattr(truth_stream, "BATCH_ROWS", 4)
    cp = ChunkedParquet(tmp_path / "t.parquet", SCHEMA, row_group_rows=5)
    for i in range(20):
        for k, v in zip(("a", "s", "v"), (i, "x", float(i)), strict=True):
            cp.cols[k].append(v)
        if i % 3 == 2 or i == 19:
            cp.rows_added()
    cp.close()
    f = pq.ParquetFile(tmp_path / "t.parquet")
    sizes = [f.metadata.row_group(i).num_rows for i in range(f.metadata.num_row_groups)]
    assert sizes == [6, 6, 6, 2]
    assert f.read().column("a").to_pylist() == list(range(20))
