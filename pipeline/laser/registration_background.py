"""Background-only scan matching of two lasers (no people, no pose prior).

The background points of two lasers (each in its own laser frame) are aligned by
point-to-line ICP — the normals of the target come from a PCA of its nearest neighbours
(:class:`scipy.spatial.cKDTree`), pairs farther than a shrinking gate are rejected, and
each step solves the linearised 3-DoF least-squares problem. As the relative pose is
unknown, ICP is started from several yaws (centroids aligned) and the result with the
largest inlier fraction (source points within ``inlier_m`` of the target) minus
``VIOLATION_WEIGHT`` × free-space violations (source points where the target laser sees
through) wins.

A symmetric room (a square yard with lasers in opposite corners, a corridor with a
laser at each end) makes this ambiguous: the mirror solution explains the walls as well
as the true one. :mod:`.registration` therefore uses it only for pairs of lasers that
share no people, and never trusts it alone; the inlier fraction of the winner and of
the runner-up are reported so the ambiguity is visible.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .scans import Pose2D, compose, transform_points

VIOLATION_WEIGHT = 5.0
"""Weight of free-space violations against inliers when scoring an alignment. In the
lab (three lasers, a nearly point-symmetric room) the true poses gave a violation sum
of 0.02 against 0.39–0.49 for the mirror solutions, whose inlier sums were higher
(3.5–3.7 vs 3.1–3.2)."""

__all__ = ["MatchResult", "match_scans", "pose_error"]


@dataclass(frozen=True)
class MatchResult:
    """Result of :func:`match_scans`.

    Attributes:
        pose: source frame → target frame.
        inlier_fraction: fraction of source points within ``inlier_m`` of the target.
        rms_m: RMS point-to-point distance of the inliers, metres.
        n_inliers: number of inlier source points.
        runner_up_fraction: best inlier fraction among starts that converged to a
            clearly different pose (> 0.3 m or > 5°); near ``inlier_fraction`` means
            the match is ambiguous.
    """

    pose: Pose2D
    inlier_fraction: float
    rms_m: float
    n_inliers: int
    runner_up_fraction: float


def _normals(points: NDArray[np.float64], tree: cKDTree, k: int = 6) -> NDArray[np.float64]:
    k = min(k, points.shape[0])
    _, idx = tree.query(points, k=k)
    nb = points[idx]  # (M, k, 2)
    c = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("mki,mkj->mij", c, c)
    _, vecs = np.linalg.eigh(cov)
    return vecs[:, :, 0]  # eigenvector of the smallest eigenvalue


def _icp(
    src: NDArray[np.float64],
    tgt: NDArray[np.float64],
    tree: cKDTree,
    normals: NDArray[np.float64],
    init: Pose2D,
    gates: Sequence[float],
    iters_per_gate: int,
) -> Pose2D:
    pose = init
    for gate in gates:
        for _ in range(iters_per_gate):
            p = transform_points(src, pose)
            d, j = tree.query(p, distance_upper_bound=gate)
            ok = np.isfinite(d)
            if ok.sum() < 6:
                break
            pp, q, n = p[ok], tgt[j[ok]], normals[j[ok]]
            # residual n·(p + dθ·perp(p) + dt − q); unknowns (dθ, dx, dy)
            a = np.stack([n[:, 1] * pp[:, 0] - n[:, 0] * pp[:, 1], n[:, 0], n[:, 1]], axis=1)
            b = -np.einsum("ij,ij->i", n, pp - q)
            h = a.T @ a + 1e-9 * np.eye(3)
            dth, dx, dy = np.linalg.solve(h, a.T @ b)
            step = Pose2D(float(dx), float(dy), float(dth))
            pose = compose(step, pose)
            if abs(dth) < 1e-6 and abs(dx) < 1e-5 and abs(dy) < 1e-5:
                break
    return pose


def match_scans(
    source: ArrayLike,
    target: ArrayLike,
    *,
    init: Pose2D | None = None,
    n_starts: int = 12,
    inlier_m: float = 0.05,
    gates: Sequence[float] = (2.0, 1.0, 0.5, 0.25, 0.1),
    iters_per_gate: int = 8,
    target_scan: tuple[ArrayLike, ArrayLike] | None = None,
    free_space_margin_m: float = 0.3,
) -> MatchResult:
    """Estimate the pose of the source frame in the target frame.

    Args:
        source, target: ``(M, 2)`` and ``(K, 2)`` background points, each in its own
            laser frame, metres.
        init: initial guess; None = global search over ``n_starts`` yaws (centroids
            aligned). With a guess, only that start is used.
        n_starts: number of evenly spaced starting yaws for the global search.
        inlier_m: inlier distance for scoring, metres.
        gates: successive correspondence gates of the ICP, metres.
        iters_per_gate: ICP iterations per gate.
        target_scan: optional ``(bearings (B,), background ranges (B,))`` of the target
            laser (evenly spaced bearings). With it, each start is scored by its inlier
            fraction minus ``VIOLATION_WEIGHT`` × its *free-space violation* fraction:
            source points that
            land where the target laser sees through (its background range on that
            bearing exceeds the point's range by more than ``free_space_margin_m``).
            This breaks the near-symmetries of rooms, where two lasers facing each
            other see almost the same scan.
    """
    src = np.asarray(source, dtype=np.float64)
    tgt = np.asarray(target, dtype=np.float64)
    if src.ndim != 2 or tgt.ndim != 2 or src.shape[0] < 6 or tgt.shape[0] < 6:
        raise ValueError("need at least 6 points in each scan")
    tree = cKDTree(tgt)
    normals = _normals(tgt, tree)
    if init is not None:
        starts = [init]
    else:
        cs, ct = src.mean(axis=0), tgt.mean(axis=0)
        starts = []
        for yaw in np.linspace(0.0, 2 * np.pi, n_starts, endpoint=False):
            c, s = np.cos(yaw), np.sin(yaw)
            rc = np.array([c * cs[0] - s * cs[1], s * cs[0] + c * cs[1]])
            starts.append(Pose2D(float(ct[0] - rc[0]), float(ct[1] - rc[1]), float(yaw)))
    results = []
    for st in starts:
        pose = _icp(src, tgt, tree, normals, st, gates, iters_per_gate)
        mapped = transform_points(src, pose)
        d, _ = tree.query(mapped)
        inl = d < inlier_m
        rms = float(np.sqrt(np.mean(d[inl] ** 2))) if inl.any() else float("inf")
        score = float(inl.mean())
        if target_scan is not None:
            score -= VIOLATION_WEIGHT * _violations(mapped, target_scan, free_space_margin_m)
        results.append((float(inl.mean()), rms, int(inl.sum()), pose, score))
    results.sort(key=lambda r: (-r[4], r[1]))
    best = results[0]
    runner = 0.0
    for r in results[1:]:
        dt, dyaw = pose_error(r[3], best[3])
        if dt > 0.3 or dyaw > np.radians(5.0):
            runner = r[0]
            break
    return MatchResult(best[3], best[0], best[1], best[2], runner)


def _violations(
    mapped: NDArray[np.float64], target_scan: tuple[ArrayLike, ArrayLike], margin: float
) -> float:
    """Fraction of points inside the target laser's observed free space."""
    b = np.asarray(target_scan[0], dtype=np.float64)
    r = np.asarray(target_scan[1], dtype=np.float64)
    rng = np.hypot(mapped[:, 0], mapped[:, 1])
    ang = np.arctan2(mapped[:, 1], mapped[:, 0])
    inc = (b[-1] - b[0]) / max(b.size - 1, 1)
    k = np.round((ang - b[0]) / inc).astype(np.int64)
    ok = (k >= 0) & (k < b.size)
    seen = np.where(np.isfinite(r), r, np.inf)
    bad = np.zeros(mapped.shape[0], dtype=bool)
    bad[ok] = seen[k[ok]] > rng[ok] + margin
    return float(bad.mean())


def pose_error(estimate: Pose2D, truth: Pose2D) -> tuple[float, float]:
    """``(translation error m, |yaw error| rad)`` between two poses."""
    dyaw = float(np.arctan2(np.sin(estimate.yaw - truth.yaw), np.cos(estimate.yaw - truth.yaw)))
    return float(np.hypot(estimate.x - truth.x, estimate.y - truth.y)), abs(dyaw)
