"""Scoring predicted left-luggage reports against the truth."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.events.left_luggage import detect_left_luggage
from pipeline.events.scoring import (
    luggage_xy_error_m,
    match_luggage,
    score_events,
    score_left_luggage,
)

TRUTH = {
    "events": [
        {"type": "warning", "frame": 2825, "luggage_id": 100, "owner_id": 10},
        {"type": "alarm", "frame": 2843, "luggage_id": 100, "owner_id": 10},
    ],
    "luggage": [{"id": 100, "xy": [0.22, -0.44]}],
    "persons_involved": 1,
}


def pred(events, xy=(0.11, -0.22), lid=3, persons=1):
    return {
        "events": [{"type": t, "frame": f, "luggage_id": lid, "owner_id": 1} for t, f in events],
        "luggage": [{"id": lid, "xy": list(xy)}],
        "persons_involved": persons,
    }


def test_paper_s1_result_against_truth() -> None:
    scores = score_left_luggage(pred([("warning", 2834), ("alarm", 2848)]), TRUTH)
    assert scores["events"] == {
        "matched": [
            {"type": "warning", "frame": 2834, "gt_frame": 2825, "error_frames": 9},
            {"type": "alarm", "frame": 2848, "gt_frame": 2843, "error_frames": 5},
        ],
        "missed": 0,
        "false": 0,
        "max_abs_error_frames": 9,
    }
    assert scores["luggage_xy_error_m"] == pytest.approx(np.hypot(0.11, 0.22))
    assert scores["persons_involved"] == {"detected": 1, "truth": 1}


def test_luggage_farther_than_one_metre_does_not_match() -> None:
    scores = score_events(pred([("warning", 2825)], xy=(1.5, -0.44)), TRUTH)
    assert scores == {"matched": [], "missed": 2, "false": 1, "max_abs_error_frames": None}
    assert luggage_xy_error_m(pred([], xy=(1.5, -0.44)), TRUTH) == pytest.approx(1.28)


def test_types_must_agree_and_extras_are_false() -> None:
    scores = score_events(pred([("alarm", 2825), ("alarm", 2840), ("alarm", 2900)]), TRUTH)
    assert [(m["type"], m["error_frames"]) for m in scores["matched"]] == [("alarm", -3)]
    assert (scores["missed"], scores["false"]) == (1, 2)


def test_one_to_one_luggage_matching_and_id_fallback() -> None:
    truth = {"luggage": [{"id": "a", "xy": [0, 0]}, {"id": "b", "xy": [0.5, 0]}], "events": []}
    p = {"luggage": [{"id": 1, "xy": [0.45, 0]}, {"id": 2, "xy": [0.1, 0]}], "events": []}
    assert match_luggage(p, truth) == {1: "b", 2: "a"}
    no_xy_truth = {"events": [{"type": "alarm", "frame": 5, "luggage_id": 9, "owner_id": 1}]}
    no_xy_pred = {"events": [{"type": "alarm", "frame": 6, "luggage_id": 9, "owner_id": 4}]}
    assert score_events(no_xy_pred, no_xy_truth)["matched"][0]["error_frames"] == 1
    assert luggage_xy_error_m(no_xy_pred, no_xy_truth) is None


def test_pipeline_report_scores_perfectly_on_its_scene(make_tracks, pw) -> None:
    f = np.arange(2000)
    x = pw(f, [(200, 0.5), (700, 20.5)])
    lf = np.arange(100, 2000)
    tracks = make_tracks(
        {
            1: ("human", f, np.stack([0.3 + x, np.full_like(x, -0.5)], axis=1)),
            7: ("luggage", lf, np.tile([0.3, -0.5], (lf.size, 1))),
        }
    )
    report = detect_left_luggage(tracks).to_dict()
    truth = {
        "events": [
            {"type": "warning", "frame": 988, "luggage_id": 42, "owner_id": 5},
            {"type": "alarm", "frame": 1013, "luggage_id": 42, "owner_id": 5},
        ],
        "luggage": [{"id": 42, "xy": [0.3, -0.5]}],
        "persons_involved": 1,
    }
    scores = score_left_luggage(report, truth)
    assert scores["events"]["max_abs_error_frames"] == 0
    assert (scores["events"]["missed"], scores["events"]["false"]) == (0, 0)
    assert scores["luggage_xy_error_m"] == pytest.approx(0.0, abs=1e-12)


def test_scene_types_scored_per_type_and_left_luggage_unchanged() -> None:
    from pipeline.events.scoring import score_event_types

    truth = {
        "event_types": ["warning", "alarm", "loitering", "theft", "meeting"],
        "events": [
            {"type": "alarm", "frame": 2000, "luggage_id": 101, "owner_id": 1},
            {"type": "loitering", "frame": 1500, "person_id": 1, "xy": [0, 0]},
            {"type": "theft", "frame": 700, "luggage_id": 101, "person_id": 2, "xy": [0, 0]},
        ],
        "luggage": [{"id": 101, "xy": [0.0, 0.0]}],
        "persons_involved": 1,
    }
    pred = {
        "events": [
            {"type": "alarm", "frame": 2003, "luggage_id": 7, "owner_id": 3},
            {"type": "loitering", "frame": 1540, "person_id": 9, "xy": [3, 3]},
            {"type": "theft", "frame": 702, "luggage_id": 7, "person_id": 4, "xy": [5.0, 0]},
            {"type": "meeting", "frame": 100, "person_ids": [3, 4]},
        ],
        "luggage": [{"id": 7, "xy": [0.1, 0.0]}],
        "persons_involved": 1,
    }
    ll = score_left_luggage(pred, truth)["events"]
    assert [m["error_frames"] for m in ll["matched"]] == [3] and ll["false"] == 0
    st = score_event_types(pred, truth)
    assert set(st) == {"loitering", "theft", "meeting"}
    assert st["loitering"]["detected"] == 1 and st["loitering"]["matched"][0]["error_frames"] == 40
    # the theft is 5 m from the true bag: a false one and a missed one
    assert (st["theft"]["detected"], st["theft"]["missed"], st["theft"]["false"]) == (0, 1, 1)
    assert (st["meeting"]["truth"], st["meeting"]["false"]) == (0, 1)
    # outside the 10 s window: no match
    late = {"events": [{"type": "loitering", "frame": 1500 + 251, "person_id": 9}]}
    assert score_event_types(late, truth)["loitering"]["missed"] == 1
    assert score_event_types(pred, {"events": []}) == {}  # format 1 truth: no scene types
