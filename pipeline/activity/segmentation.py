"""Recursive Jensen–Shannon segmentation of symbol sequences (paper §4.1), offline and online.

Offline (:func:`segment`): the sequence is split at the position maximising the weighted
JS divergence of the ML distributions of the two parts (weights ``n_l/N``, ``n_r/N``,
:mod:`.split_profile`, ``O(N·k)``); the split is kept if its Bernaola-Galván significance
``P(D_max ≤ D)`` (:mod:`.bernaola_galvan`, ``N`` = length of the part being split) is at
least ``confidence`` (paper: 0.9); each kept part is split again, until no part has a
significant split or is shorter than ``2 · min_len``.

The split statistic uses **ML** (unsmoothed) distributions, because that is the statistic
whose null distribution the Bernaola-Galván law (and our Monte Carlo calibration)
describes; the per-segment distributions returned are Witten–Bell smoothed
(:func:`.distributions.witten_bell`), as needed by KL-based clustering and interaction
detection. The constants were calibrated over all split points (``min_len = 1``);
restricting the candidates with ``min_len > 1`` makes the test slightly conservative.

Online (:class:`OnlineSegmenter`): see its docstring for the windowing and the latency.
Symbol indices are positions in the symbol sequence; with the 0.5 s resampling, symbol
``i`` spans ``[t0 + 0.5 i, t0 + 0.5 (i+1)]`` seconds.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .bernaola_galvan import BGConstants, load_constants, significance
from .distributions import N_SYMBOLS, witten_bell
from .split_profile import cumulative_counts, split_profile

__all__ = [
    "OnlineChangePoint",
    "OnlineSegmenter",
    "Segmentation",
    "Split",
    "segment",
    "segment_auto",
    "segment_online",
    "segment_sliding",
    "segmentation_from_change_points",
]

_DEFAULT_CONSTANTS: BGConstants | None = None


def _default_constants() -> BGConstants:
    global _DEFAULT_CONSTANTS
    if _DEFAULT_CONSTANTS is None:
        _DEFAULT_CONSTANTS = load_constants()
    return _DEFAULT_CONSTANTS


@dataclass(frozen=True)
class Split:
    """One accepted split.

    Attributes:
        index: absolute change point: the right part starts at symbol ``index``.
        start, stop: the part ``[start, stop)`` that was split.
        divergence_bits: maximal weighted JS divergence ``D_max`` (bits).
        significance: Bernaola-Galván ``P(D_max ≤ D)`` for ``N = stop − start``.
        depth: recursion depth (0 for the split of the whole sequence).
    """

    index: int
    start: int
    stop: int
    divergence_bits: float
    significance: float
    depth: int


@dataclass(frozen=True)
class Segmentation:
    """Result of :func:`segment`.

    Attributes:
        change_points: ``(S − 1,)`` sorted absolute indices where a new segment starts.
        bounds: ``(S, 2)`` ``[start, stop)`` of each segment.
        counts: ``(S, k)`` symbol counts per segment.
        distributions: ``(S, k)`` Witten–Bell smoothed distributions per segment.
        splits: accepted splits in the order they were found.
    """

    change_points: NDArray[np.int64]
    bounds: NDArray[np.int64]
    counts: NDArray[np.int64]
    distributions: NDArray[np.float64]
    splits: tuple[Split, ...] = field(default_factory=tuple)

    @property
    def n_segments(self) -> int:
        """Number of segments ``S``."""
        return int(self.bounds.shape[0])


def _best_split_cum(
    cum: NDArray[np.int32], start: int, stop: int, min_len: int, min_right: int | None = None
) -> tuple[int, float]:
    """Best split of ``[start, stop)`` from the whole sequence's cumulative counts; the
    left part has at least ``min_len`` symbols, the right at least ``min_right``
    (default ``min_len``)."""
    right = min_len if min_right is None else min_right
    local = cum[start : stop + 1] - cum[start]
    prof = split_profile(local)
    n = stop - start
    window = prof[min_len - 1 : n - right]
    j = int(np.argmax(window))
    return start + j + min_len, float(window[j])


def _validate(symbols: ArrayLike, n_symbols: int) -> NDArray[np.int64]:
    s = np.asarray(symbols)
    if s.ndim != 1:
        raise ValueError(f"symbols must be 1-D, got shape {s.shape}")
    if s.size and not np.issubdtype(s.dtype, np.integer):
        raise TypeError("symbols must be integers")
    if s.size and (s.min() < 0 or s.max() >= n_symbols):
        raise ValueError(f"symbols must lie in 0..{n_symbols - 1}")
    return s.astype(np.int64)


def segment(
    symbols: ArrayLike,
    *,
    confidence: float = 0.9,
    min_len: int = 10,
    constants: BGConstants | None = None,
    n_symbols: int = N_SYMBOLS,
    max_segments: int | None = None,
    min_first: int | None = None,
    min_last: int | None = None,
) -> Segmentation:
    """Recursive JS segmentation with the Bernaola-Galván significance stop.

    Args:
        symbols: ``(N,)`` canonical-displacement symbols (``0 … k−1``).
        confidence: minimum significance to accept a split (paper: 0.9).
        min_len: minimum segment length in symbols (10 symbols = 5 s at 0.5 s steps);
            a part shorter than ``2 · min_len`` is not split.
        min_first, min_last: minimum length of the first and of the last segment
            (default ``min_len``). An interior segment shorter than ``min_len`` would be
            a transition between two activities; the first and last are the activities
            the person was doing when they came into view or left it, cut short by
            that (a 3-s walk in from the door before a wait), so they may be shorter.
        constants: Bernaola-Galván constants; default the calibrated ``k = 9`` file
            (:func:`.bernaola_galvan.load_constants`); :data:`.bernaola_galvan.PUBLISHED_K4`
            is the published alternative.
        n_symbols: alphabet size ``k`` (degrees of freedom ``k − 1``).
        max_segments: optional cap on the number of segments (splits are then explored
            in order of decreasing divergence).

    Returns:
        :class:`Segmentation`. An empty sequence gives zero segments; a sequence too
        short to split gives one.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError("confidence must lie in (0, 1)")
    first = min_len if min_first is None else min_first
    last = min_len if min_last is None else min_last
    if min(min_len, first, last) < 1:
        raise ValueError("min_len, min_first and min_last must be >= 1")
    s = _validate(symbols, n_symbols)
    c = _default_constants() if constants is None else constants
    n = s.size
    if n == 0:
        empty = np.zeros((0, n_symbols))
        return Segmentation(
            np.zeros(0, np.int64), np.zeros((0, 2), np.int64), empty.astype(np.int64), empty
        )
    cum = cumulative_counts(s, n_symbols)

    # Work list of parts (start, stop, depth); a max-heap on divergence would be needed
    # only for max_segments, so candidates are evaluated eagerly and sorted.
    splits: list[Split] = []
    pending: list[tuple[int, int, int]] = [(0, n, 0)]
    while pending:
        if max_segments is not None and len(splits) + 1 >= max_segments:
            break
        candidates = []
        for start, stop, depth in pending:
            lo = first if start == 0 else min_len
            hi = last if stop == n else min_len
            if stop - start < lo + hi:
                continue
            idx, d = _best_split_cum(cum, start, stop, lo, hi)
            sig = float(significance(d, stop - start, c, n_symbols))
            if sig >= confidence:
                candidates.append(Split(idx, start, stop, d, sig, depth))
        if max_segments is not None:
            candidates.sort(key=lambda sp: -sp.divergence_bits)
            candidates = candidates[: max_segments - 1 - len(splits)]
        pending = []
        for sp in candidates:
            splits.append(sp)
            pending.append((sp.start, sp.index, sp.depth + 1))
            pending.append((sp.index, sp.stop, sp.depth + 1))

    cps = np.array(sorted(sp.index for sp in splits), dtype=np.int64)
    edges = np.concatenate([[0], cps, [n]])
    bounds = np.stack([edges[:-1], edges[1:]], axis=1)
    counts = (cum[edges[1:]] - cum[edges[:-1]]).astype(np.int64)
    return Segmentation(cps, bounds, counts, witten_bell(counts), tuple(splits))


