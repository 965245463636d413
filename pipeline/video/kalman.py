"""Constant-velocity Kalman filter on an image box (centre and size).

State, measurement and noise follow filterpy's textbook names. One time step
is one video frame (dt = 1 frame), so velocities are in px/frame.
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter
from numpy.typing import NDArray

from pipeline.config_model import NonNegFloat, PosFloat, config_dataclass
from pipeline.video.boxes import Box

__all__ = ["BoxKalman", "BoxKalmanParams"]


@config_dataclass
class BoxKalmanParams:
    """Noise parameters (standard deviations) of :class:`BoxKalman`.

    Attributes:
        meas_pos_std: measurement noise of the box centre, px.
        meas_size_std: measurement noise of the box width/height, px.
        accel_pos_std: process noise (white acceleration) of the centre, px/frame².
        accel_size_std: process noise of the size, px/frame².
        init_vel_std: initial uncertainty of every velocity, px/frame.
    """

    meas_pos_std: PosFloat = 2.0
    meas_size_std: PosFloat = 4.0
    accel_pos_std: NonNegFloat = 1.0
    accel_size_std: NonNegFloat = 0.5
    init_vel_std: NonNegFloat = 10.0


class BoxKalman:
    """filterpy ``KalmanFilter`` with a constant-velocity model on (cx, cy, w, h).

    Matrices (dim_x = 8, dim_z = 4):

    * ``x`` (8, 1): state ``[cx, cy, w, h, vcx, vcy, vw, vh]`` — box centre and
      size in px, and their rates in px/frame.
    * ``P`` (8, 8): state covariance (px², px²/frame², …).
    * ``F`` (8, 8): state transition, ``x_{k+1} = F x_k``: positions += velocities·dt.
    * ``H`` (4, 8): measurement function, picks ``[cx, cy, w, h]`` out of ``x``.
    * ``R`` (4, 4): measurement noise covariance (px²), diagonal.
    * ``Q`` (8, 8): process noise covariance — discrete white-noise acceleration
      per coordinate, coupling each position with its velocity.
    """

    def __init__(self, box: Box, params: BoxKalmanParams | None = None) -> None:
        p = params or BoxKalmanParams()
        self.params = p
        dt = 1.0
        kf = KalmanFilter(dim_x=8, dim_z=4)
        kf.F = np.eye(8)
        kf.F[:4, 4:] = np.eye(4) * dt
        kf.H = np.zeros((4, 8))
        kf.H[:, :4] = np.eye(4)
        meas_var = np.array([p.meas_pos_std, p.meas_pos_std, p.meas_size_std, p.meas_size_std])
        kf.R = np.diag(meas_var**2)
        accel_var = (
            np.array([p.accel_pos_std, p.accel_pos_std, p.accel_size_std, p.accel_size_std]) ** 2
        )
        q = np.zeros((8, 8))
        # Piecewise white acceleration: [[dt^4/4, dt^3/2], [dt^3/2, dt^2]] * var per coordinate.
        q[:4, :4] = np.diag(accel_var * dt**4 / 4.0)
        q[:4, 4:] = np.diag(accel_var * dt**3 / 2.0)
        q[4:, :4] = np.diag(accel_var * dt**3 / 2.0)
        q[4:, 4:] = np.diag(accel_var * dt**2)
        kf.Q = q
        kf.P = np.diag(np.concatenate([meas_var**2, np.full(4, p.init_vel_std**2)]))
        kf.x = np.zeros((8, 1))
        kf.x[:4, 0] = self.box_to_z(box)
        self.kf = kf

    @staticmethod
    def box_to_z(box: Box) -> NDArray[np.float64]:
        """(x, y, w, h) → measurement ``[cx, cy, w, h]`` (4,)."""
        x, y, w, h = (float(v) for v in box)
        return np.array([x + w / 2.0, y + h / 2.0, w, h])

    def predict(self) -> Box:
        """Advance one frame; returns the predicted box (x, y, w, h)."""
        self.kf.predict()
        self._clamp_size()
        return self.box

    def update(self, box: Box, r_scale: float = 1.0) -> Box:
        """Correct with a measured box; ``r_scale`` multiplies ``R`` (less trusted > 1)."""
        self.kf.update(self.box_to_z(box), R=self.kf.R * float(r_scale))
        self._clamp_size()
        return self.box

    def _clamp_size(self) -> None:
        self.kf.x[2, 0] = max(self.kf.x[2, 0], 1.0)
        self.kf.x[3, 0] = max(self.kf.x[3, 0], 1.0)

    @property
    def box(self) -> Box:
        """Current state as (x, y, w, h), px."""
        cx, cy, w, h = (float(v) for v in self.kf.x[:4, 0])
        return (cx - w / 2.0, cy - h / 2.0, w, h)

    @property
    def velocity(self) -> tuple[float, float]:
        """Centre velocity (vx, vy), px/frame."""
        return float(self.kf.x[4, 0]), float(self.kf.x[5, 0])
