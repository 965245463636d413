"""Combination of the blob tracker and the human tracker (paper §2.3).

"If one trajectory from the human tracker largely overlaps one trajectory
from the blob tracker, the first trajectory supersedes the second one"; the
blob tracker adds the objects the human tracker misses (luggage, and people
the detector does not fire on).

Before the combination, :func:`split_identity_switches` cuts the human tracks that
jump from one person to another: a human track that follows one blob track (the
blob tracker's own identities, before the luggage classification cuts static spells
out of them) for a while and then another, while both blob tracks live on either side
of the change — the person it followed goes on, the one it follows next was there
before (the colour tracker slides onto a companion who comes close) — is cut at the
change, and each piece is combined on its own.

Rules implemented by :func:`combine_trajectories` (offline, over whole
trajectories, because "largely overlaps" is a property of trajectories):

1. *Supersede.* Blob trajectory ``b`` is superseded by the human trajectory
   ``h`` with the highest mean IoU over their common frames, if that mean IoU
   is at least ``supersede_iou`` and they share at least ``min_common_frames``
   frames. A non-luggage blob trajectory without such a partner is superseded by
   the human trajectory it lies inside: the one with the highest mean fraction of
   the blob box inside the human box, if at least ``part_fraction`` — a piece of
   one person (legs split from a torso of floor-like colour) never reaches the IoU
   of a whole silhouette, and its frames the human box does not cover (before the
   detector confirmed the person; the person's box shorter for a moment) would
   otherwise stay a second, sparse "person" (pets-s2 seed 1: the companion's legs,
   counted as a third person involved). The frames of ``b`` not covered by ``h``
   fill the gaps of ``h`` under the human identity (``fill_gaps``).
2. *Merged groups.* A remaining non-luggage blob box is dropped in a frame
   where it contains a human box (``Area(∩) / Area(human) ≥ contain_fraction``):
   the human tracker has separated the people of that merged blob.
3. *Luggage and missed people.* Other blob boxes are output with kind
   ``"luggage"`` if the blob track is luggage, else ``"human"`` (mobile, or
   static but too young to call). A luggage box that coincides with a human
   box (IoU ≥ ``supersede_iou``) is dropped. Blob-only tracks left with fewer
   than ``min_blob_frames`` frames are dropped as noise.

Output identities are renumbered 1, 2, … in order of first appearance
(human tracks first on ties); :attr:`CombinedTracks.sources` maps them back.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np

from pipeline.config_model import NonNegFloat, NonNegInt, config_dataclass
from pipeline.video.boxes import (
    Box,
    as_boxes,
    box_area,
    intersection_matrix,
    iou_matrix,
    paired_iou,
)
from pipeline.video.trajectory import Trajectory

__all__ = [
    "CombineConfig",
    "CombinedObject",
    "CombinedTracks",
    "combine_trajectories",
    "join_through_blobs",
    "mean_inside",
    "mean_iou",
    "split_identity_switches",
]

CombinedKind = Literal["human", "luggage"]


class CombinedObject(NamedTuple):
    """One output object in one frame: ``(track_id, kind, box)``, box (x, y, w, h) px."""

    track_id: int
    kind: CombinedKind
    box: Box


@config_dataclass
class CombineConfig:
    """Thresholds of :func:`combine_trajectories`.

    Attributes:
        supersede_iou: mean IoU over common frames for a human trajectory to
            supersede a blob trajectory.
        min_common_frames: minimum number of common frames for superseding.
        part_fraction: mean fraction of a blob box inside a human box (over their
            common frames) for the blob track to be superseded as a part of that
            person (> 1 = off).
        contain_fraction: fraction of a human box inside a blob box for the
            blob box to be explained by the human tracker in that frame.
        fill_gaps: give a superseded blob's extra frames to the human track.
        min_blob_frames: blob-only tracks with fewer output frames are dropped (noise).
        switch_min_frames: :func:`split_identity_switches` — a human track is cut where
            the blob track it follows changes, if it followed each of the two for at
            least this many frames and each of the two blob tracks lives at least this
            long on the other side of the change (0 = off). 25 frames = 1 s at 25
            frames/s: a colour model caught by a passer-by for less is not told from a
            merge.
        switch_iou: :func:`split_identity_switches` — the blob track a human box follows
            in a frame is the non-luggage blob box of highest IoU with it, if at least this.
        join_blobs: join human tracks that never coexist but claim one person-sized blob
            track (:func:`join_through_blobs`).
        switch_overlap: :func:`split_identity_switches` — the two blob tracks must have
            overlapped less than this before the change (mean intersection over the
            smaller box): two blob tracks of one person (torso and legs, overlapping
            about half) do not make a switch.
        switch_bag_iou: :func:`split_identity_switches` — a frame of blob track ``a``
            after the change whose box has at least this IoU with a luggage track's box
            of the same frame is the bag, not ``a`` living on as a person (> 1 = off).
            A person's blob that spanned him and his bag stays on the bag as he walks
            off (the blob tracker keeps the larger part), and his human track, which
            stays on him, passes to the blob of his upper body: without this the ghost's
            first frames on the bag, before the luggage classification's static spell
            begins, counted as a person and the owner's track was cut there (pets-s7
            held-out seed 9: the ghost's box had IoU 0.65–0.97 with the bag's on 39 of
            its 42 frames; the cut-off owner was then dropped as implausible 1 s before
            he crossed 2 m, and the warning came 25 frames early). 0.5 is the
            plausibility filter's ``bag_iou`` (a human box that coincides with a bag is
            the bag).
    """

    supersede_iou: NonNegFloat = 0.5
    min_common_frames: NonNegInt = 5
    part_fraction: NonNegFloat = 0.8
    contain_fraction: NonNegFloat = 0.8
    fill_gaps: bool = True
    min_blob_frames: NonNegInt = 5
    switch_min_frames: NonNegInt = 25
    switch_iou: NonNegFloat = 0.3
    switch_overlap: NonNegFloat = 0.3
    switch_bag_iou: NonNegFloat = 0.5
    join_blobs: bool = True


@dataclass
class CombinedTracks:
    """Result of the combination.

    Attributes:
        frames: frame index → objects in that frame (sorted by track id).
        sources: combined track id → ("human" | "blob", original track id).
        superseded: blob track id → human track id that superseded it.
    """

    frames: dict[int, list[CombinedObject]] = field(default_factory=dict)
    sources: dict[int, tuple[str, int]] = field(default_factory=dict)
    superseded: dict[int, int] = field(default_factory=dict)

    def trajectories(self) -> dict[int, Trajectory]:
        """Per-track view of :attr:`frames` (kind = the track's last kind)."""
        out: dict[int, Trajectory] = {}
        for f in sorted(self.frames):
            for obj in self.frames[f]:
                traj = out.setdefault(obj.track_id, Trajectory(obj.track_id))
                traj.add(f, obj.box)
                traj.kind = obj.kind
        return out


def mean_iou(a: Trajectory, b: Trajectory) -> tuple[float, int]:
    """Mean IoU of two trajectories over their common frames, and the number of those frames
    (0.0, 0 when they never coexist)."""
    common = sorted(set(a.boxes) & set(b.boxes))
    if not common:
        return 0.0, 0
    ba = np.array([a.boxes[f] for f in common])
    bb = np.array([b.boxes[f] for f in common])
    return float(np.mean(paired_iou(ba, bb))), len(common)


def mean_inside(part: Trajectory, whole: Trajectory) -> tuple[float, int]:
    """Mean fraction of ``part``'s box area inside ``whole``'s box over their common
    frames, and the number of those frames (0.0, 0 when they never coexist)."""
    common = sorted(set(part.boxes) & set(whole.boxes))
    if not common:
        return 0.0, 0
    bp = np.array([part.boxes[f] for f in common], dtype=float)
    bw = np.array([whole.boxes[f] for f in common], dtype=float)
    x0 = np.maximum(bp[:, 0], bw[:, 0])
    y0 = np.maximum(bp[:, 1], bw[:, 1])
    x1 = np.minimum(bp[:, 0] + bp[:, 2], bw[:, 0] + bw[:, 2])
    y1 = np.minimum(bp[:, 1] + bp[:, 3], bw[:, 1] + bw[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    return float(np.mean(inter / np.maximum(bp[:, 2] * bp[:, 3], 1e-9))), len(common)


def _followed_runs(
    htraj: Trajectory, blob: Mapping[int, Trajectory], min_iou: float
) -> list[tuple[int | None, int, int, int]]:
    """Runs ``(blob id | None, first frame, last frame, frames)`` of the blob track each
    box of ``htraj`` follows (highest IoU among the non-luggage blob boxes of its frame,
    at least ``min_iou``; None: none), in frame order."""
    by_frame: dict[int, list[tuple[int, Box]]] = {}
    for bid, btraj in blob.items():
        if btraj.kind == "luggage":
            continue
        for f, box in btraj.boxes.items():
            by_frame.setdefault(f, []).append((bid, box))
    runs: list[tuple[int | None, int, int, int]] = []
    for f in htraj.frames:
        cands = by_frame.get(f, [])
        label: int | None = None
        if cands:
            ious = iou_matrix([htraj.boxes[f]], [b for _, b in cands])[0]
            k = int(np.argmax(ious))
            if ious[k] >= min_iou:
                label = cands[k][0]
        if runs and runs[-1][0] == label:
            lab, f0, _, n = runs[-1]
            runs[-1] = (lab, f0, f, n + 1)
        else:
            runs.append((label, f, f, 1))
    return runs


def split_identity_switches(
    human: Mapping[int, Trajectory],
    blob: Mapping[int, Trajectory],
    cfg: CombineConfig,
    people: Mapping[int, Trajectory] | None = None,
) -> tuple[dict[int, Trajectory], dict[int, list[int]]]:
    """Identity switches (module docstring): cut human tracks where the blob track they
    follow (``blob``: the blob tracker's own tracks) changes from ``a`` to ``b`` — each
    followed for ≥ ``switch_min_frames`` frames (runs shorter than that, or following
    no blob, are ignored) — if

    * ``a`` lives on for ≥ ``switch_min_frames`` frames after the cut as a person:
      frames of ``people[a]`` (the blob tracks after the luggage classification, whose
      static bag-like spells are no longer ``a``) not labelled luggage and not
      coinciding with a luggage track's box (``switch_bag_iou``); ``blob[a]`` without
      ``people``;
    * ``b`` began ≥ ``switch_min_frames`` frames before the cut;
    * ``a`` and ``b`` were two objects before the cut: the mean over their common frames
      before it of the intersection of their boxes over the smaller box is below
      ``switch_overlap`` (not one person followed twice, e.g. as legs and torso).

    A blob track that goes on as a ghost on a bag, or two blob tracks of one person,
    then do not cut a human track that stays on its person while the blob tracker's
    identities swap. The later pieces get new ids above every human id, in order.

    Returns:
        The human trajectories (cut ones replaced by their pieces) and, per cut track
        id, the ids of its later pieces.
    """
    n_min = cfg.switch_min_frames
    out = dict(human)
    if n_min <= 0 or not human:
        return out, {}
    next_id = max(human) + 1
    cuts: dict[int, list[int]] = {}
    for hid in sorted(human):
        htraj = human[hid]
        runs = [r for r in _followed_runs(htraj, blob, cfg.switch_iou) if r[0] is not None]
        runs = [r for r in runs if r[3] >= n_min]
        at: list[int] = []
        for (a, _, _, _), (b, f_b, _, _) in itertools.pairwise(runs):
            if a is None or b is None or a == b:
                continue
            if _is_switch(blob, people, a, b, f_b, n_min, cfg.switch_overlap, cfg.switch_bag_iou):
                at.append(f_b)
        if not at:
            continue
        edges = [*at, max(htraj.frames) + 1]
        out[hid] = Trajectory(hid, {f: x for f, x in htraj.boxes.items() if f < at[0]}, htraj.kind)
        cuts[hid] = []
        for lo, hi in itertools.pairwise(edges):
            boxes = {f: x for f, x in htraj.boxes.items() if lo <= f < hi}
            out[next_id] = Trajectory(next_id, boxes, htraj.kind)
            cuts[hid].append(next_id)
            next_id += 1
    return out, cuts


def _is_switch(
    blob: Mapping[int, Trajectory],
    people: Mapping[int, Trajectory] | None,
    a: int,
    b: int,
    at: int,
    n_min: int,
    max_overlap: float,
    bag_iou: float = 2.0,
) -> bool:
    """The conditions of :func:`split_identity_switches` for a change from blob track
    ``a`` to ``b`` at frame ``at`` (``bag_iou``: :attr:`CombineConfig.switch_bag_iou`)."""
    if people is not None:
        pa = people.get(a)
        a_after = (
            0 if pa is None or pa.kind == "luggage" else _person_frames(pa, people, at, bag_iou)
        )
    else:
        a_after = sum(f >= at for f in blob[a].boxes)
    b_before = sum(f < at for f in blob[b].boxes)
    if a_after < n_min or b_before < n_min:
        return False
    common = sorted(f for f in blob[a].boxes if f < at and f in blob[b].boxes)
    if not common:
        return True
    ba = as_boxes([blob[a].boxes[f] for f in common])
    bb = as_boxes([blob[b].boxes[f] for f in common])
    inter = _paired_inter(ba, bb)
    smaller = np.maximum(np.minimum(box_area(ba), box_area(bb)), 1e-9)
    return float(np.mean(inter / smaller)) < max_overlap


def _person_frames(
    track: Trajectory, people: Mapping[int, Trajectory], at: int, bag_iou: float
) -> int:
    """Frames ≥ ``at`` of ``track`` whose box does not coincide with a luggage track's
    box of ``people`` in that frame (IoU < ``bag_iou``)."""
    if bag_iou > 1.0:
        return sum(f >= at for f in track.boxes)
    bags = [t for t in people.values() if t.kind == "luggage"]
    n = 0
    for f, box in track.boxes.items():
        if f < at:
            continue
        here = [t.boxes[f] for t in bags if f in t.boxes]
        if not here or float(iou_matrix([box], here).max()) < bag_iou:
            n += 1
    return n


def _paired_inter(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) intersection areas of row k of ``a`` with row k of ``b`` ((N, 4) boxes)."""
    w = np.minimum(a[:, 0] + a[:, 2], b[:, 0] + b[:, 2]) - np.maximum(a[:, 0], b[:, 0])
    h = np.minimum(a[:, 1] + a[:, 3], b[:, 1] + b[:, 3]) - np.maximum(a[:, 1], b[:, 1])
    return np.clip(w, 0, None) * np.clip(h, 0, None)


def join_through_blobs(
    human: Mapping[int, Trajectory],
    blob: Mapping[int, Trajectory],
    cfg: CombineConfig,
    person_blobs: set[int],
) -> tuple[dict[int, Trajectory], dict[int, list[int]]]:
    """Join human tracks that one person-sized blob track links: a blob track (id in
    ``person_blobs``, not luggage) that two human tracks claim — one supersedes it by
    IoU (rule 1), or it lies inside one as a part (``part_fraction``) — while those two
    never coexist, is one person seen by the detector twice, the blob tracker following
    them in between (pets-seated held-out seed 3: the owner's detections end when he
    sits down, the blob of his torso follows him seated, the detector finds him again
    when he stands up and takes his bag — two identities, a false theft). The later
    track's boxes go to the earlier one (``join_blobs`` off: nothing joined).

    Returns:
        The human trajectories (joined ones merged into the earliest) and, per kept
        id, the ids joined into it.
    """
    out = {hid: Trajectory(hid, dict(t.boxes), t.kind) for hid, t in human.items()}
    joins: dict[int, list[int]] = {}
    if not cfg.join_blobs or len(human) < 2:
        return out, joins
    for bid in sorted(person_blobs):
        btraj = blob.get(bid)
        if btraj is None or btraj.kind == "luggage":
            continue
        claims = []
        for hid, htraj in out.items():
            miou, n = mean_iou(btraj, htraj)
            inside, n_in = mean_inside(btraj, htraj)
            ok_iou = n >= cfg.min_common_frames and miou >= cfg.supersede_iou
            ok_part = n_in >= cfg.min_common_frames and inside >= cfg.part_fraction
            if ok_iou or ok_part:
                claims.append(hid)
        claims.sort(key=lambda h: (min(out[h].boxes), h))
        for later in claims[1:]:
            first = claims[0]
            if (
                later not in out
                or first not in out
                or set(out[first].boxes) & set(out[later].boxes)
            ):
                continue
            out[first].boxes.update(out.pop(later).boxes)
            out[first].boxes = dict(sorted(out[first].boxes.items()))
            joins.setdefault(first, []).append(later)
    return out, joins


def _superseded(
    human: Mapping[int, Trajectory], blob: Mapping[int, Trajectory], cfg: CombineConfig
) -> dict[int, int]:
    """Step 1: blob track id → id of the human track that supersedes it (best mean IoU
    over enough common frames; else, for a non-luggage blob, the human track it lies
    inside), for the blob tracks that have one."""
    superseded: dict[int, int] = {}
    for bid, btraj in blob.items():
        best, best_iou = None, -1.0
        for hid, htraj in human.items():
            miou, n = mean_iou(btraj, htraj)
            if n >= cfg.min_common_frames and miou >= cfg.supersede_iou and miou > best_iou:
                best, best_iou = hid, miou
        if best is None and btraj.kind != "luggage":
            best_in = -1.0
            for hid, htraj in human.items():
                inside, n = mean_inside(btraj, htraj)
                ok = n >= cfg.min_common_frames and inside >= cfg.part_fraction
                if ok and inside > best_in:
                    best, best_in = hid, inside
        if best is not None:
            superseded[bid] = best
    return superseded


def _remaining_blobs(
    blob: Mapping[int, Trajectory],
    superseded: Mapping[int, int],
    per_frame_humans: Mapping[int, list[Box]],
    cfg: CombineConfig,
) -> dict[int, dict[int, Box]]:
    """Steps 2 and 3: the boxes (frame → box, pixels) of the non-superseded blob tracks,
    without frames where a human box duplicates (luggage) or contains (others) them;
    tracks left with fewer than ``cfg.min_blob_frames`` frames are dropped."""
    kept_blob: dict[int, dict[int, Box]] = {}
    for bid, btraj in blob.items():
        if bid in superseded:
            continue
        luggage = btraj.kind == "luggage"
        boxes: dict[int, Box] = {}
        for f, box in btraj.boxes.items():
            hs = per_frame_humans.get(f)
            if hs:
                if luggage:
                    if iou_matrix([box], hs).max() >= cfg.supersede_iou:
                        continue
                else:
                    inter = intersection_matrix(hs, [box])[:, 0]
                    areas = np.array([max(h[2] * h[3], 1e-9) for h in hs])
                    if np.any(inter / areas >= cfg.contain_fraction):
                        continue
            boxes[f] = box
        if len(boxes) >= max(cfg.min_blob_frames, 1):
            kept_blob[bid] = boxes
    return kept_blob


def combine_trajectories(
    human: Mapping[int, Trajectory],
    blob: Mapping[int, Trajectory],
    config: CombineConfig | None = None,
) -> CombinedTracks:
    """Combine human and blob trajectories (see module docstring).

    Args:
        human: human-tracker trajectories by id (e.g. ``HumanTracker.history``).
        blob: blob-tracker trajectories by id (e.g. ``BlobTracker.history``);
            ``Trajectory.kind == "luggage"`` marks luggage.
        config: thresholds.

    Returns:
        Per-frame combined objects with renumbered identities.
    """
    cfg = config or CombineConfig()
    superseded = _superseded(human, blob, cfg)  # 1) supersede
    human_boxes: dict[int, dict[int, Box]] = {hid: dict(t.boxes) for hid, t in human.items()}
    if cfg.fill_gaps:
        for bid in sorted(superseded):
            boxes = human_boxes[superseded[bid]]
            for f, box in blob[bid].boxes.items():
                boxes.setdefault(f, box)

    per_frame_humans: dict[int, list[Box]] = {}
    for boxes in human_boxes.values():
        for f, box in boxes.items():
            per_frame_humans.setdefault(f, []).append(box)

    # 2) + 3) remaining blob tracks
    kept_blob = _remaining_blobs(blob, superseded, per_frame_humans, cfg)

    # renumber by first appearance
    entries: list[tuple[int, int, str, int, dict[int, Box], CombinedKind]] = []
    for hid, boxes in human_boxes.items():
        if boxes:
            entries.append((min(boxes), 0, "human", hid, boxes, "human"))
    for bid, boxes in kept_blob.items():
        kind: CombinedKind = "luggage" if blob[bid].kind == "luggage" else "human"
        entries.append((min(boxes), 1, "blob", bid, boxes, kind))
    entries.sort(key=lambda e: (e[0], e[1], e[3]))

    out = CombinedTracks(superseded=superseded)
    for new_id, (_, _, src, oid, boxes, kind) in enumerate(entries, start=1):
        out.sources[new_id] = (src, oid)
        for f, box in boxes.items():
            out.frames.setdefault(f, []).append(CombinedObject(new_id, kind, box))
    for f in out.frames:
        out.frames[f].sort(key=lambda o: o.track_id)
    out.frames = dict(sorted(out.frames.items()))
    return out
