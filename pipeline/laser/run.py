"""Laser pipeline on a dataset directory: ``run_laser(DATASET, RUNDIR, config)``.

Reads only the dataset's laser files (``manifest.json``, ``<laser>/meta.json``, the
``t`` and ``ranges`` arrays of the scan chunks) — never the per-beam truth in the same
chunks; ``truth/`` only for the optional oracle upper bound below — and writes:

* ``RUNDIR/tracks_ground.parquet`` — one row per live track per step: ``frame`` (step
  index of the merged scan timeline), ``t`` (s), ``id``, ``type`` (``"human"``),
  ``x``, ``y`` (world m), ``observed`` (False = carried by the kinematic model);
* ``RUNDIR/registration.json`` — laser poses estimated from the scans alone (people
  seen by two lasers and the static background) vs the stored poses, its confidence
  and the poses tracking used (:mod:`.registration`);
* ``RUNDIR/activity.json`` — activity modelling (:func:`pipeline.activity.run.run_activity`)
  of the tracks (key ``tracks``) and, as the upper bound, of the truth trajectories
  (key ``truth``; the only place truth is read, clearly an oracle);
* ``RUNDIR/timing.json`` — seconds per stage and the process's resident high-water mark
  at the end of each (``stages_peak_rss_mb``, MB); ``RUNDIR/run.json`` — what ran on what.

Steps: (1) per-laser background (:class:`.background.BackgroundModel`) from scans spread
evenly over the whole session (offline, as the paper's analysis); (2) pose estimation
from the scans (:func:`.registration.register_lasers`; the stored poses when it is not
confident or ``poses="stored"``); (3) per step, foreground readings of every laser
mapped to the world with the chosen poses, blobs at 10 cm, and
:class:`.tracker.LaserTracker`; (4) track clean-up: the unobserved tail of each track
(coasting after the person left the view) is cut, and tracks observed in fewer than
``min_track_observed`` steps are dropped as spurious; (5) the tracks are chained into
persons (:func:`.reid.relabel_tracks`: short gaps, and the seat a returning person sits
at): the written ``id`` is the person, the added ``track`` column the tracker's id.

Memory is bounded and independent of the session's length (the 3.5-h courtyard peaks
near the 30-min one): (1) keeps only the chosen training scans of each chunk it reads;
(3) reads the scans chunk by chunk, and with ``workers`` = 2 a forked second process
does the reading, foreground and blobs while this one tracks (:mod:`.step_worker`);
(4) is applied step by step (:class:`.track_stream.StreamingCleaner` holds only the
rows not yet decided: the coasting tail of a live track, or a young one) and the rows
go to the parquet file in row groups (:class:`.track_stream.TrackWriter`); the activity
stage reads the tracks back one at a time (:func:`.track_stream.iter_tracks`) and keeps
only their segments, and the truth oracle likewise
(:func:`pipeline.activity.run.iter_truth_tracks`). The outputs are the same bytes as
with everything in memory at once.

Scans of several lasers at the same time (within 1 µs) form one step; lasers at
different rates simply contribute to the steps at which they scan.

Damaged recordings: scan chunks that are missing, truncated or corrupt, and scans missing
inside a chunk, are skipped (the tracker coasts over the gap, the other lasers still
scan) and listed per laser in ``run.json`` (``lasers[i].gaps``: file, scan index range,
time range, problem; ``n_gaps``: scans lost in all). A laser with no readable scan at
all is left out (``lasers[i].used`` false); only when no laser is left is it an error.
"""

from __future__ import annotations

import dataclasses
import heapq
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from contracts import io as contracts_io
from contracts import paths, progress
from contracts.errors import VigilError
from pipeline.activity.config import ActivityConfig
from pipeline.activity.run import (
    environment_kind,
    iter_truth_tracks,
    run_activity_stream,
)
from pipeline.config_model import (
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    config_dataclass,
    config_to_dict,
    override,
)

from .background import BackgroundModel, training_indices
from .blobs import BLOB_GAP_M, Blob, make_blobs
from .legs import LegTracker, LegTrackerConfig
from .legs_detect import LegDetection, detect_legs
from .registration import choose_poses, register_lasers
from .reid import ReidConfig, relabel_tracks
from .scans import LaserInfo, Pose2D, ScanGap, iter_chunks, laser_infos, transform_points
from .step_worker import Deferred, call_in_worker, can_fork, iter_in_worker
from .track_stream import (
    COLUMNS,
    StreamingCleaner,
    TrackWriter,
    clean_tracks,
    iter_tracks,
    track_arrays,
)
from .tracker import LaserTracker, TrackerConfig

