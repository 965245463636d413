"""The per-camera box truth every image export writes, selected exactly as the scorer does.

Rows are those of :func:`bench.truth.truth_objects` (the objects ``vigil score`` scores
image tracks against), computed vectorised from ``truth/boxes_<cam>.parquet`` and
``truth/trajectories.parquet``:

* persons, movers (cyclists, trolleys, pushchairs), and luggage that is not carried,
  at the first simulation tick of each
  camera frame;
* with at least one visible pixel (``visible_fraction > 0``);
* ``ignore`` (don't-care) when ``visible_fraction <= min_visible``
  (:data:`bench.truth.DEFAULT_MIN_VISIBLE` = 0.2 by default).

``tests/bench/export/test_boxes.py`` checks the selection row for row against
``truth_objects``, so the exports and the scorer cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.truth import DEFAULT_MIN_VISIBLE
from contracts import paths
from contracts.errors import VigilError
from contracts.io import read_table, read_trajectories
from scenarios.movers import MOVER_CLASSES

__all__ = ["BoxTruth", "box_truth"]

_KEY = np.int64(1) << 32
#: the columns of ``truth/boxes_<cam>.parquet`` the exports read
BOX_COLUMNS = (
    "frame", "id", "type", "full_x0", "full_y0", "full_x1", "full_y1",
    "vis_x0", "vis_y0", "vis_x1", "vis_y1", "visible_px", "visible_fraction",
)  # fmt: skip


@dataclass(frozen=True)
class BoxTruth:
    """Box truth of one camera, one row per (frame, id), sorted by (frame, id).

    Attributes:
        frame: (N,) int64 camera frame, 0-based.
        id: (N,) int64 object id.
        type: (N,) str truth class: "person", "luggage", "bicycle", "trolley", "pushchair".
        full: (N, 4) float64 full-extent box (x, y, w, h) px: projection of the whole
            body (occluded parts included), clipped to the image.
        visible: (N, 4) float64 visible box (x, y, w, h) px: bounding box of the object's
            unoccluded mask pixels (integers; x + w exclusive).
        visible_fraction: (N,) float64 unoccluded pixels / silhouette pixels, in (0, 1].
        ignore: (N,) bool don't-care (``visible_fraction <= min_visible``).
    """

    frame: np.ndarray
    id: np.ndarray
    type: np.ndarray
    full: np.ndarray
    visible: np.ndarray
    visible_fraction: np.ndarray
    ignore: np.ndarray

    def __len__(self) -> int:
        return int(self.frame.size)


def _kept_keys(dataset: Path) -> np.ndarray:
    """Sorted (frame << 32 | id) keys of objects that are truth at their frame's first tick."""
    t = read_trajectories(dataset, ["t", "frame", "id", "type", "carried_by"])
    frame = t.column("frame").to_numpy().astype(np.int64)
    tid = t.column("id").to_numpy().astype(np.int64)
    kind = t.column("type").to_numpy(zero_copy_only=False).astype(str)
    free = t.column("carried_by").is_null().to_numpy(zero_copy_only=False)
    keep = (kind == "person") | np.isin(kind, MOVER_CLASSES) | ((kind == "luggage") & free)
    order = np.lexsort((t.column("t").to_numpy(), tid, frame))
    keys = frame[order] * _KEY + tid[order]
    first = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    return keys[first][keep[order][first]]


def box_truth(
    dataset: str | Path, camera: str, min_visible: float = DEFAULT_MIN_VISIBLE
) -> BoxTruth:
    """Box truth of ``camera`` (see module docstring).

    Raises:
        VigilError: the dataset has no box table for the camera (generated with
            ``--no-render``) or no trajectories.
    """
    root = Path(dataset)
    path = root / paths.boxes(camera)
    if not path.is_file():
        raise VigilError(
            "no box truth for this camera (a --no-render dataset has none); "
            "image exports need a rendered dataset",
            file=path,
        )
    b = read_table(path, "boxes", BOX_COLUMNS, root)
    col = {n: b.column(n).to_numpy(zero_copy_only=False) for n in b.column_names}
    frac = col["visible_fraction"].astype(np.float64)
    frame = col["frame"].astype(np.int64)
    oid = col["id"].astype(np.int64)
    kept = _kept_keys(root)
    keys = frame * _KEY + oid
    pos = np.searchsorted(kept, keys)
    member = (
        (pos < kept.size) & (kept[np.minimum(pos, kept.size - 1)] == keys)
        if kept.size
        else (np.zeros(keys.size, dtype=bool))
    )
    sel = np.flatnonzero((frac > 0) & member)
    sel = sel[np.lexsort((oid[sel], frame[sel]))]
    f = {k: col[k][sel].astype(np.float64) for k in ("full_x0", "full_y0", "full_x1", "full_y1")}
    v = {k: col[k][sel].astype(np.float64) for k in ("vis_x0", "vis_y0", "vis_x1", "vis_y1")}
    full = np.stack(
        [f["full_x0"], f["full_y0"], f["full_x1"] - f["full_x0"], f["full_y1"] - f["full_y0"]], 1
    )
    vis = np.stack(
        [v["vis_x0"], v["vis_y0"], v["vis_x1"] - v["vis_x0"], v["vis_y1"] - v["vis_y0"]], 1
    )
    return BoxTruth(
        frame=frame[sel],
        id=oid[sel],
        type=col["type"][sel].astype(str),
        full=full.reshape(-1, 4),
        visible=vis.reshape(-1, 4),
        visible_fraction=frac[sel],
        ignore=frac[sel] <= min_visible,
    )
