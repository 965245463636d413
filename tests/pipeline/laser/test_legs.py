"""Leg detection and the leg-pairing tracker on exact ray-cast shins (closed-form cases)."""

from __future__ import annotations

import numpy as np
import pytest

from contracts.errors import VigilError
from pipeline.config_model import override
from pipeline.laser.legs import LegTracker, LegTrackerConfig
from pipeline.laser.legs_detect import LegDetectorConfig, detect_legs
from pipeline.laser.run import LaserPipelineConfig, _make_tracker
from pipeline.laser.tracker import LaserTracker

R = 0.055  # shin radius, m
LASERS = (np.array([0.0, 0.0]), np.array([8.0, 0.0]))
BEAMS = np.deg2rad(np.arange(-90.0, 90.0, 0.5))  # 0.5° beams, laser frame


def cast(origin: np.ndarray, yaw: float, legs: list[np.ndarray]) -> np.ndarray:
    """Points where the 0.5° beams of a laser at ``origin`` facing ``yaw`` first hit the
    circles of radius ``R`` centred at ``legs`` (exact ray/circle intersection; the
    nearer circle hides the farther)."""
    d = np.stack([np.cos(BEAMS + yaw), np.sin(BEAMS + yaw)], axis=1)  # (B, 2)
    best = np.full(len(BEAMS), np.inf)
    for c in legs:
        oc = c - origin
        b = d @ oc
        disc = b * b - (oc @ oc - R * R)
        ok = disc >= 0
        t = np.where(ok, b - np.sqrt(np.where(ok, disc, 0.0)), np.inf)
        best = np.minimum(best, np.where(t > 0, t, np.inf))
    hit = np.isfinite(best)
    return origin + best[hit, None] * d[hit]


def scan_legs(legs: list[np.ndarray], lasers=LASERS) -> tuple[np.ndarray, np.ndarray]:
    """``(points (N, 2), origins (N, 2))`` of the step: the lasers face each other."""
    pts, org = [], []
    for k, o in enumerate(lasers):
        p = cast(o, 0.0 if k == 0 else np.pi, legs)
        pts.append(p)
        org.append(np.broadcast_to(o, p.shape))
    return np.concatenate(pts), np.concatenate(org)


def run(tracker: LegTracker, steps: list[list[np.ndarray]], lasers=LASERS, dt: float = 0.1):
    """Tracks after every step of leg positions ``steps`` (10 Hz)."""
    out = []
    for i, legs in enumerate(steps):
        p, o = scan_legs(legs, lasers)
        out.append(tracker.update(i * dt, detect_legs(p, o, tracker.config.detector)))
    return out


def walker(start: np.ndarray, v: np.ndarray, n: int, lateral: float = 0.15, dt: float = 0.1):
    """Two shins ``lateral`` m either side of a centre walking at ``v`` (m/s)."""
    side = np.array([-v[1], v[0]]) / np.hypot(*v) * lateral
    return [[start + v * i * dt + side, start + v * i * dt - side] for i in range(n)]


def test_two_leg_arcs_are_two_legs_at_their_centres():
    a, b = np.array([3.0, 0.15]), np.array([3.0, -0.15])
    p, o = scan_legs([a, b], LASERS[:1])
    dets = detect_legs(p, o)
    assert [d.n_legs for d in dets] == [1, 1]
    got = sorted((d.centre for d in dets), key=lambda c: c[1])
    # pushed surface mean of a visible arc: within 0.36 R of the centre (blobs docstring)
    np.testing.assert_allclose(got[0], b, atol=0.36 * R)
    np.testing.assert_allclose(got[1], a, atol=0.36 * R)
    # seen from both sides, the front and back arcs of each shin give one centre
    p2, o2 = scan_legs([a, b])
    dets2 = detect_legs(p2, o2)
    assert len(dets2) == 2
    for d in dets2:
        assert min(np.hypot(*(d.centre - a)), np.hypot(*(d.centre - b))) < 0.01


def test_touching_shins_are_a_pair_and_wide_objects_no_leg():
    p, o = scan_legs([np.array([3.0, 0.06]), np.array([3.0, -0.06])], LASERS[:1])
    (det,) = detect_legs(p, o)
    assert det.n_legs == 2 and 0.15 < det.width_m <= 0.5
    wall = np.stack([np.full(30, 3.0), np.linspace(-0.5, 0.5, 30)], axis=1)
    assert detect_legs(wall, np.zeros_like(wall)) == []
    assert detect_legs(np.zeros((0, 2)), np.zeros((0, 2))) == []
    with pytest.raises(ValueError):
        detect_legs(np.zeros((3, 2)), np.zeros((2, 2)))


def test_walking_leg_pair_is_one_person_at_the_midpoint():
    steps = walker(np.array([3.0, -1.5]), np.array([0.0, 1.2]), 25)
    hist = run(LegTracker(), steps)
    assert all(len(h) <= 1 for h in hist)
    (last,) = hist[-1]
    mid = 0.5 * (steps[-1][0] + steps[-1][1])
    assert np.hypot(last.x - mid[0], last.y - mid[1]) < 0.05
    assert abs(last.vy - 1.2) < 0.3 and abs(last.vx) < 0.3
    assert {t.id for h in hist for t in h} == {last.id}


def test_two_people_side_by_side_are_two():
    a = walker(np.array([3.0, -1.5]), np.array([0.0, 1.2]), 25)
    b = walker(np.array([4.0, -1.5]), np.array([0.0, 1.2]), 25)
    hist = run(LegTracker(), [la + lb for la, lb in zip(a, b, strict=True)])
    assert len(hist[-1]) == 2
    xs = sorted(t.x for t in hist[-1])
    np.testing.assert_allclose(xs, [3.0, 4.0], atol=0.05)
    assert len({t.id for h in hist for t in h}) == 2


