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

__all__ = [
    "LaserTracker",
    "ParticleBank",
    "Track",
    "TrackerConfig",
    "systematic_resample",
    "systematic_resample_rows",
]


def systematic_resample(weights: NDArray[np.float64], offset: float) -> NDArray[np.int64]:
    """Systematic resampling indices (as filterpy's) for a given offset in ``[0, 1)``.

    Args:
        weights: ``(N,)`` normalised weights.
        offset: the single uniform draw shared by all ``N`` strata.

    Returns:
        ``(N,)`` indices: particle ``i`` of the new set is old particle ``indices[i]``.
    """
    n = len(weights)
    positions = (offset + np.arange(n)) / n
    idx = np.searchsorted(np.cumsum(weights), positions, side="right")
    return np.minimum(idx, n - 1).astype(np.int64)


def systematic_resample_rows(
    weights: NDArray[np.float64], offsets: NDArray[np.float64]
) -> NDArray[np.int64]:
    """:func:`systematic_resample` of every row of ``weights (R, N)`` at once.

    Args:
        weights: ``(R, N)`` rows of normalised weights.
        offsets: ``(R,)`` one uniform offset per row.

    Returns:
        ``(R, N)`` indices into each row.
    """
    r, n = weights.shape
    cum = np.cumsum(weights, axis=1)
    shift = 2.0 * np.arange(r)[:, None]  # rows occupy disjoint, increasing intervals
    pos = (offsets[:, None] + np.arange(n)) / n + shift
    flat = np.searchsorted((cum + shift).ravel(), pos.ravel(), side="right")
    idx = flat.reshape(r, n) - n * np.arange(r)[:, None]
    return np.minimum(idx, n - 1).astype(np.int64)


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


class ParticleBank:
    """The particle filters of all live tracks, stacked for vectorised steps.

    State per particle ``x = (x, y, vx, vy)`` (world frame; m, m/s).

    Attributes:
        particles: ``(T, N, 4)`` states of ``T`` filters with ``N`` particles each.
        weights: ``(T, N)`` normalised weights.
    """

    def __init__(self, n_particles: int, rng: np.random.Generator):
        self.n = n_particles
        self.rng = rng
        self.particles = np.zeros((0, n_particles, 4))
        self.weights = np.zeros((0, n_particles))

    def __len__(self) -> int:
        return int(self.particles.shape[0])

    def add(self, mean: NDArray[np.float64], pos_sigma: float, vel_sigma: float) -> None:
        """Append a filter with particles ``~ N(mean (4,), diag(σp, σp, σv, σv)²)``."""
        sig = np.array([pos_sigma, pos_sigma, vel_sigma, vel_sigma])
        p = np.asarray(mean, dtype=np.float64) + self.rng.standard_normal((self.n, 4)) * sig
        self.particles = np.concatenate([self.particles, p[None]])
        self.weights = np.concatenate([self.weights, np.full((1, self.n), 1.0 / self.n)])

    def keep(self, mask: NDArray[np.bool_]) -> None:
        """Keep only the filters where ``mask (T,)`` is True."""
        self.particles = self.particles[mask]
        self.weights = self.weights[mask]

    def predict(self, dt: float, accel_sigma: float, max_speed: float) -> None:
        """Constant-velocity step with white acceleration over ``dt`` seconds, all filters."""
        if dt <= 0 or len(self) == 0:
            return
        p = self.particles
        a = self.rng.standard_normal((*p.shape[:2], 2)) * accel_sigma
        p[..., :2] += p[..., 2:] * dt + (0.5 * dt * dt) * a
        p[..., 2:] += dt * a
        sp2 = p[..., 2] ** 2 + p[..., 3] ** 2
        fast = sp2 > max_speed * max_speed
        if fast.any():
            p[fast, 2:] *= (max_speed / np.sqrt(sp2[fast]))[:, None]

    def update(self, which: NDArray[np.int64], z: NDArray[np.float64], sigma: float) -> None:
        """Gaussian position likelihood around ``z (K, 2)`` for filters ``which (K,)``;
        each filter whose effective sample size falls below ``N/2`` is resampled."""
        if which.size == 0:
            return
        pp = self.particles[which, :, :2]
        d2 = ((pp - z[:, None, :]) ** 2).sum(axis=2)
        logw = np.log(np.maximum(self.weights[which], 1e-300)) - 0.5 * d2 / (sigma * sigma)
        logw -= logw.max(axis=1, keepdims=True)
        w = np.exp(logw)
        w /= w.sum(axis=1, keepdims=True)
        self.weights[which] = w
        neff = 1.0 / (w * w).sum(axis=1)
        rows = np.flatnonzero(neff < 0.5 * self.n)
        if rows.size:
            f = which[rows]
            idx = systematic_resample_rows(w[rows], self.rng.random(rows.size))
            self.particles[f] = self.particles[f[:, None], idx]
            self.weights[f] = 1.0 / self.n

    def means(self) -> NDArray[np.float64]:
        """``(T, 4)`` weighted mean states."""
        return np.einsum("tn,tnk->tk", self.weights, self.particles)


