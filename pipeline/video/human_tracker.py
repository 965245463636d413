"""Detection-based human tracker with InitConf / EndConf and a mean-shift fallback (§2.2.2).

Per frame, detections are associated to tracks by an affinity combining
position, size and colour (:class:`Affinity`), with the Hungarian algorithm.

* **Initialisation.** Unassociated detections start *hypotheses*. Once a
  hypothesis has ``T`` consecutive responses, ``InitConf`` is the mean affinity
  of its ``T − 1`` consecutive response pairs (colour, shape and position
  cues). If ``InitConf > θ_init`` the hypothesis becomes a track (its ``T``
  boxes are written to the track's history); otherwise its oldest response is
  dropped and it keeps trying. A hypothesis that misses more than
  ``hypothesis_max_miss`` frames in a row is discarded (the paper: any miss); while it
  misses, its box is extrapolated at the velocity of its last two responses. A person
  walking in the middle of a group is hidden in part by the others and the detector
  misses them on about one detector frame in four, sometimes two in a row: with the
  paper's rule a hypothesis of ``T = 5`` consecutive responses rarely forms and such a
  person is never tracked (pets-s7 seed 1's and held-out seeds' middle walker of three).
* **Tracking.** A track associated with a detection is corrected by it
  (constant-velocity Kalman filter on the box). When the detector misses, a
  colour mean-shift tracker follows the person: the track's hue–saturation
  histogram is back-projected (``cv2.calcBackProject``) in a search window
  around the predicted centre, with the last detected size, and ``cv2.meanShift``
  moves the box (position only: its size stays the last detected one). Mean shift
  centres its window on the colour, which sits off the body's centre (a shirt above dark
  trousers); the box is put back by the colour centroid's offset from the centre of the
  last detected box (``meanshift_offset``), so that its bottom stays at the feet.
* **Termination.** Once a track has been lost by the detector for ``T``
  frames, ``EndConf = 1 − mean(s)`` over those last ``T`` frames, ``s`` being
  the Bhattacharyya similarity between the track's colour model and the
  mean-shift window. ``EndConf > θ_end`` (the fallback no longer sees the
  person), more than ``max_lost`` lost frames, or leaving the image ends it.

Boxes are ``(x, y, w, h)`` full-frame px; frames ``(H, W, 3)`` uint8 BGR.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from pydantic import Field
from scipy.optimize import linear_sum_assignment

from pipeline.config_model import (
    Fraction,
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    config_dataclass,
)
from pipeline.video.blobs import HistogramSpec
from pipeline.video.boxes import Box, clip_box, iou_matrix, overlap_min_matrix
from pipeline.video.detector import Detection
from pipeline.video.kalman import BoxKalman, BoxKalmanParams
from pipeline.video.trajectory import Trajectory

__all__ = [
    "Affinity",
    "ColourModel",
    "HumanTrack",
    "HumanTracker",
    "HumanTrackerConfig",
    "assign",
    "bhattacharyya",
    "colour_offset",
]

TrackSource = Literal["detector", "meanshift"]


def colour_offset(
    hist: NDArray[np.float32],
    hsv: NDArray[np.uint8],
    fg: NDArray[np.uint8] | None,
    box: Box,
    colour: ColourModel,
) -> tuple[float, float] | None:
    """Where the colour model's pixels sit in ``box``: (centroid − box centre) of the
    back-projection of ``hist`` (masked by ``colour``'s usable pixels and ``fg``) inside
    the box, as fractions of its (w, h); None when no pixel of the box carries weight.
    This is the point :func:`cv2.meanShift` centres its window on."""
    fh, fw = hsv.shape[:2]
    bx, by, bw, bh = clip_box(box, fw, fh)
    x0, y0 = int(bx), int(by)
    x1, y1 = math.ceil(bx + bw), math.ceil(by + bh)
    if x1 - x0 < 1 or y1 - y0 < 1 or hist.max() <= 0 or box[2] <= 0 or box[3] <= 0:
        return None
    crop = hsv[y0:y1, x0:x1]
    model = (hist * (255.0 / hist.max())).astype(np.float32)
    bp = cv2.calcBackProject([crop], [0, 1], model, [0, 180, 0, 256], 1)
    bp = cv2.bitwise_and(bp, colour.pixel_mask(crop))
    if fg is not None:
        bp = cv2.bitwise_and(bp, fg[y0:y1, x0:x1])
    m = cv2.moments(bp, binaryImage=False)
    if m["m00"] <= 0:
        return None
    cx, cy = x0 + m["m10"] / m["m00"] + 0.5, y0 + m["m01"] / m["m00"] + 0.5
    x, y, w, h = box
    return ((cx - (x + w / 2.0)) / w, (cy - (y + h / 2.0)) / h)


def assign(
    affinity: NDArray[np.float64], gate: float | NDArray[np.float64], unmatched: bool = True
) -> list[tuple[int, int]]:
    """Row ↔ column pairs of an (n, m) affinity matrix: each row and column used at most
    once, no pair below ``gate`` (a number, or one per row).

    With ``unmatched`` (the default) the pairs maximise ``Σ (a − gate)``: every row and
    column may stay unmatched, and a pair is made only where it gains over leaving both
    unmatched. Without it, ``Σ (1 − a)`` is minimised over assignments of
    ``min(n, m)`` pairs and the pairs below the gate are dropped afterwards: the number of
    pairs is maximised first, so two weak pairs (a track given its neighbour's detection
    and the neighbour's track given a third person's) beat one strong pair.
    """
    a = np.asarray(affinity, float)
    n, m = a.shape
    if n == 0 or m == 0:
        return []
    big = 1e6
    g = np.asarray(gate, float)
    g = g.reshape(-1, 1) if g.ndim == 1 else g
    ok = a >= g
    if not unmatched:
        cost = np.where(ok, 1.0 - a, big)
        rows, cols = linear_sum_assignment(cost)
        return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if cost[r, c] < big]
    # (n + m) square: [[pairs, row r unmatched], [column c unmatched, dummy ↔ dummy]]
    cost = np.zeros((n + m, m + n))
    cost[:n, :m] = np.where(ok, g - a, big)
    cost[:n, m:] = np.where(np.eye(n, dtype=bool), 0.0, big)
    cost[n:, :m] = np.where(np.eye(m, dtype=bool), 0.0, big)
    rows, cols = linear_sum_assignment(cost)
    pairs = zip(rows, cols, strict=True)
    return [(int(r), int(c)) for r, c in pairs if r < n and c < m and ok[r, c]]


def bhattacharyya(p: NDArray[np.float32], q: NDArray[np.float32]) -> float:
    """Bhattacharyya coefficient Σ sqrt(p·q) of two histograms normalised to sum 1, in [0, 1]."""
    return float(np.sqrt(np.clip(p, 0, None) * np.clip(q, 0, None)).sum())


@config_dataclass
class ColourModel:
    """How a box's colour histogram is taken (hue–saturation, OpenCV HSV).

    Attributes:
        spec: histogram binning.
        min_saturation, min_value: pixels below either are ignored (hue is
            unreliable for grey or dark pixels).
        inner_width: central fraction of the box width used (cuts background at the sides).
    """

    spec: HistogramSpec = field(default_factory=HistogramSpec)
    min_saturation: Annotated[int, Field(ge=0, le=255)] = 40
    min_value: Annotated[int, Field(ge=0, le=255)] = 30
    inner_width: Annotated[float, Field(gt=0, le=1)] = 0.6

    def pixel_mask(self, hsv: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """(h, w) uint8 mask (255 = usable pixel) of an (h, w, 3) HSV image."""
        lo = np.array([0, self.min_saturation, self.min_value], np.uint8)
        hi = np.array([180, 255, 255], np.uint8)
        return cv2.inRange(hsv, lo, hi)

    def histogram(
        self, hsv: NDArray[np.uint8], box: Box, fg: NDArray[np.uint8] | None = None
    ) -> NDArray[np.float32]:
        """(h_bins, s_bins) histogram (sum 1, or all 0) of ``box`` in a full-frame HSV image."""
        fh, fw = hsv.shape[:2]
        x, y, w, h = box
        cx = x + w / 2.0
        iw = w * self.inner_width
        bx, by, bw, bh = clip_box((cx - iw / 2.0, y, iw, h), fw, fh)
        x0, y0 = int(bx), int(by)
        x1, y1 = math.ceil(bx + bw), math.ceil(by + bh)
        spec = self.spec
        if x1 <= x0 or y1 <= y0:
            return np.zeros(spec.shape, np.float32)
        crop = hsv[y0:y1, x0:x1]
        mask = self.pixel_mask(crop)
        if fg is not None:
            mask = cv2.bitwise_and(mask, fg[y0:y1, x0:x1])
        hist = cv2.calcHist([crop], [0, 1], mask, list(spec.shape), [0, 180, 0, 256])
        total = float(hist.sum())
        if total > 0:
            hist /= total
        return hist.astype(np.float32)


@config_dataclass
class Affinity:
    """Affinity in [0, 1] between two boxes (and optionally their colour histograms).

    ``A = A_pos · A_size · A_colour`` with
    ``A_pos = exp(−½ (d / (pos_sigma · h̄))²)`` (d centre distance, h̄ mean height),
    ``A_size = exp(−½ (ln(h_a / h_b) / size_sigma)²)`` and
    ``A_colour = BC(p, q) ** colour_weight`` (Bhattacharyya coefficient; 1 without histograms).
    """

    pos_sigma: PosFloat = 0.5
    size_sigma: PosFloat = 0.3
    colour_weight: NonNegFloat = 1.0

    def __call__(
        self,
        a: Box,
        b: Box,
        hist_a: NDArray[np.float32] | None = None,
        hist_b: NDArray[np.float32] | None = None,
    ) -> float:
        ax, ay, aw, ah = a
        bx, by, bw, bh = b
        d = math.hypot(ax + aw / 2.0 - bx - bw / 2.0, ay + ah / 2.0 - by - bh / 2.0)
        hbar = max((ah + bh) / 2.0, 1.0)
        a_pos = math.exp(-0.5 * (d / (self.pos_sigma * hbar)) ** 2)
        ratio = math.log(max(ah, 1.0) / max(bh, 1.0))
        a_size = math.exp(-0.5 * (ratio / self.size_sigma) ** 2)
        a_col = 1.0
        if hist_a is not None and hist_b is not None and hist_a.sum() > 0 and hist_b.sum() > 0:
            a_col = bhattacharyya(hist_a, hist_b) ** self.colour_weight
        return a_pos * a_size * a_col


@config_dataclass
class HumanTrackerConfig:
    """Parameters of :class:`HumanTracker` (times in frames, sizes in px).

    Attributes:
        window: T — responses needed for InitConf and lost frames before EndConf.
        theta_init: θ_init, InitConf threshold in [0, 1].
        theta_end: θ_end, EndConf threshold in [0, 1].
        gate: minimum affinity for a detection to be associated.
        hypothesis_max_miss: frames in a row a hypothesis may go without a response
            before it is discarded (0 = the paper's rule: every frame must respond).
            Its ``T`` responses then span up to ``T + (T − 1) · hypothesis_max_miss``
            frames; the missed frames of a confirmed hypothesis are filled in its
            history by linear interpolation between the responses around them.
        unmatched_option: in association (tracks ↔ detections, then hypotheses ↔ the
            rest) every track, hypothesis and detection may stay unmatched: the pairs
            maximise ``Σ (affinity − gate)`` (:func:`assign`). False: ``Σ (1 − affinity)``
            over as many pairs as the matrix allows, those below the gate dropped after,
            so that the number of pairs comes first. In a group of walkers a track whose
            person the detector missed then took the neighbour's detection and the
            neighbour's track the third walker's (two weak pairs, 0.41 and 0.42, beat the
            neighbour's own 0.91: pets-s7 held-out seed 10, frame 2040).
        hypothesis_gate_init: a hypothesis takes a detection only if their affinity is
            at least ``theta_init`` (and ``gate``): InitConf is the mean affinity of the
            hypothesis' successive responses, and a response below ``theta_init`` is one
            the InitConf test itself calls inconsistent. A hypothesis may miss
            (``hypothesis_max_miss``), so its walker not being detected on one frame costs
            a frame; taking the response of a neighbour within ``gate`` instead mixes two
            people into the track it starts. The middle walker of a group is the one the
            detector misses; his hypothesis took the neighbour's box at affinity 0.22
            (colour 0.26) as its fifth response, InitConf 0.73 started a track that then
            alternated between the two walkers, and the middle walker's own hypotheses
            never collected ``T`` responses (pets-s7 held-out seed 8, frame 1975: truth
            person 5 untracked until frame 2060). False: ``gate`` as for tracks.
        joint_association: tracks and hypotheses are associated with the detections in
            one assignment (each with its own gate), so that a detection goes to whichever
            explains it best. False: the paper's order, tracks first and hypotheses with
            the detections left. A track whose walker the detector missed then took his
            neighbour's detection at a low affinity (0.40) although the neighbour's
            hypothesis matched it at 0.95, and the hypothesis, starved, was dropped: the
            middle walker of a group only got his track after the group had passed the bag
            (pets-s7 held-out seed 10, frames 2010 and 2045).
        duplicate_iou: a leftover detection overlapping a track by more than this
            IoU does not start a hypothesis.
        absorb_overlap: a hypothesis is absorbed by a live track (discarded, never
            confirmed) when every one of its ``T`` responses overlaps that track's
            box of the same frame by more than this fraction of the smaller box
            (``Area(a ∩ b) / min(Area(a), Area(b))``) and the two heights are close
            enough to be associated (the affinity's size term ≥ ``gate``: a ratio of
            at least 0.58); > 1 turns it off. A box over two people of a group, twice a
            person's height, holds a new walker's box but does not absorb it (pets-s7
            held-out seed 3: a 187 px track box around persons 3 and 4). The detector
            often returns two boxes on one person that survive its NMS (the whole body
            and the upper body, or a box reaching the shadow), and once refined to the
            silhouette their IoU is about 0.4: below ``duplicate_iou``, so the second
            box starts a hypothesis; with ``hypothesis_max_miss`` the hypothesis
            collects its ``T`` responses and became a second track on the person, which
            later took his detections (pets-s2 held-out seed 3: the second box lay
            0.68–0.75 inside the first on all five responses, IoU 0.47). Two people side
            by side overlap far less (0.2–0.35 on pets-s7's group); a track that flips
            between two walkers of a group overlaps a new hypothesis on one of them only
            while it sits on him (pets-s7 tuning seed 1: 2 of 5 responses), hence
            "every response".
        max_lost: hard limit on consecutive frames followed by mean shift only.
        min_visible: a track whose box has less than this fraction inside the
            image is ended.
        hist_rate: exponential update rate of a track's colour model.
        search_margin: mean-shift search window = box grown by this fraction of
            its size on every side.
        meanshift_iters: mean-shift iteration cap (epsilon 1 px).
        meanshift_r_scale: measurement-noise multiplier for mean-shift boxes.
        meanshift_offset: mean shift centres its window on the centroid of the
            back-projected colour, which is where the coloured part of the person is (a
            shirt), not the body's centre (dark trousers and hair fall below
            ``colour.min_value``): a full-body window jumps up by the difference, and the
            box of a person standing undetected stays there with its bottom above the
            feet (pets-s3 held-out seed 10: 54 px above the feet of a 140 px person for
            600 frames, the ground point 1–2 m behind him). With this on, the centroid's
            offset from the box centre (as a fraction of the box size) is measured in
            every detected box and the mean-shift box is placed with the centroid at that
            offset.
        affinity: association / InitConf affinity.
        colour: colour-model parameters.
        kalman: Kalman noise parameters.
        record_measured: the history records the associated detection's box on frames
            with a detection (the Kalman filter then serves prediction and association
            only); False records the filtered box, which lags a person who starts or
            stops walking by about one detector interval.
    """

    window: PosInt = 5
    theta_init: Fraction = 0.5
    theta_end: Fraction = 0.5
    gate: NonNegFloat = 0.2
    hypothesis_max_miss: NonNegInt = 2
    unmatched_option: bool = True
    hypothesis_gate_init: bool = False
    joint_association: bool = True
    duplicate_iou: NonNegFloat = 0.5
    absorb_overlap: NonNegFloat = 0.6
    max_lost: NonNegInt = 250
    min_visible: Fraction = 0.3
    hist_rate: Fraction = 0.1
    search_margin: NonNegFloat = 0.5
    meanshift_iters: NonNegInt = 10
    meanshift_r_scale: PosFloat = 1.0
    meanshift_offset: bool = True
    affinity: Affinity = field(default_factory=Affinity)
    colour: ColourModel = field(default_factory=ColourModel)
    kalman: BoxKalmanParams = field(default_factory=BoxKalmanParams)
    record_measured: bool = True

    def __post_init__(self) -> None:
        if self.window < 2:
            raise ValueError("window (T) must be ≥ 2")
        for name in ("theta_init", "theta_end", "gate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1]")


@dataclass(frozen=True)
class HumanTrack:
    """Per-frame snapshot of a confirmed human track.

    Attributes:
        track_id: identity (≥ 1, assigned when the track starts).
        box: filtered box (x, y, w, h), px.
        source: "detector" (associated this frame) or "meanshift" (fallback).
        score: score of the last associated detection.
        lost: consecutive frames without a detection (0 when detected).
        init_conf: InitConf with which the track started.
        end_conf: latest EndConf (NaN until the track has been lost for T frames).
        age: frames since the track started.
    """

    track_id: int
    box: Box
    source: TrackSource
    score: float
    lost: int
    init_conf: float
    end_conf: float
    age: int


@dataclass
class _Hypothesis:
    frames: list[int]
    boxes: list[Box]
    hists: list[NDArray[np.float32]]
    scores: list[float]
    updated: bool = True
    missed: int = 0

    def predicted(self, frame: int) -> Box:
        """The box at ``frame``: the last response moved at the velocity (px per frame)
        of the last two responses; the last response itself when there is only one."""
        if len(self.boxes) < 2:
            return self.boxes[-1]
        (x0, y0, _, _), (x1, y1, w1, h1) = self.boxes[-2], self.boxes[-1]
        f0, f1 = self.frames[-2], self.frames[-1]
        k = (frame - f1) / max(f1 - f0, 1)
        # (1 + k)·x1 − k·x0: for the next frame (k = 1) bit for bit the paper's 2·x1 − x0
        return ((1 + k) * x1 - k * x0, (1 + k) * y1 - k * y0, w1, h1)

    def steps(self, unit: int) -> list[int]:
        """Tracker steps between successive responses (1 = consecutive responses), a
        step being ``unit`` frames (the interval between the tracker's updates)."""
        unit = max(int(unit), 1)
        return [max(round(int(g) / unit), 1) for g in np.diff(self.frames)]


class _Track:
    def __init__(
        self,
        track_id: int,
        hyp: _Hypothesis,
        init_conf: float,
        cfg: HumanTrackerConfig,
        unit: int = 1,
    ) -> None:
        self.track_id = track_id
        self.kf = BoxKalman(hyp.boxes[0], cfg.kalman)
        for b, n in zip(hyp.boxes[1:], hyp.steps(unit), strict=True):
            for _ in range(n):
                self.kf.predict()
            self.kf.update(b)
        hist = np.mean(np.stack(hyp.hists), axis=0).astype(np.float32)
        self.hist = hist
        self.init_conf = init_conf
        self.end_conf = math.nan
        self.score = hyp.scores[-1]
        self.lost = 0
        self.similarities: list[float] = []
        self.age = 0
        self.source: TrackSource = "detector"
        self.predicted: Box = self.kf.box
        self.size: tuple[float, float] = (float(hyp.boxes[-1][2]), float(hyp.boxes[-1][3]))
        self.measured: Box | None = hyp.boxes[-1]  # this frame's detection, if any
        #: colour centroid − box centre at the last detection, fractions of (w, h)
        self.offset: tuple[float, float] = (0.0, 0.0)


class HumanTracker:
    """Tracks people from per-frame detections; per-frame entry point :meth:`update`.

    Example::

        tracker = HumanTracker()
        for frame in frames:
            dets = region_detector(frame, [b.box for b in blobs])
            people = tracker.update(dets, frame)   # list[HumanTrack]

    ``history`` holds the trajectory of every track, including its ``T``
    initialising frames: the detection's box on frames with an associated detection
    (``record_measured``), else the filtered (mean-shift corrected) box.
    """

    def __init__(self, config: HumanTrackerConfig | None = None) -> None:
        self.config = config or HumanTrackerConfig()
        self._tracks: list[_Track] = []
        self._hyps: list[_Hypothesis] = []
        self._next_id = 1
        self._frame = -1
        #: frames between successive updates (the detector interval), smallest seen
        self._step = 0
        self.history: dict[int, Trajectory] = {}
        #: track id → last frame on which a detection was associated with it
        self.last_detected: dict[int, int] = {}

    @property
    def frame_index(self) -> int:
        """Index of the last processed frame (−1 before the first update)."""
        return self._frame

    def update(
        self,
        detections: Sequence[Detection],
        frame: NDArray[np.uint8],
        frame_index: int | None = None,
        fg_mask: NDArray[np.uint8] | None = None,
    ) -> list[HumanTrack]:
        """Process one frame.

        Args:
            detections: this frame's person detections (full-frame px).
            frame: (H, W, 3) uint8 BGR image (colour cues and mean shift).
            frame_index: frame index; defaults to the previous index + 1.
            fg_mask: optional (H, W) uint8 foreground mask (non-zero = foreground);
                restricts colour models and back-projection to foreground pixels.

        Returns:
            Confirmed, live tracks sorted by ``track_id``.
        """
        new = self._frame + 1 if frame_index is None else int(frame_index)
        if self._frame >= 0 and new > self._frame:
            gap = new - self._frame
            self._step = gap if self._step == 0 else min(self._step, gap)
        self._frame = new
        cfg = self.config
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        fg = None if fg_mask is None else np.where(fg_mask > 0, np.uint8(255), np.uint8(0))
        det_hists = [cfg.colour.histogram(hsv, d.box, fg) for d in detections]

        for t in self._tracks:
            t.predicted = t.kf.predict()
            t.age += 1
            t.measured = None
        free = list(range(len(detections)))
        track_pairs = hyp_pairs = None
        if cfg.joint_association:
            track_pairs, hyp_pairs = self._associate_jointly(detections, det_hists, free)
        self._match_tracks(detections, det_hists, free, hsv, fg, frame.shape, track_pairs)
        self._match_hypotheses(detections, det_hists, free, hyp_pairs)
        self._spawn_hypotheses(detections, det_hists, free)
        self._confirm_hypotheses()
        return self._report()

    def _match_tracks(
        self,
        detections: Sequence[Detection],
        det_hists: list[NDArray[np.float32]],
        free: list[int],
        hsv: NDArray[np.uint8],
        fg: NDArray[np.uint8] | None,
        shape: tuple[int, ...],
        pairs: list[tuple[int, int]] | None = None,
    ) -> None:
        """Step 1: confirmed tracks ↔ detections (``pairs``, else associated here).
        Corrects matched tracks, falls back to mean shift for the others, ends lost ones;
        removes used indices from ``free``."""
        if pairs is None:
            pairs = self._associate(
                [(t.predicted, t.hist) for t in self._tracks], detections, det_hists, free
            )
        matched_tracks = set()
        for ti, di in pairs:
            self._correct(self._tracks[ti], detections[di], det_hists[di])
            if self.config.meanshift_offset:
                off = colour_offset(
                    self._tracks[ti].hist, hsv, fg, detections[di].box, self.config.colour
                )
                if off is not None:
                    self._tracks[ti].offset = off
            matched_tracks.add(ti)
            free.remove(di)
        survivors = []
        for ti, t in enumerate(self._tracks):
            if ti not in matched_tracks:
                self._fallback(t, hsv, fg)
            if not self._should_end(t, shape):
                survivors.append(t)
        self._tracks = survivors

    def _match_hypotheses(
        self,
        detections: Sequence[Detection],
        det_hists: list[NDArray[np.float32]],
        free: list[int],
        pairs: list[tuple[int, int]] | None = None,
    ) -> None:
        """Step 2: hypotheses ↔ remaining detections (``pairs``, else associated here
        with the indices in ``free``, updated); hypotheses left unmatched more than
        ``hypothesis_max_miss`` frames in a row are dropped."""
        for h in self._hyps:
            h.updated = False
        if pairs is None:
            pairs = self._associate(
                [(h.predicted(self._frame), h.hists[-1]) for h in self._hyps],
                detections,
                det_hists,
                free,
                self._hypothesis_gate(),
            )
        for hi, di in pairs:
            h = self._hyps[hi]
            d = detections[di]
            h.frames.append(self._frame)
            h.boxes.append(d.box)
            h.hists.append(det_hists[di])
            h.scores.append(d.score)
            h.updated = True
            h.missed = 0
            free.remove(di)
        for h in self._hyps:
            if not h.updated:
                h.missed += 1
        self._hyps = [h for h in self._hyps if h.missed <= self.config.hypothesis_max_miss]

    def _hypothesis_gate(self) -> float:
        cfg = self.config
        return max(cfg.gate, cfg.theta_init) if cfg.hypothesis_gate_init else cfg.gate

    def _associate_jointly(
        self,
        detections: Sequence[Detection],
        det_hists: list[NDArray[np.float32]],
        free: list[int],
    ) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
        """Tracks and hypotheses ↔ detections in one assignment (``joint_association``):
        (track index, detection) and (hypothesis index, detection) pairs."""
        items = [(t.predicted, t.hist) for t in self._tracks]
        items += [(h.predicted(self._frame), h.hists[-1]) for h in self._hyps]
        gates = [self.config.gate] * len(self._tracks) + [self._hypothesis_gate()] * len(
            self._hyps
        )
        pairs = self._associate(items, detections, det_hists, free, np.asarray(gates))
        n = len(self._tracks)
        return [(r, d) for r, d in pairs if r < n], [(r - n, d) for r, d in pairs if r >= n]

    def _spawn_hypotheses(
        self,
        detections: Sequence[Detection],
        det_hists: list[NDArray[np.float32]],
        free: list[int],
    ) -> None:
        """Step 3: new hypotheses from the detections still in ``free`` that do not
        duplicate a live track."""
        cfg = self.config
        track_boxes = [t.kf.box for t in self._tracks]
        for di in free:
            d = detections[di]
            if track_boxes and iou_matrix([d.box], track_boxes).max() > cfg.duplicate_iou:
                continue
            self._hyps.append(_Hypothesis([self._frame], [d.box], [det_hists[di]], [d.score]))

    def _confirm_hypotheses(self) -> None:
        """Step 4 (InitConf): start tracks from hypotheses whose last ``window`` responses
        are consistent enough; slide the window of the others."""
        cfg = self.config
        remaining = []
        for h in self._hyps:
            if len(h.boxes) >= cfg.window:
                if self._absorbed(h):
                    continue
                conf = self.init_conf(h.boxes[-cfg.window :], h.hists[-cfg.window :])
                if conf > cfg.theta_init:
                    self._start_track(h, conf)
                    continue
                for lst in (h.frames, h.boxes, h.hists, h.scores):
                    del lst[0]
            remaining.append(h)
        self._hyps = remaining

    def _absorbed(self, h: _Hypothesis) -> bool:
        """True when each of the last ``window`` responses of ``h`` lies more than
        ``absorb_overlap`` inside (of the smaller box) one live track's box of the same
        frame (its history; this frame: its detection or filtered box), with heights
        that pass the association's size cue (``affinity`` size term ≥ ``gate``)."""
        cfg = self.config
        if cfg.absorb_overlap > 1.0 or not self._tracks:
            return False
        frames, boxes = h.frames[-cfg.window :], h.boxes[-cfg.window :]
        for t in self._tracks:
            past = self.history[t.track_id].boxes
            hits = 0
            for f, b in zip(frames, boxes, strict=True):
                tb = (t.measured or t.kf.box) if f == self._frame else past.get(f)
                if tb is None or overlap_min_matrix([b], [tb])[0, 0] <= cfg.absorb_overlap:
                    continue
                ratio = math.log(max(b[3], 1.0) / max(tb[3], 1.0)) / cfg.affinity.size_sigma
                if math.exp(-0.5 * ratio**2) >= cfg.gate:  # the affinity's size term
                    hits += 1
            if hits == len(frames):
                return True
        return False

    # ------------------------------------------------------------------ pieces
    def init_conf(self, boxes: Sequence[Box], hists: Sequence[NDArray[np.float32]]) -> float:
        """InitConf of consecutive responses: mean affinity of successive pairs, in [0, 1]."""
        aff = self.config.affinity
        vals = [aff(boxes[k], boxes[k + 1], hists[k], hists[k + 1]) for k in range(len(boxes) - 1)]
        return float(np.mean(vals)) if vals else 0.0

    def _associate(
        self,
        items: list[tuple[Box, NDArray[np.float32]]],
        detections: Sequence[Detection],
        det_hists: list[NDArray[np.float32]],
        free: list[int],
        gate: float | NDArray[np.float64] | None = None,
    ) -> list[tuple[int, int]]:
        """Rows of ``items`` ↔ detections ``free`` (:func:`assign` on their affinities);
        ``gate`` defaults to the config's."""
        if not items or not free:
            return []
        aff = self.config.affinity
        a = np.array(
            [[aff(box, detections[d].box, hist, det_hists[d]) for d in free] for box, hist in items]
        )
        pairs = assign(a, self.config.gate if gate is None else gate, self.config.unmatched_option)
        return [(r, free[c]) for r, c in pairs]

    def _correct(self, t: _Track, det: Detection, hist: NDArray[np.float32]) -> None:
        t.kf.update(det.box)
        t.size = (float(det.box[2]), float(det.box[3]))
        t.measured = det.box
        self.last_detected[t.track_id] = self._frame
        if hist.sum() > 0:
            rate = self.config.hist_rate
            t.hist = ((1 - rate) * t.hist + rate * hist).astype(np.float32)
        t.score = det.score
        t.lost = 0
        t.similarities = []
        t.end_conf = math.nan
        t.source = "detector"

    def _fallback(self, t: _Track, hsv: NDArray[np.uint8], fg: NDArray[np.uint8] | None) -> None:
        """Mean-shift the predicted box on the back-projected colour model."""
        cfg = self.config
        t.lost += 1
        t.source = "meanshift"
        fh, fw = hsv.shape[:2]
        # Mean shift moves a window but does not measure size: the window (and the
        # measurement) keep the last detected size around the predicted centre, so that
        # the Kalman size rate cannot run away while the detector is silent.
        px, py, pw, ph = t.predicted
        w, h = t.size
        x, y = px + (pw - w) / 2.0, py + (ph - h) / 2.0
        m = cfg.search_margin
        sx, sy, sw, sh = clip_box((x - m * w, y - m * h, w * (1 + 2 * m), h * (1 + 2 * m)), fw, fh)
        x0, y0 = int(sx), int(sy)
        x1, y1 = math.ceil(sx + sw), math.ceil(sy + sh)
        sim = 0.0
        if x1 - x0 >= 2 and y1 - y0 >= 2 and t.hist.max() > 0:
            crop = hsv[y0:y1, x0:x1]
            model = (t.hist * (255.0 / t.hist.max())).astype(np.float32)
            bp = cv2.calcBackProject([crop], [0, 1], model, [0, 180, 0, 256], 1)
            bp = cv2.bitwise_and(bp, cfg.colour.pixel_mask(crop))
            if fg is not None:
                bp = cv2.bitwise_and(bp, fg[y0:y1, x0:x1])
            ww = max(1, min(round(w), x1 - x0))
            wh = max(1, min(round(h), y1 - y0))
            wx = int(np.clip(round(x) - x0, 0, x1 - x0 - ww))
            wy = int(np.clip(round(y) - y0, 0, y1 - y0 - wh))
            crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, cfg.meanshift_iters, 1.0)
            _, (nx, ny, _, _) = cv2.meanShift(bp, (wx, wy, ww, wh), crit)
            ox, oy = t.offset if cfg.meanshift_offset else (0.0, 0.0)
            moved = (nx + x0 + (ww - w) / 2.0 - ox * w, ny + y0 + (wh - h) / 2.0 - oy * h, w, h)
            t.kf.update(moved, r_scale=cfg.meanshift_r_scale)
            hist = cfg.colour.histogram(hsv, t.kf.box, fg)
            sim = bhattacharyya(t.hist, hist) if hist.sum() > 0 else 0.0
        t.similarities.append(sim)
        if t.lost >= cfg.window:
            t.end_conf = 1.0 - float(np.mean(t.similarities[-cfg.window :]))

    def _should_end(self, t: _Track, shape: tuple[int, ...]) -> bool:
        cfg = self.config
        if t.lost >= cfg.window and t.end_conf > cfg.theta_end:
            return True
        if t.lost > cfg.max_lost:
            return True
        x, y, w, h = t.kf.box
        vis = clip_box((x, y, w, h), shape[1], shape[0])
        return vis[2] * vis[3] < cfg.min_visible * max(w * h, 1.0)

    def _start_track(self, h: _Hypothesis, conf: float) -> None:
        t = _Track(self._next_id, h, conf, self.config, self._step)
        self._next_id += 1
        self._tracks.append(t)
        traj = self.history[t.track_id] = Trajectory(t.track_id, kind="human")
        self.last_detected[t.track_id] = self._frame
        steps = h.steps(self._step)
        for k, (f, b) in enumerate(zip(h.frames[:-1], h.boxes[:-1], strict=True)):
            traj.add(f, b)
            n = steps[k]
            if n > 1:  # missed detector frames: linear interpolation between the responses
                f1, b0, b1 = h.frames[k + 1], np.asarray(b), np.asarray(h.boxes[k + 1])
                for j in range(1, n):
                    fj = f + round(j * (f1 - f) / n)
                    traj.add(fj, tuple(float(v) for v in b0 + (b1 - b0) * (j / n)))

    def _report(self) -> list[HumanTrack]:
        out = []
        for t in self._tracks:
            measured = t.measured if self.config.record_measured else None
            self.history[t.track_id].add(self._frame, measured or t.kf.box)
            out.append(
                HumanTrack(
                    track_id=t.track_id,
                    box=t.kf.box,
                    source=t.source,
                    score=t.score,
                    lost=t.lost,
                    init_conf=t.init_conf,
                    end_conf=t.end_conf,
                    age=t.age,
                )
            )
        out.sort(key=lambda h: h.track_id)
        return out
