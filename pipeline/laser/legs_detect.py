"""Leg candidates in one step's foreground readings (leg-level lasers, ~0.3 m; world frame).

At shin height a person is two small arcs (shins ≈ 0.11 m across, 0.1–0.5 m apart);
the geometric leg detectors of Arras et al. (2007, "Using boosted features for the
detection of people in 2D range data") and of the ROS ``leg_tracker`` (Leigh et al.,
2015) segment a scan into clusters and classify each by its number of points, width
and shape. Here, with simulated lasers whose static background has already been
subtracted (:mod:`.background`), the shape test reduces to the *width*: everything
left in the foreground is a moving (or moved) object, and at 0.3 m a person's
clusters are at most two shins wide.

Steps (:func:`detect_legs`):

1. **Segments**: single-linkage groups of points less than ``segment_gap_m`` apart
   (:func:`.blobs.group_blobs`, all lasers merged).
2. **Centre of each segment**: a laser sees only the near side of a shin, so every
   point is pushed away from the laser that measured it, along its beam, by the shin
   radius ``leg_radius_m``, and the pushed points are averaged (as :mod:`.blobs` does
   with the torso radius at waist height). The front and back arcs of one shin, seen
   by lasers on opposite sides, then give the same centre.
3. **Width classes** (largest distance between two points of a segment): up to
   ``leg_max_width_m`` one leg; up to ``pair_max_width_m`` two legs touching or
   seen as one arc (mid-stance, legs lined up across the beam) — a *pair*, reported
   with ``n_legs = 2``; wider segments are no person at leg height and are dropped.
4. **One detection per shin**: leg centres from different segments closer than
   ``merge_m`` are merged (point-weighted) — two shins cannot be closer than their
   diameter, so closer centres are one shin seen twice.

A far shin may be hit by one beam only (0.5° beams are 0.11 m apart at 13 m), so a
single point is a valid segment; isolated range noise is what the tracker's gating
and birth rules (:mod:`.legs`) reject.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pipeline.config_model import NonNegFloat, PosFloat, PosInt, config_dataclass

from .blobs import group_blobs

__all__ = ["LegDetection", "LegDetectorConfig", "detect_legs"]


@config_dataclass
class LegDetectorConfig:
    """Leg-candidate detection (metres).

    Attributes:
        segment_gap_m: single-linkage gap between readings of one segment.
        leg_radius_m: push-back of surface points to the shin centre.
        leg_max_width_m: a segment up to this wide is one leg.
        pair_max_width_m: a wider segment up to this is two legs seen as one arc;
            wider ones are dropped.
        merge_m: leg centres closer than this are one shin (seen by two lasers).
        min_points: segments with fewer readings are dropped.
    """

    segment_gap_m: PosFloat = 0.10
    leg_radius_m: NonNegFloat = 0.055
    leg_max_width_m: PosFloat = 0.15
    pair_max_width_m: PosFloat = 0.5
    merge_m: NonNegFloat = 0.10
    min_points: PosInt = 1


@dataclass(frozen=True)
class LegDetection:
    """One leg candidate (world frame, metres).

    Attributes:
        centre: ``(2,)`` estimated shin centre (for a pair: the centre of both).
        ray: ``(2,)`` mean unit beam direction of its readings (laser → point); zero
            length when seen from opposite sides.
        n_points: number of readings.
        width_m: largest point-to-point distance of its widest segment.
        n_legs: 1 for a leg, 2 for a pair (two shins in one arc).
    """

    centre: NDArray[np.float64]
    ray: NDArray[np.float64]
    n_points: int
    width_m: float
    n_legs: int


def _widths(p: NDArray[np.float64], labels: NDArray[np.int64], k: int) -> NDArray[np.float64]:
    """``(k,)`` largest point-to-point distance per segment (0 for a single point)."""
    out = np.zeros(k)
    order = np.argsort(labels, kind="stable")
    cuts = np.searchsorted(labels[order], np.arange(k + 1))
    for i in range(k):
        q = p[order[cuts[i] : cuts[i + 1]]]
        if q.shape[0] > 1:
            d = q[:, None, :] - q[None, :, :]
            out[i] = float(np.sqrt((d * d).sum(axis=2).max()))
    return out


def detect_legs(
    points: ArrayLike, origins: ArrayLike, config: LegDetectorConfig | None = None
) -> list[LegDetection]:
    """Leg candidates of one step (see module docstring).

    Args:
        points: ``(N, 2)`` foreground readings, world frame, metres.
        origins: ``(N, 2)`` world position of the laser that measured each point.
        config: detection parameters.

    Returns:
        Detections in order of their first reading (deterministic).
    """
    cfg = config or LegDetectorConfig()
    p = np.asarray(points, dtype=np.float64)
    o = np.asarray(origins, dtype=np.float64)
    if o.shape != p.shape:
        raise ValueError("points and origins must have the same (N, 2) shape")
    labels = group_blobs(p, cfg.segment_gap_m)
    if labels.size == 0:
        return []
    k = int(labels.max()) + 1
    ray = p - o
    ray /= np.maximum(np.hypot(ray[:, 0], ray[:, 1]), 1e-9)[:, None]
    pushed = p + cfg.leg_radius_m * ray
    count = np.bincount(labels, minlength=k).astype(np.float64)
    centre = np.stack([np.bincount(labels, pushed[:, j], k) for j in range(2)], 1) / count[:, None]
    mray = np.stack([np.bincount(labels, ray[:, j], k) for j in range(2)], 1) / count[:, None]
    width = _widths(p, labels, k)
    keep = (count >= cfg.min_points) & (width <= cfg.pair_max_width_m)
    segs = np.flatnonzero(keep)
    # merge leg segments whose centres are closer than merge_m (one shin, two lasers);
    # a pair segment is never merged with anything
    is_pair = width[segs] > cfg.leg_max_width_m
    groups: list[list[int]] = []
    for s, pair in zip(segs.tolist(), is_pair.tolist(), strict=True):
        if not pair:
            for g in groups:
                if (
                    width[g[0]] <= cfg.leg_max_width_m
                    and float(np.hypot(*(centre[s] - centre[g[0]]))) < cfg.merge_m
                ):
                    g.append(s)
                    break
            else:
                groups.append([s])
        else:
            groups.append([s])
    out = []
    for g in groups:
        w = count[g]
        c = (w[:, None] * centre[g]).sum(0) / w.sum()
        r = (w[:, None] * mray[g]).sum(0) / w.sum()
        wid = float(width[g].max())
        out.append(LegDetection(c, r, int(w.sum()), wid, 2 if wid > cfg.leg_max_width_m else 1))
    return out
