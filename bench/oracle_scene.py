"""The scene the oracle's scene event types see: every person the ground camera films.

The scene event truth (:mod:`sim.truth_scene`) counts a person as in the scene while the
ground camera films it (:func:`sim.truth_scene.presence`: more than 20 % of its body
points inside the image and not hidden by a static prop, glimpses shorter than 0.5 s
dropped). A perfect tracker of that camera therefore tracks exactly those persons; the
oracle feeds them (true ids, true positions — the last tick of each frame, as the truth
writer samples them — one row per frame) to the scene event types, so that an oracle
run scores them exactly. The left-luggage models keep the oracle's usual tracks
(:mod:`bench.oracle`: persons more than 20 % visible).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from contracts import paths
from contracts.camera import PinholeCamera
from contracts.event_rules import POSTURE_HEIGHT
from contracts.io import read_calibration, read_json, read_trajectories
from pipeline.events.tracks import GroundTracks
from scenarios.spec import ScenarioSpec
from sim.truth_scene import DEFAULT_HEIGHT_M, occluder_boxes, presence

__all__ = ["in_view_tracks"]


def in_view_tracks(
    dataset: str | Path, camera: dict[str, Any], luggage: GroundTracks
) -> GroundTracks:
    """Ground tracks of the persons in the scene of ``camera`` (a manifest camera entry;
    :func:`sim.truth_scene.presence`) on every frame, plus the luggage rows of
    ``luggage`` (the oracle's set-down bags).

    Frames are the trajectories' ``frame`` (the last tick of each frame, as
    :class:`sim.truth_scene.SceneSummary`); positions world m.
    """
    root = Path(dataset)
    cam = PinholeCamera.from_dict(read_calibration(root, camera))
    t = read_trajectories(root, columns=["t", "frame", "id", "type", "x", "y", "posture"])
    col = {n: t.column(n).to_numpy(zero_copy_only=False) for n in t.column_names}
    person = col["type"].astype(str) == "person"
    frame, tid = col["frame"].astype(np.int64)[person], col["id"].astype(np.int64)[person]
    order = np.lexsort((-col["t"][person], tid, frame))  # per (frame, id): the last tick
    _, first = np.unique(np.stack([frame[order], tid[order]], axis=1), axis=0, return_index=True)
    sel = order[first]
    f_sel, id_sel = frame[sel], tid[sel]
    xy = np.stack([col["x"][person][sel], col["y"][person][sel]], axis=1).astype(float)
    posture = col["posture"][person][sel].astype(str)
    heights = _heights(root)
    ids = np.unique(id_sel)
    n_frames = int(f_sel.max()) + 1 if f_sel.size else 0
    grid = np.full((ids.size, n_frames, 2), np.nan)
    h = np.full((ids.size, n_frames), DEFAULT_HEIGHT_M)
    k = np.searchsorted(ids, id_sel)
    grid[k, f_sel] = xy
    h[k, f_sel] = [heights.get(int(i), DEFAULT_HEIGHT_M) * POSTURE_HEIGHT.get(p, 1.0)
                   for i, p in zip(id_sel.tolist(), posture.tolist(), strict=True)]  # fmt: skip
    boxes = occluder_boxes(ScenarioSpec.model_validate(read_json(root / paths.SPEC)).environment)
    present = presence(cam, grid, h, boxes, luggage.fps)
    vis = present[k, f_sel]
    lug = luggage.kind == "luggage"
    fps = luggage.fps
    f = np.concatenate([f_sel[vis], luggage.frame[lug]])
    return GroundTracks(
        frame=f,
        t=f / fps,
        id=np.concatenate([id_sel[vis], luggage.id[lug]]),
        kind=np.concatenate([np.full(int(vis.sum()), "human"), luggage.kind[lug]]),
        x=np.concatenate([xy[vis, 0], luggage.x[lug]]),
        y=np.concatenate([xy[vis, 1], luggage.y[lug]]),
        fps=fps,
    )


def _heights(root: Path) -> dict[int, float]:
    """Person id → standing height (m) from ``truth/objects.json``."""
    doc = read_json(root / paths.OBJECTS)
    return {int(o["id"]): float(o["appearance"]["height"]) for o in doc["objects"]
            if o.get("type") == "person" and "height" in (o.get("appearance") or {})}  # fmt: skip
