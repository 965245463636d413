"""Calibrated pinhole camera model (OpenCV conventions), shared by every package.

World frame: metres, right-handed, ``z`` up, ground plane ``z = 0``.
Camera frame (OpenCV): ``x`` right, ``y`` down, ``z`` forward (optical axis).
Extrinsics map world to camera: ``X_cam = R @ X_world + t``.
Intrinsics ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels, with optional
lens distortion ``dist = (k1, k2, p1, p2, k3)`` (OpenCV's Brown–Conrady model).
Pixel coordinates: ``u`` right, ``v`` down, origin at the top-left corner of the
top-left pixel, so the centre of pixel (i, j) is at (j + 0.5, i + 0.5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def look_at_rotation(position: np.ndarray, target: np.ndarray) -> np.ndarray:
    """World→camera rotation R (3, 3) of a camera at ``position`` looking at ``target``.

    The camera's ``x`` axis stays horizontal (no roll), its ``y`` axis points
    downwards in the image.
    """
    position = np.asarray(position, dtype=float)
    z = np.asarray(target, dtype=float) - position
    n = np.linalg.norm(z)
    if n < 1e-9:
        raise ValueError("camera position and look_at coincide")
    z = z / n
    up = np.array([0.0, 0.0, 1.0])
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-6:  # looking straight down/up: pick world +x as image right
        x = np.array([1.0, 0.0, 0.0]) - z * z[0]
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z])  # rows are camera axes in world coordinates


@dataclass(frozen=True)
class PinholeCamera:
    """A calibrated camera.

    Attributes:
        name: sensor name (also the dataset folder).
        width, height: image size, px.
        fps: frame rate, Hz.
        K: (3, 3) intrinsic matrix, px.
        dist: (5,) distortion (k1, k2, p1, p2, k3).
        R: (3, 3) world→camera rotation.
        t: (3,) world→camera translation, m.
    """

    name: str
    width: int
    height: int
    fps: float
    K: np.ndarray
    dist: np.ndarray
    R: np.ndarray
    t: np.ndarray

    @classmethod
    def from_spec(cls, cam: Any) -> PinholeCamera:
        """Build from a :class:`scenarios.spec.Camera`."""
        pos = np.asarray(cam.position, dtype=float)
        R = look_at_rotation(pos, np.asarray(cam.look_at, dtype=float))
        cx = cam.cx if cam.cx is not None else cam.width / 2.0
        cy = cam.cy if cam.cy is not None else cam.height / 2.0
        K = np.array([[cam.fx, 0.0, cx], [0.0, cam.fy, cy], [0.0, 0.0, 1.0]])
        return cls(
            cam.name,
            cam.width,
            cam.height,
            float(cam.fps),
            K,
            np.asarray(cam.dist, dtype=float),
            R,
            -R @ pos,
        )

    @property
    def center(self) -> np.ndarray:
        """Camera centre in the world frame (3,), m."""
        return -self.R.T @ self.t

    @property
    def has_distortion(self) -> bool:
        return bool(np.any(self.dist != 0))

    # -- projection ---------------------------------------------------------------------

    def world_to_camera(self, X: np.ndarray) -> np.ndarray:
        """(N, 3) world points → (N, 3) camera-frame points."""
        return np.asarray(X, dtype=float) @ self.R.T + self.t

    def project(self, X: np.ndarray, distort: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Project world points.

        Args:
            X: (N, 3) world points, m.
            distort: apply the lens distortion.

        Returns:
            uv: (N, 2) pixel coordinates (meaningless where ``in_front`` is False).
            in_front: (N,) bool, the point is in front of the camera (z > 1 cm).
        """
        Xc = self.world_to_camera(np.atleast_2d(X))
        z = Xc[:, 2]
        in_front = z > 0.01
        zs = np.where(in_front, z, 1.0)
        xn = Xc[:, 0] / zs
        yn = Xc[:, 1] / zs
        if distort and self.has_distortion:
            xn, yn = self._distort(xn, yn)
        u = self.K[0, 0] * xn + self.K[0, 2]
        v = self.K[1, 1] * yn + self.K[1, 2]
        return np.stack([u, v], axis=1), in_front

    def _distort(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k1, k2, p1, p2, k3 = self.dist
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return xd, yd

    def undistort_pixels(self, uv: np.ndarray) -> np.ndarray:
        """(N, 2) distorted pixels → (N, 2) normalised undistorted image coordinates."""
        import cv2

        pts = np.asarray(uv, dtype=np.float64).reshape(-1, 1, 2)
        if not self.has_distortion:
            out = (pts[:, 0, :] - self.K[:2, 2]) / np.diag(self.K)[:2]
            return out
        return cv2.undistortPoints(pts, self.K, self.dist).reshape(-1, 2)

    def pixel_to_ground(self, uv: np.ndarray, z: float = 0.0) -> np.ndarray:
        """Back-project pixels onto the horizontal plane at height ``z``.

        Returns:
            (N, 2) world ``(x, y)``, m; NaN where the ray does not hit the plane in front.
        """
        n = self.undistort_pixels(uv)
        rays_c = np.concatenate([n, np.ones((len(n), 1))], axis=1)
        rays_w = rays_c @ self.R  # R.T @ ray for each row
        c = self.center
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (z - c[2]) / rays_w[:, 2]
        out = c[None, :2] + s[:, None] * rays_w[:, :2]
        out[~(s > 0)] = np.nan
        return out

    # -- interop ------------------------------------------------------------------------

    def opengl_pose(self) -> np.ndarray:
        """Camera-to-world pose (4, 4) in the OpenGL convention (y up, z backwards)."""
        T = np.eye(4)
        T[:3, :3] = self.R.T @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = self.center
        return T

    def to_dict(self) -> dict[str, Any]:
        """Calibration as stored in ``<sensor>/calibration.json``."""
        return {
            "name": self.name,
            "model": "pinhole-opencv",
            "width": self.width,
            "height": self.height,
            "fps": self.fps,
            "K": self.K.tolist(),
            "dist": self.dist.tolist(),
            "R": self.R.tolist(),
            "t": self.t.tolist(),
            "center_world": self.center.tolist(),
            "conventions": "X_cam = R @ X_world + t; camera x right, y down, z forward; "
            "world z up, ground z = 0; pixel centre of (row i, col j) is (j+0.5, i+0.5)",
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PinholeCamera:
        return cls(
            str(d["name"]),
            int(d["width"]),
            int(d["height"]),
            float(d["fps"]),
            np.asarray(d["K"], dtype=float),
            np.asarray(d["dist"], dtype=float),
            np.asarray(d["R"], dtype=float),
            np.asarray(d["t"], dtype=float),
        )

    def sees_floor_fraction(
        self, x_range: tuple[float, float], y_range: tuple[float, float], samples: int = 40
    ) -> float:
        """Fraction of a regular grid over the floor rectangle that lands in the image."""
        xs = np.linspace(*x_range, samples)
        ys = np.linspace(*y_range, samples)
        gx, gy = np.meshgrid(xs, ys)
        X = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
        uv, front = self.project(X, distort=False)
        inside = (
            front
            & (uv[:, 0] >= 0)
            & (uv[:, 0] < self.width)
            & (uv[:, 1] >= 0)
            & (uv[:, 1] < self.height)
        )
        return float(inside.mean())
