"""The video pipeline on a live stream of one camera's frames.

:class:`StreamingVideoRun` takes the frames one at a time, in order, as a camera
delivers them (in the streaming benchmark, ``bench/stream.py``: the simulator's
renderer in another process) and runs the per-frame stages of the offline run
(:class:`~pipeline.video.run.CameraTracker`, the same objects), then at the end
of the stream the combination, ground plane and event layer, and writes the same
run directory (:func:`~pipeline.video.run.write_run`), so ``vigil score`` scores it.
It never sees the simulator or the truth: only frames and the calibration.

**Background warm-up (the one place where the offline run looks ahead).** Offline,
the background is learned from ``background.max_samples`` frames spread over the
first ``min(n_background, n_frames)`` frames (default 500 = 20 s at 25 fps) and then
applied from frame 0. The stream does exactly that: it keeps the frames of that
warm-up block as they arrive (as received: JPEG bytes are about 45 kB a frame, 22 MB
for 500; raw frames 1.2 MB each), learns the model as soon as the last sample frame
has arrived, tracks the buffered frames, and from then on every frame as it comes.
Tracking therefore starts ``n_background`` frames late (20 s by default) and catches
up at the pipeline's own speed; the tracks are the offline run's on the same frames.
A smaller ``n_background`` shortens the delay (and changes the model, as it would
offline).

Frames: JPEG bytes (decoded with OpenCV like :func:`~pipeline.video.frames.read_frame`
reads a dataset's files, so JPEG streams give bit-identical inputs) or (H, W, 3)
uint8 BGR arrays; ``None`` or an undecodable or wrongly sized frame is a gap, as
offline.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from contracts.errors import VigilError
from pipeline.video.frames import FrameGap
from pipeline.video.run import (
    CameraRun,
    CameraTracker,
    StageTimer,
    VideoPipelineConfig,
    background_sample_frames,
    fit_background,
    ground_mapper,
    write_run,
)

__all__ = ["StreamingVideoRun", "finish_streams"]

Frame = bytes | np.ndarray | None


class StreamingVideoRun:
    """The video pipeline on one camera's frames, pushed one at a time.

    Args:
        cam: the camera's manifest entry (``name``, ``width``, ``height``, ``fps``).
        calibration: its ``calibration.json`` document (K, dist, R, t).
        n_frames: frames the stream will carry (fixes the background warm-up block,
            as the manifest's frame count does offline).
        config: pipeline parameters (defaults: :class:`VideoPipelineConfig`).

    Attributes:
        timer: per-stage wall time, s (also ``decode`` and ``buffer``; the caller may
            add ``wait``, the time spent waiting for frames).
        t_start: ``time.perf_counter()`` at construction (the run's wall time starts here).
    """

    def __init__(
        self,
        cam: Mapping[str, Any],
        calibration: Mapping[str, Any],
        n_frames: int,
        config: VideoPipelineConfig | None = None,
    ) -> None:
        self.t_start = time.perf_counter()
        self.cfg = cfg = config or VideoPipelineConfig()
        self.cam = dict(cam)
        self.calibration = dict(calibration)
        self.mapper = ground_mapper(calibration, Path(f"{cam['name']}/calibration.json"))
        if cfg.max_frames is not None:
            n_frames = min(n_frames, int(cfg.max_frames))
        self.n_frames = int(n_frames)
        self.shape = (int(cam["height"]), int(cam["width"])) if "height" in cam else None
        self.timer = StageTimer()
        self.gaps: list[FrameGap] = []
        self.samples = {int(i) for i in background_sample_frames(self.n_frames, cfg)}
        self._warmup: list[tuple[int, Frame]] = []
        self._tracker: CameraTracker | None = None
        self._next = 0
        #: frame index at which tracking started (the warm-up delay), None before
        self.started_at: int | None = None

    @property
    def delay_frames(self) -> int:
        """Frames that must arrive before the first frame is tracked."""
        return max(self.samples) + 1

    def _decode(self, frame: int, data: Frame) -> np.ndarray | None:
        t0 = time.perf_counter()
        img: np.ndarray | None
        problem = "missing"
        if isinstance(data, bytes | bytearray | memoryview):
            img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
            problem = "corrupt (cannot be decoded)"
        else:
            img = data
        if img is not None and self.shape is not None and img.shape[:2] != self.shape:
            h, w = img.shape[:2]
            problem = f"wrong size {w}x{h} (expected {self.shape[1]}x{self.shape[0]})"
            img = None
        self.timer.add("decode", time.perf_counter() - t0)
        if img is None:
            self.gaps.append(FrameGap(frame, problem))
        return img

    def push(self, frame: int, data: Frame) -> None:
        """The next frame: index ``frame`` (0-based, increasing; skipped indices are
        gaps) and its JPEG bytes or BGR image (None = gap)."""
        if frame < self._next:
            raise ValueError(f"frame {frame} after frame {self._next - 1}: frames must increase")
        if frame >= self.n_frames:
            return  # beyond max_frames / the announced length, as offline
        for missing in range(self._next, frame):
            self.gaps.append(FrameGap(missing, "missing"))
        self._next = frame + 1
        if self._tracker is not None:
            img = self._decode(frame, data)
            if img is not None:
                self._tracker.update(frame, img)
            return
        t0 = time.perf_counter()
        self._warmup.append((frame, data))
        self.timer.add("buffer", time.perf_counter() - t0)
        if frame >= self.delay_frames - 1:
            self._start()

    def _start(self) -> None:
        """Learn the background from the buffered sample frames, then track the buffer."""
        imgs = {}
        gaps_before = list(self.gaps)
        for f, data in self._warmup:
            if f in self.samples:
                img = self._decode(f, data)
                if img is not None:
                    imgs[f] = img
        self.gaps = gaps_before  # gaps are recorded once, when the frame is tracked
        where = Path(f"{self.cam['name']} (stream)")
        bg = fit_background(list(imgs.values()), self.cfg, self.timer, where)
        self._tracker = CameraTracker(self.cfg, bg, self.timer, self.mapper)
        self.started_at = self._warmup[-1][0] if self._warmup else 0
        for f, data in self._warmup:
            img = imgs.get(f)
            if img is None:
                img = self._decode(f, data)
            if img is not None:
                self._tracker.update(f, img)
        self._warmup = []

    def finish(
        self,
        run_dir: str | Path,
        dataset: str | Path,
        manifest: Mapping[str, Any],
        extra: Mapping[str, Any] | None = None,
    ) -> dict[str, Any]:
        """End of stream: stage 5–6, events, and the run directory's files.

        Args:
            run_dir: output directory (created).
            dataset: the dataset the run is scored against (``run.json`` → ``dataset``).
            manifest: at least ``scenario`` and ``seed`` for ``run.json``.
            extra: more ``run.json`` fields.

        Returns:
            The ``run.json`` document (with ``streamed: true`` and the warm-up delay).
        """
        return finish_streams([self], run_dir, dataset, manifest, extra)

    def camera_run(self) -> CameraRun:
        """End of this camera's stream: stage 5, its :class:`CameraRun` for
        :func:`~pipeline.video.run.write_run`."""
        if self._tracker is None:  # shorter stream than announced: train on what came
            if not self._warmup:
                raise VigilError(f"no frame arrived from camera {self.cam['name']!r}")
            came = {f for f, _ in self._warmup}
            self.samples = (self.samples & came) or came
            self._start()
        assert self._tracker is not None
        for missing in range(self._next, self.n_frames):
            self.gaps.append(FrameGap(missing, "missing"))
        if self._tracker.processed == 0:
            raise VigilError(f"no frame of camera {self.cam['name']!r} could be decoded")
        combined, counts = self._tracker.finish(self.mapper)
        report = {
            "name": self.cam["name"],
            "frames": self.n_frames,
            "processed": self._tracker.processed,
            "gaps": [
                {"frame": g.frame, "problem": g.problem}
                for g in sorted(self.gaps, key=lambda g: g.frame)
            ],
            "n_gaps": len(self.gaps),
            **counts,
        }
        return CameraRun(self.cam, self.calibration, self.mapper, combined, report)


def finish_streams(
    streams: list[StreamingVideoRun],
    run_dir: str | Path,
    dataset: str | Path,
    manifest: Mapping[str, Any],
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """End of several synchronised cameras' streams (the first one's config): stage 5 of
    each, then stage 6, events (the config's ``ground_camera``, else the first stream's
    camera; fused if ``fusion.enabled``) and one run directory, as
    :meth:`StreamingVideoRun.finish` for one camera. Stage times are summed over the
    cameras; the wall time starts with the earliest stream."""
    runs = [s.camera_run() for s in streams]
    first = streams[0]
    timer = StageTimer()
    for s in streams:
        for k, v in s.timer.s.items():
            timer.add(k, v)
    out = Path(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    info = {
        "streamed": True,
        "background_delay_frames": first.delay_frames,
        "tracking_started_at_frame": first.started_at,
        **(extra or {}),
    }
    t_start = min(s.t_start for s in streams)
    return write_run(out, Path(dataset), manifest, first.cfg, runs, timer, t_start, info)
