"""Laser pipeline on a dataset directory: ``run_laser(DATASET, RUNDIR, config)``.

Reads only the dataset's laser files (``manifest.json``, ``<laser>/meta.json``, the
``t`` and ``ranges`` arrays of the scan chunks) — never the per-beam truth in the same
chunks; ``truth/`` only for the optional oracle upper bound below — and writes:

* ``RUNDIR/tracks_ground.parquet`` — one row per live track per step: ``frame`` (step
  index of the merged scan timeline), ``t`` (s), ``id`` (the person, re-identified
  across gaps and visits by :mod:`.reid`), ``type`` (``"human"``), ``x``, ``y`` (world
  m), ``observed`` (False = carried by the kinematic model), ``track`` (the tracker's
  own id: one per uninterrupted track);
* ``RUNDIR/registration.json`` — laser poses estimated from the static background vs
  the stored poses (:mod:`.registration`);
* ``RUNDIR/activity.json`` — activity modelling (:func:`pipeline.activity.run.run_activity`)
  of the tracks (key ``tracks``) and, as the upper bound, of the truth trajectories
  (key ``truth``; the only place truth is read, clearly an oracle);
* ``RUNDIR/timing.json`` — seconds per stage; ``RUNDIR/run.json`` — what ran on what.

Steps: (1) per-laser background (:class:`.background.BackgroundModel`) from scans spread
evenly over the whole session (offline, as the paper's analysis); (2) pose estimation
from the background points; (3) per step, foreground readings of every laser mapped to
the world with the chosen poses (``stored`` or ``estimated``), blobs at 10 cm, and
:class:`.tracker.LaserTracker`; (4) track clean-up: the unobserved tail of each track
(coasting after the person left the view) is cut, and tracks observed in fewer than
``min_track_observed`` steps are dropped as spurious; (5) the tracks are chained into
persons (:func:`.reid.reidentify`: short gaps, and the seat a returning person sits at).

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
from collections.abc import Iterator
from dataclasses import field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from numpy.typing import NDArray
from pydantic import Field

from contracts import io as contracts_io
from contracts import paths, progress, schemas
from contracts.errors import VigilError
from pipeline.activity.config import ActivityConfig
from pipeline.activity.run import environment_kind, run_activity, truth_tracks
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
from .blobs import BLOB_GAP_M, make_blobs
from .registration import registration_report
from .reid import ReidConfig, reidentify
from .scans import LaserInfo, Pose2D, ScanGap, iter_chunks, laser_infos, transform_points
from .tracker import LaserTracker, TrackerConfig

__all__ = ["LaserPipelineConfig", "read_tracks", "run_laser", "track_laser_dataset"]


@config_dataclass
class LaserPipelineConfig:
    """Laser pipeline parameters (metres, seconds).

    Attributes:
        poses: laser poses used to merge the lasers: ``"stored"`` (dataset metadata) or
            ``"estimated"`` (scan matching of the backgrounds, laser 0 anchored).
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
        tracker: particle-filter tracker parameters.
        min_track_observed: tracks observed in fewer steps are dropped.
        reid: identity across gaps (:class:`.reid.ReidConfig`): the written ``id`` is the
            re-identified person, ``track`` the tracker's id.
        registration_starts: yaw starts of the global scan matching.
        activity: run the activity modelling (``pipeline.activity.run``).
        activity_truth_upper_bound: also run it on the truth trajectories (an oracle,
            stored separately under ``activity.json["truth"]``).
        activity_config: the activity stage (:class:`pipeline.activity.config.ActivityConfig`,
            nested; overrides are nested mappings, e.g.
            ``{"activity_config": {"anomaly": {"model": "poisson"}}}``).
    """

    poses: Literal["stored", "estimated"] = "stored"
    background_scans: PosInt = 2000
    background_chunks: PosInt = 24
    background_percentile: Annotated[float, Field(ge=0, le=100)] = 99.0
    foreground_margin_m: NonNegFloat = 0.15
    blob_gap_m: PosFloat = BLOB_GAP_M
    blob_beam_gap_factor: NonNegFloat = 1.5
    body_radius_m: NonNegFloat = 0.12
    min_blob_points: PosInt = 2
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    min_track_observed: NonNegInt = 15
    reid: ReidConfig = field(default_factory=ReidConfig)
    registration_starts: PosInt = 12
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
        rows = [r for _, r in iter_chunks(_subset(info, use), gaps=[])]
        if not rows and len(use) < n_chunks:
            rows = [r for _, r in iter_chunks(info, gaps=[])]
        if not rows:
            out.append(None)
            continue
        scans = np.concatenate(rows)
        scans = scans[training_indices(scans.shape[0], cfg.background_scans)]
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


def track_laser_dataset(
    infos: list[LaserInfo],
    backgrounds: list[BackgroundModel],
    poses: list[Pose2D],
    cfg: LaserPipelineConfig,
    gaps: list[list[ScanGap]] | None = None,
) -> dict[str, NDArray]:
    """Run blobs + tracker over the merged scan timeline.

    Args:
        gaps: if given, one list per laser that receives the scans that could not be
            read (missing or corrupt chunks, missing scans); they are skipped.

    Returns:
        Columns ``frame, t, id, x, y, observed`` (one row per live track per step),
        after the clean-up described in the module docstring; plus ``n_steps``
        (0-d) and ``t_steps`` (step times).
    """
    if gaps is None:
        gaps = [[] for _ in infos]
    streams = [
        _foreground_stream(info, bg, pose, k, gaps[k])
        for k, (info, bg, pose) in enumerate(zip(infos, backgrounds, poses, strict=True))
    ]
    origins = [np.array([p.x, p.y]) for p in poses]
    tracker = LaserTracker(cfg.tracker)
    cols: dict[str, list] = {"frame": [], "t": [], "id": [], "x": [], "y": [], "observed": []}
    t_steps: list[float] = []
    empty_o = np.zeros((0, 2))
    cur_t: float | None = None
    pts: list[NDArray[np.float64]] = []
    org: list[NDArray[np.float64]] = []

    merged = heapq.merge(*streams, key=lambda item: (item[0], item[1]))
    n_scans = sum(info.n_scans for info in infos)
    step = _angle_step(infos)
    for t, k, w in progress.iterate(merged, "track scans", n_scans, "scan"):
        if cur_t is not None and abs(t - cur_t) > 1e-6:
            _tracker_step(tracker, cfg, cur_t, pts, org, t_steps, cols, step)
            pts, org = [], []
        cur_t = t
        if w.shape[0]:
            pts.append(w)
            org.append(np.broadcast_to(origins[k], w.shape) if w.shape[0] else empty_o)
    if cur_t is not None:
        _tracker_step(tracker, cfg, cur_t, pts, org, t_steps, cols, step)

    out = reidentify(_clean_tracks(_track_arrays(cols), cfg.min_track_observed), cfg.reid)
    out["t_steps"] = np.asarray(t_steps)
    return out


def _tracker_step(
    tracker: LaserTracker,
    cfg: LaserPipelineConfig,
    cur_t: float,
    pts: list[NDArray[np.float64]],
    org: list[NDArray[np.float64]],
    t_steps: list[float],
    cols: dict[str, list],
    angle_step: float = 0.0,
) -> None:
    """One step of the merged timeline at time ``cur_t`` (s): blobs from the step's
    foreground points ``pts`` (each ``(N_i, 2)`` world m) seen from ``org`` (matching
    laser origins), tracker update; appends the step time to ``t_steps`` and one row
    per live track to ``cols``."""
    frame = len(t_steps)
    t_steps.append(cur_t)
    n = sum(p.shape[0] for p in pts)
    if n:
        p = np.concatenate(pts)
        o = np.concatenate(org)
        blobs = make_blobs(
            p,
            o,
            gap_m=cfg.blob_gap_m,
            body_radius_m=cfg.body_radius_m,
            min_points=cfg.min_blob_points,
            angle_step=angle_step,
            beam_gap_factor=cfg.blob_beam_gap_factor,
        )
    else:
        blobs = []
    if not blobs and not tracker.tracks and not tracker.candidates:
        tracker.t = cur_t
        return
    for tr in tracker.update(cur_t, blobs):
        _backfill(tr, t_steps, cols)
        cols["frame"].append(frame)
        cols["t"].append(cur_t)
        cols["id"].append(tr.id)
        cols["x"].append(tr.x)
        cols["y"].append(tr.y)
        cols["observed"].append(tr.observed)


def _backfill(tr: Any, t_steps: list[float], cols: dict[str, list]) -> None:
    """Rows of a newly born track at the steps of its birth candidate's sightings
    (``Track.backfill``; observed blob centres)."""
    for tb, xb, yb in tr.backfill:
        f = int(np.searchsorted(t_steps, tb - 1e-6))
        if f < len(t_steps) and abs(t_steps[f] - tb) <= 1e-6:
            for k, v in (("frame", f), ("t", t_steps[f]), ("id", tr.id), ("x", xb), ("y", yb),
                         ("observed", True)):  # fmt: skip
                cols[k].append(v)


def _angle_step(infos: list[LaserInfo]) -> float:
    """Largest beam step of the lasers, radians (for the range-adaptive blob gap)."""
    steps = [float(np.abs(np.diff(i.bearings)).max()) for i in infos if i.bearings.size > 1]
    return max(steps, default=0.0)


def _track_arrays(cols: dict[str, list]) -> dict[str, NDArray]:
    """The track rows ``frame, t, id, x, y, observed`` as typed arrays."""
    return {
        "frame": np.asarray(cols["frame"], dtype=np.int64),
        "t": np.asarray(cols["t"], dtype=np.float64),
        "id": np.asarray(cols["id"], dtype=np.int64),
        "x": np.asarray(cols["x"], dtype=np.float64),
        "y": np.asarray(cols["y"], dtype=np.float64),
        "observed": np.asarray(cols["observed"], dtype=bool),
    }


def _clean_tracks(cols: dict[str, NDArray], min_observed: int) -> dict[str, NDArray]:
    """Cut each track's unobserved tail; drop tracks with too few observed steps."""
    ids, obs, frame = cols["id"], cols["observed"], cols["frame"]
    keep = np.zeros(ids.size, dtype=bool)
    if ids.size == 0:
        return cols
    order = np.lexsort((frame, ids))
    sid = ids[order]
    cuts = np.flatnonzero(np.diff(sid)) + 1
    for seg in np.split(order, cuts):
        o = obs[seg]
        if o.sum() < min_observed:
            continue
        last = int(np.flatnonzero(o)[-1])
        keep[seg[: last + 1]] = True
    sel = np.flatnonzero(keep)
    sel = sel[np.lexsort((ids[sel], frame[sel]))]
    return {k: v[sel] for k, v in cols.items()}


