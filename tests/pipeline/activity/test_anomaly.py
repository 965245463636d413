"""Poisson frequency models and anomalous-window flagging."""

import math

import numpy as np
import pytest

from pipeline.activity.anomaly import PoissonActivityModel, poisson_tail_probability, window_counts


def test_tail_closed_form():
    # mu = 2: P(X >= 3) = 1 - e^-2 (1 + 2 + 2), P(X <= 1) = 3 e^-2.
    assert poisson_tail_probability(3, 2.0) == pytest.approx(1 - 5 * math.exp(-2))
    assert poisson_tail_probability(1, 2.0, "lower") == pytest.approx(3 * math.exp(-2))
    assert poisson_tail_probability(1, 2.0, "two-sided") == pytest.approx(
        min(1.0, 2 * 3 * math.exp(-2))
    )
    assert poisson_tail_probability(0, 2.0) == pytest.approx(1.0)
    assert poisson_tail_probability(1, 0.0) == 0.0
    assert poisson_tail_probability(0, 0.0) == 1.0
    with pytest.raises(ValueError):
        poisson_tail_probability(-1, 1.0)
    with pytest.raises(ValueError):
        poisson_tail_probability(1, 1.0, "sideways")


def test_window_counts():
    counts, starts = window_counts([0, 10, 299, 300, 650, 900], [0, 1, 0, 0, 1, 1], 2, 0, 900)
    np.testing.assert_array_equal(starts, [0, 300, 600])
    np.testing.assert_array_equal(counts, [[2, 1], [1, 0], [0, 1]])  # t = 900 is outside


def test_fit_and_pmf():
    m = PoissonActivityModel.fit([[1, 0], [3, 0], [2, 3]])
    np.testing.assert_allclose(m.rates, [2.0, 1.0])
    np.testing.assert_allclose(m.pmf([[0, 1]]), [[math.exp(-2), math.exp(-1)]])
    ev = PoissonActivityModel.fit_events([0, 0, 1, 0], 2, duration_s=1200.0)
    np.testing.assert_allclose(ev.rates, [3 / 1200 * 300, 1 / 1200 * 300])


def test_flags_injected_burst():
    rng = np.random.default_rng(42)
    duration = 3.5 * 3600
    n_train = rng.poisson(3 / 300 * duration)
    times = rng.uniform(0, duration, n_train)
    labels = rng.integers(0, 2, n_train)
    train, _ = window_counts(times, labels, 2, 0, duration)
    model = PoissonActivityModel.fit(train)
    assert model.rates == pytest.approx([1.5, 1.5], abs=0.4)

    test_times = rng.uniform(0, duration, rng.poisson(3 / 300 * duration))
    test_labels = rng.integers(0, 2, test_times.size)
    burst = 4800 + rng.uniform(0, 200, 30)  # a class lets out: 30 activities of cluster 1
    counts, starts = window_counts(
        np.concatenate([test_times, burst]),
        np.concatenate([test_labels, np.ones(30, int)]),
        2,
        0,
        duration,
    )
    flags = model.flag(counts, threshold=1e-3)
    burst_window = 4800 // 300
    assert flags[burst_window, 1]
    assert flags.sum() == 1
    assert starts[burst_window] == 4800.0


def test_compound_poisson_tail_closed_form():
    from pipeline.activity.anomaly import compound_poisson_tail

    # sizes all 1: the Poisson tail
    for n in range(6):
        assert compound_poisson_tail(n, 2.0, [0, 1]) == pytest.approx(
            float(poisson_tail_probability(n, 2.0))
        )
    # every party is a pair: S = 2N, so P(S >= 1) = P(S >= 2) = 1 - e^-1, P(S >= 3) = 1 - 2e^-1
    e = math.exp(-1)
    assert compound_poisson_tail(1, 1.0, [0, 0, 1]) == pytest.approx(1 - e)
    assert compound_poisson_tail(2, 1.0, [0, 0, 1]) == pytest.approx(1 - e)
    assert compound_poisson_tail(3, 1.0, [0, 0, 1]) == pytest.approx(1 - 2 * e)
    # half singles, half pairs, lam = 1: P(S = 0) = e^-1, P(S = 1) = e^-1 / 2
    assert compound_poisson_tail(2, 1.0, [0, 0.5, 0.5]) == pytest.approx(1 - 1.5 * e)
    with pytest.raises(ValueError):
        compound_poisson_tail(2, 1.0, [0.5, 0.5])


def test_group_parties_and_compound_fit():
    from pipeline.activity.anomaly import CompoundPoissonActivityModel, group_parties

    t = [0.0, 0.5, 1.0, 1.2, 30.0, 30.1]
    lab = [0, 0, 1, 0, 0, 0]
    xy = [[0, 0], [0.6, 0], [0, 0], [1.2, 0], [0, 0], [9, 0]]
    # 0, 0.5 and 1.2 s of cluster 0 within 2 s and chained within 2 m: one party; the
    # cluster-1 activity is its own; at 30 s two people 9 m apart are two parties
    party = group_parties(t, lab, xy, gap_s=2.0, radius_m=2.0)
    assert party.tolist() == [0, 0, 2, 0, 4, 5]
    m = CompoundPoissonActivityModel.fit(lab, party, 2, duration_s=600.0, window_s=300.0)
    np.testing.assert_allclose(m.party_rates, [1.5, 0.5])  # 3 and 1 parties in 600 s
    np.testing.assert_allclose(m.size_pmf, [0, 0.75, 0, 0.25])
    np.testing.assert_allclose(m.mean_counts(), np.array([1.5, 0.5]) * 1.5)
    tail = m.tail_probabilities([[0, 1]])
    assert tail[0, 0] == 1.0 and tail[0, 1] == pytest.approx(1 - math.exp(-0.5))


def test_groups_in_a_rare_cluster_are_not_a_burst():
    """A group of four in a cluster seen twice a session is anomalous for the
    plain Poisson model, not for the compound one; a real burst is for both."""
    from pipeline.activity.config import activity_config
    from pipeline.activity.run import run_activity

    rng = np.random.default_rng(8)
    tracks, k = {}, 0

    def cross(t0, y0, direction):
        nonlocal k
        t = t0 + np.arange(0.0, 12.0, 0.1)
        x = -5 + (t - t0) * 0.8
        if direction < 0:
            x = -x
        tracks[k] = (t, np.stack([x, y0 + rng.normal(0, 0.02, t.size)], 1))
        k += 1

    for s0 in rng.uniform(0, 11980, 120):  # common: west → east
        cross(float(s0), 0.5, +1)
    for s0 in (1000.0, 8000.0):  # rare: east → west, each time a group of four
        for dy in (0.0, 0.6, 1.2, 1.8):
            cross(s0, -2.5 + dy, -1)
    for s0 in 3000 + rng.uniform(0, 150, 30):  # a burst west → east
        cross(float(s0), 0.5 + rng.uniform(-0.3, 0.3), +1)
    base = {"clustering": {"outdoor_clusters": 2}}
    for model, expect in (("compound", [3000.0]), ("poisson", None)):
        cfg = activity_config({**base, "anomaly": {"threshold": 1e-4, "model": model}})
        doc = run_activity(tracks, cfg, environment="outdoor", session=(0.0, 12000.0))
        flagged = [w["t_start"] for w in doc["anomaly"]["flagged"]]
        if expect is not None:
            assert flagged == expect
            assert doc["anomaly"]["party_size_pmf"][3] > 0  # the groups were seen
        else:
            assert flagged == [900.0, 3000.0, 7800.0]  # the two groups are flagged too
