"""Co-moving interactions (paper §7.2, case 2): following, side by side, not opposite."""

import numpy as np
import pytest

from bench.score_co_moving import opposite_passings, score_co_moving
from pipeline.activity.config import CoMovingConfig
from pipeline.activity.interactions import co_moving_block, detect_co_moving

T = np.arange(0.0, 20.0, 0.1)  # 10 Hz, 20 s


def walk(x0: float, y: float, speed: float, t: np.ndarray = T) -> tuple[np.ndarray, np.ndarray]:
    """A straight walk along x at ``speed`` m/s (negative: westwards) on the line ``y``."""
    return t, np.stack([x0 + speed * (t - t[0]), np.full(t.size, y)], axis=1)


def test_side_by_side_is_walking_together():
    found = detect_co_moving({1: walk(-12, -0.35, 1.3), 2: walk(-12, 0.35, 1.3)})
    assert len(found) == 1
    c = found[0]
    assert c.kind == "walking_together"
    assert c.lateral_m == pytest.approx(0.7, abs=1e-9)
    assert c.along_m == pytest.approx(0.0, abs=1e-9)
    assert c.lag_s == 0.0
    assert c.t_start == pytest.approx(0.0) and c.t_end == pytest.approx(19.5)


def test_following_at_two_seconds_lag():
    # 2 follows 1 along the same line, 2.6 m (2 s at 1.3 m/s) behind
    found = detect_co_moving({1: walk(-10, 0.0, 1.3), 2: walk(-12.6, 0.0, 1.3)})
    assert len(found) == 1
    c = found[0]
    assert c.kind == "following" and c.ids == (1, 2)
    assert c.lag_s == pytest.approx(2.0)
    assert c.along_m == pytest.approx(2.6)
    # beyond the longest lag it is no interaction
    far = detect_co_moving({1: walk(-8, 0.0, 1.3), 2: walk(-12.6, 0.0, 1.3)})
    assert far == []


def test_opposite_directions_passing_not_found():
    tracks = {1: walk(-13, -0.3, 1.3), 2: walk(13, 0.3, -1.3)}
    assert detect_co_moving(tracks) == []
    # the scorer sees the passing in the truth (they meet at t = 10 s)
    ((a, b, t0, t1),) = opposite_passings(tracks)
    assert (a, b) == (1, 2) and t0 <= 10.0 <= t1


def test_short_together_and_standing_strangers():
    cfg = CoMovingConfig(min_duration_s=5.0)
    short = {1: walk(0, -0.35, 1.3, T[:30]), 2: walk(0, 0.35, 1.3, T[:30])}  # 2.9 s
    assert detect_co_moving(short, cfg) == []
    # two people standing side by side, never moving: no co-moving (a joint stop only
    # extends a walk together)
    t = T
    still = {1: (t, np.zeros((t.size, 2))), 2: (t, np.tile([0.0, 0.7], (t.size, 1)))}
    assert detect_co_moving(still) == []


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
