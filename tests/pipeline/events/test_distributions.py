"""Distribution functions against closed-form values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, stats

from pipeline.events.distributions import (
    DISTRIBUTIONS,
    Constant,
    Distribution,
    Gaussian,
    Histogram,
    Maxwell,
    Rayleigh,
    Threshold,
    Uniform,
)


def test_threshold_likelihood_and_fit() -> None:
    d = Threshold(threshold=0.0, p_above=0.8)
    np.testing.assert_allclose(d.likelihood([-1.0, 0.0, 0.3, 5.0]), [0.2, 0.2, 0.8, 0.8])
    assert np.isnan(d.likelihood([np.nan])[0])
    fitted = Threshold.fit([0.0, 1.0, 2.0, 3.0, np.nan], threshold=1.5)
    assert fitted == Threshold(1.5, 0.5)
    assert Threshold(1.5, 0.1).refit([2.0, 2.0, 2.0, 0.0]).p_above == 0.75


def test_histogram_likelihood_and_fit() -> None:
    d = Histogram(edges=(0.0, 1.0, 3.0), probs=(0.25, 0.75))
    x = [-0.1, 0.0, 0.5, 1.0, 2.9, 3.0, 3.1]
    np.testing.assert_allclose(d.likelihood(x), [0, 0.25, 0.25, 0.75, 0.75, 0.75, 0])
    # 2 of 4 samples in bin 0, 1 in bin 1, 1 outside → outside mass 1/4
    fitted = Histogram.fit([0.5, 0.5, 2.0, 5.0], edges=[0.0, 1.0, 3.0])
    np.testing.assert_allclose(fitted.probs, [0.5, 0.25])
    smoothed = Histogram.fit([0.5, 0.5, 2.0, 5.0], edges=[0.0, 1.0, 3.0], alpha=1.0)
    np.testing.assert_allclose(smoothed.probs, [3 / 6, 2 / 6])


def test_uniform() -> None:
    d = Uniform(1.0, 3.0)
    np.testing.assert_allclose(d.likelihood([0.5, 1.0, 2.0, 3.0, 3.5]), [0, 0.5, 0.5, 0.5, 0])
    assert Uniform.fit([2.0, 1.0, 5.0]) == Uniform(1.0, 5.0)


def test_gaussian() -> None:
    d = Gaussian(mu=1.0, sigma=2.0)
    expected = math.exp(-0.5) / (2.0 * math.sqrt(2.0 * math.pi))  # x = 3 is one sigma out
    np.testing.assert_allclose(d.likelihood([3.0, -1.0]), [expected, expected])
    fitted = Gaussian.fit([1.0, 2.0, 3.0, 4.0])
    assert fitted.mu == pytest.approx(2.5)
    assert fitted.sigma == pytest.approx(math.sqrt(1.25))  # ML: ddof = 0


def test_rayleigh() -> None:
    d = Rayleigh(sigma=2.0)
    np.testing.assert_allclose(d.likelihood([1.0, -1.0]), [0.25 * math.exp(-1 / 8), 0.0])
    assert Rayleigh.fit([1.0, 2.0, 3.0]).sigma == pytest.approx(math.sqrt(14 / 6))


def test_maxwell() -> None:
    d = Maxwell(a=2.0)
    expected = math.sqrt(2 / math.pi) * math.exp(-1 / 8) / 8
    np.testing.assert_allclose(d.likelihood([1.0, -0.5]), [expected, 0.0])
    assert Maxwell.fit([1.0, 2.0, 3.0]).a == pytest.approx(math.sqrt(14 / 9))


def test_constant() -> None:
    np.testing.assert_allclose(Constant().likelihood([0.0, 7.0]), [0.5, 0.5])
    assert Constant(0.3).refit([1.0, 2.0]) == Constant(0.3)


@pytest.mark.parametrize(
    "dist", [Gaussian(0.5, 0.7), Rayleigh(1.3), Maxwell(0.9), Uniform(-1.0, 2.0)]
)
def test_densities_integrate_to_one(dist: Distribution) -> None:
    total, _ = integrate.quad(
        lambda v: float(dist.likelihood([v])[0]), -20, 20, points=[0.0], limit=200
    )
    assert total == pytest.approx(1.0, abs=1e-6)


def test_ml_fits_agree_with_scipy_on_seeded_samples() -> None:
    rng = np.random.default_rng(7)
    ray = rng.rayleigh(1.7, size=2000)
    mxw = stats.maxwell.rvs(scale=0.8, size=2000, random_state=rng)
    _, ray_scale = stats.rayleigh.fit(ray, floc=0)
    _, mxw_scale = stats.maxwell.fit(mxw, floc=0)
    assert Rayleigh.fit(ray).sigma == pytest.approx(ray_scale, rel=1e-4)
    assert Maxwell.fit(mxw).a == pytest.approx(mxw_scale, rel=1e-4)
    assert Rayleigh.fit(ray).sigma == pytest.approx(1.7, rel=0.05)


@pytest.mark.parametrize(
    ("factory", "message"),
    [
        (lambda: Gaussian(0.0, 0.0), "sigma must be > 0"),
        (lambda: Gaussian(float("inf"), 1.0), "mu must be finite"),
        (lambda: Threshold(0.0, 1.5), "p_above must be a probability"),
        (lambda: Uniform(2.0, 1.0), r"low \(2.0\) must be less than high \(1.0\)"),
        (lambda: Histogram((0.0, 0.0, 1.0), (0.5, 0.5)), "strictly increasing"),
        (lambda: Histogram((0.0, 1.0), (0.5, 0.5)), r"len\(edges\) - 1 = 1"),
        (lambda: Histogram((0.0, 1.0, 2.0), (0.7, 0.7)), "sum to at most 1"),
        (lambda: Rayleigh(-1.0), "sigma must be > 0"),
        (lambda: Maxwell(0.0), "a must be > 0"),
        (lambda: Constant(2.0), "p must be a probability"),
        (lambda: Gaussian.fit([1.0]), "at least 2"),
        (lambda: Rayleigh.fit([1.0, -2.0]), ">= 0"),
    ],
)
def test_invalid_parameters(factory, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        factory()


def test_registry_and_params_round_trip() -> None:
    examples = [
        Constant(0.4),
        Threshold(1.0, 0.9),
        Histogram((0, 1, 2), (0.3, 0.7)),
        Uniform(0, 2),
        Gaussian(1, 2),
        Rayleigh(3),
        Maxwell(4),
    ]
    assert set(DISTRIBUTIONS) == {d.tag for d in examples}
    for d in examples:
        assert isinstance(d, Distribution)
        assert DISTRIBUTIONS[d.tag](**d.params()) == d
