"""A still (seated) person seen as stacked, bag-sized foreground pieces is a person.

A person sitting on a bench is still for minutes, and the background model often sees
only pieces of him: trousers darker than the seat, the head, an arm, while a pale shirt
in front of a pale floor is absorbed into the background (or taken for a cast shadow).
Each piece is static and, measured against the image height ``H_exp`` of a person
standing at its ground point, bag-sized, so the mobility test of
:func:`~pipeline.video.plausibility.classify_luggage` would call each of them luggage
(held-out pets-seated seeds 6 and 8: the legs, 26 × 40 px at ``H_exp`` ≈ 112 px, and the
head or upper body above them, alarmed as left luggage 30 s after the owner sat down).

Two blob boxes of one frame are *stacked pieces of one person* when

* they overlap horizontally, or leave a gap of at most ``stack_x_gap`` · ``H`` (a
  person sitting in profile has his knees ahead of his head);
* the lower one (whose bottom is lower in the image) has its ground point at the feet,
  and with ``H`` the height of a standing person there (``H_exp`` of the lower box), the
  vertical gap between the upper box's bottom and the lower box's top is at most
  ``stack_gap_ratio`` · ``H`` (the missing torso), and the upper box's top lies above
  the lower box's top;
* when they are apart horizontally, the upper one reaches at most ``stack_side_overlap``
  × the lower one's height below the lower one's top (one above the other, not side by
  side: a sitter's upper body and the bag beside his seat, held-out
  ``pets-seated@layout_mirror=1`` seed 3, overlap by 43 % of the bag's height);
* both are bag-sized (at most ``max_height_ratio`` · ``H``: pieces, not a standing person
  behind a bag) and their union spans at least ``person_union_ratio`` · ``H`` — a sitting
  person is about 0.75 of his standing height, taller than any bag (a 0.62-m suitcase is
  at most about 0.45 ``H`` with its top face).

Each box takes one partner (greedily, by horizontal overlap); a bag-sized box left over
that lies for at least ``inside_fraction`` of its area inside a stacked pair's union (an
arm or a torso piece between the legs and the head) is a piece of that person too. The
merge parts of a blob track (:mod:`pipeline.video.blob_parts`) stack like blob tracks,
but never with their own track's box (the union of them).

A static, bag-sized stretch of a blob track is a *still person* when at least
``person_fraction`` of its frames are stacked (:func:`still_person_runs`). The still
person is then given one box per frame (:func:`still_person_boxes`): over the span from
the first to the last still-person stretch of a track, in every stacked frame the lower
piece's box becomes the union (its bottom — the feet — stays the ground point) and the
upper piece's box is dropped; so the person the event layer sees sits where his feet
are, at person size, instead of disappearing (pieces are too small for a person) or
becoming luggage. Boxes are (x, y, w, h) px.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pipeline.video.boxes import intersection_matrix

__all__ = ["PieceTrack", "stack_union", "still_person_boxes", "still_person_runs"]

#: one blob track's (frames (T,), boxes (T, 4) px, H_exp (T,) px)
PieceTrack = tuple[np.ndarray, np.ndarray, np.ndarray]
#: (partner track id, union box (x, y, w, h), True when the piece is the lower one)
Stack = tuple[int, tuple[float, float, float, float], bool]


def stack_union(
    a: np.ndarray,
    h_a: float,
    b: np.ndarray,
    h_b: float,
    *,
    x_gap: float,
    gap_ratio: float,
    piece_ratio: float,
    union_ratio: float,
    side_overlap: float = 1.0,
) -> tuple[tuple[float, float, float, float], bool] | None:
    """The union box of boxes ``a`` and ``b`` (x, y, w, h) px and whether ``a`` is the
    lower piece, if they are stacked pieces of one person (module docstring; ``h_a``,
    ``h_b`` = ``H_exp`` px at each box's ground point, the lower one's is used), else
    None. Boxes apart in x must also be one above the other: the upper one reaches at
    most ``side_overlap`` × the lower one's height below the lower one's top."""
    lower_is_a = a[1] + a[3] >= b[1] + b[3]
    lo, up = (a, b) if lower_is_a else (b, a)
    h = h_a if lower_is_a else h_b
    if not (np.isfinite(h) and h > 0):
        return None
    overlap = min(lo[0] + lo[2], up[0] + up[2]) - max(lo[0], up[0])  # < 0: a gap
    if overlap < -x_gap * h:
        return None
    if up[1] >= lo[1] or lo[1] - (up[1] + up[3]) > gap_ratio * h:
        return None
    if overlap < 0 and (up[1] + up[3]) - lo[1] > side_overlap * lo[3]:
        return None  # apart in x and level in y: side by side (a sitter and his bag)
    if max(lo[3], up[3]) > piece_ratio * h:
        return None
    top, bottom = float(up[1]), float(lo[1] + lo[3])
    if bottom - top < union_ratio * h:
        return None
    x0 = float(min(lo[0], up[0]))
    x1 = float(max(lo[0] + lo[2], up[0] + up[2]))
    return (x0, top, x1 - x0, bottom - top), bool(lower_is_a)


class _Frames:
    """Per frame, the boxes and ``H_exp`` of every track present, and the stacked pairs.

    ``groups`` {piece track id: blob track id} names the piece tracks that are merge parts
    of a blob track (:mod:`pipeline.video.blob_parts`): a part never stacks with the box
    of its own blob track (that box is the union of its parts)."""

    def __init__(
        self, tracks: Mapping[int, PieceTrack], cfg, groups: Mapping[int, int] | None = None
    ) -> None:
        self.cfg = cfg
        self.groups = dict(groups or {})
        self.at: dict[int, list[tuple[int, np.ndarray, float]]] = {}
        for tid in sorted(tracks):
            frames, boxes, h_exp = tracks[tid]
            for f, bx, h in zip(frames.tolist(), boxes, h_exp, strict=True):
                self.at.setdefault(int(f), []).append((tid, bx, float(h)))
        self._pairs: dict[int, dict[int, Stack]] = {}

    def _own(self, a: int, b: int) -> bool:
        """True when one of tracks ``a``, ``b`` is a merge part of the other."""
        return self.groups.get(a) == b or self.groups.get(b) == a

    def _frame_pairs(self, frame: int) -> dict[int, Stack]:
        """{track id: its stack} of one frame: every stacked pair of boxes, one partner per
        box, assigned greedily by horizontal overlap / ``H_exp`` (a gap counts negative;
        ties by ids): one upper piece is the head of one person, so of a seated person's
        legs and his bag beside them the nearer in x takes the head."""
        if frame in self._pairs:
            return self._pairs[frame]
        c = self.cfg
        here = self.at.get(frame, [])
        cands = []
        for i in range(len(here)):
            ti, bi, hi = here[i]
            for j in range(i + 1, len(here)):
                tj, bj, hj = here[j]
                if self._own(ti, tj):
                    continue
                got = stack_union(bi, hi, bj, hj, x_gap=c.stack_x_gap,
                                  gap_ratio=c.stack_gap_ratio, piece_ratio=c.max_height_ratio,
                                  union_ratio=c.person_union_ratio,
                                  side_overlap=c.stack_side_overlap)  # fmt: skip
                if got is None:
                    continue
                union, i_lower = got
                h = hi if i_lower else hj
                ov = min(bi[0] + bi[2], bj[0] + bj[2]) - max(bi[0], bj[0])
                cands.append((-ov / h, ti, tj, union, i_lower))
        out: dict[int, Stack] = {}
        for _, ti, tj, union, i_lower in sorted(cands, key=lambda k: k[:3]):
            if ti in out or tj in out:
                continue
            out[ti] = (tj, union, i_lower)
            out[tj] = (ti, union, not i_lower)
        self._join_inside(here, out)
        self._pairs[frame] = out
        return out

    def _join_inside(
        self, here: list[tuple[int, np.ndarray, float]], out: dict[int, Stack]
    ) -> None:
        """Give a box left without a partner, bag-sized and lying for at least
        ``inside_fraction`` of its area inside a stacked pair's union, to that person as
        an upper piece (an arm or a torso piece between the legs and the head: the pair
        took one partner each); in place."""
        frac = getattr(self.cfg, "inside_fraction", 0.0)
        if frac <= 0 or not out:
            return
        persons = sorted((t, p, u) for t, (p, u, low) in out.items() if low)  # t the lower
        for tid, bx, h in here:
            if tid in out or not (np.isfinite(h) and bx[3] <= self.cfg.max_height_ratio * h):
                continue
            area = max(float(bx[2] * bx[3]), 1e-9)
            for lower, upper, u in persons:
                if self._own(tid, lower) or self._own(tid, upper):
                    continue
                if intersection_matrix([bx], [u])[0, 0] >= frac * area:
                    out[tid] = (lower, u, False)
                    break

    def stack(self, tid: int, frame: int) -> Stack | None:
        """Track ``tid``'s stacking partner at ``frame`` (:meth:`_frame_pairs`), or None."""
        return self._frame_pairs(frame).get(tid)


