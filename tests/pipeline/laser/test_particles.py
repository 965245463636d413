"""The shared people-tracker base (:mod:`pipeline.laser.particles`): deaths, duplicate
suppression with the age rule, time checks — the same for the waist and leg trackers."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.laser.legs import LegTracker, LegTrackerConfig
from pipeline.laser.particles import PeopleTracker
from pipeline.laser.tracker import LaserTracker, TrackerConfig


def _pair(tracker: PeopleTracker, born: tuple[float, float], hits: tuple[int, int]) -> None:
    """Two tracks 0.1 m apart, standing."""
    for x, b, h in zip((0.0, 0.1), born, hits, strict=True):
        tracker._spawn(np.array([x, 0.0, 0.0, 0.0]), h, b)
        tracker.tracks[-1].last_seen = 100.0


def _run_close(tracker: PeopleTracker, t0: float, steps: int, dt: float = 0.25) -> list[int]:
    for k in range(steps):
        tracker._deaths(t0 + k * dt, dt)
    return [tr.id for tr in tracker.tracks]


@pytest.mark.parametrize(
    "make",
    [
        lambda age: LaserTracker(TrackerConfig(merge_max_age_s=age, merge_time_s=1.0)),
        lambda age: LegTracker(LegTrackerConfig(merge_max_age_s=age, merge_time_s=1.0)),
    ],
)
def test_duplicate_rule_with_and_without_age(make):
    # a young track picked up next to an established one is a duplicate: dropped after
    # merge_time_s (the one with fewer hits goes)
    tr = make(5.0)
    _pair(tr, born=(0.0, 99.0), hits=(500, 3))
    assert _run_close(tr, 99.5, 3) == [1, 2]  # 0.75 s close: not yet
    assert _run_close(tr, 100.25, 2) == [1]
    # two established people who meet (both born long before) both stay ...
    tr = make(5.0)
    _pair(tr, born=(0.0, 10.0), hits=(500, 400))
    assert _run_close(tr, 99.0, 12) == [1, 2]
    # ... unless the age rule is off (0 = any age)
    tr = make(0.0)
    _pair(tr, born=(0.0, 10.0), hits=(500, 400))
    assert _run_close(tr, 99.0, 12) == [1]


def test_unseen_tracks_die_and_time_must_not_go_back():
    tr = LaserTracker(TrackerConfig(max_unseen_s=2.0))
    _pair(tr, born=(0.0, 0.0), hits=(5, 5))
    tr.tracks[0].last_seen = 97.0
    tr._deaths(99.5, 0.1)  # track 1 unseen 2.5 s: gone; track 2 is alone
    assert [t.id for t in tr.tracks] == [2] and len(tr.bank) == 1
    tr.update(5.0, [])
    with pytest.raises(ValueError, match="time went backwards"):
        tr.update(4.0, [])
    legs = LegTracker()
    legs.update(1.0, [])
    with pytest.raises(ValueError, match="time went backwards"):
        legs.update(0.5, [])