@dataclass(frozen=True)
class OnlineChangePoint:
    """A change point emitted by :class:`OnlineSegmenter`.

    Attributes:
        index: absolute symbol index where the new segment starts.
        detected_at: number of symbols seen when it was emitted (the change was decided
            after symbol ``detected_at − 1`` arrived); latency = ``detected_at − index``
            symbols (× 0.5 s for the paper's resampling).
        divergence_bits, significance: of the accepted split.
    """

    index: int
    detected_at: int
    divergence_bits: float
    significance: float

    @property
    def latency(self) -> int:
        """Detection delay in symbols."""
        return self.detected_at - self.index


class OnlineSegmenter:
    """Sliding-window variant of the JS segmentation (paper §4.1, Panangadan & Sukhatme 2005).

    Symbols arrive one at a time (:meth:`update`). The window holds the symbols since
    the last emitted change point, but at most ``window`` of them (older ones drop out).
    Every ``check_every`` symbols, once the window holds ``≥ 2 · min_len`` symbols, its
    best split is tested with the Bernaola-Galván significance for ``N`` = window length.
    A significant split at window position ``j`` emits the change point
    ``window_start + j``; the window then restarts there. The part before it is
    segmented offline (:func:`segment`, same parameters) so that a second change that was
    inside the window is not lost; those change points are emitted with the same
    ``detected_at``.

    ``min_first`` (``min_last``) is the minimum length of the sequence's first (last)
    segment, as in :func:`segment`: the first applies while the window still starts at
    the first symbol, the last only in :meth:`finish`.

    A best split at the right edge of the admissible range (exactly ``min_len`` symbols
    after it) is not emitted yet, because with so few post-change symbols the change
    may lie further right; it is re-tested as symbols arrive.

    Latency: a change at index ``c`` can be emitted only when more than ``min_len``
    symbols follow it in the window, so ``min_len < detected_at − c ≤ window −
    min_len`` (later than that the pre-change part has left the window and the change
    can no longer be found). Larger windows give more power (closer to the offline
    result) at the cost of latency and ``O(window · k)`` work per check. Because the
    test is repeated at every check, the false-change rate per homogeneous stretch is
    much higher than ``1 − confidence``, hence the stricter default ``confidence = 0.99``.
    Measured on i.i.d. uniform symbols with ``window = 100, min_len = 10``: about 11
    false change points per 1000 symbols at ``confidence = 0.9`` (6 with
    ``check_every = 10``), 0.7 at 0.99, 0.1 at 0.999. On 20 synthetic stationary →
    walking → wandering sequences (changes at 100 and 180) the latency at 0.99 was 11
    symbols in the median and 62 at most (5.5 s and 31 s at 0.5 s per symbol).
    """

    def __init__(
        self,
        window: int = 120,
        *,
        min_len: int = 10,
        confidence: float = 0.99,
        constants: BGConstants | None = None,
        n_symbols: int = N_SYMBOLS,
        check_every: int = 1,
        min_first: int | None = None,
        min_last: int | None = None,
    ) -> None:
        if min_len < 1 or window < 2 * min_len:
            raise ValueError("need min_len >= 1 and window >= 2 * min_len")
        self.min_first = min_len if min_first is None else min_first
        self.min_last = min_len if min_last is None else min_last
        if not 1 <= self.min_first <= min_len or not 1 <= self.min_last <= min_len:
            raise ValueError("need 1 <= min_first, min_last <= min_len")
        if check_every < 1:
            raise ValueError("check_every must be >= 1")
        if not 0.0 < confidence < 1.0:
            raise ValueError("confidence must lie in (0, 1)")
        self.window = window
        self.min_len = min_len
        self.confidence = confidence
        self.constants = _default_constants() if constants is None else constants
        self.n_symbols = n_symbols
        self.check_every = check_every
        self._buf: list[int] = []
        self._start = 0  # absolute index of self._buf[0]
        self._seen = 0
        self._since_check = 0
        self.change_points: list[OnlineChangePoint] = []

    @property
    def n_seen(self) -> int:
        """Number of symbols processed."""
        return self._seen

    def update(self, symbol: int) -> list[OnlineChangePoint]:
        """Add one symbol; return the change points emitted by it (usually none)."""
        sym = int(symbol)
        if not 0 <= sym < self.n_symbols:
            raise ValueError(f"symbol must lie in 0..{self.n_symbols - 1}")
        self._buf.append(sym)
        self._seen += 1
        self._since_check += 1
        if len(self._buf) > self.window:
            drop = len(self._buf) - self.window
            del self._buf[:drop]
            self._start += drop
        lo = self.min_first if self._start == 0 else self.min_len
        if len(self._buf) < lo + self.min_len or self._since_check < self.check_every:
            return []
        self._since_check = 0
        arr = np.asarray(self._buf, dtype=np.int64)
        cum = cumulative_counts(arr, self.n_symbols)
        j, d = _best_split_cum(cum, 0, arr.size, lo, self.min_len)
        if j == arr.size - self.min_len:
            # The best split sits at the right edge of the admissible range: the change
            # may lie further right (too few post-change symbols yet). Wait for more.
            return []
        sig = float(significance(d, arr.size, self.constants, self.n_symbols))
        if sig < self.confidence:
            return []
        emitted: list[OnlineChangePoint] = []
        before = segment(
            arr[:j],
            confidence=self.confidence,
            min_len=self.min_len,
            constants=self.constants,
            n_symbols=self.n_symbols,
            min_first=lo,
        )
        for sp in sorted(before.splits, key=lambda s: s.index):
            emitted.append(
                OnlineChangePoint(
                    self._start + sp.index, self._seen, sp.divergence_bits, sp.significance
                )
            )
        emitted.append(OnlineChangePoint(self._start + j, self._seen, d, sig))
        del self._buf[:j]
        self._start += j
        self.change_points.extend(emitted)
        return emitted

    def extend(self, symbols: Iterable[int]) -> list[OnlineChangePoint]:
        """Feed several symbols; return all change points they emitted."""
        out: list[OnlineChangePoint] = []
        for s in symbols:
            out.extend(self.update(s))
        return out

    def finish(self) -> list[OnlineChangePoint]:
        """End of the sequence: segment what is left in the window offline
        (:func:`segment`, same ``min_len`` and ``confidence``) and emit its change points.

        Online, a change fewer than ``min_len`` symbols before the latest symbol (or at
        the right edge of the admissible range) is never emitted; when the sequence is
        known to be complete (offline analysis of a finished track, e.g. a person who
        sat down and then left) there is nothing more to wait for. Calling it again
        emits nothing new; symbols fed afterwards start from the last change.
        """
        lo = self.min_first if self._start == 0 else self.min_len
        if len(self._buf) < lo + self.min_last:
            return []
        arr = np.asarray(self._buf, dtype=np.int64)
        rest = segment(
            arr,
            confidence=self.confidence,
            min_len=self.min_len,
            constants=self.constants,
            n_symbols=self.n_symbols,
            min_first=lo,
            min_last=self.min_last,
        )
        emitted = [
            OnlineChangePoint(
                self._start + sp.index, self._seen, sp.divergence_bits, sp.significance
            )
            for sp in sorted(rest.splits, key=lambda s: s.index)
        ]
        if emitted:
            j = emitted[-1].index - self._start
            del self._buf[:j]
            self._start += j
        self.change_points.extend(emitted)
        return emitted


