"""The video pipeline end to end on one dataset directory (left-luggage paper §2–3).

:func:`run_video` reads only the dataset directory — ``manifest.json``, each
camera's ``calibration.json`` and ``frames/NNNNNN.jpg`` — never the truth, so it
would run unchanged on real recordings in the same layout. Per camera:

1. **background** (:class:`~pipeline.video.background.MedianBackground`) learned from
   ``background.max_samples`` frames evenly spread over the first ``n_background``
   frames (paper: 500; capped at the number of frames), then frozen and applied to
   every frame from frame 0 (offline, so the training frames are tracked too);
   foreground with cast shadows removed;
2. **blobs** (connected components, ``min_blob_area`` px at full resolution);
3. **blob tracker** (Kalman, Eq. 1 cases 1–5, luggage by mobility) on every frame;
4. **human detector** (multi-view HOG on upscaled crops around blobs) on every
   ``detect_every``-th frame, its boxes snapped to the silhouette's top and bottom
   in the foreground mask, and the **human tracker** (InitConf / EndConf /
   mean shift) on those frames; its boxes are linearly interpolated in between.
   All frame counts in :class:`~pipeline.video.human_tracker.HumanTrackerConfig`
   therefore count *detector* frames;
5. **snapping** of human boxes to single-person blob boxes, human tracks cut where
   they jump from one blob track to another (an identity switch) and joined where one
   person-sized blob track links two that never coexist, then
   **combination** of both trackers (human tracks supersede overlapping blob tracks),
   then a **plausibility** filter: human boxes too small or too large for a person
   standing at their ground point, or lying inside another human box, are dropped,
   and human fragments that continue one another on the ground are joined;
6. **ground plane**: bottom-centre of every box through the camera model onto
   z = 0, per-track median filter (``smoothing_frames``); tracks shorter than
   ``min_track_frames`` are dropped.

Then the event layer (:func:`pipeline.events.run.run_events`) runs on the ground
tracks of ``ground_camera``. Files written into the run directory::

    RUNDIR/<cam>/tracks.txt        MOTChallenge boxes (1-based frames) of the combined tracks
    RUNDIR/tracks_ground.parquet   frame, t, id, type (human|luggage), x, y (m, world frame)
    RUNDIR/events.json, events_no_context.json, posteriors.parquet
    RUNDIR/timing.json             per-stage wall time (s and ms per frame), frames/s
    RUNDIR/run.json                dataset path, config, versions, frame gaps

A missing or undecodable frame is a gap: it is skipped (the trackers coast over
it), listed in ``run.json`` and counted; a camera with no usable frame is an error.
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import cv2
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import Field

from contracts import io as contracts_io
from contracts import paths, progress, schemas
from contracts.errors import VigilError
from pipeline.config_model import NonNegFloat, NonNegInt, PosFloat, PosInt, config_dataclass
from pipeline.events.left_luggage import LeftLuggageConfig
from pipeline.events.run import run_events
from pipeline.events.tracks import GroundTracks
from pipeline.video.background import BackgroundConfig, MedianBackground
from pipeline.video.blob_tracker import BlobTracker, BlobTrackerConfig
from pipeline.video.blobs import BlobExtractor
from pipeline.video.box_refine import RefineConfig, refine_to_foreground
from pipeline.video.combine import (
    CombineConfig,
    CombinedTracks,
    combine_trajectories,
    join_through_blobs,
    split_identity_switches,
)
from pipeline.video.detector import HogPeopleDetector, MultiViewDetector, RegionDetector
from pipeline.video.frames import FrameSource
from pipeline.video.fusion import FusionConfig, fuse_ground_tracks
from pipeline.video.ground_plane import GroundPlaneMapper, away_offsets, smooth_track
from pipeline.video.hidden_feet import HiddenFeetConfig, person_ground_points
from pipeline.video.human_tracker import HumanTracker, HumanTrackerConfig
from pipeline.video.mot_io import rows_from_frames, write_mot
from pipeline.video.parts import PartsConfig, merge_stacked_parts
from pipeline.video.plausibility import (
    LuggageConfig,
    PlausibilityConfig,
    StitchConfig,
    classify_luggage,
    expected_person_heights,
    filter_implausible,
    join_hole_fragments,
    merge_duplicates,
    stitch_tracks,
)
from pipeline.video.snap import SnapConfig, snap_to_blobs
from pipeline.video.trajectory import Trajectory

__all__ = [
    "CameraRun",
    "CameraTracker",
    "DetectorConfig",
    "StageTimer",
    "VideoPipelineConfig",
    "background_sample_frames",
    "camera_sensors",
    "cut_tail",
    "fit_background",
    "ground_mapper",
    "ground_tracks_from_combined",
    "interpolate_trajectory",
    "run_video",
    "tracked_cameras",
    "write_ground_tracks",
    "write_run",
]


@config_dataclass
class DetectorConfig:
    """Region HOG detector settings (see :class:`~pipeline.video.detector.RegionDetector`).

    Attributes:
        hit_threshold: HOG SVM margin threshold.
        win_stride: HOG scan stride, px (of the upscaled crop).
        scale: HOG pyramid step.
        use_flip: also scan the mirrored crop (the paper's flipped profile view).
        target_height: crops are upscaled so the blob is about this tall, px.
        max_scale: upscaling cap.
        margin: crop margin as a fraction of the blob size.
        min_region_height: blobs lower than this (px) are not scanned.
    """

    hit_threshold: float = 0.0
    win_stride: tuple[PosInt, PosInt] = (8, 8)
    scale: Annotated[float, Field(gt=1)] = 1.05
    use_flip: bool = True
    target_height: PosFloat = 140.0
    max_scale: PosFloat = 4.0
    margin: NonNegFloat = 0.25
    min_region_height: NonNegFloat = 24.0

    def build(self) -> RegionDetector:
        base = HogPeopleDetector(
            hit_threshold=self.hit_threshold, win_stride=self.win_stride, scale=self.scale
        )
        return RegionDetector(
            MultiViewDetector(base, use_flip=self.use_flip),
            target_height=self.target_height,
            margin=self.margin,
            max_scale=self.max_scale,
            min_region_height=self.min_region_height,
        )


@config_dataclass
class VideoPipelineConfig:
    """All parameters of the video pipeline (frames are video frames, px full-frame pixels).

    Attributes:
        n_background: frames at the start the background is learned from (paper: 500;
            capped at the number of frames available).
        background: background model (``n_train`` is set from ``n_background``;
            ``max_samples`` frames are actually read). The shadow test is stricter than
            :class:`BackgroundConfig`'s own defaults (brightness ratio ≥ 0.5,
            chromaticity distortion ≤ 0.03): the simulated shadows only scale the floor
            by ≥ 0.55, and grey clothes were otherwise taken for shadow (tuned on
            pets-s7 seed 1: ground MOTA −2.0 → −0.13 on a 40 s clip).
        bridge_size: (width, height) px of a morphological closing applied to the
            full-resolution foreground mask before the blobs are taken; a tall kernel
            reconnects the pieces of a person split by clothes that resemble the
            floor or its shadow (head / torso / legs); (0, 0) = off.
        min_blob_area: smallest foreground component kept as a blob, px.
        blob_tracker: Kalman blob tracker.
        detect_every: run the HOG detector + human tracker on every k-th frame
            (0 = human detector off: blob tracker only).
        detector: region HOG detector.
        refine: detections snapped to the foreground silhouette's vertical extent
            (:mod:`pipeline.video.box_refine`) before they reach the human tracker.
        human_tracker: human tracker (its frame counts are detector frames).
        luggage: luggage classification of whole blob trajectories (static after
            settling, bag-sized; :func:`~pipeline.video.plausibility.classify_luggage`),
            replacing the blob tracker's online mobility label.
        snap: human-tracker boxes replaced by the blob box of the same person where
            that blob is one standing person's silhouette (:mod:`pipeline.video.snap`):
            the blob is measured every frame, the detector every ``detect_every``-th.
        combine: blob/human combination thresholds.
        parts: join two human tracks that are the stacked torso and legs of one person
            (:mod:`pipeline.video.parts`), their union box kept.
        plausibility: drop human boxes whose size does not fit a person standing at
            their ground point, and fragments inside another human box
            (:mod:`pipeline.video.plausibility`).
        stitch: join human track fragments that continue one another on the ground
            plane (:func:`~pipeline.video.plausibility.stitch_tracks`).
        smoothing_frames: median filter window on the ground-plane tracks (odd).
        luggage_offset_m: a luggage box's bottom-centre is the near edge of the bag's
            footprint, not its centre; luggage ground points are moved this far (m)
            away from the camera, horizontally (0.1 m = half a typical bag depth, a
            prior from the luggage sizes, not fitted).
        person_offset_m: the same for people: the bottom of a person's box is the part
            of their feet nearest the camera, not the point under their body centre; the
            exact boxes of the simulator (truth, tuning seeds 1, pets-s1…s5, persons at
            least 95 % visible) put it a median 0.23 m (0.14–0.43 m) nearer the camera
            than the body centre, so person points move 0.2 m away from it.
        person_offset_away_m: the person offset shrinks by up to this much (m) for people
            moving away from the camera (:func:`~pipeline.video.ground_plane.away_offsets`):
            their box bottom is a heel, not toes. Exact boxes of the tuning datasets
            (seed 1 pets-s2 and pets-s7, persons ≥ 95 % visible) put the box bottom a
            median 0.12 m (walking > 1 m/s) / 0.10 m (standing) nearer the camera than
            the body centre for people facing away from it (0.19 m walking slowly away),
            against 0.18–0.21 m across its view and 0.18–0.45 m towards it; with the
            constant 0.2 m the slowly leaving pets-s7 seed-1 owner read 0.07–0.18 m
            ahead of himself (−3 frames at 0.8 m/s; −2 with this), the pets-s2 owner
            −5 / −5 (−2 / −3 with this).
        flat_luggage_height_m: height (m) of luggage lying flat (a luggage box at least as
            wide as tall in the image: skis, a bag on its side); its ground point is where
            the ray of its box centre meets the plane at half this height
            (:func:`ground_tracks_from_combined`). 0.2 m is a prior from the luggage
            sizes (the smallest extent of a ski carrier 0.2 m, of a suitcase 0.24 m, of a
            briefcase 0.1 m), not fitted; 0 puts the box centre on the floor (pets-s5
            held-out seeds 11/12: the skis read 0.155/0.158 m beyond their centre, the
            ray of a point 0.1 m up meeting the floor that much farther away).
        hidden_feet: the ground point of a person whose feet a bag or a nearer person
            hides comes from the head (:mod:`pipeline.video.hidden_feet`).
        meanshift_tail_frames: a human track's frames more than this many frames (0.4 s at
            25 frames/s) after its last detection are dropped (:func:`cut_tail`).
        min_track_frames: combined tracks with fewer frames are dropped.
        max_frames: process only the first N frames (None = all).
        ground_camera: camera whose ground tracks feed the event layer (None = the
            dataset's first camera: cam3, the paper's, in the PETS scenes); the reference
            camera of the fusion.
        cameras: cameras tracked (names; None = the ground camera only, as in the paper,
            or with ``fusion.enabled`` every camera of the dataset). Each tracked camera
            writes its MOT boxes.
        fusion: multi-view fusion of the tracked cameras' ground tracks into the tracks
            the event layer reads (:mod:`pipeline.video.fusion`; off by default).
        events: left-luggage event models.
    """

    n_background: PosInt = 500
    background: BackgroundConfig = field(
        default_factory=lambda: BackgroundConfig(shadow_ratio_min=0.5, shadow_chroma_max=0.03)
    )
    bridge_size: tuple[NonNegInt, NonNegInt] = (5, 15)
    min_blob_area: NonNegInt = 60
    blob_tracker: BlobTrackerConfig = field(default_factory=BlobTrackerConfig)
    detect_every: NonNegInt = 5
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    refine: RefineConfig = field(default_factory=RefineConfig)
    human_tracker: HumanTrackerConfig = field(default_factory=HumanTrackerConfig)
    snap: SnapConfig = field(default_factory=SnapConfig)
    combine: CombineConfig = field(default_factory=CombineConfig)
    parts: PartsConfig = field(default_factory=PartsConfig)
    luggage: LuggageConfig = field(default_factory=LuggageConfig)
    plausibility: PlausibilityConfig = field(default_factory=PlausibilityConfig)
    stitch: StitchConfig = field(default_factory=StitchConfig)
    smoothing_frames: PosInt = 5
    luggage_offset_m: float = 0.1
    person_offset_m: float = 0.2
    person_offset_away_m: NonNegFloat = 0.08
    flat_luggage_height_m: NonNegFloat = 0.2
    hidden_feet: HiddenFeetConfig = field(default_factory=HiddenFeetConfig)
    meanshift_tail_frames: NonNegInt = 10
    min_track_frames: NonNegInt = 10
    max_frames: PosInt | None = None
    ground_camera: str | None = None
    cameras: tuple[str, ...] | None = None
    fusion: FusionConfig = field(default_factory=FusionConfig)
    events: LeftLuggageConfig = field(default_factory=LeftLuggageConfig)

    def __post_init__(self) -> None:
        if self.n_background < 1:
            raise ValueError("n_background must be ≥ 1")
        if self.detect_every < 0:
            raise ValueError("detect_every must be ≥ 0")
        if self.smoothing_frames < 1 or self.smoothing_frames % 2 == 0:
            raise ValueError("smoothing_frames must be a positive odd integer")


def camera_sensors(manifest: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The camera entries of a manifest's ``sensors`` list."""
    return [dict(s) for s in manifest.get("sensors", []) if s.get("type", "camera") == "camera"]


