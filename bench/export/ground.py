"""``vigil export DATASET --format ground``: ground-plane truth as one CSV per dataset.

Layout::

    OUT/ground.csv     header ``t,frame,id,class,x,y``
    OUT/export.json

One row per object per frame from ``truth/trajectories.parquet`` (its first simulation
tick in that frame, as ``vigil score`` takes it; in every registered scene a frame is one
tick), sorted by (t, id): ``t`` s since the start, ``frame`` the dataset's 0-based frame index (the
camera frame in camera scenes, the simulation tick in laser-only scenes; as in the
trajectories), ``id`` the object id, ``class`` ``person``, ``luggage`` or a mover's (``bicycle``,
``trolley``, ``pushchair``), ``x``, ``y``
the world position (m, z up, the ground-plane origin of the scene). Luggage appears
only while it is not carried (a carried bag has no track of its own, as in
``vigil score``). Floats are written in their shortest round-trip form, so the file
reads back to the trajectories' float64 values exactly. No visibility filter is applied:
everyone in the scene is listed (``vigil score`` restricts ground-plane scoring to the
people a camera sees, see :mod:`bench.truth`).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv

from contracts.io import read_trajectories
from scenarios.movers import MOVER_CLASSES

__all__ = ["GROUND_FILE", "export_ground", "ground_table"]

GROUND_FILE = "ground.csv"
HEADER = "t,frame,id,class,x,y\n"


def ground_table(dataset: Path) -> pa.Table:
    """The rows of ``ground.csv`` (see module docstring) as an Arrow table."""
    t = read_trajectories(dataset, ["t", "frame", "id", "type", "x", "y", "carried_by"])
    kind = t.column("type").to_numpy(zero_copy_only=False).astype(str)
    free = t.column("carried_by").is_null().to_numpy(zero_copy_only=False)
    keep = (kind == "person") | np.isin(kind, MOVER_CLASSES) | ((kind == "luggage") & free)
    tid, frame = t.column("id").to_numpy(), t.column("frame").to_numpy().astype(np.int64)
    order = np.lexsort((tid, t.column("t").to_numpy()))
    order = order[keep[order]]
    # first tick of each (frame, id): np.unique keeps the first index of each key in order
    _, first = np.unique((frame[order] << 32) + tid[order], return_index=True)
    idx = order[np.sort(first)]
    return pa.table(
        {
            "t": t.column("t").take(idx),
            "frame": t.column("frame").take(idx),
            "id": t.column("id").take(idx),
            "class": pa.array(kind[idx]),
            "x": t.column("x").take(idx),
            "y": t.column("y").take(idx),
        }
    )


def export_ground(dataset: Path, manifest: dict[str, Any], tmp: Path) -> dict[str, Any]:
    """Write ``ground.csv`` into ``tmp`` (the staging directory); return the
    ``export.json`` body (rows per class, ids, time span)."""
    table = ground_table(dataset)
    buf = io.BytesIO()
    pacsv.write_csv(table, buf, pacsv.WriteOptions(include_header=False, quoting_style="none"))
    (tmp / GROUND_FILE).write_bytes(HEADER.encode() + buf.getvalue())
    cls = table.column("class").to_numpy(zero_copy_only=False)
    t = table.column("t").to_numpy()
    return {
        "file": GROUND_FILE,
        "rows": {
            c: int((cls == c).sum())
            for c in ("person", "luggage", *MOVER_CLASSES)
            if c in ("person", "luggage") or (cls == c).any()
        },
        "ids": len(set(table.column("id").to_pylist())),
        "t_s": [float(t.min()), float(t.max())] if t.size else None,
        "tick_hz": manifest.get("tick_hz"),
    }
