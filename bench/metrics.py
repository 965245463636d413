"""Tracking and event metrics as objects (TrackEval ``_BaseMetric`` style) and their registry.

Every metric has a ``name``, the ``fields`` it reports and ``eval_sequence(data) -> dict``;
a scoring *block* of ``scores.json`` is a list of metric names (:data:`SCORING_BLOCKS`),
and a block is computed only when its input exists, so a tracking-only run (no events)
or an external result with boxes only is scored with the blocks it has.

Two kinds of sequence data:

* **boxes** (image tracking, MOTChallenge): the per-sequence dict of TrackEval's
  ``_BaseDataset.get_preprocessed_seq_data`` (``num_timesteps``, ``num_gt_ids``,
  ``num_tracker_ids``, ``num_gt_dets``, ``num_tracker_dets``, per timestep ``gt_ids``,
  ``tracker_ids`` (contiguous 0-based ints) and ``similarity_scores`` (IoU, (N, M))),
  built by :func:`box_sequence` with MOTChallenge's own don't-care rule. HOTA / DetA /
  AssA / LocA, CLEAR-MOT and IDF1 are TrackEval's ``HOTA``, ``CLEAR`` and ``Identity``
  classes (IoU threshold 0.5), not re-implemented.
* **points** (ground plane and laser, metres): :class:`PointSequence`, scored with
  py-motmetrics (Euclidean gate; hypotheses matching a don't-care object are removed
  first, against the don't-care objects alone). These are vigil's historical numbers and
  stay as they were.

The MOTChallenge don't-care rule (:func:`box_sequence`): per frame, one Hungarian
assignment of the hypotheses against *all* truth boxes (valid, distractor and other
classes; IoU ≥ 0.5, maximal total IoU); hypotheses assigned to a distractor are removed;
then only valid truth boxes are kept. A hypothesis on a valid person is therefore never
removed because a don't-care person is also near it.
"""

from __future__ import annotations

import contextlib
import io
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import linear_sum_assignment

from bench.box_iou import EPS as _EPS
from bench.box_iou import box_iou
from bench.movers import assign_to_movers, summarise
from contracts.errors import VigilError

__all__ = [
    "DISTRACTOR",
    "GROUND_RADIUS_M",
    "IMAGE_IOU",
    "METRICS",
    "OTHER",
    "SCORING_BLOCKS",
    "VALID",
    "BoxRows",
    "FrameData",
    "Metric",
    "PointSequence",
    "box_iou",
    "box_metrics",
    "box_sequence",
    "euclidean_distances",
    "eval_block",
    "group_frames",
    "iou_distances",
    "tracking_metrics",
]

IMAGE_IOU = 0.5
GROUND_RADIUS_M = 1.0

#: truth roles in :func:`box_sequence`
VALID, DISTRACTOR, OTHER = 1, 2, 0

#: frame → (ids (N,), values (N, D)); D = 4 for boxes (x, y, w, h) px, 2 for ground (x, y) m
FrameData = Mapping[int, tuple[np.ndarray, np.ndarray]]



def _trackeval_metrics() -> Any:
    """``trackeval.metrics`` (its package import prints notes about optional datasets)."""
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import trackeval.metrics as tm
    except ImportError:
        raise VigilError(
            "the image metrics need TrackEval: `pip install --no-deps trackeval==1.3.0` "
            "(what `make setup` does; --no-deps because it declares opencv-python)"
        ) from None
    return tm


# ------------------------------------------------------------------ distances and grouping


def iou_distances(truth: np.ndarray, hyp: np.ndarray, min_iou: float = IMAGE_IOU) -> np.ndarray:
    """(N, M) distance 1 − IoU between (N, 4) and (M, 4) boxes (x, y, w, h); NaN (no match)
    where IoU < ``min_iou``."""
    iou = box_iou(truth, hyp)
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