def test_people_crossing_keep_their_identities():
    # two people walk towards each other 0.55 m apart (legs 0.15 m either side of the centre line):
    # the joint assignment keeps each person's legs
    a = walker(np.array([3.0, -2.0]), np.array([0.0, 1.2]), 35)
    b = walker(np.array([3.55, 2.0]), np.array([0.0, -1.2]), 35)
    hist = run(LegTracker(), [la + lb for la, lb in zip(a, b, strict=True)])
    assert len({t.id for h in hist for t in h}) == 2
    end = {t.id: t.y for t in hist[-1]}
    first = {t.id: t.y for t in hist[5]}
    for i, y0 in first.items():
        assert np.sign(end[i] - y0) == (1 if y0 < 0 else -1)  # each kept its direction


def test_one_leg_hidden_keeps_the_track():
    # walking away from laser 1 alone: legs one behind the other along the beam, so the
    # rear leg is hidden for steps 10-17; the person stays one track, observed
    n = 30
    steps = walker(np.array([2.0, 1.0]), np.array([0.0, -0.0001 - 1.0]), n)
    for i in range(10, 18):
        c = 0.5 * (steps[i][0] + steps[i][1])
        u = 0.15 * c / np.hypot(*c)  # along the beam of laser 1
        steps[i] = [c - u, c + u]
    one = (LASERS[0],)
    p, _ = scan_legs(steps[12], one)
    assert len(detect_legs(p, np.zeros_like(p))) == 1  # the rear leg is hidden
    hist = run(LegTracker(), steps, one)
    ids = [[t.id for t in h] for h in hist[5:]]
    assert all(i == ids[0] and len(i) == 1 for i in ids)
    assert all(h[0].observed for h in hist[10:18])
    for i in range(10, 18):
        c = 0.5 * (steps[i][0] + steps[i][1])
        assert np.hypot(hist[i][0].x - c[0], hist[i][0].y - c[1]) < 0.15


def test_both_legs_hidden_coasts_then_reassociates():
    steps = walker(np.array([3.0, -1.5]), np.array([0.0, 1.2]), 30)
    hidden = [s if not 12 <= i < 17 else [] for i, s in enumerate(steps)]
    hist = run(LegTracker(), hidden)
    assert all(len(h) == 1 for h in hist[5:])
    assert len({t.id for h in hist for t in h}) == 1
    assert not any(h[0].observed for h in hist[12:17]) and hist[20][0].observed


def test_static_table_legs_are_no_person():
    # one table leg (or two, 0.4 m apart: paired, but never moving) for 10 s
    for legs in ([np.array([3.0, 0.5])], [np.array([3.0, 0.2]), np.array([3.0, -0.2])]):
        hist = run(LegTracker(), [legs] * 100)
        assert all(h == [] for h in hist)
    # a person standing still from the start (shins 0.2 m apart) is one, after 0.5 s
    stand = [[np.array([3.0, 0.1]), np.array([3.0, -0.1])]] * 30
    hist = run(LegTracker(), stand)
    assert [len(h) for h in hist] == [0] * 5 + [1] * 25
    # a moving single leg-sized object that is never paired is no person either
    lone = [[np.array([3.0, -1.5 + 0.12 * i])] for i in range(25)]
    assert all(h == [] for h in run(LegTracker(), lone, LASERS[:1]))


def test_tracker_is_deterministic_and_time_checked():
    steps = walker(np.array([3.0, -1.5]), np.array([0.0, 1.2]), 20)
    a = [[(t.id, t.x, t.y) for t in h] for h in run(LegTracker(LegTrackerConfig(seed=3)), steps)]
    b = [[(t.id, t.x, t.y) for t in h] for h in run(LegTracker(LegTrackerConfig(seed=3)), steps)]
    assert a == b
    tr = LegTracker()
    tr.update(1.0, [])
    with pytest.raises(ValueError, match="backwards"):
        tr.update(0.5, [])


def test_pipeline_config_chooses_the_tracker():
    assert isinstance(_make_tracker(LaserPipelineConfig()), LaserTracker)
    cfg = override(LaserPipelineConfig(), {"tracker_model": "legs", "legs": {"gate_m": 0.4}}, "x")
    tr = _make_tracker(cfg)
    assert isinstance(tr, LegTracker) and tr.config.gate_m == 0.4
    assert isinstance(tr.config.detector, LegDetectorConfig)
    with pytest.raises(VigilError, match="tracker_model"):
        override(LaserPipelineConfig(), {"tracker_model": "knees"}, "x")


def test_pipeline_step_feeds_leg_detections_to_the_leg_tracker():
    # run.py's per-step hook: with tracker_model legs the step's points become leg
    # detections (not waist blobs) and the rows written are the person's midpoint
    from pipeline.laser.run import _tracker_step

    cfg = override(LaserPipelineConfig(), {"tracker_model": "legs"}, "x")
    tracker = _make_tracker(cfg)
    steps = walker(np.array([3.0, -1.5]), np.array([0.0, 1.2]), 25)
    rows = []
    for i, legs in enumerate(steps):
        p, o = scan_legs(legs)
        rows.append(_tracker_step(tracker, cfg, 0.1 * i, [p], [o]))
    assert {r[0] for step in rows for r in step} == {1}
    _, x, y, observed = rows[-1][0]
    mid = 0.5 * (steps[-1][0] + steps[-1][1])
    assert observed and np.hypot(x - mid[0], y - mid[1]) < 0.05
