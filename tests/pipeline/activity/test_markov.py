"""Markov models with start/end states on a hand-computed example."""

import math

import numpy as np
import pytest

from pipeline.activity.markov import fit_markov_model, most_likely_model


def test_additive_hand_example():
    # One complete sequence 0, 0, 1 over C = 2 clusters, pseudo-count 1.
    m = fit_markov_model([[0, 0, 1]], 2, smoothing="additive", alpha=1.0)
    # start -> {0, 1}: counts (1, 0) -> (2/3, 1/3)
    assert m.transition_prob(None, 0) == pytest.approx(2 / 3)
    assert m.transition_prob(None, 1) == pytest.approx(1 / 3)
    # 0 -> {0, 1, end}: counts (1, 1, 0) -> (2/5, 2/5, 1/5)
    assert m.transition_prob(0, 0) == pytest.approx(2 / 5)
    assert m.transition_prob(0, None) == pytest.approx(1 / 5)
    # 1 -> {0, 1, end}: counts (0, 0, 1) -> (1/4, 1/4, 1/2)
    assert m.transition_prob(1, None) == pytest.approx(1 / 2)
    assert m.prob([0, 0, 1]) == pytest.approx(2 / 3 * 2 / 5 * 2 / 5)
    assert m.prob([0, 0, 1], to_end=True) == pytest.approx(2 / 3 * 2 / 5 * 2 / 5 * 1 / 2)
    assert m.prob([0, 1], from_start=False) == pytest.approx(2 / 5)
    assert m.log_prob([1, 1], from_start=False) == pytest.approx(math.log(1 / 4))
    assert m.predict_next([0, 1]) == m.end == 2
    np.testing.assert_allclose(m.next_state_distribution([]), [2 / 3, 1 / 3, 0.0])


def test_witten_bell_hand_example():
    m = fit_markov_model([[0, 0, 1]], 2)
    # start row counts (1, 0): N=1, T=1, Z=1 -> (1/2, 1/2)
    # row 0 counts (1, 1, 0): N=2, T=2, Z=1 -> (1/4, 1/4, 1/2)
    # row 1 counts (0, 0, 1): N=1, T=1, Z=2 -> (1/4, 1/4, 1/2)
    np.testing.assert_allclose(m.transition[0], [0, 1 / 2, 1 / 2, 0])
    np.testing.assert_allclose(m.transition[1], [0, 1 / 4, 1 / 4, 1 / 2])
    np.testing.assert_allclose(m.transition[2], [0, 1 / 4, 1 / 4, 1 / 2])
    np.testing.assert_array_equal(m.transition[3], 0.0)
    assert m.prob([0, 0, 1]) == pytest.approx(1 / 2 * 1 / 4 * 1 / 4)


def test_counts_and_structure():
    m = fit_markov_model([[0, 1, 2], [2, 2]], 3)
    assert m.counts[0, 1] == 1 and m.counts[0, 3] == 1  # start -> 0, start -> 2
    assert m.counts[3, 3] == 1 and m.counts[3, 4] == 2  # 2 -> 2, 2 -> end twice
    np.testing.assert_allclose(m.transition[:4].sum(axis=1), 1.0)
    assert np.all(m.transition[:, 0] == 0)  # nothing returns to start
    assert m.transition[0, 4] == 0  # start -> end not allowed
    assert np.all(m.transition[:4, 1:4] > 0)  # every cluster transition in (0, 1)
    with pytest.raises(ValueError):
        m.log_prob([3])
    with pytest.raises(ValueError):
        fit_markov_model([[0]], 1, smoothing="nope")


def test_most_likely_model_and_prediction():
    models = [fit_markov_model([s], 3) for s in ([0, 1, 0, 1, 0, 1], [2, 2, 2], [1, 2, 1, 2])]
    assert most_likely_model(models, [0, 1, 0])[0] == 0
    assert most_likely_model(models, [2, 2])[0] == 1
    assert most_likely_model(models, [2, 1, 2], from_start=False)[0] == 2
    assert models[0].predict_next([1, 0]) == 1
    assert models[2].predict_next([1]) == 2  # 1 -> 2 seen twice: 2/3
    with pytest.raises(ValueError):
        most_likely_model([], [0])