def group_frames(frame: np.ndarray, ids: np.ndarray, values: np.ndarray) -> dict[int, tuple]:
    """Rows (frame (N,), ids (N,), values (N, D)) → ``{frame: (ids, values)}`` (stable order)."""
    out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    frame = np.asarray(frame)
    if frame.size == 0:
        return out
    order = np.argsort(frame, kind="stable")
    frame, ids, values = frame[order], np.asarray(ids)[order], np.asarray(values)[order]
    cuts = np.flatnonzero(np.diff(frame)) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts, [frame.size]])
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        out[int(frame[s])] = (ids[s:e], values[s:e])
    return out


# ------------------------------------------------------------------ box sequences (TrackEval)


@dataclass(frozen=True)
class BoxRows:
    """Boxes of one sequence, one row per object per frame (arrays (N,), ``box`` (N, 4)).

    ``frame`` is the 0-based frame index (MOT files are 1-based: frame − 1), ``id`` an
    integer track or truth id, ``box`` (x, y, w, h) px. ``role`` is used for truth only:
    :data:`VALID` (counted), :data:`DISTRACTOR` (don't-care: hypotheses assigned to it are
    removed) or :data:`OTHER` (another class: takes part in the assignment, never counted,
    removes nothing); ``None`` means all valid.
    """

    frame: np.ndarray
    id: np.ndarray
    box: np.ndarray
    role: np.ndarray | None = None

    def __len__(self) -> int:
        return int(np.asarray(self.frame).size)

    def select(self, mask: np.ndarray) -> BoxRows:
        """The rows where ``mask`` is true."""
        role = None if self.role is None else self.role[mask]
        return BoxRows(self.frame[mask], self.id[mask], self.box[mask], role)


def _relabel(ids: list[np.ndarray]) -> tuple[list[np.ndarray], int]:
    """Contiguous 0-based ids (sorted by original id) and their number."""
    if not ids:
        return ids, 0
    unique = np.unique(np.concatenate(ids)) if ids else np.zeros(0, np.int64)
    return [np.searchsorted(unique, i).astype(int) for i in ids], int(unique.size)


def box_sequence(truth: BoxRows, hyp: BoxRows, n_frames: int) -> dict[str, Any]:
    """TrackEval's preprocessed per-sequence dict (see module docstring) over frames
    ``0 … n_frames − 1``, with the MOTChallenge don't-care rule.

    Raises:
        ValueError: an id twice in one frame, or rows outside the frame range.
    """
    roles = np.full(len(truth), VALID) if truth.role is None else np.asarray(truth.role)
    for name, rows in (("truth", truth), ("hypothesis", hyp)):
        f = np.asarray(rows.frame)
        if f.size and (f.min() < 0 or f.max() >= n_frames):
            raise ValueError(f"{name} frames outside 0…{n_frames - 1}")
    g = group_frames(truth.frame, np.stack([truth.id, roles], axis=1), truth.box)
    h = group_frames(hyp.frame, hyp.id, hyp.box)
    empty_g = (np.zeros((0, 2), np.int64), np.zeros((0, 4)))
    empty_h = (np.zeros(0, np.int64), np.zeros((0, 4)))
    gt_ids, tr_ids, sims = [], [], []
    none = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 0)))
    for t in range(n_frames):
        if t not in g and t not in h:
            gt_ids.append(none[0])
            tr_ids.append(none[1])
            sims.append(none[2])
            continue
        g_idr, g_box = g.get(t, empty_g)
        h_id, h_box = h.get(t, empty_h)
        for ids, who in ((g_idr[:, 0], "truth"), (h_id, "hypothesis")):
            if np.unique(ids).size != ids.size:
                raise ValueError(f"{who} id twice in frame {t}")
        sim = box_iou(g_box, h_box)
        if len(g_box) and len(h_box):
            score = np.where(sim < IMAGE_IOU - _EPS, 0.0, sim)
            rows, cols = linear_sum_assignment(-score)
            hit = score[rows, cols] > _EPS
            drop = cols[hit][g_idr[rows[hit], 1] == DISTRACTOR]
            h_id = np.delete(h_id, drop)
            sim = np.delete(sim, drop, axis=1)
        keep = g_idr[:, 1] == VALID
        gt_ids.append(g_idr[keep, 0])
        tr_ids.append(h_id)
        sims.append(sim[keep])
    gt_ids, n_gt = _relabel(gt_ids)
    tr_ids, n_tr = _relabel(tr_ids)
    return {
        "num_timesteps": n_frames,
        "num_gt_ids": n_gt,
        "num_tracker_ids": n_tr,
        "num_gt_dets": int(sum(i.size for i in gt_ids)),
        "num_tracker_dets": int(sum(i.size for i in tr_ids)),
        "gt_ids": gt_ids,
        "tracker_ids": tr_ids,
        "similarity_scores": sims,
    }


