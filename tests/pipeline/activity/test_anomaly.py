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
