"""Movers in the scorers: distractors of person tracking, counted as ``tracks_on_movers``
(closed-form cases on tiny synthetic sequences)."""

from __future__ import annotations

import numpy as np
import pytest

from bench.metrics import euclidean_distances, tracking_metrics
from bench.movers import (
    assign_to_movers,
    box_movers_block,
    combine_cameras,
    frames_of_movers,
    summarise,
)


def _frames(rows: dict[int, list[tuple[int, float, float]]]) -> dict:
    return {
        f: (np.array([r[0] for r in v], np.int64), np.array([r[1:] for r in v], float))
        for f, v in rows.items()
    }


def _dist(a, b):
    return euclidean_distances(a, b, 0.5)


# a person 1 at x = 0 and a cyclist 9 at x = 3 in frames 0-3; hypothesis 5 follows the
# person, hypothesis 7 the cyclist in frames 1-3
TRUTH = _frames({f: [(1, 0.0, 0.0)] for f in range(4)})
MOVERS = _frames({f: [(9, 3.0, 0.0)] for f in range(4)})
HYP = _frames({0: [(5, 0.1, 0.0)], **{f: [(5, 0.1, 0.0), (7, 3.1, 0.0)] for f in (1, 2, 3)}})


def test_a_track_on_a_cyclist_is_counted_not_a_false_positive():
    m = tracking_metrics(TRUTH, HYP, range(4), _dist, None, MOVERS, {9: "bicycle"})
    assert (m["MOTA"], m["FP"], m["FN"], m["GT"]) == (1.0, 0, 0, 4)
    assert m["tracks_on_movers"] == {
        "bicycle": {"tracks": 1, "matches": 3, "objects": 1, "objects_tracked": 1}
    }
    # without the mover truth, the three boxes on the cyclist are false positives
    old = tracking_metrics(TRUTH, HYP, range(4), _dist)
    assert (old["FP"], old["MOTA"]) == (3, pytest.approx(1 - 3 / 4))
    assert "tracks_on_movers" not in old


def test_no_movers_present_means_no_block():
    m = tracking_metrics(TRUTH, HYP, range(4), _dist, None, {}, {})
    assert "tracks_on_movers" not in m and m["FP"] == 3


def test_joint_assignment_keeps_the_person_of_a_hypothesis_between_them():
    """A pusher at x = 0 with its trolley 0.4 m ahead; one hypothesis at 0.1 m (the
    pusher) and one at 0.45 m (the trolley): the first stays a person match."""
    keep, mover_of = assign_to_movers(
        np.array([[0.0, 0.0]]), np.array([[0.4, 0.0]]), np.array([[0.1, 0.0], [0.45, 0.0]]),
        _dist,
    )  # fmt: skip
    assert keep.tolist() == [True, False] and mover_of.tolist() == [-1, 0]
    # a single hypothesis nearer the trolley than the pusher goes to the trolley (the
    # one-to-one minimal-cost assignment, as MOTChallenge's): the pusher is then missed
    keep, _ = assign_to_movers(
        np.array([[0.0, 0.0]]), np.array([[0.4, 0.0]]), np.array([[0.3, 0.0]]), _dist
    )
    assert keep.tolist() == [False]  # 0.1 m to the trolley beats 0.3 m to the pusher


def test_summarise_counts_per_class():
    matches = [(0, 7, 9), (1, 7, 9), (1, 8, 10), (2, 8, 9)]
    present = {9: "bicycle", 10: "trolley", 11: "trolley"}
    assert summarise(matches, present, ["pushchair"]) == {
        "bicycle": {"tracks": 2, "matches": 3, "objects": 1, "objects_tracked": 1},
        "pushchair": {"tracks": 0, "matches": 0, "objects": 0, "objects_tracked": 0},
        "trolley": {"tracks": 1, "matches": 1, "objects": 2, "objects_tracked": 1},
    }


def test_a_mover_seen_by_two_cameras_is_one_mover():
    """Cyclist 9 tracked by hypothesis 7 of cam3 and by hypothesis 7 of cam1 (different
    trackers), trolley 10 seen only by cam1, untracked: two tracks, two movers."""
    cam3 = ([(0, 7, 9), (1, 7, 9)], {9: "bicycle"})
    cam1 = ([(0, 7, 9)], {9: "bicycle", 10: "trolley"})
    assert combine_cameras({"cam3": cam3, "cam1": cam1}) == {
        "bicycle": {"tracks": 2, "matches": 3, "objects": 1, "objects_tracked": 1},
        "trolley": {"tracks": 0, "matches": 0, "objects": 1, "objects_tracked": 0},
    }


def test_frames_of_movers_keeps_only_movers():
    f = np.array([0, 0, 1, 1])
    ids = np.array([1, 9, 1, 9])
    kind = np.array(["person", "bicycle", "person", "bicycle"])
    frames, classes = frames_of_movers(f, ids, kind, np.arange(8.0).reshape(4, 2))
    assert classes == {9: "bicycle"}
    assert frames[1][0].tolist() == [9] and frames[1][1].tolist() == [[6.0, 7.0]]


def test_image_boxes_on_movers_at_iou_half():
    """A trolley box (0, 0, 10, 10): a hypothesis of IoU 0.81 is on it, one of IoU 0.25
    is not; the pusher's box takes its own hypothesis."""
    frame = np.array([0, 0])
    ids = np.array([1, 11])
    box = np.array([[20.0, 0, 10, 20], [0.0, 0, 10, 10]])
    kind = np.array(["person", "trolley"])
    hyp = np.array([[20.0, 0, 10, 20], [0.5, 0.5, 9, 9], [5.0, 5, 10, 10]])
    out = box_movers_block(frame, ids, box, kind, np.zeros(3, int), np.array([1, 2, 3]), hyp, 0.5)
    assert out == {"trolley": {"tracks": 1, "matches": 1, "objects": 1, "objects_tracked": 1}}


def test_laser_scorer_counts_a_track_on_a_cyclist(tmp_path):
    """A tiny laser dataset (tests/sim/test_vehicles.py's scene: a cyclist and a pusher
    with a trolley standing before a laser): a track on the pusher is a match, one on the
    cyclist and one on the trolley are counted per class, none a false positive."""
    from bench.score_laser import laser_tracking
    from scenarios.spec import spec_from_dict
    from sim.generate import generate
    from tests.sim.test_vehicles import SCENE

    ds, _ = generate(spec_from_dict(SCENE), tmp_path / "ds", render=False)
    t = np.repeat(np.arange(11) / 10.0, 3)
    ids = np.tile([1, 2, 3], 11)
    xy = np.tile([[-1.7, 0.0], [1.2, 0.05], [1.9, 0.0]], (11, 1))
    m, mapping, _ = laser_tracking(ds, t, ids, xy)
    assert (m["FP"], m["FN"], m["GT"]) == (0, 0, 11)
    assert m["tracks_on_movers"] == {
        "bicycle": {"tracks": 1, "matches": 11, "objects": 1, "objects_tracked": 1},
        "trolley": {"tracks": 1, "matches": 11, "objects": 1, "objects_tracked": 1},
    }
    assert mapping == {2: 2}
