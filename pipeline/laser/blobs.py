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

__all__ = ["BLOB_GAP_M", "Blob", "blob_of", "group_blobs", "make_blobs", "split_blob", "split_wide"]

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
        pushed: ``(n_points, 2)`` the pushed-back readings whose mean is ``centre``
            (None for blobs built by hand; such a blob cannot be split).
        points: ``(n_points, 2)`` the raw readings (None as ``pushed``).
    """

    centre: NDArray[np.float64]
    mean: NDArray[np.float64]
    n_points: int
    extent_m: float
    pushed: NDArray[np.float64] | None = None
    points: NDArray[np.float64] | None = None


def group_blobs(
    points: ArrayLike, gap_m: float = BLOB_GAP_M, gaps: ArrayLike | None = None
) -> NDArray[np.int64]:
    """Single-linkage labels of ``(N, 2)`` points: pairs closer than ``gap_m`` share a blob.

    With ``gaps`` (``(N,)`` metres, each ≥ ``gap_m``) two points are linked when closer
    than the larger of their two gaps (the range-adaptive gap of the module docstring).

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
    if gaps is None:
        g = np.full(n, float(gap_m))
    else:
        g = np.maximum(np.asarray(gaps, dtype=np.float64).reshape(-1), gap_m)
        if g.size != n:
            raise ValueError(f"gaps must be (N,) = ({n},), got {g.shape}")
    d = p[1:] - p[:-1]
    gp = np.maximum(g[1:], g[:-1])
    brk = (d[:, 0] ** 2 + d[:, 1] ** 2) >= gp * gp
    run = np.zeros(n, np.int64)
    np.cumsum(brk, out=run[1:])  # (N,) run id per point, non-decreasing
    n_runs = int(run[-1]) + 1
    if n_runs == 1:
        return run
    if n <= _DENSE_MAX:
        # dense pairwise test (cheaper than building a k-d tree for a few hundred points)
        dx = p[:, None, 0] - p[None, :, 0]
        dy = p[:, None, 1] - p[None, :, 1]
        gg = np.maximum(g[:, None], g[None, :])
        adj = dx * dx + dy * dy < gg * gg
        ii, jj = np.nonzero(adj)
        radj = np.zeros((n_runs, n_runs), dtype=bool)  # (R, R) run adjacency
        radj[run[ii], run[jj]] = True
    else:
        # query_pairs uses <= r; "less than gap" → shrink r by a hair.
        pairs = cKDTree(p).query_pairs(np.nextafter(g.max(), 0.0), output_type="ndarray")
        if pairs.size and gaps is not None:
            dd = p[pairs[:, 0]] - p[pairs[:, 1]]
            gg = np.maximum(g[pairs[:, 0]], g[pairs[:, 1]])
            pairs = pairs[(dd[:, 0] ** 2 + dd[:, 1] ** 2) < gg * gg]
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
    angle_step: float = 0.0,
    beam_gap_factor: float = 0.0,
) -> list[Blob]:
    """Group foreground points into blobs.

    Args:
        points: ``(N, 2)`` foreground readings, world frame, metres.
        origins: ``(N, 2)`` world position of the laser that measured each point.
        gap_m: blob gap (paper: 0.10 m).
        body_radius_m: push-back distance for the centre estimate (0 = surface mean).
        min_points: blobs with fewer readings are dropped (isolated noise).
        angle_step: the lasers' angular step between beams, radians.
        beam_gap_factor: range-adaptive gap ``max(gap_m, factor·r·angle_step)``
            (0 = fixed gap).

    Returns:
        Blobs in order of their first point.
    """
    p = np.asarray(points, dtype=np.float64)
    o = np.asarray(origins, dtype=np.float64)
    if o.shape != p.shape:
        raise ValueError("points and origins must have the same (N, 2) shape")
    ray = p - o
    norm = np.hypot(ray[:, 0], ray[:, 1]) if p.size else np.zeros(0)
    gaps = None
    if beam_gap_factor > 0 and angle_step > 0:
        gaps = np.maximum(gap_m, beam_gap_factor * angle_step * norm)
    labels = group_blobs(p, gap_m, gaps)
    if labels.size == 0:
        return []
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
    order = np.argsort(labels, kind="stable")
    cuts = np.cumsum(count)[:-1]
    pushed_of = np.split(pushed[order], cuts)
    points_of = np.split(p[order], cuts)
    return [
        Blob(centre[i], mean[i], int(count[i]), float(extent[i]), pushed_of[i], points_of[i])
        for i in range(k)
        if count[i] >= min_points
    ]


def blob_of(pushed: NDArray[np.float64], points: NDArray[np.float64]) -> Blob:
    """The blob of a subset of readings: ``pushed`` and raw ``points``, both ``(n, 2)``."""
    mean = points.mean(axis=0)
    extent = float(np.hypot(*(points - mean).T).max())
    return Blob(pushed.mean(axis=0), mean, int(points.shape[0]), extent, pushed, points)


def split_blob(blob: Blob, seeds: NDArray[np.float64], min_points: int = 2) -> list[Blob | None]:
    """Divide a blob among ``K`` predicted positions ``seeds (K, 2)``: every reading goes
    to the seed nearest its pushed point (Voronoi cells). Returns one blob per seed, None
    where a cell holds fewer than ``min_points`` readings. A blob without its readings
    (``pushed`` None) is returned whole for the nearest seed."""
    k = seeds.shape[0]
    if blob.pushed is None or blob.points is None:
        out: list[Blob | None] = [None] * k
        out[int(np.argmin(np.hypot(*(seeds - blob.centre).T)))] = blob
        return out
    d = np.hypot(
        blob.pushed[:, None, 0] - seeds[None, :, 0], blob.pushed[:, None, 1] - seeds[None, :, 1]
    )
    lab = np.argmin(d, axis=1)
    res: list[Blob | None] = []
    for j in range(k):
        m = lab == j
        res.append(blob_of(blob.pushed[m], blob.points[m]) if m.sum() >= min_points else None)
    return res


def split_wide(blob: Blob, max_extent_m: float, min_points: int = 2, depth: int = 2) -> list[Blob]:
    """Cut a blob wider than one person into parts: while its ``extent_m`` exceeds
    ``max_extent_m``, 2-means of its pushed points started from the two extreme readings
    along the principal axis (deterministic; at most ``2**depth`` parts). Parts with fewer
    than ``min_points`` readings are dropped."""
    if blob.extent_m <= max_extent_m or blob.pushed is None or blob.points is None or depth <= 0:
        return [blob]
    q = blob.pushed
    if q.shape[0] < 2 * min_points:
        return [blob]
    c = q - q.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    proj = c @ vt[0]
    seeds = np.stack([q[int(np.argmin(proj))], q[int(np.argmax(proj))]])
    lab = np.zeros(q.shape[0], np.int64)
    for _ in range(10):
        d = np.hypot(q[:, None, 0] - seeds[None, :, 0], q[:, None, 1] - seeds[None, :, 1])
        new = np.argmin(d, axis=1)
        if (new == 0).all() or (new == 1).all():
            return [blob]
        seeds = np.stack([q[new == 0].mean(axis=0), q[new == 1].mean(axis=0)])
        if np.array_equal(new, lab):
            break
        lab = new
    out: list[Blob] = []
    for j in range(2):
        m = lab == j
        if m.sum() >= min_points:
            out.extend(
                split_wide(blob_of(q[m], blob.points[m]), max_extent_m, min_points, depth - 1)
            )
    return out or [blob]