def tracked_cameras(
    cams: list[dict[str, Any]], cfg: VideoPipelineConfig, ground_name: str
) -> list[dict[str, Any]]:
    """The manifest camera entries the pipeline tracks, in the dataset's order:
    ``cfg.cameras``, else every camera with fusion on, else the ground camera alone.

    Raises:
        VigilError: a named camera the dataset lacks, or a selection without the ground
            camera (field ``config.cameras``).
    """
    names = [c["name"] for c in cams]
    if cfg.cameras is not None:
        for k, name in enumerate(cfg.cameras):
            if name not in names:
                raise VigilError(
                    f"no camera named {name!r} in the dataset (cameras: {', '.join(names)})",
                    field=f"config.cameras[{k}]",
                )
        if ground_name not in cfg.cameras:
            raise VigilError(
                f"the ground camera {ground_name!r} is not tracked (set ground_camera)",
                field="config.cameras",
            )
        return [c for c in cams if c["name"] in cfg.cameras]
    if cfg.fusion.enabled:
        return list(cams)
    return [c for c in cams if c["name"] == ground_name]


def cut_tail(traj: Trajectory, last_detected: int | None, tail: int) -> Trajectory:
    """Copy of a human track without the frames more than ``tail`` frames after its last
    detection (``last_detected``; None keeps everything). Mean shift carries a track
    across short detector misses, but a long undetected tail is the colour model
    sliding onto something else (a bag its owner stood next to)."""
    if last_detected is None:
        return traj
    keep = {f: b for f, b in traj.boxes.items() if f <= last_detected + tail}
    return Trajectory(traj.track_id, keep, traj.kind)


