"""Shared parts of vigil's laser people trackers (waist blobs, :mod:`.tracker`; leg
pairs, :mod:`.legs`): the stacked particle filters, the track snapshot, and
:class:`PeopleTracker` — the per-step prediction, spawning, death and duplicate
suppression both trackers use. World frame, metres, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ParticleBank",
    "PeopleTracker",
    "Track",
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
        #: cached :meth:`means` of the current state (None: stale)
        self._means: NDArray[np.float64] | None = None

    def __len__(self) -> int:
        return int(self.particles.shape[0])

    def add(self, mean: NDArray[np.float64], pos_sigma: float, vel_sigma: float) -> None:
        """Append a filter with particles ``~ N(mean (4,), diag(σp, σp, σv, σv)²)``."""
        sig = np.array([pos_sigma, pos_sigma, vel_sigma, vel_sigma])
        p = np.asarray(mean, dtype=np.float64) + self.rng.standard_normal((self.n, 4)) * sig
        self.particles = np.concatenate([self.particles, p[None]])
        self.weights = np.concatenate([self.weights, np.full((1, self.n), 1.0 / self.n)])
        self._means = None

    def keep(self, mask: NDArray[np.bool_]) -> None:
        """Keep only the filters where ``mask (T,)`` is True."""
        self.particles = self.particles[mask]
        self.weights = self.weights[mask]
        if self._means is not None:  # each row's mean is its own: the kept rows stay valid
            self._means = self._means[mask]

    def predict(self, dt: float, accel_sigma: float, max_speed: float) -> None:
        """Constant-velocity step with white acceleration over ``dt`` seconds, all filters."""
        if dt <= 0 or len(self) == 0:
            return
        self._means = None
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
        self._means = None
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
        """``(T, 4)`` weighted mean states (computed once per state: the array is shared,
        do not modify it)."""
        if self._means is None:
            self._means = np.einsum("tn,tnk->tk", self.weights, self.particles)
        return self._means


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
    """A live person inside a tracker (the snapshot is :class:`Track`)."""

    id: int
    hits: int
    last_seen: float
    born: float
    observed: bool = False
    backfill: tuple[tuple[float, float, float], ...] = ()


class PeopleTracker:
    """Base of the laser people trackers: one particle filter per person in a
    :class:`ParticleBank`, predicted each step, born by :meth:`_spawn`, dropped when unseen
    or a duplicate (:meth:`_deaths`), reported as :class:`Track` snapshots.

    ``config`` must carry ``n_particles, seed, accel_sigma, max_speed, init_pos_sigma_m,
    init_vel_sigma, max_unseen_s, merge_dist_m, merge_time_s, merge_max_age_s`` (see
    :class:`.tracker.TrackerConfig`).
    """

    def __init__(self, config: Any):
        self.config = config
        self.rng = np.random.default_rng(config.seed)
        self.tracks: list[_Active] = []
        self.bank = ParticleBank(config.n_particles, self.rng)
        #: (T, 2) predicted positions of the live tracks at the current step
        self._pred = np.zeros((0, 2))
        self.candidates: list[Any] = []
        self.t: float | None = None
        self.next_id = 1
        #: per pair of track ids close together: (since s, for how long s)
        self._close: dict[tuple[int, int], tuple[float, float]] = {}

    def _predict(self, t: float) -> float:
        """Start the step at ``t`` s: predict every filter over ``dt`` (returned, s),
        set :attr:`_pred`, mark every track unobserved."""
        cfg = self.config
        dt = 0.0 if self.t is None else float(t - self.t)
        if dt < 0:
            raise ValueError(f"time went backwards: {t} < {self.t}")
        self.t = float(t)
        self.bank.predict(dt, cfg.accel_sigma, cfg.max_speed)
        self._pred = self.bank.means()[:, :2] if self.tracks else np.zeros((0, 2))
        for tr in self.tracks:
            tr.observed = False
        return dt

    def _seen(self, tr: _Active) -> None:
        tr.observed = True
        tr.hits += 1
        tr.last_seen = float(self.t or 0.0)

    def _spawn(
        self,
        mean: NDArray[np.float64],
        hits: int,
        t: float,
        path: tuple[tuple[float, float, float], ...] = (),
    ) -> None:
        """A new track at state ``mean (4,)`` after ``hits`` sightings, born at ``t`` s;
        ``path``: its earlier sightings ``(t, x, y)`` (the snapshot's backfill)."""
        cfg = self.config
        self.bank.add(mean, cfg.init_pos_sigma_m, cfg.init_vel_sigma)
        self.tracks.append(_Active(self.next_id, hits, t, t, True, path))
        self.next_id += 1

    def _deaths(self, t: float, dt: float) -> None:
        """Drop tracks unseen for more than ``max_unseen_s``; of two tracks closer than
        ``merge_dist_m`` for more than ``merge_time_s`` drop the one with fewer hits,
        if the younger was born less than ``merge_max_age_s`` before they came close
        (0 = any age)."""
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
        """Keep only the tracks (and filters) where ``keep (T,)`` is True."""
        self.tracks = [tr for tr, k in zip(self.tracks, keep.tolist(), strict=True) if k]
        self.bank.keep(keep)

    def _snapshots(self) -> list[Track]:
        """Every live track as a :class:`Track`, oldest first; a birth's backfill is
        reported once."""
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
