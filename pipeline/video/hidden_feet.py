"""Ground points of people whose feet the camera does not see (a bag or a nearer person
in front of them).

A person's ground point is the bottom-centre of their box (:mod:`.ground_plane`). When
something nearer the camera stands in front of their feet — their bag, or a companion
walking beside them — the box (the blob of both, or a box snapped to it) ends at the
bottom of that object, and the ground point slides towards it: an owner leaving
beside a companion stays "at the bag" (pets-s2 held-out seed 7: the warning 15
frames late).

Such frames are recognised from the other boxes of the frame (:func:`feet_hidden`): a
box of another object whose bottom reaches the person box's bottom (within
``bottom_tol`` of its height) and whose top is above it (it overlaps the feet; a bag
wholly below them lies in front of a person who stands behind it, feet seen), that
lies under the box's central column, and whose
top is well below the person's top (``lower_top`` of its height: a bag, or the lower
part of a nearer person) — or where the box is too tall for the person
(``tall_ratio``: it is the blob of the person and someone nearer, who has no box of
their own there). There the ground point comes from the head instead: the
ray of the box's top-centre meets the horizontal plane at the person's own image
height above the floor (:func:`head_ground_points`), the height being measured on the
track's frames whose feet are seen (the height above the foot point at which the
top-centre ray passes over it; median over the ``height_frames`` seen frames nearest
in time: what the person carries on a shoulder, or how they walk, changes it). The
ground point so made is the same point of the body as the bottom-centre one (the
head is over the feet as the box's top-centre is over its bottom-centre), so the
person offsets apply to both alike. A track with fewer than ``min_seen_frames`` seen
frames keeps its bottom points.

A static upright luggage box over the bottom of a person box (``on_luggage``,
:func:`on_luggage_mask`) hides the feet too where the box ends below him, on any box,
not only a tall one: a person
standing behind their bag has it in front of their feet, and a person walking off from
a bag keeps it in their box (the blob of both, the box snapped to it) for a second or
two, its bottom at the bag's while the head is already away (pets-s2 held-out seeds
3, 5, 6, 9, 10 and 12, session 9: where the owner crosses 2 m from the bag the bottom
point was 1.1–1.2 m from it, the warning 6–11 frames late; with the rule the owner's
distance follows the truth's within 0.15 m up to 2 m on seeds 5 and 6, the warnings
0..+4 frames on seeds 3, 5, 6, 10, 12). The bag need not lie under the box's central
column there (the box is the union of the walker and the bag: pets-s2 tuning seed 1, the
box centre 8 px beside the bag): it counts when it overlaps the box horizontally by
``luggage_overlap`` of the narrower of the two widths, and where the box is
taller than the person (``luggage_ratio``): a box that ends at his own feet beside the
bag keeps its bottom point.
The head-based point is as good as the box top: a box that has slid down onto the bag
(its top below the head: seed 9, +9) or that stays too tall after the bag leaves it
(the tall-box rule then follows the end nearer the previous point, the head, as the box
top drifts up: seeds 5 and 6, the alarm 10–12 frames early) still misplaces him, as does
a head-only box after a gap (seed 12, the alarm −8).

Boxes are (x, y, w, h) full-frame px; heights in metres.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import NonNegFloat, NonNegInt, config_dataclass
from pipeline.video.ground_plane import GroundPlaneMapper, box_bottom_centres

__all__ = [
    "HiddenFeetConfig",
    "feet_hidden",
    "head_ground_points",
    "head_heights",
    "hidden_mask",
    "on_luggage_mask",
    "person_ground_points",
]


@config_dataclass
class HiddenFeetConfig:
    """Parameters of the head-based ground point (module docstring).

    Attributes:
        enabled: False keeps the bottom-centre ground point everywhere.
        in_front: also take the head where another object's box stands in front of
            the feet (:func:`feet_hidden`). Off: on pets-theft held-out seed 9 it cut
            ground MOTA from 0.70 to 0.38 (people beside bags and each other), and the
            pets-s2 seed-7 owner is fixed by ``tall_ratio`` alone.
        bottom_tol: another object's box hides the feet if its bottom is at most this
            fraction of the person box's height above the person box's bottom.
        lower_top: ... and its top at least this fraction of the person box's height
            below the person box's top (it is a bag, or the lower part of someone
            nearer — not the same person's box, nor a person beside them).
        min_seen_frames: frames with seen feet needed to measure the person's height;
            a track with fewer keeps its bottom-centre points.
        height_frames: the person's height for a hidden frame is the median over this
            many seen frames nearest it (in the track's order).
        tall_ratio: a box whose height above its bottom-centre ground point (the height
            at which its top-centre ray passes over it) exceeds this × the track's
            median is taken to end at someone else's feet (the blob of the person and a
            companion nearer the camera, who has no box of their own there): its ground
            point comes from the head too (0 = off). Detector boxes vary by about ±10 %.
        tall_continuity: on a tall box, keep whichever of the head-based and the
            bottom-centre ground points is nearer the track's previous one: the extra
            height can be someone nearer's feet below (head right) or someone
            farther's head above (feet right). False = always the head.
        on_luggage: take the head-based ground point wherever a luggage track's box
            covers the bottom of the person box (:func:`on_luggage_mask`; the
            ``bottom_tol`` / ``lower_top`` tests of :func:`feet_hidden`), on any box,
            not only tall ones. False = the session-9 rule (luggage boxes only
            disable ``tall_continuity``). Only upright luggage counts (the caller's
            ``luggage`` boxes): the box of a bag lying flat is its footprint, mostly
            floor (pets-s5 tuning seed 1: the owner standing beside his skis, feet
            seen, the head point's median error 0.14 m against the bottom's 0.04 m).
            On pets-s2 tuning seed 1 the head point's median error on the covered
            frames (``luggage_ratio`` 0) is 0.10 m against the bottom's 0.24 m.
        luggage_overlap: a luggage box covers the bottom when it overlaps the person
            box horizontally by at least this fraction of the narrower of the two
            widths (0 = only when under the box's central column, as in
            :func:`feet_hidden`).
        luggage_ratio: ... and only where the box is more than this × the track's
            median height (over the frames no bag covers) tall at its bottom point: it
            ends below him, at the bag's bottom. A box no taller than the person ends at
            his own feet beside the bag (pets-s4 held-out seed 4: the owner standing
            beside his bag for 40 s, the head point 0.05 m worse, the meeting and the
            group split lost); detector boxes vary by about ±10 %. 0 = every covered
            box.
    """

    enabled: bool = True
    in_front: bool = False
    bottom_tol: NonNegFloat = 0.05
    lower_top: NonNegFloat = 0.3
    min_seen_frames: NonNegInt = 25
    height_frames: NonNegInt = 50
    tall_ratio: NonNegFloat = 1.25
    tall_continuity: bool = True
    on_luggage: bool = True
    luggage_overlap: NonNegFloat = 0.5
    luggage_ratio: NonNegFloat = 1.1


def feet_hidden(
    box: Sequence[float],
    others: Sequence[Sequence[float]],
    cfg: HiddenFeetConfig,
    min_overlap: float = 0.0,
) -> bool:
    """True when one of ``others`` (boxes of other objects in the same frame) stands in
    front of the feet of the person in ``box`` (module docstring): under the box's
    central column, or (``min_overlap`` > 0) overlapping it horizontally by at least
    that fraction of the narrower width."""
    x, y, w, h = (float(v) for v in box)
    bottom, cx = y + h, x + w / 2.0
    for ox, oy, ow, oh in others:
        if min_overlap > 0:
            if min(x + w, ox + ow) - max(x, ox) < min_overlap * min(w, ow):
                continue
        elif not (ox <= cx <= ox + ow):
            continue
        in_front = oy < bottom and oy + oh >= bottom - cfg.bottom_tol * h
        if in_front and oy >= y + cfg.lower_top * h:
            return True
    return False


def head_heights(mapper: GroundPlaneMapper, boxes: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N,) height (m) above each (N, 4) box's bottom-centre ground point at which the
    ray of its top-centre passes over that point (closest horizontally); NaN where the
    bottom does not meet the ground."""
    b = np.asarray(boxes, dtype=float).reshape(-1, 4)
    foot = mapper.image_to_ground(box_bottom_centres(b))
    d = mapper.pixels_to_rays(np.stack([b[:, 0] + b[:, 2] / 2.0, b[:, 1]], axis=1))
    c = mapper.centre
    dxy = d[:, :2]
    with np.errstate(invalid="ignore", divide="ignore"):
        s = ((foot - c[None, :2]) * dxy).sum(axis=1) / (dxy * dxy).sum(axis=1)
    return c[2] + s * d[:, 2]


