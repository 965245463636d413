"""Configuration of the activity stage (:func:`pipeline.activity.run.run_activity`),
nested by stage: segmentation / clustering / interactions / prediction / anomaly.

Validated like every pipeline config (:mod:`pipeline.config_model`): types, ranges,
finiteness and unknown keys are checked on construction and by :func:`activity_config`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import field
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field

from pipeline.config_model import (
    Fraction,
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    Probability,
    config_dataclass,
    override,
)

from .anomaly import WINDOW_S
from .resample import RESAMPLE_STEP_S
from .symbols import FAST_STEP_M, STATIONARY_THRESHOLD_M, STILL_STEP_M

__all__ = [
    "MOVED_FIELDS",
    "ActivityConfig",
    "AnomalyConfig",
    "ClusteringConfig",
    "CoMovingConfig",
    "InteractionConfig",
    "PredictionConfig",
    "SegmentationConfig",
    "activity_config",
]


@config_dataclass
class SegmentationConfig:
    """Segmentation of a track's symbol sequence (paper §4).

    Attributes:
        method: ``"auto"`` (sliding window for tracks longer than ``sliding_window``
            symbols, else recursive), ``"offline"`` (recursive JS split with the
            Bernaola-Galván stop) or ``"sliding"``.
        confidence: significance level of the recursive split, in (0, 1).
        min_symbols: shortest segment, symbols.
        min_edge_symbols: shortest first or last segment of a track (the activity cut
            short by the person coming into view or leaving it), symbols, at most
            ``min_symbols``.
        sliding_window: window of the sliding-window variant, symbols.
        sliding_confidence: its significance level, in (0, 1).
        symbols: the alphabet the change points are found on: ``"motion"`` (length and
            2-s travel of each step, still or shuffling when stationary, the same in
            every direction,
            :func:`.symbols.motion_symbols`) or ``"displacement"`` (the paper's nine
            canonical displacements). The segments' distributions (clustering,
            interactions) are always those of the canonical displacements.
        fast_m: a moving step at least this long is fast in the motion alphabet, m per
            resampled step.
        still_m: a step shorter than this is still in the motion alphabet (longer ones
            up to ``stationary_m`` are shuffles), m per resampled step.
    """

    method: Literal["auto", "offline", "sliding"] = "auto"
    confidence: Probability = 0.9
    min_symbols: PosInt = 10
    min_edge_symbols: PosInt = 6
    sliding_window: PosInt = 400
    sliding_confidence: Probability = 0.999
    symbols: Literal["motion", "displacement"] = "motion"
    fast_m: NonNegFloat = FAST_STEP_M
    still_m: NonNegFloat = STILL_STEP_M


@config_dataclass
class ClusteringConfig:
    """Clustering of all segments (paper §5): number of clusters indoors (symmetric KL of
    the segments' distributions, paper 15) and outdoors (spline point distance, paper 20).

    Attributes:
        max_segments: the hierarchical clustering holds an ``(M, M)`` distance matrix
            (8 bytes × M², twice); with more segments than this, this many (evenly
            spread in segment order) are clustered and every other segment joins the
            nearest cluster prototype, so memory stays bounded in long sessions (the
            3.5-h courtyard has about 1,500 segments).
    """

    indoor_clusters: PosInt = 15
    outdoor_clusters: PosInt = 20
    max_segments: PosInt = 4000


@config_dataclass
class CoMovingConfig:
    """The paper's second interaction case, two people moving the same way (§7.2):
    following each other or side by side (:func:`.interactions.detect_co_moving`).

    Attributes:
        enabled: detect co-moving pairs (``interactions.co_moving`` of ``activity.json``).
        step_s: common time grid of the two tracks, s.
        velocity_window_s: velocities are central differences over this window, s.
        min_speed: both people move at least this fast, m/s.
        min_cos: the cosine of the angle between their velocities is at least this.
        min_speed_ratio: slower speed / faster speed is at least this.
        max_lag_s: the follower is where the leader was at most this long ago, s.
        path_m: … within this distance (side by side: lag 0, lateral offset ≤ this), m.
        max_distance_m: and the two are at most this far apart at the same time, m.
        side_along_m: an interaction whose median separation along the direction of
            motion is at most this is ``walking_together``, else ``following``, m.
        stop_m: two people who both stand (speed < ``min_speed``) at most this far apart
            are still together: a joint stop extends a co-moving run but never starts
            one, m.
        gap_s: runs separated by at most this are one, s.
        min_duration_s: shortest interaction reported (moving and stopped together), s;
            short because a tracker loses one of two people walking close together
            (tuned on corridor seeds 1–2: 2 s gives recall 0.91, 4 s 0.66).
        min_moving_s: … of which at least this long co-moving, s.
        max_track_gap_s: a track is not interpolated across a time gap longer than this, s.
    """

    enabled: bool = True
    step_s: PosFloat = 0.5
    velocity_window_s: PosFloat = 2.0
    min_speed: NonNegFloat = 0.3
    min_cos: Annotated[float, Field(ge=-1, le=1)] = 0.8
    min_speed_ratio: Fraction = 0.6
    max_lag_s: NonNegFloat = 3.0
    path_m: NonNegFloat = 1.0
    max_distance_m: NonNegFloat = 4.0
    side_along_m: NonNegFloat = 0.8
    stop_m: NonNegFloat = 1.5
    gap_s: NonNegFloat = 2.0
    min_duration_s: NonNegFloat = 2.0
    min_moving_s: NonNegFloat = 2.0
    max_track_gap_s: PosFloat = 5.0


@config_dataclass
class InteractionConfig:
    """Interaction candidates (paper §7).

    Attributes:
        kl_bits: concurrent segments of two tracks with symmetric KL below this (bits).
        min_overlap_s: shortest overlap of two segments, s.
        min_pair_overlap_s: track pairs with at least this much candidate overlap are
            ranked, s.
        max_candidates_listed: candidates written to ``activity.json``.
        stationary_filter: leave candidates whose two segments are both stationary out
            of the pair ranking (the paper's known false positive: two people sitting
            are "similar"); False ranks them like the others (the paper's method, the
            baseline of failure mode g in the validity suite).
        co_moving: the second interaction case (people moving the same way).
    """

    kl_bits: NonNegFloat = 0.5
    min_overlap_s: NonNegFloat = 5.0
    min_pair_overlap_s: NonNegFloat = 30.0
    max_candidates_listed: NonNegInt = 50
    stationary_filter: bool = True
    co_moving: CoMovingConfig = field(default_factory=CoMovingConfig)


@config_dataclass
class PredictionConfig:
    """Prediction of the next interaction (indoors, paper §7.3).

    Attributes:
        history_lengths: label-history lengths ``h`` evaluated (each ≥ 1).
        max_tracks: at most this many persons are paired.
        train_fraction: the Markov models learn from this first fraction of the session.
        folds: 1 — train on that first part, test on the rest (the paper's protocol);
            2 — then also train on the rest and test on the first part (2-fold
            cross-validation: every activity is tested once).
        min_interval_s: activity changes closer than this are one change, s.
        sequences: a person is a ``"track"`` or the tracks re-identified by their
            ``"place"`` (desk).
        place_min_s: a track's place is its longest stationary segment if at least this
            long, s.
        place_radius_m: places within this distance are one desk, m.
        bootstrap_resamples: resamples (over pairs of persons) of the recall / precision
            intervals (0: none).
        bootstrap_seed: seed of the bootstrap (``numpy.random.default_rng``).
        bootstrap_level: coverage of the intervals.
    """

    history_lengths: tuple[PosInt, ...] = (7, 8, 9, 10, 11, 12, 13)
    max_tracks: PosInt = 200
    train_fraction: Probability = 0.5
    folds: Literal[1, 2] = 2
    min_interval_s: NonNegFloat = 5.0
    sequences: Literal["track", "place"] = "place"
    place_min_s: NonNegFloat = 60.0
    place_radius_m: NonNegFloat = 0.5
    bootstrap_resamples: NonNegInt = 1000
    bootstrap_seed: NonNegInt = 0
    bootstrap_level: Probability = 0.95

    def __post_init__(self) -> None:
        if not self.history_lengths:
            raise ValueError("history_lengths needs at least one length")


@config_dataclass
class AnomalyConfig:
    """Anomaly detection (paper §6).

    Attributes:
        window_s: counting window, s.
        threshold: a window is flagged when a cluster's upper-tail probability is below
            this, in (0, 1).
        model: ``"compound"`` (parties of people who arrive together) or ``"poisson"``
            (the paper's).
        group_gap_s: same-cluster starts within this time are one party, s.
        group_radius_m: … and within this distance, m.
    """

    window_s: PosFloat = WINDOW_S
    threshold: Probability = 1e-4
    model: Literal["compound", "poisson"] = "compound"
    group_gap_s: NonNegFloat = 2.0
    group_radius_m: NonNegFloat = 2.0


#: the flat keys of the first ActivityConfig layout → their nested path (for error hints)
MOVED_FIELDS = {
    "confidence": "segmentation.confidence",
    "min_segment_symbols": "segmentation.min_symbols",
    "sliding_window": "segmentation.sliding_window",
    "sliding_confidence": "segmentation.sliding_confidence",
    "indoor_clusters": "clustering.indoor_clusters",
    "outdoor_clusters": "clustering.outdoor_clusters",
    "interaction_kl_bits": "interactions.kl_bits",
    "min_overlap_s": "interactions.min_overlap_s",
    "min_pair_overlap_s": "interactions.min_pair_overlap_s",
    "max_candidates_listed": "interactions.max_candidates_listed",
    "history_lengths": "prediction.history_lengths",
    "prediction_max_tracks": "prediction.max_tracks",
    "prediction_train_fraction": "prediction.train_fraction",
    "prediction_min_interval_s": "prediction.min_interval_s",
    "sequences": "prediction.sequences",
    "place_min_s": "prediction.place_min_s",
    "place_radius_m": "prediction.place_radius_m",
    "anomaly_window_s": "anomaly.window_s",
    "anomaly_threshold": "anomaly.threshold",
    "anomaly_model": "anomaly.model",
    "anomaly_group_gap_s": "anomaly.group_gap_s",
    "anomaly_group_radius_m": "anomaly.group_radius_m",
}


@config_dataclass
class ActivityConfig:
    """Parameters of the activity stage (seconds, metres, bits), nested by stage.

    Attributes:
        environment: ``"indoor"``, ``"outdoor"`` or ``"auto"`` (from the dataset's
            environment name, :func:`environment_kind`).
        resample_s: resampling step of the tracks, s.
        stationary_m: a step shorter than this is the stationary symbol, m.
        min_track_s: shorter tracks (pieces) are not segmented, s.
        max_gap_s: a track is cut into pieces (visits) at time gaps longer than this, s.
        stationary_p0: a segment is stationary when its probability of the stationary
            symbol is at least this (interactions, places).
        segmentation, clustering, interactions, prediction, anomaly: the stages.

    The flat keys of the first layout (``confidence``, ``anomaly_model`` …) are not
    accepted; an override that uses one is told its nested path (:data:`MOVED_FIELDS`).
    """

    MOVED_FIELDS: ClassVar[dict[str, str]] = MOVED_FIELDS

    environment: Literal["auto", "indoor", "outdoor"] = "auto"
    resample_s: PosFloat = RESAMPLE_STEP_S
    stationary_m: NonNegFloat = STATIONARY_THRESHOLD_M
    min_track_s: NonNegFloat = 3.0
    max_gap_s: PosFloat = 5.0
    stationary_p0: Fraction = 0.8
    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    clustering: ClusteringConfig = field(default_factory=ClusteringConfig)
    interactions: InteractionConfig = field(default_factory=InteractionConfig)
    prediction: PredictionConfig = field(default_factory=PredictionConfig)
    anomaly: AnomalyConfig = field(default_factory=AnomalyConfig)


def activity_config(changes: Mapping[str, Any] | ActivityConfig | None = None) -> ActivityConfig:
    """An :class:`ActivityConfig` from nested overrides (a mapping) or as is.

    Raises:
        VigilError: unknown or moved key, wrong type, out of range (field ``activity.…``).
    """
    if isinstance(changes, ActivityConfig):
        return changes
    if not changes:
        return ActivityConfig()
    return override(ActivityConfig(), changes, "activity")