@dataclass
class Track:
    """A tracked person (snapshot returned by :meth:`LaserTracker.update`).

    Attributes:
        id: identity (1, 2, …, never reused).
        x, y: estimated position, world frame, metres.
        vx, vy: estimated velocity, m/s.
        observed: associated with a blob at this step (False = coasting).
        hits: number of steps with an association.
        last_seen: time of the last association, seconds.
        born: time of birth, seconds.
        backfill: at the birth step only, the candidate's earlier sightings
            ``(t, x, y)`` (s, world m) — the steps before ``birth_hits`` were reached,
            which a caller may write as observed rows of this track; empty afterwards.
    """

    id: int
    x: float
    y: float
    vx: float
    vy: float
    observed: bool
    hits: int
    last_seen: float
    born: float
    backfill: tuple[tuple[float, float, float], ...] = ()


@dataclass
class _Active:
    id: int
    hits: int
    last_seen: float
    born: float
    observed: bool = False
    backfill: tuple[tuple[float, float, float], ...] = ()


@dataclass
class _Candidate:
    xy: NDArray[np.float64]
    first_xy: NDArray[np.float64]
    first_t: float
    t: float
    hits: int
    path: list[tuple[float, float, float]] = field(default_factory=list)


class LaserTracker:
    """Per-time-step multi-person tracker (see module docstring).

    Usage::

        tracker = LaserTracker(TrackerConfig(seed=0))
        for t, blobs in steps:
            tracks = tracker.update(t, blobs)
    """

    def __init__(self, config: TrackerConfig | None = None):
        self.config = config or TrackerConfig()
        self.rng = np.random.default_rng(self.config.seed)
        self.tracks: list[_Active] = []
        self.bank = ParticleBank(self.config.n_particles, self.rng)
        self._pred = np.zeros((0, 2))
        self.candidates: list[_Candidate] = []
        self.t: float | None = None
        self.next_id = 1
        self._close: dict[tuple[int, int], tuple[float, float]] = {}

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

    def _spawn(
        self,
        mean: NDArray[np.float64],
        hits: int,
        t: float,
        path: tuple[tuple[float, float, float], ...] = (),
    ) -> None:
        cfg = self.config
        self.bank.add(mean, cfg.init_pos_sigma_m, cfg.init_vel_sigma)
        self.tracks.append(_Active(self.next_id, hits, t, t, True, path))
        self.next_id += 1

    # ------------------------------------------------------------------ death
    def _deaths(self, t: float, dt: float) -> None:
        cfg = self.config
        alive = np.array([t - tr.last_seen <= cfg.max_unseen_s for tr in self.tracks], bool)
        if not alive.all():
            self._drop(alive)
        if len(self.tracks) < 2:
            self._close.clear()
            return
        means = self.bank.means()[:, :2]
        d = np.hypot(means[:, None, 0] - means[None, :, 0], means[:, None, 1] - means[None, :, 1])
        close: dict[tuple[int, int], tuple[float, float]] = {}
        dead: set[int] = set()
        ii, jj = np.nonzero(np.triu(d < cfg.merge_dist_m, 1))
        for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
            a, b = self.tracks[i], self.tracks[j]
            key = (a.id, b.id)
            since, dur = self._close.get(key, (t, 0.0))
            close[key] = (since, dur + dt)
            young = cfg.merge_max_age_s <= 0 or since - max(a.born, b.born) < cfg.merge_max_age_s
            if dur + dt > cfg.merge_time_s and young:
                dead.add(b.id if (b.hits, -b.born) < (a.hits, -a.born) else a.id)
        self._close = close
        if dead:
            self._drop(np.array([tr.id not in dead for tr in self.tracks], bool))

    def _drop(self, keep: NDArray[np.bool_]) -> None:
        self.tracks = [tr for tr, k in zip(self.tracks, keep.tolist(), strict=True) if k]
        self.bank.keep(keep)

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
        dt = 0.0 if self.t is None else float(t - self.t)
        if dt < 0:
            raise ValueError(f"time went backwards: {t} < {self.t}")
        self.t = float(t)
        self.bank.predict(dt, cfg.accel_sigma, cfg.max_speed)
        self._pred = self.bank.means()[:, :2] if self.tracks else np.zeros((0, 2))
        for tr in self.tracks:
            tr.observed = False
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
            tr.observed = True
            tr.hits += 1
            tr.last_seen = self.t
        if which:
            self.bank.update(np.array(which, np.int64), np.stack(zs), cfg.meas_sigma_m)
        self._births(self.t, blobs, free)
        self._deaths(self.t, dt)
        out = []
        means = self.bank.means() if self.tracks else np.zeros((0, 4))
        for tr, m in zip(self.tracks, means.tolist(), strict=True):
            out.append(
                Track(
                    tr.id,
                    m[0],
                    m[1],
                    m[2],
                    m[3],
                    tr.observed,
                    tr.hits,
                    tr.last_seen,
                    tr.born,
                    tr.backfill,
                )
            )
            tr.backfill = ()
        return out
