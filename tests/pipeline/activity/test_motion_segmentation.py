"""Closed-form cases of the motion alphabet and of segmenting play, fetches and pauses.

The synthetic player: rallies of quick 0.15–0.85 m moves in random directions inside a
1.2-m box (0.8–2.0 m/s, 0.35-s pauses), sampled at 10 Hz; a fetch is a straight 5-m
walk at 1.4 m/s, a 1.5-s stoop, and the same walk back.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.activity.config import activity_config
from pipeline.activity.run import segment_tracks
from pipeline.activity.segmentation import segment
from pipeline.activity.symbols import motion_symbols, trajectory_symbols


def _sample(keys: list[tuple[float, float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-linear path through ``(t, x, y)`` key points, sampled at 10 Hz."""
    k = np.asarray(keys)
    t = np.arange(k[0, 0], k[-1, 0], 0.1)
    return t, np.stack([np.interp(t, k[:, 0], k[:, 1]), np.interp(t, k[:, 0], k[:, 2])], 1)


def _play(rng: np.random.Generator, keys: list, t: float, duration: float) -> float:
    end = t + duration
    p = np.zeros(2)
    while t < end:
        q = rng.uniform(-0.6, 0.6, 2)
        t += float(np.hypot(*(q - p))) / rng.uniform(0.8, 2.0)
        keys.append((t, *q))
        t += 0.35
        keys.append((t, *q))
        p = q
    t += float(np.hypot(*p)) / 1.5
    keys.append((t, 0.0, 0.0))
    return t


def _wait(keys: list, t: float, duration: float) -> float:
    keys.append((t + duration, 0.0, 0.0))
    return t + duration


def test_motion_symbols_code_length_and_travel_closed_form():
    # still, shuffle, then a 0.5 m/step walk east (fast, travel 2 m over 4 steps)
    xy = np.array([[0, 0], [0.01, 0], [0.11, 0]] + [[0.11 + 0.5 * k, 0] for k in range(1, 7)])
    sym = motion_symbols(xy)
    assert sym[:2].tolist() == [0, 1]
    # step 2 (first of the walk): travel ahead over 4 steps = 2.0 m → fast, bin 3 → 8
    assert sym[2:].tolist() == [8, 8, 8, 8, 8, 8]
    # a slow (0.3 m) step back and forth gets nowhere: slow, travel < 0.6 m → 2
    zig = np.array([[0.3 * (k % 2), 0.0] for k in range(8)])
    assert set(motion_symbols(zig).tolist()) == {2}
    # fast footwork that gets nowhere (0.5 m back and forth) is 6 like travel bin 1
    assert set(motion_symbols(2 * zig * 0.5 / 0.3).tolist()) == {6}


def test_motion_symbols_do_not_depend_on_the_walking_direction():
    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.normal(0.0, 0.3, (200, 2)), axis=0)
    for ang in (0.3, 1.0, 2.5):
        c, s = np.cos(ang), np.sin(ang)
        rot = xy @ np.array([[c, -s], [s, c]]).T
        assert np.array_equal(motion_symbols(rot), motion_symbols(xy))
    # a straight walk whose heading wobbles ±3° about the 45° sector edge: the canonical
    # displacements flip between sectors 1 and 2, the motion symbols stay one symbol,
    # so the segmenter finds no change in it
    head = np.radians(45.0 + 3.0 * np.sign(np.sin(np.arange(120) * 2 * np.pi / 40)))
    walk = np.cumsum(0.6 * np.stack([np.cos(head), np.sin(head)], 1), axis=0)
    assert set(trajectory_symbols(walk).tolist()) == {1, 2}
    assert segment(trajectory_symbols(walk)).n_segments > 1
    moves = motion_symbols(walk)
    assert set(moves[4:-4].tolist()) == {8}
    assert segment(moves).n_segments == 1