def segment_online(
    symbols: ArrayLike,
    window: int = 120,
    *,
    min_len: int = 10,
    confidence: float = 0.99,
    constants: BGConstants | None = None,
    n_symbols: int = N_SYMBOLS,
    check_every: int = 1,
    finish: bool = False,
    min_edge: int | None = None,
) -> list[OnlineChangePoint]:
    """Run :class:`OnlineSegmenter` over a whole sequence; return its change points.

    With ``finish`` the sequence is treated as complete and the last window is also
    segmented offline (:meth:`OnlineSegmenter.finish`). ``min_edge``: minimum length of
    the first and last segments (``min_first``, ``min_last``; default ``min_len``).
    """
    seg = OnlineSegmenter(
        window,
        min_len=min_len,
        confidence=confidence,
        constants=constants,
        n_symbols=n_symbols,
        check_every=check_every,
        min_first=min_edge,
        min_last=min_edge,
    )
    out = seg.extend(_validate(symbols, n_symbols).tolist())
    if finish:
        out += seg.finish()
    return out


def segmentation_from_change_points(
    symbols: ArrayLike, change_points: Iterable[int], n_symbols: int = N_SYMBOLS
) -> Segmentation:
    """A :class:`Segmentation` (bounds, counts, Witten–Bell distributions) of ``symbols``
    cut at the given absolute ``change_points`` (no ``splits`` record)."""
    s = _validate(symbols, n_symbols)
    n = s.size
    cps = np.array(sorted({int(c) for c in change_points if 0 < int(c) < n}), dtype=np.int64)
    if n == 0:
        empty = np.zeros((0, n_symbols))
        return Segmentation(cps, np.zeros((0, 2), np.int64), empty.astype(np.int64), empty)
    cum = cumulative_counts(s, n_symbols)
    edges = np.concatenate([[0], cps, [n]])
    bounds = np.stack([edges[:-1], edges[1:]], axis=1)
    counts = (cum[edges[1:]] - cum[edges[:-1]]).astype(np.int64)
    return Segmentation(cps, bounds, counts, witten_bell(counts))


