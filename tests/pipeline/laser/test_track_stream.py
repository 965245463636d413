"""Streaming laser tracks: step-by-step clean-up, row-group parquet, per-track reading,
and chunked scans giving the same tracks as one-shot processing (tiny synthetic data)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from pipeline.laser.background import BackgroundModel
from pipeline.laser.run import LaserPipelineConfig, read_tracks, track_laser_dataset
from pipeline.laser.scans import ChunkInfo, LaserInfo, Pose2D
from pipeline.laser.track_stream import (
    COLUMNS,
    StreamingCleaner,
    TrackWriter,
    clean_tracks,
    iter_tracks,
    track_arrays,
    write_tracks,
)
from sim.laser import write_npz

# ------------------------------------------------------------------ clean-up


def _random_rows(rng: np.random.Generator, n_steps: int) -> list[tuple[int, float, list]]:
    """Steps of a fake tracker: tracks born at random, each alive for a random span,
    observed at random (half of them rarely), ids never reused."""
    steps: list[tuple[int, float, list]] = []
    live: dict[int, tuple[int, float]] = {}  # id -> (death frame, p(observed))
    next_id = 1
    for f in range(n_steps):
        if rng.uniform() < 0.2:
            live[next_id] = (f + int(rng.integers(1, 60)), float(rng.choice([0.1, 0.8])))
            next_id += 1
        live = {i: v for i, v in live.items() if v[0] > f}
        rows = [(i, float(rng.normal()), float(rng.normal()), bool(rng.uniform() < p))
                for i, (_, p) in sorted(live.items(), reverse=True)]  # fmt: skip
        steps.append((f, 0.1 * f, rows))
    return steps


def _one_shot(steps: list[tuple[int, float, list]], min_observed: int) -> dict[str, np.ndarray]:
    cols: dict[str, list] = {k: [] for k in COLUMNS}
    for f, t, rows in steps:
        for i, x, y, o in rows:
            for k, v in zip(COLUMNS, (f, t, i, x, y, o), strict=True):
                cols[k].append(v)
    return clean_tracks(track_arrays(cols), min_observed)


def _streamed(steps, min_observed: int, flush_steps: int) -> tuple[dict, StreamingCleaner]:
    cleaner = StreamingCleaner(min_observed, flush_steps=flush_steps)
    blocks = []
    for f, t, rows in steps:
        cleaner.add(f, t, rows)
        blocks += list(cleaner.pop())
    blocks += list(cleaner.finish())
    cols = {k: np.concatenate([b[k] for b in blocks]) for k in COLUMNS}
    return cols, cleaner


def test_the_rule_on_a_closed_form_case():
    # track 1: observed at frames 0-4, coasting 5-7 -> its tail 5-7 is cut
    # track 2: observed twice (< 3) -> dropped; track 3: observed 3 times, tail cut
    obs1 = [True] * 5 + [False] * 3
    steps = []
    for f in range(8):
        rows = [(1, 0.0, 0.0, obs1[f])]
        if 2 <= f <= 5:
            rows.append((2, 1.0, 1.0, f in (2, 3)))
        if f >= 4:
            rows.append((3, 2.0, 2.0, f in (4, 5, 6)))
        steps.append((f, float(f), rows))
    got, _ = _streamed(steps, 3, flush_steps=1)
    assert list(zip(got["frame"].tolist(), got["id"].tolist(), strict=True)) == [
        (0, 1), (1, 1), (2, 1), (3, 1), (4, 1), (4, 3), (5, 3), (6, 3)
    ]  # fmt: skip
    ref = _one_shot(steps, 3)
    for k in COLUMNS:
        assert np.array_equal(got[k], ref[k])


@pytest.fixture(scope="module")
def steps() -> list[tuple[int, float, list]]:
    return _random_rows(np.random.default_rng(3), 1000)


@pytest.mark.parametrize(("flush_steps", "min_observed"), [(1, 15), (7, 0), (7, 15), (10_000, 1)])
def test_streaming_clean_up_equals_the_one_shot_rule(steps, flush_steps, min_observed):
    got, _ = _streamed(steps, min_observed, flush_steps)
    ref = _one_shot(steps, min_observed)
    assert ref["id"].size > 100
    for k in COLUMNS:
        assert got[k].dtype == ref[k].dtype
        assert np.array_equal(got[k], ref[k]), k


def test_held_rows_stay_bounded_over_a_long_session():
    short, c_short = _streamed(_random_rows(np.random.default_rng(4), 500), 15, 16)
    steps = _random_rows(np.random.default_rng(4), 3000)
    long, c_long = _streamed(steps, 15, 16)
    assert long["id"].size > 4 * short["id"].size
    # tracks live < 60 steps: held rows depend on the live tracks, not the length
    assert c_long.n_held_max < 2 * c_short.n_held_max + 100
    assert c_long.n_held_max < sum(len(rows) for _, _, rows in steps) / 20
    assert c_long.n_held == 0


def test_an_id_that_comes_back_or_frames_that_go_back_are_refused():
    c = StreamingCleaner(1)
    c.add(0, 0.0, [(1, 0.0, 0.0, True)])
    c.add(1, 0.1, [])
    with pytest.raises(ValueError, match="came back"):
        c.add(2, 0.2, [(1, 0.0, 0.0, True)])
    with pytest.raises(ValueError, match="increase"):
        StreamingCleaner(1).add(-1, 0.0, [])


# ------------------------------------------------------------------ parquet


def _rows(n: int, seed: int = 5) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    ids = rng.integers(1, 12, n)
    frame = np.sort(rng.integers(0, n // 3 + 1, n))
    order = np.lexsort((ids, frame))
    return track_arrays(
        {"frame": frame[order], "t": 0.1 * frame[order], "id": ids[order],
         "x": rng.normal(size=n), "y": rng.normal(size=n), "observed": rng.uniform(size=n) < 0.7}
    )  # fmt: skip


def test_writer_of_one_row_group_is_byte_identical_to_write_table(tmp_path):
    cols = _rows(500)
    write_tracks(cols, tmp_path / "a.parquet")
    with TrackWriter(tmp_path / "b.parquet") as w:
        for a in range(0, 500, 37):
            w.write({k: v[a : a + 37] for k, v in cols.items()})
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()
    assert w.n_rows == 500 and w.ids == set(cols["id"].tolist())


def test_writer_in_row_groups_holds_the_same_table(tmp_path):
    cols = _rows(500)
    write_tracks(cols, tmp_path / "a.parquet")
    with TrackWriter(tmp_path / "b.parquet", row_group_rows=64) as w:
        for a in range(0, 500, 37):
            w.write({k: v[a : a + 37] for k, v in cols.items()})
    meta = pq.read_metadata(tmp_path / "b.parquet")
    assert meta.num_row_groups == 8
    assert [meta.row_group(g).num_rows for g in range(8)] == [64] * 7 + [52]
    assert pq.read_table(tmp_path / "a.parquet").equals(pq.read_table(tmp_path / "b.parquet"))


def test_an_empty_writer_writes_the_empty_table(tmp_path):
    write_tracks(track_arrays({k: [] for k in COLUMNS}), tmp_path / "a.parquet")
    TrackWriter(tmp_path / "b.parquet").close()
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()
    assert list(iter_tracks(tmp_path / "b.parquet")) == []


def test_tracks_read_one_at_a_time_equal_the_whole_table(tmp_path):
    cols = _rows(700, seed=6)
    with TrackWriter(tmp_path / "b.parquet", row_group_rows=50) as w:
        w.write(cols)
    got = list(iter_tracks(tmp_path / "b.parquet"))
    assert len({i for i, _ in got}) == len(got)  # each track once
    whole = pq.read_table(tmp_path / "b.parquet")
    ids, t = whole.column("id").to_numpy(), whole.column("t").to_numpy()
    xy = np.stack([whole.column("x").to_numpy(), whole.column("y").to_numpy()], axis=1)
    for i, (tt, pp) in got:
        m = ids == i
        o = np.argsort(t[m], kind="stable")
        assert np.array_equal(tt, t[m][o]) and np.array_equal(pp, xy[m][o])
    assert sorted(i for i, _ in got) == sorted(read_tracks(tmp_path / "b.parquet"))


# ------------------------------------------------------------------ chunked scans


def _laser(root: Path, chunk: int) -> LaserInfo:
    """One laser at the origin (361 beams over 180°, a wall at 6 m) watching two people
    (discs of 0.2 m) cross for 12 s at 10 Hz; scans written in chunks of ``chunk``."""
    bearings = np.linspace(-np.pi / 2, np.pi / 2, 361)
    t = np.round(np.arange(120) * 0.1, 6)
    ranges = np.full((t.size, bearings.size), 6.0)
    d = np.stack([np.cos(bearings), np.sin(bearings)], axis=1)
    for c0, v in (((3.0, -2.0), (0.0, 0.35)), ((2.0, 2.0), (0.05, -0.3))):
        centre = np.array(c0) + t[:, None] * np.array(v)  # (S, 2)
        proj = centre @ d.T  # (S, B) distance along each beam to the closest point
        perp2 = (centre**2).sum(axis=1)[:, None] - proj**2
        hit = (perp2 < 0.2**2) & (proj > 0)
        r = proj - np.sqrt(np.maximum(0.2**2 - perp2, 0.0))
        ranges = np.where(hit & (r < ranges), r, ranges)
    root.mkdir(parents=True)
    chunks, files = [], []
    for k, a in enumerate(range(0, t.size, chunk)):
        b = min(a + chunk, t.size)
        name = f"scans-{k:04d}.npz"
        write_npz(root / name, {"t": t[a:b], "ranges": ranges[a:b].astype(np.float32)})
        files.append(name)
        chunks.append(ChunkInfo(name, a, b - a, float(t[a]), float(t[b - 1])))
    return LaserInfo("laser1", root, bearings, 0.05, 30.0, Pose2D(0.0, 0.0, 0.0), 10.0,
                     tuple(files), int(t.size), tuple(chunks))  # fmt: skip


def test_chunked_scans_give_the_same_tracks_as_one_chunk(tmp_path):
    cfg = LaserPipelineConfig(min_track_observed=5)
    bg = BackgroundModel(np.full(361, 6.0), 0.15, 0.05)
    one = _laser(tmp_path / "one" / "laser1", 120)
    ref = track_laser_dataset([one], [bg], [one.pose], cfg)
    assert ref["n_tracks"] == 2 and ref["n_steps"] == 120 and ref["t_span"] == (0.0, 11.9)
    chunked = _laser(tmp_path / "chunked" / "laser1", 7)
    with TrackWriter(tmp_path / "tracks.parquet", row_group_rows=33) as w:
        got = track_laser_dataset([chunked], [bg], [chunked.pose], cfg, writer=w)
    table = pq.read_table(tmp_path / "tracks.parquet")
    assert pq.read_metadata(tmp_path / "tracks.parquet").num_row_groups > 3
    assert got["n_rows"] == table.num_rows == ref["n_rows"] > 150
    for k in COLUMNS:
        assert np.array_equal(table.column(k).to_numpy(), ref[k]), k
