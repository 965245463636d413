"""Score a run directory against its dataset's truth: ``vigil score RUNDIR`` → ``scores.json``.

The scorer reads only the run directory and the dataset it names (``run.json`` →
``dataset``). ``scores.json`` keys (DESIGN.md)::

    scenario                str
    events                  {matched: [{type, frame, gt_frame, error_frames}], missed, false,
                             max_abs_error_frames}        (pipeline.events.scoring)
    luggage_xy_error_m      float | None
    persons_involved        {detected, truth}
    events_no_context       the same three blocks for events_no_context.json (Table 2 ablation)
    tracking                {MOTA, IDF1, MOTP, ... (= tracking.ground),
                             image: {...}, ground: {...}, cameras: {cam: {...}}}
    MOTA, IDF1              the ground-plane values (top level, for suites)
    timing                  frames/s, total s, ms per frame per stage (timing.json)

Tracking is class-agnostic (persons and luggage together) over every frame of the
run, against the truth objects of :mod:`bench.truth` (persons with visible fraction
> 0.2, luggage once set down; less visible objects are don't-care). Matching is
motmetrics' (Hungarian per frame, identity kept while still within the threshold):

* ``image``: boxes of ``RUNDIR/<cam>/tracks.txt`` vs the visible truth boxes,
  distance 1 − IoU, a pair matches when IoU ≥ 0.5; ``MOTP`` = mean (1 − IoU) of matches;
* ``ground``: ``RUNDIR/tracks_ground.parquet`` vs true ground positions, Euclidean
  distance, a pair matches within 1 m; ``MOTP`` = mean distance of matches, metres.

Per view: ``MOTA = 1 − (FN + FP + IDSW) / GT`` (GT = truth object-frames),
``IDF1 = 2 IDTP / (2 IDTP + IDFP + IDFN)``, ``IDP``, ``IDR``, ``precision``, ``recall``,
counts ``FP``, ``FN``, ``IDSW``, ``GT``, ``frags``, ``MT``/``ML`` (mostly tracked ≥ 80 % /
mostly lost < 20 % of their frames), ``n_truth_ids``, ``n_track_ids``, ``n_frames``.
Undefined values (no truth objects) are null.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
from scipy.optimize import linear_sum_assignment

from bench.truth import DEFAULT_MIN_VISIBLE, TruthObjects, truth_objects
from contracts.errors import VigilError
from pipeline.events.scoring import score_left_luggage
from sim.dataset import read_json as _read_json

__all__ = [
    "GROUND_RADIUS_M",
    "IMAGE_IOU",
    "FrameData",
    "euclidean_distances",
    "iou_distances",
    "score_run",
    "tracking_metrics",
]

IMAGE_IOU = 0.5
GROUND_RADIUS_M = 1.0

#: frame → (ids (N,), values (N, D)); D = 4 for boxes (x, y, w, h) px, 2 for ground (x, y) m
FrameData = Mapping[int, tuple[np.ndarray, np.ndarray]]


def iou_distances(truth: np.ndarray, hyp: np.ndarray, min_iou: float = IMAGE_IOU) -> np.ndarray:
    """(N, M) distance 1 − IoU between (N, 4) and (M, 4) boxes (x, y, w, h); NaN (no match)
    where IoU < ``min_iou``. (motmetrics' own ``iou_matrix`` needs the removed ``np.asfarray``.)"""
    a = np.asarray(truth, dtype=float).reshape(-1, 4)
    b = np.asarray(hyp, dtype=float).reshape(-1, 4)
    ax0, ay0, ax1, ay1 = a[:, 0:1], a[:, 1:2], a[:, 0:1] + a[:, 2:3], a[:, 1:2] + a[:, 3:4]
    bx0, by0, bx1, by1 = b[:, 0], b[:, 1], b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]
    iw = np.clip(np.minimum(ax1, bx1) - np.maximum(ax0, bx0), 0, None)
    ih = np.clip(np.minimum(ay1, by1) - np.maximum(ay0, by0), 0, None)
    inter = iw * ih
    union = a[:, 2:3] * a[:, 3:4] + b[:, 2] * b[:, 3] - inter
    with np.errstate(invalid="ignore", divide="ignore"):
        iou = np.where(union > 0, inter / union, 0.0)
    d = 1.0 - iou
    d[iou < min_iou] = np.nan
    return d


