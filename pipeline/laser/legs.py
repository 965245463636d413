"""Leg-pairing people tracker for leg-level lasers (~0.3 m), beside the waist model.

At waist height (:class:`.tracker.LaserTracker`) a person is one blob; at shin height a
person is two legs that swing past each other, hide each other from a laser and merge
into one arc at mid-stance. This tracker follows the joint leg tracker of the ROS
``leg_tracker`` (Leigh et al., 2015) and Arras et al. (2008): legs are detected per
step (:mod:`.legs_detect`), and *people* — not single legs — are the tracked objects,
each a particle filter over its centre (the :class:`.tracker.ParticleBank` of the waist
model: constant velocity, white acceleration, world frame, metres). Per step
(:meth:`LegTracker.update`):

1. **Predict** every person with the kinematic model over ``dt``.
2. **Associate** legs to people at the track level, jointly: every person offers two
   leg slots, a pair detection (two shins in one arc) fills two; the assignment of leg
   units to slots minimising the total leg-to-predicted-centre distance, gated at
   ``gate_m``, is solved exactly (:func:`scipy.optimize.linear_sum_assignment`). So two
   people crossing each other keep their own legs, and one person never takes more
   than two. Two legs given to one person must be within ``pair_max_m`` of each other
   (else only the nearer is kept).
3. **Update**: two legs (or one pair) measure the centre as their midpoint, with
   ``meas_sigma_two_m``; a single visible leg — the other hidden behind it, along the
   beam, or out of view — measures ``lone_leg_push_m`` beyond the leg along its beam,
   with the larger ``meas_sigma_one_m``, so the filter leans on its prediction. A
   person with no leg coasts on the kinematic model (one hidden leg or both, for up to
   ``max_unseen_s``).
4. **Birth**: free legs away from every person (``birth_exclusion_m``) are paired,
   nearest first, within ``pair_max_m`` (midpoint), pair detections count as paired,
   other legs stay single. A candidate continued in ``birth_hits`` consecutive steps
   (each within ``birth_radius_m`` of the previous), paired in at least
   ``birth_min_paired`` of them, and having moved ``birth_min_travel_m`` becomes a
   person — the ``leg_tracker`` rule that a leg pair must travel together before it is
   a person: a table or chair leg (or a pair of them) that never moves never becomes
   one. A person who stands still from the moment they appear (vigil's walkers stand
   for a second where they enter) is born after ``birth_static_s`` if their two legs
   were seen at most ``birth_stance_max_m`` apart in ``birth_hits`` sightings.
5. **Death** and duplicate suppression as in the waist model (shared:
   :class:`.particles.PeopleTracker`).

Output: the :class:`.tracker.Track` snapshots of the waist model, so the pipeline
(:mod:`.run`, ``tracker_model: legs``) writes the same ``tracks_ground.parquet``.
Randomness comes from one ``np.random.Generator`` seeded by ``LegTrackerConfig.seed``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from pipeline.config_model import NonNegFloat, NonNegInt, PosFloat, PosInt, config_dataclass

from .legs_detect import LegDetection, LegDetectorConfig
from .particles import PeopleTracker, Track

__all__ = ["LegTracker", "LegTrackerConfig"]

_BIG = 1e6


@config_dataclass
class LegTrackerConfig:
    """Leg-pairing tracker parameters (metres, seconds).

    Attributes:
        detector: leg-candidate detection (:class:`.legs_detect.LegDetectorConfig`).
        n_particles: particles per person.
        gate_m: maximum leg-to-predicted-centre distance for association.
        pair_max_m: two legs of one person are at most this far apart.
        meas_sigma_two_m: standard deviation of a two-leg (midpoint) measurement.
        meas_sigma_one_m: standard deviation of a single-leg measurement.
        lone_leg_push_m: a single leg measures the centre this far beyond it, along
            its beam (the hidden leg is behind it).
        accel_sigma: white-acceleration standard deviation, m/s².
        init_pos_sigma_m, init_vel_sigma: spread of a new person's particles.
        max_speed: particle speeds are clipped to this, m/s.
        birth_hits: consecutive sightings of a candidate before it becomes a person.
        birth_radius_m: candidate continuation radius between steps.
        birth_min_paired: sightings of a candidate with two legs needed for a birth.
        birth_min_travel_m: a candidate must have moved this far from where it was
            first seen (static legs of furniture are no people) — or:
        birth_static_s, birth_stance_max_m: a candidate seen for this long whose legs
            were paired no farther apart than a standing stance in ``birth_hits`` of
            its sightings is a person standing still (table and chair legs stand
            farther apart; a single leg is never paired).
        birth_exclusion_m: free legs this close to a person start no candidate.
        max_unseen_s: a person unseen for longer than this dies.
        merge_dist_m, merge_time_s: duplicate-track suppression.
        merge_max_age_s: only a person born less than this before it came close to
            another is a duplicate (0 = any age, as the leg tracker was tuned).
        seed: seed of the particle noise.
    """

    detector: LegDetectorConfig = field(default_factory=LegDetectorConfig)
    n_particles: PosInt = 100
    gate_m: PosFloat = 0.5
    pair_max_m: PosFloat = 0.6
    meas_sigma_two_m: PosFloat = 0.06
    meas_sigma_one_m: PosFloat = 0.12
    lone_leg_push_m: NonNegFloat = 0.08
    accel_sigma: NonNegFloat = 2.5
    init_pos_sigma_m: NonNegFloat = 0.05
    init_vel_sigma: NonNegFloat = 0.3
    max_speed: PosFloat = 3.0
    birth_hits: PosInt = 3
    birth_radius_m: PosFloat = 0.5
    birth_min_paired: NonNegInt = 1
    birth_min_travel_m: NonNegFloat = 0.2
    birth_static_s: NonNegFloat = 0.5
    birth_stance_max_m: NonNegFloat = 0.35
    birth_exclusion_m: NonNegFloat = 0.45
    max_unseen_s: NonNegFloat = 2.0
    merge_dist_m: NonNegFloat = 0.35
    merge_time_s: NonNegFloat = 1.0
    merge_max_age_s: NonNegFloat = 0.0
    seed: NonNegInt = 0


@dataclass
class _Candidate:
    xy: NDArray[np.float64]
    first_xy: NDArray[np.float64]
    first_t: float
    hits: int
    paired: int
    stance: int


def _lone_centre(det: LegDetection, push: float) -> NDArray[np.float64]:
    """Centre measured from one leg: ``push`` beyond it along its beam (if one-sided)."""
    n = float(np.hypot(*det.ray))
    return det.centre + push * det.ray / n if n > 0.5 else det.centre


class LegTracker(PeopleTracker):
    """Per-step people tracker from leg detections (see module docstring; the
    prediction, deaths and snapshots are :class:`.particles.PeopleTracker`'s).

    Usage::

        tracker = LegTracker(LegTrackerConfig(seed=0))
        for t, legs in steps:  # legs: list[LegDetection] of the step
            tracks = tracker.update(t, legs)
    """

    config: LegTrackerConfig
    candidates: list[_Candidate]

    def __init__(self, config: LegTrackerConfig | None = None):
        super().__init__(config or LegTrackerConfig())

    # ------------------------------------------------------------------ association
    def _associate(self, legs: list[LegDetection]) -> tuple[list[list[int]], list[int]]:
        """Joint assignment of leg units to two slots per person.

        Returns:
            Per person the detection indices given to it (a pair detection appears
            twice), and the detections given to nobody.
        """
        cfg = self.config
        nt = len(self.tracks)
        assigned: list[list[int]] = [[] for _ in range(nt)]
        if not legs:
            return assigned, []
        units = [i for i, d in enumerate(legs) for _ in range(d.n_legs)]
        if nt == 0:
            return assigned, list(range(len(legs)))
        c = np.stack([legs[i].centre for i in units])
        d = np.hypot(c[:, None, 0] - self._pred[None, :, 0], c[:, None, 1] - self._pred[None, :, 1])
        cost = np.where(d < cfg.gate_m, d, _BIG)
        rows, cols = linear_sum_assignment(np.repeat(cost, 2, axis=1))
        for r, s in zip(rows.tolist(), cols.tolist(), strict=True):
            if cost[r, s // 2] < _BIG:
                assigned[s // 2].append(units[r])
        used = np.zeros(len(legs), dtype=bool)
        for k, got in enumerate(assigned):
            if len(got) == 2 and got[0] != got[1]:
                a, b = legs[got[0]].centre, legs[got[1]].centre
                if float(np.hypot(*(a - b))) > cfg.pair_max_m:
                    da = float(np.hypot(*(a - self._pred[k])))
                    db = float(np.hypot(*(b - self._pred[k])))
                    assigned[k] = [got[0]] if da <= db else [got[1]]
            used[assigned[k]] = True
        return assigned, np.flatnonzero(~used).tolist()

    def _measure(self, legs: list[LegDetection], got: list[int]) -> tuple[NDArray, bool]:
        """Centre measurement from a person's legs; True if two legs (or a pair)."""
        if len(got) == 2:
            return 0.5 * (legs[got[0]].centre + legs[got[1]].centre), True
        return _lone_centre(legs[got[0]], self.config.lone_leg_push_m), False

    # ------------------------------------------------------------------ birth
    def _observations(
        self, legs: list[LegDetection], free: list[int]
    ) -> list[tuple[NDArray[np.float64], bool, float]]:
        """Person observations from the free legs: ``(centre (2,), paired, leg
        separation m)`` (separation of a pair detection: half its width; single: inf)."""
        cfg = self.config
        if free and len(self._pred):
            c = np.stack([legs[i].centre for i in free])
            p = self._pred
            dd = np.hypot(c[:, None, 0] - p[None, :, 0], c[:, None, 1] - p[None, :, 1])
            near = (dd < cfg.birth_exclusion_m).any(axis=1).tolist()
            free = [i for i, close in zip(free, near, strict=True) if not close]
        obs: list[tuple[NDArray[np.float64], bool, float]] = []
        single = [i for i in free if legs[i].n_legs == 1]
        obs += [(legs[i].centre, True, 0.5 * legs[i].width_m) for i in free if legs[i].n_legs == 2]
        if len(single) > 1:
            c = np.stack([legs[i].centre for i in single])
            dd = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1])
            ii, jj = np.nonzero(np.triu(dd <= cfg.pair_max_m, 1))
            order = np.argsort(dd[ii, jj], kind="stable")
            taken = np.zeros(len(single), dtype=bool)
            for a, b in zip(ii[order].tolist(), jj[order].tolist(), strict=True):
                if not (taken[a] or taken[b]):
                    taken[a] = taken[b] = True
                    obs.append((0.5 * (c[a] + c[b]), True, float(dd[a, b])))
            single = [i for i, t in zip(single, taken.tolist(), strict=True) if not t]
        obs += [(_lone_centre(legs[i], cfg.lone_leg_push_m), False, np.inf) for i in single]
        return obs

    def _births(self, t: float, legs: list[LegDetection], free: list[int]) -> None:
        cfg = self.config
        obs = self._observations(legs, free)
        grown: list[_Candidate] = []
        used = [False] * len(obs)
        for c in self.candidates:
            best, bd = -1, cfg.birth_radius_m
            for i, (z, _, _) in enumerate(obs):
                dd = float(np.hypot(*(z - c.xy)))
                if not used[i] and dd < bd:
                    best, bd = i, dd
            if best < 0:
                continue  # not continued in this step: dropped
            used[best] = True
            z, paired, sep = obs[best]
            c.xy, c.hits, c.paired = z, c.hits + 1, c.paired + int(paired)
            c.stance += int(sep <= cfg.birth_stance_max_m)
            grown.append(c)
        grown += [
            _Candidate(z, z.copy(), t, 1, int(p), int(sep <= cfg.birth_stance_max_m))
            for (z, p, sep), u in zip(obs, used, strict=True)
            if not u
        ]
        keep = []
        for c in grown:
            moved = float(np.hypot(*(c.xy - c.first_xy)))
            standing = t - c.first_t >= cfg.birth_static_s and c.stance >= cfg.birth_hits
            if (
                c.hits >= cfg.birth_hits
                and c.paired >= cfg.birth_min_paired
                and (moved >= cfg.birth_min_travel_m or standing)
            ):
                span = t - c.first_t
                v = (c.xy - c.first_xy) / span if span > 0 else np.zeros(2)
                self._spawn(np.array([c.xy[0], c.xy[1], v[0], v[1]]), c.hits, t)
            else:
                keep.append(c)
        self.candidates = keep

    # ------------------------------------------------------------------ public
    def update(self, t: float, legs: list[LegDetection]) -> list[Track]:
        """Advance to time ``t`` (seconds) with this step's leg detections.

        Args:
            t: time of the step, seconds (non-decreasing).
            legs: leg detections of the step (:func:`.legs_detect.detect_legs`).

        Returns:
            Every live person (observed this step or coasting), oldest first.
        """
        cfg = self.config
        dt = self._predict(t)
        assigned, free = self._associate(legs)
        groups: dict[bool, tuple[list[int], list[NDArray]]] = {True: ([], []), False: ([], [])}
        for k, (person, got) in enumerate(zip(self.tracks, assigned, strict=True)):
            if not got:
                continue
            z, two = self._measure(legs, got)
            groups[two][0].append(k)
            groups[two][1].append(z)
            self._seen(person)
        for two, sigma in ((True, cfg.meas_sigma_two_m), (False, cfg.meas_sigma_one_m)):
            which, zs = groups[two]
            if which:
                self.bank.update(np.array(which, np.int64), np.stack(zs), sigma)
        self._births(float(t), legs, free)
        self._deaths(float(t), dt)
        return self._snapshots()