__all__ = ["LaserPipelineConfig", "read_tracks", "run_laser", "track_laser_dataset"]


@config_dataclass
class LaserPipelineConfig:
    """Laser pipeline parameters (metres, seconds).

    Attributes:
        poses: laser poses used to merge the lasers: ``"estimated"`` (from the scans
            alone: people seen by two lasers and the background, relaxed over all
            lasers, :mod:`.registration`; the rig placed in the world by the first
            laser's stored pose; falls back to the stored poses when the estimate is
            not confident, as ``registration.json`` reports) or ``"stored"`` (dataset
            metadata).
        background_scans: training scans per laser, spread evenly over the session.
        background_chunks: the training scans come from at most this many scan chunks
            (spread evenly), to keep the extra decompression small.
        background_percentile: per-beam percentile taken as the background range (99:
            a desk worker present 95 % of the session is still foreground; the 90th
            absorbed them into the background).
        foreground_margin_m: a reading is foreground if this much shorter.
        blob_gap_m: blob grouping gap (paper: 0.10 m).
        blob_beam_gap_factor: range-adaptive gap: a reading at range ``r`` links to
            readings closer than ``max(blob_gap_m, factor·r·Δθ)`` (``Δθ`` the beam step;
            beyond ~11 m 0.5° beams are more than 10 cm apart on a person); 0 = the
            paper's fixed gap.
        body_radius_m: push-back of surface points to the body centre.
        min_blob_points: smaller blobs are noise.
        tracker: particle-filter tracker parameters (the waist-height model).
        tracker_model: people model: ``"waist"`` (one blob per person,
            :class:`.tracker.LaserTracker`) or ``"legs"`` (leg-level lasers, ~0.3 m:
            leg detection and pairing, :class:`.legs.LegTracker`).
        legs: leg-pairing tracker parameters (used when ``tracker_model`` is ``"legs"``).
        min_track_observed: tracks observed in fewer steps are dropped.
        workers: processes of the tracking stage: 2 = scans are read and blobs found
            in a second process while this one tracks (same tracks; Linux, ``fork``),
            and the truth oracle's activity runs beside the tracks'; 1 = everything in
            this process.
        reid: identity across gaps (:class:`.reid.ReidConfig`): the written ``id`` is the
            re-identified person, ``track`` the tracker's id.
        registration_starts: yaw starts of the background-only scan matching (pairs of
            lasers that share no people).
        registration_windows: registration reads this many windows of scans, spread
            evenly over the session.
        registration_window_s: length of each window, s.
        activity: run the activity modelling (``pipeline.activity.run``).
        activity_truth_upper_bound: also run it on the truth trajectories (an oracle,
            stored separately under ``activity.json["truth"]``).
        activity_config: the activity stage (:class:`pipeline.activity.config.ActivityConfig`,
            nested; overrides are nested mappings, e.g.
            ``{"activity_config": {"anomaly": {"model": "poisson"}}}``).
    """

    poses: Literal["stored", "estimated"] = "estimated"
    background_scans: PosInt = 2000
    background_chunks: PosInt = 24
    background_percentile: Annotated[float, Field(ge=0, le=100)] = 99.0
    foreground_margin_m: NonNegFloat = 0.15
    blob_gap_m: PosFloat = BLOB_GAP_M
    blob_beam_gap_factor: NonNegFloat = 1.5
    body_radius_m: NonNegFloat = 0.12
    min_blob_points: PosInt = 2
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    tracker_model: Literal["waist", "legs"] = "waist"
    legs: LegTrackerConfig = field(default_factory=LegTrackerConfig)
    min_track_observed: NonNegInt = 15
    workers: PosInt = 2
    reid: ReidConfig = field(default_factory=ReidConfig)
    registration_starts: PosInt = 12
    registration_windows: PosInt = 6
    registration_window_s: PosFloat = 60.0
    activity: bool = True
    activity_truth_upper_bound: bool = True
    activity_config: ActivityConfig = field(default_factory=ActivityConfig)


