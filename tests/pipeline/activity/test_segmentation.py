"""Recursive JS segmentation (offline) and the sliding-window online variant."""

import numpy as np
import pytest

from pipeline.activity.bernaola_galvan import PUBLISHED_K4, load_constants
from pipeline.activity.distributions import witten_bell
from pipeline.activity.segmentation import OnlineSegmenter, segment, segment_online

STATIONARY = np.array([0.8] + [0.025] * 8)
WALKING = np.array([0.05, 0.45, 0.35, 0.05, 0.02, 0.02, 0.02, 0.02, 0.02])
WANDER = np.full(9, 1 / 9)
TRUE_CPS = (100, 180)


def _three_activities(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate(
        [
            rng.choice(9, 100, p=STATIONARY),
            rng.choice(9, 80, p=WALKING),
            rng.choice(9, 120, p=WANDER),
        ]
    )


@pytest.mark.parametrize("seed", range(6))
def test_finds_known_change_points(seed):
    s = _three_activities(seed)
    seg = segment(s, min_len=10)
    for cp in TRUE_CPS:
        assert np.min(np.abs(seg.change_points - cp)) <= 10, seg.change_points
    assert seg.n_segments <= len(TRUE_CPS) + 2
    assert np.all(np.diff(seg.bounds, axis=1) >= 10)
    np.testing.assert_array_equal(seg.bounds[1:, 0], seg.change_points)
    assert seg.counts.sum() == s.size
    np.testing.assert_allclose(seg.distributions, witten_bell(seg.counts))
    assert all(sp.significance >= 0.9 for sp in seg.splits)


def test_clean_change_exact():
    s = np.array([0] * 40 + [3] * 40)
    seg = segment(s, min_len=5)
    np.testing.assert_array_equal(seg.change_points, [40])
    assert seg.splits[0].divergence_bits == pytest.approx(1.0)


@pytest.mark.parametrize(("probs", "upper"), [(None, 0.17), (STATIONARY, 0.17)])
def test_no_split_rate_on_iid(probs, upper):
    rng = np.random.default_rng(2024)
    trials = 200
    split = sum(
        segment(rng.choice(9, 200, p=probs), min_len=1).n_segments > 1 for _ in range(trials)
    )
    rate = split / trials
    assert rate <= upper
    if probs is None:
        # Calibrated for uniform i.i.d. sequences: close to the nominal 10 %, not just small.
        assert rate >= 0.04


def test_published_constants_are_an_alternative():
    s = _three_activities(0)
    seg = segment(s, constants=PUBLISHED_K4)
    assert seg.n_segments >= 3
    assert load_constants().n_symbols == 9


def test_short_and_empty_sequences():
    assert segment(np.array([], dtype=int)).n_segments == 0
    seg = segment(np.array([0, 1, 2, 3, 4]), min_len=3)
    assert seg.n_segments == 1 and seg.change_points.size == 0
    with pytest.raises(ValueError):
        segment(np.array([0, 9]))
    with pytest.raises(ValueError):
        segment(np.array([0, 1]), confidence=1.0)


def test_max_segments_cap():
    s = _three_activities(1)
    assert segment(s, max_segments=2).n_segments == 2


@pytest.mark.parametrize("seed", range(3))
def test_online_detects_changes_with_bounded_latency(seed):
    s = _three_activities(seed)
    window, min_len = 100, 10
    cps = segment_online(s, window=window, min_len=min_len)
    idx = np.array([c.index for c in cps])
    for cp in TRUE_CPS:
        assert np.min(np.abs(idx - cp)) <= 12, idx
    assert np.all(np.diff(idx) > 0)
    for c in cps:
        assert min_len < c.latency <= window - min_len
        assert c.significance >= 0.99


def test_online_incremental_api():
    seg = OnlineSegmenter(window=60, min_len=10)
    emitted = []
    for sym in [0] * 40 + [5] * 40:
        emitted.extend(seg.update(sym))
    assert [c.index for c in emitted] == [40]
    # A split with exactly min_len symbols after it is at the edge and deferred.
    assert emitted[0].detected_at == 51
    assert seg.n_seen == 80 and seg.change_points == emitted
    with pytest.raises(ValueError):
        seg.update(9)
    with pytest.raises(ValueError):
        OnlineSegmenter(window=10, min_len=10)


def test_finish_emits_a_change_too_close_to_the_end_for_online():
    # 300 still symbols then exactly min_len walking ones: online, the best split sits at
    # the right edge of the admissible range and waits for more symbols; finish() knows
    # the sequence is complete
    s = np.array([0] * 300 + [3] * 10)
    assert segment_online(s, 400, confidence=0.999) == []
    (cp,) = segment_online(s, 400, confidence=0.999, finish=True)
    assert cp.index == 300
    seg = OnlineSegmenter(400, confidence=0.999)
    seg.extend(s.tolist())
    assert [c.index for c in seg.finish()] == [300] and seg.finish() == []


def test_segmentation_from_change_points_closed_form():
    from pipeline.activity.segmentation import segmentation_from_change_points

    seg = segmentation_from_change_points([0, 0, 1, 1, 1, 2], [2, 5, 0, 9])
    assert seg.change_points.tolist() == [2, 5]
    assert seg.bounds.tolist() == [[0, 2], [2, 5], [5, 6]]
    assert seg.counts[:, :3].tolist() == [[2, 0, 0], [0, 3, 0], [0, 0, 1]]
    np.testing.assert_allclose(seg.distributions.sum(axis=1), 1.0)


def test_sliding_window_finds_repeated_short_breaks_that_mask_the_offline_split():
    # an hour of "play" (uniform over 9 symbols) with a 25-symbol still break every 150
    # symbols: no single cut separates two distributions, the sliding window finds them
    from pipeline.activity.segmentation import segment_auto, segment_sliding

    rng = np.random.default_rng(4)
    parts, truth, i = [], [], 0
    for _ in range(16):
        parts.append(rng.integers(0, 9, 150))
        i += 150
        truth += [i, i + 25]
        parts.append(np.zeros(25, int))
        i += 25
    s = np.concatenate(parts)
    assert len(segment(s, confidence=0.9).change_points) < len(truth) / 2  # masked
    slid = segment_sliding(s, 400, confidence=0.999).change_points
    hits = sum(1 for c in truth if np.min(np.abs(slid - c)) <= 4)
    assert hits >= 0.9 * len(truth) and len(slid) <= len(truth) + 3
    auto = segment_auto(s, window=400)
    assert auto.change_points.tolist() == slid.tolist()
    short = s[:300]  # at most one window: the recursive method, as in the paper
    assert segment_auto(short, window=400).change_points.tolist() == (
        segment(short, confidence=0.9).change_points.tolist()
    )


def test_sliding_window_false_change_rate_on_iid():
    # documented calibration: ≤ ~0.13 false changes per 1000 symbols at 0.999 (window 400)
    from pipeline.activity.segmentation import segment_sliding

    rng = np.random.default_rng(11)
    n = sum(segment_sliding(rng.integers(0, 9, 4000), 400).n_segments - 1 for _ in range(3))
    assert n <= 3
