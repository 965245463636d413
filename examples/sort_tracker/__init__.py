"""A small SORT-style people tracker for vigil datasets: a worked example of a user's
method scored by ``vigil bench`` (see the README, "Scoring your method in a suite").

It reads only what a real camera system would have — ``manifest.json`` (which cameras),
``<cam>/calibration.json`` and ``<cam>/frames/NNNNNN.jpg`` — never ``truth/``, and writes
the result files vigil scores:

* ``OUT/<cam>/tracks.txt``: MOTChallenge rows ``frame,id,bb_left,bb_top,bb_width,
  bb_height,conf,class,-1,-1`` with 1-based frames (frame file ``000000.jpg`` is frame
  1); column 8 carries the class as TrackEval reads it (1 person, 12 luggage);
* ``OUT/ground.csv``: ``frame,id,x,y,class`` (0-based dataset frame index, world
  metres, ``person`` / ``luggage``) — the box bottom-centres of the first camera
  back-projected onto the ground plane.

Persons are SORT tracks of person-sized foreground blobs; luggage is a second SORT over
small blobs that stay still for a second (ids from 100001).

Use it as ``python -m sort_tracker DATASET OUT`` (from ``examples/``) or call
:func:`run`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import cv2
import numpy as np

from .detect import Detections, Detector
from .geometry import Camera
from .sort import Sort

__all__ = ["run", "track_camera"]

#: ``ground.csv`` frames are the dataset's 0-based frame index (tracks.txt is 1-based)
GROUND_FRAME_BASE = 0
#: MOT class numbers (column 8 of tracks.txt, as TrackEval reads it): person, luggage
PERSON, LUGGAGE = 1, 12
LUGGAGE_MIN_HITS = 25  # frames (1 s at 25 fps)
LUGGAGE_MAX_SPEED = 0.5  # px/frame
LUGGAGE_FIRST_ID = 100001

#: (0-based frame, track id, MOT class, box (x1, y1, x2, y2) px)
Row = tuple[int, int, int, np.ndarray]


def track_camera(dataset: Path, cam: Camera, n_frames: int) -> list[Row]:
    """Detect and track people and set-down luggage in one camera's frames.

    Persons: SORT with the default :class:`Sort`. Luggage: a second SORT that reports a
    bag only after ``LUGGAGE_MIN_HITS`` consecutive detections and while it is still
    (centre speed below ``LUGGAGE_MAX_SPEED`` px/frame), ids from ``LUGGAGE_FIRST_ID``.

    Returns:
        ``(frame, id, class, box)`` rows: 0-based frame index, track id ≥ 1, MOT class
        (``PERSON`` or ``LUGGAGE``), box ``(x1, y1, x2, y2)`` in pixels.
    """
    det = Detector(cam)
    people = Sort()
    bags = Sort(max_age=25, min_hits=LUGGAGE_MIN_HITS, next_id=LUGGAGE_FIRST_ID)
    rows: list[Row] = []
    for f in range(n_frames):
        image = cv2.imread(str(dataset / cam.name / "frames" / f"{f:06d}.jpg"))
        if image is None:  # a missing or damaged frame: predict only
            found = Detections(np.zeros((0, 4)), np.zeros((0, 4)))
        else:
            found = det.detect(image)
        rows += [(f, tid, PERSON, box) for tid, box in people.update(found.person)]
        speed = {t.id: float(np.hypot(*t.kf.x[4:6, 0])) for t in bags.tracks}
        rows += [
            (f, tid, LUGGAGE, box)
            for tid, box in bags.update(found.luggage)
            if speed.get(tid, 0.0) < LUGGAGE_MAX_SPEED
        ]
    return rows


def _write_mot(path: Path, rows: list[Row]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as fh:
        for f, tid, cls, (x1, y1, x2, y2) in rows:
            w, h = x2 - x1, y2 - y1
            fh.write(f"{f + 1},{tid},{x1:.2f},{y1:.2f},{w:.2f},{h:.2f},1,{cls},-1,-1\n")


def _write_ground(path: Path, cam: Camera, rows: list[Row]) -> None:
    feet = np.array([[(b[0] + b[2]) / 2, b[3]] for *_, b in rows]).reshape(-1, 2)
    xy = cam.to_ground(feet)
    names = {PERSON: "person", LUGGAGE: "luggage"}
    with path.open("w") as fh:
        fh.write("frame,id,x,y,class\n")
        for (f, tid, cls, _), (x, y) in zip(rows, xy, strict=True):
            if np.isfinite(x) and np.isfinite(y):
                fh.write(f"{f + GROUND_FRAME_BASE},{tid},{x:.4f},{y:.4f},{names[cls]}\n")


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
        ids = len({tid for _, tid, _, _ in rows})
        print(
            f"{cam.name}: {n} frames in {dt:.1f} s ({n / max(dt, 1e-9):.1f} frames/s), "
            f"{ids} tracks, {len(rows)} boxes"
        )
