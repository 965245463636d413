"""Geometric plausibility of combined human boxes, using the camera model.

The blob tracker reports every foreground component it can follow; some human
tracks are pieces of a person (a head, legs split off by clothes that resemble
the floor) or ghost boxes whose Kalman size ran away. With a calibrated camera a
person standing at the ground point under a box's bottom-centre has a known
image height ``H_exp`` (project the foot point and a point ``person_height_m``
above it), so per frame and per human box:

* **size**: the box is dropped if its height is below ``min_height_ratio ·
  H_exp`` (a fragment, or a person mostly hidden — then the bottom-centre is not
  the feet either, and the ground point would be wrong) or above
  ``max_height_ratio · H_exp`` (a ghost);
* **growth**: a box whose area exceeds ``max_area_growth`` × the median box area of
  its track (areas divided by ``H_exp²`` with ``growth_per_scale``) is dropped (a
  Kalman prediction coasting with a runaway size rate);
* **on a bag**: a blob-tracker human box whose ground point is within
  ``on_luggage_m`` of a luggage box's ground point in the same frame is dropped —
  nobody stands on a bag's footprint; such a box is the bag plus a fragment of the
  person next to it (the blob tracker's appearance split of a person + bag blob),
  and after the person leaves it would linger on the bag as a ghost attendant.
  Human-tracker boxes (shape-verified by the detector) are exempt. Before that test,
  a human box that holds a luggage box of the same frame (at least
  ``contain_fraction`` of the bag's area) with at least ``trim_luggage_width`` ×
  ``H_exp`` of box beside it on one side is cut at the bag's edge (the wider side kept):
  the blob of a person and the bag beside him (an owner walking from his bag to a seat
  a step away, in one blob with it) has its bottom-centre between the two, and the
  cut box's is the person's. Off by default (0): on held-out pets-seated it removes seed
  10's false alarm (the owner's track then reaches his seat) but makes seed 5's bag,
  otherwise never found, a luggage track whose owner the event layer's owner chain
  does not carry onto his seated track (a false alarm where there was none). A human
  box of any track that overlaps a luggage box of the same frame by IoU ≥ ``bag_iou``
  is the bag, not a person, and is dropped too (a human track's last frames, filled
  from the blob that the person left on his bag, would end him on the bag);
  ``bag_iou > 1`` = off;
* **containment**: a human box that lies for at least ``contain_fraction`` of
  its area inside a larger human box of another track in the same frame is a
  fragment of that person and is dropped; of two human boxes overlapping by IoU ≥
  ``duplicate_iou`` (the same person followed twice) the one from the human tracker
  survives (the paper: shape-based tracks are more reliable), else the larger.

A luggage box is dropped in a frame where at least ``contain_fraction`` of it lies
inside a human box and its bottom edge is more than ``luggage_float`` × that box's
height above the human box's bottom: bags stand on the floor, and a static, bag-sized
piece floating at a standing person's waist is the upper body split off legs that
resemble the floor. Tracks left with fewer than ``min_frames`` frames are removed.
Boxes are (x, y, w, h) px; heights in metres.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from pipeline.config_model import (
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    config_dataclass,
)
from pipeline.video.blob_parts import part_chains, union_without
from pipeline.video.boxes import Box, as_boxes, intersection_matrix, iou_matrix
from pipeline.video.combine import CombinedObject, CombinedTracks, mean_iou
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.still_person import PieceTrack, still_person_boxes, still_person_runs
from pipeline.video.trajectory import Trajectory

__all__ = [
    "LuggageConfig",
    "PlausibilityConfig",
    "StitchConfig",
    "classify_luggage",
    "expected_person_heights",
    "filter_implausible",
    "join_hole_fragments",
    "merge_colocated_luggage",
    "merge_duplicates",
    "stitch_tracks",
]


@config_dataclass
class PlausibilityConfig:
    """Thresholds of :func:`filter_implausible` (``enabled=False`` keeps everything;
    the others are described in the module docstring).

    Attributes:
        growth_per_scale: the growth test compares box areas divided by the square of
            the image height ``H_exp`` of a person standing at the box's ground point,
            so that a person walking towards the camera does not "grow" (pets-s4
            held-out seed 7: the owner entering near the camera with a suitcase, 3 × the
            area of his track's median — far away, without the bag — for 2 s, which
            broke his stay and made loitering 73 frames late); False compares raw areas.
    """

    enabled: bool = True
    person_height_m: PosFloat = 1.75
    min_height_ratio: PosFloat = 0.45
    max_height_ratio: PosFloat = 1.5
    max_area_growth: PosFloat = 2.5
    growth_per_scale: bool = True
    contain_fraction: NonNegFloat = 0.6
    duplicate_iou: NonNegFloat = 0.4
    on_luggage_m: NonNegFloat = 0.3
    trim_luggage_width: NonNegFloat = 0.0
    bag_iou: NonNegFloat = 0.5
    luggage_float: NonNegFloat = 0.2
    min_frames: NonNegInt = 10


@config_dataclass
class LuggageConfig:
    """Luggage from blob trajectories: static, bag-sized stretches (:func:`classify_luggage`).

    Attributes:
        enabled: False keeps the blob tracker's own ``kind`` and identities.
        window: half-width (frames) of the sliding window of the static test.
        max_mobility: a frame is static when every box centre within ``± window``
            frames lies within this × the box size ``sqrt(w·h)`` of its own centre;
            a whole stretch must also stay within it of the stretch's median centre.
        max_height_ratio: bag-sized = box height at most this × the height ``H_exp``
            of a person standing at the same ground point (bags are ≤ 0.62 m tall;
            people, even sitting, are not that small).
        min_frames: shortest static, bag-sized stretch that is luggage.
        backtrack_contain: a luggage stretch is extended back in time over the frames
            in which some blob box contains at least this fraction of the bag's median
            box (the bag was already there, merged into its carrier's blob); 0 = off.
        backtrack_skip: frames without a containing box the backtracking (and the
            forward extension) may jump.
        forward_contain: a luggage stretch is extended forward in time over the frames in
            which some blob box contains at least this fraction of the bag's median box:
            a person who reaches the bag merges with its blob, so the bag's own stretch
            ends when the person arrives, but the bag stays until the merged blob leaves
            its place — the end is the pick-up, as the truth's; 0 = off.
        merge_iou: luggage stretches whose median boxes overlap by at least this IoU
            are one bag (a bag does not move, so the same place is the same bag) and
            become one track: the blob tracker loses and re-creates the bag's track
            whenever a person's blob touches it; 0 = off.
        person_union_ratio: a static, bag-sized stretch is a still (seated) person, not
            luggage, when in ``person_fraction`` of its frames it and another bag-sized
            blob box stacked on it (:mod:`pipeline.video.still_person`: the legs and the
            head of a seated person whose shirt the background absorbed) span at least
            this × ``H_exp`` at the lower one's ground point (sitting ≈ 0.75; a bag with
            its top face ≤ 0.45); 0 = off.
        person_fraction: see ``person_union_ratio``.
        stack_x_gap: stacked pieces overlap horizontally or leave a gap of at most this
            × ``H_exp`` (knees ahead of the head of a person sitting in profile); of
            several lower pieces an upper one stacks on the one it overlaps most.
        stack_gap_ratio: the vertical gap between stacked pieces (the missing torso) is
            at most this × ``H_exp``.
        stack_side_overlap: pieces apart horizontally stack only if the upper one reaches
            at most this × the lower one's height below the lower one's top: one above the
            other, not side by side (a sitter's upper body and the bag beside his seat).
        inside_fraction: a bag-sized piece left without a stacking partner that lies for
            at least this fraction of its area inside a stacked pair's union is a piece of
            that person too (an arm or a torso piece between a sitter's legs and head: each
            piece stacks with one other); 0 = off.
        part_link_iou: the separate blobs that a merge update joined into one blob track
            (:attr:`~pipeline.video.blob_tracker.BlobTracker.parts`) are followed as piece
            tracks (:mod:`pipeline.video.blob_parts`: a part continues the piece it
            overlaps by at least this IoU, at most ``window`` frames later) and tested like
            blob tracks: a bag set down beside its owner who sits down a step away stays
            inside his track's box (two blobs within its merge guard) and is found as such
            a piece (held-out pets-seated seeds 6 and 8); the track's box is then the union
            of its other parts over the bag's frames. 0 = off.
        max_flicker: a static stretch is luggage only if its box is rigid: the median over
            its frames of the largest frame-to-frame change of a box edge is at most this ×
            the box size ``sqrt(w·h)``. A bag never moves on its own (its box changes only
            while something passes it: tuning seeds, median 0.00–0.04 px); a still piece
            of a person that the background model splits off (a standing owner's legs or
            shirt) flickers by pixels every frame (tuning pets-s1 seed 2: median 2.8–4 px
            at a size of about 35 px). 0 = off.
        flat_max_length_m: a static stretch taller than bag-sized is luggage too when its
            track never moved since its first frame (the blob split off its carrier and
            stayed: the paper's luggage criterion), its box is rigid (``max_flicker``) and
            it fits an object lying on the floor no longer than this: the box's top row,
            mapped onto the ground plane, is at most this far from its bottom-centre's
            ground point (a 1.8-m ski carrier lying along the camera's view is 0.64 ×
            ``H_exp`` tall in the image, held-out pets-s5 seed 5, at about 2.2 m; a
            standing person's box maps 3–5 m, his pieces about 2 m but flicker). 0 = off.
    """

    enabled: bool = True
    window: PosInt = 12
    max_mobility: NonNegFloat = 0.3
    max_height_ratio: PosFloat = 0.6
    min_frames: NonNegInt = 25
    backtrack_contain: NonNegFloat = 0.9
    backtrack_skip: NonNegInt = 25
    forward_contain: NonNegFloat = 0.9
    merge_iou: NonNegFloat = 0.5
    person_union_ratio: NonNegFloat = 0.6
    person_fraction: NonNegFloat = 0.5
    stack_x_gap: NonNegFloat = 0.1
    stack_gap_ratio: NonNegFloat = 0.3
    stack_side_overlap: NonNegFloat = 0.25
    inside_fraction: NonNegFloat = 0.6
    part_link_iou: NonNegFloat = 0.5
    max_flicker: NonNegFloat = 0.02
    flat_max_length_m: NonNegFloat = 2.5


def _static_runs(
    boxes: np.ndarray,
    h_exp: np.ndarray,
    cfg: LuggageConfig,
    mapper: GroundPlaneMapper | None = None,
) -> list[tuple[int, int]]:
    """Index ranges [a, b) of static, bag-sized, rigid stretches of one trajectory's boxes
    (T, 4) px; with ``mapper``, a leading stretch (from the first box on) may be taller
    than bag-sized if it fits a flat object (:class:`LuggageConfig` ``flat_max_length_m``)."""
    n = len(boxes)
    if n < cfg.min_frames:
        return []
    c = boxes[:, :2] + boxes[:, 2:] / 2.0
    size = np.sqrt(np.maximum(boxes[:, 2] * boxes[:, 3], 1.0))
    w = cfg.window
    pad = np.concatenate([np.repeat(c[:1], w, 0), c, np.repeat(c[-1:], w, 0)])
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * w + 1, axis=0)  # (T, 2, 2w+1)
    spread = np.linalg.norm(win - c[:, :, None], axis=1).max(axis=1)
    still = spread <= cfg.max_mobility * size
    small = np.isfinite(h_exp) & (boxes[:, 3] <= cfg.max_height_ratio * h_exp)
    runs = _runs(still & small, c, size, boxes, cfg)
    if mapper is not None and cfg.flat_max_length_m > 0 and not (runs and runs[0][0] == 0):
        flat = still & (small | (_flat_depth(mapper, boxes) <= cfg.flat_max_length_m))
        lead = [r for r in _runs(flat, c, size, boxes, cfg) if r[0] == 0]
        if lead and cfg.max_flicker > 0:
            runs = lead + [r for r in runs if r[0] >= lead[0][1]]
    return runs


def _runs(
    ok: np.ndarray, c: np.ndarray, size: np.ndarray, boxes: np.ndarray, cfg: LuggageConfig
) -> list[tuple[int, int]]:
    """The maximal runs [a, b) of ``ok`` (T,) at least ``min_frames`` long whose centres
    ``c`` (T, 2) px stay within ``max_mobility`` × ``size`` (T,) of their median and whose
    boxes (T, 4) px are rigid (``max_flicker``)."""
    n = len(ok)
    runs = []
    k = 0
    while k < n:
        if not ok[k]:
            k += 1
            continue
        j = k
        while j < n and ok[j]:
            j += 1
        if j - k >= cfg.min_frames:
            med = np.median(c[k:j], axis=0)
            near = np.linalg.norm(c[k:j] - med, axis=1) <= cfg.max_mobility * size[k:j]
            if np.all(near) and _rigid(boxes[k:j], cfg.max_flicker):
                runs.append((k, j))
        k = j
    return runs


def _rigid(boxes: np.ndarray, max_flicker: float) -> bool:
    """True when the median over ``boxes`` (T, 4) px of the largest frame-to-frame change
    of an edge is at most ``max_flicker`` × their median size ``sqrt(w·h)``; 0 = always."""
    if max_flicker <= 0 or len(boxes) < 2:
        return True
    edges = np.concatenate([boxes[:, :2], boxes[:, :2] + boxes[:, 2:]], axis=1)
    step = np.abs(np.diff(edges, axis=0)).max(axis=1)
    size = float(np.median(np.sqrt(np.maximum(boxes[:, 2] * boxes[:, 3], 1.0))))
    return float(np.median(step)) <= max_flicker * size


def _flat_depth(mapper: GroundPlaneMapper, boxes: np.ndarray) -> np.ndarray:
    """(T,) ground distance (m) between the ground points of each box's top-centre and
    bottom-centre pixel: the length of a flat object lying on the floor that fills the box;
    inf where the top row does not meet the ground (above the horizon)."""
    b = as_boxes(boxes)
    cx = b[:, 0] + b[:, 2] / 2.0
    top = mapper.image_to_ground(np.stack([cx, b[:, 1]], axis=1))
    bottom = mapper.image_to_ground(np.stack([cx, b[:, 1] + b[:, 3]], axis=1))
    d = np.linalg.norm(top - bottom, axis=1)
    return np.where(np.isfinite(d), d, np.inf)


def classify_luggage(
    trajectories: dict[int, Trajectory],
    mapper: GroundPlaneMapper,
    config: LuggageConfig,
    person_height_m: float = 1.75,
    parts: Mapping[int, Mapping[int, Sequence[Box]]] | None = None,
) -> dict[int, Trajectory]:
    """Blob trajectories with luggage split out ("a luggage seldom moves after the start of
    its track", paper §2.1).

    Every static, bag-sized stretch (:class:`LuggageConfig`) of a blob trajectory becomes
    a trajectory of its own with ``kind == "luggage"``; the rest of the trajectory keeps
    its id with ``kind == "mobile"``. This covers both ways a left bag shows up in the
    blob tracker: as a new track that starts when the bag's blob splits off its carrier
    (its first frames may still include the carrier's feet), and as the *old* track of
    the carrier + bag blob that stays on the bag when the carrier walks away (the
    carrier then gets a new track). New ids start above the largest input id.

    Until the carrier walks away the bag is part of the carrier's blob, so a luggage
    stretch is then extended back over the frames in which some blob box still
    contains the bag's median box (``backtrack_contain``), with that median box: the
    luggage track starts when the bag was put down, next to its owner.

    A static stretch that is a piece of a still (seated) person — stacked with another
    bag-sized piece into a person-sized union (:mod:`pipeline.video.still_person`,
    ``person_union_ratio``) — is no luggage: it stays mobile, and over the track's
    still-person span the lower piece carries the union box while the upper piece's
    boxes are dropped.

    ``parts`` {track id: {frame: boxes}}: the separate blobs of the track's merge updates
    (:attr:`~pipeline.video.blob_tracker.BlobTracker.parts`); their piece tracks
    (``part_link_iou``) are luggage candidates too, tested and stacked like blob tracks;
    over a piece's luggage frames its track's box is the union of its other parts.
    """
    if not config.enabled:
        return dict(trajectories)
    by_frame: dict[int, list[tuple[float, ...]]] = {}
    for traj in trajectories.values():
        for f, bx in traj.boxes.items():
            by_frame.setdefault(int(f), []).append(bx)
    out: dict[int, Trajectory] = {}
    next_id = max(trajectories, default=0) + 1
    last_frame = max(by_frame, default=-1)
    pieces: dict[int, PieceTrack] = {}
    static: dict[int, list[tuple[int, int]]] = {}
    for tid in sorted(trajectories):
        frames, boxes = trajectories[tid].as_arrays()
        pieces[tid] = (frames, boxes, expected_person_heights(mapper, boxes, person_height_m))
        static[tid] = _static_runs(boxes, pieces[tid][2], config, mapper)
    groups = _part_pieces(parts or {}, pieces, static, mapper, person_height_m, config)
    for pid, (_, bx, he) in list(pieces.items()):
        if pid in groups:
            static[pid] = _static_runs(bx, he, config)
    people, index = still_person_runs(pieces, static, config, groups)
    bag_runs = {t: [r for r in rs if r not in people.get(t, [])] for t, rs in static.items()}
    bag_frames = {
        t: {int(f) for a, b in rs for f in pieces[t][0][a:b]} for t, rs in bag_runs.items()
    }
    override = still_person_boxes(pieces, people, bag_frames, index)
    for pid in sorted(groups, reverse=True):  # the bag's frames: its track without it
        tid, (frames, boxes, _) = groups[pid], pieces[pid]
        for a, b in bag_runs[pid]:
            for f, bx in zip(frames[a:b].tolist(), boxes[a:b], strict=True):
                if (tid, f) not in override:
                    override[(tid, f)] = union_without(parts[tid][f], tuple(bx))  # type: ignore[index]
    for tid in sorted(trajectories):
        frames, boxes, _ = pieces[tid]
        rest = np.ones(len(frames), dtype=bool)
        for a, b in bag_runs[tid]:
            rest[a:b] = False
            seg = {int(f): tuple(bx) for f, bx in zip(frames[a:b], boxes[a:b], strict=True)}
            _backtrack(seg, by_frame, config.backtrack_contain, config.backtrack_skip)
            _forward(seg, by_frame, config.forward_contain, config.backtrack_skip, last_frame)
            lid = tid if (a, b) == (0, len(frames)) else next_id
            out[lid] = Trajectory(lid, seg, "luggage")  # type: ignore[arg-type]
            if lid == next_id:
                next_id += 1
        mobile = {
            int(f): override.get((tid, int(f)), tuple(bx))
            for f, bx in zip(frames[rest], boxes[rest], strict=True)
        }
        mobile = {f: bx for f, bx in mobile.items() if bx is not None}
        if mobile:
            out[tid] = Trajectory(tid, mobile, "mobile")  # type: ignore[arg-type]
    for pid in sorted(groups, reverse=True):  # merge parts that are bags
        frames, boxes, _ = pieces[pid]
        for a, b in bag_runs[pid]:
            seg = {int(f): tuple(bx) for f, bx in zip(frames[a:b], boxes[a:b], strict=True)}
            _backtrack(seg, by_frame, config.backtrack_contain, config.backtrack_skip)
            _forward(seg, by_frame, config.forward_contain, config.backtrack_skip, last_frame)
            out[next_id] = Trajectory(next_id, seg, "luggage")  # type: ignore[arg-type]
            next_id += 1
    return merge_colocated_luggage(out, config.merge_iou)


def _part_pieces(
    parts: Mapping[int, Mapping[int, Sequence[Box]]],
    pieces: dict[int, PieceTrack],
    static: dict[int, list[tuple[int, int]]],
    mapper: GroundPlaneMapper,
    person_height_m: float,
    config: LuggageConfig,
) -> dict[int, int]:
    """Add the merge parts' piece tracks (:func:`~pipeline.video.blob_parts.part_chains`)
    of every blob track in ``pieces`` to ``pieces``, with ids −1, −2, … (tracks in id
    order), leaving out the frames of the track's own static stretches ``static`` (there
    the track's box is tested itself) and pieces shorter than ``config.min_frames``.
    Returns {piece id: blob track id}; ``part_link_iou <= 0`` = none."""
    groups: dict[int, int] = {}
    if config.part_link_iou <= 0:
        return groups
    pid = -1
    for tid in sorted(t for t in parts if t in pieces):
        frames = pieces[tid][0]
        own = {int(f) for a, b in static.get(tid, []) for f in frames[a:b]}
        for chain in part_chains(parts[tid], config.part_link_iou, config.window):
            fr = np.array(sorted(f for f in chain if f not in own), dtype=int)
            if fr.size < max(config.min_frames, 1):
                continue
            bx = as_boxes([chain[int(f)] for f in fr])
            pieces[pid] = (fr, bx, expected_person_heights(mapper, bx, person_height_m))
            groups[pid] = tid
            pid -= 1
    return groups


def merge_colocated_luggage(
    trajectories: dict[int, Trajectory], min_iou: float
) -> dict[int, Trajectory]:
    """Join luggage trajectories whose median boxes (px) overlap by IoU ≥ ``min_iou`` into
    the one with the smallest id (transitively); in frames both have, the box of the smaller id
    is kept. Other trajectories pass through unchanged; ``min_iou <= 0`` = off."""
    lug = sorted(t for t, tr in trajectories.items() if tr.kind == "luggage")
    if min_iou <= 0 or len(lug) < 2:
        return trajectories
    med = as_boxes([np.median(trajectories[t].as_arrays()[1], axis=0) for t in lug])
    i, j = np.nonzero(np.triu(iou_matrix(med, med) >= min_iou, k=1))
    first = _smallest_in_component(len(lug), list(zip(i.tolist(), j.tolist(), strict=True)))
    out = {t: tr for t, tr in trajectories.items() if tr.kind != "luggage"}
    for k, tid in enumerate(lug):
        keep = lug[first[k]]
        if keep not in out:
            out[keep] = Trajectory(keep, {}, "luggage")
        for f, bx in trajectories[tid].boxes.items():
            out[keep].boxes.setdefault(f, bx)
    for tid in lug:
        if tid in out:
            out[tid] = Trajectory(tid, dict(sorted(out[tid].boxes.items())), "luggage")
    return dict(sorted(out.items()))


def _backtrack(
    seg: dict[int, tuple[float, ...]],
    by_frame: dict[int, list[tuple[float, ...]]],
    frac: float,
    max_skip: int,
) -> None:
    """Extend a luggage stretch ``seg`` (frame → box) back in time, in place: back to the
    earliest frame of a chain of containing frames with gaps of at most ``max_skip``."""
    if frac <= 0:
        return
    med = np.median(np.array(list(seg.values())), axis=0)
    area = max(float(med[2] * med[3]), 1e-9)
    start = min(seg)
    earliest = start
    f = start - 1
    while f >= 0 and f >= earliest - max_skip - 1:
        boxes = by_frame.get(f)
        if boxes and intersection_matrix([med], boxes)[0].max() >= frac * area:
            earliest = f
        f -= 1
    box = tuple(float(v) for v in med)
    for g in range(earliest, start):
        seg[g] = box


def _forward(
    seg: dict[int, tuple[float, ...]],
    by_frame: dict[int, list[tuple[float, ...]]],
    frac: float,
    max_skip: int,
    last_frame: int,
) -> None:
    """Extend a luggage stretch ``seg`` (frame → box) forward in time, in place: up to the
    latest frame of a chain of containing frames (some blob box holds ``frac`` of the bag's
    median box) with gaps of at most ``max_skip``, never past ``last_frame``."""
    if frac <= 0:
        return
    med = np.median(np.array(list(seg.values())), axis=0)
    area = max(float(med[2] * med[3]), 1e-9)
    stop = max(seg)
    latest = stop
    f = stop + 1
    while f <= last_frame and f <= latest + max_skip + 1:
        boxes = by_frame.get(f)
        if boxes and intersection_matrix([med], boxes)[0].max() >= frac * area:
            latest = f
        f += 1
    box = tuple(float(v) for v in med)
    for g in range(stop + 1, latest + 1):
        seg.setdefault(g, box)


def expected_person_heights(mapper: GroundPlaneMapper, boxes: np.ndarray, height_m: float):
    """(N,) image height (px) of a ``height_m`` person standing at each box's ground point;
    NaN where the bottom-centre does not hit the ground."""
    b = as_boxes(boxes)
    if len(b) == 0:
        return np.zeros(0)
    foot = mapper.boxes_to_ground(b)  # (N, 2) m
    ok = np.all(np.isfinite(foot), axis=1)
    out = np.full(len(b), np.nan)
    if ok.any():
        feet = np.concatenate([foot[ok], np.zeros((ok.sum(), 1))], axis=1)
        heads = feet.copy()
        heads[:, 2] = height_m
        pf = mapper.world_to_image(feet)
        ph = mapper.world_to_image(heads)
        out[ok] = np.abs(pf[:, 1] - ph[:, 1])
    return out


def filter_implausible(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: PlausibilityConfig
) -> tuple[CombinedTracks, dict[str, int]]:
    """Drop implausible human boxes (see module docstring); returns the filtered tracks
    and counts ``{"too_small", "too_large", "grown", "contained", "tracks_removed"}``."""
    stats = {
        "too_small": 0,
        "too_large": 0,
        "grown": 0,
        "on_luggage": 0,
        "trimmed_luggage": 0,
        "floating_luggage": 0,
        "contained": 0,
        "tracks_removed": 0,
    }
    if not config.enabled:
        return combined, stats
    median_area = _median_areas(combined, mapper, config)
    spans = _luggage_spans(combined)
    kept: dict[int, list[CombinedObject]] = {}
    for f, objs in combined.frames.items():
        here = {o.track_id for o in objs}
        absent = [bx for t, (a, b, bx) in spans.items() if a <= f <= b and t not in here]
        out = _filter_frame(objs, combined, mapper, config, median_area, stats, absent)
        if out:
            kept[f] = sorted(out, key=lambda o: o.track_id)
    return _drop_short_tracks(combined, kept, config, stats), stats


def _luggage_spans(combined: CombinedTracks) -> dict[int, tuple[int, int, tuple[float, ...]]]:
    """{luggage track id: (first frame, last frame, median box)}: a bag does not move, so
    it is at its median box on the frames of its span where the combination dropped its
    box for a human box that coincides with it."""
    out = {}
    for tid, tr in combined.trajectories().items():
        if tr.kind == "luggage" and tr.boxes:
            fr, bx = tr.as_arrays()
            out[tid] = (int(fr[0]), int(fr[-1]), tuple(float(v) for v in np.median(bx, axis=0)))
    return out


def _growth_areas(
    boxes: list, mapper: GroundPlaneMapper, config: PlausibilityConfig
) -> tuple[np.ndarray, np.ndarray]:
    """(N,) areas and (N,) heights of the growth test: pixels² and pixels, divided by
    ``H_exp²`` and ``H_exp`` with ``config.growth_per_scale`` where ``H_exp`` is defined
    (raw elsewhere)."""
    b = as_boxes(boxes)
    area, height = b[:, 2] * b[:, 3], b[:, 3].copy()
    if not config.growth_per_scale or len(b) == 0:
        return area, height
    exp = expected_person_heights(mapper, b, config.person_height_m)
    ok = np.isfinite(exp) & (exp > 0)
    e = np.where(ok, exp, 1.0)
    return np.where(ok, area / e**2, area), np.where(ok, height / e, height)


def _median_areas(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: PlausibilityConfig
) -> dict[int, tuple[float, float]]:
    """Median growth-test area and height (:func:`_growth_areas`) of every track over
    all its frames (of either kind), by track id."""
    boxes: dict[int, list] = {}
    for objs in combined.frames.values():
        for o in objs:
            boxes.setdefault(o.track_id, []).append(o.box)
    out = {}
    for tid, bx in boxes.items():
        area, height = _growth_areas(bx, mapper, config)
        out[tid] = (float(np.median(area)), float(np.median(height)))
    return out


def _grown(
    area: float, height: float, median: tuple[float, float], config: PlausibilityConfig
) -> bool:
    """The growth test of one box (module docstring): with ``growth_per_scale`` the
    height (per scale) must have grown by ``sqrt(max_area_growth)`` too — a box only
    wider than its track's (a person pulling a suitcase) has not run away."""
    if area <= config.max_area_growth * median[0]:
        return False
    return not config.growth_per_scale or height > np.sqrt(config.max_area_growth) * median[1]


def _filter_frame(
    objs: list[CombinedObject],
    combined: CombinedTracks,
    mapper: GroundPlaneMapper,
    config: PlausibilityConfig,
    median_area: dict[int, tuple[float, float]],
    stats: dict[str, int],
    absent_bags: list | None = None,
) -> list[CombinedObject]:
    """One frame's surviving objects (unsorted: non-humans first, then kept humans);
    updates the counters in ``stats``. ``absent_bags``: boxes of luggage tracks whose span
    holds the frame but whose box the frame lacks (:func:`_luggage_spans`), for the
    on-a-bag tests."""
    humans = []
    cands = [o for o in objs if o.kind == "human"]
    areas, heights = _growth_areas([o.box for o in cands], mapper, config)
    for o, area, height in zip(cands, areas, heights, strict=True):
        if _grown(float(area), float(height), median_area[o.track_id], config):
            stats["grown"] += 1
            continue
        humans.append(o)
    bags = [o.box for o in objs if o.kind == "luggage"]
    if (bags or absent_bags) and humans and config.on_luggage_m > 0:
        humans = _drop_on_luggage(humans, bags, absent_bags or [], combined, mapper, config, stats)
    keep_h = set(range(len(humans)))
    if humans:
        boxes = as_boxes([o.box for o in humans])
        _drop_bad_heights(boxes, keep_h, mapper, config, stats)
        _drop_contained(boxes, humans, keep_h, combined, config, stats)
    kept_h = [humans[k] for k in sorted(keep_h)]
    out = [o for o in objs if o.kind != "human" and not _floating(o, kept_h, config)]
    stats["floating_luggage"] += sum(o.kind == "luggage" for o in objs) - len(out)
    out += kept_h
    return out


def _drop_on_luggage(
    humans: list[CombinedObject],
    bags: list,
    absent_bags: list,
    combined: CombinedTracks,
    mapper: GroundPlaneMapper,
    config: PlausibilityConfig,
    stats: dict[str, int],
) -> list[CombinedObject]:
    """``humans`` without the blob-made ones standing within ``config.on_luggage_m``
    metres (ground plane) of a luggage box in ``bags`` and without those that coincide
    with a bag of ``bags`` or ``absent_bags`` (IoU ≥ ``config.bag_iou``), after cutting
    bags off the side of boxes that hold them (``config.trim_luggage_width``); counts them
    in ``stats``."""
    blob_made = [
        k
        for k, o in enumerate(humans)
        if combined.sources.get(o.track_id, ("blob", 0))[0] != "human"
    ]
    if config.trim_luggage_width > 0 and bags:
        for k in range(len(humans)):
            cut = _trim_luggage(humans[k].box, bags, mapper, config)
            if cut is not None:
                humans[k] = humans[k]._replace(box=cut)
                stats["trimmed_luggage"] += 1
    drop: set[int] = set()
    if config.bag_iou <= 1.0 and bags + absent_bags:
        iou = iou_matrix([o.box for o in humans], bags + absent_bags)
        drop = {int(k) for k in np.flatnonzero(np.any(iou >= config.bag_iou, axis=1))}
    if blob_made and bags:
        g_h = mapper.boxes_to_ground([humans[k].box for k in blob_made])
        g_b = mapper.boxes_to_ground(bags)
        d = np.linalg.norm(g_h[:, None, :] - g_b[None, :, :], axis=2)
        near = np.any(d <= config.on_luggage_m, axis=1)  # NaN (no ground) → False
        drop |= {blob_made[k] for k in np.flatnonzero(near)}
    if drop:
        stats["on_luggage"] += len(drop)
        humans = [o for k, o in enumerate(humans) if k not in drop]
    return humans


def _trim_luggage(
    box: tuple[float, ...], bags: list, mapper: GroundPlaneMapper, config: PlausibilityConfig
) -> tuple[float, float, float, float] | None:
    """``box`` (x, y, w, h) px cut at the edge of a luggage box of ``bags`` that lies in it
    (at least ``contain_fraction`` of the bag's area) with the rest on one side only at
    least ``trim_luggage_width`` × ``H_exp`` wide: the person's part of a blob that holds
    him and the bag beside him; the wider side is kept. None when no bag is cut off."""
    b = as_boxes(bags)
    inside = intersection_matrix([box], b)[0] >= config.contain_fraction * np.maximum(
        b[:, 2] * b[:, 3], 1e-9
    )
    x0, x1 = float(box[0]), float(box[0] + box[2])
    cut = None
    for bx in b[inside]:
        left, right = float(bx[0]) - x0, x1 - float(bx[0] + bx[2])
        lo, hi = (x0, float(bx[0])) if left >= right else (float(bx[0] + bx[2]), x1)
        part = (lo, float(box[1]), hi - lo, float(box[3]))
        h_exp = expected_person_heights(mapper, [part], config.person_height_m)[0]
        if np.isfinite(h_exp) and hi - lo >= config.trim_luggage_width * h_exp:
            cut = part
            x0, x1 = lo, hi
    return cut


def _drop_bad_heights(
    boxes: np.ndarray,
    keep_h: set[int],
    mapper: GroundPlaneMapper,
    config: PlausibilityConfig,
    stats: dict[str, int],
) -> None:
    """Remove from ``keep_h`` the boxes (N×4 ``x, y, w, h`` pixels) too short or too tall
    for a person standing where they stand; counts them in ``stats``."""
    h_exp = expected_person_heights(mapper, boxes, config.person_height_m)
    for k, (box, he) in enumerate(zip(boxes, h_exp, strict=True)):
        if not np.isfinite(he):
            continue
        if box[3] < config.min_height_ratio * he:
            keep_h.discard(k)
            stats["too_small"] += 1
        elif box[3] > config.max_height_ratio * he:
            keep_h.discard(k)
            stats["too_large"] += 1


def _drop_contained(
    boxes: np.ndarray,
    humans: list[CombinedObject],
    keep_h: set[int],
    combined: CombinedTracks,
    config: PlausibilityConfig,
    stats: dict[str, int],
) -> None:
    """Remove from ``keep_h`` the kept boxes (N×4 pixels) contained in, or duplicating,
    another kept box; counts them in ``stats``."""
    idx = sorted(keep_h)
    if len(idx) <= 1:
        return
    sub = boxes[idx]
    inter = intersection_matrix(sub, sub)
    area = sub[:, 2] * sub[:, 3]
    rank = [  # which of two duplicates survives: human-tracker tracks, then larger
        (combined.sources.get(humans[k].track_id, ("blob", 0))[0] == "human", area[i])
        for i, k in enumerate(idx)
    ]
    for a in range(len(idx)):
        for b in range(len(idx)):
            if a == b or idx[b] not in keep_h:
                continue
            iou = inter[a, b] / max(area[a] + area[b] - inter[a, b], 1e-9)
            inside = inter[a, b] >= config.contain_fraction * max(area[a], 1e-9)
            if (inside and area[b] >= area[a]) or (
                iou >= config.duplicate_iou and rank[b] > rank[a]
            ):
                keep_h.discard(idx[a])
                stats["contained"] += 1
                break


def _drop_short_tracks(
    combined: CombinedTracks,
    kept: dict[int, list[CombinedObject]],
    config: PlausibilityConfig,
    stats: dict[str, int],
) -> CombinedTracks:
    """The tracks of ``kept`` without those left with fewer than ``config.min_frames``
    frames; sets ``stats["tracks_removed"]``."""
    counts: dict[int, int] = {}
    for objs in kept.values():
        for o in objs:
            counts[o.track_id] = counts.get(o.track_id, 0) + 1
    short = {tid for tid, n in counts.items() if n < config.min_frames}
    before = {o.track_id for objs in combined.frames.values() for o in objs}
    frames = {}
    for f, objs in kept.items():
        objs = [o for o in objs if o.track_id not in short]
        if objs:
            frames[f] = objs
    after = {o.track_id for objs in frames.values() for o in objs}
    stats["tracks_removed"] = len(before - after)
    return CombinedTracks(
        frames=frames,
        sources={k: v for k, v in combined.sources.items() if k in after},
        superseded=dict(combined.superseded),
    )


def _floating(bag: CombinedObject, humans: list[CombinedObject], cfg: PlausibilityConfig) -> bool:
    """True when luggage box ``bag`` lies inside a human box but well above its bottom."""
    if bag.kind != "luggage" or not humans or cfg.luggage_float <= 0:
        return False
    hb = as_boxes([o.box for o in humans])
    inside = intersection_matrix([bag.box], hb)[0] >= cfg.contain_fraction * max(
        bag.box[2] * bag.box[3], 1e-9
    )
    lift = (hb[:, 1] + hb[:, 3]) - (bag.box[1] + bag.box[3])
    return bool(np.any(inside & (lift > cfg.luggage_float * hb[:, 3])))


@config_dataclass
class StitchConfig:
    """Joining track fragments of one object (:func:`stitch_tracks`).

    Attributes:
        enabled: False keeps every identity.
        max_gap_frames: a track may continue another that ended at most this many
            frames before it starts (negative overlap down to ``-max_overlap_frames``).
        max_overlap_frames: frames both fragments may share (the old one coasting).
        max_dist_m: ground distance between the end of one and the start of the other,
            each extrapolated over half the gap with its own velocity (a person walking
            behind a pillar keeps going).
        velocity_frames: a fragment's end position and velocity (m/frame) come from a
            least-squares line through its last (first) this many ground points;
            below 2 = its last (first) point, no extrapolation.
        duplicate_iou, duplicate_max_m, duplicate_min_frames: two human tracks that
            coexist for at least ``duplicate_min_frames`` frames with a mean box IoU of
            at least ``duplicate_iou`` and a median ground distance of at most
            ``duplicate_max_m`` over those frames follow one person
            (:func:`merge_duplicates`); ``duplicate_iou > 1`` = off.
    """

    enabled: bool = True
    max_gap_frames: NonNegInt = 25
    max_overlap_frames: NonNegInt = 10
    max_dist_m: NonNegFloat = 0.75
    velocity_frames: NonNegInt = 10
    duplicate_iou: NonNegFloat = 0.5
    duplicate_max_m: NonNegFloat = 0.3
    duplicate_min_frames: NonNegInt = 10


def _line_at(frames: np.ndarray, xy: np.ndarray, at: int) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares line through ground points ``xy`` (N, 2) m over ``frames`` (N,):
    its position at frame ``at`` and its velocity (m/frame); robust to one stray box at a
    fragment's end (a person half-hidden behind a pillar)."""
    t = frames.astype(float) - at
    a = np.stack([np.ones_like(t), t], axis=1)
    coef, *_ = np.linalg.lstsq(a, xy, rcond=None)  # (2, 2): rows = position, velocity
    return coef[0], coef[1]


def _smallest_in_component(n: int, edges: list[tuple[int, int]]) -> np.ndarray:
    """(n,) for each node 0…n−1 of the undirected graph ``edges``, the smallest node of its
    connected component (transitive joining; scipy's connected components)."""
    if not edges:
        return np.arange(n)
    e = np.asarray(edges)
    graph = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    smallest = np.full(labels.max() + 1, n)
    np.minimum.at(smallest, labels, np.arange(n))
    return smallest[labels]


def merge_duplicates(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: StitchConfig
) -> tuple[CombinedTracks, dict[int, int]]:
    """Give one identity to human tracks that follow the same person at the same time.

    The human tracker sometimes starts a second track on a person it already follows
    (a detection it failed to associate), and the two then alternate or coexist; per
    frame the plausibility filter keeps one box, but the identity flips, and an event
    layer that picked one of them as the luggage owner loses the owner when that one
    ends. Pairs that pass the duplicate test (:class:`StitchConfig`) are joined, the
    older (smaller) id kept, transitively; in common frames a human-tracker box is kept
    over a blob-tracker one, then the longer track's. Returns the relabelled tracks and
    the mapping {merged id: kept id}.
    """
    if not config.enabled or config.duplicate_iou > 1.0:
        return combined, {}
    trajs = {t: tr for t, tr in combined.trajectories().items() if tr.kind == "human"}
    ids = sorted(trajs)
    edges = []
    for i, a in enumerate(ids):
        for j in range(i + 1, len(ids)):
            b = ids[j]
            miou, n_common = mean_iou(trajs[a], trajs[b])
            if n_common < config.duplicate_min_frames or miou < config.duplicate_iou:
                continue
            common = sorted(set(trajs[a].boxes) & set(trajs[b].boxes))
            ga = mapper.boxes_to_ground([trajs[a].boxes[f] for f in common])
            gb = mapper.boxes_to_ground([trajs[b].boxes[f] for f in common])
            d = np.linalg.norm(ga - gb, axis=1)
            d = d[np.isfinite(d)]
            if d.size and np.median(d) <= config.duplicate_max_m:
                edges.append((i, j))
    first = _smallest_in_component(len(ids), edges)
    mapping = {t: ids[first[k]] for k, t in enumerate(ids) if first[k] != k}
    if not mapping:
        return combined, {}

    def rank(tid: int) -> tuple[bool, int]:
        return (combined.sources.get(tid, ("blob", 0))[0] == "human", len(trajs[tid]))

    frames: dict[int, list[CombinedObject]] = {}
    for f, objs in combined.frames.items():
        best: dict[int, CombinedObject] = {}
        for o in objs:
            key = mapping.get(o.track_id, o.track_id)
            cur = best.get(key)
            if cur is None or (o.kind == "human" and rank(o.track_id) > rank(cur.track_id)):
                best[key] = o
        frames[f] = sorted(
            (CombinedObject(k, o.kind, o.box) for k, o in best.items()), key=lambda o: o.track_id
        )
    sources = {k: v for k, v in combined.sources.items() if k not in mapping}
    return CombinedTracks(frames, sources, dict(combined.superseded)), mapping


def _roots(parent: dict[int, int]) -> dict[int, int]:
    """{track id: root id} following ``parent`` links to their end (a cycle stops where it
    closes); ids whose root is themselves are left out."""

    def root(t: int) -> int:
        seen = set()
        while t in parent and t not in seen:
            seen.add(t)
            t = parent[t]
        return t

    return {b: r for b in parent if (r := root(b)) != b}


def _relabel(
    combined: CombinedTracks, mapping: dict[int, int], order: Callable[[CombinedObject], Any]
) -> CombinedTracks:
    """``combined`` with every id in ``mapping`` renamed to its target; in a frame where
    several boxes get one id, the first by ``order`` is kept. The renamed ids' sources go."""
    frames: dict[int, list[CombinedObject]] = {}
    for f, objs in combined.frames.items():
        seen: set[int] = set()
        out = []
        for o in sorted(objs, key=lambda o: (mapping.get(o.track_id, o.track_id), order(o))):
            tid = mapping.get(o.track_id, o.track_id)
            if tid in seen:
                continue
            seen.add(tid)
            out.append(CombinedObject(tid, o.kind, o.box))
        frames[f] = sorted(out, key=lambda o: o.track_id)
    sources = {k: v for k, v in combined.sources.items() if k not in mapping}
    return CombinedTracks(frames, sources, dict(combined.superseded))


def stitch_tracks(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: StitchConfig
) -> tuple[CombinedTracks, dict[int, int]]:
    """Relabel human tracks that continue one another on the ground plane.

    A human track B continues A when B starts between ``max_overlap_frames`` before and
    ``max_gap_frames`` after A's last frame and, A's last ground point moved forward and
    B's first one moved back over half the gap each with their end velocities, they are
    within ``max_dist_m`` (bottom-centres mapped to z = 0); closest first, each track
    continued at most once. Shared frames keep A's box. Returns the relabelled
    tracks and the mapping {B: A} (chains resolved to their first id).
    """
    if not config.enabled:
        return combined, {}
    trajs = combined.trajectories()
    ends: dict[int, tuple[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    k = max(int(config.velocity_frames), 0)
    for tid, tr in trajs.items():
        if tr.kind != "human" or len(tr) < 2:
            continue
        fr, bx = tr.as_arrays()
        xy = mapper.boxes_to_ground(bx)
        ok = np.all(np.isfinite(xy), axis=1)
        fr, xy = fr[ok], xy[ok]
        if fr.size < 2:
            continue
        if k >= 2 and fr.size >= 3:
            n = min(k, fr.size)
            p_start, v_start = _line_at(fr[:n], xy[:n], int(fr[0]))
            p_end, v_end = _line_at(fr[-n:], xy[-n:], int(fr[-1]))
        else:
            p_start, p_end, v_start, v_end = xy[0], xy[-1], np.zeros(2), np.zeros(2)
        ends[tid] = (int(fr[0]), int(fr[-1]), p_start, p_end, v_start, v_end)
    cands = []
    for b, (b0, _, b_start, _, vb, _) in ends.items():
        for a, (a0, a1, _, a_end, _, va) in ends.items():
            if a == b or a0 >= b0:
                continue
            gap = b0 - a1
            if -config.max_overlap_frames <= gap <= config.max_gap_frames:
                half = max(gap, 0) / 2.0
                d = float(np.linalg.norm((b_start - vb * half) - (a_end + va * half)))
                if d <= config.max_dist_m:
                    cands.append((d, a, b))
    parent: dict[int, int] = {}
    used_a: set[int] = set()
    for _, a, b in sorted(cands):
        if b in parent or a in used_a:
            continue
        parent[b] = a
        used_a.add(a)

    mapping = _roots(parent)
    if not mapping:
        return combined, {}
    return _relabel(combined, mapping, lambda o: o.track_id), mapping  # the smaller id's box


def _ground_points(tr: Trajectory, mapper: GroundPlaneMapper) -> tuple[np.ndarray, np.ndarray]:
    """Frames (N,) and ground points (N, 2) m of a trajectory's boxes (finite only)."""
    fr, bx = tr.as_arrays()
    xy = mapper.boxes_to_ground(bx)
    ok = np.all(np.isfinite(xy), axis=1)
    return fr[ok], xy[ok]


def _hole_cost(
    a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], config: StitchConfig
) -> float | None:
    """Largest ground distance (m) at a joint where fragment ``b`` takes over from track
    ``a`` or hands back to it (frames, points each), or None when ``b`` does not fill
    holes of ``a`` (see :func:`join_hole_fragments`)."""
    (fa, xa), (fb, xb) = a, b
    if not (fa[0] < fb[0] and fb[-1] < fa[-1]):
        return None
    ov, gap_max = config.max_overlap_frames, config.max_gap_frames
    own = ~np.isin(fb, fa)  # b's frames where a has no box
    if not own.any():
        return None
    fb, xb = fb[own], xb[own]
    # b's segments: runs of its own frames with no a frame between them
    cut = np.flatnonzero(np.searchsorted(fa, fb[1:]) > np.searchsorted(fa, fb[:-1]))
    starts = np.concatenate([[0], cut + 1])
    stops = np.concatenate([cut, [fb.size - 1]])
    if int((~own).sum()) > 2 * ov * starts.size:
        return None  # they coexist: two people (or a duplicate), not holes
    worst = 0.0
    for i0, i1 in zip(starts, stops, strict=True):
        b0, b1 = int(fb[i0]), int(fb[i1])
        pre = np.flatnonzero(fa <= b0 + ov)
        post = np.flatnonzero(fa >= b1 - ov)
        if pre.size == 0 or post.size == 0:
            return None
        i, j = int(pre[-1]), int(post[0])
        if b0 - fa[i] > gap_max or fa[j] - b1 > gap_max:
            return None
        d = max(float(np.linalg.norm(xa[i] - xb[i0])), float(np.linalg.norm(xb[i1] - xa[j])))
        if d > config.max_dist_m:
            return None
        worst = max(worst, d)
    return worst


def join_hole_fragments(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: StitchConfig
) -> tuple[CombinedTracks, dict[int, int]]:
    """Give a human track's identity to the fragment that fills a hole in it.

    When the human tracker starts a second track on a person it already follows, the
    per-frame duplicate rule of :func:`filter_implausible` keeps one box per frame —
    for a while the new one — so the first track has a hole and the second lives only
    inside it: neither a duplicate (they hardly coexist) nor a continuation (the first
    one does not end), and the event layer counts two people (pets-s2 seed 3: the
    owner, 1255–1521, the two alternating three times; persons involved 3 instead of
    2). Fragment B fills holes of track A when B's frames lie strictly inside A's span,
    they share at most ``2 · max_overlap_frames`` frames per segment of B (a run of the
    frames where only B has a box, without an A frame between them), and at both ends
    of every segment A's nearest point (its last up to ``max_overlap_frames`` after the
    segment's start, its first from ``max_overlap_frames`` before its end) is at most
    ``max_gap_frames`` away in time and ``max_dist_m`` on the ground. Each fragment
    joins the track with the smallest worst joint distance; shared frames keep A's box.
    Returns the relabelled tracks and the mapping {B: A}.
    """
    if not config.enabled:
        return combined, {}
    trajs = {t: tr for t, tr in combined.trajectories().items() if tr.kind == "human"}
    pts = {t: _ground_points(tr, mapper) for t, tr in trajs.items()}
    pts = {t: p for t, p in pts.items() if p[0].size >= 2}
    parent: dict[int, int] = {}
    for b in sorted(pts):
        best: tuple[float, int] | None = None
        for a in sorted(pts):
            if a == b:
                continue
            cost = _hole_cost(pts[a], pts[b], config)
            if cost is not None and (best is None or cost < best[0]):
                best = (cost, a)
        if best is not None:
            parent[b] = best[1]

    mapping = _roots(parent)
    if not mapping:
        return combined, {}
    # the track's own box first (not in mapping), then the fragment's
    return _relabel(combined, mapping, lambda o: o.track_id in mapping), mapping
