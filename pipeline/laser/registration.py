"""Relative laser poses from the static background (paper §3: lasers in one frame).

The paper registers its lasers with mesh relaxation (Howard et al. 2001): pairwise
constraints between sensors are relaxed into one consistent set of poses. Here:

1. **Pairwise scan matching** (:func:`match_scans`): the background points of two
   lasers (each in its own laser frame) are aligned by point-to-line ICP — the
   normals of the target come from a PCA of its nearest neighbours
   (:class:`scipy.spatial.cKDTree`), pairs farther than a shrinking gate are
   rejected, and each step solves the linearised 3-DoF least-squares problem. As the
   lasers' relative pose is unknown, ICP is started from several yaws (with the
   centroids aligned) and the result with the largest inlier fraction (source points
   within ``inlier_m`` of the target after alignment) minus free-space violations
   (source points where the target laser sees through) wins.
2. **Relaxation** (:func:`relax_poses`): every pair of lasers gives a constraint
   ``T_ij ≈ T_i⁻¹ T_j`` weighted by its inlier count; a constraint that disagrees with
   the spanning tree of the others (a wrong match) is dropped, and the poses of all
   lasers but the anchor are found by nonlinear least squares
   (``scipy.optimize.least_squares``). With two lasers this is the single pairwise
   estimate.

Scans alone cannot fix the world frame, so the anchor laser (the first) keeps its
stored pose; every other laser's estimate is compared with its stored pose in
:func:`registration_report`.

A symmetric room (or a long featureless corridor) makes the matching ambiguous; the
inlier fraction of the winning start and of the runner-up are reported so ambiguity is
visible rather than silent.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from .scans import Pose2D, compose, invert, transform_points

VIOLATION_WEIGHT = 5.0
"""Weight of free-space violations against inliers when scoring an alignment. In the
lab (three lasers, a nearly point-symmetric room) the true poses gave a violation sum
of 0.02 against 0.39–0.49 for the mirror solutions, whose inlier sums were higher
(3.5–3.7 vs 3.1–3.2)."""

__all__ = [
    "MatchResult",
    "match_scans",
    "pose_error",
    "registration_report",
    "relax_poses",
]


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


def _vec(p: Pose2D) -> NDArray[np.float64]:
    return np.array([p.x, p.y, p.yaw])


def _tree(
    n: int, edges: Sequence[tuple[int, int, Pose2D, float]], anchor: Pose2D
) -> dict[int, Pose2D]:
    """Poses along a maximum-weight spanning tree grown from laser 0 (Prim)."""
    poses: dict[int, Pose2D] = {0: anchor}
    order = sorted(edges, key=lambda c: -c[3])
    grown = True
    while grown and len(poses) < n:
        grown = False
        for i, j, t, _ in order:
            if i in poses and j not in poses:
                poses[j] = compose(poses[i], t)
                grown = True
                break
            if j in poses and i not in poses:
                poses[i] = compose(poses[j], invert(t))
                grown = True
                break
    return poses


def _consistent(
    poses: dict[int, Pose2D], c: tuple[int, int, Pose2D, float], tol_m: float, tol_rad: float
) -> bool:
    i, j, t, _ = c
    if i not in poses or j not in poses:
        return False
    dt, dyaw = pose_error(compose(invert(poses[i]), poses[j]), t)
    return dt < tol_m and dyaw < tol_rad


def relax_poses(
    n: int,
    constraints: Sequence[tuple[int, int, Pose2D, float]],
    anchor: Pose2D,
    *,
    tol_m: float = 0.2,
    tol_deg: float = 3.0,
    score_fn: Callable[[dict[int, Pose2D]], float] | None = None,
) -> list[Pose2D]:
    """Consistent world poses of ``n`` lasers from pairwise constraints.

    Robust to a wrong pairwise match (e.g. a symmetric-room ambiguity): spanning trees
    grown from all constraints and from all constraints but one are tried; the tree
    under which the most constraints agree (within ``tol_m`` / ``tol_deg``; ties: the
    larger agreeing weight — or, given ``score_fn``, the larger score of the tree's
    poses, e.g. the joint scan consistency of all lasers) wins, and only the agreeing
    constraints enter the final weighted least-squares relaxation.

    Args:
        n: number of lasers; laser 0 is the anchor.
        constraints: ``(i, j, T_ij, weight)``: ``T_ij`` maps laser j's frame to laser
            i's frame; weight > 0 (e.g. the inlier count).
        anchor: world pose of laser 0 (kept fixed).

    Returns:
        ``n`` world poses. Lasers not connected to the anchor keep ``anchor``'s pose
        (and should be treated as unregistered).
    """
    tol_rad = float(np.radians(tol_deg))
    subsets = [list(constraints)] + [
        [c for k, c in enumerate(constraints) if k != drop] for drop in range(len(constraints))
    ]
    best_key: tuple[int, int, float] | None = None
    poses: dict[int, Pose2D] = {0: anchor}
    agree: list[tuple[int, int, Pose2D, float]] = []
    for sub in subsets:
        cand = _tree(n, sub, anchor)
        ok = [c for c in constraints if _consistent(cand, c, tol_m, tol_rad)]
        key = (
            len(cand),
            len(ok) if score_fn is None else 0,
            sum(c[3] for c in ok) if score_fn is None else score_fn(cand),
        )
        if best_key is None or key > best_key:
            best_key, poses, agree = key, cand, ok
    free = [k for k in range(1, n) if k in poses]
    if not free or len(agree) < len(free) + 1:
        return [poses.get(k, anchor) for k in range(n)]

    index = {k: m for m, k in enumerate(free)}

    def get(theta: NDArray[np.float64], k: int) -> Pose2D:
        if k == 0:
            return anchor
        m = index[k]
        return Pose2D(*theta[3 * m : 3 * m + 3])

    def residuals(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        out = []
        for i, j, t, w in agree:
            pred = compose(invert(get(theta, i)), get(theta, j))
            e = _vec(pred) - _vec(t)
            e[2] = np.arctan2(np.sin(e[2]), np.cos(e[2]))
            out.append(np.sqrt(w) * e)
        return np.concatenate(out)

    x0 = np.concatenate([_vec(poses[k]) for k in free])
    sol = least_squares(residuals, x0)
    return [anchor if k == 0 else get(sol.x, k) if k in index else anchor for k in range(n)]


def _joint_score(
    poses: dict[int, Pose2D],
    backgrounds: Sequence[NDArray[np.float64]],
    scans: Sequence[tuple[ArrayLike, ArrayLike]],
    inlier_m: float,
) -> float:
    """Σ over ordered laser pairs of inlier fraction − ``VIOLATION_WEIGHT`` × free-space
    violation fraction."""
    total = 0.0
    for i, pi in poses.items():
        tree = cKDTree(backgrounds[i])
        for j, pj in poses.items():
            if i == j:
                continue
            mapped = transform_points(backgrounds[j], compose(invert(pi), pj))
            d, _ = tree.query(mapped)
            viol = _violations(mapped, scans[i], 0.3)
            total += float((d < inlier_m).mean()) - VIOLATION_WEIGHT * viol
    return total


def _pairwise_matches(
    backgrounds: Sequence[NDArray[np.float64]],
    stored: Sequence[Pose2D],
    names: Sequence[str],
    n_starts: int,
    inlier_m: float,
    scans: Sequence[tuple[ArrayLike, ArrayLike]] | None,
) -> tuple[list[dict], list[tuple[int, int, Pose2D, float]]]:
    """Match every pair ``i < j`` of lasers' background points.

    Returns:
        ``(pair report entries, relaxation constraints (i, j, pose of j in i, weight))``;
        only matches with at least 6 inliers become constraints.
    """
    n = len(backgrounds)
    pairs = []
    constraints = []
    for i in range(n):
        for j in range(i + 1, n):
            try:
                m = match_scans(
                    backgrounds[j],
                    backgrounds[i],
                    n_starts=n_starts,
                    inlier_m=inlier_m,
                    target_scan=None if scans is None else scans[i],
                )
            except ValueError as exc:
                pairs.append({"pair": [names[i], names[j]], "error": str(exc)})
                continue
            truth_ij = compose(invert(stored[i]), stored[j])
            dt, dyaw = pose_error(m.pose, truth_ij)
            pairs.append(
                {
                    "pair": [names[i], names[j]],
                    "estimate": m.pose.as_dict(),
                    "truth": truth_ij.as_dict(),
                    "translation_error_m": dt,
                    "yaw_error_deg": float(np.degrees(dyaw)),
                    "inlier_fraction": m.inlier_fraction,
                    "runner_up_inlier_fraction": m.runner_up_fraction,
                    "rms_m": m.rms_m,
                    "n_inliers": m.n_inliers,
                }
            )
            if m.n_inliers >= 6:
                constraints.append((i, j, m.pose, float(m.n_inliers)))
    return pairs, constraints


def _laser_entries(
    n: int, est: Sequence[Pose2D], stored: Sequence[Pose2D], names: Sequence[str]
) -> list[dict]:
    """Report entries of lasers ``0..n-1``: estimated and stored pose, translation (m)
    and yaw (deg) errors."""
    lasers = []
    for k in range(n):
        dt, dyaw = pose_error(est[k], stored[k])
        lasers.append(
            {
                "name": names[k],
                "anchor": k == 0,
                "estimated": est[k].as_dict(),
                "stored": stored[k].as_dict(),
                "translation_error_m": dt,
                "yaw_error_deg": float(np.degrees(dyaw)),
            }
        )
    return lasers


def registration_report(
    backgrounds: Sequence[NDArray[np.float64]],
    stored: Sequence[Pose2D],
    names: Sequence[str],
    *,
    n_starts: int = 12,
    inlier_m: float = 0.05,
    scans: Sequence[tuple[ArrayLike, ArrayLike]] | None = None,
) -> tuple[list[Pose2D], dict]:
    """Estimate all laser poses from their background points and compare with the stored.

    Args:
        backgrounds: per laser ``(M_i, 2)`` background points in its laser frame.
        stored: per laser stored world pose (laser 0 is the anchor).
        names: laser names.
        scans: optional per laser ``(bearings, background ranges)`` for the free-space
            check of :func:`match_scans`.

    Returns:
        ``(estimated poses, report dict)`` — the report holds, per pair, the match's
        inlier fraction, RMS and runner-up, and per laser the estimated and stored pose
        and the translation (m) and yaw (deg) errors.
    """
    n = len(backgrounds)
    pairs, constraints = _pairwise_matches(backgrounds, stored, names, n_starts, inlier_m, scans)
    score_fn = None
    if scans is not None:

        def score_fn(poses: dict[int, Pose2D]) -> float:
            return _joint_score(poses, backgrounds, scans, inlier_m)

    est = relax_poses(n, constraints, stored[0], score_fn=score_fn) if n else []
    lasers = _laser_entries(n, est, stored, names)
    errs = [la["translation_error_m"] for la in lasers[1:]]
    yaws = [la["yaw_error_deg"] for la in lasers[1:]]
    report = {
        "method": "multi-start point-to-line ICP on per-beam background points + "
        "least-squares relaxation (laser 0 anchored at its stored pose)",
        "inlier_m": inlier_m,
        "pairs": pairs,
        "lasers": lasers,
        "max_translation_error_m": max(errs) if errs else None,
        "max_yaw_error_deg": max(yaws) if yaws else None,
    }
    return est, report
