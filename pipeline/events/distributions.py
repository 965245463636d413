"""Conditional distribution functions P(E = x | H) of the Bayesian event layer.

The left-luggage paper (§3.1) provides {Histogram, Threshold, Uniform, Gaussian,
Rayleigh, Maxwell}; :class:`Constant` is added for the "unknown" conditional
(Eq. 4 uses P(E|¬H) = 0.5 when it is hard to estimate).

Every distribution is a small frozen dataclass with

* ``likelihood(x)`` — element-wise value for evidence values ``x`` of any shape,
  returning an array of the same shape. Discrete families (:class:`Histogram`,
  :class:`Threshold`, :class:`Constant`) return a probability mass in [0, 1];
  continuous families return a density in units of 1/[x] (1/m for a distance).
  Within one evidence variable all hypotheses should use families of the same
  kind so that the ratios in Eq. 3 are meaningful. NaN evidence gives NaN (the
  inference layer treats NaN as missing evidence, see :mod:`pipeline.events.bayes`).
* ``fit(samples, ...)`` (classmethod) — maximum-likelihood parameters from 1-D
  samples (NaNs dropped); structural parameters (threshold, bin edges) are passed
  explicitly and kept fixed.
* ``refit(samples)`` — the same family, structural parameters kept, the others
  re-estimated by ML (used by :func:`pipeline.events.model_file.fit_model`).
* ``params()`` — the parameters as a plain dict (the YAML form, without the
  ``distribution`` tag).

Parameters are validated at construction; violations raise :class:`ValueError`
with a message naming the parameter.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, Self, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

__all__ = [
    "DISTRIBUTIONS",
    "Constant",
    "Distribution",
    "Gaussian",
    "Histogram",
    "Maxwell",
    "Rayleigh",
    "Threshold",
    "Uniform",
]


@runtime_checkable
class Distribution(Protocol):
    """What the inference layer needs from a conditional distribution."""

    tag: ClassVar[str]

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        """P(E = x | H) element-wise; same shape as ``x``."""
        ...

    def refit(self, samples: ArrayLike) -> Distribution:
        """The same family with parameters re-estimated from ``samples``."""
        ...

    def params(self) -> dict[str, Any]:
        """Parameters as a plain (YAML-serialisable) dict."""
        ...


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def _positive(name: str, value: float) -> float:
    value = _finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return value


def _probability(name: str, value: float) -> float:
    value = _finite(name, value)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")
    return value


def _samples(samples: ArrayLike, family: str, minimum: int = 1) -> np.ndarray:
    """1-D float array of the finite samples; ValueError if too few remain."""
    arr = np.asarray(samples, dtype=float).ravel()
    arr = arr[~np.isnan(arr)]
    if arr.size < minimum:
        raise ValueError(f"{family}.fit needs at least {minimum} non-NaN sample(s), got {arr.size}")
    return arr


def _nan_like(x: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Put NaN back where the evidence was NaN."""
    return np.where(np.isnan(x), np.nan, values)


@dataclass(frozen=True)
class Constant:
    """P(E = x | H) = p for every x: the "unknown conditional" (paper default p = 0.5)."""

    p: float = 0.5
    tag: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        object.__setattr__(self, "p", _probability("p", self.p))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return _nan_like(x, np.full(x.shape, self.p))

    @classmethod
    def fit(cls, samples: ArrayLike, p: float = 0.5) -> Self:
        """Nothing to learn from samples: returns ``Constant(p)``."""
        _samples(samples, "Constant", minimum=0)
        return cls(p)

    def refit(self, samples: ArrayLike) -> Self:
        return self

    def params(self) -> dict[str, Any]:
        return {"p": self.p}


