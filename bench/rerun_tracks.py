"""Tracks in a rerun recording: one entity per track, boxes / points that exist only while
the track does, and ground paths that grow with time.

A track's rows are split into segments wherever two consecutive frames are more than
``step`` apart (``step`` = the logging grid: the image stride for boxes, the data's own
step for ground tracks). Each segment logs its geometry at every frame, its label and
colour once at its first frame, and a recursive ``rr.Clear`` at the first frame of the
grid after its last (``last + step``), so nothing of an ended or interrupted track stays
on screen. Timelines: ``frame`` (sequence) and ``time`` (duration, s).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["indexes", "segments", "send_boxes", "send_ground_track"]

#: a ground path is extended every this many seconds (and its points spaced as much)
PATH_STEP_S = 0.2


def indexes(frames: np.ndarray, fps: float) -> list[Any]:
    """The ``frame`` and ``time`` (s = frame / ``fps``) index columns of ``frames``."""
    import rerun as rr

    f = np.asarray(frames, np.int64)
    return [rr.TimeColumn("frame", sequence=f), rr.TimeColumn("time", duration=f / fps)]


def segments(frames: np.ndarray, step: int) -> list[tuple[int, int]]:
    """Sorted ``frames`` → ``[(first_index, last_index)]`` of runs whose consecutive frames
    are at most ``step`` apart (indices into ``frames``, inclusive)."""
    f = np.asarray(frames)
    if len(f) == 0:
        return []
    breaks = np.flatnonzero(np.diff(f) > step)
    starts = np.r_[0, breaks + 1]
    ends = np.r_[breaks, len(f) - 1]
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def _clears(rec: Any, entity: str, frames: np.ndarray, fps: float) -> None:
    import rerun as rr

    rec.send_columns(
        entity,
        indexes=indexes(frames, fps),
        columns=rr.Clear.columns(is_recursive=np.ones(len(frames), bool)),
    )


def _style(
    rec: Any, entity: str, arch: Any, starts: np.ndarray, fps: float, label: str, color: Any
) -> None:
    n = len(starts)
    rec.send_columns(
        entity,
        indexes=indexes(starts, fps),
        columns=arch.columns(labels=[label] * n, colors=np.tile(np.asarray(color), (n, 1))),
    )


def send_boxes(
    rec: Any,
    entity: str,
    frames: np.ndarray,
    xyxy: np.ndarray,
    fps: float,
    step: int,
    label: str,
    color: tuple[int, int, int],
) -> list[int]:
    """One 2-D box track: ``frames`` (N,) sorted, ``xyxy`` (N, 4) px (x0, y0, x1, y1).

    Returns:
        the frames at which a Clear was logged (one per segment end).
    """
    import rerun as rr

    if len(frames) == 0:
        return []
    frames = np.asarray(frames, np.int64)
    centers = (xyxy[:, :2] + xyxy[:, 2:]) / 2
    half = (xyxy[:, 2:] - xyxy[:, :2]) / 2
    rec.send_columns(
        entity,
        indexes=indexes(frames, fps),
        columns=rr.Boxes2D.columns(centers=centers, half_sizes=half),
    )
    segs = segments(frames, step)
    starts = frames[[a for a, _ in segs]]
    _style(rec, entity, rr.Boxes2D, starts, fps, label, color)
    ends = frames[[b for _, b in segs]] + step
    _clears(rec, entity, ends, fps)
    return [int(e) for e in ends]


def _growing_strips(pos: np.ndarray, every: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Indices at which a segment's path is updated, and the path (every ``every``-th
    point, then the current one) at each of them."""
    at = np.r_[np.arange(0, len(pos), every), len(pos) - 1]
    at = np.unique(at)
    return at, [np.concatenate([pos[: i + 1 : every], pos[i : i + 1]]) for i in at]


def send_ground_track(
    rec: Any,
    entity: str,
    frames: np.ndarray,
    pos: np.ndarray,
    fps: float,
    label: str,
    color: tuple[int, int, int],
    radius: float,
    step: int | None = None,
) -> list[int]:
    """One ground-plane track: ``entity/pos`` its current position (Points3D with label),
    ``entity/path`` the path walked so far in this segment (LineStrips3D, extended every
    :data:`PATH_STEP_S`); ``frames`` (N,) sorted, ``pos`` (N, 3) world m.

    Args:
        step: the grid of ``frames`` (default: their median spacing).

    Returns:
        the frames at which a recursive Clear of ``entity`` was logged.
    """
    import rerun as rr

    if len(frames) == 0:
        return []
    frames = np.asarray(frames, np.int64)
    if step is None:
        step = int(np.median(np.diff(frames))) if len(frames) > 1 else 1
    step = max(1, step)
    rec.send_columns(
        f"{entity}/pos",
        indexes=indexes(frames, fps),
        columns=rr.Points3D.columns(positions=pos),
    )
    segs = segments(frames, step)
    starts = frames[[a for a, _ in segs]]
    rec.send_columns(
        f"{entity}/pos",
        indexes=indexes(starts, fps),
        columns=rr.Points3D.columns(
            labels=[label] * len(starts),
            colors=np.tile(np.asarray(color), (len(starts), 1)),
            radii=np.full(len(starts), radius),
        ),
    )
    every = max(1, round(PATH_STEP_S * fps / step))
    path_frames, strips = [], []
    for a, b in segs:
        at, s = _growing_strips(pos[a : b + 1], every)
        path_frames.append(frames[a + at])
        strips.extend(s)
    pf = np.concatenate(path_frames)
    rec.send_columns(
        f"{entity}/path",
        indexes=indexes(pf, fps),
        columns=rr.LineStrips3D.columns(strips=strips),
    )
    rec.send_columns(
        f"{entity}/path",
        indexes=indexes(starts, fps),
        columns=rr.LineStrips3D.columns(
            colors=np.tile(np.asarray(color), (len(starts), 1)),
            radii=np.full(len(starts), 0.025),
        ),
    )
    ends = frames[[b for _, b in segs]] + step
    _clears(rec, entity, ends, fps)
    return [int(e) for e in ends]