def interpolate_trajectory(traj: Trajectory, max_gap: int) -> Trajectory:
    """Copy of ``traj`` with gaps of at most ``max_gap`` frames filled by linear interpolation
    of the boxes (px)."""
    out = Trajectory(traj.track_id, dict(traj.boxes), traj.kind)
    frames = traj.frames
    for a, b in itertools.pairwise(frames):
        if 1 < b - a <= max_gap:
            ba, bb = np.asarray(traj.boxes[a]), np.asarray(traj.boxes[b])
            for f in range(a + 1, b):
                w = (f - a) / (b - a)
                out.add(f, tuple((1 - w) * ba + w * bb))
    return out


def ground_tracks_from_combined(
    combined: CombinedTracks,
    mapper: GroundPlaneMapper,
    fps: float,
    smoothing_frames: int = 5,
    min_track_frames: int = 1,
    luggage_offset_m: float = 0.0,
    person_offset_m: float = 0.0,
    person_offset_away_m: float = 0.0,
    flat_luggage_height_m: float = 0.0,
    hidden_feet: HiddenFeetConfig | None = None,
) -> GroundTracks:
    """Ground-plane tracks of combined image tracks: bottom-centre of each box mapped to
    z = 0 (m, world frame), per-track median filter over the track's samples; samples
    that do not hit the ground (above the horizon) are dropped. Person points are moved
    ``person_offset_m`` and luggage points ``luggage_offset_m`` away from the camera
    (horizontally), except for luggage lying
    flat: a luggage box at least as wide as it is tall (skis, a bag on its side — bags
    standing upright are taller than wide in the image) is an object whose image extent
    is its footprint, and its ground point is where the ray of the box centre meets the
    plane at half ``flat_luggage_height_m`` (the box centre is the image of the object's
    centre, half its height above the floor, not of a floor point). The person offset
    shrinks by up to ``person_offset_away_m`` for people moving away from the camera
    (:func:`~pipeline.video.ground_plane.away_offsets`). With ``hidden_feet``, a person
    whose feet another object's box hides takes the head-based ground point in those
    frames (:mod:`pipeline.video.hidden_feet`)."""
    cols: dict[str, list[Any]] = {k: [] for k in ("frame", "t", "id", "kind", "x", "y")}
    per_frame = {f: [(o.track_id, o.box) for o in objs] for f, objs in combined.frames.items()}
    trajectories = combined.trajectories()
    flat_ids = {i for i, t in trajectories.items() if t.kind == "luggage" and _lies_flat(t)}
    upright = {i for i, t in trajectories.items() if t.kind == "luggage"} - flat_ids
    # upright bags can stand in front of feet; a flat one's box is mostly floor
    luggage = {f: [b for i, b in objs if i in upright] for f, objs in per_frame.items()}
    for tid, traj in sorted(trajectories.items()):
        frames, boxes = traj.as_arrays()
        kind = "luggage" if traj.kind == "luggage" else "human"
        flat = tid in flat_ids
        if flat:
            centres = boxes[:, :2] + boxes[:, 2:] / 2.0
            xy = mapper.image_to_ground(centres, z=flat_luggage_height_m / 2.0)
        elif kind == "human" and hidden_feet is not None and hidden_feet.enabled:
            xy = person_ground_points(mapper, tid, frames, boxes, per_frame, luggage, hidden_feet)
        else:
            xy = mapper.boxes_to_ground(boxes)
        ok = np.all(np.isfinite(xy), axis=1)
        frames, xy = frames[ok], xy[ok]
        if frames.size < max(min_track_frames, 1):
            continue
        xy = smooth_track(xy, smoothing_frames)
        offset = luggage_offset_m if kind == "luggage" else person_offset_m
        if offset and not flat:
            away_m = person_offset_away_m if kind == "human" else 0.0
            xy = xy + away_offsets(frames, xy, mapper.centre, offset, away_m, fps)
        cols["frame"].extend(frames.tolist())
        cols["t"].extend((frames / fps).tolist())
        cols["id"].extend([tid] * frames.size)
        cols["kind"].extend([kind] * frames.size)
        cols["x"].extend(xy[:, 0].tolist())
        cols["y"].extend(xy[:, 1].tolist())
    return GroundTracks(
        frame=np.asarray(cols["frame"], dtype=np.int64),
        t=np.asarray(cols["t"], dtype=float),
        id=np.asarray(cols["id"], dtype=np.int64),
        kind=np.asarray(cols["kind"], dtype=str),
        x=np.asarray(cols["x"], dtype=float),
        y=np.asarray(cols["y"], dtype=float),
        fps=fps,
    )


