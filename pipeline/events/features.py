"""Physical features inferred from ground-plane trajectories (paper §3.1).

All positions are ground-plane metres in the world frame, times in seconds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage

__all__ = ["direction", "median_smooth", "pairwise_distance", "speed", "velocity"]


def median_smooth(values: ArrayLike, size: int = 5) -> np.ndarray:
    """Median filter along axis 0 with an odd window of ``size`` samples.

    ``values``: (N,) or (N, D) (e.g. D = 2 for x, y), each column filtered
    independently. Edges repeat the nearest sample (``scipy.ndimage`` mode
    "nearest"), so — unlike ``scipy.signal.medfilt``'s zero padding — a track is
    not pulled towards the origin at its ends; a monotone sequence is unchanged.
    ``size == 1`` returns a copy.
    """
    arr = np.asarray(values, dtype=float)
    if not isinstance(size, int | np.integer) or size < 1 or size % 2 == 0:
        raise ValueError(f"median window size must be a positive odd integer, got {size!r}")
    if arr.ndim not in (1, 2):
        raise ValueError(f"values must have shape (N,) or (N, D), got {arr.shape}")
    if size == 1 or arr.shape[0] == 0:
        return arr.copy()
    footprint = (size,) if arr.ndim == 1 else (size, 1)
    return ndimage.median_filter(arr, size=footprint, mode="nearest")


def velocity(xy: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Velocity (m/s) of shape (N, 2) by central differences of ``xy`` (N, 2) over ``t`` (N,).

    One-sided differences at the ends; a single sample gives zero velocity.
    """
    p = np.asarray(xy, dtype=float)
    tt = np.asarray(t, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or tt.shape != (p.shape[0],):
        raise ValueError(f"need xy (N, 2) and t (N,), got {p.shape} and {tt.shape}")
    if p.shape[0] < 2:
        return np.zeros_like(p)
    if np.any(np.diff(tt) <= 0):
        raise ValueError("t must be strictly increasing")
    return np.stack([np.gradient(p[:, 0], tt), np.gradient(p[:, 1], tt)], axis=1)


def speed(xy: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Speed (m/s), shape (N,)."""
    return np.hypot(*velocity(xy, t).T)


def direction(xy: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Heading (rad) in (−π, π], counter-clockwise from the world +x axis, shape (N,)."""
    v = velocity(xy, t)
    return np.arctan2(v[:, 1], v[:, 0])


def pairwise_distance(xy_a: ArrayLike, xy_b: ArrayLike) -> np.ndarray:
    """Euclidean distance (m) between two objects frame by frame.

    ``xy_a``, ``xy_b``: (F, 2) on the same frame grid, NaN where the object does
    not exist. Returns (F,) with +inf where either object is absent (an absent
    person is infinitely far from the luggage).
    """
    a = np.asarray(xy_a, dtype=float)
    b = np.asarray(xy_b, dtype=float)
    if a.shape != b.shape or a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"need two (F, 2) arrays of equal shape, got {a.shape} and {b.shape}")
    d = np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])
    return np.where(np.isnan(d), np.inf, d)
