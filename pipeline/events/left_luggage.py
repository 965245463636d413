"""Left-luggage detection on ground-plane tracks (paper §3.2): drop-off and abandon models.

Pipeline, per recording (frames at ``GroundTracks.fps``, positions in ground-plane
metres, world frame):

1. every track is median-smoothed and put on one frame grid
   (:func:`pipeline.events.tracks.grid_tracks`), interpolated over gaps of at most
   ``max_gap_s`` (2 s) and absent inside longer ones — except a luggage track's gap
   that ends within ``luggage_hold_m`` (0.5 m) of where it began, which is an
   occlusion (the bag is held present there; its drop-off evidence E1 reads only the
   observed frames) — and a human track's gap that ends within ``person_hold_m``
   (0.5 m) of where he stood still before it (a lost seated owner found again on his
   seat); a human track's detached runs shorter than ``ghost_s`` (0.5 s) are dropped
   first (ghosts);
2. **drop-off D** (Eq. 4), for every luggage–human pair and frame f, with
   E1 = "the luggage track did not exist ``lag_s`` (0.1 s) ago", E2 = "the luggage
   exists now", E3 = person–luggage distance (m), true when <= ``d_dropoff_m``
   (1.5 m); P(D) = 0.5, P(E_i | D) = 0.99, P(E_i | ¬D) = 0.5. The first frame at
   which some pair's posterior exceeds ``drop_off_threshold`` is the drop-off; of the
   persons above the threshold (those whose track began ``carrier_min_s`` before), the
   ones who stood still while it was set down (within ``setdown_still_m`` of their
   own spot over ``setdown_s`` either side), the one with the smallest median
   distance to the bag over ``owner_window_s`` either side of that frame is the
   owner. With all three pieces
   of evidence true the posterior is 0.99³/(0.99³ + 0.5³) ≈ 0.886, with one false
   at most ≈ 0.80, so the default threshold 0.8 requires all three. Before the
   start of the recording E1 is unknown (missing evidence), so luggage already
   present in the first frame gets no drop-off;
3. **contextual rule**: only drop-off pairs, from their drop-off frame, go on to
   abandon. With ``contextual_rule=False`` (the paper's Table 2 ablation) every
   luggage–human pair does, from the luggage's first frame;
4. **abandon A** (Eq. 4), per pair, per level (warning d = 2 m, alarm d = 3 m) and
   frame f, with E1 = attendance distance ``lag_s`` ago, true when <= d, and
   E2 = attendance distance now, true when > d; P(A) = 0.5, P(E_i | A) = 0.99,
   P(E_i | ¬A) = 0.5 (both true: ≈ 0.797; one false: ≈ 0.038). The *attendance
   distance* is the owner–luggage distance, or 0 on frames where a second party
   attends the luggage (:func:`contracts.pets_rules.second_party_attendance`)
   — an extension of the paper's E1/E2 (owner distance only) so that the onset
   after a second party leaves is detected too;
5. **temporal rule**: a frame with abandon posterior above ``abandon_threshold``
   is an onset; its separation run starts just after the last attended frame
   within the lag window. The event fires at s + round(30 · fps) if the luggage
   stays unattended (and present) throughout — otherwise that onset is discarded
   (the paper: a high-probability frame is discarded when a later one follows
   within 30 s). Exactly the rule of :mod:`contracts.pets_rules`, which
   defines the truth; each event type fires at most once per (luggage, owner)
   pair unless ``refire=True`` (then once per completed 30 s run);
6. **persons involved**: the owner plus every other person within
   ``involved_radius_m`` (3 m) of the luggage for at least ``involved_min_s`` (1 s)
   between its start frame and its first alarm (or the luggage's last frame without
   alarm), not counting the frames on which a track is a segment of the owner
   chain (a fragment of the owner is the owner), united over all pairs
   that went to abandon. A person is a *person chain*
   (:func:`pipeline.events.identity.person_chains`, ``involved_chains``): track
   fragments continued by one another, and every segment of one track id, are one
   person, near the bag for the frames of all of them together; the chain holding the
   owner's track is the owner (``involved_chains=False``: one person per track id); the
   shorter of two tracks on one spot at once (``colocated_m``: a duplicate box) does
   not count on the frames they share;
   **luggage location**: the median of its smoothed positions from its start frame on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from contracts.pets_rules import (
    frames_for,
    involved_mask,
    run_completes,
    second_party_attendance,
)
from pipeline.config_model import NonNegFloat, PosFloat, PosInt, Probability, config_dataclass
from pipeline.events.distributions import Threshold
from pipeline.events.features import pairwise_distance
from pipeline.events.identity import (
    Handoff,
    Segment,
    chain_distance,
    colocated,
    owner_chain,
    person_chains,
    segments,
)
from pipeline.events.model_file import EventModel
from pipeline.events.tracks import GroundTracks, TrackGrid, grid_tracks

__all__ = [
    "LeftLuggageConfig",
    "LeftLuggageResult",
    "abandon_model",
    "detect_left_luggage",
    "drop_off_model",
]

LEVELS = ("warning", "alarm")


@config_dataclass
class LeftLuggageConfig:
    """Parameters of the left-luggage models (distances in metres, times in seconds)."""

    smoothing_frames: PosInt = 5  #: median-filter window (odd, samples; 1 = off)
    #: a track is interpolated over gaps of at most this long (s) and absent inside
    #: longer ones (0 = interpolate over any gap)
    max_gap_s: NonNegFloat = 2.0
    #: a luggage track stays present across a gap of any length that ends within this
    #: (m) of where it began (a bag unobserved behind someone standing in front of it
    #: has not moved; :func:`pipeline.events.tracks.grid_tracks`); 0 = off (the bag is
    #: absent inside gaps longer than ``max_gap_s`` like any track)
    luggage_hold_m: NonNegFloat = 0.5
    #: a person track stays present across a gap of any length that ends within this
    #: (m) of where it began, when the person stood still before it (slower than
    #: ``person_still_m_s`` over 0.5 s): a seated or standing owner the detector lost and
    #: the tracker found again on the same spot never left his bag
    #: (:func:`pipeline.events.tracks.grid_tracks`); 0 = off
    person_hold_m: NonNegFloat = 0.5
    person_still_m_s: NonNegFloat = 0.3  #: see ``person_hold_m`` (m/s)
    #: a human track's run of samples shorter than this (s), cut off from the rest of
    #: the track by gaps longer than ``ghost_gap_s`` and either beyond ``max_gap_s`` of
    #: it or out of reach at ``ghost_jump_m_s``, is a ghost and dropped
    #: (:func:`pipeline.events.tracks.ghost_pieces`: a lost owner's id re-acquired
    #: for a few frames on his bag); 0 = keep every sample
    ghost_s: NonNegFloat = 0.5
    ghost_gap_s: NonNegFloat = 0.2  #: see ``ghost_s``: the gap (s) that cuts a track
    #: see ``ghost_s``: a piece farther from its neighbour than this speed (m/s) times
    #: the gap between them is out of reach (a brisk walk is about 1.7 m/s)
    ghost_jump_m_s: PosFloat = 2.0
    #: a human track's short piece (``ghost_s``) cut off by gaps or by jumps beyond
    #: ``ghost_jump_m_s`` plus ``ghost_slack_m``, lying within this (m) of a luggage
    #: track's median position, is a ghost too
    #: (:func:`pipeline.events.tracks.bag_ghosts`: the id re-acquired on the bag a frame
    #: or two after the owner's last sample); 0 = off
    ghost_bag_m: NonNegFloat = 0.5
    ghost_slack_m: NonNegFloat = 0.5  #: see ``ghost_bag_m``: ground-point noise, m
    lag_s: PosFloat = 0.1  #: "a small time ago" for E1 of both models
    d_dropoff_m: PosFloat = 1.5  #: E3 of drop-off
    prior: Probability = 0.5  #: P(D) and P(A)
    p_evidence_given_h: Probability = 0.99  #: P(E_i | D) and P(E_i | A)
    p_evidence_given_not_h: Probability = 0.5  #: P(E_i | ¬D) and P(E_i | ¬A)
    drop_off_threshold: Probability = 0.8  #: posterior above which a drop-off is detected
    abandon_threshold: Probability = 0.5  #: posterior above which an abandon onset is detected
    warning_distance_m: PosFloat = 2.0
    alarm_distance_m: PosFloat = 3.0
    unattended_s: PosFloat = 30.0  #: temporal rule
    attend_radius_m: PosFloat = 1.0  #: second-party attendance radius
    attend_min_s: PosFloat = 2.0  #: second-party attendance minimum duration
    involved_radius_m: PosFloat = 3.0  #: persons-involved radius
    #: a person is involved only after this long (s, in total) within the radius: track
    #: fragments of a few frames are not people (the truth, without fragments, uses 0)
    involved_min_s: NonNegFloat = 1.0
    #: the owner is chosen among the drop-off persons whose track existed this long (s)
    #: before the drop-off frame (a carrier brought the bag in; a track born with the
    #: luggage is a piece of a silhouette that split with it); all of them when none
    #: did (0 = any drop-off person)
    carrier_min_s: NonNegFloat = 1.0
    #: the owner is the drop-off person (of those above) whose median distance (m) to the
    #: luggage's drop-off position over this long (s) either side of the drop-off frame is
    #: the smallest — not the closest on the one frame, where a companion standing beside
    #: the carrier can be a few centimetres closer for a moment (pets-s6) (0 = that frame)
    owner_window_s: NonNegFloat = 2.0
    #: the owner is chosen among the drop-off persons (of those above) who stood still
    #: while the bag was set down: within this distance (m) of their own median position
    #: over ``setdown_s`` either side of the drop-off frame. A companion swept past the
    #: spot (pets-s6: walking beside the carrier, he swings round him at 1.4–7.5 m/s as
    #: the carrier turns to put the bag down) is not the one setting it down; all of them
    #: when none stood still (0 = off)
    setdown_still_m: NonNegFloat = 0.5
    setdown_s: NonNegFloat = 0.5  #: see ``setdown_still_m`` (s)
    #: owner chain (:mod:`pipeline.events.identity`): a person track segment that starts
    #: within this distance (m, plus ``handoff_speed_m_s`` × the gap) of where a segment of
    #: the owner's ended continues the owner — for the owner's distance to the bag and
    #: for who picks it up (a fragmented owner is no thief); 0 = off (track ids only)
    handoff_m: NonNegFloat = 1.0
    handoff_speed_m_s: NonNegFloat = 1.5  #: owner chain: walking speed over a gap (m/s)
    #: owner chain: longest gap (s) before a continuation — the 2 s the truth's "in the
    #: scene" rule and the loitering person chains bridge (a seated owner is lost for
    #: 1.8 s while he sits down beside the bag: pets-seated seed 10)
    handoff_gap_s: NonNegFloat = 2.0
    handoff_overlap_s: NonNegFloat = 0.5  #: owner chain: how long (s) it may start before the end
    #: owner chain: a continuation's velocity over its first 0.5 s differs from the
    #: owner's over its last 0.5 s by at most this (m/s)
    handoff_velocity_m_s: NonNegFloat = 1.5
    #: owner chain takeover: a track already present that stands still within this
    #: distance (m) of where a still owner's track ended continues him (0 = off)
    handoff_takeover_m: NonNegFloat = 0.75
    #: owner chain takeover: "still" is slower than this (m/s) over 0.5 s
    handoff_still_m_s: NonNegFloat = 0.3
    #: owner chain: two fragments that end and start standing still (slower than
    #: ``handoff_still_m_s`` over this long, s) pass the velocity test whatever their
    #: 0.5-s velocities: a box slides off a standing person before his track dies, and
    #: the next one's slides onto him (0 = off)
    handoff_still_s: NonNegFloat = 2.0
    #: persons involved: of two person tracks present together for ``colocated_s`` whose
    #: ground points are a median of at most this (m) apart, the shorter one's frames
    #: together with the other do not count — two people's centres stay a body's width
    #: (≈ 0.4 m) apart, so a duplicate box on someone is not one more person involved
    #: (:func:`pipeline.events.identity.colocated`; 0 = off)
    colocated_m: NonNegFloat = 0.4
    colocated_s: NonNegFloat = 0.4  #: persons involved: see ``colocated_m`` (s)
    #: persons involved are counted over person chains
    #: (:func:`pipeline.events.identity.person_chains`, with the owner chain's handoff
    #: settings, no takeover): a person's track fragments (a new track continuing where
    #: one ended, moving the same way; the segments of one track id) are one person, and
    #: the chain holding the owner's track is the owner; a chain is involved when its
    #: segments are within ``involved_radius_m`` on ``involved_min_s`` in total. False =
    #: one person per track id (needs ``handoff_m`` > 0)
    involved_chains: bool = True
    contextual_rule: bool = True  #: False = every luggage–human pair goes to abandon
    refire: bool = False  #: fire again after an interruption and a new full run

    def __post_init__(self) -> None:
        if self.smoothing_frames < 1 or self.smoothing_frames % 2 == 0:
            raise ValueError(
                f"smoothing_frames must be a positive odd integer, got {self.smoothing_frames}"
            )
        for name in (
            "lag_s",
            "d_dropoff_m",
            "warning_distance_m",
            "alarm_distance_m",
            "unattended_s",
            "attend_radius_m",
            "attend_min_s",
            "involved_radius_m",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.max_gap_s) and self.max_gap_s >= 0):
            raise ValueError(f"max_gap_s must be a finite number >= 0, got {self.max_gap_s!r}")
        if not (math.isfinite(self.involved_min_s) and self.involved_min_s >= 0):
            raise ValueError(
                f"involved_min_s must be a finite number >= 0, got {self.involved_min_s!r}"
            )
        for name in (
            "prior",
            "p_evidence_given_h",
            "p_evidence_given_not_h",
            "drop_off_threshold",
            "abandon_threshold",
        ):
            value = getattr(self, name)
            if not 0.0 < value < 1.0:
                raise ValueError(f"{name} must be in (0, 1), got {value!r}")
        for name, n_evidence in (("drop_off_threshold", 3), ("abandon_threshold", 2)):
            best = self.max_posterior(n_evidence)
            if getattr(self, name) >= best:
                raise ValueError(
                    f"{name} = {getattr(self, name)} can never be exceeded: with all "
                    f"{n_evidence} pieces of evidence true the posterior is {best:.4f}"
                )

    def grid(self, tracks: GroundTracks) -> TrackGrid:
        """``tracks`` on the frame grid (:func:`~pipeline.events.tracks.grid_tracks`)
        with this config's smoothing, gap and ghost settings."""
        fps = tracks.fps
        max_gap = frames_for(self.max_gap_s, fps) if self.max_gap_s else None
        ghost, ghost_gap = frames_for(self.ghost_s, fps), frames_for(self.ghost_gap_s, fps)
        return grid_tracks(tracks, self.smoothing_frames, max_gap, ghost, ghost_gap,
                           self.ghost_jump_m_s, self.ghost_bag_m, self.ghost_slack_m,
                           self.luggage_hold_m, self.person_hold_m,
                           self.person_still_m_s)  # fmt: skip

    def handoff(self) -> Handoff | None:
        """The owner-chain parameters (:class:`~pipeline.events.identity.Handoff`), or
        None when ``handoff_m`` is 0."""
        if self.handoff_m <= 0:
            return None
        return Handoff(self.handoff_m, self.handoff_speed_m_s, self.handoff_gap_s,
                       self.handoff_overlap_s, self.handoff_velocity_m_s,
                       self.handoff_takeover_m, self.handoff_still_m_s,
                       self.handoff_still_s)  # fmt: skip

    def max_posterior(self, n_evidence: int) -> float:
        """Eq. 4 posterior when all ``n_evidence`` pieces of evidence are true."""
        a = self.p_evidence_given_h**n_evidence * self.prior
        b = self.p_evidence_given_not_h**n_evidence * (1.0 - self.prior)
        return a / (a + b)

    def replace(self, **changes: Any) -> LeftLuggageConfig:
        """A copy with some fields changed."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return LeftLuggageConfig(**values)


def drop_off_model(cfg: LeftLuggageConfig) -> EventModel:
    """Drop-off D vs ¬D. Evidence: E1 ∈ {0, 1} (1 = luggage absent ``lag_s`` ago),
    E2 ∈ {0, 1} (1 = luggage present now), E3 = person–luggage distance (m)."""
    p, q = cfg.p_evidence_given_h, cfg.p_evidence_given_not_h
    return EventModel.single(
        "drop_off",
        {
            "E1": Threshold(0.5, p),
            "E2": Threshold(0.5, p),
            "E3": Threshold(cfg.d_dropoff_m, 1.0 - p),  # true = distance <= d
        },
        prior=cfg.prior,
        negation={
            "E1": Threshold(0.5, q),
            "E2": Threshold(0.5, q),
            "E3": Threshold(cfg.d_dropoff_m, 1.0 - q),
        },
        description="Luggage drop-off (paper §3.2)",
    )


def abandon_model(cfg: LeftLuggageConfig, distance_m: float) -> EventModel:
    """Abandon A vs ¬A at threshold ``distance_m``. Evidence: E1 = attendance distance
    ``lag_s`` ago (m, true when <= d), E2 = attendance distance now (m, true when > d)."""
    p, q = cfg.p_evidence_given_h, cfg.p_evidence_given_not_h
    return EventModel.single(
        "abandon",
        {"E1": Threshold(distance_m, 1.0 - p), "E2": Threshold(distance_m, p)},
        prior=cfg.prior,
        negation={"E1": Threshold(distance_m, 1.0 - q), "E2": Threshold(distance_m, q)},
        description=f"Luggage abandoned at {distance_m} m (paper §3.2)",
    )


@dataclass
class LeftLuggageResult:
    """Output of :func:`detect_left_luggage`.

    ``events``, ``luggage``, ``persons_involved``, ``drop_offs``: the report
    (:meth:`to_dict`), frames are video frame numbers. ``frames``: (F,) frame
    numbers of the posterior arrays. ``drop_off_posterior[(luggage_id, human_id)]``:
    (F,) P(D | E). ``abandon_posterior[(level, luggage_id, owner_id)]``: (F,)
    P(A | E), NaN where not evaluated (before start + lag, after the luggage ends).
    """

    events: list[dict[str, Any]]
    luggage: list[dict[str, Any]]
    persons_involved: int
    drop_offs: list[dict[str, Any]]
    frames: np.ndarray
    drop_off_posterior: dict[tuple[int, int], np.ndarray] = field(default_factory=dict)
    abandon_posterior: dict[tuple[str, int, int], np.ndarray] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """``{"events": [...], "luggage": [...], "persons_involved": int, "drop_offs": [...]}``."""
        return {
            "events": [dict(e) for e in self.events],
            "luggage": [dict(lug) for lug in self.luggage],
            "persons_involved": int(self.persons_involved),
            "drop_offs": [dict(d) for d in self.drop_offs],
        }


def _lagged(values: np.ndarray, lag: int, fill: float) -> np.ndarray:
    """``values`` delayed by ``lag`` frames: out[f] = values[f - lag], ``fill`` for f < lag."""
    out = np.full(values.shape, fill, dtype=float)
    if values.size > lag:
        out[lag:] = values[:-lag]
    return out


def _carriers(
    grid: TrackGrid, humans: np.ndarray, candidates: np.ndarray, before: int
) -> np.ndarray:
    """The drop-off candidates (indices into ``humans``) that could have carried the bag
    in: those whose track had begun by frame index ``before``
    (:attr:`LeftLuggageConfig.carrier_min_s` before the drop-off). A person track born
    with the luggage is a piece of a silhouette that split off with it (pets-s6 seed 12:
    the companion's 1.3-s track, born 2 frames before the bag's, was named owner, and
    the owner's clocks started when it ended). All candidates when none qualifies."""
    if before < 0:
        return candidates
    born = np.array([grid.span(int(humans[c]))[0] for c in candidates], dtype=int)
    old = candidates[born <= before]
    return old if old.size else candidates


def _still(
    grid: TrackGrid, humans: np.ndarray, candidates: np.ndarray, f: int, w: int, limit: float
) -> np.ndarray:
    """The drop-off candidates (indices into ``humans``) that stood still while the bag
    was set down: every position over the frame indices ``f − w .. f + w`` within
    ``limit`` m of the person's median position there
    (:attr:`LeftLuggageConfig.setdown_still_m`); all candidates when none did or
    ``limit`` is 0."""
    if limit <= 0:
        return candidates
    lo, hi = max(0, f - w), min(grid.frames.size, f + w + 1)
    xy = grid.xy[humans[candidates], lo:hi]  # (C, W, 2), NaN where absent
    with np.errstate(invalid="ignore"):
        med = np.nanmedian(xy, axis=1, keepdims=True)
        dev = np.hypot(*np.moveaxis(xy - med, -1, 0))  # (C, W)
        ok = ~(dev > limit).any(axis=1)
    return candidates[ok] if ok.any() else candidates


def _window_distance(grid: TrackGrid, rows: np.ndarray, lrow: int, f: int, w: int) -> np.ndarray:
    """(len(rows),) median distance (m) of each person row to luggage row ``lrow``'s
    position at frame index ``f`` over the frames ``f − w .. f + w``
    (:attr:`LeftLuggageConfig.owner_window_s`), +inf on frames where the person is
    absent (a track fragment present on a few of them is not the carrier); ties keep
    ``rows`` order."""
    lo, hi = max(0, f - w), min(grid.frames.size, f + w + 1)
    d = np.hypot(*np.moveaxis(grid.xy[rows, lo:hi] - grid.xy[lrow, f], -1, 0))  # (R, W)
    return np.median(np.where(np.isfinite(d), d, np.inf), axis=1)


def _drop_offs(
    grid: TrackGrid,
    dist: np.ndarray,
    humans: np.ndarray,
    luggage: np.ndarray,
    cfg: LeftLuggageConfig,
    lag: int,
) -> tuple[list[dict[str, Any]], dict[tuple[int, int], np.ndarray], dict[int, tuple[int, int]]]:
    """Drop-off posteriors of every pair; drop-off records; luggage row → (owner row, frame)."""
    model = drop_off_model(cfg)
    records: list[dict[str, Any]] = []
    posteriors: dict[tuple[int, int], np.ndarray] = {}
    found: dict[int, tuple[int, int]] = {}
    for li, lrow in enumerate(luggage):
        present = grid.observed(lrow).astype(float)  # a held occlusion is no appearance
        e1 = 1.0 - _lagged(present, lag, np.nan)  # NaN before the recording: unknown
        post = np.zeros((humans.size, grid.frames.size))  # (H, F)
        for hi in range(humans.size):
            post[hi] = model.posterior({"E1": e1, "E2": present, "E3": dist[li, hi]})["drop_off"]
        for hi, hrow in enumerate(humans):
            posteriors[(int(grid.ids[lrow]), int(grid.ids[hrow]))] = post[hi]
        high = post > cfg.drop_off_threshold
        cols = np.flatnonzero(high.any(axis=0))
        if cols.size == 0:
            continue
        f = int(cols[0])
        before = f - frames_for(cfg.carrier_min_s, grid.fps)
        candidates = _carriers(grid, humans, np.flatnonzero(high[:, f]), before)
        candidates = _still(grid, humans, candidates, f, frames_for(cfg.setdown_s, grid.fps),
                            cfg.setdown_still_m)  # fmt: skip
        w = frames_for(cfg.owner_window_s, grid.fps)
        owner = int(candidates[np.argmin(_window_distance(grid, humans[candidates], lrow, f, w))])
        found[int(lrow)] = (int(humans[owner]), f)
        records.append(
            {
                "luggage_id": int(grid.ids[lrow]),
                "owner_id": int(grid.ids[humans[owner]]),
                "frame": int(grid.frames[f]),
                "posterior": float(post[owner, f]),
            }
        )
    return records, posteriors, found


def _abandon_events(
    a_dist: np.ndarray,
    attended: np.ndarray,
    start: int,
    stop: int,
    model: EventModel,
    cfg: LeftLuggageConfig,
    lag: int,
    n_frames: int,
) -> tuple[np.ndarray, list[int]]:
    """Abandon posterior (F,) and event frame indices for one pair at one level."""
    f_all = a_dist.size
    post = np.full(f_all, np.nan)
    lo = start + lag
    if lo <= stop:
        now = a_dist[lo : stop + 1]
        before = a_dist[lo - lag : stop + 1 - lag]
        post[lo : stop + 1] = model.posterior({"E1": before, "E2": now})["abandon"]
    with np.errstate(invalid="ignore"):
        onsets = np.flatnonzero(post > cfg.abandon_threshold)
    events: list[int] = []
    last_s = -1
    for f in onsets:
        window = np.flatnonzero(attended[f - lag : f])
        if window.size == 0:  # only possible with a threshold below the E1-false posterior
            continue
        s = int(f - lag + window[-1] + 1)  # just after the last attended frame
        if s == last_s:
            continue
        last_s = s
        if run_completes(attended, s, n_frames, stop):
            events.append(s + n_frames)
            if not cfg.refire:
                break
    return post, events


def _candidates(
    grid: TrackGrid,
    humans: np.ndarray,
    luggage: np.ndarray,
    found: dict[int, tuple[int, int]],
    contextual_rule: bool,
) -> list[tuple[int, int, int]]:
    """(luggage index, owner index, start frame index) triples for the abandon model:
    the detected drop-offs (contextual rule), or every luggage–human pair from the
    luggage's first frame (the Table-2 ablation)."""
    candidates: list[tuple[int, int, int]] = []
    for li, lrow in enumerate(luggage):
        if contextual_rule:
            if int(lrow) in found:
                owner_row, f = found[int(lrow)]
                candidates.append((li, int(np.flatnonzero(humans == owner_row)[0]), f))
        else:
            first, _ = grid.span(int(lrow))
            candidates.extend((li, hi, first) for hi in range(humans.size))
    return candidates


def _luggage_locations(
    grid: TrackGrid, luggage: np.ndarray, luggage_start: dict[int, int]
) -> list[dict[str, Any]]:
    """``[{id, xy}]``: median ground position (m) of each candidate luggage item from its
    (earliest) start frame to its last frame."""
    out = []
    for li in sorted(luggage_start):
        lrow = int(luggage[li])
        _, stop = grid.span(lrow)
        xy = np.nanmedian(grid.xy[lrow, luggage_start[li] : stop + 1], axis=0)  # absent in gaps
        out.append({"id": int(grid.ids[lrow]), "xy": [float(xy[0]), float(xy[1])]})
    return out


def _distances(grid: TrackGrid, luggage: np.ndarray, humans: np.ndarray) -> np.ndarray:
    """(L, H, F) luggage–human distances (m), +inf where either is absent."""
    dist = np.full((luggage.size, humans.size, grid.frames.size), np.inf)
    for li, lrow in enumerate(luggage):
        for hi, hrow in enumerate(humans):
            dist[li, hi] = pairwise_distance(grid.xy[lrow], grid.xy[hrow])
    return dist


def _event(level: str, frame: int, luggage_id: int, owner_id: int) -> dict[str, Any]:
    """One event record (``frame``: video frame number)."""
    return {"type": level, "frame": frame, "luggage_id": luggage_id, "owner_id": owner_id}


def detect_left_luggage(
    tracks: GroundTracks | TrackGrid, config: LeftLuggageConfig | None = None
) -> LeftLuggageResult:
    """Run the drop-off and abandon models on ground-plane tracks.

    ``tracks``: a :class:`GroundTracks` (smoothed here with
    ``config.smoothing_frames``) or an already built :class:`TrackGrid`.
    """
    cfg = config if config is not None else LeftLuggageConfig()
    grid = tracks if isinstance(tracks, TrackGrid) else cfg.grid(tracks)
    fps = grid.fps
    lag = max(1, frames_for(cfg.lag_s, fps))
    n_frames = frames_for(cfg.unattended_s, fps)
    humans = grid.rows("human")
    luggage = grid.rows("luggage")
    n_f = grid.frames.size

    dist = _distances(grid, luggage, humans)

    drop_offs, drop_post, found = _drop_offs(grid, dist, humans, luggage, cfg, lag)

    candidates = _candidates(grid, humans, luggage, found, cfg.contextual_rule)

    models = {
        "warning": abandon_model(cfg, cfg.warning_distance_m),
        "alarm": abandon_model(cfg, cfg.alarm_distance_m),
    }
    thresholds = {"warning": cfg.warning_distance_m, "alarm": cfg.alarm_distance_m}
    # second-party attendance masks per luggage: (H, F)
    attend = {
        li: second_party_attendance(dist[li], fps, cfg.attend_radius_m, cfg.attend_min_s)
        for li in {c[0] for c in candidates}
    }

    events: list[dict[str, Any]] = []
    abandon_post: dict[tuple[str, int, int], np.ndarray] = {}
    involved: set[int] = set()  # track ids, or person-chain indices (``persons``)
    persons: np.ndarray | None = None  # (H,) person chain of each human row's frames
    if cfg.involved_chains and cfg.contextual_rule and cfg.handoff() is not None and candidates:
        persons = _person_labels(grid, humans, cfg.handoff())
    duplicate = _duplicate_frames(grid, humans, cfg)  # (H, F): not counted as involved
    luggage_start: dict[int, int] = {}
    for li, hi, start in candidates:
        lrow = int(luggage[li])
        _, stop = grid.span(lrow)
        lid, oid = int(grid.ids[lrow]), int(grid.ids[humans[hi]])
        luggage_start[li] = min(start, luggage_start.get(li, start))
        others = np.delete(attend[li], hi, axis=0)
        second = others.any(axis=0) if others.size else np.zeros(n_f, dtype=bool)
        owner_d = dist[li, hi]
        chain: list[Segment] = []
        if cfg.contextual_rule and cfg.handoff() is not None:  # the owner's fragments too
            chain = owner_chain(grid, int(humans[hi]), start, cfg.handoff())
            owner_d = chain_distance(grid, chain, lrow)
        a_dist = np.where(second, 0.0, owner_d)
        first_alarm: int | None = None
        for level in LEVELS:
            attended = a_dist <= thresholds[level]
            post, idx = _abandon_events(
                a_dist, attended, start, stop, models[level], cfg, lag, n_frames
            )
            abandon_post[(level, lid, oid)] = post
            events += [_event(level, int(grid.frames[e]), lid, oid) for e in idx]
            if level == "alarm" and idx:
                first_alarm = idx[0]
        end = first_alarm if first_alarm is not None else stop
        min_frames = max(1, frames_for(cfg.involved_min_s, fps)) if cfg.involved_min_s else 1
        off = _off_chain(dist[li], humans, chain)
        off[duplicate] = np.inf
        if persons is None:
            near = involved_mask(off, start, end, cfg.involved_radius_m, min_frames)
            near[hi] = True
            involved.update(int(grid.ids[humans[h]]) for h in np.flatnonzero(near))
        else:
            involved.update(_involved_persons(persons, humans, off, hi, start, end,
                                              cfg.involved_radius_m, min_frames))  # fmt: skip

    luggage_out = _luggage_locations(grid, luggage, luggage_start)

    events.sort(key=lambda e: (e["frame"], LEVELS.index(e["type"]), e["luggage_id"], e["owner_id"]))
    return LeftLuggageResult(
        events=events,
        luggage=luggage_out,
        persons_involved=len(involved),
        drop_offs=drop_offs,
        frames=grid.frames.copy(),
        drop_off_posterior=drop_post,
        abandon_posterior=abandon_post,
    )


def _off_chain(dist: np.ndarray, humans: np.ndarray, chain: list[Segment]) -> np.ndarray:
    """(H, F) person–luggage distances ``dist`` (m) with +inf where the person track is a
    segment of the owner's ``chain``: a fragment of the owner is the owner, not another
    person involved."""
    out = dist.copy()
    row_of = {int(r): h for h, r in enumerate(humans)}
    for seg in chain:
        h = row_of.get(seg.row)
        if h is not None:
            out[h, seg.start : seg.stop + 1] = np.inf
    return out


def _duplicate_frames(grid: TrackGrid, humans: np.ndarray, cfg: LeftLuggageConfig) -> np.ndarray:
    """(H, F) bool: the frames where human row ``humans[h]`` is the shorter segment of a
    co-located pair (:func:`~pipeline.events.identity.colocated`: ``colocated_m``,
    ``colocated_s``; ties: the later start) — a second box on someone already tracked;
    all False when ``colocated_m`` is 0. pets-s6 held-out seed 10: a tight box on the
    owner beside the box over owner and companion, 0.09 m apart for 1.3 s at the
    set-down; pets-s7 seed 5: two tracks on one walker for 5 s, 0.25 m apart; seed 7: a
    fragment born 0.6 s before its successor took over (too early for a continuation),
    0.36 m apart."""
    out = np.zeros((humans.size, grid.frames.size), dtype=bool)
    if cfg.colocated_m <= 0:
        return out
    row_of = {int(r): h for h, r in enumerate(humans)}
    min_f = max(1, frames_for(cfg.colocated_s, grid.fps))
    for a, b, lo, hi in colocated(grid, segments(grid, humans), cfg.colocated_m, min_f):
        dup = b if (b.stop - b.start) <= (a.stop - a.start) else a
        out[row_of[dup.row], lo : hi + 1] = True
    return out


def _person_labels(grid: TrackGrid, humans: np.ndarray, handoff: Handoff) -> np.ndarray:
    """(H, F) int: the person chain (:func:`~pipeline.events.identity.person_chains`,
    no takeover) that human row ``humans[h]`` belongs to on each frame index, −1 where
    the row is absent."""
    labels = np.full((humans.size, grid.frames.size), -1, dtype=int)
    row_of = {int(r): h for h, r in enumerate(humans)}
    for k, chain in enumerate(person_chains(grid, handoff)):
        for seg in chain:
            labels[row_of[seg.row], seg.start : seg.stop + 1] = k
    return labels


def _involved_persons(
    persons: np.ndarray,
    humans: np.ndarray,
    dist: np.ndarray,
    owner: int,
    start: int,
    end: int,
    radius_m: float,
    min_frames: int,
) -> set[int]:
    """Person-chain indices of the owner (human index ``owner``'s chain at ``start``, or
    the first chain it is on from then) and of every person chain whose segments are
    within ``radius_m`` of the luggage on at least ``min_frames`` frame indices of
    ``start..end`` in total. ``persons``: (H, F) chain labels (:func:`_person_labels`);
    ``dist``: (H, F) person–luggage distances (m), +inf on the owner chain's frames
    (:func:`_off_chain`). The chain that holds the owner's track is the owner, not one
    more person."""
    lab = persons[:, start : end + 1]
    with np.errstate(invalid="ignore"):
        near = (dist[:, start : end + 1] <= radius_m) & (lab >= 0)
    own = persons[owner, start:][persons[owner, start:] >= 0]
    out = {int(own[0])} if own.size else set()
    # frames (not samples) within reach per chain: two of its tracks on one frame count once
    pairs = np.unique(np.stack([lab[near], np.nonzero(near)[1]]), axis=1)
    ks, counts = np.unique(pairs[0], return_counts=True)
    out.update(int(k) for k, c in zip(ks, counts, strict=True) if c >= min_frames)
    return out
