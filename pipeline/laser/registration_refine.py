"""Joint refinement of one laser pair: background walls and shared people together.

From a starting pose (laser j's frame → laser i's frame), Gauss–Newton iterations
minimise, over the pose and one scalar ``δ``,

* the **background** term: point-to-line distances of laser j's background points
  (mapped by the pose) to the lines through their nearest laser-i background points
  (tangent to the neighbouring point in scan order); pairs farther than a shrinking
  gate from the line, or whose surface normals disagree, are rejected; standard
  deviation ``sigma_bg_m`` per point;
* the **people** term: the sightings of the same person at the same instant in both
  frames, ``a ≈ T(b)``. A laser sees the near side of a person, and the centre estimate
  (the apex of the body pushed back by a body radius) is off along the line of sight
  by an unknown ``δ`` (the body's depth behind its apex differs from the assumed
  radius); ``δ`` (prior N(0, ``sigma_bias_m``²)) is estimated with the pose:
  ``a − δ·â = T(b − δ·b̂)`` with ``â``, ``b̂`` the unit lines of sight. Samples of one
  tracklet pair are strongly correlated (one walker, one bias), so the people term is
  capped at ``people_samples_eff`` effective samples of standard deviation
  ``sigma_people_m`` each; residuals above ``people_gate_m`` are dropped.

Where the walls constrain the pose (corners, end walls), their many precise points
dominate; along a direction the walls leave free (a symmetric yard's mirror image, a
featureless stretch), the people decide. The information matrix of the pose (``δ``
marginalised out) is returned for the relaxation over all lasers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from .scans import Pose2D, compose, transform_points

__all__ = ["Refined", "refine_pair"]


@dataclass(frozen=True)
class Refined:
    """Result of :func:`refine_pair`.

    Attributes:
        pose: laser j's frame → laser i's frame.
        information: ``(3, 3)`` information matrix of the pose for a left perturbation
            ``(dx, dy, dyaw)`` in laser i's frame (m⁻², rad⁻²).
        bias_m: estimated line-of-sight offset ``δ`` of the people centres, metres
            (0 without people).
        n_background: background pairs within the final gate.
        background_rms_m: RMS point-to-line distance of those pairs.
        inlier_fraction: fraction of laser j's background points within ``inlier_m``
            of a laser-i background point.
        n_people: people samples within ``people_gate_m`` at the end.
        people_rms_m: RMS of those samples' residuals (after ``δ``), metres.
    """

    pose: Pose2D
    information: NDArray[np.float64]
    bias_m: float
    n_background: int
    background_rms_m: float
    inlier_fraction: float
    n_people: int
    people_rms_m: float


def _normals(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit normals ``(M, 2)`` of background points in scan order (laser frame):
    perpendicular to the step to the nearer of the two neighbouring points (a wall seen
    at a grazing angle has points metres apart along it, closer to each other than to
    the opposite wall in scan order only), oriented towards the laser."""
    if points.shape[0] < 2:
        return np.tile([1.0, 0.0], (points.shape[0], 1))
    d = np.diff(points, axis=0)
    fwd = np.vstack([d, d[-1:]])
    back = np.vstack([d[:1], d])
    use_fwd = np.hypot(*fwd.T) <= np.hypot(*back.T)
    tan = np.where(use_fwd[:, None], fwd, back)
    n = np.stack([-tan[:, 1], tan[:, 0]], axis=1)
    n = n / np.maximum(np.hypot(*n.T), 1e-12)[:, None]
    # oriented towards the laser (the origin of the points' frame): the side it sees
    return np.where((np.einsum("ij,ij->i", n, points) > 0)[:, None], -n, n)


def _unit(p: NDArray[np.float64]) -> NDArray[np.float64]:
    return p / np.maximum(np.hypot(p[:, 0], p[:, 1]), 1e-9)[:, None]