def still_person_runs(
    tracks: Mapping[int, PieceTrack],
    runs: Mapping[int, list[tuple[int, int]]],
    cfg,
    groups: Mapping[int, int] | None = None,
) -> tuple[dict[int, list[tuple[int, int]]], _Frames]:
    """Of every track's static, bag-sized stretches ``runs`` (index ranges [a, b) into its
    frames), those that are still persons (module docstring; ``cfg`` a
    :class:`~pipeline.video.plausibility.LuggageConfig`); ``person_union_ratio <= 0``
    = none. ``groups``: the merge-part piece tracks among ``tracks`` (:class:`_Frames`).
    Also returns the frame index for :func:`still_person_boxes`."""
    index = _Frames(tracks, cfg, groups)
    out: dict[int, list[tuple[int, int]]] = {}
    if cfg.person_union_ratio <= 0:
        return out, index
    for tid in sorted(runs):
        frames = tracks[tid][0]
        for a, b in runs[tid]:
            n = sum(index.stack(tid, int(f)) is not None for f in frames[a:b].tolist())
            if n >= cfg.person_fraction * (b - a):
                out.setdefault(tid, []).append((a, b))
    return out, index


def still_person_boxes(
    tracks: Mapping[int, PieceTrack],
    person_runs: Mapping[int, list[tuple[int, int]]],
    luggage_frames: Mapping[int, set[int]],
    index: _Frames,
) -> dict[tuple[int, int], tuple[float, float, float, float] | None]:
    """Box overrides {(track id, frame): union box, or None = drop the box} for the
    still persons (module docstring): over each track's span from its first to its last
    still-person stretch, every stacked frame outside luggage (``luggage_frames``: per
    track, the frames that stay luggage) gives the lower piece the union box and drops
    the upper piece. Merge-part piece tracks (the index's groups) get no overrides, nor
    do the pieces they stack with: a part's box is inside its blob track's box."""
    out: dict[tuple[int, int], tuple[float, float, float, float] | None] = {}
    for tid in sorted(t for t in person_runs if t not in index.groups):
        frames = tracks[tid][0]
        lo = int(frames[min(a for a, _ in person_runs[tid])])
        hi = int(frames[max(b for _, b in person_runs[tid]) - 1])
        mine = luggage_frames.get(tid, set())
        for f in frames[(frames >= lo) & (frames <= hi)].tolist():
            s = index.stack(tid, int(f))
            if s is None or f in mine:
                continue
            partner, union, lower = s
            if partner in index.groups or f in luggage_frames.get(partner, set()):
                continue
            low, up = (tid, partner) if lower else (partner, tid)
            out[(low, int(f))] = union
            out[(up, int(f))] = None
    return out