def _lies_flat(traj: Trajectory) -> bool:
    """Whether a luggage track's boxes are at least as wide as tall (median): the bag
    lies flat (skis, a bag on its side), its box is its footprint."""
    _, boxes = traj.as_arrays()
    return float(np.median(boxes[:, 2] / boxes[:, 3])) >= 1.0


def write_ground_tracks(tracks: GroundTracks, path: str | Path) -> None:
    """Write ``tracks_ground.parquet``: frame, t, id, type (human|luggage), x, y (m)."""
    table = pa.table(
        {
            "frame": tracks.frame.astype(np.int64),
            "t": tracks.t.astype(float),
            "id": tracks.id.astype(np.int64),
            "type": tracks.kind.astype(str).tolist(),
            "x": tracks.x.astype(float),
            "y": tracks.y.astype(float),
        },
        schema=schemas.TRACKS_GROUND,
    )
    pq.write_table(table, path)


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("vigil", "numpy", "opencv-python-headless", "scipy", "filterpy", "pyarrow"):
        with contextlib.suppress(metadata.PackageNotFoundError):
            out[name] = metadata.version(name)
    return out


class StageTimer:
    """Wall time per pipeline stage, s (``s``: stage name → accumulated seconds)."""

    def __init__(self) -> None:
        self.s: dict[str, float] = {}

    def add(self, stage: str, seconds: float) -> None:
        self.s[stage] = self.s.get(stage, 0.0) + seconds


