"""Laser-paper figures: the Fig. 2 track, Fig. 4 distributions, Fig. 5 grid, Fig. 6 points,
Fig. 8 minimum."""

from __future__ import annotations

import numpy as np

from bench.report.figures import Figure, Shortfall
from bench.report.laser import (
    MIN_PREDICTION_INSTANCES,
    MIN_WINDOWS,
    PATH_POINTS,
    LaserSegments,
    cluster_distributions,
    cluster_paths,
    entropy_grid,
    fig2_track,
    fig8,
    prediction_points,
    reproduce_segments,
    window_bars,
)


def _segs(tracks, labels, dists=None) -> LaserSegments:
    n = len(tracks)
    xy = [np.array([[0.0, 0.0], [1.0 + i, 0.0]]) for i in range(n)]
    dists = dists or [np.eye(9)[0]] * n
    return LaserSegments(
        list(tracks), [(i, i + 1.0) for i in range(n)], list(labels), [0.0] * n, xy, list(dists)
    )


def test_fig2_picks_the_track_with_most_segments_below_the_cap():
    segs = _segs([1, 2, 2, 3, 3, 3] + [4] * 9, [0] * 15)
    assert fig2_track(segs) == 3  # track 4 has 9 > FIG2_MAX_SEGMENTS
    assert fig2_track(_segs([1, 2], [0, 0])) is None  # one segment each


def test_cluster_distribution_is_the_mean_of_its_segments():
    d = [np.eye(9)[0], np.eye(9)[1], np.eye(9)[2]]
    out = cluster_distributions(_segs([1, 1, 2], [5, 5, 0], d))
    assert list(out) == [0, 5]
    p, n = out[5]
    assert n == 2 and np.allclose(p[:2], [0.5, 0.5]) and p.sum() == 1.0


def test_entropy_grid_means_per_cell():
    xy = np.array([[0.1, 0.1], [0.2, 0.1], [0.6, 0.1]])
    grid, ext = entropy_grid(xy, np.array([1.0, 3.0, 5.0]), cell_m=0.25)
    assert ext == (0.0, 0.75, 0.0, 0.25)
    assert grid.shape == (1, 3)
    assert grid[0, 0] == 2.0 and np.isnan(grid[0, 1]) and grid[0, 2] == 5.0


def test_prediction_points_drop_lengths_with_few_instances():
    n = MIN_PREDICTION_INSTANCES
    rows = [
        {"history_length": 7, "tp": 1, "fp": 0, "fn": 0, "recall": 1.0, "precision": 1.0},
        {"history_length": 8, "tp": n, "fp": 0, "fn": 0, "recall": 1.0, "precision": 1.0},
        {
            "history_length": 9,
            "tp": 2,
            "fp": n,
            "fn": n,
            "recall": 2 / (2 + n),
            "precision": 2 / (2 + n),
        },
    ]
    assert prediction_points(rows, "recall") == [(8, 1.0), (9, 2 / (2 + n))]
    assert prediction_points(rows, "precision") == [(8, 1.0), (9, 2 / (2 + n))]


def test_fig8_needs_enough_windows(tmp_path):
    def doc(k):
        w = [
            {"t_start": 300.0 * i, "t_end": 300.0 * (i + 1), "total": i, "flagged_clusters": []}
            for i in range(k)
        ]
        return {"anomaly": {"window_s": 300.0, "windows": w}}

    assert fig8("c", {}, tmp_path) is None
    assert isinstance(fig8("c", doc(MIN_WINDOWS - 1), tmp_path), Shortfall)
    assert isinstance(fig8("c", doc(MIN_WINDOWS), tmp_path), Figure)


def test_fig8_bars_span_their_window_from_its_start():
    w = [
        {"t_start": 0.0, "t_end": 300.0, "total": 4, "flagged_clusters": [2]},
        {"t_start": 300.0, "t_end": 600.0, "total": 1, "flagged_clusters": []},
    ]
    left, width, totals, flagged = window_bars(w)
    assert left == [0.0, 5.0] and width == [5.0, 5.0]  # minutes; no bar before t = 0
    assert totals == [4, 1] and flagged == [True, False]


def test_cluster_paths_average_the_resampled_segments_and_skip_standing_ones():
    walk = [np.array([[0.0, y], [5.0, y], [10.0, y]]) for y in (0.0, 2.0)]
    still = np.array([[1.0, 1.0], [1.0, 1.0]])
    segs = LaserSegments(
        [1, 2, 3],
        [(0, 1), (0, 1), (0, 1)],
        [4, 4, 7],
        [0.0] * 3,
        [*walk, still],
        [np.eye(9)[1]] * 3,
    )
    out = cluster_paths(segs)
    assert list(out) == [4]  # cluster 7 only stands
    path, n = out[4]
    assert n == 2 and path.shape == (PATH_POINTS, 2)
    assert np.allclose(path[:, 1], 1.0) and np.allclose(path[[0, -1], 0], [0.0, 10.0])


def _run_dir(tmp_path, segments):
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    from contracts import schemas

    t = np.arange(0.0, 60.0, 0.05)  # one person walking 0.5 m/s along x for a minute
    n = t.size
    table = pa.table(
        {
            "frame": pa.array(np.arange(n), pa.int64()),
            "t": pa.array(t),
            "id": pa.array(np.full(n, 4), pa.int64()),
            "type": pa.array(["human"] * n),
            "x": pa.array(0.5 * t),
            "y": pa.array(np.zeros(n)),
            "observed": pa.array(np.ones(n, bool)),
        },
        schema=schemas.TRACKS_GROUND_LASER,
    )
    pq.write_table(table, tmp_path / "tracks_ground.parquet")
    doc = {"config": {}, "segments": segments}
    (tmp_path / "activity.json").write_text(json.dumps({"tracks": doc}))
    return doc


def test_segments_must_reproduce_the_runs_activity_json(tmp_path):
    from pipeline.activity.config import ActivityConfig
    from pipeline.activity.run import segment_tracks
    from pipeline.laser.run import read_tracks

    fake = [
        {"track": 4, "t_start": float(i), "t_end": i + 1.0, "label": 0, "entropy_bits": 0.0}
        for i in range(5)
    ]
    doc = _run_dir(tmp_path, fake)
    reason = reproduce_segments(tmp_path, doc)
    assert isinstance(reason, str) and "not the 5 of activity.json" in reason
    segs, _ = segment_tracks(read_tracks(tmp_path / "tracks_ground.parquet"), ActivityConfig())
    real = [
        {"track": s.track, "t_start": s.t_start, "t_end": s.t_end, "label": 0, "entropy_bits": 1.0}
        for s in segs
    ]
    doc["segments"] = real
    got = reproduce_segments(tmp_path, doc)
    assert isinstance(got, LaserSegments) and len(got.xy) == len(real) >= 1
    assert np.allclose(got.xy[0][:, 1], 0.0)  # positions of the walk, on y = 0
