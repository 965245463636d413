"""Detections from a static camera: MOG2 background subtraction, connected components,
and a size gate from the calibration (a person's box is about as tall as a person
standing at its foot point; a bag's is a fraction of that)."""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from .geometry import Camera


@dataclass(frozen=True)
class Detections:
    """Boxes (N, 4) ``(x1, y1, x2, y2)`` px of one frame, by class."""

    person: np.ndarray
    luggage: np.ndarray


@dataclass
class Detector:
    """Stateful per-camera detector; call :meth:`detect` on consecutive frames.

    The background model learns at OpenCV's automatic rate for the first ``warmup``
    frames, then at the fixed ``learning_rate`` (per frame): MOG2 absorbs a still object
    once the background's weight decays below ``backgroundRatio`` (0.9), i.e. after
    ln 0.9 / ln(1 − rate) frames — about 1,050 frames (42 s at 25 fps) at 1e-4, so a
    person standing next to a bag for half a minute stays foreground.

    ``min_area``: smallest foreground component (px²); ``person_m``: assumed person
    height (m); ``height_range`` / ``luggage_range``: box height / expected person
    height accepted as a person / as luggage.
    """

    camera: Camera
    history: int = 500
    warmup: int = 50
    learning_rate: float = 1e-4
    var_threshold: float = 25.0
    min_area: int = 120
    person_m: float = 1.75
    height_range: tuple[float, float] = (0.45, 1.6)
    luggage_range: tuple[float, float] = (0.1, 0.45)
    _mog: cv2.BackgroundSubtractorMOG2 = field(init=False, repr=False)
    _frames: int = field(default=0, init=False, repr=False)

    def __post_init__(self) -> None:
        self._mog = cv2.createBackgroundSubtractorMOG2(
            history=self.history, varThreshold=self.var_threshold, detectShadows=True
        )

    def foreground(self, image: np.ndarray) -> np.ndarray:
        """Binary foreground mask (H, W) uint8 {0, 255}; shadows (MOG2 value 127) removed."""
        rate = -1.0 if self._frames < self.warmup else self.learning_rate
        self._frames += 1
        fg = self._mog.apply(image, learningRate=rate)
        fg = np.where(fg == 255, 255, 0).astype(np.uint8)
        fg = cv2.morphologyEx(fg, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        return cv2.morphologyEx(fg, cv2.MORPH_CLOSE, np.ones((7, 5), np.uint8))

    def detect(self, image: np.ndarray) -> Detections:
        """Person and luggage boxes in one BGR frame (H, W, 3): every foreground
        component of at least ``min_area`` px², classed by its height relative to a
        person standing at its foot point (``height_range`` person, ``luggage_range``
        luggage, anything else dropped)."""
        fg = self.foreground(image)
        n, _, stats, _ = cv2.connectedComponentsWithStats(fg, connectivity=8)
        b = np.array(
            [(x, y, x + w, y + h) for x, y, w, h, area in stats[1:n] if area >= self.min_area],
            dtype=float,
        ).reshape(-1, 4)
        feet = np.column_stack([(b[:, 0] + b[:, 2]) / 2, b[:, 3]])
        expected = self.camera.expected_height_px(feet, self.person_m)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = (b[:, 3] - b[:, 1]) / expected
        ok = np.isfinite(ratio)

        def within(lo: float, hi: float) -> np.ndarray:
            return b[ok & (ratio >= lo) & (ratio <= hi)]

        return Detections(person=within(*self.height_range), luggage=within(*self.luggage_range))