def segment_sliding(
    symbols: ArrayLike,
    window: int = 400,
    *,
    min_len: int = 10,
    confidence: float = 0.999,
    constants: BGConstants | None = None,
    n_symbols: int = N_SYMBOLS,
    min_edge: int | None = None,
) -> Segmentation:
    """Offline analysis of a complete sequence with the sliding-window variant
    (:class:`OnlineSegmenter` over the whole sequence, then
    :meth:`OnlineSegmenter.finish`).

    Why: on a long sequence that alternates between a few activities many times (an
    hour of ping-pong with breaks), no *single* cut separates two different
    distributions, so the first split of the recursive method is not significant and
    nothing is found (masking; measured on an hour of simulated ping-pong: best split
    of the whole track at significance 0.40, below 0.9). The window compares only
    neighbouring stretches of at most ``window`` symbols. Its test is repeated as
    symbols arrive, so ``confidence`` must be stricter than the offline 0.9: on i.i.d.
    symbols the recursive method at 0.9 on 400-symbol sequences makes 0.23–0.29 false
    changes per 1000 symbols; the sliding window (``window`` 400) makes 0.41–0.54 at
    0.995 and 0.06–0.13 at 0.999 (uniform and ping-pong-like sources), hence the default
    0.999 — the largest false-change rate that does not exceed the offline method's.
    """
    s = _validate(symbols, n_symbols)
    online = segment_online(
        s,
        window,
        min_len=min_len,
        confidence=confidence,
        constants=constants,
        n_symbols=n_symbols,
        finish=True,
        min_edge=min_edge,
    )
    return segmentation_from_change_points(s, [c.index for c in online], n_symbols)


def segment_auto(
    symbols: ArrayLike,
    *,
    window: int = 400,
    confidence: float = 0.9,
    sliding_confidence: float = 0.999,
    min_len: int = 10,
    constants: BGConstants | None = None,
    n_symbols: int = N_SYMBOLS,
    min_edge: int | None = None,
) -> Segmentation:
    """The recursive method (:func:`segment`, ``confidence``) for sequences of at most
    ``window`` symbols, the sliding window (:func:`segment_sliding`,
    ``sliding_confidence``) for longer ones."""
    s = _validate(symbols, n_symbols)
    if s.size <= window:
        return segment(
            s,
            confidence=confidence,
            min_len=min_len,
            constants=constants,
            n_symbols=n_symbols,
            min_first=min_edge,
            min_last=min_edge,
        )
    return segment_sliding(
        s,
        window,
        min_len=min_len,
        confidence=sliding_confidence,
        constants=constants,
        n_symbols=n_symbols,
        min_edge=min_edge,
    )
