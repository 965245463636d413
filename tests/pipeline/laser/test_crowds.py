"""Tracking through crowds on ray-cast circles: merged neighbours, one-laser occlusion,
range-adaptive blob gap."""

from __future__ import annotations

import numpy as np

from pipeline.laser.blobs import make_blobs, split_wide
from pipeline.laser.tracker import LaserTracker, TrackerConfig

STEP = np.deg2rad(0.5)


def _cast(origin, yaw, people, radius=0.22, n=361):
    """World points of a 180° laser at ``origin`` (yaw rad) hitting circles of ``radius``
    at ``people (P, 2)`` (nearest hit per beam; no background)."""
    o = np.asarray(origin, float)
    ang = yaw + np.linspace(-np.pi / 2, np.pi / 2, n)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)  # (B, 2)
    best = np.full(n, np.inf)
    for c in np.asarray(people, float):
        oc = o - c
        b = d @ oc
        disc = b * b - (oc @ oc - radius * radius)
        ok = disc >= 0
        r = np.where(ok, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
        r[r <= 0] = np.inf
        best = np.minimum(best, r)
    hit = np.isfinite(best)
    return o + best[hit, None] * d[hit]


def _step_blobs(lasers, people, factor=1.5):
    pts, org = [], []
    for o, yaw in lasers:
        p = _cast(o, yaw, people)
        pts.append(p)
        org.append(np.broadcast_to(np.asarray(o, float), p.shape))
    return make_blobs(
        np.concatenate(pts), np.concatenate(org), angle_step=STEP, beam_gap_factor=factor
    )


def test_two_people_side_by_side_half_a_metre_apart_stay_two_tracks():
    # walking towards a laser 0.5 m apart (centres), 8 → 3.6 m from it: their near
    # surfaces are 6 cm apart; from ~5.5 m on the beams no longer resolve the gap and
    # every scan gives one merged blob
    lasers = [((12.0, 0.0), np.pi)]
    tracker = LaserTracker(TrackerConfig(seed=1))
    t = np.arange(0, 4.4, 0.1)
    merged = 0
    for tk in t:
        people = np.array([[4.0 + 1.0 * tk, -0.25], [4.0 + 1.0 * tk, 0.25]])
        blobs = _step_blobs(lasers, people)
        merged += len(blobs) == 1
        tracks = tracker.update(tk, blobs)
        if tk >= 0.2:
            assert len(tracks) == 2
            for tr in tracks:
                assert min(np.hypot(tr.x - people[:, 0], tr.y - people[:, 1])) < 0.15
    assert merged >= 15  # the last 1.5 s: one blob for the two
    assert len(tracks) == 2
    ys = sorted(tr.y for tr in tracks)
    assert abs(ys[0] + 0.25) < 0.12 and abs(ys[1] - 0.25) < 0.12
    for tr in tracks:
        assert abs(tr.x - (4.0 + 1.0 * t[-1])) < 0.15
    assert {tr.id for tr in tracks} == {1, 2}  # the two tracks born at the start


def test_a_wide_blob_is_cut_in_two_and_a_single_person_is_not():
    one = _step_blobs([((5.0, 0.0), np.pi)], [[0.0, 0.0]])
    assert len(one) == 1 and split_wide(one[0], 0.4) == [one[0]]
    two = _step_blobs([((5.0, 0.0), np.pi)], [[0.0, -0.25], [0.0, 0.25]])
    assert len(two) == 1
    parts = split_wide(two[0], 0.4)
    assert len(parts) == 2
    assert sorted(round(float(p.centre[1]), 1) for p in parts) == [-0.3, 0.3] or all(
        abs(abs(p.centre[1]) - 0.25) < 0.1 for p in parts
    )


def test_a_person_hidden_from_one_laser_is_kept_by_the_other():
    # A stands still at (-3, 0); B walks slowly across behind A as laser 1 (west) sees
    # it, in front of laser 2 (east): laser 1 loses B for ~1.5 s, laser 2 never does
    lasers = [((-6.0, 0.0), 0.0), ((6.0, 0.0), np.pi)]
    tracker = LaserTracker(TrackerConfig(seed=2))
    t = np.arange(0, 8.0, 0.1)
    ids_b, hidden = set(), 0
    for tk in t:
        b = np.array([1.0, -1.6 + 0.4 * tk])
        people = np.array([[-3.0, 0.0], b])
        hidden += len(_cast((-6.0, 0.0), 0.0, [b])) > 0 and not any(
            np.hypot(*(p - b)) < 0.25 for p in _cast((-6.0, 0.0), 0.0, people)
        )
        tracks = tracker.update(tk, _step_blobs(lasers, people))
        if tk >= 0.3:
            near = [tr for tr in tracks if np.hypot(tr.x - b[0], tr.y - b[1]) < 0.2]
            assert len(near) == 1, f"B lost at t={tk:.1f}"
            ids_b.add(near[0].id)
    assert hidden >= 10  # laser 1 really lost B for a while
    assert len(ids_b) == 1
    assert len(tracks) == 2


def test_range_adaptive_gap_keeps_a_far_person_in_one_blob():
    people = [[20.0, 0.0]]  # 20 m: 0.5° beams land ~17 cm apart on the body
    laser = [((0.0, 0.0), 0.0)]
    assert _step_blobs(laser, people, factor=0.0) == []  # single readings = noise
    far = _step_blobs(laser, people, factor=1.5)
    assert len(far) == 1 and far[0].n_points >= 2
    assert abs(far[0].centre[0] - 20.0) < 0.2
