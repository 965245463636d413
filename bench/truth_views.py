"""Ground-plane truth over the union of camera views: what a fused multi-view run is
scored against.

A one-camera run is scored against the people its camera sees (:mod:`bench.truth`: a
person counts in a frame when more than ``min_visible`` of it is visible in that view,
a less visible one is don't-care). A run that fuses the ground tracks of several
cameras (:mod:`pipeline.video.fusion`, ``run.json`` ``fusion`` and
``tracked_cameras``) can see more: a person hidden in cam3 but visible in cam1 is a
correct fused track, not a false positive. Its truth is therefore the **union of the
fused cameras' views**, defined per (frame, object):

* the object is a truth object (counts) when it is a truth object of **at least one**
  of the views (more than ``min_visible`` visible there);
* it is don't-care when it appears in some view but counts in none (every view sees at
  most ``min_visible`` of it);
* it is absent when no view has it (outside every image, or fully hidden in all).

Positions are the true ground position (world metres, identical in every view);
classes are the truth classes (movers stay distractors, :mod:`bench.movers`). With one
camera the union is that camera's truth, so scoring is unchanged for every non-fused
run. Image boxes are per camera and stay per camera (the union has no boxes: NaN).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bench.truth import DEFAULT_MIN_VISIBLE, TruthObjects, truth_objects

__all__ = ["union_of_views", "views_truth"]


def union_of_views(views: Sequence[TruthObjects]) -> TruthObjects:
    """The union (module docstring) of per-camera truth objects of one dataset.

    Args:
        views: one :class:`~bench.truth.TruthObjects` per camera (same dataset, so one
            (frame, id) has the same class and ground position in every view).

    Returns:
        One row per (frame, id) present in any view, sorted by (frame, id); ``ignore``
        True only where every view that has the row ignores it; ``box`` NaN when more
        than one view is given (a single view is returned unchanged).
    """
    if len(views) == 1:
        return views[0]
    if not views:
        e = np.zeros(0)
        return TruthObjects(
            e.astype(np.int64), e.astype(np.int64), e.astype(str), np.zeros((0, 4)), e, e,
            e.astype(bool),
        )  # fmt: skip
    frame = np.concatenate([v.frame for v in views]).astype(np.int64)
    ids = np.concatenate([v.id for v in views]).astype(np.int64)
    counts = ~np.concatenate([v.ignore for v in views]).astype(bool)
    order = np.lexsort((~counts, ids, frame))  # per (frame, id): a counting row first
    frame, ids = frame[order], ids[order]
    keys = np.stack([frame, ids], axis=1)
    _, first = np.unique(keys, axis=0, return_index=True)
    pick = order[first]

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(v, name) for v in views])[pick]

    return TruthObjects(
        frame=cat("frame").astype(np.int64),
        id=cat("id").astype(np.int64),
        type=cat("type"),
        box=np.full((pick.size, 4), np.nan),
        x=cat("x").astype(float),
        y=cat("y").astype(float),
        ignore=~counts[pick],
    )


def views_truth(
    dataset: str | Path, cameras: Sequence[str], min_visible: float = DEFAULT_MIN_VISIBLE
) -> TruthObjects:
    """The union of the views of ``cameras`` of ``dataset`` (:func:`union_of_views` of
    :func:`bench.truth.truth_objects` per camera)."""
    return union_of_views([truth_objects(dataset, c, min_visible) for c in cameras])
