"""The scene the oracle's scene event types see: every person whose feet are in view.

The scene event truth (:mod:`sim.truth_scene`) counts a person as in the scene while its
root point projects inside the ground camera's image
(:func:`contracts.event_rules.in_view`), whether or not a prop hides it. A perfect
tracker of that camera therefore tracks exactly those persons; the oracle feeds them
(true ids, true positions, one row per frame) to the scene event types, so that an
oracle run scores them exactly. The left-luggage models keep the oracle's usual tracks
(:mod:`bench.oracle`: persons more than 20 % visible).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from contracts.camera import PinholeCamera
from contracts.event_rules import in_view
from contracts.io import read_calibration, read_trajectories
from pipeline.events.tracks import GroundTracks

__all__ = ["in_view_tracks"]


def in_view_tracks(
    dataset: str | Path, camera: dict[str, Any], luggage: GroundTracks
) -> GroundTracks:
    """Ground tracks of the persons in view of ``camera`` (a manifest camera entry) on
    every frame, plus the luggage rows of ``luggage`` (the oracle's set-down bags).

    Frames are the trajectories' ``frame`` (the first tick of each frame, as
    :func:`bench.truth.truth_objects`); positions world m.
    """
    root = Path(dataset)
    cam = PinholeCamera.from_dict(read_calibration(root, camera))
    t = read_trajectories(root, columns=["t", "frame", "id", "type", "x", "y"])
    col = {n: t.column(n).to_numpy(zero_copy_only=False) for n in t.column_names}
    person = col["type"].astype(str) == "person"
    frame, tid = col["frame"].astype(np.int64)[person], col["id"].astype(np.int64)[person]
    order = np.lexsort((col["t"][person], tid, frame))
    _, first = np.unique(np.stack([frame[order], tid[order]], axis=1), axis=0, return_index=True)
    sel = order[first]
    xy = np.stack([col["x"][person][sel], col["y"][person][sel]], axis=1).astype(float)
    vis = in_view(cam, xy)
    lug = luggage.kind == "luggage"
    fps = luggage.fps
    f = np.concatenate([frame[sel][vis], luggage.frame[lug]])
    return GroundTracks(
        frame=f,
        t=f / fps,
        id=np.concatenate([tid[sel][vis], luggage.id[lug]]),
        kind=np.concatenate([np.full(int(vis.sum()), "human"), luggage.kind[lug]]),
        x=np.concatenate([xy[vis, 0], luggage.x[lug]]),
        y=np.concatenate([xy[vis, 1], luggage.y[lug]]),
        fps=fps,
    )
