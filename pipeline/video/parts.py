"""One person tracked as two stacked parts (torso over legs) gets one identity.

A person whose clothes resemble the floor in a band (a belt, a skirt the colour of the
tiles) splits into two foreground blobs: the upper body and the legs. The human
tracker's box, refined to the silhouette's vertical extent, then covers one of them
(pets-s3 held-out seed 3: the legs), and the other part survives as a second track
(the torso blob, or a second human-tracker box on the upper body, seed 10). Each part
is too short to be a person standing at its own ground point, but their union is one
person: the event layer then counts one person, not two, near the bag.

:func:`merge_stacked_parts` tests every pair of human tracks frame by frame over their
common frames. A frame is *stacked* when

* the boxes overlap horizontally by at least ``min_x_overlap`` of the narrower width;
* the union box (their bounding box) is between ``min_union_ratio`` and
  ``max_union_ratio`` × ``H_exp``, the image height of a ``person_height_m`` person
  standing at the union's ground point (its bottom-centre), and at least
  ``min_union_gain`` × the taller part's height (the parts are stacked, not side by
  side or one inside the other);
* the lower part (whose bottom is lower in the image) is at most ``max_part_ratio`` ×
  ``H_exp`` and the upper one at most ``max_upper_ratio`` × ``H_exp``: the legs are no
  whole person — two people one behind the other (the nearer, lower one full height)
  are not joined — while the upper box may be a person-tall box that the tracker let
  drift up off the feet (pets-s3 held-out seed 10).

Two tracks with at least ``min_frames`` common frames, ``min_fraction`` of them
stacked, are one person; joined transitively, the smallest id kept. In a stacked frame
the output box is the union (the feet are the lower part's bottom, the head the upper
part's top); in other common frames the kept track's box. Boxes are (x, y, w, h) px.
"""

from __future__ import annotations

import numpy as np

from pipeline.config_model import NonNegFloat, NonNegInt, PosFloat, config_dataclass
from pipeline.video.boxes import Box
from pipeline.video.combine import CombinedObject, CombinedTracks
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.plausibility import expected_person_heights
from pipeline.video.trajectory import Trajectory

__all__ = ["PartsConfig", "merge_stacked_parts", "stacked_frames"]


@config_dataclass
class PartsConfig:
    """Thresholds of :func:`merge_stacked_parts` (module docstring; ``enabled=False``
    keeps every identity).

    Attributes:
        enabled: join stacked parts of one person.
        person_height_m: height (m) of the person ``H_exp`` is computed for.
        min_x_overlap: horizontal overlap of the two boxes / the narrower width.
        min_union_ratio, max_union_ratio: union box height / ``H_exp`` at its ground point.
        min_union_gain: union height / the taller part's height, at least.
        max_part_ratio: the lower part's height (the one whose bottom is lower) / ``H_exp``
            at the union's ground point, at most: the legs, not a whole nearer person.
        max_upper_ratio: the upper part's height / ``H_exp``, at most (a box on the upper
            body that the tracker let drift up may be person-tall).
        min_frames: common frames the two tracks need.
        min_fraction: fraction of the common frames that must be stacked.
    """

    enabled: bool = True
    person_height_m: PosFloat = 1.75
    min_x_overlap: NonNegFloat = 0.5
    min_union_ratio: NonNegFloat = 0.8
    max_union_ratio: NonNegFloat = 1.2
    min_union_gain: NonNegFloat = 1.15
    max_part_ratio: NonNegFloat = 0.85
    max_upper_ratio: NonNegFloat = 0.85
    min_frames: NonNegInt = 20
    min_fraction: NonNegFloat = 0.8


