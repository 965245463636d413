"""Score tracks and events against a dataset's truth.

Two entry points, one set of metric objects (:mod:`bench.metrics`):

* ``score_run(RUNDIR)`` (``vigil score RUNDIR``): a vigil run directory; writes
  ``RUNDIR/scores.json``.
* ``score_results(DATASET, ResultFiles(...))`` (``vigil score DATASET --tracks …``): result
  files made by any tracker (formats: :mod:`bench.result_files`); returns the document,
  the CLI writes it to ``--out``.

``scores.json`` keys (each block only when its input exists)::

    scenario, seed, source  str, int, "video" | "laser" | "external"
    events                  {matched: [{type, frame, gt_frame, error_frames}], missed, false,
                             max_abs_error_frames}        (pipeline.events.scoring)
    luggage_xy_error_m      float | None
    persons_involved        {detected, truth}
    events_no_context       the same three blocks for events_no_context.json (Table 2 ablation)
    event_types             per scene event type {truth, predicted, detected, missed, false,
                             matched: [{frame, gt_frame, error_frames}], median_abs_error_frames,
                             max_abs_error_frames}    (pipeline.events.scoring.score_event_types)
    tracking                {MOTA, MOTP, IDF1 (= ground, else image),
                             image: {person metrics..., luggage: {...}}, cameras: {cam: {...}},
                             ground: {...}, truth_filter, thresholds}
    laser                   {tracking: {...}, ...}    (bench.score_laser)
    MOTA, IDF1              top level, for suites: ground plane, else image (person), else laser
    timing                  frames/s, total s, ms per frame per stage (timing.json; runs only)

Image tracking (MOTChallenge, TrackEval): per class, **person** the headline (the
``image`` and ``cameras.<cam>`` fields), **luggage** apart (``…luggage``). Truth objects
are those of :mod:`bench.truth`: a person or set-down bag more than 20 % visible is
valid; a less visible one is a distractor (don't-care) under the MOTChallenge rule
(:func:`bench.metrics.box_sequence`). For the person class, bags are distractors too
(the ``mot`` export gives them distractor class 12); for the luggage class, persons take
part in the matching but are never counted. Hypotheses: every row of a MOT file is a
person hypothesis (MOTChallenge: the files are class-agnostic) unless the file labels
it luggage (column 8 = 12); luggage hypotheses are the rows labelled luggage, and in a
vigil run the rows whose id ``tracks_ground.parquet`` types ``luggage``. So the person
numbers of a run are TrackEval's on ``vigil export --format mot`` + the run's
``tracks.txt``. Fields: HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe, AssPr (mean over
α = 0.05…0.95); MOTA, MOTP (mean IoU of matches, as TrackEval), MODA, FP, FN, IDSW, TP,
GT, MT, PT, ML, frags, recall, precision; IDF1, IDP, IDR, IDTP, IDFP, IDFN;
n_truth_ids, n_track_ids. ``image`` combines all scored cameras (TrackEval's combined
sequence).

Ground plane (py-motmetrics, unchanged): tracks vs true positions, class-agnostic,
Euclidean distance, a pair matches within 1 m; don't-care objects (same visibility
filter as the image) remove the hypotheses matched to them first; ``MOTP`` = mean
distance of matches, m. Undefined values are null.

Movers (cyclists, trolleys, pushchairs: :mod:`bench.movers`) are distractors of the
person class in the image (the MOTChallenge joint assignment, as bags) and on the ground
(assigned jointly with the persons, then removed); the hypotheses on them are counted as
``tracks_on_movers`` per class in ``image``, ``cameras.<cam>`` and ``ground``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bench.metrics import (
    DISTRACTOR,
    GROUND_RADIUS_M,
    IMAGE_IOU,
    OTHER,
    VALID,
    BoxRows,
    FrameData,
    PointSequence,
    box_metrics,
    box_sequence,
    euclidean_distances,
    eval_block,
    group_frames,
    iou_distances,
    tracking_metrics,
)
from bench.movers import box_mover_matches, combine_cameras, frames_of_movers
from bench.movers import summarise as summarise_movers
from bench.result_files import (
    MOT_LUGGAGE_CLASS,
    read_events,
    read_ground_csv,
    read_laser_tracks,
    read_mot_results,
)
from bench.score_laser import laser_tracking, scan_time_span, score_laser_run
from bench.truth import DEFAULT_MIN_VISIBLE, TruthObjects, truth_objects
from bench.truth_views import views_truth
from contracts import paths, progress
from contracts.errors import VigilError
from contracts.io import read_json as _read_json
from contracts.io import (
    read_manifest,
    read_model,
    read_run,
    read_table,
    read_trajectories,
    write_scores,
)
from contracts.models import EventsReport, TruthEvents
from scenarios.movers import MOVER_CLASSES

__all__ = [
    "GROUND_RADIUS_M",
    "IMAGE_IOU",
    "FrameData",
    "ResultFiles",
    "class_truth",
    "euclidean_distances",
    "iou_distances",
    "result_files_in",
    "score_boxes",
    "score_results",
    "score_run",
    "tracking_metrics",
]

CLASSES = ("person", "luggage")


@dataclass
class ResultFiles:
    """Result files of an external method (formats: :mod:`bench.result_files`); any subset.

    ``tracks``: camera name → MOTChallenge results file; ``ground``: ground.csv;
    ``events``: events.json; ``laser_tracks``: laser_tracks.csv.
    """

    tracks: dict[str, Path] = field(default_factory=dict)
    ground: Path | None = None
    events: Path | None = None
    laser_tracks: Path | None = None

    def __post_init__(self) -> None:
        self.tracks = {str(k): Path(v) for k, v in self.tracks.items()}
        for name in ("ground", "events", "laser_tracks"):
            v = getattr(self, name)
            if v is not None:
                setattr(self, name, Path(v))

    def empty(self) -> bool:
        """True when no file is given."""
        return not (self.tracks or self.ground or self.events or self.laser_tracks)


def result_files_in(directory: str | Path) -> ResultFiles:
    """The result files present in ``directory``: ``<camera>/tracks.txt`` for every
    sub-directory holding one, ``ground.csv``, ``events.json``, ``laser_tracks.csv``.

    Raises:
        VigilError: ``directory`` is not a directory.
    """
    root = Path(directory)
    if not root.is_dir():
        raise VigilError("not a directory", file=root)
    tracks = {p.parent.name: p for p in sorted(root.glob("*/tracks.txt")) if p.is_file()}

    def opt(name: str) -> Path | None:
        return root / name if (root / name).is_file() else None

    return ResultFiles(tracks, opt("ground.csv"), opt("events.json"), opt("laser_tracks.csv"))


# ------------------------------------------------------------------ image (boxes)


def class_truth(truth: TruthObjects, cls: str) -> BoxRows:
    """Truth boxes of one camera for evaluating class ``cls`` ("person" / "luggage"): that
    class valid, or a distractor when at most ``min_visible`` visible. For persons, luggage
    is a distractor too (as in the ``mot`` export: class 12), so a class-agnostic tracker
    is neither rewarded nor penalised for boxing bags; for luggage, persons are
    :data:`~bench.metrics.OTHER` (a luggage box on a person is a false positive)."""
    mine = truth.type == cls
    other = DISTRACTOR if cls == "person" else OTHER
    role = np.where(mine, np.where(truth.ignore, DISTRACTOR, VALID), other)
    return BoxRows(truth.frame, truth.id, truth.box, role)


def score_boxes(sequences: Mapping[str, tuple[BoxRows, BoxRows, int]]) -> dict[str, Any]:
    """Box tracking metrics of one class: ``{name: (truth, hypotheses, n_frames)}`` →
    ``{"sequences": {name: fields}, "combined": fields}`` (HOTA, CLEAR, Identity via
    TrackEval; MOTChallenge don't-care rule; see :mod:`bench.metrics`).

    Raises:
        ValueError: an id twice in a frame, or frames outside ``0 … n_frames − 1``.
    """
    data = {name: box_sequence(t, h, n) for name, (t, h, n) in sequences.items()}
    return box_metrics(data)


def _image_block(
    dataset: Path,
    hyps: Mapping[str, Mapping[str, BoxRows]],
    n_frames: Mapping[str, int],
    min_visible: float,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(image, cameras)`` blocks: per class over the cameras in ``hyps`` (camera → class
    → hypotheses); person fields at the top, luggage under ``luggage``."""
    cameras: dict[str, dict[str, Any]] = {}
    seqs: dict[str, dict[str, tuple]] = {c: {} for c in CLASSES}
    on_movers: dict[str, tuple[list[Any], dict[int, str]]] = {}
    for cam, by_class in hyps.items():
        truth = truth_objects(dataset, cam, min_visible)
        if np.isnan(truth.box).any():
            cameras[cam] = {"skipped": "the dataset has no truth boxes for this camera"}
            continue
        n = int(n_frames.get(cam, 0))
        if n <= 0:  # frame count unknown: up to the last truth or hypothesis frame
            last = [int(r.frame.max()) for r in (truth, *by_class.values()) if len(r)]
            n = 1 + max(last, default=-1)
        for c in CLASSES:  # frames 0 … n − 1 are evaluated (a run may cover fewer)
            t = class_truth(truth, c)
            seqs[c][cam] = (t.select(t.frame < n), by_class[c], n)
        if np.isin(truth.type, MOVER_CLASSES).any():
            h = by_class["person"]
            on_movers[cam] = box_mover_matches(
                truth.frame, truth.id, truth.box, truth.type, h.frame, h.id, h.box, IMAGE_IOU
            )
    if not seqs["person"]:
        return ({"skipped": "no camera with truth boxes"}, cameras)
    res = {c: score_boxes(seqs[c]) for c in CLASSES}
    for cam in seqs["person"]:
        cameras[cam] = dict(res["person"]["sequences"][cam], **{"class": "person"})
        cameras[cam]["luggage"] = res["luggage"]["sequences"][cam]
    image = dict(res["person"]["combined"], **{"class": "person"})
    image["luggage"] = res["luggage"]["combined"]
    image["sequences"] = sorted(seqs["person"])
    if on_movers:
        for cam, (matches, present) in on_movers.items():
            cameras[cam]["tracks_on_movers"] = summarise_movers(matches, present)
        # tracks and matches add up over cameras; objects count distinct movers
        image["tracks_on_movers"] = combine_cameras(on_movers)
    return image, {k: cameras[k] for k in hyps}


# ------------------------------------------------------------------ ground plane (points)


def _truth_frames(t: TruthObjects, ground: bool) -> tuple[dict[int, tuple], dict[int, tuple]]:
    """Per frame the truth objects and the don't-care ones (movers are neither)."""
    vals = np.stack([t.x, t.y], axis=1) if ground else t.box
    mover = np.isin(t.type, MOVER_CLASSES)
    keep = ~t.ignore & ~mover
    off = t.ignore & ~mover
    return (
        group_frames(t.frame[keep], t.id[keep], vals[keep]),
        group_frames(t.frame[off], t.id[off], vals[off]),
    )


def _ground_block(
    dataset: Path,
    cameras: str | Sequence[str],
    rows: tuple[np.ndarray, np.ndarray, np.ndarray],
    n_frames: int,
    min_visible: float,
) -> dict[str, Any]:
    """Ground-plane metrics of ``rows`` = (frame (N,), id (N,), xy (N, 2) m) against the
    truth of one camera's view, or of the union of several cameras' views (a fused run:
    :mod:`bench.truth_views`); class-agnostic, module docstring. The block records the
    cameras as ``views``."""
    views = [cameras] if isinstance(cameras, str) else list(cameras)
    block = ground_metrics(views_truth(dataset, views, min_visible), rows, n_frames)
    block["views"] = views
    return block


def ground_metrics(
    truth: TruthObjects, rows: tuple[np.ndarray, np.ndarray, np.ndarray], n_frames: int
) -> dict[str, Any]:
    """Ground-plane metrics of ``rows`` = (frame (N,), id (N,), xy (N, 2) m) against
    ``truth`` on frames ``0 … n_frames − 1`` (1-m match radius, don't-care and mover rules
    of the module docstring)."""
    t_frames, t_ignored = _truth_frames(truth, ground=True)
    frame, ids, xy = rows
    h = group_frames(frame.astype(np.int64), ids.astype(np.int64), xy.astype(float))
    movers, classes = frames_of_movers(
        truth.frame, truth.id, truth.type, np.stack([truth.x, truth.y], axis=1)
    )
    seq = PointSequence(
        t_frames, h, range(n_frames), euclidean_distances, t_ignored, movers or None, classes
    )
    return eval_block("ground", seq)


def _with_tracking(scores: dict[str, Any], tracking: dict[str, Any]) -> None:
    """Headline MOTA / MOTP / IDF1: ground plane, else image (person); also top level."""
    head = tracking.get("ground") or tracking.get("image") or {}
    tracking.update({k: head.get(k) for k in ("MOTA", "MOTP", "IDF1")})
    scores["tracking"] = tracking
    scores["MOTA"], scores["IDF1"] = tracking["MOTA"], tracking["IDF1"]


# ------------------------------------------------------------------ vigil runs


def _run_hypotheses(
    run: Path, cams: Mapping[str, Any], luggage_ids: set[int]
) -> dict[str, dict[str, BoxRows]]:
    """Per camera and class, the boxes of ``RUNDIR/<cam>/tracks.txt``."""
    out = {}
    for name, cam in cams.items():
        path = run / paths.mot_tracks(name)
        if not path.is_file():
            raise VigilError("missing track file", file=path)
        rows = read_mot_results(path, int(cam.get("frames", 0)) or None).rows
        lug = np.isin(rows.id, np.fromiter(luggage_ids, np.int64, len(luggage_ids)))
        # the file is class-agnostic: every row is a person hypothesis (MOTChallenge)
        out[name] = {"person": rows, "luggage": rows.select(lug)}
    return out


def fused_views(doc: Mapping[str, Any]) -> list[str]:
    """The cameras whose union of views a run's ground tracks are scored against
    (:mod:`bench.truth_views`): every tracked camera of a run that fused them
    (``run.json`` ``fusion`` report and ``tracked_cameras``), else the ground camera."""
    cams = [str(c["name"]) for c in doc.get("cameras", [])]
    ground = doc.get("ground_camera") or (cams[0] if cams else None)
    tracked = [str(c) for c in doc.get("tracked_cameras") or []]
    if isinstance(doc.get("fusion"), dict) and len(tracked) > 1:
        return [ground, *[c for c in tracked if c != ground]] if ground in tracked else tracked
    return [str(ground)] if ground is not None else []


def _run_tracking(
    run: Path,
    dataset: Path,
    doc: Mapping[str, Any],
    min_visible: float,
    stage: progress.Task | None = None,
) -> dict:
    """The ``tracking`` block of a video run (``stage`` counts the ground-plane and the
    image-box stage as each ends)."""
    cams = {c["name"]: c for c in doc.get("cameras", [])}
    ground_name = doc.get("ground_camera") or next(iter(cams), None)
    tracking: dict[str, Any] = {"truth_filter": {"min_visible_fraction": min_visible}}
    if ground_name is not None and ground_name not in cams:
        raise VigilError(
            f"ground camera {ground_name!r} is not among the run's cameras "
            f"({', '.join(sorted(cams)) or 'none listed'})",
            file=run / paths.RUN,
            field="cameras",
        )
    if ground_name is None:
        return tracking
    ground_path = run / paths.TRACKS_GROUND
    luggage_ids: set[int] = set()
    if ground_path.is_file():
        table = read_table(ground_path, "tracks_ground")
        col = {n: table.column(n).to_numpy(zero_copy_only=False) for n in ("frame", "id", "x", "y")}
        if "type" in table.column_names:
            typ = np.asarray(table.column("type").to_pylist(), dtype=str)
            luggage_ids = {int(i) for i in np.unique(col["id"][typ == "luggage"])}
        xy = np.stack([col["x"], col["y"]], axis=1)
        n = int(cams[ground_name].get("frames", 0))
        rows = (col["frame"], col["id"], xy)
        views = fused_views(doc)
        tracking["ground"] = _ground_block(dataset, views, rows, n, min_visible)
        if len(views) > 1:  # a fused run: also against the reference view alone
            tracking["ground_reference"] = _ground_block(
                dataset, ground_name, rows, n, min_visible
            )
    if stage is not None:
        stage.advance(1, note="ground plane")
    n_frames = {k: int(c.get("frames", 0)) for k, c in cams.items()}
    hyps = _run_hypotheses(run, cams, luggage_ids)
    tracking["image"], tracking["cameras"] = _image_block(dataset, hyps, n_frames, min_visible)
    if stage is not None:
        stage.advance(1, note="image boxes")
    tracking["thresholds"] = {"image_iou": IMAGE_IOU, "ground_m": GROUND_RADIUS_M}
    return tracking


def score_run(run_dir: str | Path, min_visible: float = DEFAULT_MIN_VISIBLE) -> dict[str, Any]:
    """Score a run directory and write ``RUNDIR/scores.json`` (see module docstring).

    The run's pipeline picks the scorer (its :data:`contracts.sensors.SENSOR_ROUTES` row,
    ``scorer``). A mixed run (``run.json`` ``sub_runs``, one per further pipeline) gets
    every sub-run scored too (each writes its own ``scores.json``), and that route's
    ``blocks`` (e.g. ``laser``) added to this document; ``sub_runs`` lists them.

    Raises:
        VigilError: not a run directory, dataset missing, output files missing or malformed.
    """
    from contracts.sensors import load, route_of_pipeline

    run = Path(run_dir)
    if not run.is_dir():
        raise VigilError("not a directory", file=run)
    doc = read_run(run)
    dataset = Path(doc.get("dataset", ""))
    manifest = read_manifest(dataset)
    from contracts.run_tie import check_scored_dataset

    check_scored_dataset(doc, dataset, run / paths.RUN)  # the truth must be the run's
    route = route_of_pipeline(str(doc.get("pipeline")))
    scorer = load(route.scorer) if route is not None else score_video
    scores: dict[str, Any] = scorer(run, doc, manifest, min_visible)
    sub_runs = doc.get("sub_runs") or {}
    for name, rel in sorted(sub_runs.items()):
        sub_route = route_of_pipeline(str(name))
        if sub_route is None:
            raise VigilError(f"unknown pipeline {name!r}", file=run / paths.RUN)
        sub = score_run(run / str(rel), min_visible)
        scores.update({k: sub[k] for k in sub_route.blocks if k in sub})
    if sub_runs:
        scores["sub_runs"] = dict(sub_runs)
    return write_scores(run, scores)


def _event_types(pred: Mapping[str, Any], truth: Mapping[str, Any]) -> dict[str, Any]:
    """The ``event_types`` block: per scene event type (frames at the truth's ``fps``)."""
    from pipeline.events.scoring import score_event_types

    return score_event_types(pred, truth, fps=float(truth.get("fps") or 25.0))


def score_video(
    run: Path, doc: dict[str, Any], manifest: dict[str, Any], min_visible: float
) -> dict[str, Any]:
    """``scores.json`` document of a camera (video pipeline) run (see module doc)."""
    dataset = Path(doc.get("dataset", ""))
    scores: dict[str, Any] = {"scenario": manifest.get("scenario"), "seed": manifest.get("seed")}
    scores["source"] = doc.get("pipeline")
    with progress.task(f"score {run.name}", total=3, unit="stage") as stage:
        if (run / paths.EVENTS).is_file():
            truth_events = read_model(dataset / paths.TRUTH_EVENTS, TruthEvents)
            pred = read_model(run / paths.EVENTS, EventsReport)
            scores.update(eval_block("events", {"pred": pred, "truth": truth_events}))
            scores["event_types"] = _event_types(pred, truth_events)
            no_ctx_path = run / "events_no_context.json"
            if no_ctx_path.is_file():
                nc = _read_json(no_ctx_path)
                no_ctx = eval_block("events", {"pred": nc, "truth": truth_events})
                scores["events_no_context"] = no_ctx
                scores["events_no_context"]["counts"] = nc.get("counts")
        stage.advance(1, note="events")
        _with_tracking(scores, _run_tracking(run, dataset, doc, min_visible, stage))
    timing_path = run / paths.TIMING
    scores["timing"] = {}
    if timing_path.is_file():
        t = _read_json(timing_path)
        keys = ("frames", "total_s", "frames_per_s", "stages_ms_per_frame")
        scores["timing"] = {k: t.get(k) for k in keys}
    return scores


def score_laser(
    run: Path, doc: dict[str, Any], manifest: dict[str, Any], min_visible: float
) -> dict[str, Any]:
    """``scores.json`` of a laser run (:func:`bench.score_laser.score_laser_run` under
    ``laser``; ground-plane tracking also under ``tracking``/``MOTA``/``IDF1``; there are
    no left-luggage events in laser scenes, so those blocks are empty)."""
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


# ------------------------------------------------------------------ external results


def _cameras(dataset: Path, manifest: Mapping[str, Any]) -> dict[str, int]:
    """Camera name → frame count, from the manifest (a dataset generated without
    rendering lists 0 frames: then 1 + the last frame of ``truth/trajectories.parquet``)."""
    cams = {
        str(s["name"]): int(s.get("frames", 0))
        for s in manifest.get("sensors", [])
        if s.get("type") == "camera"
    }
    if cams and not all(cams.values()):
        frames = read_trajectories(dataset, columns=["frame"]).column("frame").to_numpy()
        n = int(frames.max()) + 1 if frames.size else 0
        cams = {k: v or n for k, v in cams.items()}
    return cams


def _read_inputs(dataset: Path, manifest: Mapping[str, Any], results: ResultFiles) -> dict:
    """Read and validate every given result file before anything is scored."""
    cams = _cameras(dataset, manifest)
    out: dict[str, Any] = {"tracks": {}}
    for cam, path in results.tracks.items():
        if cam not in cams:
            known = ", ".join(sorted(cams)) or "none"
            raise VigilError(f"unknown camera {cam!r} (the dataset has: {known})", file=path)
        out["tracks"][cam] = read_mot_results(path, cams[cam])
    if results.ground is not None:
        if not cams:
            raise VigilError("the dataset has no camera to score ground tracks against "
                             "(laser tracks: --laser-tracks)", file=results.ground)  # fmt: skip
        first = next(iter(cams))
        out["ground"] = read_ground_csv(results.ground, cams[first])
    if results.events is not None:
        out["events"] = read_events(results.events, max(cams.values(), default=None))
    if results.laser_tracks is not None:
        lasers = [s for s in manifest.get("sensors", []) if s.get("type") == "laser"]
        span = scan_time_span(dataset) if lasers else None
        if span is None:
            raise VigilError("the dataset has no laser scans", file=results.laser_tracks)
        out["laser_tracks"] = read_laser_tracks(results.laser_tracks, span)
    return out


def _external_tracking(
    dataset: Path, manifest: Mapping[str, Any], inputs: Mapping[str, Any], min_visible: float
) -> dict[str, Any]:
    """The ``tracking`` block from external tracks (image per class, ground)."""
    cams = _cameras(dataset, manifest)
    tracking: dict[str, Any] = {"truth_filter": {"min_visible_fraction": min_visible}}
    if inputs["tracks"]:
        hyps = {
            cam: {
                "person": mot.rows.select(mot.cls != MOT_LUGGAGE_CLASS),
                "luggage": mot.of_class(MOT_LUGGAGE_CLASS),
            }
            for cam, mot in inputs["tracks"].items()
        }
        tracking["image"], tracking["cameras"] = _image_block(dataset, hyps, cams, min_visible)
    if "ground" in inputs:
        g = inputs["ground"]
        first = next(iter(cams))
        xy = np.stack([g.x, g.y], axis=1)
        tracking["ground"] = _ground_block(
            dataset, first, (g.key, g.id, xy), cams[first], min_visible
        )
        tracking["ground_camera"] = first
    tracking["thresholds"] = {"image_iou": IMAGE_IOU, "ground_m": GROUND_RADIUS_M}
    return tracking


def score_results(
    dataset: str | Path, results: ResultFiles, min_visible: float = DEFAULT_MIN_VISIBLE
) -> dict[str, Any]:
    """Score result files made elsewhere against ``dataset``; returns the scores document
    (module docstring; a block only for each given input). Writes nothing.

    Raises:
        VigilError: not a dataset, no result file, or a malformed result file (one line
            naming the file, the line or field and the problem).
    """
    root = Path(dataset)
    manifest = read_manifest(root)
    if results.empty():
        raise VigilError("no result files given (tracks, ground, events or laser tracks)")
    inputs = _read_inputs(root, manifest, results)
    scores: dict[str, Any] = {
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "source": "external",
        "dataset": str(root),
        "inputs": {
            "tracks": {k: str(v) for k, v in results.tracks.items()},
            **{k: str(getattr(results, k)) for k in ("ground", "events", "laser_tracks")
               if getattr(results, k) is not None},
        },
    }  # fmt: skip
    if "events" in inputs:
        truth_events = read_model(root / paths.TRUTH_EVENTS, TruthEvents)
        scores.update(eval_block("events", {"pred": inputs["events"], "truth": truth_events}))
        scores["event_types"] = _event_types(inputs["events"], truth_events)
    if inputs["tracks"] or "ground" in inputs:
        _with_tracking(scores, _external_tracking(root, manifest, inputs, min_visible))
    if "laser_tracks" in inputs:
        lt = inputs["laser_tracks"]
        xy = np.stack([lt.x, lt.y], axis=1)
        laser, _, _ = laser_tracking(root, lt.key, lt.id, xy, snap=True)
        scores["laser"] = {"tracking": laser}
        if "tracking" not in scores:
            scores["MOTA"], scores["IDF1"] = laser.get("MOTA"), laser.get("IDF1")
    return scores
