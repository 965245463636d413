"""Witten–Bell, entropy, KL and JS against closed-form values computed by hand."""

import math

import numpy as np
import pytest

from pipeline.activity.distributions import (
    entropy,
    jensen_shannon,
    kl_divergence,
    ml_distribution,
    pairwise_symmetric_kl,
    symbol_counts,
    symmetric_kl,
    weighted_js_from_counts,
    witten_bell,
)


def test_symbol_counts():
    np.testing.assert_array_equal(symbol_counts([0, 0, 3, 8]), [2, 0, 0, 1, 0, 0, 0, 0, 1])
    with pytest.raises(ValueError):
        symbol_counts([9])
    with pytest.raises(TypeError):
        symbol_counts([0.5])


def test_witten_bell_partial():
    # N = 4 observations, T = 2 distinct, Z = 7 unseen.
    p = witten_bell([3, 1, 0, 0, 0, 0, 0, 0, 0])
    expected = np.array([3 / 6, 1 / 6] + [2 / (7 * 6)] * 7)
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-15)
    assert math.isclose(p.sum(), 1.0)


def test_witten_bell_single_symbol():
    # N = 10, T = 1, Z = 8: seen 10/11, unseen 1/(8*11) each.
    p = witten_bell([10, 0, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(p, [10 / 11] + [1 / 88] * 8, atol=1e-15)


def test_witten_bell_all_seen_is_ml():
    c = [2, 1, 1, 1, 1, 1, 1, 1, 1]
    np.testing.assert_allclose(witten_bell(c), np.array(c) / 10, atol=1e-15)


def test_witten_bell_empty_is_uniform():
    np.testing.assert_allclose(witten_bell(np.zeros(9)), np.full(9, 1 / 9))
    np.testing.assert_allclose(ml_distribution(np.zeros(9)), np.full(9, 1 / 9))


def test_witten_bell_rows_and_positivity():
    rng = np.random.default_rng(0)
    counts = rng.integers(0, 3, size=(50, 9)) * rng.integers(0, 2, size=(50, 9))
    p = witten_bell(counts)
    assert p.shape == (50, 9)
    assert np.all(p > 0)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    for row, pr in zip(counts, p, strict=True):
        np.testing.assert_allclose(pr, witten_bell(row))


def test_entropy_closed_form():
    assert math.isclose(entropy(np.full(9, 1 / 9)), math.log2(9))
    assert math.isclose(entropy([0.5, 0.25, 0.25, 0, 0, 0, 0, 0, 0]), 1.5)
    assert entropy([1.0] + [0.0] * 8) == 0.0


def test_kl_closed_form():
    p, q = [0.5, 0.5], [0.25, 0.75]
    assert math.isclose(kl_divergence(p, q), 1 - 0.5 * math.log2(3), abs_tol=1e-14)
    assert math.isclose(kl_divergence(q, p), 0.75 * math.log2(3) - 1, abs_tol=1e-14)
    assert math.isclose(symmetric_kl(p, q), 0.25 * math.log2(3), abs_tol=1e-14)
    assert kl_divergence(p, p) == 0.0
    assert kl_divergence([0.5, 0.5], [1.0, 0.0]) == math.inf
    assert kl_divergence([1.0, 0.0], [0.5, 0.5]) == 1.0


def test_pairwise_symmetric_kl_matches_pairs():
    rng = np.random.default_rng(1)
    p = witten_bell(rng.integers(0, 6, size=(6, 9)))
    d = pairwise_symmetric_kl(p)
    for i in range(6):
        for j in range(6):
            assert math.isclose(d[i, j], symmetric_kl(p[i], p[j]), abs_tol=1e-12)
    assert np.all(np.diag(d) == 0)


def test_js_closed_form():
    assert math.isclose(jensen_shannon([1, 0], [0, 1]), 1.0)
    # Weighted: mixture (1/4, 3/4), both parts pure -> H(1/4, 3/4).
    h = 0.5 + 0.75 * math.log2(4 / 3)
    assert math.isclose(jensen_shannon([1, 0], [0, 1], w1=0.25), h, abs_tol=1e-14)
    assert math.isclose(weighted_js_from_counts([3, 0], [0, 1]), h, abs_tol=1e-14)
    # Non-degenerate parts: mix = (7/8, 1/8), H(p1) = 1 bit weighted by 1/4.
    js = jensen_shannon([0.5, 0.5], [1.0, 0.0], w1=0.25)
    assert math.isclose(js, 0.125 + 0.875 * math.log2(8 / 7), abs_tol=1e-14)
    assert math.isclose(weighted_js_from_counts([1, 1], [6, 0]), js, abs_tol=1e-14)
    assert jensen_shannon([0.3, 0.7], [0.3, 0.7], w1=0.2) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError):
        jensen_shannon([1, 0], [0, 1], w1=1.5)
    with pytest.raises(ValueError):
        weighted_js_from_counts([0, 0], [1, 1])
