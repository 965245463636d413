"""The tracking truth a camera pipeline is scored against (read from ``DIR/truth/``).

Which truth objects count, per frame (the same filter for the image and the ground plane):

* **persons present in the view**: a person counts in a frame when its row of
  ``truth/boxes_<cam>.parquet`` has ``visible_fraction > min_visible`` (default
  0.2: at least a fifth of its silhouette is unoccluded and inside the image).
  Less visible people cannot be expected from a single camera. They are
  *don't-care* objects (``ignore == True``, MOTChallenge-style): a hypothesis
  that matches one is removed from that frame before scoring, so a tracker that
  keeps a person through an occlusion is neither rewarded nor penalised;
* **movers** (cyclists, trolleys, pushchairs; ``type`` their class), with the same
  visibility flag: never truth persons, they are distractors of the person class whose
  hypotheses are counted apart as ``tracks_on_movers`` (:mod:`bench.movers`);
* **luggage once set down**, with the same visibility filter. Carried luggage
  has no separate track (its pixels and box belong to the carrier), so it is
  not a truth object — the box table only lists luggage that is on the floor.

Image boxes are the *visible* boxes (``vis_*``, the bounding box of the object's
unoccluded mask pixels; x1/y1 exclusive), the only extent a tracker can see. Ground
positions are the true ``x, y`` of ``truth/trajectories.parquet`` (metres, world frame)
at the first tick of each frame. A dataset rendered without boxes (``--no-render``)
has no visibility information: then every person and every set-down luggage item
of the trajectories counts.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from contracts import paths
from contracts.errors import VigilError
from contracts.io import read_table, read_trajectories
from scenarios.movers import MOVER_CLASSES

__all__ = ["DEFAULT_MIN_VISIBLE", "TruthObjects", "truth_objects"]

DEFAULT_MIN_VISIBLE = 0.2


@dataclass(frozen=True)
class TruthObjects:
    """Truth objects of one camera, one row per (frame, id) (all arrays (N,)).

    ``frame`` int, ``id`` int, ``type`` the truth class ("person", "luggage", or a
    mover's: "bicycle", "trolley", "pushchair"), ``box`` (N, 4) visible
    box (x, y, w, h) px (NaN without a box table), ``x``, ``y`` ground metres,
    ``ignore`` bool: a don't-care object (visible in the image but at most
    ``min_visible``), not a truth object.
    """

    frame: np.ndarray
    id: np.ndarray
    type: np.ndarray
    box: np.ndarray
    x: np.ndarray
    y: np.ndarray
    ignore: np.ndarray

    def __len__(self) -> int:
        return int(self.frame.size)


def _read(path: Path, fmt: str) -> dict[str, np.ndarray]:
    """Columns of a truth parquet file of format ``fmt`` (schema checked; the
    trajectories through their one reader, :func:`contracts.io.read_trajectories`)."""
    if not path.is_file():
        raise VigilError("missing truth file", file=path)
    table = read_trajectories(path.parents[1]) if fmt == "trajectories" else read_table(path, fmt)
    return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}


def truth_objects(
    dataset: str | Path, camera: str, min_visible: float = DEFAULT_MIN_VISIBLE
) -> TruthObjects:
    """Truth objects of ``camera`` after the visibility filter (see module docstring)."""
    root = Path(dataset)
    traj = _read(root / paths.TRAJECTORIES, "trajectories")
    frame = traj["frame"].astype(np.int64)
    tid = traj["id"].astype(np.int64)
    kind = traj["type"].astype(str)
    carried = traj["carried_by"]
    carried_ok = np.array(
        [c is None or (isinstance(c, float) and np.isnan(c)) for c in carried], dtype=bool
    )
    mover = np.isin(kind, MOVER_CLASSES)
    keep = (kind == "person") | mover | ((kind == "luggage") & carried_ok)
    # first tick of each (frame, id)
    order = np.lexsort((traj["t"], tid, frame))
    pairs = np.stack([frame[order], tid[order]], axis=1)
    _, first = np.unique(pairs, axis=0, return_index=True)
    sel = order[first]
    sel = sel[keep[sel]]
    pos = {(int(f), int(i)): k for k, f, i in zip(sel, frame[sel], tid[sel], strict=True)}

    boxes_path = root / paths.boxes(camera)
    if boxes_path.is_file():
        b = _read(boxes_path, "boxes")
        frac = b["visible_fraction"].astype(float)
        rows = []
        box = []
        ignore_l = []
        for k in np.flatnonzero(frac > 0):
            key = (int(b["frame"][k]), int(b["id"][k]))
            if key not in pos:
                continue
            rows.append(pos[key])
            ignore_l.append(bool(frac[k] <= min_visible))
            x0, y0 = float(b["vis_x0"][k]), float(b["vis_y0"][k])
            x1, y1 = float(b["vis_x1"][k]), float(b["vis_y1"][k])
            box.append((x0, y0, x1 - x0, y1 - y0))
        idx = np.asarray(rows, dtype=np.int64)
        boxes = np.asarray(box, dtype=float).reshape(-1, 4)
        ignore = np.asarray(ignore_l, dtype=bool)
    else:
        idx = np.asarray(sorted(pos.values()), dtype=np.int64)
        boxes = np.full((idx.size, 4), np.nan)
        ignore = np.zeros(idx.size, dtype=bool)
    order = np.lexsort((tid[idx], frame[idx]))
    idx, boxes, ignore = idx[order], boxes[order], ignore[order]
    return TruthObjects(
        frame=frame[idx],
        id=tid[idx],
        type=kind[idx],
        box=boxes,
        x=traj["x"][idx].astype(float),
        y=traj["y"][idx].astype(float),
        ignore=ignore,
    )