@dataclass(frozen=True)
class Threshold:
    """Two-valued evidence: P(x > threshold | H) = p_above, P(x <= threshold | H) = 1 - p_above.

    ``threshold`` is in the evidence's units. The paper's zone example uses
    threshold 0 m ("distance = 0" vs "distance > 0"); a boolean evidence coded
    0/1 uses threshold 0.5.
    """

    threshold: float
    p_above: float
    tag: ClassVar[str] = "threshold"

    def __post_init__(self) -> None:
        object.__setattr__(self, "threshold", _finite("threshold", self.threshold))
        object.__setattr__(self, "p_above", _probability("p_above", self.p_above))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        with np.errstate(invalid="ignore"):
            above = x > self.threshold
        return _nan_like(x, np.where(above, self.p_above, 1.0 - self.p_above))

    @classmethod
    def fit(cls, samples: ArrayLike, threshold: float) -> Self:
        """ML estimate p_above = fraction of samples strictly above ``threshold``."""
        arr = _samples(samples, "Threshold")
        return cls(threshold, float(np.mean(arr > threshold)))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples, self.threshold)

    def params(self) -> dict[str, Any]:
        return {"threshold": self.threshold, "p_above": self.p_above}


@dataclass(frozen=True)
class Histogram:
    """Piecewise-constant probability mass over bins.

    ``edges`` has shape (B+1,), strictly increasing, in evidence units; ``probs``
    has shape (B,) with the probability mass of each bin (not a density), summing
    to at most 1 — the remainder is the mass outside [edges[0], edges[-1]], which
    gets likelihood 0. Bins are half-open [e_i, e_{i+1}) except the last, which
    includes its right edge.
    """

    edges: tuple[float, ...]
    probs: tuple[float, ...]
    tag: ClassVar[str] = "histogram"

    def __post_init__(self) -> None:
        edges = np.asarray(self.edges, dtype=float).ravel()
        probs = np.asarray(self.probs, dtype=float).ravel()
        if edges.size < 2:
            raise ValueError(f"edges needs at least 2 values, got {edges.size}")
        if not np.all(np.isfinite(edges)):
            raise ValueError("edges must be finite")
        if np.any(np.diff(edges) <= 0):
            raise ValueError("edges must be strictly increasing")
        if probs.size != edges.size - 1:
            raise ValueError(
                f"probs needs len(edges) - 1 = {edges.size - 1} values, got {probs.size}"
            )
        if not np.all(np.isfinite(probs)) or np.any(probs < 0):
            raise ValueError("probs must be finite and >= 0")
        if probs.sum() > 1.0 + 1e-9:
            raise ValueError(f"probs must sum to at most 1, got {probs.sum():.6g}")
        object.__setattr__(self, "edges", tuple(float(e) for e in edges))
        object.__setattr__(self, "probs", tuple(float(p) for p in probs))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        edges = np.asarray(self.edges)
        probs = np.asarray(self.probs)
        idx = np.searchsorted(edges, x, side="right") - 1
        idx = np.where(x == edges[-1], edges.size - 2, idx)  # closed last bin
        inside = (idx >= 0) & (idx < probs.size)
        values = np.where(inside, probs[np.clip(idx, 0, probs.size - 1)], 0.0)
        return _nan_like(x, values)

    @classmethod
    def fit(cls, samples: ArrayLike, edges: Sequence[float], alpha: float = 0.0) -> Self:
        """ML bin masses counts / N with optional additive (Laplace) smoothing ``alpha``.

        Samples outside the edges count towards N (their mass is "outside").
        """
        arr = _samples(samples, "Histogram")
        alpha = _finite("alpha", alpha)
        if alpha < 0:
            raise ValueError(f"alpha must be >= 0, got {alpha!r}")
        edges_arr = np.asarray(edges, dtype=float)
        counts, _ = np.histogram(arr, bins=edges_arr)
        probs = (counts + alpha) / (arr.size + alpha * counts.size)
        return cls(tuple(edges_arr), tuple(probs))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples, self.edges)

    def params(self) -> dict[str, Any]:
        return {"edges": list(self.edges), "probs": list(self.probs)}


