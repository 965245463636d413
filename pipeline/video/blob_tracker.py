"""Kalman-filter blob tracker with overlap association (paper §2.1, Eq. 1).

Per frame, every object's box is predicted by a constant-velocity Kalman
filter (:class:`~pipeline.video.kalman.BoxKalman`). Blob ``i`` and object ``j``
are *matched* when ``Area(B_i ∩ Ô_j) / min(Area(B_i), Area(Ô_j)) > τ``
(:func:`association_matrix`). The m × n matrix is then resolved case by case:

1. one-to-one — the object is updated with the blob;
2. a blob without an object starts a new (tentative) object;
3. an object without blobs for more than ``max_missed`` frames is removed;
4. an object with several blobs is updated with their bounding box (merge),
   unless the union would grow beyond ``max_merge_growth`` × the object's
   reference size — then only the blobs that fit are merged and the others
   start new objects (this is how a dropped bag leaves its carrier's track);
5. a blob with several objects is segmented by appearance: every pixel goes to
   the object maximising (hue–saturation histogram likelihood × a Gaussian
   spatial prior around its predicted box), i.e. a histogram back-projection
   of each object's model inside the blob; each object is updated with the box
   of its segment and keeps its identity. An object whose segment is too small
   is occluded and coasts on its prediction.

Luggage is recognised by mobility: ``mobility`` is the largest displacement
of the box centre from its position at track start, divided by the box size
``sqrt(w·h)``; a track older than ``luggage_min_age`` frames whose mobility
stays below ``luggage_max_mobility`` is ``kind == "luggage"``, one whose
mobility exceeds it is ``"mobile"``, and a young static one is ``"unknown"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import (
    Fraction,
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    config_dataclass,
)
from pipeline.video.blobs import Blob, HistogramSpec, hs_bin_index
from pipeline.video.boxes import (
    Box,
    as_boxes,
    box_area,
    intersection_matrix,
    overlap_min_matrix,
    union_box,
)
from pipeline.video.kalman import BoxKalman, BoxKalmanParams
from pipeline.video.trajectory import Trajectory

__all__ = [
    "BlobKind",
    "BlobTrack",
    "BlobTracker",
    "BlobTrackerConfig",
    "UpdateEvent",
    "association_matrix",
]

BlobKind = Literal["unknown", "luggage", "mobile"]
UpdateEvent = Literal["new", "one-to-one", "merge", "split", "occluded", "missed"]


def association_matrix(
    blob_boxes: Sequence[Box] | NDArray, object_boxes: Sequence[Box] | NDArray, tau: float
) -> NDArray[np.bool_]:
    """Paper Eq. 1: (m, n) bool, True where overlap / min area of blob i and object j > τ."""
    return overlap_min_matrix(blob_boxes, object_boxes) > tau


@config_dataclass
class BlobTrackerConfig:
    """Parameters of :class:`BlobTracker` (frames are video frames, px full-frame pixels).

    Attributes:
        tau: Eq. 1 association threshold in (0, 1).
        max_missed: K — an object is removed after more than K consecutive
            frames without any matched blob.
        init_frames: matched frames before a track is confirmed and reported.
        max_merge_growth: case 4 guard — union area of merged blobs ≤ this ×
            the object's reference (last single-blob) box area.
        hist_rate: exponential update rate of an object's colour histogram
            (only from blobs it owns alone).
        min_segment_fraction: case 5 — an object whose segment is smaller than
            this fraction of its predicted area is treated as occluded.
        max_occluded: occluded (coasting) frames before the object is removed.
        spatial_prior: use the Gaussian prior around predicted boxes in case 5.
        luggage_min_age: frames since track start before "luggage" is decided.
        luggage_max_mobility: mobility threshold (displacement / box size).
        kalman: Kalman noise parameters.
    """

    tau: Fraction = 0.3
    max_missed: NonNegInt = 10
    init_frames: PosInt = 3
    max_merge_growth: PosFloat = 1.5
    hist_rate: Fraction = 0.1
    min_segment_fraction: Fraction = 0.2
    max_occluded: NonNegInt = 50
    spatial_prior: bool = True
    luggage_min_age: NonNegInt = 25
    luggage_max_mobility: NonNegFloat = 0.5
    kalman: BoxKalmanParams = field(default_factory=BoxKalmanParams)

    def __post_init__(self) -> None:
        if not 0.0 < self.tau < 1.0:
            raise ValueError("tau must be in (0, 1)")
        if self.init_frames < 1:
            raise ValueError("init_frames must be ≥ 1")
        if self.max_merge_growth < 1.0:
            raise ValueError("max_merge_growth must be ≥ 1")


@dataclass(frozen=True)
class BlobTrack:
    """Per-frame snapshot of a confirmed blob track.

    Attributes:
        track_id: identity (unique within the tracker, ≥ 1).
        box: filtered box (x, y, w, h), px.
        velocity: centre velocity (vx, vy), px/frame.
        age: frames since the track started (0 on its first frame).
        hits: frames with a blob measurement.
        missed: consecutive frames without a matched blob (0 when updated).
        event: how the track was handled this frame (see :data:`UpdateEvent`).
        mobility: max centre displacement since track start / sqrt(w·h) (dimensionless).
        kind: "luggage" (static), "mobile", or "unknown" (static but young).
    """

    track_id: int
    box: Box
    velocity: tuple[float, float]
    age: int
    hits: int
    missed: int
    event: UpdateEvent
    mobility: float
    kind: BlobKind


@dataclass
class _Piece:
    box: Box
    inter: float  # intersection with the predicted box, px²
    blob_index: int
    shared: bool  # came from segmenting a blob shared with other objects


class _Track:
    def __init__(self, track_id: int, blob: Blob, frame: int, params: BoxKalmanParams) -> None:
        self.track_id = track_id
        self.kf = BoxKalman(blob.box, params)
        self.hist = blob.hist.astype(np.float32).copy()
        self.ref_box: Box = blob.box
        x, y, w, h = blob.box
        self.start_centre = (x + w / 2.0, y + h / 2.0)
        self.max_disp = 0.0
        self.start_frame = frame
        self.age = 0
        self.hits = 1
        self.missed = 0
        self.occluded = 0
        self.confirmed = False
        self.event: UpdateEvent = "new"
        self.pending: list[tuple[int, Box]] = [(frame, blob.box)]
        self.predicted: Box = blob.box

    def mobility(self) -> float:
        _, _, w, h = self.kf.box
        return self.max_disp / max(math.sqrt(w * h), 1.0)

    def after_measurement(self) -> None:
        x, y, w, h = self.kf.box
        cx, cy = x + w / 2.0, y + h / 2.0
        d = math.hypot(cx - self.start_centre[0], cy - self.start_centre[1])
        self.max_disp = max(self.max_disp, d)


class BlobTracker:
    """Kalman blob tracker; per-frame entry point :meth:`update`.

    Example::

        tracker = BlobTracker()
        for frame in frames:
            blobs = extractor(background.update(frame).mask, frame)
            tracks = tracker.update(blobs)   # list[BlobTrack]

    ``history`` holds the trajectory of every confirmed track (including the
    frames it spent tentative); ``parts`` holds, per track id and frame, the boxes of
    the separate blobs (or blob segments) a *merge* update joined into the track's box
    (case 4; only frames with at least two): a bag set down beside its carrier who then
    stays near it (sits down a step away) is one such part, static inside the carrier's
    box (:func:`~pipeline.video.plausibility.classify_luggage` finds it there).
    """

    def __init__(self, config: BlobTrackerConfig | None = None) -> None:
        self.config = config or BlobTrackerConfig()
        self._tracks: list[_Track] = []
        self._next_id = 1
        self._frame = -1
        self.history: dict[int, Trajectory] = {}
        self.parts: dict[int, dict[int, list[Box]]] = {}

    @property
    def frame_index(self) -> int:
        """Index of the last processed frame (−1 before the first update)."""
        return self._frame

    # ------------------------------------------------------------------ per frame
    def update(self, blobs: Sequence[Blob], frame: int | None = None) -> list[BlobTrack]:
        """Process the blobs of one frame.

        Args:
            blobs: blobs of this frame (full-frame px).
            frame: frame index; defaults to the previous index + 1.

        Returns:
            Confirmed tracks that were measured or are occluded (coasting inside a
            merged blob) this frame, sorted by ``track_id``.
        """
        self._frame = self._frame + 1 if frame is None else int(frame)
        cfg = self.config
        for t in self._tracks:
            t.predicted = t.kf.predict()
            t.age += 1
        pred = as_boxes([t.predicted for t in self._tracks])
        bbox = as_boxes([b.box for b in blobs])
        matched = association_matrix(bbox, pred, cfg.tau)
        inter = intersection_matrix(bbox, pred)

        pieces: dict[int, list[_Piece]] = {j: [] for j in range(len(self._tracks))}
        occluded: set[int] = set()
        unmatched: list[int] = []
        for i, blob in enumerate(blobs):
            js = np.flatnonzero(matched[i])
            if len(js) == 0:
                unmatched.append(i)
            elif len(js) == 1:
                j = int(js[0])
                pieces[j].append(_Piece(blob.box, float(inter[i, j]), i, shared=False))
            else:
                for j, seg_box, seg_area in self._segment(blob, [int(j) for j in js]):
                    pred_area = float(box_area([self._tracks[j].predicted])[0])
                    if seg_box is not None and seg_area >= cfg.min_segment_fraction * pred_area:
                        pieces[j].append(_Piece(seg_box, float(inter[i, j]), i, shared=True))
                    else:
                        occluded.add(j)

        survivors: list[_Track] = []
        for j, track in enumerate(self._tracks):
            rejected = self._apply_pieces(track, pieces[j], blobs)
            unmatched.extend(rejected)
            if pieces[j]:
                survivors.append(track)
                continue
            if j in occluded and track.confirmed:
                track.occluded += 1
                track.event = "occluded"
                if track.occluded <= cfg.max_occluded:
                    survivors.append(track)
                continue
            track.missed += 1
            track.event = "missed"
            if track.confirmed and track.missed <= cfg.max_missed:
                survivors.append(track)
        self._tracks = survivors

        for i in sorted(set(unmatched)):
            self._tracks.append(_Track(self._next_id, blobs[i], self._frame, cfg.kalman))
            self._next_id += 1

        return self._report()

    # ------------------------------------------------------------------ cases 1, 4
    def _apply_pieces(self, track: _Track, ps: list[_Piece], blobs: Sequence[Blob]) -> list[int]:
        """Update ``track`` with its measurement pieces; return blob indices rejected by the
        merge guard (they start new objects)."""
        if not ps:
            return []
        cfg = self.config
        ps.sort(key=lambda p: -p.inter)
        ref_area = max(float(box_area([track.ref_box])[0]), 1.0)
        accepted = [ps[0]]
        union = ps[0].box
        rejected: list[int] = []
        for p in ps[1:]:
            cand = union_box([union, p.box])
            if float(box_area([cand])[0]) <= cfg.max_merge_growth * ref_area:
                accepted.append(p)
                union = cand
            elif not p.shared:
                rejected.append(p.blob_index)
        ps[:] = accepted
        if len(accepted) > 1:
            self.parts.setdefault(track.track_id, {})[self._frame] = [p.box for p in accepted]
        any_shared = any(p.shared for p in accepted)
        track.kf.update(union)
        track.after_measurement()
        track.hits += 1
        track.missed = 0
        track.occluded = 0
        if any_shared:
            track.event = "split"
        elif len(accepted) > 1:
            track.event = "merge"
        else:
            track.event = "one-to-one"
            track.ref_box = accepted[0].box
        own = [blobs[p.blob_index] for p in accepted if not p.shared]
        if own and not any_shared:
            weights = np.array([b.area for b in own], dtype=np.float64)
            hist = sum(w * b.hist for w, b in zip(weights / weights.sum(), own, strict=True))
            track.hist = ((1.0 - cfg.hist_rate) * track.hist + cfg.hist_rate * hist).astype(
                np.float32
            )
        if not track.confirmed and track.hits >= cfg.init_frames:
            track.confirmed = True
        return rejected

    # ------------------------------------------------------------------ case 5
    def _segment(self, blob: Blob, js: list[int]) -> list[tuple[int, Box | None, int]]:
        """Split one blob among objects ``js`` by appearance (+ spatial prior).

        Returns (object index, segment box in full-frame px or None, segment pixel count).
        """
        bx, by, _, _ = blob.box
        ys, xs = np.nonzero(blob.mask)
        spec = HistogramSpec(*self._tracks[js[0]].hist.shape)
        h_idx, s_idx = hs_bin_index(blob.hsv[ys, xs], spec)
        px = xs + bx + 0.5
        py = ys + by + 0.5
        scores = np.empty((len(js), len(xs)), dtype=np.float64)
        for k, j in enumerate(js):
            t = self._tracks[j]
            lik = t.hist[h_idx, s_idx].astype(np.float64) + 1e-3
            if self.config.spatial_prior:
                x, y, w, h = t.predicted
                cx, cy = x + w / 2.0, y + h / 2.0
                d2 = ((px - cx) / max(w / 2.0, 1.0)) ** 2 + ((py - cy) / max(h / 2.0, 1.0)) ** 2
                lik = lik * np.exp(-0.5 * d2)
            scores[k] = lik
        owner = np.argmax(scores, axis=0)
        out: list[tuple[int, Box | None, int]] = []
        for k, j in enumerate(js):
            sel = owner == k
            n = int(sel.sum())
            if n == 0:
                out.append((j, None, 0))
                continue
            seg = np.zeros(blob.mask.shape, dtype=np.uint8)
            seg[ys[sel], xs[sel]] = 1
            box = _dominant_components_box(seg)
            out.append((j, (box[0] + bx, box[1] + by, box[2], box[3]), n))
        return out

    # ------------------------------------------------------------------ output
    def _kind(self, t: _Track) -> BlobKind:
        cfg = self.config
        if t.mobility() >= cfg.luggage_max_mobility:
            return "mobile"
        return "luggage" if t.age >= cfg.luggage_min_age else "unknown"

    def _report(self) -> list[BlobTrack]:
        out: list[BlobTrack] = []
        for t in self._tracks:
            if not t.confirmed or t.missed > 0:
                if not t.confirmed and t.event != "new" and t.missed == 0:
                    t.pending.append((self._frame, t.kf.box))
                continue
            kind = self._kind(t)
            traj = self.history.get(t.track_id)
            if traj is None:
                traj = self.history[t.track_id] = Trajectory(t.track_id)
                for f, b in t.pending:
                    traj.add(f, b)
                t.pending = []
            traj.add(self._frame, t.kf.box)
            traj.kind = kind
            out.append(
                BlobTrack(
                    track_id=t.track_id,
                    box=t.kf.box,
                    velocity=t.kf.velocity,
                    age=t.age,
                    hits=t.hits,
                    missed=t.missed,
                    event=t.event,
                    mobility=t.mobility(),
                    kind=kind,
                )
            )
        out.sort(key=lambda b: b.track_id)
        return out


def _dominant_components_box(seg: NDArray[np.uint8], keep_fraction: float = 0.1) -> Box:
    """Bounding box (crop px) of the connected components of ``seg`` whose area is at least
    ``keep_fraction`` × the largest one (drops stray pixels won by the wrong object)."""
    _, _, stats, _ = cv2.connectedComponentsWithStats(seg, connectivity=8)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = np.flatnonzero(areas >= keep_fraction * areas.max()) + 1
    boxes = stats[keep, :4].astype(np.float64)
    return union_box(boxes)
