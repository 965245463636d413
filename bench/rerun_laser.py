"""Laser scans in a rerun recording, twice: coloured by truth id and by pipeline track.

``world/lasers/<name>/truth`` colours each return by the beam's ``hit_id`` (the object the
simulated beam hit; :func:`bench.rerun_style.id_color` truth colours, background grey).
``world/lasers/<name>/pipeline`` colours each return by the pipeline track nearest to it
at that scan (within :data:`TRACK_RADIUS_M`; the laser pipeline stores no per-beam
assignment, so this is the viewer's nearest-track rule, not the tracker's), grey when none.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from bench.rerun_style import id_colors
from bench.rerun_tracks import indexes
from contracts import paths, progress
from contracts.errors import VigilError
from contracts.io import read_model, read_npz
from contracts.models import LaserMeta

__all__ = ["TRACK_RADIUS_M", "log_laser", "nearest_track"]

#: a laser return belongs to a pipeline track within this distance of its position, m
TRACK_RADIUS_M = 0.5


def nearest_track(xy: np.ndarray, track_xy: np.ndarray, track_ids: np.ndarray) -> np.ndarray:
    """(N, 2) returns, (M, 2) track positions and (M,) ids → (N,) id of the nearest track
    within :data:`TRACK_RADIUS_M`, 0 where none is."""
    if len(track_xy) == 0 or len(xy) == 0:
        return np.zeros(len(xy), np.int64)
    d = np.linalg.norm(xy[:, None, :] - track_xy[None, :, :], axis=2)
    j = np.argmin(d, axis=1)
    return np.where(d[np.arange(len(xy)), j] <= TRACK_RADIUS_M, track_ids[j], 0)


def _tracks_by_time(ground: Any) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray]]]:
    """Pipeline ground tracks → sorted step times (s) and per step (xy (M, 2), ids (M,))."""
    if ground is None or len(ground) == 0:
        return np.zeros(0), []
    times, steps = [], []
    for t, g in ground.groupby("t", sort=True):
        times.append(float(t))
        steps.append((g[["x", "y"]].to_numpy(float), g["id"].to_numpy(np.int64)))
    return np.asarray(times), steps


def log_laser(
    rec: Any, root: Path, las: dict[str, Any], fps: float, max_scans: int, ground: Any = None
) -> int:
    """Log laser ``las`` of dataset ``root``: its device (static) and its scans in the world
    frame (subsampled in time to at most ``max_scans``), coloured by truth id and, when
    ``ground`` (the run's ``tracks_ground`` frame) is given, by pipeline track.

    Returns:
        the number of scans logged.
    """
    import rerun as rr

    meta = read_model(root / las.get("meta", paths.laser_meta(las["name"])), LaserMeta, root=root)
    pose = meta["pose"]
    n_total = int(meta.get("scans", las.get("scans", 0)) or 0)
    step = max(1, int(np.ceil(n_total / max_scans))) if n_total else 1
    angles = meta["angle_min"] + meta["angle_increment"] * np.arange(meta["n_beams"])
    c, s_ = np.cos(angles + pose["yaw"]), np.sin(angles + pose["yaw"])
    track_t, track_steps = _tracks_by_time(ground)
    half_period = 0.5 / float(meta.get("rate_hz", 10.0))
    ts: list[float] = []
    pts: list[np.ndarray] = []
    truth_cols: list[np.ndarray] = []
    pipe_cols: list[np.ndarray] = []
    k = 0
    with progress.task(f"view {las['name']}: scans", n_total or None, "scan") as bar:
        for chunk in meta["chunks"]:
            path = root / las["name"] / chunk["file"]
            try:
                z = read_npz(path, ("t", "ranges"), root=root)
            except VigilError:
                continue  # a missing or corrupt chunk (`vigil run` lists it): show the rest
            bar.advance(len(z["t"]))
            t, ranges = z["t"], z["ranges"]
            try:
                hit = read_npz(path, ("hit_id",), root=root)["hit_id"]
            except VigilError:
                hit = np.zeros(ranges.shape, np.int32)
            for i in range(len(t)):
                if (k + i) % step:
                    continue
                r = ranges[i]
                ok = np.isfinite(r)
                xy = np.stack([pose["x"] + r[ok] * c[ok], pose["y"] + r[ok] * s_[ok]], axis=1)
                ts.append(float(t[i]))
                pts.append(np.column_stack([xy, np.full(len(xy), pose["z"])]))
                truth_cols.append(id_colors(hit[i][ok], "truth"))
                if ground is not None:
                    ids = np.zeros(len(xy), np.int64)
                    if len(track_t):
                        j = int(np.argmin(np.abs(track_t - t[i])))
                        if abs(track_t[j] - t[i]) <= half_period:
                            ids = nearest_track(xy, *track_steps[j])
                    pipe_cols.append(id_colors(ids, "pipeline"))
            k += len(t)
    if not ts:
        return 0
    rec.log(
        f"world/lasers/{las['name']}/device",
        rr.Points3D(
            [[pose["x"], pose["y"], pose["z"]]],
            radii=0.08,
            colors=[(255, 0, 255)],
            labels=[las["name"]],
        ),
        static=True,
    )
    frames = np.round(np.asarray(ts) * fps).astype(np.int64)
    lens = [len(p) for p in pts]
    sides = [("truth", truth_cols)] + ([("pipeline", pipe_cols)] if ground is not None else [])
    for side, cols in sides:
        rec.send_columns(
            f"world/lasers/{las['name']}/{side}",
            indexes=indexes(frames, fps),
            columns=rr.Points3D.columns(
                positions=np.concatenate(pts), colors=np.concatenate(cols)
            ).partition(lens),
        )
    return len(ts)
