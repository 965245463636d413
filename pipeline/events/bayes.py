"""Bayesian inference over hypotheses (Eq. 2–4 of the left-luggage paper), vectorised over time.

Shapes: H hypotheses, E pieces of evidence, T time steps (frames).

* Eq. 2 — :func:`posterior_joint`: P(H_i | E) = P(E | H_i) P(H_i) / Σ_j P(E | H_j) P(H_j)
  from a joint likelihood of shape (H, T).
* Eq. 3 — :func:`posterior_competing`: the same with conditionally independent
  evidence, P(E | H_i) = Π_k P(E_k | H_i), from per-evidence likelihoods (H, E, T).
* Eq. 4 — :func:`posterior_single`: one hypothesis H against its negation ¬H, with
  P(E_k | ¬H) = 0.5 (:data:`DEFAULT_P_NOT_H`) where it is unknown.

Missing evidence: a NaN likelihood (evidence value unavailable at that time, e.g.
"distance 0.5 s ago" during the first 0.5 s) is marginalised out, i.e. replaced
by 1 for every hypothesis — summing a normalised conditional over all values of
the evidence gives 1, so the factor drops from Eq. 3.

Zero denominator: when every hypothesis has zero joint probability at a time
step (the evidence is impossible under the model), the posterior is undefined.
``zero_denominator`` chooses what to return there: ``"nan"`` (default) — NaN for
every hypothesis; ``"uniform"`` — 1/H each (1/2 for Eq. 4); ``"prior"`` — the priors.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "DEFAULT_P_NOT_H",
    "ZeroDenominator",
    "combine_evidence",
    "posterior_competing",
    "posterior_joint",
    "posterior_single",
]

#: P(E_i | ¬H) used by Eq. 4 when it is unknown or hard to estimate (paper §3.1)
DEFAULT_P_NOT_H = 0.5

ZeroDenominator = Literal["nan", "uniform", "prior"]


def _priors(priors: ArrayLike, n: int) -> np.ndarray:
    p = np.asarray(priors, dtype=float)
    if p.shape != (n,):
        raise ValueError(f"priors must have shape ({n},), got {p.shape}")
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        raise ValueError("priors must be finite and >= 0")
    if not np.isclose(p.sum(), 1.0, atol=1e-6):
        raise ValueError(f"priors must sum to 1, got {p.sum():.6g}")
    return p


def combine_evidence(likelihoods: ArrayLike) -> np.ndarray:
    """Product over the evidence axis (axis −2) with NaN factors treated as 1.

    ``likelihoods``: (..., E, T) per-evidence likelihoods → (..., T) joint likelihood
    under the conditional-independence assumption of Eq. 3.
    """
    lik = np.asarray(likelihoods, dtype=float)
    if lik.ndim < 2:
        raise ValueError(f"likelihoods must have shape (..., E, T), got {lik.shape}")
    if np.any(lik < 0):
        raise ValueError("likelihoods must be >= 0")
    return np.prod(np.where(np.isnan(lik), 1.0, lik), axis=-2)


def posterior_joint(
    joint: ArrayLike, priors: ArrayLike, *, zero_denominator: ZeroDenominator = "nan"
) -> np.ndarray:
    """Eq. 2: posteriors (H, T) from joint likelihoods P(E(t) | H_i) of shape (H, T).

    ``priors``: (H,), non-negative, summing to 1.
    """
    lik = np.asarray(joint, dtype=float)
    if lik.ndim != 2:
        raise ValueError(f"joint likelihoods must have shape (H, T), got {lik.shape}")
    if np.any(np.isnan(lik)) or np.any(lik < 0):
        raise ValueError("joint likelihoods must be non-NaN and >= 0")
    p = _priors(priors, lik.shape[0])
    num = lik * p[:, None]
    den = num.sum(axis=0)
    zero = den <= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        post = num / den
    if np.any(zero):
        if zero_denominator == "nan":
            fill = np.full(lik.shape[0], np.nan)
        elif zero_denominator == "uniform":
            fill = np.full(lik.shape[0], 1.0 / lik.shape[0])
        elif zero_denominator == "prior":
            fill = p
        else:
            raise ValueError(
                f"zero_denominator must be 'nan', 'uniform' or 'prior', got {zero_denominator!r}"
            )
        post[:, zero] = fill[:, None]
    return post


def posterior_competing(
    likelihoods: ArrayLike, priors: ArrayLike, *, zero_denominator: ZeroDenominator = "nan"
) -> np.ndarray:
    """Eq. 3: posteriors (H, T) of competing hypotheses with conditionally independent evidence.

    ``likelihoods``: (H, E, T), entry [i, k, t] = P(E_k = e_k(t) | H_i) (NaN = missing
    evidence, marginalised out). ``priors``: (H,).
    """
    lik = np.asarray(likelihoods, dtype=float)
    if lik.ndim != 3:
        raise ValueError(f"likelihoods must have shape (H, E, T), got {lik.shape}")
    return posterior_joint(combine_evidence(lik), priors, zero_denominator=zero_denominator)


def posterior_single(
    likelihoods_h: ArrayLike,
    likelihoods_not_h: ArrayLike | None = None,
    prior: float = 0.5,
    *,
    zero_denominator: ZeroDenominator = "nan",
) -> np.ndarray:
    """Eq. 4: P(H | E_1..E_n) of shape (T,) for a hypothesis without competitors.

    ``likelihoods_h``: (E, T), P(E_k = e_k(t) | H). ``likelihoods_not_h``: (E, T),
    P(E_k = e_k(t) | ¬H); None means unknown, i.e. 0.5 for every k and t; NaN
    entries of either are missing evidence. ``prior``: P(H); P(¬H) = 1 − P(H).
    ``zero_denominator="uniform"`` gives 0.5.
    """
    lik_h = np.asarray(likelihoods_h, dtype=float)
    if lik_h.ndim != 2:
        raise ValueError(f"likelihoods_h must have shape (E, T), got {lik_h.shape}")
    if likelihoods_not_h is None:
        lik_n = np.where(np.isnan(lik_h), np.nan, DEFAULT_P_NOT_H)
    else:
        lik_n = np.asarray(likelihoods_not_h, dtype=float)
        if lik_n.shape != lik_h.shape:
            raise ValueError(
                f"likelihoods_not_h must have the shape of likelihoods_h {lik_h.shape}, "
                f"got {lik_n.shape}"
            )
    prior = float(prior)
    if not 0.0 <= prior <= 1.0:
        raise ValueError(f"prior must be in [0, 1], got {prior!r}")
    stacked = np.stack([lik_h, lik_n])
    post = posterior_competing(stacked, [prior, 1.0 - prior], zero_denominator=zero_denominator)
    return post[0]
