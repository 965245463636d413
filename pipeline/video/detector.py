"""Multi-view full-body people detector (paper §2.2.1), run on foreground regions.

The paper scans each image with a left-profile, a frontal/rear and a
right-profile (flipped left-profile) full-body detector and takes the union
of their responses. Here the full-body detector is OpenCV's pretrained HOG +
linear SVM people detector; :class:`MultiViewDetector` runs it on the image
and on its horizontal mirror (the flipped-view scheme), maps mirrored boxes
back, and merges the union by non-maximum suppression.

HOG's 64×128 window was trained on people about 96 px tall, and it was found
to fire on the simulator's mannequins only at ≈130 px and above.
:class:`RegionDetector` therefore runs the detector only on crops around
foreground blobs, upscaled so the blob reaches ``target_height`` px, which is
both faster than a full-frame scan and finds smaller people.

All boxes are ``(x, y, w, h)`` in full-frame pixels of the input image; frames
are ``(H, W, 3)`` uint8 BGR.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from pipeline.video.boxes import Box, as_boxes, clip_box, nms, overlap_min_matrix, union_box

__all__ = [
    "Detection",
    "HogPeopleDetector",
    "MultiViewDetector",
    "RegionDetector",
    "WindowDetector",
    "merge_regions",
]


@dataclass(frozen=True)
class Detection:
    """One person detection.

    Attributes:
        box: (x, y, w, h) full-frame px.
        score: detector confidence (HOG: SVM margin, larger is more confident).
        view: "direct" or "flipped" — which detector view produced it.
    """

    box: Box
    score: float
    view: str = "direct"


class WindowDetector(Protocol):
    """A single-view detector: ``(h, w, 3)`` BGR image → (boxes (N, 4) px, scores (N,))."""

    def __call__(
        self, image: NDArray[np.uint8]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...


class HogPeopleDetector:
    """OpenCV HOG people detector (``HOGDescriptor_getDefaultPeopleDetector``, 64×128 window).

    Args:
        hit_threshold: SVM margin threshold passed to ``detectMultiScale``.
        win_stride: window stride (px) of the scan.
        padding: image padding (px) of the scan.
        scale: pyramid scale step (> 1).
        tighten: shrink the returned 64×128 windows to the person inside them
            (the training windows have ≈16 px margin above and below a 96 px
            person, ≈12 px left/right); keeps the box bottom at the feet, which
            matters for the ground-plane mapping.
    """

    #: Fractions (left/right, top/bottom) of the HOG window that are margin around the person.
    MARGIN = (12.0 / 64.0, 16.0 / 128.0)

    def __init__(
        self,
        hit_threshold: float = 0.0,
        win_stride: tuple[int, int] = (8, 8),
        padding: tuple[int, int] = (8, 8),
        scale: float = 1.05,
        tighten: bool = True,
    ) -> None:
        if not hasattr(cv2, "HOGDescriptor"):
            raise ImportError(
                "this OpenCV build has no HOGDescriptor (5.x removed it); "
                "install opencv-python-headless<5"
            )
        self._hog = cv2.HOGDescriptor()
        self._hog.setSVMDetector(cv2.HOGDescriptor_getDefaultPeopleDetector())
        self.hit_threshold = float(hit_threshold)
        self.win_stride = win_stride
        self.padding = padding
        self.scale = float(scale)
        self.tighten = tighten
        self.window = (64, 128)

    def __call__(self, image: NDArray[np.uint8]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Detect people in one image; returns (boxes (N, 4) px, scores (N,))."""
        h, w = image.shape[:2]
        if w < self.window[0] or h < self.window[1]:
            return np.zeros((0, 4)), np.zeros(0)
        rects, weights = self._hog.detectMultiScale(
            image,
            hitThreshold=self.hit_threshold,
            winStride=self.win_stride,
            padding=self.padding,
            scale=self.scale,
        )
        boxes = as_boxes(rects)
        scores = np.asarray(weights, dtype=np.float64).reshape(-1)
        if self.tighten and len(boxes):
            mx, my = self.MARGIN
            boxes = boxes.copy()
            boxes[:, 0] += mx * boxes[:, 2]
            boxes[:, 1] += my * boxes[:, 3]
            boxes[:, 2] *= 1.0 - 2.0 * mx
            boxes[:, 3] *= 1.0 - 2.0 * my
        return boxes, scores


class MultiViewDetector:
    """Union of a detector's responses on an image and on its horizontal mirror, with NMS.

    Args:
        base: single-view detector (default :class:`HogPeopleDetector`).
        use_flip: also scan the mirrored image (the paper's flipped profile view).
        nms_iou: IoU above which the lower-scoring of two responses is dropped.
    """

    def __init__(
        self, base: WindowDetector | None = None, use_flip: bool = True, nms_iou: float = 0.4
    ) -> None:
        self.base = base if base is not None else HogPeopleDetector()
        self.use_flip = use_flip
        self.nms_iou = float(nms_iou)

    def __call__(self, image: NDArray[np.uint8]) -> list[Detection]:
        """Detect in one (h, w, 3) image; boxes in that image's px."""
        boxes, scores = self.base(image)
        views = ["direct"] * len(boxes)
        if self.use_flip:
            fb, fs = self.base(np.ascontiguousarray(image[:, ::-1]))
            fb = as_boxes(fb).copy()
            if len(fb):
                fb[:, 0] = image.shape[1] - fb[:, 0] - fb[:, 2]
            boxes = np.concatenate([as_boxes(boxes), fb])
            scores = np.concatenate([np.asarray(scores, float).reshape(-1), np.asarray(fs, float)])
            views += ["flipped"] * len(fb)
        if len(boxes) == 0:
            return []
        keep = nms(boxes, scores, self.nms_iou)
        return [
            Detection(tuple(float(v) for v in boxes[k]), float(scores[k]), views[k])  # type: ignore[arg-type]
            for k in keep
        ]