def refine_pair(
    source_bg: ArrayLike,
    target_bg: ArrayLike,
    init: Pose2D,
    *,
    people: tuple[ArrayLike, ArrayLike] | None = None,
    gates: Sequence[float] = (0.5, 0.25, 0.12, 0.06, 0.03),
    iters_per_gate: int = 6,
    sigma_bg_m: float = 0.02,
    sigma_people_m: float = 0.1,
    people_samples_eff: float = 20.0,
    people_gate_m: float = 0.4,
    sigma_bias_m: float = 0.03,
    neighbour_m: float = 4.0,
    normal_tol_deg: float = 20.0,
    inlier_m: float = 0.05,
) -> Refined:
    """Refine ``init`` (laser j → laser i) on both terms (see module docstring).

    Args:
        source_bg: ``(M, 2)`` laser j's background points (its frame), metres.
        target_bg: ``(K, 2)`` laser i's background points (its frame), metres.
        people: ``(a (N, 2) laser-i frame, b (N, 2) laser-j frame)`` simultaneous
            sightings of the same people, or None.
        gates: successive point-to-line gates of the background pairs, metres.
        sigma_bias_m: prior standard deviation of ``δ`` (mean 0), metres: where the
            lines of sight of both lasers are parallel (a corridor), ``δ`` and the
            translation along them are confounded and the prior decides.
        neighbour_m: a background point's nearest laser-i point must be this close
            (a wall seen at a grazing angle has points a metre apart).
        normal_tol_deg: the two points' surface normals (each oriented towards its
            own laser) must agree within this angle: a wall seen by one laser only
            (the far end of a corridor) must not capture the other laser's points of a
            side wall, nor the far face of a table leg the near face seen by the other.
    """
    src = np.asarray(source_bg, dtype=np.float64).reshape(-1, 2)
    tgt = np.asarray(target_bg, dtype=np.float64).reshape(-1, 2)
    use_bg = src.shape[0] >= 6 and tgt.shape[0] >= 6
    tree = cKDTree(tgt) if use_bg else None
    normals = _normals(tgt) if tree is not None else np.zeros((0, 2))
    src_normals = _normals(src) if use_bg else np.zeros((0, 2))
    cos_max = np.cos(np.radians(normal_tol_deg))
    if people is not None:
        pa = np.asarray(people[0], dtype=np.float64).reshape(-1, 2)
        pb = np.asarray(people[1], dtype=np.float64).reshape(-1, 2)
        ua, ub = _unit(pa), _unit(pb)
    else:
        pa = pb = ua = ub = np.zeros((0, 2))
    w_bg = 1.0 / sigma_bg_m**2
    pose, delta = init, 0.0
    h = np.zeros((4, 4))
    n_bg, bg_rms, n_p, p_rms = 0, float("inf"), 0, float("inf")
    for gate in gates:
        for _ in range(iters_per_gate):
            h = np.zeros((4, 4))
            g = np.zeros(4)
            n_bg = n_p = 0
            if tree is not None:
                p = transform_points(src, pose)
                d, j = tree.query(p, distance_upper_bound=neighbour_m)
                ok = np.isfinite(d)
                j = np.where(ok, j, 0)
                dist = np.abs(np.einsum("ij,ij->i", normals[j], p - tgt[j]))
                c, s = np.cos(pose.yaw), np.sin(pose.yaw)
                ns = src_normals
                ns = np.stack([c * ns[:, 0] - s * ns[:, 1], s * ns[:, 0] + c * ns[:, 1]], 1)
                ok &= (dist < gate) & (np.einsum("ij,ij->i", ns, normals[j]) > cos_max)
                n_bg = int(ok.sum())
                if n_bg:
                    pp, q, n = p[ok], tgt[j[ok]], normals[j[ok]]
                    jac = np.zeros((n_bg, 4))
                    jac[:, 0] = n[:, 0]
                    jac[:, 1] = n[:, 1]
                    jac[:, 2] = n[:, 1] * pp[:, 0] - n[:, 0] * pp[:, 1]
                    r = np.einsum("ij,ij->i", n, pp - q)
                    bg_rms = float(np.sqrt(np.mean(r**2)))
                    h += w_bg * jac.T @ jac
                    g += w_bg * jac.T @ r
            if pa.shape[0]:
                mb = transform_points(pb, pose)
                c, s = np.cos(pose.yaw), np.sin(pose.yaw)
                rub = np.stack([c * ub[:, 0] - s * ub[:, 1], s * ub[:, 0] + c * ub[:, 1]], 1)
                gv = ua - rub  # ∂e/∂δ
                e = mb - pa + delta * gv
                ok = np.hypot(e[:, 0], e[:, 1]) < max(people_gate_m, gate)
                n_p = int(ok.sum())
                if n_p:
                    w = min(1.0, people_samples_eff / n_p) / sigma_people_m**2
                    mb, gv, e = mb[ok], gv[ok], e[ok]
                    p_rms = float(np.sqrt(np.mean(np.sum(e**2, axis=1))))
                    jx = np.zeros((n_p, 4))
                    jy = np.zeros((n_p, 4))
                    jx[:, 0], jy[:, 1] = 1.0, 1.0
                    jx[:, 2], jy[:, 2] = -mb[:, 1], mb[:, 0]
                    jx[:, 3], jy[:, 3] = gv[:, 0], gv[:, 1]
                    h += w * (jx.T @ jx + jy.T @ jy)
                    g += w * (jx.T @ e[:, 0] + jy.T @ e[:, 1])
            # prior on δ: N(0, sigma_bias_m²) (no people: δ stays 0)
            h[3, 3] += 1.0 / sigma_bias_m**2
            g[3] += delta / sigma_bias_m**2
            if n_bg + n_p < 3:
                break
            step = -np.linalg.solve(h + 1e-9 * np.eye(4), g)
            pose = compose(Pose2D(float(step[0]), float(step[1]), float(step[2])), pose)
            delta += float(step[3]) if n_p else 0.0
            if np.all(np.abs(step[:3]) < np.array([1e-5, 1e-5, 1e-6])):
                break
    info = h[:3, :3] - np.outer(h[:3, 3], h[3, :3]) / h[3, 3] if h[3, 3] > 0 else h[:3, :3]
    frac = 0.0
    if tree is not None:
        d, _ = tree.query(transform_points(src, pose))
        frac = float(np.mean(d < inlier_m))
    return Refined(
        pose=pose,
        information=0.5 * (info + info.T),
        bias_m=float(delta) if pa.shape[0] else 0.0,
        n_background=n_bg,
        background_rms_m=bg_rms if n_bg else float("inf"),
        inlier_fraction=frac,
        n_people=n_p,
        people_rms_m=p_rms if n_p else float("inf"),
    )