def _subset(info: LaserInfo, use: set[int]) -> LaserInfo:
    """``info`` restricted to the chunks with index in ``use``."""
    return dataclasses.replace(
        info,
        chunks=tuple(c for k, c in enumerate(info.chunks) if k in use),
        chunk_info=tuple(c for k, c in enumerate(info.chunk_info) if k in use),
    )


def _training_scans(info: LaserInfo, n_scans: int) -> NDArray[np.float32] | None:
    """``training_indices(N, n_scans)`` of the ``N`` scans the readable chunks of ``info``
    hold, in order, or None without any; only the chosen rows are kept as the chunks
    are read (a few MB, however long the session). The rows are chosen from the scan
    counts ``meta.json`` gives; if the chunks hold another number (damaged recording),
    they are chosen again from the rows actually read (all kept, as before)."""
    expected = sum(c.n_scans for c in info.chunk_info) if info.chunk_info else 0
    want = training_indices(expected, n_scans)
    kept: list[NDArray[np.float32]] = []
    seen = 0
    for _, r in iter_chunks(info, gaps=[]):
        a, b = np.searchsorted(want, [seen, seen + r.shape[0]])
        kept.append(r[want[a:b] - seen])
        seen += r.shape[0]
    if seen == expected:
        return np.concatenate(kept) if seen else None
    # the chunks disagree with meta.json: read everything and choose from what is there
    scans = [r for _, r in iter_chunks(info, gaps=[])]
    if not scans:
        return None
    allr = np.concatenate(scans)
    return allr[training_indices(allr.shape[0], n_scans)]


def _fit_backgrounds(
    infos: list[LaserInfo], cfg: LaserPipelineConfig
) -> list[BackgroundModel | None]:
    """Per-laser background from ``background_scans`` scans: evenly spaced scans of at
    most ``background_chunks`` chunks spread evenly over the session (so a long session
    is not decompressed twice). Unreadable chunks are skipped (the tracking pass reports
    them); if none of the chosen chunks can be read, every chunk is tried; None for a
    laser without a single readable scan."""
    out: list[BackgroundModel | None] = []
    for info in infos:
        n_chunks = len(info.chunks)
        use = set(training_indices(n_chunks, cfg.background_chunks).tolist())
        scans = _training_scans(_subset(info, use), cfg.background_scans)
        if scans is None and len(use) < n_chunks:
            scans = _training_scans(info, cfg.background_scans)
        if scans is None:
            out.append(None)
            continue
        out.append(
            BackgroundModel.fit(
                scans,
                percentile=cfg.background_percentile,
                margin_m=cfg.foreground_margin_m,
                range_min=info.range_min,
            )
        )
    return out


def _foreground_stream(
    info: LaserInfo,
    bg: BackgroundModel,
    pose: Pose2D,
    k: int,
    gaps: list[ScanGap] | None = None,
) -> Iterator[tuple[float, int, NDArray[np.float64]]]:
    """``(t, laser index, world points (n, 2))`` per scan of one laser; unreadable scans
    are skipped and recorded in ``gaps`` (see :func:`.scans.iter_chunks`)."""
    cos_b, sin_b = np.cos(info.bearings), np.sin(info.bearings)
    for t, r in iter_chunks(info, gaps if gaps is not None else []):
        fg = bg.foreground(r)
        si, bi = np.nonzero(fg)
        rr = r[si, bi].astype(np.float64)
        local = np.stack([rr * cos_b[bi], rr * sin_b[bi]], axis=1)
        world = transform_points(local, pose)
        cuts = np.searchsorted(si, np.arange(r.shape[0] + 1))
        for s in range(r.shape[0]):
            yield float(t[s]), k, world[cuts[s] : cuts[s + 1]]


def _make_tracker(cfg: LaserPipelineConfig) -> LaserTracker | LegTracker:
    """The per-step tracker chosen by ``cfg.tracker_model`` (``update(t, detections) ->
    live tracks``): the waist model on blobs, or the leg-pairing model on leg detections."""
    return LegTracker(cfg.legs) if cfg.tracker_model == "legs" else LaserTracker(cfg.tracker)


