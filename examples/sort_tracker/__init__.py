"""A small SORT-style people tracker for vigil datasets: a worked example of a user's
method scored by ``vigil bench`` (see the README, "Scoring your method in a suite").

It reads only what a real camera system would have — ``manifest.json`` (which cameras),
``<cam>/calibration.json`` and ``<cam>/frames/NNNNNN.jpg`` — never ``truth/``, and writes
the result files vigil scores:

* ``OUT/<cam>/tracks.txt``: MOTChallenge rows ``frame,id,bb_left,bb_top,bb_width,
  bb_height,conf,x,y,z`` with 1-based frames (frame file ``000000.jpg`` is frame 1);
* ``OUT/ground.csv``: ``frame,id,x,y`` (dataset frame index, world metres) — the box
  bottom-centres of the first camera back-projected onto the ground plane.

Use it as ``python -m sort_tracker DATASET OUT`` (from ``examples/``) or call
:func:`run`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import cv2
import numpy as np

from .detect import Detector
from .geometry import Camera
from .sort import Sort

__all__ = ["run", "track_camera"]

#: ``ground.csv`` frames are the dataset's 0-based frame index (tracks.txt is 1-based)
GROUND_FRAME_BASE = 0


def track_camera(
    dataset: Path, cam: Camera, n_frames: int, sort: Sort | None = None
) -> list[tuple[int, int, np.ndarray]]:
    """Detect and track people in one camera's frames.

    Returns:
        ``(frame, id, box)`` rows: 0-based frame index, track id ≥ 1, box ``(x1, y1, x2, y2)``
        in pixels.
    """
    det = Detector(cam)
    sort = sort or Sort()
    rows: list[tuple[int, int, np.ndarray]] = []
    for f in range(n_frames):
        image = cv2.imread(str(dataset / cam.name / "frames" / f"{f:06d}.jpg"))
        boxes = det.detect(image) if image is not None else np.zeros((0, 4))
        rows += [(f, tid, box) for tid, box in sort.update(boxes)]
    return rows


def _write_mot(path: Path, rows: list[tuple[int, int, np.ndarray]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as fh:
        for f, tid, (x1, y1, x2, y2) in rows:
            fh.write(f"{f + 1},{tid},{x1:.2f},{y1:.2f},{x2 - x1:.2f},{y2 - y1:.2f},1,-1,-1,-1\n")


def _write_ground(path: Path, cam: Camera, rows: list[tuple[int, int, np.ndarray]]) -> None:
    feet = np.array([[(b[0] + b[2]) / 2, b[3]] for _, _, b in rows]).reshape(-1, 2)
    xy = cam.to_ground(feet)
    with path.open("w") as fh:
        fh.write("frame,id,x,y\n")
        for (f, tid, _), (x, y) in zip(rows, xy, strict=True):
            if np.isfinite(x) and np.isfinite(y):
                fh.write(f"{f + GROUND_FRAME_BASE},{tid},{x:.4f},{y:.4f}\n")


def run(dataset: Path, out: Path) -> None:
    """Track every camera of ``dataset`` and write the result files into ``out``."""
    dataset, out = Path(dataset), Path(out)
    manifest = json.loads((dataset / "manifest.json").read_text())
    cameras = [s for s in manifest.get("sensors", []) if s.get("type") == "camera"]
    if not cameras:
        raise SystemExit(f"{dataset}: no camera in manifest.json")
    out.mkdir(parents=True, exist_ok=True)
    for i, sensor in enumerate(cameras):
        cam = Camera.load(dataset / sensor["calibration"])
        t0 = time.perf_counter()
        rows = track_camera(dataset, cam, int(sensor["frames"]))
        dt = time.perf_counter() - t0
        _write_mot(out / cam.name / "tracks.txt", rows)
        if i == 0:
            _write_ground(out / "ground.csv", cam, rows)
        n = int(sensor["frames"])
        ids = len({tid for _, tid, _ in rows})
        print(
            f"{cam.name}: {n} frames in {dt:.1f} s ({n / max(dt, 1e-9):.1f} frames/s), "
            f"{ids} tracks, {len(rows)} boxes"
        )