def euclidean_distances(
    truth: np.ndarray, hyp: np.ndarray, max_d: float = GROUND_RADIUS_M
) -> np.ndarray:
    """(N, M) Euclidean distance between (N, 2) and (M, 2) points (m); NaN beyond ``max_d``."""
    a = np.asarray(truth, dtype=float).reshape(-1, 2)
    b = np.asarray(hyp, dtype=float).reshape(-1, 2)
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1))
    d[d > max_d] = np.nan
    return d


def _drop_matched_to_ignored(
    ignored: np.ndarray, hyp: np.ndarray, dist: Callable[[np.ndarray, np.ndarray], np.ndarray]
) -> np.ndarray:
    """Bool (M,) mask of hypotheses to keep: those not matched (one-to-one) to don't-care
    objects."""
    keep = np.ones(len(hyp), dtype=bool)
    if len(ignored) == 0 or len(hyp) == 0:
        return keep
    d = dist(ignored, hyp)
    cost = np.where(np.isfinite(d), d, 1e6)
    rows, cols = linear_sum_assignment(cost)
    for r, c in zip(rows, cols, strict=True):
        if cost[r, c] < 1e6:
            keep[c] = False
    return keep


def _nan_to_none(v: Any) -> Any:
    if isinstance(v, float | np.floating):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def tracking_metrics(
    truth: FrameData,
    hyp: FrameData,
    frames: Sequence[int],
    dist: Callable[[np.ndarray, np.ndarray], np.ndarray],
    ignored: FrameData | None = None,
) -> dict[str, Any]:
    """CLEAR-MOT and identity metrics of ``hyp`` against ``truth`` over ``frames``.

    Args:
        truth, hyp: per frame (ids (N,), values (N, D)); frames absent = no objects.
        frames: the frames to evaluate (frames with neither truth nor hypotheses
            contribute nothing).
        dist: (N, D), (M, D) → (N, M) distances, NaN = cannot match.
        ignored: per frame don't-care objects; hypotheses matching them are removed.

    Returns:
        The metric dict described in the module docstring.
    """
    import motmetrics as mm

    acc = mm.MOTAccumulator(auto_id=False)
    empty = (np.zeros(0, dtype=np.int64), np.zeros((0, 0)))
    n_frames = 0
    for f in frames:
        t_ids, t_val = truth.get(f, empty)
        h_ids, h_val = hyp.get(f, empty)
        if ignored is not None and len(h_ids):
            _, i_val = ignored.get(f, empty)
            keep = _drop_matched_to_ignored(i_val, h_val, dist)
            h_ids, h_val = h_ids[keep], h_val[keep]
        if len(t_ids) == 0 and len(h_ids) == 0:
            continue
        n_frames += 1
        d = dist(t_val, h_val) if len(t_ids) and len(h_ids) else np.zeros((len(t_ids), len(h_ids)))
        acc.update(list(map(int, t_ids)), list(map(int, h_ids)), d, frameid=int(f))
    names = {
        "mota": "MOTA",
        "motp": "MOTP",
        "idf1": "IDF1",
        "idp": "IDP",
        "idr": "IDR",
        "precision": "precision",
        "recall": "recall",
        "num_false_positives": "FP",
        "num_misses": "FN",
        "num_switches": "IDSW",
        "num_objects": "GT",
        "num_fragmentations": "frags",
        "mostly_tracked": "MT",
        "mostly_lost": "ML",
        "num_unique_objects": "n_truth_ids",
    }
    n_hyp_ids = len({int(i) for f in frames for i in hyp.get(f, empty)[0]})
    if n_frames == 0:
        out: dict[str, Any] = {v: None for v in names.values()}
        out.update({"FP": 0, "FN": 0, "IDSW": 0, "GT": 0, "n_truth_ids": 0})
    else:
        mh = mm.metrics.create()
        summary = mh.compute(acc, metrics=list(names), name="run")
        out = {names[k]: _nan_to_none(summary[k].iloc[0]) for k in names}
        if not out["GT"]:
            out["MOTA"] = None
    out["n_track_ids"] = n_hyp_ids
    out["n_frames"] = n_frames
    return out