def _detect(
    cfg: LaserPipelineConfig,
    pts: list[NDArray[np.float64]],
    org: list[NDArray[np.float64]],
    angle_step: float = 0.0,
) -> list[Blob] | list[LegDetection]:
    """Detections of one step from its foreground points ``pts`` (each ``(N_i, 2)``
    world m) seen from ``org`` (matching laser origins): leg detections for
    ``tracker_model="legs"``, else blobs (grouping gap growing with range by the beam
    step ``angle_step``, rad); [] without points."""
    if not pts:
        return []
    p, o = np.concatenate(pts), np.concatenate(org)
    if cfg.tracker_model == "legs":
        return detect_legs(p, o, cfg.legs.detector)
    return make_blobs(
        p,
        o,
        gap_m=cfg.blob_gap_m,
        body_radius_m=cfg.body_radius_m,
        min_points=cfg.min_blob_points,
        angle_step=angle_step,
        beam_gap_factor=cfg.blob_beam_gap_factor,
    )


def _detections(
    infos: list[LaserInfo],
    backgrounds: list[BackgroundModel],
    poses: list[Pose2D],
    cfg: LaserPipelineConfig,
    gaps: list[list[ScanGap]],
) -> Iterator[tuple[int, float, list[Blob]]]:
    """``(scans, t, detections)`` per step of the merged scan timeline: the number of
    scans the step merges, its time (s) and :func:`_detect` of their foreground points.
    Unreadable scans are skipped and recorded in ``gaps`` (one list per laser)."""
    streams = [
        _foreground_stream(info, bg, pose, k, gaps[k])
        for k, (info, bg, pose) in enumerate(zip(infos, backgrounds, poses, strict=True))
    ]
    origins = [np.array([p.x, p.y]) for p in poses]
    angle_step = _angle_step(infos)
    cur_t: float | None = None
    n = 0
    pts: list[NDArray[np.float64]] = []
    org: list[NDArray[np.float64]] = []
    for t, k, w in heapq.merge(*streams, key=lambda item: (item[0], item[1])):
        if cur_t is not None and abs(t - cur_t) > 1e-6:
            yield n, cur_t, _detect(cfg, pts, org, angle_step)
            pts, org, n = [], [], 0
        cur_t = t
        n += 1
        if w.shape[0]:
            pts.append(w)
            org.append(np.broadcast_to(origins[k], w.shape))
    if cur_t is not None:
        yield n, cur_t, _detect(cfg, pts, org, angle_step)


def _step_stream(
    infos: list[LaserInfo],
    backgrounds: list[BackgroundModel],
    poses: list[Pose2D],
    cfg: LaserPipelineConfig,
    gaps: list[list[ScanGap]],
) -> Iterator[tuple[int, float, list[Blob]]]:
    """:func:`_detections`, in a second process when ``cfg.workers`` > 1 and the
    platform can fork (:mod:`.step_worker`; same steps either way)."""
    if cfg.workers < 2 or not can_fork():
        return _detections(infos, backgrounds, poses, cfg, gaps)

    def make() -> tuple[Iterator[tuple[int, float, list[Blob]]], list[list[ScanGap]]]:
        mine: list[list[ScanGap]] = [[] for _ in infos]
        return _detections(infos, backgrounds, poses, cfg, mine), mine

    def on_side(side: list[list[ScanGap]]) -> None:
        for dst, src in zip(gaps, side, strict=True):
            dst.extend(src)

    return iter_in_worker(make, on_side)


