"""Co-moving interactions (paper §7.2, case 2): following, side by side, not opposite."""

import numpy as np
import pytest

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
    # … nor head-on on one line, where each is at times where the other was < 3 s ago
    assert detect_co_moving({1: walk(-13, 0.0, 1.3), 2: walk(13, 0.0, -1.3)}) == []


def test_short_together_and_standing_strangers():
    cfg = CoMovingConfig(min_duration_s=5.0)
    short = {1: walk(0, -0.35, 1.3, T[:30]), 2: walk(0, 0.35, 1.3, T[:30])}  # 2.9 s
    assert detect_co_moving(short, cfg) == []
    # two people standing side by side, never moving: no co-moving (a joint stop only
    # extends a walk together)
    t = T
    still = {1: (t, np.zeros((t.size, 2))), 2: (t, np.tile([0.0, 0.7], (t.size, 1)))}
    assert detect_co_moving(still) == []


def test_activity_stream_keeps_grids_for_co_moving():
    from pipeline.activity.run import run_activity, run_activity_stream

    tracks = {1: walk(-12, -0.35, 1.3), 2: walk(-12, 0.35, 1.3), 3: walk(13, 0.3, -1.3)}
    doc = run_activity_stream(iter(sorted(tracks.items())), environment="outdoor")
    block = doc["interactions"]["co_moving"]
    assert block == co_moving_block(tracks, CoMovingConfig())
    assert [sorted(c["ids"]) for c in block["interactions"]] == [[1, 2]]
    assert run_activity(tracks, environment="outdoor")["interactions"]["co_moving"] == block