@dataclass(frozen=True)
class Uniform:
    """Uniform density 1 / (high - low) on [low, high], 0 elsewhere (units 1/[x])."""

    low: float
    high: float
    tag: ClassVar[str] = "uniform"

    def __post_init__(self) -> None:
        object.__setattr__(self, "low", _finite("low", self.low))
        object.__setattr__(self, "high", _finite("high", self.high))
        if not self.low < self.high:
            raise ValueError(f"low ({self.low}) must be less than high ({self.high})")

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return _nan_like(x, stats.uniform.pdf(x, loc=self.low, scale=self.high - self.low))

    @classmethod
    def fit(cls, samples: ArrayLike) -> Self:
        """ML estimate: [min, max] of the samples (needs two distinct values)."""
        arr = _samples(samples, "Uniform", minimum=2)
        return cls(float(arr.min()), float(arr.max()))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples)

    def params(self) -> dict[str, Any]:
        return {"low": self.low, "high": self.high}


@dataclass(frozen=True)
class Gaussian:
    """Normal density N(x; mu, sigma²) (units 1/[x]); ``mu`` and ``sigma`` in [x] units."""

    mu: float
    sigma: float
    tag: ClassVar[str] = "gaussian"

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu", _finite("mu", self.mu))
        object.__setattr__(self, "sigma", _positive("sigma", self.sigma))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return _nan_like(x, stats.norm.pdf(x, loc=self.mu, scale=self.sigma))

    @classmethod
    def fit(cls, samples: ArrayLike) -> Self:
        """ML estimate: sample mean and (biased, ddof = 0) standard deviation."""
        arr = _samples(samples, "Gaussian", minimum=2)
        mu, sigma = stats.norm.fit(arr)
        return cls(float(mu), float(sigma))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples)

    def params(self) -> dict[str, Any]:
        return {"mu": self.mu, "sigma": self.sigma}


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh density x/σ² · exp(−x²/2σ²) for x >= 0, 0 for x < 0 (e.g. a speed).

    The ML estimate of σ from samples x_i is sqrt(Σ x_i² / 2N).
    """

    sigma: float
    tag: ClassVar[str] = "rayleigh"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", _positive("sigma", self.sigma))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return _nan_like(x, stats.rayleigh.pdf(x, scale=self.sigma))

    @classmethod
    def fit(cls, samples: ArrayLike) -> Self:
        arr = _samples(samples, "Rayleigh")
        if np.any(arr < 0):
            raise ValueError("Rayleigh.fit needs samples >= 0")
        return cls(float(np.sqrt(np.mean(arr**2) / 2.0)))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples)

    def params(self) -> dict[str, Any]:
        return {"sigma": self.sigma}


@dataclass(frozen=True)
class Maxwell:
    """Maxwell(-Boltzmann) density sqrt(2/π) x² exp(−x²/2a²) / a³ for x >= 0.

    The ML estimate of the scale a from samples x_i is sqrt(Σ x_i² / 3N).
    """

    a: float
    tag: ClassVar[str] = "maxwell"

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _positive("a", self.a))

    def likelihood(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return _nan_like(x, stats.maxwell.pdf(x, scale=self.a))

    @classmethod
    def fit(cls, samples: ArrayLike) -> Self:
        arr = _samples(samples, "Maxwell")
        if np.any(arr < 0):
            raise ValueError("Maxwell.fit needs samples >= 0")
        return cls(float(np.sqrt(np.mean(arr**2) / 3.0)))

    def refit(self, samples: ArrayLike) -> Self:
        return type(self).fit(samples)

    def params(self) -> dict[str, Any]:
        return {"a": self.a}


#: tag used in event-model files → distribution class
DISTRIBUTIONS: dict[str, type] = {
    cls.tag: cls for cls in (Constant, Threshold, Histogram, Uniform, Gaussian, Rayleigh, Maxwell)
}
