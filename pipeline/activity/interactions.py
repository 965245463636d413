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
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .config import CoMovingConfig
from .distributions import entropy, symmetric_kl
from .markov import MarkovModel, most_likely_model

__all__ = [
    "ActivitySegment",
    "BootstrapInterval",
    "CoMovingInteraction",
    "InteractionCandidate",
    "InteractionPrediction",
    "PredictionScore",
    "TrackGrid",
    "align_activity_sequences",
    "bootstrap_prediction",
    "bootstrap_rows",
    "co_moving_block",
    "collect_track_grids",
    "detect_co_moving",
    "detect_co_moving_grids",
    "detect_interactions",
    "evaluate_interaction_prediction",
    "pair_clusters",
    "predict_interaction",
    "track_grid",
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


# ---------------------------------------------------------------- co-moving pairs (§7.2, 2)


@dataclass(frozen=True)
class CoMovingInteraction:
    """Two tracks moving together over ``[t_start, t_end]`` (s).

    Attributes:
        ids: the two track ids, ``(leader, follower)`` — for side by side the one ahead
            on median first.
        kind: ``"following"`` or ``"walking_together"``.
        lag_s: median time by which the follower trails the leader's path, s.
        along_m: median separation along the direction of motion (≥ 0), m.
        lateral_m: median separation across it (≥ 0), m.
        cos: median cosine between the two velocities.
    """

    ids: tuple[Hashable, Hashable]
    kind: str
    t_start: float
    t_end: float
    lag_s: float
    along_m: float
    lateral_m: float
    cos: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready form (``ids`` as a list, ``duration_s`` added)."""
        return {
            "ids": list(self.ids),
            "kind": self.kind,
            "t_start": self.t_start,
            "t_end": self.t_end,
            "duration_s": self.t_end - self.t_start,
            "lag_s": self.lag_s,
            "along_m": self.along_m,
            "lateral_m": self.lateral_m,
            "cos": self.cos,
        }


@dataclass(frozen=True)
class TrackGrid:
    """A track sampled on the global grid ``k · step`` for ``k = k0 … k0 + n − 1``:
    positions ``xy (n, 2)`` and velocities ``v (n, 2)``, NaN where unknown."""

    k0: int
    xy: NDArray[np.float64]
    v: NDArray[np.float64]

    @property
    def k1(self) -> int:
        return self.k0 + self.xy.shape[0]

    def take(self, k: NDArray[np.int64], arr: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rows of ``arr`` at global indices ``k`` (NaN outside the track)."""
        i = k - self.k0
        ok = (i >= 0) & (i < arr.shape[0])
        out = np.full((k.size, 2), np.nan)
        out[ok] = arr[i[ok]]
        return out


def track_grid(
    t: NDArray[np.float64], xy: NDArray[np.float64], p: CoMovingConfig
) -> TrackGrid | None:
    """A track ``t (N,) s, xy (N, 2) m`` on the co-moving grid (``None``: too short)."""
    t = np.asarray(t, dtype=np.float64)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    ok = np.isfinite(t) & np.isfinite(xy).all(axis=1)
    t, xy = t[ok], xy[ok]
    o = np.argsort(t, kind="stable")
    t, xy = t[o], xy[o]
    keep = np.concatenate([[True], np.diff(t) > 0]) if t.size else np.zeros(0, bool)
    t, xy = t[keep], xy[keep]
    if t.size < 2:
        return None
    k0 = int(np.ceil(t[0] / p.step_s - 1e-9))
    k1 = int(np.floor(t[-1] / p.step_s + 1e-9)) + 1
    if k1 - k0 < 2:
        return None
    tg = np.arange(k0, k1) * p.step_s
    g = np.stack([np.interp(tg, t, xy[:, 0]), np.interp(tg, t, xy[:, 1])], axis=1)
    j = np.clip(np.searchsorted(t, tg), 1, t.size - 1)
    g[(t[j] - t[j - 1]) > p.max_track_gap_s] = np.nan
    # central differences over the window, truncated (one-sided) at the track's ends
    h = max(1, round(0.5 * p.velocity_window_s / p.step_s))
    i = np.arange(g.shape[0])
    hi, lo = np.minimum(i + h, i[-1]), np.maximum(i - h, 0)
    v = (g[hi] - g[lo]) / ((hi - lo) * p.step_s)[:, None]
    return TrackGrid(k0, g, v)


def _runs(mask: NDArray[np.bool_], max_gap: int) -> list[tuple[int, int]]:
    """``[start, end)`` index runs of ``True``; runs separated by ≤ ``max_gap`` False
    samples are joined."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    brk = np.flatnonzero(np.diff(idx) > max_gap + 1)
    starts = np.concatenate([[idx[0]], idx[brk + 1]])
    ends = np.concatenate([idx[brk], [idx[-1]]]) + 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _pair(
    ia: Hashable, a: TrackGrid, ib: Hashable, b: TrackGrid, p: CoMovingConfig
) -> list[CoMovingInteraction]:
    lo, hi = max(a.k0, b.k0), min(a.k1, b.k1)
    if hi - lo < 2:
        return []
    k = np.arange(lo, hi)
    pa, pb = a.take(k, a.xy), b.take(k, b.xy)
    va, vb = a.take(k, a.v), b.take(k, b.v)
    with np.errstate(invalid="ignore"):
        d0 = np.hypot(*(pb - pa).T)
        if not np.nanmin(d0, initial=np.inf) <= p.max_distance_m:
            return []
        sa, sb = np.hypot(*va.T), np.hypot(*vb.T)
        cos = np.einsum("ij,ij->i", va, vb) / (sa * sb)
        fast, slow = np.fmax(sa, sb), np.fmin(sa, sb)
        moving = (slow >= p.min_speed) & (slow >= p.min_speed_ratio * fast)
        base = moving & (cos >= p.min_cos) & (d0 <= p.max_distance_m)
        if not base.any():
            return []
        # b behind a: |b(t) − a(t − τ)|; a behind b: |a(t) − b(t − τ)|, τ = 0 … max_lag
        n_lag = int(np.floor(p.max_lag_s / p.step_s + 1e-9))
        lags = np.arange(n_lag + 1)
        sel = np.flatnonzero(base)  # only where the other criteria hold
        d_ba = np.full((lags.size, k.size), np.inf)
        d_ab = np.full((lags.size, k.size), np.inf)
        d_ba[:, sel] = [np.hypot(*(pb[sel] - a.take(k[sel] - j, a.xy)).T) for j in lags]
        d_ab[:, sel] = [np.hypot(*(pa[sel] - b.take(k[sel] - j, b.xy)).T) for j in lags]
        d_ba[np.isnan(d_ba)] = np.inf
        d_ab[np.isnan(d_ab)] = np.inf
        best_ba, best_ab = d_ba.min(axis=0), d_ab.min(axis=0)
        co = base & (np.fmin(best_ba, best_ab) <= p.path_m)
        still = (np.fmax(sa, sb) < p.min_speed) & (d0 <= p.stop_m)
    out = []
    for s, e in _runs(co | still, round(p.gap_s / p.step_s)):
        if (e - 1 - s) * p.step_s < p.min_duration_s or co[s:e].sum() * p.step_s < p.min_moving_s:
            continue
        m = np.zeros(k.size, bool)
        m[s:e] = co[s:e]
        b_behind = np.median(best_ba[m]) <= np.median(best_ab[m])
        lag = np.argmin((d_ba if b_behind else d_ab)[:, m], axis=0)
        lead_p, foll_p = (pa, pb) if b_behind else (pb, pa)
        u = va[m] + vb[m]
        u /= np.hypot(*u.T)[:, None]
        rel = lead_p[m] - foll_p[m]
        along = np.einsum("ij,ij->i", rel, u)
        lateral = np.abs(u[:, 0] * rel[:, 1] - u[:, 1] * rel[:, 0])
        med_along = float(np.median(along))
        leader, follower = (ia, ib) if b_behind else (ib, ia)
        if med_along < 0:  # side by side, the other one slightly ahead
            leader, follower, med_along = follower, leader, -med_along
        kind = "walking_together" if med_along <= p.side_along_m else "following"
        out.append(
            CoMovingInteraction(
                (leader, follower),
                kind,
                float(k[s] * p.step_s),
                float(k[e - 1] * p.step_s),
                float(np.median(lag) * p.step_s),
                med_along,
                float(np.median(lateral)),
                float(np.median(cos[m])),
            )
        )
    return out


def detect_co_moving(
    tracks: Mapping[Hashable, tuple[ArrayLike, ArrayLike]],
    params: CoMovingConfig | None = None,
) -> list[CoMovingInteraction]:
    """Pairs of tracks moving together: following each other or side by side (paper §7.2,
    interaction type 2: "two people moving along the corridor in the same direction").

    On a common grid (``step_s``) two tracks co-move at time ``t`` when both move
    (speed ≥ ``min_speed``, speed ratio ≥ ``min_speed_ratio``), their velocities are
    aligned (cosine ≥ ``min_cos``: people walking in opposite directions never are),
    they are at most ``max_distance_m`` apart, and one is within ``path_m`` of where the
    other was ``τ ∈ [0, max_lag_s]`` ago (side by side: ``τ = 0``; following: the
    follower walks the leader's path a few seconds later). Co-moving runs with gaps of
    at most ``gap_s`` are joined; runs of at least ``min_duration_s`` are interactions.
    The kind is ``walking_together`` when the median separation along the direction of
    motion is at most ``side_along_m``, else ``following``.

    Args:
        tracks: ``{id: (t (N,) s, xy (N, 2) m)}``; a track is not interpolated across
            time gaps longer than ``max_track_gap_s``.
        params: criteria (defaults: :class:`.config.CoMovingConfig`).

    Returns:
        Interactions sorted by start time, then ids.
    """
    p = params or CoMovingConfig()
    grids = {}
    for tid, (t, xy) in tracks.items():
        g = track_grid(np.asarray(t), np.asarray(xy), p)
        if g is not None:
            grids[tid] = g
    return detect_co_moving_grids(grids, p)


def collect_track_grids(
    tracks: Iterable[tuple[Hashable, tuple[ArrayLike, ArrayLike]]],
    config: CoMovingConfig,
    grids: dict[Hashable, TrackGrid],
) -> Iterator[tuple[Hashable, tuple[ArrayLike, ArrayLike]]]:
    """Pass tracks ``(id, (t, xy))`` through unchanged, keeping each one's
    :class:`TrackGrid` in ``grids`` (nothing when ``config.enabled`` is off): co-moving
    pairs of a stream of tracks without holding the tracks (a grid is 4 floats per
    ``step_s``)."""
    for tid, (t, xy) in tracks:
        if config.enabled:
            g = track_grid(np.asarray(t), np.asarray(xy), config)
            if g is not None:
                grids[tid] = g
        yield tid, (t, xy)


def detect_co_moving_grids(
    grids: Mapping[Hashable, TrackGrid], params: CoMovingConfig | None = None
) -> list[CoMovingInteraction]:
    """:func:`detect_co_moving` of tracks already on the grid (:func:`track_grid`)."""
    p = params or CoMovingConfig()
    order = sorted(grids, key=lambda i: (grids[i].k0, str(i)))
    out: list[CoMovingInteraction] = []
    min_len = p.min_duration_s / p.step_s
    for x, ia in enumerate(order):
        a = grids[ia]
        for ib in order[x + 1 :]:
            b = grids[ib]
            if b.k0 >= a.k1 - min_len:
                break
            if min(a.k1, b.k1) - b.k0 < min_len:
                continue
            out.extend(_pair(ia, a, ib, b, p))
    out.sort(key=lambda c: (c.t_start, str(c.ids)))
    return out


def co_moving_block(
    tracks: Mapping[Hashable, tuple[ArrayLike, ArrayLike]] | None,
    config: CoMovingConfig,
    *,
    grids: Mapping[Hashable, TrackGrid] | None = None,
) -> dict[str, object] | None:
    """The ``interactions.co_moving`` block of ``activity.json``: the co-moving pairs of
    :func:`detect_co_moving` (``None`` when ``config.enabled`` is off) with counts per
    kind; from ``tracks`` or from their ``grids`` (:func:`collect_track_grids`). Each
    interaction is ``{ids: [leader, follower], kind, t_start, t_end,
    duration_s, lag_s, along_m, lateral_m, cos}`` (seconds, metres)."""
    if not config.enabled:
        return None
    if grids is not None:
        found = detect_co_moving_grids(grids, config)
    else:
        found = detect_co_moving(tracks or {}, config)
    kinds = ("following", "walking_together")
    return {
        "method": "co-moving tracks: aligned velocities, follower on the leader's path "
        "within max_lag_s (side by side: lag 0)",
        "n": len(found),
        "by_kind": {k: sum(c.kind == k for c in found) for k in kinds},
        "interactions": [c.as_dict() for c in found],
    }


@dataclass(frozen=True)
class BootstrapInterval:
    """Percentile bootstrap of recall and precision over *pairs*, per history length.

    Attributes:
        history_lengths: ``(H,)`` values of ``h``.
        recall, precision: ``(H,)`` point estimates over all pairs (NaN when undefined).
        recall_ci, precision_ci: ``(H, 2)`` lower / upper bounds at ``level``; NaN when
            the statistic is undefined in more than half of the resamples.
        level: coverage of the intervals.
        n_resamples, seed: of the bootstrap.
        n_pairs: pairs resampled.
    """

    history_lengths: tuple[int, ...]
    recall: NDArray[np.float64]
    precision: NDArray[np.float64]
    recall_ci: NDArray[np.float64]
    precision_ci: NDArray[np.float64]
    level: float
    n_resamples: int
    seed: int
    n_pairs: int


def _ratio(num: NDArray[np.float64], den: NDArray[np.float64]) -> NDArray[np.float64]:
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1), np.nan)


def bootstrap_prediction(
    counts: ArrayLike,
    history_lengths: Sequence[int],
    *,
    n_resamples: int = 1000,
    seed: int = 0,
    level: float = 0.95,
) -> BootstrapInterval:
    """Bootstrap intervals of recall / precision of next-interaction prediction.

    The resampling unit is the *pair of persons* (its predictions are correlated: one
    pair's sequence gives every window), drawn with replacement ``n_resamples`` times
    (``numpy.random.default_rng(seed)``); each resample's confusion counts are the sums
    over its pairs, and the interval is the ``(1 ± level) / 2`` percentiles of the
    resampled statistics (resamples where it is undefined left out).

    Args:
        counts: ``(P, H, 4)`` per pair and history length ``[tp, fp, fn, tn]``.
        history_lengths: the ``H`` values of ``h``.
    """
    c = np.asarray(counts, dtype=np.float64)
    h = tuple(int(x) for x in history_lengths)
    if c.ndim != 3 or c.shape[1:] != (len(h), 4):
        raise ValueError(f"counts must have shape (pairs, {len(h)}, 4), got {c.shape}")
    if not 0 < level < 1:
        raise ValueError("level must lie in (0, 1)")
    tot = c.sum(axis=0)
    recall = _ratio(tot[:, 0], tot[:, 0] + tot[:, 2])
    precision = _ratio(tot[:, 0], tot[:, 0] + tot[:, 1])
    n = c.shape[0]
    nan2 = np.full((len(h), 2), np.nan)
    if n == 0 or n_resamples < 1:
        return BootstrapInterval(h, recall, precision, nan2, nan2.copy(), level, n_resamples,
                                 seed, n)  # fmt: skip
    rng = np.random.default_rng(seed)
    draw = rng.integers(0, n, size=(n_resamples, n))
    flat = (np.arange(n_resamples)[:, None] * n + draw).ravel()
    mult = np.bincount(flat, minlength=n_resamples * n).reshape(n_resamples, n).astype(float)
    sums = (mult @ c.reshape(n, -1)).reshape(n_resamples, len(h), 4)
    q = 100.0 * np.array([(1 - level) / 2, (1 + level) / 2])

    def ci(stat: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.full((len(h), 2), np.nan)
        for j in range(len(h)):
            s = stat[:, j][np.isfinite(stat[:, j])]
            if s.size * 2 > n_resamples:
                out[j] = np.percentile(s, q)
        return out

    r_ci = ci(_ratio(sums[..., 0], sums[..., 0] + sums[..., 2]))
    p_ci = ci(_ratio(sums[..., 0], sums[..., 0] + sums[..., 1]))
    return BootstrapInterval(h, recall, precision, r_ci, p_ci, level, n_resamples, seed, n)


def bootstrap_rows(b: BootstrapInterval, counts: ArrayLike) -> list[dict[str, object]]:
    """JSON rows per history length: pooled counts, recall / precision and intervals
    (``None`` for NaN), and how many pairs (units) have windows, true interactions and
    predicted interactions — an interval over pairs says nothing about variation within
    a pair, so when one pair makes every prediction the precision interval collapses.
    ``counts``: the ``(P, H, 4)`` array given to the bootstrap."""
    c = np.asarray(counts, dtype=np.int64).reshape(-1, len(b.history_lengths), 4)
    tot = c.sum(axis=0)

    def num(x: float) -> float | None:
        return float(x) if np.isfinite(x) else None

    rows = []
    for j, hl in enumerate(b.history_lengths):
        rows.append(
            {
                "history_length": hl,
                "tp": int(tot[j, 0]),
                "fp": int(tot[j, 1]),
                "fn": int(tot[j, 2]),
                "tn": int(tot[j, 3]),
                "n_predictions": int(tot[j].sum()),
                "n_pairs_with_predictions": int((c[:, j].sum(axis=1) > 0).sum()),
                "n_pairs_interacting": int((c[:, j, 0] + c[:, j, 2] > 0).sum()),
                "n_pairs_predicted": int((c[:, j, 0] + c[:, j, 1] > 0).sum()),
                "recall": num(b.recall[j]),
                "recall_ci": [num(v) for v in b.recall_ci[j]],
                "precision": num(b.precision[j]),
                "precision_ci": [num(v) for v in b.precision_ci[j]],
            }
        )
    return rows


def pair_clusters(
    pair_rows: Sequence[Mapping[str, object]], n_history: int, key: str = "persons"
) -> NDArray[np.int64]:
    """``(U, H, 4)`` confusion counts summed per resampling unit: the rows (``{persons,
    counts (H, 4)}``, e.g. the two folds of one pair) with the same ``key`` value are
    one unit, in order of first appearance."""
    units: dict[str, NDArray[np.int64]] = {}
    for r in pair_rows:
        c = np.asarray(r["counts"], dtype=np.int64).reshape(n_history, 4)
        k = repr(r[key])
        units[k] = units[k] + c if k in units else c
    return np.array(list(units.values()), dtype=np.int64).reshape(len(units), n_history, 4)