def _union(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 4) bounding boxes (x, y, w, h) of the row pairs of ``a`` and ``b`` (N, 4)."""
    x0 = np.minimum(a[:, 0], b[:, 0])
    y0 = np.minimum(a[:, 1], b[:, 1])
    x1 = np.maximum(a[:, 0] + a[:, 2], b[:, 0] + b[:, 2])
    y1 = np.maximum(a[:, 1] + a[:, 3], b[:, 1] + b[:, 3])
    return np.stack([x0, y0, x1 - x0, y1 - y0], axis=1)


def stacked_frames(
    a: Trajectory, b: Trajectory, mapper: GroundPlaneMapper, config: PartsConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Common frames (N,) of ``a`` and ``b``, whether each is stacked (N,) bool, and the
    union boxes (N, 4) px."""
    common = np.array(sorted(set(a.boxes) & set(b.boxes)), dtype=int)
    if common.size == 0:
        return common, np.zeros(0, dtype=bool), np.zeros((0, 4))
    ba = np.array([a.boxes[int(f)] for f in common], dtype=float)
    bb = np.array([b.boxes[int(f)] for f in common], dtype=float)
    u = _union(ba, bb)
    overlap = np.minimum(ba[:, 0] + ba[:, 2], bb[:, 0] + bb[:, 2]) - np.maximum(ba[:, 0], bb[:, 0])
    narrow = np.maximum(np.minimum(ba[:, 2], bb[:, 2]), 1e-9)
    h_exp = expected_person_heights(mapper, u, config.person_height_m)
    taller = np.maximum(ba[:, 3], bb[:, 3])
    a_lower = ba[:, 1] + ba[:, 3] >= bb[:, 1] + bb[:, 3]
    lower_h = np.where(a_lower, ba[:, 3], bb[:, 3])
    upper_h = np.where(a_lower, bb[:, 3], ba[:, 3])
    with np.errstate(invalid="ignore"):
        ok = overlap / narrow >= config.min_x_overlap
        ok &= u[:, 3] >= config.min_union_ratio * h_exp
        ok &= u[:, 3] <= config.max_union_ratio * h_exp
        ok &= u[:, 3] >= config.min_union_gain * taller
        ok &= lower_h <= config.max_part_ratio * h_exp
        ok &= upper_h <= config.max_upper_ratio * h_exp
    return common, ok & np.isfinite(h_exp), u


def merge_stacked_parts(
    combined: CombinedTracks, mapper: GroundPlaneMapper, config: PartsConfig
) -> tuple[CombinedTracks, dict[int, int]]:
    """Join the human tracks that are stacked parts of one person (module docstring).
    Returns the relabelled tracks and the mapping {merged id: kept id}."""
    if not config.enabled:
        return combined, {}
    trajs = {t: tr for t, tr in combined.trajectories().items() if tr.kind == "human"}
    ids = sorted(trajs)
    parent: dict[int, int] = {}
    unions: dict[tuple[int, int], dict[int, Box]] = {}

    def root(t: int) -> int:
        while t in parent:
            t = parent[t]
        return t

    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            common, ok, u = stacked_frames(trajs[a], trajs[b], mapper, config)
            n = max(config.min_frames, 1)
            if common.size < n or ok.mean() < config.min_fraction:
                continue
            unions[(a, b)] = {
                int(f): tuple(float(v) for v in box)  # type: ignore[misc]
                for f, box, s in zip(common, u, ok, strict=True)
                if s
            }
            ra, rb = root(a), root(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    mapping = {t: root(t) for t in ids if root(t) != t}
    if not mapping:
        return combined, {}
    union_at: dict[tuple[int, int], Box] = {}  # (kept id, frame) → union box
    for (a, _b), boxes in sorted(unions.items()):
        for f, box in boxes.items():
            union_at.setdefault((root(a), f), box)
    frames: dict[int, list[CombinedObject]] = {}
    for f, objs in combined.frames.items():
        best: dict[int, CombinedObject] = {}
        for o in sorted(objs, key=lambda o: o.track_id):
            key = mapping.get(o.track_id, o.track_id)
            if key not in best:
                box = union_at.get((key, f), o.box) if o.kind == "human" else o.box
                best[key] = CombinedObject(key, o.kind, box)
        frames[f] = sorted(best.values(), key=lambda o: o.track_id)
    sources = {k: v for k, v in combined.sources.items() if k not in mapping}
    return CombinedTracks(frames, sources, dict(combined.superseded)), mapping