def _fetch_track(seed: int) -> tuple[tuple[np.ndarray, np.ndarray], float, float, float]:
    """Play 60 s, a 5-m fetch (out, 1.5-s stoop, back), the 2-s serve, play 60 s:
    ``(track, fetch start s, fetch end s, time at the ball s)``."""
    rng = np.random.default_rng(seed)
    keys: list = [(0.0, 0.0, 0.0)]
    t = _play(rng, keys, 0.0, 60.0)
    f0 = t
    t += 5.0 / 1.4
    keys.append((t, 5.0, 0.0))
    turn = t + 0.75
    t += 1.5
    keys.append((t, 5.0, 0.0))
    t += 5.0 / 1.4
    keys.append((t, 0.0, 0.0))
    _play(rng, keys, _wait(keys, t, 2.0), 60.0)
    return _sample(keys), f0, t, turn


@pytest.mark.parametrize("seed", range(5))
def test_a_fetch_splits_at_its_start_and_end_not_where_the_player_turns(seed):
    track, f0, f1, turn = _fetch_track(seed)
    _, info = segment_tracks({1: track}, activity_config({}))
    cps = np.asarray(info[1]["change_times"])
    assert np.abs(cps - f0).min() <= 4.0  # start of the fetch
    assert np.abs(cps - f1).min() <= 4.0  # end of the fetch (back at the table)
    assert np.abs(cps - turn).min() > 3.0  # not at the ball


def test_the_canonical_displacements_miss_fetches_that_motion_symbols_find():
    # out and back are opposite sectors of the paper's alphabet: its best split is at
    # the ball, and the end of the fetch is lost
    found = {"motion": 0, "displacement": 0}
    for seed in range(5):
        track, f0, f1, _ = _fetch_track(seed)
        for alphabet in found:
            cfg = activity_config({"segmentation": {"symbols": alphabet}})
            _, info = segment_tracks({1: track}, cfg)
            cps = np.asarray(info[1]["change_times"] or [np.inf])
            found[alphabet] += int(np.abs(cps - f0).min() <= 5.0 and np.abs(cps - f1).min() <= 5.0)
    assert found["motion"] == 5
    assert found["displacement"] <= 2


@pytest.mark.parametrize("pause_s", [2.0, 3.0])
def test_a_short_pause_inside_play_does_not_split(pause_s):
    for seed in range(4):
        rng = np.random.default_rng(100 + seed)
        keys: list = [(0.0, 0.0, 0.0)]
        t = _play(rng, keys, 0.0, 60.0)
        p0 = t
        t = _play(rng, keys, _wait(keys, t, pause_s), 60.0)
        _, info = segment_tracks({1: _sample(keys)}, activity_config({}))
        cps = np.asarray(info[1]["change_times"] or [np.inf])
        assert np.abs(cps - p0).min() > 5.0, (seed, cps)


def test_a_partner_waiting_during_a_fetch_is_split_from_play():
    # the other player stands still for 12 s (the fetch and the serve) between rallies;
    # the track is longer than the 400-symbol window, so the sliding window segments it
    # (the recursive split of a whole track is weak for a short stretch in its middle)
    for seed in range(3):
        rng = np.random.default_rng(200 + seed)
        keys: list = [(0.0, 0.0, 0.0)]
        t = _play(rng, keys, 0.0, 100.0)
        w0 = t
        w1 = _wait(keys, t, 12.0)
        _play(rng, keys, w1, 100.0)
        _, info = segment_tracks({1: _sample(keys)}, activity_config({}))
        cps = np.asarray(info[1]["change_times"] or [np.inf])
        assert np.abs(cps - w0).min() <= 2.5 and np.abs(cps - w1).min() <= 2.5, (seed, cps)


def test_a_short_first_segment_is_allowed_at_the_start_of_a_track():
    # walks in from the door for 3 s (6 symbols), then waits 40 s: min_edge_symbols = 6
    keys = [(0.0, 0.0, 0.0), (3.0, 3.3, 0.0), (43.0, 3.3, 0.0)]
    t, xy = _sample(keys)
    _, info = segment_tracks({1: (t, xy)}, activity_config({}))
    assert [round(c, 1) for c in info[1]["change_times"]] == [3.0]
    # with the interior minimum (10 symbols) the change can only be dated 2 s late
    cfg = activity_config({"segmentation": {"min_edge_symbols": 10}})
    _, info = segment_tracks({1: (t, xy)}, cfg)
    assert [round(c, 1) for c in info[1]["change_times"]] == [5.0]