_Timer = StageTimer


def _load_calibration(dataset: Path, cam: Mapping[str, Any]) -> dict[str, Any]:
    """The camera's ``calibration.json``: only a regular file inside the dataset, validated
    (:func:`contracts.io.read_calibration`)."""
    return contracts_io.read_calibration(dataset, dict(cam))


def background_sample_frames(n_avail: int, cfg: VideoPipelineConfig) -> np.ndarray:
    """Indices (ascending, int) of the frames the background is learned from:
    ``background.max_samples`` frames evenly spread over the first
    ``min(n_background, n_avail)`` frames."""
    n = max(1, min(cfg.n_background, n_avail))
    k = max(1, min(cfg.background.max_samples, n))
    return np.unique(np.linspace(0, n - 1, k).round().astype(int))


def fit_background(
    frames: list[np.ndarray], cfg: VideoPipelineConfig, timer: StageTimer, where: Path
) -> MedianBackground:
    """Stage 1: the frozen background model of the sample frames (BGR); ``where`` names
    the frames in the error raised when there is none."""
    if not frames:
        raise VigilError("none of the background model's sample frames can be read", file=where)
    bcfg = dataclasses.replace(cfg.background, n_train=len(frames), max_samples=len(frames))
    t0 = time.perf_counter()
    bg = MedianBackground(bcfg).fit(frames)
    timer.add("background_train", time.perf_counter() - t0)
    return bg


def _train_background(
    source: FrameSource, n_avail: int, cfg: VideoPipelineConfig, timer: StageTimer
) -> MedianBackground:
    idx = background_sample_frames(n_avail, cfg)
    t0 = time.perf_counter()
    frames = [img for img in (source.get(int(i)) for i in idx) if img is not None]
    timer.add("read", time.perf_counter() - t0)
    frames_dir = source.camera_dir.parent / paths.frames_dir(source.camera_dir.name)
    if not frames:
        raise VigilError(
            f"none of the first {int(idx[-1]) + 1} frames can be read for the background model",
            file=frames_dir,
        )
    return fit_background(frames, cfg, timer, frames_dir)


