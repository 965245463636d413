"""Axis-aligned box geometry shared by the video trackers.

All boxes are ``(x, y, w, h)`` in image pixels: ``(x, y)`` is the top-left
corner, ``w``/``h`` the width/height, image x to the right and y down.
Arrays of boxes have shape ``(N, 4)`` (float64 unless stated otherwise).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

Box = tuple[float, float, float, float]
"""One box ``(x, y, w, h)`` in pixels."""

__all__ = [
    "Box",
    "as_boxes",
    "box_area",
    "clip_box",
    "cxcywh_to_xywh",
    "intersection_matrix",
    "iou_matrix",
    "nms",
    "overlap_min_matrix",
    "paired_iou",
    "union_box",
    "xywh_to_cxcywh",
]


def as_boxes(boxes: ArrayLike) -> NDArray[np.float64]:
    """Return ``boxes`` as a float64 array of shape ``(N, 4)`` (``N`` may be 0)."""
    arr = np.asarray(boxes, dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, 4), dtype=np.float64)
    arr = arr.reshape(-1, 4)
    return arr


def box_area(boxes: ArrayLike) -> NDArray[np.float64]:
    """Areas of ``(N, 4)`` boxes in px², shape ``(N,)``; negative sizes count as 0."""
    b = as_boxes(boxes)
    return np.clip(b[:, 2], 0, None) * np.clip(b[:, 3], 0, None)


def intersection_matrix(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Pairwise intersection areas (px²) of boxes ``a`` (M, 4) and ``b`` (N, 4): (M, N)."""
    a = as_boxes(a)
    b = as_boxes(b)
    x0 = np.maximum(a[:, None, 0], b[None, :, 0])
    y0 = np.maximum(a[:, None, 1], b[None, :, 1])
    x1 = np.minimum(a[:, None, 0] + a[:, None, 2], b[None, :, 0] + b[None, :, 2])
    y1 = np.minimum(a[:, None, 1] + a[:, None, 3], b[None, :, 1] + b[None, :, 3])
    return np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)


def iou_matrix(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Pairwise intersection-over-union of ``a`` (M, 4) and ``b`` (N, 4): (M, N) in [0, 1]."""
    inter = intersection_matrix(a, b)
    union = box_area(a)[:, None] + box_area(b)[None, :] - inter
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(union > 0, inter / union, 0.0)
    return out


def paired_iou(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Element-wise IoU of row ``k`` of ``a`` (N, 4) with row ``k`` of ``b`` (N, 4): (N,)."""
    a = as_boxes(a)
    b = as_boxes(b)
    if a.shape != b.shape:
        raise ValueError(f"shape mismatch {a.shape} vs {b.shape}")
    x0 = np.maximum(a[:, 0], b[:, 0])
    y0 = np.maximum(a[:, 1], b[:, 1])
    x1 = np.minimum(a[:, 0] + a[:, 2], b[:, 0] + b[:, 2])
    y1 = np.minimum(a[:, 1] + a[:, 3], b[:, 1] + b[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    union = box_area(a) + box_area(b) - inter
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(union > 0, inter / union, 0.0)


def overlap_min_matrix(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Pairwise ``Area(a ∩ b) / min(Area(a), Area(b))`` (paper Eq. 1 before thresholding).

    Shape ``(M, N)``, values in [0, 1]; 0 where either box is empty.
    """
    inter = intersection_matrix(a, b)
    smaller = np.minimum(box_area(a)[:, None], box_area(b)[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(smaller > 0, inter / smaller, 0.0)
    return out


def union_box(boxes: ArrayLike) -> Box:
    """Smallest box containing all ``(N, 4)`` boxes (N ≥ 1)."""
    b = as_boxes(boxes)
    if len(b) == 0:
        raise ValueError("union_box needs at least one box")
    x0 = float(b[:, 0].min())
    y0 = float(b[:, 1].min())
    x1 = float((b[:, 0] + b[:, 2]).max())
    y1 = float((b[:, 1] + b[:, 3]).max())
    return (x0, y0, x1 - x0, y1 - y0)


def clip_box(box: Sequence[float], width: int, height: int) -> Box:
    """Clip a box to the image ``[0, width) × [0, height)``; may return zero size."""
    x, y, w, h = (float(v) for v in box)
    x0 = min(max(x, 0.0), float(width))
    y0 = min(max(y, 0.0), float(height))
    x1 = min(max(x + w, 0.0), float(width))
    y1 = min(max(y + h, 0.0), float(height))
    return (x0, y0, x1 - x0, y1 - y0)


def xywh_to_cxcywh(boxes: ArrayLike) -> NDArray[np.float64]:
    """``(x, y, w, h)`` → ``(cx, cy, w, h)`` (box centre), shape preserved as (N, 4)."""
    b = as_boxes(boxes).copy()
    b[:, 0] += b[:, 2] / 2.0
    b[:, 1] += b[:, 3] / 2.0
    return b


def cxcywh_to_xywh(boxes: ArrayLike) -> NDArray[np.float64]:
    """``(cx, cy, w, h)`` → ``(x, y, w, h)``, shape (N, 4)."""
    b = as_boxes(boxes).copy()
    b[:, 0] -= b[:, 2] / 2.0
    b[:, 1] -= b[:, 3] / 2.0
    return b


def nms(boxes: ArrayLike, scores: ArrayLike, iou_threshold: float = 0.4) -> NDArray[np.intp]:
    """Greedy non-maximum suppression.

    Args:
        boxes: (N, 4) boxes in px.
        scores: (N,) confidences; higher is better.
        iou_threshold: a box is suppressed when its IoU with an already kept,
            higher-scoring box exceeds this value.

    Returns:
        Indices (into ``boxes``) of the kept boxes, highest score first.
    """
    b = as_boxes(boxes)
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    if len(b) != len(s):
        raise ValueError(f"{len(b)} boxes but {len(s)} scores")
    order = np.argsort(-s, kind="stable")
    iou = iou_matrix(b, b)
    keep: list[int] = []
    suppressed = np.zeros(len(b), dtype=bool)
    for i in order:
        if suppressed[i]:
            continue
        keep.append(int(i))
        suppressed |= iou[i] > iou_threshold
    return np.asarray(keep, dtype=np.intp)
