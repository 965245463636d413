"""Hierarchical clustering: indoor (symmetric KL) and outdoor (mean point distance)."""

import math

import numpy as np
import pytest

from pipeline.activity.clustering import (
    assign_distributions,
    assign_tracks,
    cluster_distributions,
    cluster_tracks,
    mean_point_distance,
    resample_track_arclength,
    track_distance_matrix,
)
from pipeline.activity.distributions import symbol_counts, witten_bell


def _segment_dists(rng, probs, m, n=60):
    return np.stack([witten_bell(symbol_counts(rng.choice(9, n, p=probs))) for _ in range(m)])


def test_indoor_separates_sitting_from_walking():
    rng = np.random.default_rng(0)
    sit = _segment_dists(rng, [0.9] + [0.0125] * 8, 8)
    walk = _segment_dists(rng, [0.05, 0.5, 0.3, 0.05, 0.02, 0.02, 0.02, 0.02, 0.02], 7)
    dists = np.concatenate([sit, walk])
    for kwargs in ({"n_clusters": 2}, {"threshold": 3.0}):
        cl = cluster_distributions(dists, **kwargs)
        assert cl.n_clusters == 2
        np.testing.assert_array_equal(cl.labels, [0] * 8 + [1] * 7)
    np.testing.assert_allclose(cl.prototypes[0], sit.mean(axis=0))
    labels, d = assign_distributions(np.stack([sit[0], walk[-1]]), cl.prototypes)
    np.testing.assert_array_equal(labels, [0, 1])
    assert np.all(d >= 0)


def test_threshold_zero_keeps_everything_apart():
    rng = np.random.default_rng(1)
    dists = _segment_dists(rng, np.full(9, 1 / 9), 5)
    assert cluster_distributions(dists, threshold=1e-9).n_clusters == 5
    with pytest.raises(ValueError):
        cluster_distributions(dists)
    with pytest.raises(ValueError):
        cluster_distributions(dists, threshold=1.0, n_clusters=2)


def test_arclength_resample_of_straight_line_is_exact():
    rng = np.random.default_rng(2)
    u = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, 15)]))
    a, b = np.array([1.0, 2.0]), np.array([7.0, -1.0])
    xy = a + u[:, None] * (b - a)
    out = resample_track_arclength(xy, 20)
    np.testing.assert_allclose(out, a + np.linspace(0, 1, 20)[:, None] * (b - a), atol=1e-9)


def test_arclength_resample_equidistant_on_arc():
    th = np.sort(np.random.default_rng(3).uniform(0, np.pi / 2, 30))
    th = np.concatenate([[0.0], th, [np.pi / 2]])
    xy = 5.0 * np.stack([np.cos(th), np.sin(th)], axis=1)
    out = resample_track_arclength(xy, 20)
    steps = np.hypot(*np.diff(out, axis=0).T)
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-3)
    np.testing.assert_allclose(np.hypot(*out.T), 5.0, atol=1e-3)
    assert steps.sum() == pytest.approx(5.0 * np.pi / 2, rel=1e-3)


def test_arclength_resample_sparse_uneven_points():
    # Few, unevenly spaced points: equal steps along the spline need the arc-length
    # inversion, not equal steps of the chord-length parameter.
    # (Uniform chord-parameter sampling is off by ~4 % here.)
    th = np.array([0.0, 0.1, 0.25, 1.1, np.pi / 2])
    xy = 3.0 * np.stack([np.cos(th), np.sin(th)], axis=1)
    out = resample_track_arclength(xy, 20)
    steps = np.hypot(*np.diff(out, axis=0).T)
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-3)
    np.testing.assert_allclose(out[[0, -1]], xy[[0, -1]], atol=1e-12)


def test_single_point_track():
    out = resample_track_arclength(np.array([[1.0, 1.0], [1.0, 1.0]]), 20)
    np.testing.assert_array_equal(out, np.ones((20, 2)))


def test_mean_point_distance_closed_form():
    a = np.stack([np.linspace(0, 10, 20), np.zeros(20)], axis=1)
    assert mean_point_distance(a, a + np.array([0.0, 1.0])) == pytest.approx(1.0)
    # Reversed straight track: mean |x_i - (10 - x_i)| = mean |2 x_i - 10| over 20 points.
    expected = np.mean(np.abs(2 * np.linspace(0, 10, 20) - 10))
    assert mean_point_distance(a, a[::-1]) == pytest.approx(expected)
    d = track_distance_matrix(np.stack([a, a + np.array([0.0, 1.0]), a[::-1]]))
    assert d[0, 1] == pytest.approx(1.0) and d[0, 2] == pytest.approx(expected)
    assert math.isclose(d[1, 0], d[0, 1])


def test_track_distances_in_blocks_are_the_same_bits(monkeypatch):
    import pipeline.activity.clustering as clustering

    t = np.random.default_rng(2).normal(size=(53, 20, 2)) * 10
    diff = t[:, None] - t[None]
    whole = np.sqrt((diff**2).sum(axis=-1)).mean(axis=-1)
    for block in (1, 7 * 53 * 40, 1 << 22):  # one row, 7 rows, all rows at a time
        monkeypatch.setattr(clustering, "DISTANCE_BLOCK_ELEMENTS", block)
        assert track_distance_matrix(t).tobytes() == whole.tobytes()


def test_outdoor_separates_routes_and_directions():
    rng = np.random.default_rng(4)
    tracks = []
    truth = []
    for route in range(3):
        for _ in range(5):
            n = int(rng.integers(15, 40))
            s = np.linspace(0, 1, n)
            if route == 0:  # west -> east across the courtyard
                xy = np.stack([10 * s, 5 + rng.normal(0, 0.2) + 0.3 * np.sin(3 * s)], axis=1)
            elif route == 1:  # east -> west (same path, reversed)
                xy = np.stack([10 - 10 * s, np.full(n, 5 + rng.normal(0, 0.2))], axis=1)
            else:  # south -> north
                xy = np.stack([np.full(n, 5 + rng.normal(0, 0.2)), 10 * s], axis=1)
            tracks.append(xy + rng.normal(0, 0.05, xy.shape))
            truth.append(route)
    cl = cluster_tracks(tracks, n_clusters=3)
    np.testing.assert_array_equal(cl.labels, np.repeat([0, 1, 2], 5))
    assert cl.prototypes.shape == (3, 20, 2)
    lab, d = assign_tracks([tracks[0][::-1], tracks[-1]], cl.prototypes)
    np.testing.assert_array_equal(lab, [1, 2])
    assert np.all(d < 1.0)
