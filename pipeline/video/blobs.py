"""Foreground blobs: connected components with box, area and colour histogram (paper §2.1).

A blob carries its bounding box ``(x, y, w, h)`` in full-frame pixels, its pixel
area, and a normalised hue–saturation histogram of its pixels (the paper's
appearance cue). It also keeps the HSV pixels and mask of its box (views/crops)
so the blob tracker can segment a merged blob by appearance.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import PosInt, config_dataclass
from pipeline.video.boxes import Box

__all__ = ["Blob", "BlobExtractor", "HistogramSpec", "hs_bin_index", "hs_histogram"]


@config_dataclass
class HistogramSpec:
    """Binning of the 2-D hue–saturation histogram (OpenCV HSV: H ∈ [0, 180), S ∈ [0, 256)).

    Attributes:
        h_bins: hue bins.
        s_bins: saturation bins.
    """

    h_bins: PosInt = 16
    s_bins: PosInt = 8

    @property
    def shape(self) -> tuple[int, int]:
        return (self.h_bins, self.s_bins)


def hs_bin_index(hsv: NDArray[np.uint8], spec: HistogramSpec) -> tuple[NDArray, NDArray]:
    """Histogram bin (hue index, sat index) of every pixel of an (..., 3) HSV array."""
    h_idx = (hsv[..., 0].astype(np.int32) * spec.h_bins) // 180
    s_idx = (hsv[..., 1].astype(np.int32) * spec.s_bins) // 256
    return np.clip(h_idx, 0, spec.h_bins - 1), np.clip(s_idx, 0, spec.s_bins - 1)


def hs_histogram(
    hsv: NDArray[np.uint8], mask: NDArray[np.bool_] | None, spec: HistogramSpec
) -> NDArray[np.float32]:
    """Hue–saturation histogram normalised to sum 1 (all zeros if no pixel is selected).

    Args:
        hsv: (h, w, 3) uint8 HSV pixels.
        mask: (h, w) bool pixel selection, or None for all pixels.
        spec: binning.

    Returns:
        (h_bins, s_bins) float32 histogram.
    """
    m = None if mask is None else mask.astype(np.uint8)
    hist = cv2.calcHist([hsv], [0, 1], m, list(spec.shape), [0, 180, 0, 256])
    total = float(hist.sum())
    if total > 0:
        hist /= total
    return hist.astype(np.float32)


@dataclass(frozen=True)
class Blob:
    """One connected foreground component.

    Attributes:
        box: bounding box (x, y, w, h), full-frame px (integers stored as floats).
        area: number of foreground pixels of the component.
        centroid: (cx, cy) of the component's pixels, px.
        hist: (h_bins, s_bins) float32 hue–saturation histogram of the pixels, sums to 1.
        mask: (h, w) bool, the component's pixels inside ``box``.
        hsv: (h, w, 3) uint8 HSV pixels of the frame inside ``box``.
    """

    box: Box
    area: int
    centroid: tuple[float, float]
    hist: NDArray[np.float32]
    mask: NDArray[np.bool_]
    hsv: NDArray[np.uint8]


class BlobExtractor:
    """Connected components of a foreground mask → :class:`Blob` list.

    Args:
        min_area: components with fewer pixels are discarded (px at full resolution).
        connectivity: 4 or 8.
        hist_spec: histogram binning.
    """

    def __init__(
        self, min_area: int = 50, connectivity: int = 8, hist_spec: HistogramSpec | None = None
    ) -> None:
        if connectivity not in (4, 8):
            raise ValueError("connectivity must be 4 or 8")
        self.min_area = int(min_area)
        self.connectivity = connectivity
        self.hist_spec = hist_spec or HistogramSpec()

    def __call__(self, mask: NDArray[np.uint8], frame: NDArray[np.uint8]) -> list[Blob]:
        """Extract blobs.

        Args:
            mask: (H, W) uint8 or bool, non-zero = foreground.
            frame: (H, W, 3) uint8 BGR frame the mask belongs to.

        Returns:
            Blobs sorted by decreasing area.
        """
        if mask.shape[:2] != frame.shape[:2]:
            raise ValueError(f"mask {mask.shape} and frame {frame.shape} sizes differ")
        binary = (mask > 0).astype(np.uint8)
        n, labels, stats, centroids = cv2.connectedComponentsWithStats(
            binary, connectivity=self.connectivity
        )
        blobs: list[Blob] = []
        for label in range(1, n):
            x, y, w, h, area = (int(v) for v in stats[label])
            if area < self.min_area:
                continue
            comp = labels[y : y + h, x : x + w] == label
            hsv = cv2.cvtColor(frame[y : y + h, x : x + w], cv2.COLOR_BGR2HSV)
            hist = hs_histogram(hsv, comp, self.hist_spec)
            cx, cy = (float(v) for v in centroids[label])
            blobs.append(
                Blob(
                    box=(float(x), float(y), float(w), float(h)),
                    area=area,
                    centroid=(cx, cy),
                    hist=hist,
                    mask=comp,
                    hsv=hsv,
                )
            )
        blobs.sort(key=lambda b: -b.area)
        return blobs
