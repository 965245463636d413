"""Relaxation of pairwise laser constraints into one set of poses (mesh relaxation).

Howard et al. (2001) treat sensors as the nodes of a mesh and pairwise measurements as
Gaussian constraints between them, and relax the mesh to the poses that best satisfy
all constraints. Here every constraint ``(i, j, T_ij, H_ij)`` says that laser j's frame
is at ``T_ij`` in laser i's frame with information ``H_ij`` (3 × 3, for a left
perturbation ``(dx, dy, dyaw)`` in laser i's frame, as :mod:`.registration_refine`
returns it). The poses ``P_k`` (laser k's frame → the anchor's frame, ``P_0`` the
identity) minimise

    Σ e_ijᵀ H_ij e_ij,   e_ij = log(P_i⁻¹ P_j · T_ij⁻¹)

(``log`` of a small 2-D transform ≈ its ``(x, y, yaw)``), solved by
``scipy.optimize.least_squares`` from a spanning tree of the constraints.

Wrong constraints (an ambiguous background match) must not enter: the spanning tree is
grown from the constraints in order of priority (confident first, then by weight), and
a constraint that disagrees with the tree's poses by more than ``tol_m`` / ``tol_deg``
is set aside and reported. The anchor fixes the gauge: scans cannot say where the world
is, only where the lasers are relative to each other.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from .scans import Pose2D, compose, invert

__all__ = ["Constraint", "Relaxed", "relax"]

IDENTITY = Pose2D(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Constraint:
    """A pairwise measurement: laser j's frame at ``pose`` in laser i's frame.

    Attributes:
        i, j: laser indices.
        pose: laser j → laser i.
        information: ``(3, 3)`` information matrix (see module docstring).
        confident: the measurement is unambiguous (e.g. people support it).
        weight: priority among equally confident constraints (larger first).
    """

    i: int
    j: int
    pose: Pose2D
    information: NDArray[np.float64]
    confident: bool
    weight: float


@dataclass(frozen=True)
class Relaxed:
    """Result of :func:`relax`.

    Attributes:
        poses: per laser its frame → the anchor's frame (None: not connected).
        used: indices (into the constraints) that entered the relaxation.
        rejected: indices set aside as inconsistent with the spanning tree.
        confident: per laser, connected to the anchor through confident constraints.
        residuals: per used constraint ``(translation m, |yaw| deg)`` after relaxation.
    """

    poses: list[Pose2D | None]
    used: list[int]
    rejected: list[int]
    confident: list[bool]
    residuals: list[tuple[float, float]]


def _err(pred: Pose2D, meas: Pose2D) -> NDArray[np.float64]:
    d = compose(pred, invert(meas))
    return np.array([d.x, d.y, d.yaw])


def _tree(
    n: int, constraints: Sequence[Constraint], order: Sequence[int]
) -> tuple[dict[int, Pose2D], dict[int, bool]]:
    """Poses grown from laser 0 along constraints taken in ``order`` (Prim-like: the
    first constraint in order that reaches a new laser is used)."""
    poses: dict[int, Pose2D] = {0: IDENTITY}
    conf: dict[int, bool] = {0: True}
    grown = True
    while grown and len(poses) < n:
        grown = False
        for k in order:
            c = constraints[k]
            if c.i in poses and c.j not in poses:
                poses[c.j] = compose(poses[c.i], c.pose)
                conf[c.j] = conf[c.i] and c.confident
            elif c.j in poses and c.i not in poses:
                poses[c.i] = compose(poses[c.j], invert(c.pose))
                conf[c.i] = conf[c.j] and c.confident
            else:
                continue
            grown = True
            break
    return poses, conf


def relax(
    n: int,
    constraints: Sequence[Constraint],
    *,
    tol_m: float = 0.3,
    tol_deg: float = 2.0,
) -> Relaxed:
    """Poses of ``n`` lasers relative to laser 0 from pairwise constraints.

    Args:
        n: number of lasers (laser 0 is the anchor, at the identity).
        constraints: pairwise measurements.
        tol_m, tol_deg: a constraint farther from the spanning tree's relative pose is
            rejected.
    """

    def priority(k: int) -> tuple[bool, float, int]:
        return (not constraints[k].confident, -constraints[k].weight, k)

    order = sorted(range(len(constraints)), key=priority)
    tree, conf = _tree(n, constraints, order)
    used, rejected = [], []
    for k, c in enumerate(constraints):
        if c.i not in tree or c.j not in tree:
            continue
        e = _err(compose(invert(tree[c.i]), tree[c.j]), c.pose)
        if np.hypot(e[0], e[1]) <= tol_m and abs(np.degrees(e[2])) <= tol_deg:
            used.append(k)
        else:
            rejected.append(k)
    free = [k for k in range(1, n) if k in tree]
    index = {k: m for m, k in enumerate(free)}
    roots = {}
    for k in used:
        h = np.asarray(constraints[k].information, dtype=np.float64)
        h = 0.5 * (h + h.T) + 1e-9 * max(float(np.trace(h)), 1.0) * np.eye(3)
        roots[k] = np.linalg.cholesky(h).T  # H = Lᵀ L

    def get(theta: NDArray[np.float64], k: int) -> Pose2D:
        if k == 0:
            return IDENTITY
        m = index[k]
        return Pose2D(float(theta[3 * m]), float(theta[3 * m + 1]), float(theta[3 * m + 2]))

    def residuals(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        out = [np.zeros(0)]
        for k in used:
            c = constraints[k]
            out.append(roots[k] @ _err(compose(invert(get(theta, c.i)), get(theta, c.j)), c.pose))
        return np.concatenate(out)

    poses: list[Pose2D | None] = [tree.get(k) for k in range(n)]
    if free and used:
        x0 = np.concatenate([[tree[k].x, tree[k].y, tree[k].yaw] for k in free])
        sol = least_squares(residuals, x0, x_scale="jac")
        for k in free:
            p = get(sol.x, k)
            poses[k] = Pose2D(p.x, p.y, float(np.arctan2(np.sin(p.yaw), np.cos(p.yaw))))
    res = []
    for k in used:
        c = constraints[k]
        pi, pj = poses[c.i], poses[c.j]
        assert pi is not None and pj is not None
        e = _err(compose(invert(pi), pj), c.pose)
        res.append((float(np.hypot(e[0], e[1])), float(abs(np.degrees(e[2])))))
    return Relaxed(poses, used, rejected, [conf.get(k, False) for k in range(n)], res)
