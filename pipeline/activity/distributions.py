"""Discrete distributions over the canonical displacements and divergences between them.

All information quantities are in **bits** (base-2 logarithms), which is the unit the
Bernaola-Galván significance approximation expects (see :mod:`.bernaola_galvan`).

Conventions
-----------
* A *count vector* is an integer array of shape ``(..., k)``; a *distribution* is a float
  array of shape ``(..., k)`` whose last axis sums to one. ``k`` is the alphabet size,
  :data:`N_SYMBOLS` (= 9) for the canonical displacements of :mod:`.symbols`.
* ``0 · log 0 = 0``. KL divergences are ``inf`` when the first distribution puts mass
  where the second puts none; smoothed (Witten–Bell) distributions never do.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

N_SYMBOLS = 9
"""Number of canonical displacements: symbol 0 (stationary) plus eight direction sectors."""

__all__ = [
    "N_SYMBOLS",
    "entropy",
    "jensen_shannon",
    "kl_divergence",
    "ml_distribution",
    "pairwise_symmetric_kl",
    "symbol_counts",
    "symmetric_kl",
    "weighted_js_from_counts",
    "witten_bell",
]


def symbol_counts(symbols: ArrayLike, n_symbols: int = N_SYMBOLS) -> NDArray[np.int64]:
    """Count occurrences of each symbol.

    Args:
        symbols: ``(n,)`` integer symbols in ``0 .. n_symbols - 1``.
        n_symbols: alphabet size ``k``.

    Returns:
        ``(k,)`` int64 counts ``c(x)``.
    """
    s = np.asarray(symbols)
    if s.ndim != 1:
        raise ValueError(f"symbols must be 1-D, got shape {s.shape}")
    if s.size and (not np.issubdtype(s.dtype, np.integer)):
        raise TypeError(f"symbols must be integers, got dtype {s.dtype}")
    if s.size and (s.min() < 0 or s.max() >= n_symbols):
        raise ValueError(f"symbols must lie in 0..{n_symbols - 1}")
    return np.bincount(s.astype(np.int64), minlength=n_symbols).astype(np.int64)


def _as_counts(counts: ArrayLike) -> NDArray[np.float64]:
    c = np.asarray(counts, dtype=np.float64)
    if c.ndim < 1:
        raise ValueError("counts must have at least one axis (the symbol axis)")
    if np.any(c < 0):
        raise ValueError("counts must be non-negative")
    return c


def ml_distribution(counts: ArrayLike) -> NDArray[np.float64]:
    """Maximum-likelihood distribution ``c(x) / N`` along the last axis.

    An empty count vector (``N = 0``) has no ML estimate; it is mapped to the uniform
    distribution, the same choice :func:`witten_bell` makes.

    Args:
        counts: ``(..., k)`` non-negative counts.

    Returns:
        ``(..., k)`` probabilities.
    """
    c = _as_counts(counts)
    n = c.sum(axis=-1, keepdims=True)
    k = c.shape[-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(n > 0, c / np.where(n > 0, n, 1.0), 1.0 / k)
    return p


def witten_bell(counts: ArrayLike) -> NDArray[np.float64]:
    """Witten–Bell smoothed distribution along the last axis.

    With ``N`` observations of ``T`` distinct symbols and ``Z = k − T`` unseen ones::

        p(x) = c(x) / (N + T)          if c(x) > 0
        p(x) = T / (Z · (N + T))       otherwise

    i.e. the mass ``T / (N + T)`` (the ML probability of "a new symbol") is shared equally
    among the unseen symbols.

    Edge cases (documented choices):

    * ``T = k`` (every symbol seen, ``Z = 0``): there is nothing to give the reserved mass
      to, and every ``p(x)`` is already positive, so the ML distribution ``c(x) / N`` is
      returned (the seen-symbol formula renormalised).
    * ``N = 0`` (no observations): the uniform distribution ``1 / k``, the limit of
      maximal ignorance.

    Args:
        counts: ``(..., k)`` non-negative counts; ``k`` is the alphabet size (9 for the
            canonical displacements).

    Returns:
        ``(..., k)`` probabilities, each strictly positive, summing to one.
    """
    c = _as_counts(counts)
    k = c.shape[-1]
    n = c.sum(axis=-1, keepdims=True)
    seen = c > 0
    t = seen.sum(axis=-1, keepdims=True).astype(np.float64)
    z = k - t
    denom = np.where(n > 0, n + t, 1.0)
    p_seen = c / denom
    with np.errstate(divide="ignore", invalid="ignore"):
        p_unseen = np.where(z > 0, t / (np.where(z > 0, z, 1.0) * denom), 0.0)
    p = np.where(seen, p_seen, p_unseen)
    # T = k: ML. (p_seen already equals c/(N+T); renormalise to c/N.)
    full = (z == 0) & (n > 0)
    p = np.where(full, c / np.where(n > 0, n, 1.0), p)
    return np.where(n > 0, p, 1.0 / k)


def _as_prob(p: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(p, dtype=np.float64)
    if a.ndim < 1:
        raise ValueError(f"{name} must have a symbol axis")
    if np.any(a < 0):
        raise ValueError(f"{name} must be non-negative")
    if not np.allclose(a.sum(axis=-1), 1.0, atol=1e-9):
        raise ValueError(f"{name} must sum to one along the last axis")
    return a


def _xlog2x(p: NDArray[np.float64]) -> NDArray[np.float64]:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(p > 0, p * np.log2(np.where(p > 0, p, 1.0)), 0.0)


def entropy(p: ArrayLike) -> NDArray[np.float64] | float:
    """Shannon entropy ``H(p) = −Σ p(x) log2 p(x)`` in bits, along the last axis.

    Args:
        p: ``(..., k)`` distribution(s).

    Returns:
        ``(...)`` entropies (a Python float for a single distribution).
    """
    a = _as_prob(p, "p")
    h = -_xlog2x(a).sum(axis=-1)
    return float(h) if h.ndim == 0 else h


def kl_divergence(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64] | float:
    """Kullback–Leibler divergence ``D(p‖q) = Σ p(x) log2(p(x) / q(x))`` in bits.

    ``inf`` if some ``q(x) = 0 < p(x)``. Broadcasts over leading axes.
    """
    a = _as_prob(p, "p")
    b = _as_prob(q, "q")
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(
            a > 0,
            a * (np.log2(np.where(a > 0, a, 1.0)) - np.log2(np.where(b > 0, b, 1.0))),
            0.0,
        )
        terms = np.where((a > 0) & (b <= 0), np.inf, terms)
    d = terms.sum(axis=-1)
    return float(d) if d.ndim == 0 else d


def symmetric_kl(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64] | float:
    """Symmetric KL distance ``KL(p, q) = D(p‖q) + D(q‖p)`` in bits (paper §5.1)."""
    a = np.asarray(kl_divergence(p, q))
    b = np.asarray(kl_divergence(q, p))
    d = a + b
    return float(d) if d.ndim == 0 else d


def pairwise_symmetric_kl(distributions: ArrayLike) -> NDArray[np.float64]:
    """Matrix of symmetric KL distances between the rows of ``distributions``.

    Uses ``D(p‖q) + D(q‖p) = Σ (p − q)(log2 p − log2 q)``, computed with one matrix product.

    Args:
        distributions: ``(M, k)`` strictly positive distributions (e.g. Witten–Bell
            smoothed).

    Returns:
        ``(M, M)`` symmetric, non-negative matrix with a zero diagonal, in bits.
    """
    p = _as_prob(distributions, "distributions")
    if p.ndim != 2:
        raise ValueError("distributions must be (M, k)")
    if np.any(p <= 0):
        raise ValueError("pairwise symmetric KL needs strictly positive distributions")
    logp = np.log2(p)
    self_term = np.einsum("ij,ij->i", p, logp)
    cross = p @ logp.T  # cross[i, j] = Σ p_i log p_j
    d = self_term[:, None] + self_term[None, :] - cross - cross.T
    d = np.maximum(d, 0.0)
    np.fill_diagonal(d, 0.0)
    return 0.5 * (d + d.T)


def jensen_shannon(p1: ArrayLike, p2: ArrayLike, w1: float = 0.5) -> float:
    """Weighted Jensen–Shannon divergence in bits.

    ``JS(p1, p2) = H(w1 p1 + w2 p2) − (w1 H(p1) + w2 H(p2))`` with ``w2 = 1 − w1``
    (Lin 1991; paper §4.1).

    Args:
        p1, p2: ``(k,)`` distributions.
        w1: weight of ``p1`` in ``[0, 1]``.
    """
    if not 0.0 <= w1 <= 1.0:
        raise ValueError("w1 must lie in [0, 1]")
    a = _as_prob(p1, "p1")
    b = _as_prob(p2, "p2")
    w2 = 1.0 - w1
    mix = w1 * a + w2 * b
    return float(entropy(mix) - (w1 * entropy(a) + w2 * entropy(b)))


def weighted_js_from_counts(left_counts: ArrayLike, right_counts: ArrayLike) -> float:
    """JS divergence of two sub-sequences' ML distributions with weights ``n_l/N, n_r/N``.

    This is the segmentation statistic of paper §4.1 for one split: the left part has
    ``n_l`` symbols, the right ``n_r``, ``N = n_l + n_r``, ``w1 = n_l / N`` (the paper's
    ``k / N``). Both parts must be non-empty.
    """
    cl = _as_counts(left_counts)
    cr = _as_counts(right_counts)
    nl, nr = cl.sum(), cr.sum()
    if nl <= 0 or nr <= 0:
        raise ValueError("both sub-sequences must be non-empty")
    return jensen_shannon(cl / nl, cr / nr, w1=float(nl / (nl + nr)))