def _group(frame: np.ndarray, ids: np.ndarray, values: np.ndarray) -> dict[int, tuple]:
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    if frame.size == 0:
        return out
    order = np.argsort(frame, kind="stable")
    frame, ids, values = frame[order], ids[order], values[order]
    cuts = np.flatnonzero(np.diff(frame)) + 1
    for seg in np.split(np.arange(frame.size), cuts):
        out[int(frame[seg[0]])] = (ids[seg], values[seg])
    return out


def _truth_frames(t: TruthObjects, ground: bool) -> tuple[dict[int, tuple], dict[int, tuple]]:
    vals = np.stack([t.x, t.y], axis=1) if ground else t.box
    keep = ~t.ignore
    return (
        _group(t.frame[keep], t.id[keep], vals[keep]),
        _group(t.frame[~keep], t.id[~keep], vals[~keep]),
    )


def _image_tracking(
    run: Path, dataset: Path, cam: Mapping[str, Any], min_visible: float
) -> dict[str, Any]:
    from pipeline.video.mot_io import read_mot

    path = run / cam["name"] / "tracks.txt"
    if not path.is_file():
        raise VigilError("missing track file", file=path)
    try:
        rows = read_mot(path)
    except ValueError as exc:
        raise VigilError(str(exc)) from None
    truth = truth_objects(dataset, cam["name"], min_visible)
    if np.isnan(truth.box).any():
        return {"skipped": "the dataset has no truth boxes for this camera"}
    t_frames, t_ignored = _truth_frames(truth, ground=False)
    h = _group(
        np.array([r.frame for r in rows], dtype=np.int64),
        np.array([r.track_id for r in rows], dtype=np.int64),
        np.array([r.box for r in rows], dtype=float).reshape(-1, 4),
    )
    frames = range(int(cam.get("frames", 0)))
    return tracking_metrics(t_frames, h, frames, iou_distances, t_ignored)


def _ground_tracking(
    run: Path, dataset: Path, cam: Mapping[str, Any], min_visible: float
) -> dict[str, Any]:
    path = run / "tracks_ground.parquet"
    if not path.is_file():
        raise VigilError("missing ground-plane tracks", file=path)
    table = pq.read_table(path)
    col = {n: table.column(n).to_numpy() for n in ("frame", "id", "x", "y")}
    truth = truth_objects(dataset, cam["name"], min_visible)
    t_frames, t_ignored = _truth_frames(truth, ground=True)
    h = _group(
        col["frame"].astype(np.int64),
        col["id"].astype(np.int64),
        np.stack([col["x"], col["y"]], axis=1).astype(float),
    )
    frames = range(int(cam.get("frames", 0)))
    return tracking_metrics(t_frames, h, frames, euclidean_distances, t_ignored)


def score_run(run_dir: str | Path, min_visible: float = DEFAULT_MIN_VISIBLE) -> dict[str, Any]:
    """Score a run directory and write ``RUNDIR/scores.json`` (see module docstring).

    The run's pipeline picks the scorer (its :data:`contracts.sensors.SENSOR_ROUTES` row,
    ``scorer``). A mixed run (``run.json`` ``sub_runs``, one per further pipeline) gets
    every sub-run scored too (each writes its own ``scores.json``), and that route's
    ``blocks`` (e.g. ``laser``) added to this document; ``sub_runs`` lists them.

    Raises:
        VigilError: not a run directory, dataset missing, output files missing.
    """
    from contracts.sensors import load, route_of_pipeline

    run = Path(run_dir)
    if not run.is_dir():
        raise VigilError("not a directory", file=run)
    doc = _read_json(run / "run.json")
    dataset = Path(doc.get("dataset", ""))
    from sim.dataset import read_manifest

    manifest = read_manifest(dataset)
    route = route_of_pipeline(str(doc.get("pipeline")))
    scorer = load(route.scorer) if route is not None else score_video
    scores: dict[str, Any] = scorer(run, doc, manifest, min_visible)
    sub_runs = doc.get("sub_runs") or {}
    for name, rel in sorted(sub_runs.items()):
        sub_route = route_of_pipeline(str(name))
        if sub_route is None:
            raise VigilError(f"unknown pipeline {name!r}", file=run / "run.json")
        sub = score_run(run / str(rel), min_visible)
        scores.update({k: sub[k] for k in sub_route.blocks if k in sub})
    if sub_runs:
        scores["sub_runs"] = dict(sub_runs)
    (run / "scores.json").write_text(json.dumps(scores, indent=2))
    return scores