def track_laser_dataset(
    infos: list[LaserInfo],
    backgrounds: list[BackgroundModel],
    poses: list[Pose2D],
    cfg: LaserPipelineConfig,
    gaps: list[list[ScanGap]] | None = None,
    writer: TrackWriter | None = None,
) -> dict[str, Any]:
    """Run blobs + tracker over the merged scan timeline, streaming.

    Scans are read chunk by chunk and the blobs of each step found
    (:func:`_detections`; in a second process with ``cfg.workers`` = 2); the track rows
    go through the clean-up described in the module docstring step by step
    (:class:`.track_stream.StreamingCleaner`: only the rows of live tracks not yet
    decided are held) and on to ``writer``.

    Args:
        gaps: if given, one list per laser that receives the scans that could not be
            read (missing or corrupt chunks, missing scans); they are skipped.
        writer: receives the cleaned-up rows (frame then id order); None: they are
            gathered and returned (one-shot use, tests).

    Returns:
        ``n_steps`` (int), ``t_span`` (first and last step time, s, or None),
        ``n_rows``, ``n_tracks``, ``held_rows_max`` (largest number of rows the
        clean-up held at once); without ``writer`` also the columns ``frame, t, id,
        x, y, observed`` (one row per live track per step).
    """
    if gaps is None:
        gaps = [[] for _ in infos]
    tracker = _make_tracker(cfg)
    # a newly born track's earlier sightings (Track.backfill) are written as its rows of
    # those steps: the clean-up holds back enough steps to take them
    hold = cfg.tracker.birth_hits + BACKFILL_MARGIN_STEPS
    cleaner = StreamingCleaner(cfg.min_track_observed, hold_steps=hold)
    recent: deque[tuple[float, int]] = deque(maxlen=hold)  # (step time s, step index)
    kept: list[dict[str, NDArray[Any]]] = []
    sink = writer.write if writer is not None else kept.append
    n_steps = 0
    span: tuple[float, float] | None = None
    task = progress.task("track scans", sum(info.n_scans for info in infos), "scan")
    ok = False
    try:
        for n, t, blobs in _step_stream(infos, backgrounds, poses, cfg, gaps):
            rows, births = _tracker_births(tracker, t, blobs)
            cleaner.add(n_steps, t, rows, _backfill_rows(births, recent))
            recent.append((t, n_steps))
            n_steps += 1
            span = (span[0] if span is not None else t, t)
            for block in cleaner.pop():
                sink(block)
            task.advance(n)
        ok = True
    finally:
        task.close(ok=ok)
    for block in cleaner.finish():
        sink(block)

    out: dict[str, Any] = {"n_steps": n_steps, "t_span": span, "held_rows_max": cleaner.n_held_max}
    if writer is None:
        cols = {k: np.concatenate([b[k] for b in kept]) for k in COLUMNS} if kept else None
        out.update(cols if cols is not None else track_arrays({k: [] for k in COLUMNS}))
        out["n_rows"] = int(out["id"].size)
        out["n_tracks"] = int(np.unique(out["id"]).size)
    else:
        out["n_rows"] = writer.n_rows
        out["n_tracks"] = len(writer.ids)
    return out


#: steps the streaming clean-up holds beyond ``birth_hits`` for a new track's backfill
BACKFILL_MARGIN_STEPS = 4


def _tracker_step(
    tracker: LaserTracker | LegTracker, cur_t: float, blobs: list[Any]
) -> list[tuple[int, float, float, bool]]:
    """Tracker update at step time ``cur_t`` (s) with the step's detections (blobs, or
    leg detections for the leg tracker); returns ``(id, x, y, observed)`` per live
    track (world m)."""
    if not blobs and not tracker.tracks and not tracker.candidates:
        tracker.t = cur_t
        return []
    return [(tr.id, tr.x, tr.y, tr.observed) for tr in tracker.update(cur_t, blobs)]


def _tracker_births(
    tracker: LaserTracker | LegTracker, cur_t: float, blobs: list[Any]
) -> tuple[list[tuple[int, float, float, bool]], list[tuple[int, tuple[Any, ...]]]]:
    """:func:`_tracker_step`, plus the tracks born at this step with their earlier
    sightings: ``(rows, [(id, ((t, x, y), ...)), ...])`` (s, world m)."""
    if not blobs and not tracker.tracks and not tracker.candidates:
        tracker.t = cur_t
        return [], []
    tracks = tracker.update(cur_t, blobs)
    rows = [(tr.id, tr.x, tr.y, tr.observed) for tr in tracks]
    births = [(tr.id, tr.backfill) for tr in tracks if getattr(tr, "backfill", ())]
    return rows, births


def _backfill_rows(
    births: list[tuple[int, tuple[Any, ...]]], recent: deque[tuple[float, int]]
) -> list[tuple[int, float, int, float, float, bool]]:
    """Rows ``(frame, t, id, x, y, observed=True)`` of new tracks' earlier sightings at
    the steps in ``recent`` (``(t, step index)`` of the last steps); a sighting at a step
    no longer held (older than the window) is left out."""
    out = []
    for tid, sightings in births:
        for tb, x, y in sightings:
            frame = next((f for ts, f in recent if abs(ts - tb) <= 1e-6), None)
            if frame is not None:
                out.append((frame, float(tb), tid, float(x), float(y), True))
    return out


def _angle_step(infos: list[LaserInfo]) -> float:
    """Largest beam step of the lasers, radians (for the range-adaptive blob gap)."""
    steps = [float(np.abs(np.diff(i.bearings)).max()) for i in infos if i.bearings.size > 1]
    return max(steps, default=0.0)


