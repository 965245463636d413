"""Human-tracker boxes snapped to the blob tracker's silhouette boxes, frame by frame.

The human tracker measures a person with the detector only every
``detect_every``-th frame and follows it with mean shift and a Kalman filter in
between, so its box lags a person who starts walking and its size drifts. The
blob tracker measures the silhouette on every frame and is exact while the
person's blob is their own. :func:`snap_to_blobs` replaces a human box by the
blob box of the same person when

* their IoU is at least ``min_iou`` (same person), and it is the best such blob;
* no other human box overlaps that blob by IoU ≥ ``other_iou`` (not a group blob);
* the blob does not cover ``max_luggage_cover`` or more of a luggage box of that
  frame (a person + bag blob reaches down to the bag's bottom, which would put the
  person on the bag);
* the blob's height is between ``min_height_ratio`` and ``max_height_ratio`` × the
  height of a ``person_height_m`` person standing at the blob's ground point.

Boxes are (x, y, w, h) full-frame px; trajectories map frame → box.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pipeline.config_model import NonNegFloat, PosFloat, config_dataclass
from pipeline.video.boxes import Box, as_boxes, intersection_matrix, iou_matrix
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.plausibility import expected_person_heights
from pipeline.video.trajectory import Trajectory

__all__ = ["SnapConfig", "snap_to_blobs"]


@config_dataclass
class SnapConfig:
    """Thresholds of :func:`snap_to_blobs` (``enabled=False`` keeps the human boxes)."""

    enabled: bool = True
    min_iou: NonNegFloat = 0.5
    other_iou: NonNegFloat = 0.3
    max_luggage_cover: NonNegFloat = 0.3
    person_height_m: PosFloat = 1.75
    min_height_ratio: PosFloat = 0.8
    max_height_ratio: PosFloat = 1.25


def snap_to_blobs(
    human: Mapping[int, Trajectory],
    blob: Mapping[int, Trajectory],
    mapper: GroundPlaneMapper,
    config: SnapConfig,
) -> tuple[dict[int, Trajectory], int]:
    """Human trajectories with boxes replaced by matching blob boxes (module docstring);
    returns them and the number of boxes replaced. ``blob`` trajectories of kind
    ``"luggage"`` are the luggage; all others are candidate silhouettes."""
    out = {tid: Trajectory(tid, dict(tr.boxes), tr.kind) for tid, tr in human.items()}
    if not config.enabled or not human or not blob:
        return out, 0
    people: dict[int, list[tuple[int, Box]]] = {}
    for tid, tr in human.items():
        for f, bx in tr.boxes.items():
            people.setdefault(f, []).append((tid, bx))
    silhouettes: dict[int, list[Box]] = {}
    bags: dict[int, list[Box]] = {}
    for tr in blob.values():
        target = bags if tr.kind == "luggage" else silhouettes
        for f, bx in tr.boxes.items():
            target.setdefault(f, []).append(bx)
    replaced = 0
    for f, hs in people.items():
        cands = silhouettes.get(f)
        if not cands:
            continue
        hb, bb = as_boxes([b for _, b in hs]), as_boxes(cands)
        iou = iou_matrix(hb, bb)  # (H, B)
        ok = np.ones(len(bb), dtype=bool)
        if f in bags:
            lb = as_boxes(bags[f])
            cover = intersection_matrix(bb, lb) / np.maximum(lb[:, 2] * lb[:, 3], 1e-9)[None, :]
            ok &= ~np.any(cover >= config.max_luggage_cover, axis=1)
        h_exp = expected_person_heights(mapper, bb, config.person_height_m)
        with np.errstate(invalid="ignore"):
            ratio = bb[:, 3] / h_exp
            ok &= (ratio >= config.min_height_ratio) & (ratio <= config.max_height_ratio)
        for k, (tid, _) in enumerate(hs):
            j = int(np.argmax(iou[k]))
            if iou[k, j] < config.min_iou or not ok[j]:
                continue
            others = np.delete(iou[:, j], k)
            if others.size and others.max() >= config.other_iou:
                continue
            out[tid].boxes[f] = tuple(float(v) for v in bb[j])  # type: ignore[assignment]
            replaced += 1
    return out, replaced
