"""The one PETS rule module: hand-made arrays with closed-form answers, and a property
test that the truth writer and the pipeline's reference form agree with each other and
with the two former copies of the rule on many random scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from contracts.pets_rules import (
    bool_runs,
    involved_mask,
    min_run_frames,
    pets_reference_events,
    run_completes,
    second_party_attendance,
    unattended_event_frames,
)
from sim.truth_events import luggage_truth


def _events(att: np.ndarray, start: int, stop: int, n: int, refire: bool = False) -> list[int]:
    """The temporal rule for luggage present on frames start..stop with ``att``."""
    present = np.zeros(att.size, bool)
    present[start : stop + 1] = True
    return unattended_event_frames(present & ~att, start, n, refire=refire)


def test_bool_runs() -> None:
    starts, stops = bool_runs([0, 1, 1, 0, 1, 0, 0, 1])
    np.testing.assert_array_equal(starts, [1, 4, 7])
    np.testing.assert_array_equal(stops, [3, 5, 8])


def test_min_run_frames_is_at_least_the_duration() -> None:
    assert min_run_frames(2.0, 25.0) == 50  # integer: round and ceil agree
    assert min_run_frames(2.0, 12.2) == 25  # 24.4 frames: 24 would last 1.967 s
    assert min_run_frames(2.0, 12.25) == 25  # round(24.5) == 24 (banker's), ceil 25
    assert min_run_frames(0.0, 25.0) == 1


@pytest.mark.parametrize(("n_close", "attends"), [(49, False), (50, True), (120, True)])
def test_second_party_needs_two_seconds(n_close: int, attends: bool) -> None:
    d = np.full(300, 5.0)
    d[100 : 100 + n_close] = 0.9
    mask = second_party_attendance(d, fps=25.0)
    assert mask[100 : 100 + n_close].all() == attends
    assert mask.sum() == (n_close if attends else 0)


def test_second_party_is_per_person() -> None:
    # two passers-by each inside 1 m for 1.2 s, back to back: neither attends
    d = np.full((2, 200), 5.0)
    d[0, 50:80] = 0.5
    d[1, 80:110] = 0.5
    assert not second_party_attendance(d, fps=25.0).any()


def test_temporal_rule_basic_interrupt_refire_and_pickup() -> None:
    n = 10
    att = np.ones(60, dtype=bool)
    att[5:40] = False  # unattended from 5 → event at 15, run continues
    assert _events(att, 0, 59, n) == [15]
    att[12] = True  # interruption at 12: new run starts at 13 → event at 23
    assert _events(att, 0, 59, n) == [23]
    att2 = np.ones(60, dtype=bool)
    att2[2:14] = False
    att2[20:35] = False
    assert _events(att2, 0, 59, n) == [12]
    assert _events(att2, 0, 59, n, refire=True) == [12, 30]
    assert _events(att2, 0, 11, n) == []  # luggage gone at 11 < 12
    assert _events(att2, 0, 12, n) == [12]
    assert run_completes(att2, 2, n, 12) and not run_completes(att2, 2, n, 11)
    # a run that starts at the drop-off frame itself has no attended frame before it
    assert _events(np.zeros(60, dtype=bool), 0, 59, n) == []


def test_involved_counts_frames_in_the_window() -> None:
    d = np.full((3, 100), 9.0)
    d[0, 10:12] = 2.0  # 2 frames inside the window
    d[1, 50:60] = 1.0  # after the window
    d[2, 0:5] = 0.5  # before it
    assert involved_mask(d, 8, 40).tolist() == [True, False, False]
    assert involved_mask(d, 8, 40, min_frames=3).tolist() == [False, False, False]
    assert involved_mask(d, 0, 99, radius_m=1.0).tolist() == [False, True, True]


def test_reference_events_for_owner_walking_away() -> None:
    fps = 25.0
    f = np.arange(2000)
    owner = np.where(f < 200, 0.5, 0.5 + (f - 200) / fps)  # 1 m/s from frame 200
    out = pets_reference_events(owner, np.zeros((0, f.size)), start=100, stop=1999, fps=fps)
    # > 2 m from frame 238, > 3 m from frame 263; + 750 frames
    assert out == {"warning": [988], "alarm": [1013]}


# --- the two former copies of the rule, verbatim in substance, as references ----------


def _old_truth(left, d_owner, d_others, fps):
    """sim/truth_events.py before the merge: round() minimum, any run of ``ok``."""
    att = np.zeros(left.size, bool)
    min_len = round(2.0 * fps)
    for d in d_others:
        for s, e in zip(*bool_runs(d <= 1.0), strict=True):
            if e - s >= min_len:
                att[s:e] = True
    n = round(30.0 * fps)
    out = {}
    for name, r in (("warning", 2.0), ("alarm", 3.0)):
        out[name] = next(
            (int(s) + n for s, e in zip(*bool_runs(left & (d_owner > r) & ~att), strict=True)
             if e - s > n), None)  # fmt: skip
    return out


def _old_pipeline(d_owner, d_others, start, stop, fps):
    """pipeline/events/pets_rules.py before the merge: ceil() minimum, a run starts after
    an attended frame in (start, stop]."""
    min_frames = max(1, math.ceil(2.0 * fps - 1e-9))
    second = np.zeros(d_owner.size, bool)
    for d in d_others:
        for a, b in zip(*bool_runs(d <= 1.0), strict=True):
            if b - a >= min_frames:
                second[a:b] = True
    n = round(30.0 * fps)
    out = {}
    for name, r in (("warning", 2.0), ("alarm", 3.0)):
        att = (d_owner <= r) | second
        s = np.arange(start + 1, stop + 1)
        starts = s[att[s - 1] & ~att[s]]
        out[name] = next(
            (int(x) + n for x in starts
             if int(x) + n <= stop and not att[int(x) : int(x) + n + 1].any()), None)  # fmt: skip
    return out


def _random_scene(rng: np.random.Generator):
    """One bag (set down within 1 m of its owner, maybe picked up and set down again),
    an owner who walks off and back, and 0–3 others who linger near the bag for about the
    2-s attendance minimum. Returns (fps, frames, lug_xy, owner_xy, others, start, stop)."""
    fps = float(rng.choice([5.0, 10.0, 12.5, 25.0]))
    n_f = int(rng.integers(int(40 * fps), int(120 * fps)))
    frames = np.arange(n_f)
    start = int(rng.integers(1, n_f // 3))
    stop = int(rng.integers(start + 1, n_f))
    lug = np.full((n_f, 2), np.nan)
    lug[start : stop + 1] = 0.0
    if rng.random() < 0.3:  # carried for a while in the middle: not on the floor
        a = int(rng.integers(start + 1, stop + 1))
        lug[a : a + int(rng.integers(1, int(5 * fps)))] = np.nan
    x = np.full(n_f, 0.8 * rng.random())  # within 1 m at the drop-off
    t = start
    while t < n_f:  # piecewise walks away and back, or absences
        dur = int(rng.integers(1, int(20 * fps)))
        kind = rng.integers(3)
        if kind == 0:
            x[t:] = x[t - 1] + rng.uniform(-1.5, 1.5) / fps * np.arange(1, n_f - t + 1)
        elif kind == 1:
            x[t : t + dur] = np.nan
        t += dur
    if np.isnan(x[start]):  # the owner sets the bag down: present and within 1 m
        x[start] = 0.5
    owner = np.stack([np.abs(x), np.zeros(n_f)], 1)
    owner[:start] = np.nan
    others = {}
    for k in range(int(rng.integers(0, 4))):
        o = np.full((n_f, 2), np.nan)
        a = int(rng.integers(0, n_f))
        o[a : a + int(rng.integers(1, int(4 * fps)))] = [rng.uniform(0.0, 1.2), 0.0]
        others[k + 2] = o
    return fps, frames, lug, owner, others, start, stop


def _dist(xy: np.ndarray) -> np.ndarray:
    d = np.hypot(xy[:, 0], xy[:, 1])
    return np.where(np.isnan(d), np.inf, d)


def test_truth_and_pipeline_rules_agree_on_random_scenes() -> None:
    """1000 random scenes: the truth writer (on positions) equals the former truth code,
    and, for bags on the floor throughout, the pipeline's reference form and the former
    pipeline code — every warning and alarm frame."""
    rng = np.random.default_rng(12)
    compared, fired = 0, 0
    for _ in range(1000):
        fps, frames, lug, owner, others, start, stop = _random_scene(rng)
        lt = luggage_truth(101, frames, lug, 1, owner, others, fps)
        left = ~np.isnan(lug[:, 0])
        d_lug = np.where(left, 0.0, np.inf)
        d_owner = _dist(owner) + d_lug
        d_others = [_dist(o) + d_lug for o in others.values()]
        old = _old_truth(left, d_owner, d_others, fps)
        assert (lt.warning_frame, lt.alarm_frame) == (old["warning"], old["alarm"])
        fired += lt.alarm_frame is not None
        if left[start : stop + 1].all():
            ref = pets_reference_events(d_owner, np.array(d_others).reshape(-1, frames.size),
                                        start, stop, fps)  # fmt: skip
            ref1 = {k: (v[0] if v else None) for k, v in ref.items()}
            assert ref1 == _old_pipeline(d_owner, d_others, start, stop, fps)
            assert ref1 == old
            compared += 1
    assert compared > 400 and fired > 100  # the scenes exercise both branches
