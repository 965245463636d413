"""The activity stage in bounded memory: tracks one at a time, truth read by row groups,
clustering of a capped number of segments (small synthetic data)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from contracts import schemas
from pipeline.activity.clustering import assign_tracks, cluster_tracks
from pipeline.activity.config import ActivityConfig
from pipeline.activity.run import (
    _cluster_segments,
    iter_truth_tracks,
    run_activity,
    run_activity_stream,
    segment_tracks,
)


def _tracks(seed: int = 3, n: int = 8) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Walkers that cross a yard, stop for a while and walk on (10 Hz, world m)."""
    rng = np.random.default_rng(seed)
    out = {}
    for k in range(n):
        t = np.arange(0.0, 120.0, 0.1) + 15.0 * k
        heading = rng.uniform(0, 2 * np.pi)
        v = 1.2 * np.array([np.cos(heading), np.sin(heading)])
        moving = (t - t[0] < 40) | (t - t[0] > 80)
        steps = np.where(moving[:, None], v * 0.1, 0.0) + rng.normal(0, 0.01, (t.size, 2))
        out[10 + 3 * k] = (t, rng.uniform(-5, 5, 2) + np.cumsum(steps, axis=0))
    return out


def test_tracks_in_any_order_give_the_same_document():
    tracks = _tracks()
    ref = run_activity(tracks, environment="outdoor")
    order = list(tracks)[::-1]
    got = run_activity_stream(((k, tracks[k]) for k in order), environment="outdoor")
    assert ref["n_segments"] > 8
    assert json.dumps(got, sort_keys=True) == json.dumps(ref, sort_keys=True)


def test_clustering_of_capped_segments_assigns_the_rest_to_prototypes():
    cfg = ActivityConfig()
    segs, _ = segment_tracks(_tracks(n=12), cfg)
    m = len(segs)
    capped = dataclasses.replace(
        cfg, clustering=dataclasses.replace(cfg.clustering, max_segments=m // 2)
    )
    clu = _cluster_segments(segs, capped, "outdoor")
    sub = np.unique(np.linspace(0, m - 1, m // 2).round().astype(np.int64))
    part = cluster_tracks([segs[i].xy for i in sub], n_clusters=min(20, m))
    rest = np.setdiff1d(np.arange(m), sub)
    lab, _ = assign_tracks([segs[i].xy for i in rest], part.prototypes)
    assert clu.labels.shape == (m,)
    assert np.array_equal(clu.labels[sub], part.labels) and np.array_equal(clu.labels[rest], lab)
    whole = _cluster_segments(segs, cfg, "outdoor")  # under the cap: all clustered
    assert np.array_equal(whole.labels, cluster_tracks([s.xy for s in segs], n_clusters=20).labels)


def test_truth_read_by_row_groups_equals_the_whole_table(tmp_path):
    rng = np.random.default_rng(5)
    n = 900
    ids = rng.integers(1, 9, n).astype(np.int32)
    t = np.round(rng.uniform(0, 50, n), 1)
    typ = np.where(ids == 4, "luggage", "person").astype(object)
    x, y = rng.normal(size=n), rng.normal(size=n)
    x[7] = np.nan  # left out
    cols = {f.name: pa.nulls(n, f.type) for f in schemas.TRAJECTORIES}
    cols.update(t=pa.array(t), id=pa.array(ids), type=pa.array(typ, pa.string()),
                x=pa.array(x), y=pa.array(y))  # fmt: skip
    (tmp_path / "truth").mkdir()
    table = pa.table(cols, schema=schemas.TRAJECTORIES)
    pq.write_table(table, tmp_path / "truth" / "trajectories.parquet", row_group_size=128)
    got = dict(iter_truth_tracks(tmp_path))
    assert sorted(got) == [1, 2, 3, 5, 6, 7, 8]
    for i, (tt, xy) in got.items():
        m = (ids == i) & np.isfinite(x)
        o = np.argsort(t[m], kind="stable")
        assert np.array_equal(tt, t[m][o])
        assert np.array_equal(xy, np.stack([x[m], y[m]], axis=1)[o])