def read_tracks(path: str | Path) -> dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Tracks of a ``tracks_ground.parquet``: ``{id: (t (N,), xy (N, 2))}`` in time order
    (t in s, xy in world m; schema checked by :func:`contracts.io.read_table`)."""
    table = contracts_io.read_table(path, "tracks_ground", columns=["t", "id", "x", "y"])
    t = table.column("t").to_numpy()
    ids = table.column("id").to_numpy()
    xy = np.stack([table.column("x").to_numpy(), table.column("y").to_numpy()], axis=1)
    out = {}
    for i in np.unique(ids):
        m = ids == i
        o = np.argsort(t[m], kind="stable")
        out[int(i)] = (t[m][o], xy[m][o])
    return out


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


def _write_tracks(cols: dict[str, NDArray[Any]], path: Path) -> None:
    """``tracks_ground.parquet`` (laser schema) of the cleaned-up track columns."""
    table = pa.table(
        {
            "frame": pa.array(cols["frame"], pa.int64()),
            "t": pa.array(cols["t"], pa.float64()),
            "id": pa.array(cols["id"], pa.int64()),
            "type": pa.array(["human"] * cols["id"].size, pa.string()),
            "x": pa.array(cols["x"], pa.float64()),
            "y": pa.array(cols["y"], pa.float64()),
            "observed": pa.array(cols["observed"], pa.bool_()),
            "track": pa.array(cols.get("track", cols["id"]), pa.int64()),
        },
        schema=schemas.TRACKS_GROUND_LASER_PERSONS,
    )
    pq.write_table(table, path)


def _activity(
    ds: Path, out: Path, acfg: ActivityConfig, cfg: LaserPipelineConfig, t_steps: NDArray[Any]
) -> dict[str, Any]:
    """Activity modelling of the written tracks (and of the truth, as the oracle upper
    bound, if ``cfg.activity_truth_upper_bound``) → ``activity.json``; returns the doc."""
    env = environment_kind(ds, acfg)
    tracks = read_tracks(out / paths.TRACKS_GROUND)
    span = (float(t_steps[0]), float(t_steps[-1])) if t_steps.size else (0.0, 0.0)
    activity_doc = {"tracks": run_activity(tracks, acfg, environment=env, session=span)}
    activity_doc["tracks"]["source"] = paths.TRACKS_GROUND
    if cfg.activity_truth_upper_bound:
        # truth ids are exact identities across visits: no re-identification
        tcfg = dataclasses.replace(
            acfg, prediction=dataclasses.replace(acfg.prediction, sequences="track")
        )
        truth = run_activity(truth_tracks(ds), tcfg, environment=env, session=span)
        truth["source"] = f"{paths.TRAJECTORIES} (oracle upper bound)"
        activity_doc["truth"] = truth
    contracts_io.write_run_json(out / paths.ACTIVITY, activity_doc)
    return activity_doc


def _timing_doc(timing: dict[str, float], n_steps: int) -> dict[str, Any]:
    """``timing.json``: seconds per stage and per step (a step = one merged scan time)."""
    return {
        "frames": n_steps,
        "total_s": timing["total_s"],
        "frames_per_s": n_steps / timing["total_s"] if timing["total_s"] > 0 else None,
        "stages_s": timing,
        "stages_ms_per_frame": {
            k: 1e3 * v / n_steps for k, v in timing.items() if n_steps and k != "total_s"
        },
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

    t0 = time.perf_counter()
    stored = [info.pose for info in infos]
    bg_points = [
        bg.background_points(info.bearings) for bg, info in zip(backgrounds, infos, strict=True)
    ]
    estimated, reg = registration_report(
        bg_points,
        stored,
        [i.name for i in infos],
        n_starts=cfg.registration_starts,
        scans=[(i.bearings, bg.ranges) for i, bg in zip(infos, backgrounds, strict=True)],
    )
    reg["used_for_tracking"] = cfg.poses
    contracts_io.write_run_json(out / paths.REGISTRATION, reg)
    timing["registration_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    poses = stored if cfg.poses == "stored" else estimated
    gaps: list[list[ScanGap]] = [[] for _ in infos]
    cols = track_laser_dataset(infos, backgrounds, poses, cfg, gaps)
    gaps_of = {i.name: g for i, g in zip(infos, gaps, strict=True)}
    t_steps = cols.pop("t_steps")
    timing["tracking_s"] = time.perf_counter() - t0

    _write_tracks(cols, out / paths.TRACKS_GROUND)
    activity_doc: dict[str, Any] | None = None
    if cfg.activity:
        t0 = time.perf_counter()
        activity_doc = _activity(ds, out, cfg.activity_config, cfg, t_steps)
        timing["activity_s"] = time.perf_counter() - t0

    timing["total_s"] = time.perf_counter() - t_all
    n_steps = int(t_steps.size)
    contracts_io.write_run_json(out / paths.TIMING, _timing_doc(timing, n_steps))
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
        "t_span": [float(t_steps[0]), float(t_steps[-1])] if n_steps else None,
        "n_tracks": int(np.unique(cols["id"]).size),
        "poses": cfg.poses,
        "config": config_to_dict(cfg),
        "outputs": [paths.TRACKS_GROUND, paths.REGISTRATION, paths.TIMING]
        + ([paths.ACTIVITY] if activity_doc is not None else []),
    }
    return contracts_io.write_run(out, doc)