def _clean_tracks(cols: dict[str, NDArray], min_observed: int) -> dict[str, NDArray]:
    """Cut each track's unobserved tail; drop tracks with too few observed steps (the
    one-shot rule, :func:`.track_stream.clean_tracks`; the pipeline applies it step by
    step with :class:`.track_stream.StreamingCleaner`)."""
    return clean_tracks(cols, min_observed)


def read_tracks(path: str | Path) -> dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Tracks of a ``tracks_ground.parquet``: ``{id: (t (N,), xy (N, 2))}`` in time order
    (t in s, xy in world m; schema checked), ids ascending. All at once; the pipeline
    reads them one at a time with :func:`.track_stream.iter_tracks`."""
    return dict(sorted(iter_tracks(path), key=lambda item: item[0]))


def _config_from(config: Any) -> LaserPipelineConfig:
    if config is None:
        return LaserPipelineConfig()
    if isinstance(config, LaserPipelineConfig):
        return config
    if isinstance(config, dict):
        return override(LaserPipelineConfig(), config, "laser")
    raise VigilError(f"not a laser pipeline config: {type(config).__name__}")


def _laser_report(info: LaserInfo, gaps: list[ScanGap] | None) -> dict[str, Any]:
    """``run.json`` entry of one laser; ``gaps`` None = the laser had no readable scan."""
    doc: dict[str, Any] = {
        "name": info.name,
        "beams": info.n_beams,
        "scans": info.n_scans,
        "rate_hz": info.rate_hz,
        "used": gaps is not None,
    }
    if gaps is None:
        doc["gaps"] = [{"file": None, "scans": [0, info.n_scans - 1] if info.n_scans else None,
                        "n_scans": info.n_scans, "t": None,
                        "problem": "no readable scan in any chunk; laser not used"}]  # fmt: skip
        doc["scans_read"] = 0
    else:
        doc["gaps"] = [g.as_dict() for g in gaps]
        doc["scans_read"] = info.n_scans - sum(g.n_scans for g in gaps)
    return doc


def _activity(
    ds: Path,
    out: Path,
    acfg: ActivityConfig,
    cfg: LaserPipelineConfig,
    span: tuple[float, float] | None,
) -> dict[str, Any]:
    """Activity modelling of the written tracks, read back one track at a time (and of
    the truth, as the oracle upper bound, if ``cfg.activity_truth_upper_bound``; with
    ``cfg.workers`` > 1 in a forked child at the same time) → ``activity.json``;
    returns the doc. ``span``: first and last step time, s."""
    env = environment_kind(ds, acfg)
    session = (float(span[0]), float(span[1])) if span is not None else (0.0, 0.0)
    truth_job: Deferred | None = None
    if cfg.activity_truth_upper_bound:
        # truth ids are exact identities across visits: no re-identification
        tcfg = dataclasses.replace(
            acfg, prediction=dataclasses.replace(acfg.prediction, sequences="track")
        )

        def truth_doc() -> dict[str, Any]:
            return run_activity_stream(
                iter_truth_tracks(ds), tcfg, environment=env, session=session
            )

        # the oracle does not depend on the tracks: with two workers it runs beside them
        truth_job = call_in_worker(truth_doc) if cfg.workers > 1 and can_fork() else None
    tracks = iter_tracks(out / paths.TRACKS_GROUND)
    activity_doc = {"tracks": run_activity_stream(tracks, acfg, environment=env, session=session)}
    activity_doc["tracks"]["source"] = paths.TRACKS_GROUND
    if cfg.activity_truth_upper_bound:
        truth = truth_job.result() if truth_job is not None else truth_doc()
        truth["source"] = f"{paths.TRAJECTORIES} (oracle upper bound)"
        activity_doc["truth"] = truth
    contracts_io.write_run_json(out / paths.ACTIVITY, activity_doc)
    return activity_doc


def _peak_rss_mb() -> float | None:
    """This process's resident-memory high-water mark so far (``VmHWM``, MB; None where
    ``/proc`` has no such entry)."""
    try:
        with open("/proc/self/status", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _timing_doc(
    timing: dict[str, float], n_steps: int, peaks: dict[str, float | None]
) -> dict[str, Any]:
    """``timing.json``: seconds per stage and per step (a step = one merged scan time),
    and the process's resident high-water mark (MB) at the end of each stage
    (``stages_peak_rss_mb``; cumulative: the stage that raised it is the one where it
    grows)."""
    return {
        "frames": n_steps,
        "total_s": timing["total_s"],
        "frames_per_s": n_steps / timing["total_s"] if timing["total_s"] > 0 else None,
        "stages_s": timing,
        "stages_ms_per_frame": {
            k: 1e3 * v / n_steps for k, v in timing.items() if n_steps and k != "total_s"
        },
        "stages_peak_rss_mb": peaks,
    }


def run_laser(dataset_dir: str | Path, run_dir: str | Path, config: Any = None) -> dict[str, Any]:
    """Run the laser pipeline (see module docstring); returns the ``run.json`` document.

    Args:
        dataset_dir: vigil laser dataset directory.
        run_dir: output directory (created; see :func:`pipeline.run.prepare_run_dir`).
        config: a :class:`LaserPipelineConfig`, a dict of overrides, or None.
    """
    cfg = _config_from(config)
    ds = Path(dataset_dir).absolute()
    out = Path(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    timing: dict[str, float] = {}
    peaks: dict[str, float | None] = {"start": _peak_rss_mb()}
    t_all = time.perf_counter()

    t0 = time.perf_counter()
    all_infos = laser_infos(ds)
    fitted = _fit_backgrounds(all_infos, cfg)
    infos = [i for i, bg in zip(all_infos, fitted, strict=True) if bg is not None]
    backgrounds = [bg for bg in fitted if bg is not None]
    if not infos:
        raise VigilError(
            "no laser has a single readable scan (every scan chunk is missing or corrupt)",
            file=ds,
        )
    timing["background_s"] = time.perf_counter() - t0
    peaks["background"] = _peak_rss_mb()

    t0 = time.perf_counter()
    stored = [info.pose for info in infos]
    relative, reg = register_lasers(
        infos,
        backgrounds,
        n_windows=cfg.registration_windows,
        window_s=cfg.registration_window_s,
        n_starts=cfg.registration_starts,
    )
    poses, used_poses = choose_poses(cfg.poses, stored, relative, reg)
    contracts_io.write_run_json(out / paths.REGISTRATION, reg)
    timing["registration_s"] = time.perf_counter() - t0
    peaks["registration"] = _peak_rss_mb()

    t0 = time.perf_counter()
    gaps: list[list[ScanGap]] = [[] for _ in infos]
    with TrackWriter(out / paths.TRACKS_GROUND) as writer:
        tracked = track_laser_dataset(infos, backgrounds, poses, cfg, gaps, writer)
    relabel_tracks(out / paths.TRACKS_GROUND, cfg.reid, environment_kind(ds, cfg.activity_config))
    gaps_of = {i.name: g for i, g in zip(infos, gaps, strict=True)}
    span = tracked["t_span"]
    timing["tracking_s"] = time.perf_counter() - t0
    peaks["tracking"] = _peak_rss_mb()

    activity_doc: dict[str, Any] | None = None
    if cfg.activity:
        t0 = time.perf_counter()
        activity_doc = _activity(ds, out, cfg.activity_config, cfg, span)
        timing["activity_s"] = time.perf_counter() - t0
        peaks["activity"] = _peak_rss_mb()

    timing["total_s"] = time.perf_counter() - t_all
    n_steps = int(tracked["n_steps"])
    contracts_io.write_run_json(out / paths.TIMING, _timing_doc(timing, n_steps, peaks))
    manifest = contracts_io.read_manifest(ds)
    doc = {
        "pipeline": "laser",
        "dataset": str(ds),
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "lasers": [_laser_report(i, gaps_of.get(i.name)) for i in all_infos],
        "n_gaps": sum(g.n_scans for gl in gaps for g in gl)
        + sum(i.n_scans for i in all_infos if i.name not in gaps_of),
        "steps": n_steps,
        "t_span": [float(span[0]), float(span[1])] if span is not None else None,
        "n_tracks": int(tracked["n_tracks"]),
        "poses": used_poses,
        "config": config_to_dict(cfg),
        "outputs": [paths.TRACKS_GROUND, paths.REGISTRATION, paths.TIMING]
        + ([paths.ACTIVITY] if activity_doc is not None else []),
    }
    return contracts_io.write_run(out, doc)
