"""Camera geometry from a vigil ``<cam>/calibration.json``: pixels ↔ ground plane.

Conventions (documented in the file itself): ``X_cam = R X_world + t``; OpenCV camera
axes (x right, y down, z forward); world metres, z up, ground plane z = 0; the pixel
(row i, column j) covers [j, j+1) × [i, i+1), so its centre is (j + 0.5, i + 0.5).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np


@dataclass(frozen=True)
class Camera:
    """Intrinsics ``K`` (3, 3), distortion ``dist`` (5,) = k1 k2 p1 p2 k3, rotation
    ``R`` (3, 3) and translation ``t`` (3,) world → camera."""

    name: str
    K: np.ndarray
    dist: np.ndarray
    R: np.ndarray
    t: np.ndarray
    fps: float

    @classmethod
    def load(cls, path: Path) -> Camera:
        """Read a calibration JSON file."""
        c = json.loads(Path(path).read_text())
        return cls(
            name=str(c["name"]),
            K=np.asarray(c["K"], dtype=float).reshape(3, 3),
            dist=np.asarray(c["dist"], dtype=float).reshape(-1),
            R=np.asarray(c["R"], dtype=float).reshape(3, 3),
            t=np.asarray(c["t"], dtype=float).reshape(3),
            fps=float(c.get("fps", 25.0)),
        )

    @property
    def centre(self) -> np.ndarray:
        """Camera centre in world coordinates (3,): ``C = −Rᵀ t``."""
        return -self.R.T @ self.t

    def to_ground(self, uv: np.ndarray) -> np.ndarray:
        """Back-project pixels ``uv`` (N, 2) onto the ground plane z = 0.

        Returns:
            (N, 2) world x, y in metres; NaN where the ray does not hit the ground
            in front of the camera.
        """
        uv = np.asarray(uv, dtype=float).reshape(-1, 1, 2)
        if len(uv) == 0:
            return np.zeros((0, 2))
        xn = cv2.undistortPoints(uv, self.K, self.dist).reshape(-1, 2)  # normalised
        rays = self.R.T @ np.column_stack([xn, np.ones(len(xn))]).T  # (3, N) world
        c = self.centre
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = -c[2] / rays[2]
        xy = c[:2, None] + lam * rays[:2]
        xy[:, ~(lam > 0)] = np.nan
        return xy.T

    def project(self, xyz: np.ndarray) -> np.ndarray:
        """World points (N, 3) → pixels (N, 2) (with distortion)."""
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        rvec, _ = cv2.Rodrigues(self.R)
        uv, _ = cv2.projectPoints(xyz, rvec, self.t, self.K, self.dist)
        return uv.reshape(-1, 2)

    def expected_height_px(self, foot_uv: np.ndarray, height_m: float) -> np.ndarray:
        """Image height (px) of an upright ``height_m`` person standing at each foot
        pixel (N, 2); NaN where the foot is not on the ground."""
        xy = self.to_ground(foot_uv)
        ok = np.isfinite(xy).all(axis=1)
        out = np.full(len(xy), np.nan)
        if ok.any():
            foot = np.column_stack([xy[ok], np.zeros(ok.sum())])
            head = foot + np.array([0.0, 0.0, height_m])
            out[ok] = self.project(foot)[:, 1] - self.project(head)[:, 1]
        return out
