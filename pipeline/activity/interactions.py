"""Interaction detection and prediction between people (paper §5.1, §7.2–7.3).

Detection: two *concurrent* activity segments of different people are a candidate
interaction when the symmetric KL distance (bits) between their Witten–Bell smoothed
displacement distributions is below a threshold. Candidates are ranked by entropy
(the mean of the two segments' entropies, bits): similar high-entropy movement
(ping-pong, zig-zag following) is stronger evidence than two people sitting still, whose
distributions are similar but concentrated on symbol 0.

Prediction: given the last ``h`` activity labels of two people, pick each person's most
likely Markov model ``m_i = argmax_m p(P_i, m)``; from each model's current state take
the next-state distribution ``q_i``. The probability that the next activities are the
same cluster — an interaction, since indoor clustering uses the same metric as
detection — is ``Σ_c q_1(c) q_2(c)`` over clusters (leaving excluded). By default an
interaction is predicted when both models' most likely next states are the same
cluster (the paper's rule); a probability threshold can be used instead. Ground truth
for evaluation: the two people's actual next labels are equal.
"""

from __future__ import annotations

import itertools
from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .distributions import entropy, symmetric_kl
from .markov import MarkovModel, most_likely_model

__all__ = [
    "ActivitySegment",
    "InteractionCandidate",
    "InteractionPrediction",
    "PredictionScore",
    "align_activity_sequences",
    "detect_interactions",
    "evaluate_interaction_prediction",
    "predict_interaction",
]


@dataclass(frozen=True)
class ActivitySegment:
    """One person's activity segment.

    Attributes:
        person_id: track identity.
        t_start, t_end: time span, seconds (``t_end > t_start``).
        distribution: ``(9,)`` Witten–Bell smoothed displacement distribution.
        label: activity cluster label, if clustered.
    """

    person_id: Hashable
    t_start: float
    t_end: float
    distribution: NDArray[np.float64]
    label: int | None = None


@dataclass(frozen=True)
class InteractionCandidate:
    """A pair of concurrent segments with similar displacement distributions.

    Attributes:
        first, second: the segments (different people).
        symmetric_kl_bits: their symmetric KL distance.
        entropy_bits: mean entropy of the two distributions (ranking key, higher first).
        overlap_s: length of their common time span, seconds.
    """

    first: ActivitySegment
    second: ActivitySegment
    symmetric_kl_bits: float
    entropy_bits: float
    overlap_s: float


def detect_interactions(
    segments: Sequence[ActivitySegment],
    threshold_bits: float,
    *,
    min_overlap_s: float = 0.0,
) -> list[InteractionCandidate]:
    """Candidate interactions among segments of different people.

    Args:
        segments: segments of any number of people.
        threshold_bits: a pair is a candidate if its symmetric KL is ``< threshold_bits``.
        min_overlap_s: the two segments must overlap in time by more than this, seconds.

    Returns:
        Candidates sorted by decreasing :attr:`InteractionCandidate.entropy_bits`
        (ties: smaller KL first).
    """
    out: list[InteractionCandidate] = []
    for i in range(len(segments)):
        a = segments[i]
        for j in range(i + 1, len(segments)):
            b = segments[j]
            if a.person_id == b.person_id:
                continue
            overlap = min(a.t_end, b.t_end) - max(a.t_start, b.t_start)
            if overlap <= min_overlap_s:
                continue
            d = float(symmetric_kl(a.distribution, b.distribution))
            if d < threshold_bits:
                h = 0.5 * (float(entropy(a.distribution)) + float(entropy(b.distribution)))
                out.append(InteractionCandidate(a, b, d, h, float(overlap)))
    out.sort(key=lambda c: (-c.entropy_bits, c.symmetric_kl_bits))
    return out


def align_activity_sequences(
    segments_a: Sequence[ActivitySegment],
    segments_b: Sequence[ActivitySegment],
    min_interval_s: float = 0.0,
) -> tuple[list[int], list[int]]:
    """Label sequences of two people sampled at every activity change of either.

    Over the common time span, the times at which either person starts a new segment
    cut it into intervals; in each interval each person performs one activity. The
    result gives, per interval, both people's cluster labels, so index ``i`` of the two
    lists is concurrent. Segments must be labelled, time-ordered and non-overlapping
    per person. Changes of the two people less than ``min_interval_s`` apart are one
    joint change (the later cut is dropped): with segment boundaries known only to a
    few seconds, two players who stop together would otherwise pass through a spurious
    joint state of a second or two.
    """
    for s in (*segments_a, *segments_b):
        if s.label is None:
            raise ValueError("segments must carry cluster labels")
    if not segments_a or not segments_b:
        return [], []
    lo = max(segments_a[0].t_start, segments_b[0].t_start)
    hi = min(segments_a[-1].t_end, segments_b[-1].t_end)
    raw = sorted({s.t_start for s in (*segments_a, *segments_b) if lo < s.t_start < hi})
    cuts = [lo]
    for c in raw:
        if c - cuts[-1] >= min_interval_s and hi - c >= min_interval_s:
            cuts.append(c)
    cuts.append(hi)

    def label_at(segs: Sequence[ActivitySegment], t: float) -> int | None:
        for s in segs:
            if s.t_start <= t < s.t_end:
                return s.label
        return None

    la: list[int] = []
    lb: list[int] = []
    for t0, t1 in itertools.pairwise(cuts):
        mid = 0.5 * (t0 + t1)
        a, b = label_at(segments_a, mid), label_at(segments_b, mid)
        if a is None or b is None:
            continue
        if la and la[-1] == a and lb[-1] == b:
            continue
        la.append(a)
        lb.append(b)
    return la, lb