def merge_regions(boxes: Sequence[Box], overlap: float = 0.0) -> list[Box]:
    """Repeatedly merge boxes whose overlap / min area exceeds ``overlap`` (0 = any contact)
    into their union box. Returns disjoint-ish regions (px)."""
    regions = [tuple(float(v) for v in b) for b in boxes]
    changed = True
    while changed and len(regions) > 1:
        changed = False
        ov = overlap_min_matrix(regions, regions)
        np.fill_diagonal(ov, -1.0)
        i, j = np.unravel_index(int(np.argmax(ov)), ov.shape)
        if ov[i, j] > overlap:
            merged = union_box([regions[i], regions[j]])
            regions = [r for k, r in enumerate(regions) if k not in (i, j)] + [merged]
            changed = True
    return regions  # type: ignore[return-value]


class RegionDetector:
    """Run a :class:`MultiViewDetector` on upscaled crops around foreground regions.

    Args:
        detector: the multi-view detector applied to every crop.
        target_height: a region is resized so its height becomes about this many
            px (HOG fires reliably on people ≈130 px tall), scale clipped to
            ``[min_scale, max_scale]``.
        margin: crop margin around each region as a fraction of its size
            (HOG needs context around the person).
        min_region_height: regions lower than this (px, full frame) are skipped.
        min_crop: (w, h) px; crops are padded (by border replication) to at least
            this size after scaling so the 64×128 window fits.
        nms_iou: IoU of the final cross-region NMS.
    """

    def __init__(
        self,
        detector: MultiViewDetector | None = None,
        target_height: float = 140.0,
        margin: float = 0.25,
        min_scale: float = 1.0,
        max_scale: float = 4.0,
        min_region_height: float = 16.0,
        min_crop: tuple[int, int] = (80, 144),
        nms_iou: float = 0.4,
    ) -> None:
        self.detector = detector if detector is not None else MultiViewDetector()
        self.target_height = float(target_height)
        self.margin = float(margin)
        self.min_scale = float(min_scale)
        self.max_scale = float(max_scale)
        self.min_region_height = float(min_region_height)
        self.min_crop = min_crop
        self.nms_iou = float(nms_iou)

    def __call__(self, frame: NDArray[np.uint8], regions: Sequence[Box]) -> list[Detection]:
        """Detect people inside ``regions`` (e.g. blob boxes) of ``frame``.

        Args:
            frame: (H, W, 3) uint8 BGR full frame.
            regions: boxes (x, y, w, h), full-frame px, typically blob boxes.

        Returns:
            Detections in full-frame px after cross-region NMS, best first.
        """
        fh, fw = frame.shape[:2]
        regions = [r for r in regions if r[3] >= self.min_region_height]
        grown = []
        for x, y, w, h in regions:
            mx, my = self.margin * w, self.margin * h
            grown.append(clip_box((x - mx, y - my, w + 2 * mx, h + 2 * my), fw, fh))
        dets: list[Detection] = []
        for region in merge_regions(grown):
            dets.extend(self._detect_region(frame, region))
        if not dets:
            return []
        keep = nms([d.box for d in dets], [d.score for d in dets], self.nms_iou)
        return [dets[k] for k in keep]

    def _detect_region(self, frame: NDArray[np.uint8], region: Box) -> list[Detection]:
        x, y, w, h = region
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        x1, y1 = int(np.ceil(x + w)), int(np.ceil(y + h))
        crop = frame[y0:y1, x0:x1]
        if crop.size == 0:
            return []
        # The region includes the margin; the object itself is 1/(1+2·margin) of it.
        obj_h = (y1 - y0) / (1.0 + 2.0 * self.margin)
        s = float(np.clip(self.target_height / max(obj_h, 1.0), self.min_scale, self.max_scale))
        if s != 1.0:
            crop = cv2.resize(
                crop,
                (round(crop.shape[1] * s), round(crop.shape[0] * s)),
                interpolation=cv2.INTER_LINEAR,
            )
        pad_x = max(0, self.min_crop[0] - crop.shape[1])
        pad_y = max(0, self.min_crop[1] - crop.shape[0])
        left, top = pad_x // 2, pad_y // 2
        if pad_x or pad_y:
            crop = cv2.copyMakeBorder(
                crop, top, pad_y - top, left, pad_x - left, cv2.BORDER_REPLICATE
            )
        out = []
        for d in self.detector(crop):
            bx, by, bw, bh = d.box
            full = ((bx - left) / s + x0, (by - top) / s + y0, bw / s, bh / s)
            out.append(Detection(full, d.score, d.view))
        return out
