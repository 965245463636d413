"""Split profile, Bernaola-Galván significance and the calibration fitter."""

import json
import math

import numpy as np
import pytest
from scipy import stats

from pipeline.activity.bernaola_galvan import (
    DEFAULT_CONSTANTS_PATH,
    PUBLISHED_K4,
    BGConstants,
    critical_divergence,
    effective_n,
    fit_constants,
    load_constants,
    significance,
    simulate_dmax,
)
from pipeline.activity.distributions import symbol_counts, weighted_js_from_counts
from pipeline.activity.split_profile import best_split, cumulative_counts, split_profile


def test_split_profile_matches_brute_force():
    rng = np.random.default_rng(7)
    s = rng.integers(0, 9, size=60)
    prof = split_profile(cumulative_counts(s))
    brute = [
        weighted_js_from_counts(symbol_counts(s[:i]), symbol_counts(s[i:])) for i in range(1, 60)
    ]
    np.testing.assert_allclose(prof, brute, atol=1e-12)


def test_split_profile_batched():
    rng = np.random.default_rng(8)
    s = rng.integers(0, 9, size=(4, 30))
    prof = split_profile(cumulative_counts(s))
    for b in range(4):
        np.testing.assert_allclose(prof[b], split_profile(cumulative_counts(s[b])))


def test_best_split_clean_change():
    s = np.array([0] * 50 + [1] * 50)
    i, d = best_split(s)
    assert i == 50
    assert math.isclose(d, 1.0, abs_tol=1e-12)  # H(1/2,1/2) - 0
    i, _ = best_split(s, min_len=60 // 2)
    assert i == 50
    with pytest.raises(ValueError):
        best_split(s[:5], min_len=3)


def test_significance_closed_form_two_dof():
    # k = 3 -> chi-square with 2 dof: F(x) = 1 - exp(-x/2). N_eff = ln N.
    c = BGConstants(a=1.0, b=0.0, beta=0.5, n_symbols=3)
    n, x = 100, 0.05
    expected = (1.0 - math.exp(-0.5 * 0.5 * 2 * n * math.log(2) * x)) ** math.log(n)
    assert math.isclose(significance(x, n, c), expected, rel_tol=1e-12)
    crit = critical_divergence(n, 0.9, c)
    # Inverse by hand: 1 - exp(-beta N ln2 x) = 0.9^(1/ln N).
    by_hand = -math.log(1 - 0.9 ** (1 / math.log(n))) / (0.5 * n * math.log(2))
    assert math.isclose(crit, by_hand, rel_tol=1e-10)
    assert math.isclose(significance(crit, n, c), 0.9, rel_tol=1e-10)


def test_effective_n_clipped():
    assert effective_n(5, PUBLISHED_K4) == 1.0  # 2.44 ln 5 - 6.15 < 1
    assert math.isclose(effective_n(1000, PUBLISHED_K4), 2.44 * math.log(1000) - 6.15)
    with pytest.raises(ValueError):
        effective_n(1, PUBLISHED_K4)


def test_calibrated_constants_file():
    c = load_constants()
    assert c.n_symbols == 9
    data = json.loads(DEFAULT_CONSTANTS_PATH.read_text())
    for key in ("seed", "n_grid", "trials"):
        assert key in data["settings"]
    assert min(data["settings"]["n_grid"]) <= 50 and max(data["settings"]["n_grid"]) >= 2000
    # The stored fit must reproduce the nominal 10 % false-split rate at 90 %.
    rates = [row["false_split_rate_at_0.9"] for row in data["fit"]["per_n"]]
    assert all(0.08 <= r <= 0.12 for r in rates)
    assert 0.5 < c.beta < 1.5


def test_simulate_dmax_matches_best_split():
    rng = np.random.default_rng(11)
    got = simulate_dmax(40, 25, np.random.default_rng(11))
    seqs = rng.choice(9, size=(25, 40))
    np.testing.assert_allclose(got, [best_split(s)[1] for s in seqs], atol=1e-12)


def test_fit_recovers_known_constants():
    # Draw D_max from the model itself by inverse transform; the fit must recover it.
    true = BGConstants(a=2.6, b=-4.0, beta=0.85, n_symbols=9)
    rng = np.random.default_rng(5)
    samples = {}
    for n in (50, 100, 300, 1000, 2000):
        u = rng.uniform(size=4000)
        neff = true.a * math.log(n) + true.b
        samples[n] = stats.chi2.ppf(u ** (1 / neff), df=8) / (true.beta * 2 * n * math.log(2))
    rep = fit_constants(samples, initial=(2.0, -2.0, 1.0))
    c = rep.constants
    assert c.a == pytest.approx(true.a, abs=0.3)
    assert c.b == pytest.approx(true.b, abs=1.2)
    assert c.beta == pytest.approx(true.beta, rel=0.05)
    assert rep.max_abs_cdf_error < 0.03
    for row in rep.per_n:
        assert abs(row["false_split_rate_at_0.9"] - 0.1) < 0.025
