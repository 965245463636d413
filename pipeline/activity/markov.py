"""Markov models of activity sequences with explicit start and end states (paper §5).

A person's activity sequence is the list of cluster labels ``0 … C−1`` of their
consecutive segments (:mod:`.clustering`). A model ``M = ⟨S, T, s0⟩`` has one state per
cluster plus the special start state ``C0`` (entering the environment) and end state
``C⊥`` (leaving it). Internally states are indexed::

    0            start (C0)        — only outgoing transitions, to clusters
    1 … C        clusters 0 … C−1  — transitions to clusters or to the end
    C + 1        end (C⊥)          — absorbing, no outgoing transitions

Transition probabilities are ML estimates from transition counts, smoothed so every
allowed transition has probability in ``(0, 1)`` (the paper's ``T: S×S → (0, 1)``):
Witten–Bell per row by default (same rule as for displacement distributions; a row
never visited is uniform), or additive (Lidstone) with pseudo-count ``alpha``.

The probability of a (partial) sequence is ``p(P, m) = Π_i t(s_{i−1}, s_i)``, starting
from ``C0`` if the sequence starts when the person entered (``from_start``), and
optionally closing with the transition to ``C⊥`` (``to_end``). Log-probabilities are
natural logarithms.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .distributions import witten_bell

__all__ = ["MarkovModel", "fit_markov_model", "most_likely_model"]

Smoothing = Literal["witten-bell", "additive"]


@dataclass(frozen=True)
class MarkovModel:
    """Markov model over ``C`` activity clusters plus start/end states.

    Attributes:
        n_clusters: ``C``.
        counts: ``(C + 2, C + 2)`` transition counts, indexed as in the module doc.
        transition: ``(C + 2, C + 2)`` transition probabilities; rows ``0 … C`` sum to
            one, the end row is zero, the start column is zero.
    """

    n_clusters: int
    counts: NDArray[np.int64]
    transition: NDArray[np.float64]

    @property
    def end(self) -> int:
        """Label used for the end state in next-state results (``= C``)."""
        return self.n_clusters

    def _states(self, labels: Sequence[int]) -> NDArray[np.int64]:
        lab = np.asarray(labels, dtype=np.int64)
        if lab.ndim != 1:
            raise ValueError("labels must be 1-D")
        if lab.size and (lab.min() < 0 or lab.max() >= self.n_clusters):
            raise ValueError(f"labels must lie in 0..{self.n_clusters - 1}")
        return lab + 1

    def transition_prob(self, frm: int | None, to: int | None) -> float:
        """``t(frm → to)``; ``frm=None`` is the start state, ``to=None`` the end state."""
        i = 0 if frm is None else int(frm) + 1
        j = self.n_clusters + 1 if to is None else int(to) + 1
        return float(self.transition[i, j])

    def log_prob(
        self, labels: Sequence[int], *, from_start: bool = True, to_end: bool = False
    ) -> float:
        """Natural log of ``p(P, m)`` for a label sequence.

        Args:
            labels: ``(n,)`` cluster labels.
            from_start: include ``t(C0 → s_1)`` (the sequence begins on entering);
                otherwise the first label is conditioned on.
            to_end: include ``t(s_n → C⊥)`` (the sequence is complete).
        """
        st = self._states(labels)
        path = list(st)
        if from_start:
            path.insert(0, 0)
        if to_end:
            path.append(self.n_clusters + 1)
        if len(path) < 2:
            return 0.0
        idx = np.asarray(path)
        with np.errstate(divide="ignore"):
            return float(np.log(self.transition[idx[:-1], idx[1:]]).sum())

    def prob(
        self, labels: Sequence[int], *, from_start: bool = True, to_end: bool = False
    ) -> float:
        """``p(P, m)`` (see :meth:`log_prob`)."""
        return float(np.exp(self.log_prob(labels, from_start=from_start, to_end=to_end)))

    def next_state_distribution(self, labels: Sequence[int]) -> NDArray[np.float64]:
        """Distribution of the state after the sequence.

        Args:
            labels: observed labels; only the last matters (an empty sequence means the
                person has just entered: the start state's row).

        Returns:
            ``(C + 1,)`` probabilities over clusters ``0 … C−1`` and, at index ``C``
            (:attr:`end`), leaving.
        """
        st = self._states(labels)
        row = 0 if st.size == 0 else int(st[-1])
        return self.transition[row, 1:].copy()

    def predict_next(self, labels: Sequence[int]) -> int:
        """Most likely next label (``C`` = :attr:`end` means leaving); ties → lowest."""
        return int(np.argmax(self.next_state_distribution(labels)))


def fit_markov_model(
    sequences: Sequence[Sequence[int]],
    n_clusters: int,
    *,
    smoothing: Smoothing = "witten-bell",
    alpha: float = 1.0,
    complete: bool = True,
    begun: bool = True,
) -> MarkovModel:
    """Estimate a :class:`MarkovModel` from label sequences.

    The paper learns one model per observed activity sequence; pass ``[seq]`` for that,
    or several sequences to pool their counts.

    Args:
        sequences: label sequences (each ``0 … C−1``).
        n_clusters: ``C``.
        smoothing: ``"witten-bell"`` or ``"additive"``.
        alpha: pseudo-count for additive smoothing (> 0).
        complete: the sequences end with the person leaving (count ``s_n → C⊥``).
        begun: the sequences begin with the person entering (count ``C0 → s_1``).
    """
    if n_clusters < 1:
        raise ValueError("n_clusters must be >= 1")
    c = n_clusters
    counts = np.zeros((c + 2, c + 2), dtype=np.int64)
    for seq in sequences:
        lab = np.asarray(seq, dtype=np.int64)
        if lab.size == 0:
            continue
        if lab.min() < 0 or lab.max() >= c:
            raise ValueError(f"labels must lie in 0..{c - 1}")
        parts = ([[0]] if begun else []) + [lab + 1] + ([[c + 1]] if complete else [])
        path = np.concatenate(parts)
        np.add.at(counts, (path[:-1], path[1:]), 1)

    trans = np.zeros((c + 2, c + 2), dtype=np.float64)
    # Allowed targets: start → clusters; cluster → clusters or end.
    for row in range(c + 1):
        lo, hi = 1, (c + 1 if row == 0 else c + 2)
        r = counts[row, lo:hi]
        if smoothing == "witten-bell":
            trans[row, lo:hi] = witten_bell(r)
        elif smoothing == "additive":
            if not alpha > 0:
                raise ValueError("alpha must be positive")
            trans[row, lo:hi] = (r + alpha) / (r.sum() + alpha * r.size)
        else:
            raise ValueError(f"unknown smoothing {smoothing!r}")
    return MarkovModel(c, counts, trans)


def most_likely_model(
    models: Sequence[MarkovModel],
    labels: Sequence[int],
    *,
    from_start: bool = True,
    to_end: bool = False,
) -> tuple[int, float]:
    """``argmax_m p(P, m)`` over a set of models.

    Returns:
        ``(index, log_prob)`` of the best model (first on ties).
    """
    if not models:
        raise ValueError("no models")
    lps = [m.log_prob(labels, from_start=from_start, to_end=to_end) for m in models]
    best = int(np.argmax(lps))
    return best, float(lps[best])
