"""Closed-form cases of the laser scorer's building blocks."""

from __future__ import annotations

from bench.score_laser import (
    MIN_EDGE_ACTIVITY_S,
    MOTION_CLASSES,
    _by_type,
    match_boundaries,
    match_pairs,
    prf,
    truth_change_points,
    truth_change_types,
)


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


def test_change_types_name_the_longest_raw_labels_on_each_side():
    seq = [
        ("play", 0.0, 100.0),
        ("fetch", 100.0, 108.0),
        ("wait", 108.0, 110.0),  # the serve joins the play after it: not named
        ("play", 110.0, 200.0),
        ("wait", 200.0, 212.0),  # the other player's wait while the partner fetches
        ("play", 212.0, 300.0),
    ]
    acts = [{"id": 3, "label": a, "t_start": t0, "t_end": t1} for a, t0, t1 in seq]
    typed = truth_change_types(acts, classes=MOTION_CLASSES, min_duration_s=5.0)
    assert typed[3] == [
        (100.0, "play→fetch"),
        (108.0, "fetch→play"),
        (200.0, "play→wait"),
        (212.0, "wait→play"),
    ]


def test_an_edge_activity_shorter_than_two_steps_is_no_change():
    # a corridor waiter: 3-s walk in from the door (a real change), a wait, then a 0.6-s
    # step out of the door: the track ends with it, the change is not counted
    acts = [
        {"id": 5, "label": "walk", "t_start": 60.9, "t_end": 63.8},
        {"id": 5, "label": "wait", "t_start": 63.8, "t_end": 74.3},
        {"id": 5, "label": "leave", "t_start": 74.3, "t_end": 74.9},
    ]
    kw = {"classes": MOTION_CLASSES, "min_duration_s": 5.0}
    assert truth_change_points(acts, **kw)[5] == [63.8, 74.3]
    assert truth_change_points(acts, **kw, edge_duration_s=MIN_EDGE_ACTIVITY_S)[5] == [63.8]
    assert truth_change_points(acts, **kw, edge_duration_s=5.0)[5] == []  # walk too


def test_per_type_report_counts_hits_misses_and_false_boundaries_by_activity():
    assert match_pairs([10, 20, 30], [11, 12, 26, 50], tol=5.0) == [(0, 0), (2, 2)]
    hits = [("play→fetch", True), ("fetch→play", False), ("play→fetch", False)]
    acts = {1: [(0.0, 100.0, "play"), (100.0, 102.0, "wait"), (102.0, 150.0, "play")]}
    rep = _by_type(hits, [(1, 50.0), (1, 101.0), (1, 160.0)], acts, unmapped_fp=2)
    assert rep["boundaries"] == {
        "play→fetch": {"truth": 2, "hit": 1, "missed": 1},
        "fetch→play": {"truth": 1, "hit": 0, "missed": 1},
    }
    assert rep["false_boundaries"] == {
        "no activity": 1, "play": 1, "unmapped track": 2, "wait (<5 s)": 1,
    }  # fmt: skip


def test_a_run_of_short_activities_lasting_the_minimum_segment_is_a_segment():
    # after a rest: a 3.5-s walk back to the table and the 2-s serve (5.5 s together),
    # then play; the 2-s walk to the rest spot before it stays a transition
    seq = [
        ("play", 0.0, 100.0),
        ("walk", 100.0, 102.0),
        ("stand", 102.0, 130.0),
        ("walk", 130.0, 133.5),
        ("wait", 133.5, 135.5),
        ("play", 135.5, 200.0),
    ]
    acts = [{"id": 4, "label": a, "t_start": t0, "t_end": t1} for a, t0, t1 in seq]
    kw = {"classes": MOTION_CLASSES, "min_duration_s": 5.0}
    assert truth_change_points(acts, **kw)[4] == [100.0, 130.0]
    typed = truth_change_types(acts, **kw, long_transitions=True)
    assert typed[4] == [(100.0, "play→stand"), (130.0, "stand→walk"), (135.5, "walk→play")]
