"""Resampling of irregularly sampled person trajectories to a fixed time step.

Paper §4: "the sequence is resampled at fixed time intervals (0.5 s) by fitting a
least-squared error line between every three consecutive positions". What is done here,
exactly:

1. Output times are ``τ_j = t[0] + j · dt`` for ``j = 0, 1, …`` while ``τ_j ≤ t[-1]``
   (no extrapolation past the last measurement).
2. For each ``τ_j`` the window of three consecutive measurements is centred on the
   measurement nearest in time to ``τ_j`` (index ``m``, clipped to ``1 … N−2`` at the
   ends), i.e. samples ``m−1, m, m+1``. Because ``m`` is the nearest sample, ``τ_j`` lies
   inside the window's time span: the line is interpolated, never extrapolated.
3. Through those three positions a straight line in time is fitted by ordinary least
   squares, separately for ``x(t) = x̄ + v_x (t − t̄)`` and ``y(t) = ȳ + v_y (t − t̄)``
   (``t̄, x̄, ȳ`` the window means), and evaluated at ``τ_j``.

Constant-velocity motion is therefore reproduced exactly, and measurement noise is
smoothed over three samples. With only two measurements the "line through the window"
is the line through both points (linear interpolation).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["RESAMPLE_STEP_S", "resample_trajectory"]

RESAMPLE_STEP_S = 0.5
"""Resampling period of the paper, seconds."""


def resample_trajectory(
    t: ArrayLike, xy: ArrayLike, dt: float = RESAMPLE_STEP_S
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Resample a trajectory every ``dt`` seconds with 3-point least-squares lines.

    Args:
        t: ``(N,)`` measurement times, seconds, strictly increasing (irregular spacing
            allowed), ``N ≥ 2``.
        xy: ``(N, 2)`` ground-plane positions, metres, world frame.
        dt: output period, seconds (paper: 0.5).

    Returns:
        ``(t_out, xy_out)``: ``(M,)`` times ``t[0] + j·dt`` (seconds) and ``(M, 2)``
        positions (metres, world frame), ``M = floor((t[-1] − t[0]) / dt) + 1``.

    Raises:
        ValueError: on shape mismatch, fewer than two samples, non-increasing or
            non-finite times, or non-positive ``dt``.
    """
    tt = np.asarray(t, dtype=np.float64)
    pp = np.asarray(xy, dtype=np.float64)
    if tt.ndim != 1 or pp.shape != (tt.size, 2):
        raise ValueError(f"expected t (N,) and xy (N, 2), got {tt.shape} and {pp.shape}")
    if tt.size < 2:
        raise ValueError("need at least two samples to resample")
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(pp))):
        raise ValueError("t and xy must be finite")
    if np.any(np.diff(tt) <= 0):
        raise ValueError("t must be strictly increasing")
    if not dt > 0:
        raise ValueError("dt must be positive")

    n = tt.size
    m_out = int(np.floor((tt[-1] - tt[0]) / dt + 1e-9)) + 1
    tau = tt[0] + dt * np.arange(m_out)

    if n == 2:
        w = (tau - tt[0]) / (tt[1] - tt[0])
        return tau, pp[0] + w[:, None] * (pp[1] - pp[0])

    # Nearest measurement to each output time.
    right = np.clip(np.searchsorted(tt, tau), 1, n - 1)
    left = right - 1
    nearest = np.where(tau - tt[left] <= tt[right] - tau, left, right)
    mid = np.clip(nearest, 1, n - 2)
    idx = mid[:, None] + np.array([-1, 0, 1])  # (M, 3) window indices

    tw = tt[idx]  # (M, 3)
    pw = pp[idx]  # (M, 3, 2)
    t_bar = tw.mean(axis=1)
    p_bar = pw.mean(axis=1)  # (M, 2)
    tc = tw - t_bar[:, None]
    slope = np.einsum("mi,mij->mj", tc, pw - p_bar[:, None, :]) / (tc**2).sum(axis=1)[:, None]
    return tau, p_bar + slope * (tau - t_bar)[:, None]