class CameraTracker:
    """Stages 2–5 of one camera, fed one frame at a time: the per-frame entry point
    shared by the offline run (:func:`run_video`) and the streaming run
    (:mod:`pipeline.video.stream`).

    Args:
        cfg: pipeline parameters.
        background: the trained, frozen background model (stage 1).
        timer: accumulates per-stage wall time (a new one if None).
        mapper: the camera's ground-plane model; detections refined to the silhouette are
            then checked against a person's height at their ground point
            (:func:`~pipeline.video.box_refine.refine_to_foreground`).
    """

    def __init__(
        self,
        cfg: VideoPipelineConfig,
        background: MedianBackground,
        timer: StageTimer | None = None,
        mapper: GroundPlaneMapper | None = None,
    ) -> None:
        self.cfg = cfg
        self.mapper = mapper
        self.background = background
        self.timer = timer if timer is not None else StageTimer()
        self.extractor = BlobExtractor(min_area=cfg.min_blob_area)
        self.blob_tracker = BlobTracker(cfg.blob_tracker)
        self.detector = cfg.detector.build() if cfg.detect_every > 0 else None
        self.human_tracker = HumanTracker(cfg.human_tracker)
        bw, bh = cfg.bridge_size
        self._bridge = np.ones((bh, bw), np.uint8) if bw > 0 and bh > 0 else None
        self.processed = 0

    def update(self, frame: int, img: np.ndarray) -> None:
        """Stages 2–4 on video frame ``frame`` (0-based; increasing, gaps allowed),
        ``img`` (H, W, 3) uint8 BGR."""
        cfg, timer, clock = self.cfg, self.timer, time.perf_counter
        t0 = clock()
        fg = self.background.apply(img)
        raw = mask = fg.mask
        if self._bridge is not None:
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self._bridge)
        t1 = clock()
        blobs = self.extractor(mask, img)
        t2 = clock()
        self.blob_tracker.update(blobs, frame=frame)
        t3 = clock()
        timer.add("background", t1 - t0)
        timer.add("blobs", t2 - t1)
        timer.add("blob_tracker", t3 - t2)
        if self.detector is not None and frame % cfg.detect_every == 0:
            dets = [
                dataclasses.replace(
                    d, box=refine_to_foreground(d.box, mask, cfg.refine, self.mapper, raw)
                )
                for d in self.detector(img, [b.box for b in blobs])
            ]
            t4 = clock()
            self.human_tracker.update(dets, img, frame_index=frame, fg_mask=mask)
            timer.add("detector", t4 - t3)
            timer.add("human_tracker", clock() - t4)
        self.processed += 1

    def finish(self, mapper: GroundPlaneMapper) -> tuple[CombinedTracks, dict[str, Any]]:
        """Stage 5 on the whole history: the combined tracks and the counts of the
        camera's report (processed frames, tracks per source, dropped, stitched)."""
        cfg = self.cfg
        t0 = time.perf_counter()
        k = max(cfg.detect_every, 1)
        tail = cfg.meanshift_tail_frames
        human = {
            tid: interpolate_trajectory(
                cut_tail(tr, self.human_tracker.last_detected.get(tid), tail), k
            )
            for tid, tr in self.human_tracker.history.items()
        }
        blob = classify_luggage(
            self.blob_tracker.history, mapper, cfg.luggage, parts=self.blob_tracker.parts
        )
        human, n_snapped = snap_to_blobs(human, blob, mapper, cfg.snap)
        raw_blob = self.blob_tracker.history
        human, cuts = split_identity_switches(human, raw_blob, cfg.combine, people=blob)
        human, joins = join_through_blobs(human, blob, cfg.combine, person_sized(blob, mapper, cfg))
        combined = combine_trajectories(human, blob, cfg.combine)
        n_combined = len(combined.sources)
        switches = {str(i): v for i, v in sorted(cuts.items())}
        combined, duplicates = merge_duplicates(combined, mapper, cfg.stitch)
        combined, dropped = filter_implausible(combined, mapper, cfg.plausibility)
        combined, parts = merge_stacked_parts(combined, mapper, cfg.parts)
        combined, stitched = stitch_tracks(combined, mapper, cfg.stitch)
        combined, holes = join_hole_fragments(combined, mapper, cfg.stitch)
        self.timer.add("combine", time.perf_counter() - t0)
        counts = {
            "blob_tracks": len(self.blob_tracker.history),
            "human_tracks": len(self.human_tracker.history),
            "snapped_boxes": n_snapped,
            "combined_tracks": n_combined,
            "identity_switches_cut": switches,
            "joined_through_blobs": {str(i): v for i, v in sorted(joins.items())},
            "stacked_parts_merged": {str(i): v for i, v in sorted(parts.items())},
            "duplicates_merged": {str(i): v for i, v in sorted(duplicates.items())},
            "plausibility_dropped": dropped,
            "stitched": {str(i): v for i, v in sorted(stitched.items())},
            "hole_fragments": {str(i): v for i, v in sorted(holes.items())},
            "output_tracks": len(combined.sources),
            "track_sources": {str(i): list(v) for i, v in combined.sources.items()},
        }
        return combined, counts


