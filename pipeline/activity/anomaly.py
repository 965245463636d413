"""Poisson frequency models of activities and anomalous-window flagging (paper §6, §7.4).

Two models of the count of one cluster's activities in a window:

* :class:`PoissonActivityModel` — the paper's: activities are independent, the count is
  Poisson.
* :class:`CompoundPoissonActivityModel` — people who arrive together (a group walking
  side by side, a group that stops to talk) are not independent, which the paper names
  as what makes the class exit anomalous; but ordinary groups then look anomalous too
  in a rare cluster (one group of three where 0.05 activities per window are expected
  has ``P(X ≥ 3) ≈ 2·10⁻⁵``). Here *parties* (:func:`group_parties`: activities of one
  cluster starting within ``gap_s`` s and ``radius_m`` m of each other) arrive as a
  Poisson process per cluster and each brings a number of activities drawn from the
  session's party-size distribution; the count is compound Poisson and its tail is
  exact (Panjer recursion, :func:`compound_poisson_tail`).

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
    "CompoundPoissonActivityModel",
    "PoissonActivityModel",
    "compound_poisson_tail",
    "group_parties",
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


def compound_poisson_tail(n: int, lam: float, size_pmf: ArrayLike) -> float:
    """``P(S ≥ n)`` for ``S = Σ_{i=1}^{N} Y_i``, ``N ~ Poisson(lam)``, ``Y_i`` i.i.d. with
    ``P(Y = k) = size_pmf[k]`` (``size_pmf[0]`` must be 0), by Panjer's recursion
    ``g_0 = e^{−λ}``, ``g_k = (λ/k) Σ_{j=1}^{k} j f_j g_{k−j}``.

    With ``size_pmf = [0, 1]`` this is the Poisson upper tail.
    """
    f = np.asarray(size_pmf, dtype=np.float64)
    if f.ndim != 1 or f.size < 2 or abs(f[0]) > 1e-12 or np.any(f < 0):
        raise ValueError("size_pmf must be a 1-D pmf over sizes 0, 1, … with P(0) = 0")
    if lam < 0:
        raise ValueError("lam must be non-negative")
    n = int(n)
    if n <= 0:
        return 1.0
    f = f / f.sum()
    g = np.zeros(n)
    g[0] = np.exp(-lam)
    jf = np.arange(f.size) * f
    for k in range(1, n):
        j = np.arange(1, min(k, f.size - 1) + 1)
        g[k] = lam / k * float(np.dot(jf[j], g[k - j]))
    return float(min(1.0, max(0.0, 1.0 - g.sum())))


def group_parties(
    times: ArrayLike,
    labels: ArrayLike,
    xy: ArrayLike,
    gap_s: float = 2.0,
    radius_m: float = 2.0,
) -> NDArray[np.int64]:
    """Party of every activity: activities of the *same cluster* whose start times are
    within ``gap_s`` s and start positions within ``radius_m`` m of an earlier member
    (single linkage, in time order) form one party.

    Args:
        times: ``(E,)`` activity start times, s.
        labels: ``(E,)`` cluster labels.
        xy: ``(E, 2)`` start positions, world m.

    Returns:
        ``(E,)`` party index of each activity (the index of the party's first activity).
    """
    t = np.asarray(times, dtype=np.float64)
    lab = np.asarray(labels, dtype=np.int64)
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if not (t.shape == lab.shape == p.shape[:1]):
        raise ValueError("times (E,), labels (E,) and xy (E, 2) must agree")
    order = np.argsort(t, kind="stable")
    party = np.arange(t.size)
    recent: dict[int, list[int]] = {}
    for i in order.tolist():
        c = int(lab[i])
        live = [k for k in recent.get(c, []) if t[i] - t[k] <= gap_s]
        for k in live:
            if float(np.hypot(*(p[i] - p[k]))) <= radius_m:
                party[i] = party[k]
                break
        live.append(i)
        recent[c] = live
    return party


@dataclass(frozen=True)
class CompoundPoissonActivityModel:
    """Per-cluster compound Poisson model of activity counts per window.

    Attributes:
        party_rates: ``(C,)`` expected parties per window ``λ_c``.
        size_pmf: ``(K + 1,)`` party-size distribution, ``size_pmf[0] = 0`` (pooled over
            clusters: parties are few per cluster).
        window_s: window length, seconds.
    """

    party_rates: NDArray[np.float64]
    size_pmf: NDArray[np.float64]
    window_s: float = WINDOW_S

    @classmethod
    def fit(
        cls,
        labels: ArrayLike,
        party: ArrayLike,
        n_clusters: int,
        duration_s: float,
        window_s: float = WINDOW_S,
    ) -> CompoundPoissonActivityModel:
        """ML fit from a session: ``λ_c`` = parties of cluster ``c`` / duration × window
        (the paper's estimate, applied to parties); sizes = empirical pmf.

        Args:
            labels: ``(E,)`` cluster of each activity.
            party: ``(E,)`` party id of each activity (any integers; equal = same party;
                all members of a party share its cluster).
        """
        lab = np.asarray(labels, dtype=np.int64)
        pa = np.asarray(party, dtype=np.int64)
        if not duration_s > 0:
            raise ValueError("duration_s must be positive")
        if pa.shape != lab.shape:
            raise ValueError("labels and party must be (E,)")
        _, first, sizes = np.unique(pa, return_index=True, return_counts=True)
        head_lab = lab[first] if first.size else np.zeros(0, np.int64)
        rates = np.bincount(head_lab, minlength=n_clusters) / duration_s * window_s
        pmf = (
            np.bincount(sizes, minlength=2).astype(np.float64) if sizes.size else np.array([0, 1.0])
        )
        pmf[0] = 0.0
        return cls(rates.astype(np.float64), pmf / pmf.sum(), float(window_s))

    def mean_counts(self) -> NDArray[np.float64]:
        """``(C,)`` expected activities per window, ``λ_c · E[size]``."""
        return self.party_rates * float(np.dot(np.arange(self.size_pmf.size), self.size_pmf))

    def tail_probabilities(self, counts: ArrayLike) -> NDArray[np.float64]:
        """``P(S_c ≥ n)`` for ``(W, C)`` activity counts."""
        c = np.asarray(counts, dtype=np.int64)
        out = np.ones(c.shape, dtype=np.float64)
        for idx in zip(*np.nonzero(c > 0), strict=True):
            out[idx] = compound_poisson_tail(int(c[idx]), float(self.party_rates[idx[-1]]),
                                             self.size_pmf)  # fmt: skip
        return out
