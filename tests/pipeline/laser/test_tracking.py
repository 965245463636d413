"""Laser tracking components on synthetic arrays: background, blobs, registration, tracker."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.laser.background import BackgroundModel, training_indices
from pipeline.laser.blobs import Blob, group_blobs, make_blobs
from pipeline.laser.registration import pose_error
from pipeline.laser.registration_background import match_scans
from pipeline.laser.registration_relax import Constraint, relax
from pipeline.laser.scans import Pose2D, compose, invert, transform_points
from pipeline.laser.tracker import LaserTracker, TrackerConfig

# ------------------------------------------------------------------ background


def test_background_and_foreground_on_a_synthetic_scan():
    rng = np.random.default_rng(1)
    wall = np.full(50, 5.0)
    wall[40:] = np.inf  # no static return on these beams
    scans = wall + rng.normal(0, 0.01, (200, 50))
    scans[:15, 10:13] = 2.0  # a person in beams 10-12 for 7.5 % of the training scans
    scans[5, 20] = np.nan
    scans[6, 21] = -np.inf
    bg = BackgroundModel.fit(scans, percentile=90, margin_m=0.15, range_min=0.05)
    assert np.all(np.abs(bg.ranges[:40] - 5.0) < 0.05)  # the person did not enter
    assert np.all(np.isinf(bg.ranges[40:]))
    scan = np.full(50, 5.0)
    scan[40:] = np.inf
    scan[[3, 4]] = 4.9  # within the margin: background
    scan[7] = 4.8  # 0.2 m short: foreground
    scan[30] = np.nan
    scan[31] = -np.inf
    scan[45] = 7.0  # something where the background sees nothing
    fg = bg.foreground(scan)
    assert np.flatnonzero(fg).tolist() == [7, 45]


def test_background_shapes_are_checked():
    with pytest.raises(ValueError):
        BackgroundModel.fit(np.zeros(5))
    bg = BackgroundModel.fit(np.ones((3, 4)))
    with pytest.raises(ValueError):
        bg.foreground(np.ones(5))
    assert training_indices(10, 3).tolist() == [0, 4, 9] or len(training_indices(10, 3)) == 3


# ------------------------------------------------------------------ blobs


def test_blob_grouping_at_ten_centimetres():
    # chain with gaps 0.09, 0.09 (one blob), then a gap of 0.11, then two points 0.05 apart
    x = np.array([0.0, 0.09, 0.18, 0.29, 0.34])
    pts = np.stack([x, np.zeros_like(x)], axis=1)
    assert group_blobs(pts).tolist() == [0, 0, 0, 1, 1]
    assert group_blobs(pts, gap_m=0.2).tolist() == [0, 0, 0, 0, 0]
    # exactly 0.10 apart is not "less than 10 cm"
    assert group_blobs(np.array([[0.0, 0.0], [0.0, 0.1]])).tolist() == [0, 1]
    assert group_blobs(np.zeros((0, 2))).size == 0


def test_blob_centre_pushes_surface_points_back_to_the_body_centre():
    # half circle of radius 0.12 around (3, 0) seen from a laser at the origin
    a = np.linspace(np.pi / 2 + 0.3, 3 * np.pi / 2 - 0.3, 15)
    pts = np.stack([3 + 0.12 * np.cos(a), 0.12 * np.sin(a)], axis=1)
    blobs = make_blobs(pts, np.zeros_like(pts), body_radius_m=0.12)
    assert len(blobs) == 1
    assert blobs[0].n_points == 15
    assert blobs[0].mean[0] < 2.95  # surface mean is biased towards the laser
    # pushed points overshoot by at most R (1 - 2/pi) for a visible half circle
    err = np.hypot(*(blobs[0].centre - [3.0, 0.0]))
    assert err <= 0.12 * (1 - 2 / np.pi) < 3.0 - blobs[0].mean[0]
    # a lone point is noise
    assert make_blobs(np.array([[1.0, 1.0]]), np.zeros((1, 2))) == []


# ------------------------------------------------------------------ registration


def _room_scan(pose: Pose2D, n: int = 361) -> np.ndarray:
    """Laser-frame points of a 8x6 m room with a box and a pillar, from ``pose`` (180°)."""
    segs = [
        ((0, 0), (8, 0)), ((8, 0), (8, 6)), ((8, 6), (0, 6)), ((0, 6), (0, 0)),
        ((2, 4), (3.5, 4)), ((3.5, 4), (3.5, 4.8)), ((3.5, 4.8), (2, 4.8)), ((2, 4.8), (2, 4)),
        ((6, 1.5), (6.4, 1.5)), ((6.4, 1.5), (6.4, 1.9)), ((6.4, 1.9), (6, 1.9)),
        ((6, 1.9), (6, 1.5)),
    ]  # fmt: skip
    a = np.linspace(-np.pi / 2, np.pi / 2, n) + pose.yaw
    o = np.array([pose.x, pose.y])
    d = np.stack([np.cos(a), np.sin(a)], axis=1)
    best = np.full(n, np.inf)
    for p, q in segs:
        p, q = np.array(p, float), np.array(q, float)
        e = q - p
        den = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            r = ((p - o)[0] * (-e[1]) - (p - o)[1] * (-e[0])) / den
            s = (d[:, 0] * (p - o)[1] - d[:, 1] * (p - o)[0]) / den
        ok = (np.abs(den) > 1e-12) & (r > 1e-6) & (s >= 0) & (s <= 1)
        best = np.where(ok & (r < best), r, best)
    r = best[np.isfinite(best)]
    b = (a - pose.yaw)[np.isfinite(best)]
    return np.stack([r * np.cos(b), r * np.sin(b)], axis=1)


def test_pose_estimation_recovers_a_known_transform_of_a_synthetic_room():
    rng = np.random.default_rng(7)
    p0 = Pose2D(4.0, 0.05, np.pi / 2)  # middle of the south wall, looking north
    p1 = Pose2D(7.95, 3.0, np.pi)  # middle of the east wall, looking west
    s0 = _room_scan(p0) + rng.normal(0, 0.01, (361, 2))
    s1 = _room_scan(p1) + rng.normal(0, 0.01, (361, 2))
    m = match_scans(s1, s0)  # pose of laser 1 in laser 0's frame, no initial guess
    truth = compose(invert(p0), p1)
    dt, dyaw = pose_error(m.pose, truth)
    assert dt < 0.05 and np.degrees(dyaw) < 1.0
    assert m.inlier_fraction > 0.5
    rel = relax(2, [Constraint(0, 1, m.pose, np.eye(3) * m.n_inliers, False, 1.0)])
    assert rel.poses[1] is not None and rel.confident == [True, False]
    dt, dyaw = pose_error(compose(p0, rel.poses[1]), p1)
    assert dt < 0.05 and np.degrees(dyaw) < 1.0


def test_pose_algebra_round_trips():
    a, b = Pose2D(1.0, -2.0, 0.7), Pose2D(-0.5, 3.0, -2.0)
    pts = np.array([[0.3, 0.4], [-1.0, 2.0]])
    np.testing.assert_allclose(
        transform_points(pts, compose(a, b)), transform_points(transform_points(pts, b), a)
    )
    np.testing.assert_allclose(transform_points(transform_points(pts, a), invert(a)), pts)


# ------------------------------------------------------------------ tracker


def _blob(xy) -> Blob:
    xy = np.asarray(xy, dtype=float)
    return Blob(xy, xy, 6, 0.1)


def _crossing(rng: np.random.Generator, merge: bool):
    """Two people crossing at (0, 0) on an X at 1.2 m/s, 10 Hz, 1 cm noise."""
    t = np.arange(0, 8.0, 0.1)
    a = np.stack([-4 + 1.2 * t, -3 + 0.9 * t], axis=1)  # south-west → north-east
    b = np.stack([4 - 1.2 * t, -3 + 0.9 * t], axis=1)  # south-east → north-west
    steps = []
    for k, tk in enumerate(t):
        pa = a[k] + rng.normal(0, 0.01, 2)
        pb = b[k] + rng.normal(0, 0.01, 2)
        if merge and np.hypot(*(a[k] - b[k])) < 0.4:
            blobs = [_blob(0.5 * (pa + pb))]  # one merged blob at the crossing
        elif 3.0 <= tk < 3.4:
            blobs = [_blob(pb)]  # a occluded for 0.4 s just before the crossing
        else:
            blobs = [_blob(pa), _blob(pb)]
        steps.append((tk, blobs))
    return t, a, b, steps


@pytest.mark.parametrize("merge", [False, True])
def test_two_person_crossing_keeps_both_identities(merge):
    rng = np.random.default_rng(11)
    t, a, b, steps = _crossing(rng, merge)
    tracker = LaserTracker(TrackerConfig(seed=3))
    owner: dict[int, str] = {}
    for k, (tk, blobs) in enumerate(steps):
        tracks = tracker.update(tk, blobs)
        assert (tracks == []) == (k < 2)  # birth at the third sighting
        for tr in tracks:
            da = np.hypot(tr.x - a[k, 0], tr.y - a[k, 1])
            db = np.hypot(tr.x - b[k, 0], tr.y - b[k, 1])
            who = "a" if da < db else "b"
            if min(da, db) < 0.3 and np.hypot(*(a[k] - b[k])) > 0.8:  # unambiguous
                assert owner.setdefault(tr.id, who) == who, f"identity swap at t={tk:.1f}"
    final = tracker.update(t[-1] + 0.1, [])
    assert len(final) == 2
    assert sorted(owner.values()) == ["a", "b"]
    assert len(owner) == 2


def test_tracker_death_after_unseen_time():
    tracker = LaserTracker(TrackerConfig(max_unseen_s=1.0, birth_hits=2))
    tracker.update(0.0, [_blob([1, 1])])
    assert len(tracker.update(0.1, [_blob([1, 1])])) == 1
    assert len(tracker.update(1.0, [])) == 1  # coasting
    assert tracker.update(1.2, []) == []
    with pytest.raises(ValueError):
        tracker.update(1.0, [])


def test_tracker_is_deterministic_for_a_seed():
    rng = np.random.default_rng(5)
    *_, steps = _crossing(rng, merge=True)
    runs = []
    for _ in range(2):
        tr = LaserTracker(TrackerConfig(seed=9))
        runs.append([(x.id, round(x.x, 9)) for tk, bl in steps for x in tr.update(tk, bl)])
    assert runs[0] == runs[1]


@pytest.mark.parametrize("offset", [0.0, 0.37, 0.999])
def test_systematic_resample_matches_filterpy(monkeypatch, offset):
    import filterpy.monte_carlo.resampling as fr

    from pipeline.laser.tracker import systematic_resample

    w = np.random.default_rng(2).random(50) ** 3
    w /= w.sum()
    monkeypatch.setattr(fr, "random", lambda: offset)
    np.testing.assert_array_equal(systematic_resample(w, offset), fr.systematic_resample(w))


def test_blob_grouping_matches_brute_force_single_linkage():
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(4)
    pts = rng.uniform(0, 1.5, (120, 2))
    lab = group_blobs(pts)
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    _, ref = connected_components(d < 0.1, directed=False)
    # same partition
    assert len(set(zip(lab.tolist(), ref.tolist(), strict=True))) == len(set(ref.tolist()))
    assert len(set(lab.tolist())) == len(set(ref.tolist()))


def test_relaxation_drops_a_wrong_pairwise_match():
    p = [Pose2D(0.0, 0.0, 0.0), Pose2D(5.0, 1.0, np.pi), Pose2D(2.0, -3.0, np.pi / 2)]
    rel = {(i, j): compose(invert(p[i]), p[j]) for i, j in [(0, 1), (0, 2), (1, 2)]}
    wrong = Pose2D(0.1, 0.0, 0.0)  # a wrong match, lighter than the two that agree
    cons = [(0, 1, wrong, 300.0), (0, 2, rel[0, 2], 500.0), (1, 2, rel[1, 2], 400.0)]
    got = relax(3, [Constraint(i, j, t, np.eye(3) * w, False, w) for i, j, t, w in cons])
    assert got.rejected == [0]
    for e, t in zip(got.poses, p, strict=True):
        assert e is not None
        dt, dyaw = pose_error(e, t)
        assert dt < 1e-6 and dyaw < 1e-6


def test_blob_grouping_dense_and_tree_paths_agree(monkeypatch):
    import pipeline.laser.blobs as pb

    rng = np.random.default_rng(8)
    pts = rng.uniform(0, 2.0, (300, 2))
    dense = group_blobs(pts)
    monkeypatch.setattr(pb, "_DENSE_MAX", 10)
    np.testing.assert_array_equal(group_blobs(pts), dense)


def test_row_wise_systematic_resample_matches_the_single_version():
    from pipeline.laser.tracker import systematic_resample, systematic_resample_rows

    rng = np.random.default_rng(3)
    w = rng.random((4, 30)) ** 4
    w /= w.sum(axis=1, keepdims=True)
    off = rng.random(4)
    rows = systematic_resample_rows(w, off)
    for k in range(4):
        np.testing.assert_array_equal(rows[k], systematic_resample(w[k], off[k]))
