"""Blobs: groups of foreground readings less than 10 cm apart (paper §3, world frame).

All foreground points of one time step, from every laser, are merged in the world frame
and grouped by single linkage: two points belong to the same blob when a chain of
points each less than ``gap_m`` (paper: 0.10 m) from the next joins them. Grouping is
done with :class:`scipy.spatial.cKDTree` pair queries and label propagation.

A laser sees only the near side of a person, so the mean of a blob's surface points is
biased towards the laser. Each blob also carries a *centre* estimate: every point is
pushed away from the laser that measured it, along its beam, by ``body_radius_m``
(≈ the radius of a torso at waist height), and the pushed points are averaged. For a
circular cross-section of radius ``R`` seen over a half-angle ``φ`` the surface mean lies
``R·sinφ/φ`` short of the centre, the pushed mean ``R·(1 − sinφ/φ)`` beyond it — at most
``R·(1 − 2/π) ≈ 0.36 R`` for a visible half circle; with lasers on opposite sides the
overshoots cancel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

__all__ = ["BLOB_GAP_M", "Blob", "group_blobs", "make_blobs"]

BLOB_GAP_M = 0.10
"""Maximum gap between readings of one blob, metres (paper §3)."""

_DENSE_MAX = 400


@dataclass(frozen=True)
class Blob:
    """One blob of foreground readings (world frame, metres).

    Attributes:
        centre: ``(2,)`` estimated object centre (surface points pushed back by the
            body radius along their beams, averaged).
        mean: ``(2,)`` mean of the raw surface points.
        n_points: number of readings.
        extent_m: largest distance of a reading from ``mean``.
    """

    centre: NDArray[np.float64]
    mean: NDArray[np.float64]
    n_points: int
    extent_m: float


def group_blobs(points: ArrayLike, gap_m: float = BLOB_GAP_M) -> NDArray[np.int64]:
    """Single-linkage labels of ``(N, 2)`` points: pairs closer than ``gap_m`` share a blob.

    Consecutive points closer than the gap (the common case for the beams of one laser
    crossing one surface) are first chained into runs in a vectorised pass; runs with a
    close pair of points (a dense distance test for up to 400 points, a k-d tree
    beyond) are then joined by min-label propagation until stable.

    Returns:
        ``(N,)`` labels ``0 … K−1`` in order of each blob's first point.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must be (N, 2), got {p.shape}")
    n = p.shape[0]
    if n == 0:
        return np.zeros(0, np.int64)
    if not gap_m > 0:
        raise ValueError("gap_m must be positive")
    d = p[1:] - p[:-1]
    brk = (d[:, 0] ** 2 + d[:, 1] ** 2) >= gap_m * gap_m
    run = np.zeros(n, np.int64)
    np.cumsum(brk, out=run[1:])  # (N,) run id per point, non-decreasing
    n_runs = int(run[-1]) + 1
    if n_runs == 1:
        return run
    if n <= _DENSE_MAX:
        # dense pairwise test (cheaper than building a k-d tree for a few hundred points)
        dx = p[:, None, 0] - p[None, :, 0]
        dy = p[:, None, 1] - p[None, :, 1]
        adj = dx * dx + dy * dy < gap_m * gap_m
        ii, jj = np.nonzero(adj)
        radj = np.zeros((n_runs, n_runs), dtype=bool)  # (R, R) run adjacency
        radj[run[ii], run[jj]] = True
    else:
        # query_pairs uses <= r; "less than gap" → shrink r by a hair.
        pairs = cKDTree(p).query_pairs(np.nextafter(gap_m, 0.0), output_type="ndarray")
        radj = np.eye(n_runs, dtype=bool)
        if pairs.size:
            rp = run[pairs]
            radj[rp[:, 0], rp[:, 1]] = True
            radj[rp[:, 1], rp[:, 0]] = True
    # label of a run = smallest run id of its component (= the run of its first point)
    lab = np.arange(n_runs)
    while True:
        new = np.where(radj, lab[None, :], n_runs).min(axis=1)
        new = new[new]  # pointer jumping
        if np.array_equal(new, lab):
            break
        lab = new
    # components are numbered by their smallest run = the run of their first point
    lab_pts = lab[run]
    used = np.zeros(n_runs, dtype=bool)
    used[lab] = True
    rank = np.cumsum(used) - 1
    return rank[lab_pts].astype(np.int64)


def make_blobs(
    points: ArrayLike,
    origins: ArrayLike,
    *,
    gap_m: float = BLOB_GAP_M,
    body_radius_m: float = 0.12,
    min_points: int = 2,
) -> list[Blob]:
    """Group foreground points into blobs.

    Args:
        points: ``(N, 2)`` foreground readings, world frame, metres.
        origins: ``(N, 2)`` world position of the laser that measured each point.
        gap_m: blob gap (paper: 0.10 m).
        body_radius_m: push-back distance for the centre estimate (0 = surface mean).
        min_points: blobs with fewer readings are dropped (isolated noise).

    Returns:
        Blobs in order of their first point.
    """
    p = np.asarray(points, dtype=np.float64)
    o = np.asarray(origins, dtype=np.float64)
    if o.shape != p.shape:
        raise ValueError("points and origins must have the same (N, 2) shape")
    labels = group_blobs(p, gap_m)
    if labels.size == 0:
        return []
    ray = p - o
    norm = np.hypot(ray[:, 0], ray[:, 1])
    pushed = p + body_radius_m * ray / np.maximum(norm, 1e-9)[:, None]
    k = int(labels.max()) + 1
    count = np.bincount(labels, minlength=k)
    mean = np.stack([np.bincount(labels, p[:, j], k) for j in range(2)], axis=1) / count[:, None]
    centre = (
        np.stack([np.bincount(labels, pushed[:, j], k) for j in range(2)], axis=1) / count[:, None]
    )
    dev = np.hypot(*(p - mean[labels]).T)
    extent = np.zeros(k)
    np.maximum.at(extent, labels, dev)
    return [
        Blob(centre[i], mean[i], int(count[i]), float(extent[i]))
        for i in range(k)
        if count[i] >= min_points
    ]
