"""Closed-form cases of the laser scorer's building blocks."""

from __future__ import annotations

from bench.score_laser import MOTION_CLASSES, match_boundaries, prf, truth_change_points


def test_boundary_matching_is_one_to_one_within_tolerance():
    # truth 10, 20, 30; predicted 11 (match 10), 12 (second near 10: FP), 26 (|Δ|=4 → 30),
    # 50 (FP) → TP 2, FP 2, FN 1 (20)
    assert match_boundaries([10, 20, 30], [11, 12, 26, 50], tol=5.0) == (2, 2, 1)
    assert match_boundaries([], [1.0]) == (0, 1, 0)
    assert match_boundaries([1.0], []) == (0, 0, 1)
    s = prf(2, 2, 1)
    assert s["precision"] == 0.5 and s["recall"] == 2 / 3 and s["F1"] == 4 / 7
    assert prf(0, 0, 0)["F1"] is None


def test_truth_change_points_classes_and_short_interior_activities():
    acts = [
        {"id": 1, "label": "walk", "t_start": 0.0, "t_end": 2.0},  # short but first: kept
        {"id": 1, "label": "sit", "t_start": 2.0, "t_end": 50.0},
        {"id": 1, "label": "wait", "t_start": 50.0, "t_end": 52.0},  # same class as sit
        {"id": 1, "label": "walk", "t_start": 52.0, "t_end": 54.0},  # short interior
        {"id": 1, "label": "sit", "t_start": 54.0, "t_end": 90.0},
        {"id": 1, "label": "leave", "t_start": 90.0, "t_end": 95.0},
        {"id": 2, "label": "walk", "t_start": 5.0, "t_end": 9.0},
        {"id": 2, "label": "walk", "t_start": 12.0, "t_end": 20.0},  # not contiguous
    ]
    raw = truth_change_points(acts)
    assert raw[1] == [2.0, 50.0, 52.0, 54.0, 90.0]
    assert raw[2] == []
    cls = truth_change_points(acts, classes=MOTION_CLASSES, min_duration_s=5.0)
    assert cls[1] == [2.0, 90.0]  # the 2-s walk between two sits is absorbed


def test_short_transitions_are_dated_at_the_end_of_the_activity_before():
    seq = [  # a ping-pong player: a rest between games, then a fetch
        ("play", 0.0, 100.0),
        ("walk", 100.0, 102.0),  # to the rest spot (short)
        ("stand", 102.0, 130.0),  # rest
        ("walk", 130.0, 133.5),  # to the other end (short) ...
        ("wait", 133.5, 135.5),  # ... and the serve (short): one 5.5-s transition
        ("play", 135.5, 200.0),
        ("wait", 200.0, 202.0),  # a serve between two stretches of play: no change
        ("play", 202.0, 260.0),
        ("fetch", 260.0, 271.0),  # a fetch (long), then the serve (short)
        ("wait", 271.0, 273.0),
        ("play", 273.0, 300.0),
    ]
    acts = [{"id": 7, "label": a, "t_start": t0, "t_end": t1} for a, t0, t1 in seq]
    cps = truth_change_points(acts, classes=MOTION_CLASSES, min_duration_s=5.0)
    assert cps[7] == [100.0, 130.0, 260.0, 271.0]
    # without absorption every class change counts
    assert truth_change_points(acts, classes=MOTION_CLASSES)[7] == [
        100.0, 102.0, 130.0, 133.5, 135.5, 200.0, 202.0, 260.0, 271.0, 273.0,
    ]  # fmt: skip