def person_sized(
    blob: Mapping[int, Trajectory], mapper: GroundPlaneMapper, cfg: VideoPipelineConfig
) -> set[int]:
    """Ids of the blob tracks whose median box height is more than
    ``luggage.max_height_ratio`` × the image height of a person standing at their ground
    point: taller than any bag (the luggage classification's bag-size limit)."""
    out = set()
    for bid, traj in blob.items():
        if traj.kind == "luggage" or not traj.boxes:
            continue
        _, boxes = traj.as_arrays()
        exp = expected_person_heights(mapper, boxes, cfg.plausibility.person_height_m)
        ratio = boxes[:, 3] / np.where(np.isfinite(exp) & (exp > 0), exp, np.nan)
        if np.isfinite(ratio).any() and float(np.nanmedian(ratio)) > cfg.luggage.max_height_ratio:
            out.add(bid)
    return out


def _track_camera(
    dataset: Path,
    cam: Mapping[str, Any],
    cfg: VideoPipelineConfig,
    timer: StageTimer,
    mapper: GroundPlaneMapper,
) -> tuple[CombinedTracks, dict[str, Any]]:
    """Run stages 1–5 on one camera; returns the combined tracks and the camera's report."""
    name = cam["name"]
    cam_dir = dataset / name
    frames_dir = dataset / paths.frames_dir(name)
    if not frames_dir.is_dir():
        raise VigilError("no frames directory (dataset generated with --no-render?)", file=cam_dir)
    n_frames = int(cam.get("frames", 0))
    if n_frames <= 0:
        raise VigilError(
            "camera has no frames (dataset generated with --no-render?)",
            file=dataset / paths.MANIFEST,
            field=f"sensors[{name}].frames",
        )
    if cfg.max_frames is not None:
        n_frames = min(n_frames, int(cfg.max_frames))
    shape = (int(cam["height"]), int(cam["width"])) if "height" in cam else None
    source = FrameSource(cam_dir, n_frames, shape=shape)
    tracker = CameraTracker(cfg, _train_background(source, n_frames, cfg, timer), timer, mapper)
    clock = time.perf_counter
    t_read = clock()
    for f, img in progress.iterate(source, f"track {name}", n_frames, "frame"):
        timer.add("read", clock() - t_read)
        if img is not None:
            tracker.update(f, img)
        t_read = clock()
    if tracker.processed == 0:
        raise VigilError("no frame could be read", file=frames_dir)
    combined, counts = tracker.finish(mapper)
    report = {
        "name": name,
        "frames": n_frames,
        "processed": tracker.processed,
        "gaps": [{"frame": g.frame, "problem": g.problem} for g in source.gaps],
        "n_gaps": len(source.gaps),
        **counts,
    }
    return combined, report


def ground_mapper(calib: Mapping[str, Any], where: Path) -> GroundPlaneMapper:
    """The ground-plane mapper of a camera calibration (``where`` names it in errors)."""
    try:
        return GroundPlaneMapper(calib)
    except (KeyError, ValueError) as exc:
        raise VigilError(f"bad calibration ({exc})", file=where) from None


@dataclass
class CameraRun:
    """One camera's result as :func:`write_run` takes it: the manifest's camera entry,
    its calibration, ground mapper, combined tracks and the camera's report."""

    cam: Mapping[str, Any]
    calibration: Mapping[str, Any]
    mapper: GroundPlaneMapper
    combined: CombinedTracks
    report: dict[str, Any]


