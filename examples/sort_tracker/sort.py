"""SORT (Bewley et al., 2016): a constant-velocity Kalman filter per box, Hungarian
assignment on IoU. Pure geometry: no image, no dataset, no vigil import.

Boxes are ``(x1, y1, x2, y2)`` in pixels (left, top, right, bottom edges).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy.optimize import linear_sum_assignment


def box_to_z(box: np.ndarray) -> np.ndarray:
    """``(x1, y1, x2, y2)`` → measurement ``z = [u, v, s, r]ᵀ`` (4, 1): centre u, v (px),
    scale s = area (px²), aspect ratio r = width / height."""
    w, h = box[2] - box[0], box[3] - box[1]
    return np.array([[box[0] + w / 2], [box[1] + h / 2], [w * h], [w / h]], dtype=float)


def x_to_box(x: np.ndarray) -> np.ndarray:
    """State ``x`` (7,) or (7, 1) → ``(x1, y1, x2, y2)`` (4,)."""
    u, v, s, r = (float(v) for v in np.asarray(x, dtype=float).reshape(-1)[:4])
    w = np.sqrt(max(s * r, 0.0))
    h = s / w if w > 0 else 0.0
    return np.array([u - w / 2, v - h / 2, u + w / 2, v + h / 2])


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Intersection over union of every box of ``a`` (N, 4) with every box of ``b``
    (M, 4), both ``(x1, y1, x2, y2)``; returns (N, M) in [0, 1]."""
    a = np.asarray(a, dtype=float).reshape(-1, 4)[:, None, :]
    b = np.asarray(b, dtype=float).reshape(-1, 4)[None, :, :]
    iw = np.clip(np.minimum(a[..., 2], b[..., 2]) - np.maximum(a[..., 0], b[..., 0]), 0, None)
    ih = np.clip(np.minimum(a[..., 3], b[..., 3]) - np.maximum(a[..., 1], b[..., 1]), 0, None)
    inter = iw * ih
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    area_b = (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1])
    union = area_a + area_b - inter
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def associate(
    dets: np.ndarray, preds: np.ndarray, min_iou: float
) -> tuple[list[tuple[int, int]], list[int], list[int]]:
    """Hungarian assignment maximising total IoU between detections (N, 4) and
    predicted track boxes (M, 4); pairs below ``min_iou`` are not matched.

    Returns:
        (matches as (detection, track) index pairs, unmatched detections, unmatched tracks).
    """
    if len(dets) == 0 or len(preds) == 0:
        return [], list(range(len(dets))), list(range(len(preds)))
    iou = iou_matrix(dets, preds)
    rows, cols = linear_sum_assignment(-iou)
    matches = [(int(d), int(t)) for d, t in zip(rows, cols, strict=True) if iou[d, t] >= min_iou]
    md, mt = {d for d, _ in matches}, {t for _, t in matches}
    return (
        matches,
        [d for d in range(len(dets)) if d not in md],
        [t for t in range(len(preds)) if t not in mt],
    )


class KalmanBoxTracker:
    """One target: state ``x = [u, v, s, r, u̇, v̇, ṡ]ᵀ`` (7, 1), constant velocity in
    centre and scale, constant aspect ratio; one step = one frame."""

    def __init__(self, box: np.ndarray, track_id: int) -> None:
        kf = KalmanFilter(dim_x=7, dim_z=4)
        kf.F = np.eye(7)  # (7, 7) state transition: position += velocity per frame
        kf.F[0, 4] = kf.F[1, 5] = kf.F[2, 6] = 1.0
        kf.H = np.eye(4, 7)  # (4, 7) measurement: u, v, s, r observed directly
        kf.R = np.diag([1.0, 1.0, 10.0, 10.0])  # (4, 4) measurement noise (px, px, px², 1)
        kf.P = np.eye(7) * 10.0  # (7, 7) initial covariance
        kf.P[4:, 4:] *= 1000.0  # unknown initial velocities
        kf.Q = np.eye(7)  # (7, 7) process noise per frame
        kf.Q[4:, 4:] *= 0.01
        kf.Q[6, 6] *= 0.01
        kf.x[:4] = box_to_z(box)  # (7, 1) state, velocities start at 0
        self.kf = kf
        self.id = track_id
        self.hits = 1  # measurements so far
        self.hit_streak = 1  # consecutive frames with a measurement
        self.time_since_update = 0  # frames since the last measurement

    def predict(self) -> np.ndarray:
        """Advance one frame; returns the predicted box (4,)."""
        if self.kf.x[2, 0] + self.kf.x[6, 0] <= 0:  # keep the area positive
            self.kf.x[6, 0] = 0.0
        self.kf.predict()
        if self.time_since_update > 0:
            self.hit_streak = 0
        self.time_since_update += 1
        return x_to_box(self.kf.x)

    def update(self, box: np.ndarray) -> None:
        """Correct with a measured box ``(x1, y1, x2, y2)``."""
        self.kf.update(box_to_z(box))
        self.time_since_update = 0
        self.hits += 1
        self.hit_streak += 1

    @property
    def box(self) -> np.ndarray:
        """The current state estimate as a box (4,)."""
        return x_to_box(self.kf.x)


@dataclass
class Sort:
    """The multi-target tracker. ``max_age``: frames a track survives without a
    measurement; ``min_hits``: consecutive measurements before a track is reported;
    ``min_iou``: the assignment gate."""

    max_age: int = 10
    min_hits: int = 3
    min_iou: float = 0.3
    tracks: list[KalmanBoxTracker] = field(default_factory=list)
    frame_count: int = 0
    next_id: int = 1

    def update(self, dets: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """One frame: ``dets`` (N, 4) boxes ``(x1, y1, x2, y2)``; returns the confirmed
        tracks measured in this frame as ``(id, box)``, ids from 1."""
        self.frame_count += 1
        dets = np.asarray(dets, dtype=float).reshape(-1, 4)
        preds = np.array([t.predict() for t in self.tracks]).reshape(-1, 4)
        ok = np.isfinite(preds).all(axis=1)
        self.tracks = [t for t, k in zip(self.tracks, ok, strict=True) if k]
        matches, new, _ = associate(dets, preds[ok], self.min_iou)
        for d, t in matches:
            self.tracks[t].update(dets[d])
        for d in new:
            self.tracks.append(KalmanBoxTracker(dets[d], self.next_id))
            self.next_id += 1
        self.tracks = [t for t in self.tracks if t.time_since_update <= self.max_age]
        return [
            (t.id, t.box)
            for t in self.tracks
            if t.time_since_update == 0
            and (t.hit_streak >= self.min_hits or self.frame_count <= self.min_hits)
        ]
