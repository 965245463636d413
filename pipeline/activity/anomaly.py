"""Poisson frequency models of activities and anomalous-window flagging (paper §6, §7.4).

The number of activities of one cluster in a window of ``window_s`` seconds (paper:
5 minutes) is modelled as Poisson with mean ``μ``. The ML estimate of ``μ`` from training
data is the total number of occurrences divided by the observed duration, times the
window length (equal to the mean count per window when whole windows are used). A
monitored window whose count has a tail probability below a threshold is anomalous:
by default the *upper* tail ``P(X ≥ n)`` (bursts such as a class letting out);
``"lower"`` gives ``P(X ≤ n)`` (unexpected absence) and ``"two-sided"`` twice the
smaller tail, capped at 1. With ``μ = 0`` the model is degenerate: any count ``n > 0`` has
upper-tail probability 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

__all__ = [
    "WINDOW_S",
    "PoissonActivityModel",
    "poisson_tail_probability",
    "window_counts",
]

WINDOW_S = 300.0
"""Counting window of the paper, seconds (5 minutes)."""

Tail = Literal["upper", "lower", "two-sided"]


def poisson_tail_probability(n: ArrayLike, mu: ArrayLike, tail: Tail = "upper") -> NDArray:
    """Tail probability of observing count ``n`` under ``Poisson(μ)``.

    Args:
        n: counts (non-negative integers), any shape broadcastable with ``mu``.
        mu: means ``≥ 0``.
        tail: ``"upper"`` → ``P(X ≥ n) = sf(n − 1)``; ``"lower"`` → ``P(X ≤ n) = cdf(n)``;
            ``"two-sided"`` → ``min(1, 2 · min(upper, lower))``.
    """
    nn = np.asarray(n)
    m = np.asarray(mu, dtype=np.float64)
    if np.any(nn < 0) or np.any(m < 0):
        raise ValueError("counts and means must be non-negative")
    upper = stats.poisson.sf(nn - 1, m)
    lower = stats.poisson.cdf(nn, m)
    if tail == "upper":
        out = upper
    elif tail == "lower":
        out = lower
    elif tail == "two-sided":
        out = np.minimum(1.0, 2.0 * np.minimum(upper, lower))
    else:
        raise ValueError(f"unknown tail {tail!r}")
    return np.asarray(out, dtype=np.float64)


def window_counts(
    event_times: ArrayLike,
    labels: ArrayLike,
    n_clusters: int,
    t_start: float,
    t_end: float,
    window_s: float = WINDOW_S,
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Count activities per cluster in consecutive windows.

    Only whole windows ``[t_start + j·w, t_start + (j+1)·w)`` inside ``[t_start, t_end]``
    are kept; events outside them are ignored.

    Args:
        event_times: ``(E,)`` activity times (e.g. segment start), seconds.
        labels: ``(E,)`` cluster labels ``0 … C−1``.
        n_clusters: ``C``.
        t_start, t_end: observation span, seconds.
        window_s: window length, seconds.

    Returns:
        ``(counts (W, C), window_starts (W,))``.
    """
    t = np.asarray(event_times, dtype=np.float64)
    lab = np.asarray(labels, dtype=np.int64)
    if t.shape != lab.shape or t.ndim != 1:
        raise ValueError("event_times and labels must be (E,)")
    if lab.size and (lab.min() < 0 or lab.max() >= n_clusters):
        raise ValueError(f"labels must lie in 0..{n_clusters - 1}")
    if not window_s > 0:
        raise ValueError("window_s must be positive")
    n_win = int(np.floor((t_end - t_start) / window_s + 1e-9))
    if n_win < 1:
        raise ValueError("observation span shorter than one window")
    w = np.floor((t - t_start) / window_s).astype(np.int64)
    ok = (t >= t_start) & (w < n_win)
    counts = np.zeros((n_win, n_clusters), dtype=np.int64)
    np.add.at(counts, (w[ok], lab[ok]), 1)
    return counts, t_start + window_s * np.arange(n_win)


@dataclass(frozen=True)
class PoissonActivityModel:
    """Per-cluster Poisson model of activity counts per window.

    Attributes:
        rates: ``(C,)`` expected counts per window ``μ_c``.
        window_s: window length, seconds.
    """

    rates: NDArray[np.float64]
    window_s: float = WINDOW_S

    @classmethod
    def fit(cls, counts: ArrayLike, window_s: float = WINDOW_S) -> PoissonActivityModel:
        """ML fit from training window counts ``(W, C)``: ``μ_c`` = mean count per window."""
        c = np.asarray(counts, dtype=np.float64)
        if c.ndim != 2 or c.shape[0] < 1:
            raise ValueError("counts must be (W, C) with W >= 1")
        if np.any(c < 0):
            raise ValueError("counts must be non-negative")
        return cls(c.mean(axis=0), float(window_s))

    @classmethod
    def fit_events(
        cls,
        labels: ArrayLike,
        n_clusters: int,
        duration_s: float,
        window_s: float = WINDOW_S,
    ) -> PoissonActivityModel:
        """ML fit as in the paper: occurrences per cluster / duration × window length."""
        lab = np.asarray(labels, dtype=np.int64)
        if not duration_s > 0:
            raise ValueError("duration_s must be positive")
        n = np.bincount(lab, minlength=n_clusters).astype(np.float64)
        return cls(n / duration_s * window_s, float(window_s))

    def pmf(self, counts: ArrayLike) -> NDArray[np.float64]:
        """``p(n) = μ^n e^{−μ} / n!`` for ``(W, C)`` counts (paper Fig. 8b)."""
        return np.asarray(stats.poisson.pmf(np.asarray(counts), self.rates), dtype=np.float64)

    def tail_probabilities(self, counts: ArrayLike, tail: Tail = "upper") -> NDArray[np.float64]:
        """Tail probabilities of ``(W, C)`` counts (see :func:`poisson_tail_probability`)."""
        return poisson_tail_probability(counts, self.rates, tail)

    def flag(
        self, counts: ArrayLike, threshold: float = 1e-3, tail: Tail = "upper"
    ) -> NDArray[np.bool_]:
        """``(W, C)`` mask of window/cluster counts with tail probability ``< threshold``."""
        return self.tail_probabilities(counts, tail) < threshold
