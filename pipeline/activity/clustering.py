"""Hierarchical clustering of activity segments (paper §4.2, §6).

Two representations and distances:

* **indoor** — a segment is its Witten–Bell smoothed distribution over the nine
  canonical displacements, ``(9,)``; distance = symmetric KL (bits).
* **outdoor** — a segment is its track, resampled to 20 points equally spaced in arc
  length along a cubic spline, ``(20, 2)`` metres (world frame); distance = mean
  distance between corresponding points (metres). Direction matters: a track and its
  reverse are far apart.

Agglomeration uses :func:`scipy.cluster.hierarchy.linkage` on the precomputed distances
(default ``method="average"``, UPGMA). The paper merges the two closest items into
their mean and recomputes divergences (a centroid scheme); scipy offers centroid
linkage only for Euclidean observation vectors, and neither distance is Euclidean, so
average linkage — the mean of the pairwise distances between the merged groups — is the
closest supported choice. The tree is cut by a distance threshold or a number of
clusters (the paper fixed the number per environment: 15 indoors, 20 outdoors). Each
cluster's prototype is the mean of its members (mean distribution / mean resampled
track, as in the paper), and new segments are assigned to the prototype at minimal
distance (paper: "a track belongs to a cluster if the divergence … is minimal").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.cluster import hierarchy
from scipy.interpolate import CubicSpline
from scipy.spatial.distance import squareform

from .distributions import pairwise_symmetric_kl

__all__ = [
    "DISTANCE_BLOCK_ELEMENTS",
    "OUTDOOR_TRACK_POINTS",
    "Clustering",
    "assign_distributions",
    "assign_tracks",
    "cluster_distributions",
    "cluster_tracks",
    "mean_point_distance",
    "resample_track_arclength",
    "track_distance_matrix",
]

OUTDOOR_TRACK_POINTS = 20
"""Number of spline samples per outdoor track (paper §6)."""

LinkageMethod = Literal["average", "complete", "single", "weighted"]


@dataclass(frozen=True)
class Clustering:
    """Result of a hierarchical clustering.

    Attributes:
        labels: ``(M,)`` cluster labels ``0 … C−1`` (in order of first appearance of the
            scipy cluster ids).
        linkage: ``(M − 1, 4)`` scipy linkage matrix.
        prototypes: ``(C, ...)`` mean member of each cluster (``(C, 9)`` distributions
            or ``(C, 20, 2)`` tracks).
        distances: ``(M, M)`` distance matrix that was clustered.
    """

    labels: NDArray[np.int64]
    linkage: NDArray[np.float64]
    prototypes: NDArray[np.float64]
    distances: NDArray[np.float64]

    @property
    def n_clusters(self) -> int:
        """Number of clusters ``C``."""
        return int(self.prototypes.shape[0])


def _cluster(
    dist: NDArray[np.float64],
    items: NDArray[np.float64],
    threshold: float | None,
    n_clusters: int | None,
    method: LinkageMethod,
) -> Clustering:
    if (threshold is None) == (n_clusters is None):
        raise ValueError("give exactly one of threshold or n_clusters")
    m = dist.shape[0]
    if m == 0:
        raise ValueError("nothing to cluster")
    if m == 1:
        return Clustering(np.zeros(1, np.int64), np.zeros((0, 4)), items.copy(), dist.copy())
    condensed = squareform(dist, checks=False)
    z = hierarchy.linkage(condensed, method=method)
    if threshold is not None:
        raw = hierarchy.fcluster(z, t=threshold, criterion="distance")
    else:
        if n_clusters is None or n_clusters < 1:
            raise ValueError("n_clusters must be >= 1")
        raw = hierarchy.fcluster(z, t=n_clusters, criterion="maxclust")
    _, first = np.unique(raw, return_index=True)
    order = raw[np.sort(first)]
    remap = {int(r): i for i, r in enumerate(order)}
    labels = np.array([remap[int(r)] for r in raw], dtype=np.int64)
    protos = np.stack([items[labels == c].mean(axis=0) for c in range(len(order))])
    return Clustering(labels, z, protos, dist)


def cluster_distributions(
    distributions: ArrayLike,
    *,
    threshold: float | None = None,
    n_clusters: int | None = None,
    method: LinkageMethod = "average",
) -> Clustering:
    """Indoor clustering of segment distributions by symmetric KL.

    Args:
        distributions: ``(M, 9)`` strictly positive (Witten–Bell smoothed) distributions.
        threshold: cut height in bits (merges stop above it), or
        n_clusters: number of clusters (exactly one of the two).
        method: scipy linkage method for precomputed distances.
    """
    p = np.asarray(distributions, dtype=np.float64)
    return _cluster(pairwise_symmetric_kl(p), p, threshold, n_clusters, method)


def resample_track_arclength(
    xy: ArrayLike, n_points: int = OUTDOOR_TRACK_POINTS, dense_factor: int = 50
) -> NDArray[np.float64]:
    """Resample a track at ``n_points`` points equally spaced in arc length.

    A cubic spline (:class:`scipy.interpolate.CubicSpline`, not-a-knot) is fitted
    through the points, parameterised by cumulative chord length (consecutive duplicate
    points are dropped first). The spline's own arc length is then computed on a dense
    grid (``dense_factor`` samples per input point) and inverted, so the output points
    are equidistant along the fitted curve, first and last points included.

    Args:
        xy: ``(N, 2)`` positions, metres, world frame.
        n_points: number of output points (paper: 20).

    Returns:
        ``(n_points, 2)`` positions, metres. A track with a single distinct point gives
        ``n_points`` copies of it.
    """
    p = np.asarray(xy, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 1:
        raise ValueError(f"xy must be (N, 2) with N >= 1, got {p.shape}")
    if n_points < 2:
        raise ValueError("n_points must be >= 2")
    step = np.hypot(*np.diff(p, axis=0).T)
    keep = np.concatenate([[True], step > 1e-9])
    p = p[keep]
    if p.shape[0] == 1:
        return np.repeat(p, n_points, axis=0)
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    spline = CubicSpline(u, p, axis=0)
    dense_u = np.linspace(0.0, u[-1], max(dense_factor * p.shape[0], 200))
    dense = spline(dense_u)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(dense, axis=0).T))])
    target = np.linspace(0.0, s[-1], n_points)
    return spline(np.interp(target, s, dense_u))


def mean_point_distance(a: ArrayLike, b: ArrayLike) -> float:
    """Mean Euclidean distance (metres) between corresponding points of two ``(n, 2)`` tracks."""
    aa = np.asarray(a, dtype=np.float64)
    bb = np.asarray(b, dtype=np.float64)
    if aa.shape != bb.shape or aa.ndim != 2:
        raise ValueError("tracks must have the same (n, 2) shape")
    return float(np.mean(np.hypot(*(aa - bb).T)))


DISTANCE_BLOCK_ELEMENTS = 1 << 20
"""Point differences computed at once by :func:`track_distance_matrix` (1 Mi float64 =
8 MB): its temporary memory stays bounded while the ``(M, M)`` result grows."""


def track_distance_matrix(tracks: ArrayLike) -> NDArray[np.float64]:
    """``(M, M)`` mean point distances (metres) between ``(M, n, 2)`` resampled tracks.

    Computed in blocks of rows (at most :data:`DISTANCE_BLOCK_ELEMENTS` point
    differences at once; the same operations per entry as all at once, so the same
    bits), not as one ``(M, M, n, 2)`` array — 0.7 GB for 1,500 segments."""
    t = np.asarray(tracks, dtype=np.float64)
    if t.ndim != 3 or t.shape[2] != 2:
        raise ValueError("tracks must be (M, n, 2)")
    m = t.shape[0]
    out = np.empty((m, m), dtype=np.float64)
    rows = max(1, DISTANCE_BLOCK_ELEMENTS // max(1, m * t.shape[1] * 2))
    for a in range(0, m, rows):
        diff = t[a : a + rows, None, :, :] - t[None, :, :, :]
        np.square(diff, out=diff)
        d = diff.sum(axis=-1)
        np.sqrt(d, out=d)
        out[a : a + rows] = d.mean(axis=-1)
    return out


def cluster_tracks(
    tracks: Sequence[ArrayLike],
    *,
    threshold: float | None = None,
    n_clusters: int | None = None,
    n_points: int = OUTDOOR_TRACK_POINTS,
    method: LinkageMethod = "average",
) -> Clustering:
    """Outdoor clustering of tracks by mean point distance of 20-point spline resamples.

    Args:
        tracks: ``M`` arrays ``(N_i, 2)`` (metres, world frame), lengths may differ.
        threshold: cut height in metres, or
        n_clusters: number of clusters (exactly one).
        n_points: spline samples per track.
        method: scipy linkage method.

    Returns:
        :class:`Clustering` whose prototypes are ``(C, n_points, 2)`` mean tracks.
    """
    res = np.stack([resample_track_arclength(tr, n_points) for tr in tracks])
    return _cluster(track_distance_matrix(res), res, threshold, n_clusters, method)


def assign_distributions(
    distributions: ArrayLike, prototypes: ArrayLike
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Nearest-prototype labels by symmetric KL.

    Args:
        distributions: ``(M, 9)`` strictly positive distributions.
        prototypes: ``(C, 9)`` cluster prototypes.

    Returns:
        ``(labels (M,), distances (M,))`` — distances in bits.
    """
    p = np.asarray(distributions, dtype=np.float64)
    q = np.asarray(prototypes, dtype=np.float64)
    if np.any(p <= 0) or np.any(q <= 0):
        raise ValueError("distributions and prototypes must be strictly positive")
    lp, lq = np.log2(p), np.log2(q)
    d = (
        np.einsum("ij,ij->i", p, lp)[:, None]
        + np.einsum("ij,ij->i", q, lq)[None, :]
        - p @ lq.T
        - lp @ q.T
    )
    lab = np.argmin(d, axis=1)
    return lab.astype(np.int64), np.maximum(d[np.arange(p.shape[0]), lab], 0.0)


def assign_tracks(
    tracks: Sequence[ArrayLike], prototypes: ArrayLike
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Nearest-prototype labels by mean point distance (metres).

    Args:
        tracks: ``M`` raw tracks ``(N_i, 2)``; resampled to the prototypes' point count.
        prototypes: ``(C, n, 2)`` mean tracks.
    """
    protos = np.asarray(prototypes, dtype=np.float64)
    res = np.stack([resample_track_arclength(tr, protos.shape[1]) for tr in tracks])
    d = np.sqrt(((res[:, None] - protos[None]) ** 2).sum(axis=-1)).mean(axis=-1)
    lab = np.argmin(d, axis=1)
    return lab.astype(np.int64), d[np.arange(res.shape[0]), lab]
