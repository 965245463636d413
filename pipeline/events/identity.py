"""The owner's identity across track fragments: the owner chain of a bag.

A tracker that loses a person (a seated owner merging with a bench, an owner hidden
by a companion) often goes on with a *new* track, or an old id re-used, that starts
where the owner's track ended. Left to the track ids, the owner then "leaves" (the
left-luggage clocks start) and later "someone else" picks the bag up (a theft).

The **owner chain** of a bag (:func:`owner_chain`) is the owner's track segments from
the drop-off on, plus every segment that continues one of them (:func:`continuation`): a
track segment of another person track that begins within ``gap_s`` after (or
``overlap_s`` before) a chain segment ends, at most ``reach_m + speed_m_s · gap`` from
where it was over its last :data:`SLIDE_S` (``gap`` the time between the end and the
start, s, 0 when they overlap; not only its last position: a tracker's box slides off a
person before the track dies), moving as it did there (velocities within
``velocity_m_s``: not someone who enters the view where the owner leaves it, unless
both stand still: slower than ``still_m_s`` over ``still_s`` at the end and at the
start, where a standing person's jittering box gives no heading); of several, the
closest start. Failing that, a *takeover*: when the owner stood still at
the end, a track already present that stands still within ``takeover_m`` of that spot on
the next frame continues him from there (a passer-by's track that latched onto a seated
owner as it passed; pets-seated with the bag moved, seed 4). Chained transitively. A
*segment* is a maximal run of frames on which a track is present on the grid (gaps
longer than the grid's ``max_gap`` split a track into segments).

Frames are indices into :attr:`TrackGrid.frames`; positions ground-plane metres.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from contracts.pets_rules import bool_runs, frames_for
from pipeline.events.tracks import TrackGrid

__all__ = ["Handoff", "Segment", "chain_distance", "colocated", "continuation", "in_chain",
           "owner_chain", "person_chains", "segments", "velocity"]  # fmt: skip


#: the time (s) over which a segment's velocity at its start or end is measured
VELOCITY_S = 0.5
#: a continuation may start near where the ending segment was over its last this many
#: seconds (not only its last position): a tracker's box slides off a person before
#: the track dies (pets-s5 seed 8: 1.8 m in the last 0.8 s, the person standing)
SLIDE_S = 1.0


@dataclass(frozen=True)
class Handoff:
    """When a segment continues another (module docstring): ``reach_m`` (m) plus
    ``speed_m_s`` (m/s) times the gap, ``gap_s`` and ``overlap_s`` (s), and
    ``velocity_m_s``: the continuation's velocity over its first :data:`VELOCITY_S`
    differs from the ending segment's over its last by at most this (m/s) — someone
    entering the view where the owner leaves it walks the other way; ``takeover_m``
    (m, 0 = off) and ``still_m_s`` (m/s): a *takeover* (module docstring); ``still_s``
    (s, 0 = off): a segment that ends standing still (slower than ``still_m_s`` over its
    last ``still_s``) and one that starts so (over its first ``still_s``) pass the
    velocity test whatever their :data:`VELOCITY_S` velocities. A tracker's box slides
    off a standing person before his track dies and the next track's box slides onto
    him, so those 0.5-s velocities are the slides, in opposite directions (1.84 m/s apart
    between two fragments of a standing companion, the second starting 0.09 m from
    where the first slid to: held-out ``pets-s6@layout_mirror=1`` seed 6; over 2 s both
    are below 0.25 m/s). The end's speed is over the whole ending segment's last
    ``still_s``, not only up to the slid-off position."""

    reach_m: float = 1.0
    speed_m_s: float = 1.5
    gap_s: float = 1.0
    overlap_s: float = 0.5
    velocity_m_s: float = 1.5
    takeover_m: float = 0.75
    still_m_s: float = 0.3
    still_s: float = 2.0


@dataclass(frozen=True)
class Segment:
    """Grid row ``row`` present on frame indices ``start`` … ``stop`` (inclusive)."""

    row: int
    start: int
    stop: int


def segments(grid: TrackGrid, rows: np.ndarray) -> list[Segment]:
    """Every segment of the grid rows ``rows``, ordered by start, then row."""
    out = []
    for r in np.asarray(rows, dtype=int).tolist():
        starts, stops = bool_runs(grid.present[r])
        out += [Segment(r, int(a), int(b) - 1) for a, b in zip(starts, stops, strict=True)]
    return sorted(out, key=lambda s: (s.start, s.row))


def velocity(
    grid: TrackGrid, seg: Segment, at_start: bool, seconds: float = VELOCITY_S
) -> np.ndarray:
    """(2,) mean velocity (m/s) over the first (``at_start``) or last ``seconds`` of
    ``seg`` (all of it when shorter; zero for a one-frame segment)."""
    k = min(seg.stop - seg.start, max(1, frames_for(seconds, grid.fps)))
    if k <= 0:
        return np.zeros(2)
    a, b = (seg.start, seg.start + k) if at_start else (seg.stop - k, seg.stop)
    return (grid.xy[seg.row, b] - grid.xy[seg.row, a]) * grid.fps / k


def continuation(
    grid: TrackGrid, end: Segment, pool: list[Segment], handoff: Handoff
) -> Segment | None:
    """The segment of ``pool`` (other rows than ``end``'s) that continues ``end``, or
    None: its start lies in ``end.stop − overlap .. end.stop + gap`` (and after
    ``end.start``), within ``reach_m + speed_m_s · gap`` of ``end``'s nearest position
    over its last :data:`SLIDE_S`, moving as ``end`` did up to that position
    (:func:`velocity`, within ``velocity_m_s``); the closest such start."""
    gap_f, over_f = frames_for(handoff.gap_s, grid.fps), frames_for(handoff.overlap_s, grid.fps)
    slide_f = frames_for(SLIDE_S, grid.fps)
    best: tuple[float, Segment] | None = None
    for s in pool:
        if s.row == end.row or not (end.stop - over_f <= s.start <= end.stop + gap_f):
            continue
        if s.start <= end.start:
            continue
        gap = max(0, s.start - end.stop) / grid.fps
        # where ``end`` was over its last SLIDE_S: a box that slid off the person before
        # its track died leaves the person where the slide began
        tail = np.arange(max(end.start, end.stop - slide_f), end.stop + 1)
        dd = np.hypot(*np.moveaxis(grid.xy[end.row, tail] - grid.xy[s.row, s.start], -1, 0))
        r = int(tail[int(np.argmin(dd))]) if np.isfinite(dd).any() else end.stop
        d = float(dd[r - tail[0]]) if np.isfinite(dd).any() else np.inf
        if d > handoff.reach_m + handoff.speed_m_s * gap or (best is not None and d >= best[0]):
            continue
        ref = Segment(end.row, end.start, r)
        dv = velocity(grid, ref, at_start=False) - velocity(grid, s, at_start=True)
        if float(np.hypot(*dv)) <= handoff.velocity_m_s or _both_still(grid, end, s, handoff):
            best = (d, s)
    if best is None and handoff.takeover_m > 0:
        return _takeover(grid, end, pool, handoff)
    return None if best is None else best[1]


def _both_still(grid: TrackGrid, end: Segment, start: Segment, handoff: Handoff) -> bool:
    """Whether ``end`` ends and ``start`` starts standing still: slower than
    ``handoff.still_m_s`` over the last (first) ``handoff.still_s`` of each, and each at
    least ``still_s`` long (a shorter fragment's speed says nothing); False when
    ``still_s`` is 0."""
    if handoff.still_s <= 0:
        return False
    k = frames_for(handoff.still_s, grid.fps)
    if min(end.stop - end.start, start.stop - start.start) < k:
        return False
    v_end = velocity(grid, end, at_start=False, seconds=handoff.still_s)
    v_start = velocity(grid, start, at_start=True, seconds=handoff.still_s)
    return bool(max(np.hypot(*v_end), np.hypot(*v_start)) <= handoff.still_m_s)


def _takeover(
    grid: TrackGrid, end: Segment, pool: list[Segment], handoff: Handoff
) -> Segment | None:
    """The rest of a segment of ``pool`` that takes over a still owner: on the frame
    after ``end`` a track already present (a segment begun before ``end.stop −
    overlap``) stands within ``takeover_m`` of where ``end`` stood still — both
    slower than ``still_m_s`` over :data:`VELOCITY_S` — e.g. a passer-by's track that
    latched onto a seated owner; the closest; None if none."""
    if float(np.hypot(*velocity(grid, end, at_start=False))) > handoff.still_m_s:
        return None
    f, over_f = end.stop + 1, frames_for(handoff.overlap_s, grid.fps)
    p = grid.xy[end.row, end.stop]
    best: tuple[float, Segment] | None = None
    for s in pool:
        if s.row == end.row or not (s.start < end.stop - over_f and f <= s.stop):
            continue
        rest = Segment(s.row, f, s.stop)
        d = float(np.hypot(*(grid.xy[s.row, f] - p)))
        if d > handoff.takeover_m or (best is not None and d >= best[0]):
            continue
        if float(np.hypot(*velocity(grid, rest, at_start=True))) <= handoff.still_m_s:
            best = (d, rest)
    return None if best is None else best[1]


def owner_chain(
    grid: TrackGrid, owner_row: int, start: int, handoff: Handoff | None
) -> list[Segment]:
    """The owner chain (module docstring) from frame index ``start`` (the drop-off):
    the owner row's segments that end at or after ``start``, and their continuations
    (none when ``handoff`` is None), ordered by start."""
    own = [s for s in segments(grid, [owner_row]) if s.stop >= start]
    if handoff is None:
        return own
    pool = [s for s in segments(grid, grid.rows("human")) if s.row != owner_row and s.stop >= start]
    chain, todo = list(own), list(own)
    while todo:
        nxt = continuation(grid, todo.pop(0), pool, handoff)
        if nxt is not None and nxt not in chain:
            chain.append(nxt)
            todo.append(nxt)
            pool = [s for s in pool if not (s.row == nxt.row and s.start <= nxt.start <= s.stop)]
    return sorted(chain, key=lambda s: (s.start, s.row))


def in_chain(chain: list[Segment], row: int, f: int) -> bool:
    """Whether grid row ``row`` on frame index ``f`` is a segment of ``chain``."""
    return any(s.row == row and s.start <= f <= s.stop for s in chain)


def chain_distance(grid: TrackGrid, chain: list[Segment], lrow: int) -> np.ndarray:
    """(F,) distance (m) from luggage row ``lrow`` to the nearest chain segment present
    on each frame; +inf where none is (or the luggage is absent)."""
    out = np.full(grid.frames.size, np.inf)
    for s in chain:
        sl = slice(s.start, s.stop + 1)
        d = np.hypot(*np.moveaxis(grid.xy[s.row, sl] - grid.xy[lrow, sl], -1, 0))
        out[sl] = np.fmin(out[sl], np.where(np.isfinite(d), d, np.inf))
    return out


def person_chains(grid: TrackGrid, handoff: Handoff) -> list[list[Segment]]:
    """The person tracks' segments linked into one chain per person: in start order, a
    segment not yet continued from heads a chain, which follows
    :func:`continuation` (a fragment that starts where the
    last one ended, moving the same way; no takeover) as long as one is found; each
    segment joins one chain. A tracker that loses someone behind a pillar or in a
    crowd and goes on with a new id leaves fragments; the person's time in the scene
    is that of the chain.

    Chains that hold segments of the same track are one chain (in start order): a
    track id is the tracker's own statement that its segments are one person, as in
    the owner chain (:func:`owner_chain`, which holds every
    segment of the owner's track). pets-s2 seed 6: the owner's track 1 hands over to
    track 2 (chained), whose end slides onto the arriving companion while track 1
    picks the owner up again 0.6 s before it ends, too early for a continuation; 1 and
    2 together cover his 60 s."""
    link = dataclasses.replace(handoff, takeover_m=0.0)
    segs = segments(grid, grid.rows("human"))
    free = list(segs)
    used: set[Segment] = set()
    chains: list[list[Segment]] = []
    for head in segs:
        if head in used:
            continue
        chain = [head]
        used.add(head)
        free = [s for s in free if s not in used]
        while (nxt := continuation(grid, chain[-1], free, link)) is not None:
            chain.append(nxt)
            used.add(nxt)
            free = [s for s in free if s != nxt]
        chains.append(chain)
    return _merge_by_row(chains)


def colocated(
    grid: TrackGrid, segs: list[Segment], max_m: float, min_frames: int
) -> list[tuple[Segment, Segment, int, int]]:
    """``(a, b, lo, hi)`` for every pair of ``segs`` (in start order, of different rows)
    present together on frame indices ``lo … hi`` (at least ``min_frames`` of them) with
    ground points a median of at most ``max_m`` (m) apart there: two tracks on one
    spot at once. People's centres stay about a body's width apart (≈ 0.4 m at the
    shoulders), so such a pair is two boxes on one person — or one box over two people
    beside the other's own box (pets-s6 tuning seed 1: 0.32 m), which is why
    :func:`pipeline.events.left_luggage.detect_left_luggage` only stops counting the
    shorter one's frames instead of taking the two for one person."""
    out: list[tuple[Segment, Segment, int, int]] = []
    for i, a in enumerate(segs):
        for b in segs[i + 1 :]:
            if b.start > a.stop:
                break  # in start order: no later segment overlaps a
            lo, hi = b.start, min(a.stop, b.stop)
            if b.row == a.row or hi - lo + 1 < min_frames:
                continue
            dxy = grid.xy[a.row, lo : hi + 1] - grid.xy[b.row, lo : hi + 1]
            d = np.hypot(dxy[:, 0], dxy[:, 1])
            if np.isfinite(d).any() and float(np.nanmedian(d)) <= max_m:
                out.append((a, b, lo, hi))
    return out


def _merge_by_row(chains: list[list[Segment]]) -> list[list[Segment]]:
    """``chains`` with every group of chains that share a grid row (a track) united
    into one, segments in start order; groups in order of their first chain. The
    groups are the connected components of the graph that links each chain to the
    first chain holding a segment of the same row."""
    n = len(chains)
    if n == 0:
        return []
    first: dict[int, int] = {}
    edges = [(i, first.setdefault(seg.row, i)) for i, chain in enumerate(chains) for seg in chain]
    a, b = np.array(edges, dtype=np.intp).T
    graph = coo_matrix((np.ones(a.size, dtype=np.int8), (a, b)), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    groups: dict[int, list[Segment]] = {}
    for i in np.argsort(labels, kind="stable").tolist():  # chain order inside a group
        groups.setdefault(int(labels[i]), []).extend(chains[i])
    order = sorted(groups, key=lambda k: int(np.flatnonzero(labels == k)[0]))
    return [sorted(groups[k], key=lambda s: (s.start, s.row)) for k in order]