def score_video(
    run: Path, doc: dict[str, Any], manifest: dict[str, Any], min_visible: float
) -> dict[str, Any]:
    """``scores.json`` document of a camera (video pipeline) run (see module doc)."""
    dataset = Path(doc.get("dataset", ""))
    truth_events = _read_json(dataset / "truth" / "events.json")
    pred = _read_json(run / "events.json")
    scores: dict[str, Any] = {"scenario": manifest.get("scenario"), "seed": manifest.get("seed")}
    scores["source"] = doc.get("pipeline")
    scores.update(score_left_luggage(pred, truth_events))
    no_ctx_path = run / "events_no_context.json"
    if no_ctx_path.is_file():
        nc = _read_json(no_ctx_path)
        scores["events_no_context"] = score_left_luggage(nc, truth_events)
        scores["events_no_context"]["counts"] = nc.get("counts")
    cams = {c["name"]: c for c in doc.get("cameras", [])}
    ground_name = doc.get("ground_camera") or next(iter(cams), None)
    tracking: dict[str, Any] = {"truth_filter": {"min_visible_fraction": min_visible}}
    if ground_name is not None:
        per_cam = {name: _image_tracking(run, dataset, c, min_visible) for name, c in cams.items()}
        ground = _ground_tracking(run, dataset, cams[ground_name], min_visible)
        tracking.update({k: ground[k] for k in ("MOTA", "MOTP", "IDF1")})
        tracking["image"] = per_cam[ground_name]
        tracking["ground"] = ground
        tracking["cameras"] = per_cam
        tracking["thresholds"] = {"image_iou": IMAGE_IOU, "ground_m": GROUND_RADIUS_M}
    scores["tracking"] = tracking
    scores["MOTA"] = tracking.get("MOTA")
    scores["IDF1"] = tracking.get("IDF1")
    timing_path = run / "timing.json"
    if timing_path.is_file():
        t = _read_json(timing_path)
        scores["timing"] = {
            "frames": t.get("frames"),
            "total_s": t.get("total_s"),
            "frames_per_s": t.get("frames_per_s"),
            "stages_ms_per_frame": t.get("stages_ms_per_frame"),
        }
    else:
        scores["timing"] = {}
    return scores


def score_laser(
    run: Path, doc: dict[str, Any], manifest: dict[str, Any], min_visible: float
) -> dict[str, Any]:
    """``scores.json`` of a laser run (:func:`bench.score_laser.score_laser_run` under
    ``laser``; ground-plane tracking also under ``tracking``/``MOTA``/``IDF1``; there are
    no left-luggage events in laser scenes, so those blocks are empty)."""
    from bench.score_laser import score_laser_run

    laser = score_laser_run(run)
    tr = laser["tracking"]
    scores: dict[str, Any] = {
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "source": doc.get("pipeline"),
        "events": {"matched": [], "missed": 0, "false": 0, "max_abs_error_frames": None},
        "luggage_xy_error_m": None,
        "persons_involved": {"detected": None, "truth": None},
        "tracking": {"MOTA": tr.get("MOTA"), "MOTP": tr.get("MOTP"), "IDF1": tr.get("IDF1"),
                     "ground": tr},
        "MOTA": tr.get("MOTA"),
        "IDF1": tr.get("IDF1"),
        "laser": laser,
        "timing": laser.get("timing", {}),
    }  # fmt: skip
    return scores
