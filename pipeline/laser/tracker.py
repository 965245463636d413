"""Multi-person laser tracker: one particle filter per person, greedy blob association.

Paper §3: "The foreground model consists of a set of particle filters, one for each
object being tracked. The association of foreground readings to particle filters is
done in a greedy manner … Each blob is then assigned to the nearest particle filter.
The position estimates are updated using a linear kinematic model which enables
tracking the object even through temporary occlusions."

Per time step (:meth:`LaserTracker.update`, norfair style, world frame, metres):

1. **Predict** every track's particles with the linear kinematic (constant-velocity,
   white-acceleration) model over ``dt``: state ``x = (x, y, vx, vy)``,
   ``x ← F x + G a`` with ``F = [[I, dt·I], [0, I]]``, ``G = [dt²/2·I; dt·I]``,
   ``a ~ N(0, accel_sigma² I)`` m/s² per particle.
2. **Split shared blobs** (crowds): every track claims its nearest blob within
   ``gate_m``; a blob claimed by two or more tracks whose extent exceeds
   ``split_min_extent_m`` (wider than one person: a group walking together merged into
   one blob) is divided among them, each reading to the nearest predicted position
   (:func:`.blobs.split_blob`). A person hidden from one laser keeps the readings of the
   other laser, which are usually a blob of their own; if they touch a neighbour's,
   the split gives them back.
3. **Associate** greedily: all (blob, track) pairs closer than ``gate_m`` (blob centre
   to predicted track mean) are visited nearest first; an unassigned blob goes to the
   track. A track may take several blobs (one per laser side of a person), but only
   blobs within ``multi_blob_m`` of its first (nearest) blob; a farther blob stays free
   (it may be a new person next to a tracked one).
4. **Update** each associated track: particle weights ``w ∝ exp(−|p − z|² / 2σ²)`` with
   ``z`` the point-weighted mean of its blobs' centres and ``σ = meas_sigma_m``;
   systematic resampling when the effective sample size drops below half the particles
   (:func:`systematic_resample`: the algorithm of
   :func:`filterpy.monte_carlo.systematic_resample`, vectorised with ``searchsorted`` and
   drawing its offset from the tracker's own generator — filterpy's draws it from the
   global ``numpy.random`` state, which would make runs irreproducible, and loops in
   Python; a test checks both give the same indices for the same offset). A track not
   associated keeps its prediction (coasting through occlusion).
5. **Birth**: unassociated blobs are merged into candidates (blobs within
   ``birth_group_m`` of each other form one candidate: the two sides of one person
   seen by two lasers; people walking side by side are farther apart); a candidate seen in
   ``birth_hits`` consecutive steps (each within ``birth_radius_m`` of the previous)
   becomes a track, its velocity the mean candidate velocity. Blobs within
   ``birth_exclusion_m`` of a live track never start candidates. A free blob wider than
   one person (``extent_m > max_person_extent_m``: people entering side by side) is
   first cut into parts (:func:`.blobs.split_wide`), each a candidate of its own.
6. **Death**: a track not associated for more than ``max_unseen_s`` is dropped; of two
   tracks closer than ``merge_dist_m`` for more than ``merge_time_s`` (one person
   picked up twice) the one with fewer hits is dropped — if the younger of the two was
   born less than ``merge_max_age_s`` before they came close (a duplicate is picked up
   next to its person; two established tracks that meet are two people standing
   together, e.g. waiting at the same door).

Randomness comes from one ``np.random.Generator`` seeded by ``TrackerConfig.seed``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import NonNegFloat, NonNegInt, PosFloat, PosInt, config_dataclass

from .blobs import Blob, split_blob, split_wide
from .particles import (
    ParticleBank,
    PeopleTracker,
    Track,
    systematic_resample,
    systematic_resample_rows,
)

__all__ = [
    "LaserTracker",
    "ParticleBank",
    "Track",
    "TrackerConfig",
    "systematic_resample",
    "systematic_resample_rows",
]


@config_dataclass
class TrackerConfig:
    """Tracker parameters (metres, seconds).

    Attributes:
        n_particles: particles per person.
        gate_m: maximum blob-to-track distance for association.
        multi_blob_m: extra blobs of one track must lie this close to its first blob.
        meas_sigma_m: standard deviation of a blob-centre measurement.
        accel_sigma: white-acceleration standard deviation, m/s².
        init_pos_sigma_m, init_vel_sigma: spread of a new track's particles.
        max_speed: particle speeds are clipped to this, m/s.
        birth_hits: consecutive sightings of a candidate before it becomes a track.
        birth_radius_m: candidate continuation radius from one step to the next.
        birth_group_m: unassociated blobs closer than this are one candidate.
        birth_exclusion_m: no candidate within this distance of a live track (the
            blobs of one person split by an occluder — a chair's backrest — must not
            give a second track).
        max_unseen_s: a track unseen for longer than this dies.
        merge_dist_m, merge_time_s: duplicate-track suppression.
        merge_max_age_s: only a track born less than this before it came close to another
            is a duplicate (0 = any age).
        split_min_extent_m: a blob claimed by several tracks is divided among them only
            if its largest reading-to-mean distance exceeds this (wider than one person).
        max_person_extent_m: free blobs with a larger extent are cut into parts before
            birth (0 = never cut).
        seed: seed of the particle noise.
    """

    n_particles: PosInt = 100
    gate_m: PosFloat = 0.7
    multi_blob_m: PosFloat = 0.6
    meas_sigma_m: PosFloat = 0.08
    accel_sigma: NonNegFloat = 4.0
    init_pos_sigma_m: NonNegFloat = 0.05
    init_vel_sigma: NonNegFloat = 0.3
    max_speed: PosFloat = 3.0
    birth_hits: PosInt = 3
    birth_radius_m: PosFloat = 0.5
    birth_group_m: PosFloat = 0.3
    birth_exclusion_m: NonNegFloat = 0.45
    max_unseen_s: NonNegFloat = 2.0
    merge_dist_m: NonNegFloat = 0.45
    merge_time_s: NonNegFloat = 1.0
    merge_max_age_s: NonNegFloat = 5.0
    split_min_extent_m: NonNegFloat = 0.3
    max_person_extent_m: NonNegFloat = 0.4
    seed: NonNegInt = 0


@dataclass
class _Candidate:
    xy: NDArray[np.float64]
    first_xy: NDArray[np.float64]
    first_t: float
    t: float
    hits: int
    path: list[tuple[float, float, float]] = field(default_factory=list)


class LaserTracker(PeopleTracker):
    """Per-time-step multi-person tracker (see module docstring; the prediction, births,
    deaths and snapshots are :class:`.particles.PeopleTracker`'s).

    Usage::

        tracker = LaserTracker(TrackerConfig(seed=0))
        for t, blobs in steps:
            tracks = tracker.update(t, blobs)
    """

    config: TrackerConfig
    candidates: list[_Candidate]

    def __init__(self, config: TrackerConfig | None = None):
        super().__init__(config or TrackerConfig())

    # ------------------------------------------------------------------ splitting
    def _split_shared(self, blobs: list[Blob]) -> list[Blob]:
        """Divide every wide blob that is the nearest blob of several tracks among them."""
        cfg = self.config
        nt = len(self.tracks)
        if nt < 2 or len(blobs) == 0:
            return blobs
        c = np.stack([b.centre for b in blobs])
        p = self._pred
        d = np.hypot(c[:, None, 0] - p[None, :, 0], c[:, None, 1] - p[None, :, 1])
        near = np.argmin(d, axis=0)  # (T,) nearest blob of each track
        ok = d[near, np.arange(nt)] < cfg.gate_m
        claims = np.bincount(near[ok], minlength=len(blobs))
        if not (claims >= 2).any():
            return blobs
        out: list[Blob] = []
        for b, blob in enumerate(blobs):
            if claims[b] < 2 or blob.extent_m <= cfg.split_min_extent_m or blob.pushed is None:
                out.append(blob)
                continue
            ks = np.flatnonzero(ok & (near == b))
            parts = split_blob(blob, p[ks])
            out.extend(q for q in parts if q is not None)
        return out

    # ------------------------------------------------------------------ association
    def _associate(self, centres: NDArray[np.float64]) -> tuple[list[list[int]], list[int]]:
        cfg = self.config
        nb, nt = centres.shape[0], len(self.tracks)
        assigned: list[list[int]] = [[] for _ in range(nt)]
        if nb == 0:
            return assigned, []
        free = np.ones(nb, dtype=bool)
        if nt:
            pred = self._pred
            d = np.hypot(
                centres[:, None, 0] - pred[None, :, 0], centres[:, None, 1] - pred[None, :, 1]
            )
            order = np.argsort(d, axis=None, kind="stable")
            bi, ti = np.unravel_index(order, d.shape)
            for b, k in zip(bi.tolist(), ti.tolist(), strict=True):
                if d[b, k] >= cfg.gate_m:
                    break
                if not free[b]:
                    continue
                if assigned[k]:
                    first = centres[assigned[k][0]]
                    if np.hypot(*(centres[b] - first)) > cfg.multi_blob_m:
                        continue
                assigned[k].append(b)
                free[b] = False
        return assigned, np.flatnonzero(free).tolist()

    # ------------------------------------------------------------------ birth
    def _births(self, t: float, blobs: list[Blob], free: list[int]) -> None:
        cfg = self.config
        if cfg.max_person_extent_m > 0 and free:
            extra: list[Blob] = []
            for b in free:
                extra.extend(split_wide(blobs[b], cfg.max_person_extent_m))
            blobs, free = extra, list(range(len(extra)))
        if free and len(self._pred):
            c = np.stack([blobs[b].centre for b in free])
            p = self._pred
            d = np.hypot(c[:, None, 0] - p[None, :, 0], c[:, None, 1] - p[None, :, 1])
            near = (d < cfg.birth_exclusion_m).any(axis=1).tolist()
            free = [b for b, close in zip(free, near, strict=True) if not close]
        # merge free blobs of one person into one candidate position
        groups: list[list[int]] = []
        for b in free:
            for g in groups:
                if np.hypot(*(blobs[b].centre - blobs[g[0]].centre)) < cfg.birth_group_m:
                    g.append(b)
                    break
            else:
                groups.append([b])
        obs = []
        for g in groups:
            w = np.array([blobs[b].n_points for b in g], dtype=np.float64)
            obs.append((w[:, None] * np.stack([blobs[b].centre for b in g])).sum(0) / w.sum())
        # candidates not continued within the step are dropped
        keep: list[_Candidate] = []
        used = [False] * len(obs)
        for c in self.candidates:
            best, bd = -1, cfg.birth_radius_m
            for i, z in enumerate(obs):
                if used[i]:
                    continue
                dd = float(np.hypot(*(z - c.xy)))
                if dd < bd:
                    best, bd = i, dd
            if best < 0:
                continue
            used[best] = True
            c.path.append((c.t, float(c.xy[0]), float(c.xy[1])))
            c.xy, c.t, c.hits = obs[best], t, c.hits + 1
            if c.hits >= cfg.birth_hits:
                span = c.t - c.first_t
                v = (c.xy - c.first_xy) / span if span > 0 else np.zeros(2)
                mean = np.array([c.xy[0], c.xy[1], v[0], v[1]])
                self._spawn(mean, c.hits, t, tuple(c.path))
            else:
                keep.append(c)
        for i, z in enumerate(obs):
            if not used[i]:
                if cfg.birth_hits <= 1:
                    self._spawn(np.array([z[0], z[1], 0.0, 0.0]), 1, t)
                else:
                    keep.append(_Candidate(z, z.copy(), t, t, 1))
        self.candidates = keep

    # ------------------------------------------------------------------ public
    def update(self, t: float, blobs: list[Blob]) -> list[Track]:
        """Advance to time ``t`` (seconds) with this step's blobs; return live tracks.

        Args:
            t: time of the step, seconds (non-decreasing).
            blobs: blobs of the step (world frame).

        Returns:
            Every live track (observed this step or coasting), oldest first.
        """
        cfg = self.config
        dt = self._predict(t)
        blobs = self._split_shared(blobs)
        centres = (
            np.stack([b.centre for b in blobs]) if blobs else np.zeros((0, 2), dtype=np.float64)
        )
        assigned, free = self._associate(centres)
        which, zs = [], []
        for k, (tr, bs) in enumerate(zip(self.tracks, assigned, strict=True)):
            if not bs:
                continue
            w = np.array([blobs[b].n_points for b in bs], dtype=np.float64)
            zs.append((w[:, None] * centres[bs]).sum(axis=0) / w.sum())
            which.append(k)
            self._seen(tr)
        if which:
            self.bank.update(np.array(which, np.int64), np.stack(zs), cfg.meas_sigma_m)
        self._births(float(t), blobs, free)
        self._deaths(float(t), dt)
        return self._snapshots()
