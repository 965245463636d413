"""Scoring co-moving interactions per kind; opposite-direction passings in the truth."""

import numpy as np
import pytest

from bench.score_co_moving import interval_persons, opposite_passings, score_co_moving
from pipeline.activity.config import CoMovingConfig
from pipeline.activity.interactions import co_moving_block

T = np.arange(0.0, 20.0, 0.1)


def walk(x0: float, y: float, speed: float, t: np.ndarray = T) -> tuple[np.ndarray, np.ndarray]:
    return t, np.stack([x0 + speed * (t - t[0]), np.full(t.size, y)], axis=1)


def test_passing_found_in_truth():
    ((a, b, t0, t1),) = opposite_passings({1: walk(-13, -0.3, 1.3), 2: walk(13, 0.3, -1.3)})
    assert (a, b) == (1, 2) and t0 <= 10.0 <= t1  # they meet at t = 10 s
    assert opposite_passings({1: walk(-13, -0.3, 1.3), 2: walk(-13, 0.3, 1.3)}) == []


def test_block_and_score_per_kind():
    tracks = {
        1: walk(-12, -0.35, 1.3),
        2: walk(-12, 0.35, 1.3),  # beside 1
        3: walk(-10, 0.0, 1.3, T + 40),
        4: walk(-12.6, 0.0, 1.3, T + 40),  # follows 3
        5: walk(13, 0.3, -1.3),  # passes 1 and 2
    }
    block = co_moving_block(tracks, CoMovingConfig())
    assert block["by_kind"] == {"following": 1, "walking_together": 1}
    truth = [
        {"ids": [1, 2], "kind": "walking_together", "intervals": [[0.0, 20.0]]},
        {"ids": [3, 4], "kind": "following", "intervals": [[40.0, 60.0]]},
        {"ids": [6, 7], "kind": "following", "intervals": [[100.0, 120.0]]},
    ]
    s = score_co_moving(block, {i: i for i in tracks}, truth, opposite_passings(tracks))
    assert s["recall"] == pytest.approx(2 / 3) and s["precision"] == 1.0
    assert s["by_truth_kind"]["following"] == {"truth": 2, "found": 1, "recall": 0.5}
    assert s["opposite_passings"] == 2 and s["opposite_found"] == 0
    assert co_moving_block(tracks, CoMovingConfig(enabled=False)) is None


def test_interval_persons_follow_an_identity_switch():
    truth = {7: walk(-12, -0.35, 1.3), 8: walk(-12, 0.35, 1.3)}
    # track 1 is person 7 for the first 10 s, then person 8
    t, xy7 = truth[7]
    xy = np.where((t < 10)[:, None], xy7, truth[8][1])
    tracks = {1: (t, xy), 2: truth[8]}
    dets = [
        {"ids": [1, 2], "t_start": 0.0, "t_end": 9.0},
        {"ids": [1, 2], "t_start": 11.0, "t_end": 19.0},
    ]
    assert interval_persons(dets, tracks, truth) == [(7, 8), (8, 8)]
