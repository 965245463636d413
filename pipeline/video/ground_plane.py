"""Image ↔ ground-plane mapping through a calibrated camera (paper §3.2) and smoothing.

Calibration dict (OpenCV convention)::

    {"width": px, "height": px, "fps": Hz,
     "K": 3×3 intrinsics, "dist": [k1, k2, p1, p2, k3],
     "R": 3×3 world→camera rotation, "t": 3 world→camera translation (m)}

``X_cam = R · X_world + t``; camera x right, y down, z forward; world z up,
ground plane ``z = 0``. World coordinates are metres.

An object's lowest point is taken at the bottom-centre of its image box and
is mapped to the ground by undistorting the pixel, back-projecting the ray
and intersecting it with ``z = 0``. Trajectories are then median-filtered.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.ndimage import median_filter

from pipeline.video.boxes import as_boxes

__all__ = ["GroundPlaneMapper", "away_offsets", "box_bottom_centres", "smooth_track"]


def box_bottom_centres(boxes: ArrayLike) -> NDArray[np.float64]:
    """Bottom-centre pixel ``(x + w/2, y + h)`` of each (N, 4) box: (N, 2) px."""
    b = as_boxes(boxes)
    return np.stack([b[:, 0] + b[:, 2] / 2.0, b[:, 1] + b[:, 3]], axis=1)


class GroundPlaneMapper:
    """Pixel ↔ world-ground mapping for one calibrated camera.

    Attributes:
        K: (3, 3) intrinsics. dist: (5,) distortion. R: (3, 3), t: (3,) world→camera.
        centre: (3,) camera centre in world metres, ``−Rᵀ t``.
    """

    def __init__(self, calibration: Mapping[str, Any]) -> None:
        self.K = np.asarray(calibration["K"], dtype=np.float64).reshape(3, 3)
        self.dist = np.asarray(calibration.get("dist", np.zeros(5)), dtype=np.float64).reshape(-1)
        self.R = np.asarray(calibration["R"], dtype=np.float64).reshape(3, 3)
        self.t = np.asarray(calibration["t"], dtype=np.float64).reshape(3)
        self.width = int(calibration.get("width", 0))
        self.height = int(calibration.get("height", 0))
        if not np.allclose(self.R @ self.R.T, np.eye(3), atol=1e-6):
            raise ValueError("R is not a rotation matrix")
        self.centre = -self.R.T @ self.t
        self._rvec, _ = cv2.Rodrigues(self.R)

    def pixels_to_rays(self, pixels: ArrayLike) -> NDArray[np.float64]:
        """World-frame ray directions (N, 3) (not normalised) of (N, 2) distorted pixels."""
        px = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
        if len(px) == 0:
            return np.zeros((0, 3))
        if np.any(self.dist != 0):
            crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
            norm = cv2.undistortPointsIter(px, self.K, self.dist, None, None, crit)
        else:
            norm = cv2.undistortPoints(px, self.K, self.dist)
        norm = norm.reshape(-1, 2)
        rays_cam = np.concatenate([norm, np.ones((len(norm), 1))], axis=1)
        return rays_cam @ self.R  # row-wise Rᵀ · d

    def image_to_ground(self, pixels: ArrayLike, z: float = 0.0) -> NDArray[np.float64]:
        """Map (N, 2) pixels to world (x, y), (N, 2) metres, on the horizontal plane at
        height ``z`` (m; 0 = the ground plane): the ground position of the points at
        that height the pixels see.

        Rays that are parallel to the plane or hit it behind the camera
        (pixels at or above the horizon) give NaN.
        """
        d = self.pixels_to_rays(pixels)
        c = self.centre
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (float(z) - c[2]) / d[:, 2]
        xy = c[None, :2] + s[:, None] * d[:, :2]
        bad = ~np.isfinite(s) | (s <= 0)
        xy[bad] = np.nan
        return xy

    def boxes_to_ground(self, boxes: ArrayLike) -> NDArray[np.float64]:
        """Ground position (N, 2) metres of the bottom-centre of (N, 4) boxes."""
        return self.image_to_ground(box_bottom_centres(boxes))

    def world_to_image(self, points: ArrayLike) -> NDArray[np.float64]:
        """Project world points to (distorted) pixels.

        Args:
            points: (N, 2) ground points (z = 0) or (N, 3) world points, metres.

        Returns:
            (N, 2) pixels. Points behind the camera give NaN.
        """
        p = np.asarray(points, dtype=np.float64)
        if p.ndim == 1:
            p = p[None]
        if p.shape[1] == 2:
            p = np.concatenate([p, np.zeros((len(p), 1))], axis=1)
        if len(p) == 0:
            return np.zeros((0, 2))
        z_cam = p @ self.R[2] + self.t[2]
        px, _ = cv2.projectPoints(p.reshape(-1, 1, 3), self._rvec, self.t, self.K, self.dist)
        px = px.reshape(-1, 2)
        px[z_cam <= 0] = np.nan
        return px


def smooth_track(xy: ArrayLike, size: int = 5) -> NDArray[np.float64]:
    """Median-filter a trajectory along time (paper: removes abrupt changes).

    Args:
        xy: (T, D) positions (e.g. ground-plane metres), one row per frame.
        size: odd window length in frames.

    Returns:
        (T, D) filtered positions; each coordinate is filtered independently,
        edges use the nearest value.
    """
    if size < 1 or size % 2 == 0:
        raise ValueError("size must be a positive odd integer")
    arr = np.asarray(xy, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if len(arr) == 0:
        return arr.copy()
    return median_filter(arr, size=(size, 1), mode="nearest")


def away_offsets(
    frames: ArrayLike,
    xy: ArrayLike,
    centre: ArrayLike,
    base_m: float,
    facing_away_m: float = 0.0,
    fps: float = 25.0,
    window_s: float = 0.5,
    min_speed: float = 0.3,
) -> NDArray[np.float64]:
    """(T, 2) displacements (m) moving a person's box-bottom ground points ``xy`` (T, 2)
    at ``frames`` (T,) away from the camera (ground position ``centre``, first two
    coordinates used), to the point under the body centre.

    The bottom of a person's box is the point of the feet nearest the camera. Facing
    the camera or across its view that is the toes, ``base_m`` in front of the body
    centre; walking (or standing, after walking) away from it, it is the heel,
    nearer the body centre: the offset is ``base_m − facing_away_m · max(0, cos φ)``,
    φ the angle between the direction of motion and the away-from-camera direction.
    The motion is the displacement over ``± window_s / 2`` (clipped at the ends); where
    the speed is below ``min_speed`` (m/s) the last moving direction is kept (a person
    who stops keeps facing the way they walked), and before any motion φ = 90°.
    """
    f = np.asarray(frames, dtype=float).reshape(-1)
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    away = p - np.asarray(centre, dtype=float).reshape(-1)[None, :2]
    away /= np.maximum(np.linalg.norm(away, axis=1, keepdims=True), 1e-9)
    offset = np.full(len(p), float(base_m))
    if facing_away_m and len(p) > 1:
        half = max(window_s * fps / 2.0, 1.0)
        lo = np.searchsorted(f, f - half, side="left")
        hi = np.searchsorted(f, f + half, side="right") - 1
        dt = np.maximum(f[hi] - f[lo], 1e-9) / fps
        v = (p[hi] - p[lo]) / dt[:, None]
        speed = np.linalg.norm(v, axis=1)
        moving = (speed >= min_speed) & (hi > lo)
        cos = np.where(moving, (v * away).sum(axis=1) / np.maximum(speed, 1e-9), np.nan)
        idx = np.where(moving, np.arange(len(p)), -1)
        last = np.maximum.accumulate(idx)  # the last moving sample so far (−1: none yet)
        cos = np.where(last >= 0, cos[np.maximum(last, 0)], 0.0)
        offset = offset - facing_away_m * np.clip(cos, 0.0, 1.0)
    return away * offset[:, None]
