"""Bootstrap intervals of next-interaction recall / precision over pairs (issue 17, 5)."""

import numpy as np
import pytest

from pipeline.activity.interactions import bootstrap_prediction, bootstrap_rows, pair_clusters


def bernoulli_pairs(n: int, p: float, seed: int) -> np.ndarray:
    """``n`` pairs with one true interaction each, predicted with probability ``p``
    (tp or fn), and one non-interaction each, predicted with probability 1 − p."""
    rng = np.random.default_rng(seed)
    hit = rng.random(n) < p
    false = rng.random(n) >= p
    c = np.zeros((n, 1, 4), dtype=np.int64)
    c[:, 0, 0] = hit
    c[:, 0, 2] = ~hit
    c[:, 0, 1] = false
    c[:, 0, 3] = ~false
    return c


def test_interval_of_a_bernoulli_sample():
    c = bernoulli_pairs(400, 0.7, seed=1)
    b = bootstrap_prediction(c, [7], n_resamples=1000, seed=0, level=0.95)
    r = float(b.recall[0])
    assert r == pytest.approx(c[:, 0, 0].mean())
    lo, hi = b.recall_ci[0]
    assert lo < r < hi
    # the percentile interval of a mean of 400 Bernoulli draws ≈ ±1.96 σ/√n
    half = 1.96 * np.sqrt(r * (1 - r) / 400)
    assert hi - lo == pytest.approx(2 * half, rel=0.15)
    assert lo <= 0.7 <= hi
    # fixed seed → same interval; another seed → (slightly) different
    again = bootstrap_prediction(c, [7], n_resamples=1000, seed=0)
    np.testing.assert_array_equal(again.recall_ci, b.recall_ci)
    other = bootstrap_prediction(c, [7], n_resamples=1000, seed=5)
    assert not np.array_equal(other.recall_ci, b.recall_ci)


def test_rows_and_undefined_precision():
    # two history lengths; at h = 2 nothing is ever predicted: precision undefined
    c = np.array([[[1, 0, 1, 3], [0, 0, 2, 3]], [[2, 1, 0, 1], [0, 0, 2, 2]]])
    b = bootstrap_prediction(c, [1, 2], n_resamples=200, seed=0)
    rows = bootstrap_rows(b, c)
    assert rows[0]["tp"] == 3 and rows[0]["fp"] == 1 and rows[0]["fn"] == 1
    assert rows[0]["recall"] == 0.75 and rows[0]["precision"] == 0.75
    assert rows[0]["n_predictions"] == 9 and rows[0]["n_pairs_with_predictions"] == 2
    assert rows[1]["precision"] is None and rows[1]["precision_ci"] == [None, None]
    assert rows[1]["recall"] == 0.0 and rows[1]["recall_ci"] == [0.0, 0.0]
    with pytest.raises(ValueError, match="shape"):
        bootstrap_prediction(c, [1, 2, 3])


def test_folds_of_one_pair_are_one_unit():
    rows = [
        {"persons": [1, 2], "counts": [[1, 0, 0, 1]]},
        {"persons": [1, 3], "counts": [[0, 0, 1, 1]]},
        {"persons": [1, 2], "counts": [[2, 1, 0, 0]]},
    ]
    c = pair_clusters(rows, 1)
    np.testing.assert_array_equal(c, [[[3, 1, 0, 1]], [[0, 0, 1, 1]]])