def write_run(
    out: Path,
    dataset: Path,
    manifest: Mapping[str, Any],
    cfg: VideoPipelineConfig,
    cameras: list[CameraRun],
    timer: StageTimer,
    t_start: float,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Stage 6 and the event layer, then the run directory's files (module docstring):
    MOT boxes per camera, ground tracks of the ground camera, events, ``timing.json``
    (wall time since ``t_start``) and ``run.json`` (updated with ``extra``).

    Returns:
        The ``run.json`` document.
    """
    ground_name = cfg.ground_camera or cameras[0].cam["name"]
    ground: GroundTracks | None = None
    per_camera: dict[str, GroundTracks] = {}
    fuse = cfg.fusion.enabled and len(cameras) > 1
    for c in cameras:
        t0 = time.perf_counter()
        write_mot(out / paths.mot_tracks(c.cam["name"]), rows_from_frames(c.combined.frames))
        timer.add("write", time.perf_counter() - t0)
        if c.cam["name"] == ground_name or fuse:
            t0 = time.perf_counter()
            fps = float(c.calibration.get("fps", c.cam.get("fps", 25.0)))
            ground = ground_tracks_from_combined(
                c.combined,
                c.mapper,
                fps,
                cfg.smoothing_frames,
                cfg.min_track_frames,
                cfg.luggage_offset_m,
                cfg.person_offset_m,
                cfg.person_offset_away_m,
                cfg.flat_luggage_height_m,
                cfg.hidden_feet,
            )
            per_camera[c.cam["name"]] = ground
            timer.add("ground_plane", time.perf_counter() - t0)
    if ground_name not in per_camera:
        raise VigilError(f"no camera named {ground_name!r}", field="config.ground_camera")
    ground = per_camera[ground_name]
    fusion_doc: dict[str, Any] | None = None
    if fuse:
        t0 = time.perf_counter()
        ground, fusion_report = fuse_ground_tracks(per_camera, ground_name, cfg.fusion)
        fusion_doc = dataclasses.asdict(fusion_report)
        timer.add("fusion", time.perf_counter() - t0)
    reports = [c.report for c in cameras]
    n_processed = sum(r["processed"] for r in reports)
    t0 = time.perf_counter()
    write_ground_tracks(ground, out / paths.TRACKS_GROUND)
    timer.add("write", time.perf_counter() - t0)
    t0 = time.perf_counter()
    events = run_events(ground, out, cfg.events)
    timer.add("events", time.perf_counter() - t0)
    total = time.perf_counter() - t_start
    per_frame = {k: 1000.0 * v / max(n_processed, 1) for k, v in timer.s.items()}
    timing = {
        "frames": n_processed,
        "total_s": total,
        "frames_per_s": n_processed / total if total > 0 else None,
        "stages_s": timer.s,
        "stages_ms_per_frame": per_frame,
        "per_frame_stages": [
            "read",
            "background",
            "blobs",
            "blob_tracker",
            "detector",
            "human_tracker",
        ],
    }
    contracts_io.write_run_json(out / paths.TIMING, timing)
    doc = {
        "pipeline": "video",
        "dataset": str(dataset),
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "config": dataclasses.asdict(cfg),
        "versions": _versions(),
        "cameras": reports,
        "ground_camera": ground_name,
        "tracked_cameras": [c.cam["name"] for c in cameras],
        "fusion": fusion_doc,
        "n_gaps": sum(r["n_gaps"] for r in reports),
        "events": {"n": len(events["events"]), "persons_involved": events["persons_involved"]},
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **(extra or {}),
    }
    return contracts_io.write_run(out, doc)


def run_video(
    dataset_dir: str | Path,
    run_dir: str | Path,
    config: VideoPipelineConfig | None = None,
) -> dict[str, Any]:
    """Run the video pipeline and the event layer on a dataset (see module docstring).

    Args:
        dataset_dir: a vigil dataset with at least one rendered camera.
        run_dir: output directory (created; existing files are overwritten).
        config: pipeline parameters (defaults: :class:`VideoPipelineConfig`).

    Returns:
        The ``run.json`` document.

    Raises:
        VigilError: not a dataset, no camera, no frames, bad calibration.
    """
    cfg = config or VideoPipelineConfig()
    dataset = Path(dataset_dir).resolve()
    manifest = contracts_io.read_manifest(dataset)
    cams = camera_sensors(manifest)
    if not cams:
        raise VigilError("the dataset has no camera", file=dataset / paths.MANIFEST)
    out = Path(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    timer = StageTimer()
    t_start = time.perf_counter()
    ground_name = cfg.ground_camera or cams[0]["name"]
    if ground_name not in {c["name"] for c in cams}:
        raise VigilError(f"no camera named {ground_name!r}", field="config.ground_camera")
    runs = []
    for cam in tracked_cameras(cams, cfg, ground_name):
        calib = _load_calibration(dataset, cam)
        mapper = ground_mapper(calib, dataset / paths.calibration(cam["name"]))
        combined, report = _track_camera(dataset, cam, cfg, timer, mapper)
        runs.append(CameraRun(cam, calib, mapper, combined, report))
    return write_run(out, dataset, manifest, cfg, runs, timer, t_start)