# ------------------------------------------------------------------ metric objects


class Metric(ABC):
    """One metric: ``name``, reported ``fields``, ``eval_sequence(data) -> dict``."""

    name: ClassVar[str]
    fields: ClassVar[tuple[str, ...]]

    @abstractmethod
    def eval_sequence(self, data: Any) -> dict[str, Any]:
        """The metric's values on one sequence (see the class for the ``data`` it takes)."""


class _TrackEvalMetric(Metric):
    """A TrackEval metric on a :func:`box_sequence` dict. ``eval_sequence`` returns
    TrackEval's raw result (arrays over α for HOTA), ``combine_sequences`` sums them over
    sequences, ``summary`` turns a raw result into the reported ``fields``."""

    _trackeval_name: ClassVar[str]
    _map: ClassVar[dict[str, str]]  # reported field → TrackEval field

    def __init__(self) -> None:
        cls = getattr(_trackeval_metrics(), self._trackeval_name)
        cfg = {"THRESHOLD": IMAGE_IOU, "PRINT_CONFIG": False}
        self._impl = cls() if self._trackeval_name == "HOTA" else cls(cfg)

    def eval_sequence(self, data: Mapping[str, Any]) -> dict[str, Any]:
        """TrackEval's raw per-sequence result."""
        return self._impl.eval_sequence(data)

    def combine_sequences(self, results: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
        """TrackEval's combination of per-sequence raw results (sums of counts)."""
        return self._impl.combine_sequences(dict(results))

    def summary(self, raw: Mapping[str, Any]) -> dict[str, Any]:
        """Reported fields (floats; HOTA fields averaged over α = 0.05 … 0.95)."""
        out = {}
        for field, src in self._map.items():
            v = np.asarray(raw[src], dtype=float)
            out[field] = _clean_number(float(v.mean()) if v.ndim else v.item())
        return out


class HOTA(_TrackEvalMetric):
    """HOTA, DetA, AssA, LocA (and their recall / precision parts), TrackEval's ``HOTA``."""

    name = "HOTA"
    _trackeval_name = "HOTA"
    _map: ClassVar[dict[str, str]] = {
        "HOTA": "HOTA", "DetA": "DetA", "AssA": "AssA", "LocA": "LocA", "DetRe": "DetRe",
        "DetPr": "DetPr", "AssRe": "AssRe", "AssPr": "AssPr",
    }  # fmt: skip
    fields = tuple(_map)


class CLEAR(_TrackEvalMetric):
    """CLEAR-MOT, TrackEval's ``CLEAR`` (MOTP here = mean IoU of matches, as TrackEval)."""

    name = "CLEAR"
    _trackeval_name = "CLEAR"
    _map: ClassVar[dict[str, str]] = {
        "MOTA": "MOTA", "MOTP": "MOTP", "MODA": "MODA", "recall": "CLR_Re",
        "precision": "CLR_Pr", "TP": "CLR_TP", "FP": "CLR_FP", "FN": "CLR_FN", "IDSW": "IDSW",
        "MT": "MT", "PT": "PT", "ML": "ML", "frags": "Frag", "n_frames": "CLR_Frames",
    }  # fmt: skip
    fields = tuple(_map)

    def summary(self, raw: Mapping[str, Any]) -> dict[str, Any]:
        """As the base, counts as ints, plus ``GT`` (= TP + FN); MOTA null without truth."""
        out = super().summary(raw)
        for k in ("TP", "FP", "FN", "IDSW", "MT", "PT", "ML", "frags", "n_frames"):
            out[k] = int(out[k] or 0)
        out["GT"] = out["TP"] + out["FN"]
        if out["GT"] == 0:
            out["MOTA"] = out["MODA"] = out["recall"] = None
        return out


class Identity(_TrackEvalMetric):
    """IDF1, IDP, IDR and the identity counts, TrackEval's ``Identity``."""

    name = "Identity"
    _trackeval_name = "Identity"
    _map: ClassVar[dict[str, str]] = {
        "IDF1": "IDF1", "IDP": "IDP", "IDR": "IDR", "IDTP": "IDTP", "IDFP": "IDFP", "IDFN": "IDFN",
    }  # fmt: skip
    fields = tuple(_map)

    def summary(self, raw: Mapping[str, Any]) -> dict[str, Any]:
        """As the base, counts as ints."""
        out = super().summary(raw)
        for k in ("IDTP", "IDFP", "IDFN"):
            out[k] = int(out[k] or 0)
        return out


@dataclass(frozen=True)
class PointSequence:
    """Metric-space tracking data of one sequence: per frame truth, hypotheses and
    don't-care objects (:data:`FrameData`), the frames to evaluate and a distance
    ``(N, D), (M, D) → (N, M)`` (NaN = cannot match)."""

    truth: FrameData
    hyp: FrameData
    frames: Sequence[int]
    dist: Callable[[np.ndarray, np.ndarray], np.ndarray]
    ignored: FrameData | None = None
    #: per frame truth movers (cyclists, trolleys, pushchairs) and mover id → class
    #: (:mod:`bench.movers`): distractors whose hypotheses are counted apart
    movers: FrameData | None = None
    mover_class: Mapping[int, str] | None = None


class PointTracking(Metric):
    """CLEAR-MOT and identity metrics with py-motmetrics on a :class:`PointSequence`
    (see :func:`tracking_metrics`)."""

    name = "PointTracking"
    fields = (
        "MOTA", "MOTP", "IDF1", "IDP", "IDR", "precision", "recall", "FP", "FN", "IDSW", "GT",
        "frags", "MT", "ML", "n_truth_ids", "n_track_ids", "n_frames",
    )  # fmt: skip

    def eval_sequence(self, data: PointSequence) -> dict[str, Any]:
        """The :func:`tracking_metrics` dict."""
        return tracking_metrics(
            data.truth,
            data.hyp,
            data.frames,
            data.dist,
            data.ignored,
            data.movers,
            data.mover_class,
        )


class LeftLuggage(Metric):
    """PETS left-luggage events (:func:`pipeline.events.scoring.score_left_luggage`) on
    ``{"pred": report, "truth": truth/events.json}``."""

    name = "LeftLuggage"
    fields = ("events", "luggage_xy_error_m", "persons_involved")

    def eval_sequence(self, data: Mapping[str, Any]) -> dict[str, Any]:
        """``events``, ``luggage_xy_error_m``, ``persons_involved``."""
        # imported here only for start-up time (the pipeline.events package pulls in
        # scipy.stats, ≈ 1 s); there is no import cycle
        from pipeline.events.scoring import score_left_luggage

        return score_left_luggage(data["pred"], data["truth"])


#: metric name → class (instances are made per use: TrackEval metrics hold config)
METRICS: dict[str, type[Metric]] = {
    m.name: m for m in (HOTA, CLEAR, Identity, PointTracking, LeftLuggage)
}

#: scores.json block → the metrics computed for it (a block appears only if its input does)
SCORING_BLOCKS: dict[str, tuple[str, ...]] = {
    "image": ("HOTA", "CLEAR", "Identity"),
    "ground": ("PointTracking",),
    "laser": ("PointTracking",),
    "events": ("LeftLuggage",),
}


def eval_block(block: str, data: Any) -> dict[str, Any]:
    """The merged ``eval_sequence`` results of the metrics of a point or event block
    (:data:`SCORING_BLOCKS`: ``ground``, ``laser``, ``events``) on one sequence's data."""
    if block == "image":
        raise ValueError("image metrics combine sequences: use box_metrics")
    out: dict[str, Any] = {}
    for name in SCORING_BLOCKS[block]:
        out.update(METRICS[name]().eval_sequence(data))
    return out


def box_metrics(
    sequences: Mapping[str, Mapping[str, Any]], metrics: Sequence[str] = SCORING_BLOCKS["image"]
) -> dict[str, Any]:
    """Box metrics of several :func:`box_sequence` dicts: ``{"sequences": {name: fields},
    "combined": fields}`` (combined = TrackEval's combination over the sequences, as its
    ``COMBINED_SEQ``); ``n_truth_ids`` / ``n_track_ids`` per sequence and summed."""
    objs = [METRICS[name]() for name in metrics]
    raw: dict[str, dict[str, Any]] = {o.name: {} for o in objs}
    for seq, data in sequences.items():
        for o in objs:
            raw[o.name][seq] = o.eval_sequence(data)
    per_seq: dict[str, dict[str, Any]] = {seq: {} for seq in sequences}
    combined: dict[str, Any] = {}
    for o in objs:
        assert isinstance(o, _TrackEvalMetric)
        for seq in sequences:
            per_seq[seq].update(o.summary(raw[o.name][seq]))
        if sequences:
            combined.update(o.summary(o.combine_sequences(raw[o.name])))
    for seq, data in sequences.items():
        per_seq[seq]["n_truth_ids"] = int(data["num_gt_ids"])
        per_seq[seq]["n_track_ids"] = int(data["num_tracker_ids"])
        _undefined_to_null(per_seq[seq], data["num_gt_dets"], data["num_tracker_dets"])
    combined["n_truth_ids"] = sum(v["n_truth_ids"] for v in per_seq.values())
    combined["n_track_ids"] = sum(v["n_track_ids"] for v in per_seq.values())
    n_gt = sum(d["num_gt_dets"] for d in sequences.values())
    _undefined_to_null(combined, n_gt, sum(d["num_tracker_dets"] for d in sequences.values()))
    return {"sequences": per_seq, "combined": combined}


#: reported ratios (TrackEval fills 0 or 1 where they are undefined)
_RATIOS = ("HOTA", "DetA", "AssA", "LocA", "DetRe", "DetPr", "AssRe", "AssPr", "MOTA", "MOTP",
           "MODA", "recall", "precision", "IDF1", "IDP", "IDR")  # fmt: skip


def _undefined_to_null(fields: dict[str, Any], n_truth: int, n_hyp: int) -> None:
    """Null the ratios of a sequence with neither truth nor hypotheses (a class absent from
    a scene), and the localisation means (MOTP, LocA) when nothing matched."""
    if n_truth == 0 and n_hyp == 0:
        fields.update({k: None for k in _RATIOS if k in fields})
    elif fields.get("TP", 1) == 0:
        fields.update({k: None for k in ("MOTP", "LocA") if k in fields})


# ------------------------------------------------------------------ motmetrics (points)


def _clean_number(v: Any) -> Any:
    if isinstance(v, float | np.floating):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def _drop_matched_to_ignored(
    ignored: np.ndarray, hyp: np.ndarray, dist: Callable[[np.ndarray, np.ndarray], np.ndarray]
) -> np.ndarray:
    """Bool (M,) mask of hypotheses to keep: those not matched (one-to-one) to don't-care
    objects (vigil's rule for metric-space tracking; see the module docstring)."""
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


_MM_NAMES = {
    "mota": "MOTA", "motp": "MOTP", "idf1": "IDF1", "idp": "IDP", "idr": "IDR",
    "precision": "precision", "recall": "recall", "num_false_positives": "FP",
    "num_misses": "FN", "num_switches": "IDSW", "num_objects": "GT",
    "num_fragmentations": "frags", "mostly_tracked": "MT", "mostly_lost": "ML",
    "num_unique_objects": "n_truth_ids",
}  # fmt: skip


def tracking_metrics(
    truth: FrameData,
    hyp: FrameData,
    frames: Sequence[int],
    dist: Callable[[np.ndarray, np.ndarray], np.ndarray],
    ignored: FrameData | None = None,
    movers: FrameData | None = None,
    mover_class: Mapping[int, str] | None = None,
) -> dict[str, Any]:
    """CLEAR-MOT and identity metrics (py-motmetrics) of ``hyp`` against ``truth``.

    Args:
        truth, hyp: per frame (ids (N,), values (N, D)); frames absent = no objects.
        frames: the frames to evaluate (frames with neither truth nor hypotheses
            contribute nothing).
        dist: (N, D), (M, D) → (N, M) distances, NaN = cannot match.
        ignored: per frame don't-care objects; hypotheses matching them are removed.
        movers: per frame truth movers; hypotheses assigned to one in a joint assignment
            with ``truth`` are removed first and counted (:mod:`bench.movers`).
        mover_class: mover id → class; with movers present the result has
            ``tracks_on_movers`` (per class, :func:`bench.movers.summarise`).

    Returns:
        ``MOTA = 1 − (FN + FP + IDSW) / GT``, ``MOTP`` (mean distance of matches),
        ``IDF1``, ``IDP``, ``IDR``, ``precision``, ``recall``, counts ``FP``, ``FN``,
        ``IDSW``, ``GT``, ``frags``, ``MT`` / ``ML`` (tracked ≥ 80 % / < 20 % of their
        frames), ``n_truth_ids``, ``n_track_ids``, ``n_frames``; null when undefined.
    """
    import motmetrics as mm

    acc = mm.MOTAccumulator(auto_id=False)
    empty = (np.zeros(0, dtype=np.int64), np.zeros((0, 0)))
    n_frames = 0
    matches: list[tuple[int, int, int]] = []
    present: set[int] = set()
    for f in frames:
        t_ids, t_val = truth.get(f, empty)
        h_ids, h_val = hyp.get(f, empty)
        if movers is not None and len(h_ids) and f in movers:
            m_ids, m_val = movers[f]
            present.update(int(i) for i in m_ids)
            keep, mover_of = assign_to_movers(t_val, m_val, h_val, dist)
            on = np.flatnonzero(mover_of >= 0)
            matches += [(int(f), int(h_ids[j]), int(m_ids[mover_of[j]])) for j in on]
            h_ids, h_val = h_ids[keep], h_val[keep]
        elif movers is not None and f in movers:
            present.update(int(i) for i in movers[f][0])
        if ignored is not None and len(h_ids):
            _, i_val = ignored.get(f, empty)
            keep = _drop_matched_to_ignored(i_val, h_val, dist)
            h_ids, h_val = h_ids[keep], h_val[keep]
        if len(t_ids) == 0 and len(h_ids) == 0:
            continue
        n_frames += 1
        d = dist(t_val, h_val) if len(t_ids) and len(h_ids) else np.zeros((len(t_ids), len(h_ids)))
        acc.update(list(map(int, t_ids)), list(map(int, h_ids)), d, frameid=int(f))
    n_hyp_ids = len({int(i) for f in frames for i in hyp.get(f, empty)[0]})
    if n_frames == 0:
        out: dict[str, Any] = {v: None for v in _MM_NAMES.values()}
        out.update({"FP": 0, "FN": 0, "IDSW": 0, "GT": 0, "n_truth_ids": 0})
    else:
        summary = mm.metrics.create().compute(acc, metrics=list(_MM_NAMES), name="run")
        out = {_MM_NAMES[k]: _clean_number(summary[k].iloc[0]) for k in _MM_NAMES}
        if not out["GT"]:
            out["MOTA"] = None
    out["n_track_ids"] = n_hyp_ids
    out["n_frames"] = n_frames
    if present and mover_class is not None:
        out["tracks_on_movers"] = summarise(
            matches, {i: mover_class.get(i, "mover") for i in present}
        )
    return out