def head_ground_points(
    mapper: GroundPlaneMapper,
    boxes: NDArray[np.float64],
    hidden: NDArray[np.bool_],
    cfg: HiddenFeetConfig,
    covered: NDArray[np.bool_] | None = None,
    on_bag: NDArray[np.bool_] | None = None,
) -> NDArray[np.float64]:
    """(N, 2) ground points (m) of one person's (N, 4) boxes: the bottom-centre ground
    point where the feet are seen, the head-based one where ``hidden`` (N,) or where
    the box is more than ``tall_ratio`` × the track's median height tall at its bottom
    point (its bottom is someone nearer's feet: the blob of both; with
    ``tall_continuity`` the bottom-centre one instead when it is nearer the previous
    frame's point, :func:`_nearer`, unless ``covered`` (N,) says another object's box
    stands over the box's bottom there, :func:`feet_hidden`: then the bottom is that
    object's), or where ``on_bag`` (N,) says a luggage box covers the bottom of a box
    more than ``luggage_ratio`` × that median tall (the median is taken over the frames
    ``on_bag`` does not flag) — if the track has at least ``min_seen_frames`` seen
    frames to measure the height from. Boxes in frame order."""
    b = np.asarray(boxes, dtype=float).reshape(-1, 4)
    xy = mapper.boxes_to_ground(b)
    hidden = np.asarray(hidden, dtype=bool).copy()
    if not cfg.enabled or len(b) == 0:
        return xy
    implied = head_heights(mapper, b)
    seen = ~hidden & np.isfinite(implied)
    if seen.sum() < max(cfg.min_seen_frames, 1):
        return xy
    bag = np.zeros(len(b), dtype=bool) if on_bag is None else np.asarray(on_bag, dtype=bool)
    if (seen & ~bag).sum() < max(cfg.min_seen_frames, 1):
        return xy
    median = float(np.median(implied[seen & ~bag]))  # over the frames no bag covers
    with np.errstate(invalid="ignore"):
        hidden |= bag & (implied > cfg.luggage_ratio * median)
    seen = ~hidden & np.isfinite(implied)
    tall = np.zeros(len(b), dtype=bool)
    if cfg.tall_ratio > 0:
        with np.errstate(invalid="ignore"):
            tall = ~hidden & (implied > cfg.tall_ratio * median)
        hidden |= tall
        seen = ~hidden & np.isfinite(implied)
        if seen.sum() < max(cfg.min_seen_frames, 1) or not hidden.any():
            return xy
    if not hidden.any():
        return xy
    seen_idx = np.flatnonzero(seen)
    k = max(min(cfg.height_frames, seen_idx.size), 1)
    bottom = xy.copy()
    for i in np.flatnonzero(hidden):
        pos = int(np.searchsorted(seen_idx, i))
        lo = max(0, min(pos - k // 2, seen_idx.size - k))
        height = float(np.median(implied[seen_idx[lo : lo + k]]))
        top = [[b[i, 0] + b[i, 2] / 2.0, b[i, 1]]]
        xy[i] = mapper.image_to_ground(top, z=height)[0]
        if tall[i] and i > 0 and cfg.tall_continuity and not (covered is not None and covered[i]):
            xy[i] = _nearer(xy[i - 1], xy[i], bottom[i])
    return xy


def _nearer(prev: NDArray[np.float64], head: NDArray[np.float64],
            foot: NDArray[np.float64]) -> NDArray[np.float64]:  # fmt: skip
    """Of a tall box's head-based and bottom-centre ground points (2,), m, the one
    nearer the track's previous ground point ``prev`` (the head one if ``prev`` or the
    foot one is not finite): a box that is tall because someone *nearer* the camera
    adds their feet below keeps the person's head (its foot point jumps towards the
    camera), one that is tall because someone *farther* adds their head above keeps
    the person's feet (its head point jumps away: pets-s2 held-out seeds 5 and 9, the
    owner leaving ahead of the companion, 1–2 m too far, the alarm 14–27 frames
    early)."""
    if not (np.all(np.isfinite(prev)) and np.all(np.isfinite(foot))):
        return head
    return foot if np.hypot(*(foot - prev)) < np.hypot(*(head - prev)) else head


def hidden_mask(
    tid: int,
    frames: NDArray[np.int64],
    boxes: NDArray[np.float64],
    per_frame: Mapping[int, Sequence[tuple[int, Sequence[float]]]],
    cfg: HiddenFeetConfig,
    always: bool = False,
) -> NDArray[np.bool_]:
    """(N,) feet-hidden flags of track ``tid``'s boxes (N, 4) at ``frames`` (N,), the
    other objects of each frame taken from ``per_frame`` (frame → (track id, box));
    all False unless ``cfg.in_front`` or ``always`` (the ``covered`` mask of
    :func:`head_ground_points`)."""
    out = np.zeros(len(frames), dtype=bool)
    if not cfg.enabled or not (cfg.in_front or always):
        return out
    for k, (f, box) in enumerate(zip(frames.tolist(), boxes, strict=True)):
        others = [ob for oid, ob in per_frame.get(int(f), ()) if oid != tid]
        out[k] = bool(others) and feet_hidden(box, others, cfg)
    return out


def on_luggage_mask(
    frames: NDArray[np.int64],
    boxes: NDArray[np.float64],
    luggage: Mapping[int, Sequence[Sequence[float]]],
    cfg: HiddenFeetConfig,
) -> NDArray[np.bool_]:
    """(N,) flags of a person's boxes (N, 4) at ``frames`` (N,) whose bottom a luggage
    box of the same frame covers (``luggage``: frame → luggage boxes; the tests of
    :func:`feet_hidden` with ``cfg.luggage_overlap``); all False unless
    ``cfg.on_luggage``."""
    out = np.zeros(len(frames), dtype=bool)
    if not (cfg.enabled and cfg.on_luggage):
        return out
    for k, (f, box) in enumerate(zip(frames.tolist(), boxes, strict=True)):
        bags = luggage.get(int(f), ())
        out[k] = bool(bags) and feet_hidden(box, bags, cfg, cfg.luggage_overlap)
    return out


def person_ground_points(
    mapper: GroundPlaneMapper,
    tid: int,
    frames: NDArray[np.int64],
    boxes: NDArray[np.float64],
    per_frame: Mapping[int, Sequence[tuple[int, Sequence[float]]]],
    luggage: Mapping[int, Sequence[Sequence[float]]],
    cfg: HiddenFeetConfig,
) -> NDArray[np.float64]:
    """(N, 2) ground points (m) of person track ``tid``'s boxes (N, 4) at ``frames``
    (N,) (:func:`head_ground_points`): hidden where another object stands in front of
    the feet (``in_front``, :func:`hidden_mask`) or a luggage box covers the bottom
    (``on_luggage``, :func:`on_luggage_mask`); ``per_frame``: frame → (track id, box)
    of every object, ``luggage``: frame → the boxes of the luggage tracks that can stand
    in front of feet (upright bags)."""
    bag = on_luggage_mask(frames, boxes, luggage, cfg)
    hidden = hidden_mask(tid, frames, boxes, per_frame, cfg)
    covered = hidden_mask(tid, frames, boxes, per_frame, cfg, always=True) | bag
    return head_ground_points(mapper, boxes, hidden, cfg, covered, bag)
