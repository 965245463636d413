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