@dataclass(frozen=True)
class InteractionPrediction:
    """Prediction for the next activity of two people.

    Attributes:
        models: indices of the most likely models for the two histories.
        p_same: probability that both next activities are the same cluster.
        next_first, next_second: most likely next labels (``C`` = leaving).
        predicted: whether an interaction is predicted.
    """

    models: tuple[int, int]
    p_same: float
    next_first: int
    next_second: int
    predicted: bool


def predict_interaction(
    models: Sequence[MarkovModel],
    history_first: Sequence[int],
    history_second: Sequence[int],
    *,
    from_start: bool = False,
    threshold: float | None = None,
) -> InteractionPrediction:
    """Predict whether two people's next activities will be an interaction.

    Args:
        models: learned Markov models (same cluster set).
        history_first, history_second: the last ``h`` labels of each person.
        from_start: the histories begin when the people entered (include ``C0``).
        threshold: ``None`` → predict iff the argmax next states are the same cluster
            (each strictly the most probable of its model); otherwise predict iff
            ``p_same ≥ threshold``.
    """
    i1, _ = most_likely_model(models, history_first, from_start=from_start)
    i2, _ = most_likely_model(models, history_second, from_start=from_start)
    m1, m2 = models[i1], models[i2]
    q1 = m1.next_state_distribution(history_first)
    q2 = m2.next_state_distribution(history_second)
    c = m1.n_clusters
    p_same = float(np.dot(q1[:c], q2[:c]))
    n1, n2 = int(np.argmax(q1)), int(np.argmax(q2))
    # a model predicts a next activity only if it is strictly the most probable: a row
    # of the transition matrix never visited is uniform after smoothing, and its argmax
    # (the lowest label) would make two such models "agree" on an interaction
    decided = _unique_max(q1) and _unique_max(q2)
    agree = n1 == n2 and n1 != c and decided
    predicted = agree if threshold is None else p_same >= threshold
    return InteractionPrediction((i1, i2), p_same, n1, n2, predicted)


def _unique_max(q: NDArray[np.float64], rel: float = 1e-9) -> bool:
    top = np.sort(q)[::-1]
    return bool(top.size < 2 or top[0] - top[1] > rel * max(top[0], 1e-300))


@dataclass(frozen=True)
class PredictionScore:
    """Recall / precision of interaction prediction for one history length ``h``.

    ``recall = tp / (tp + fn)``, ``precision = tp / (tp + fp)``; ``nan`` when undefined.
    """

    history_length: int
    tp: int
    fp: int
    fn: int
    tn: int

    @property
    def recall(self) -> float:
        """Fraction of true interactions that were predicted."""
        d = self.tp + self.fn
        return self.tp / d if d else float("nan")

    @property
    def precision(self) -> float:
        """Fraction of predicted interactions that happened."""
        d = self.tp + self.fp
        return self.tp / d if d else float("nan")


def evaluate_interaction_prediction(
    models: Sequence[MarkovModel],
    pairs: Sequence[tuple[ArrayLike, ArrayLike]],
    history_lengths: Sequence[int] = tuple(range(7, 14)),
    *,
    threshold: float | None = None,
    entry: bool = True,
) -> list[PredictionScore]:
    """Recall/precision of next-interaction prediction vs history length (paper Fig. 6).

    For each pair of aligned label sequences (:func:`align_activity_sequences`) and each
    position ``t ≥ h``, the histories ``seq[t−h:t]`` predict the next activities and the
    truth is ``first[t] == second[t]``. With ``entry`` (position 0 is when the people
    entered) a window that starts at position 0 includes the start state.

    Args:
        models: learned Markov models.
        pairs: ``(labels_first, labels_second)`` of equal length.
        history_lengths: values of ``h``.
        threshold: passed to :func:`predict_interaction`.
    """
    scores = []
    for h in history_lengths:
        if h < 1:
            raise ValueError("history length must be >= 1")
        tp = fp = fn = tn = 0
        for first, second in pairs:
            a = np.asarray(first, dtype=np.int64)
            b = np.asarray(second, dtype=np.int64)
            if a.shape != b.shape:
                raise ValueError("paired sequences must be aligned (same length)")
            for t in range(h, a.size):
                pred = predict_interaction(
                    models,
                    a[t - h : t],
                    b[t - h : t],
                    from_start=entry and t == h,
                    threshold=threshold,
                ).predicted
                truth = bool(a[t] == b[t])
                tp += pred and truth
                fp += pred and not truth
                fn += (not pred) and truth
                tn += (not pred) and (not truth)
        scores.append(PredictionScore(int(h), tp, fp, fn, tn))
    return scores
