"""Snap person-detector boxes to the foreground silhouette (vertical extent).

HOG windows localise people loosely: on the simulated concourse the tightened
64×128 windows end ≈ 13–19 px above the feet of a 100 px person, so the
bottom-centre — the ground point — lands 0.2–0.3 m behind the person. The
foreground mask of the same frame (after shadow removal) knows where the
silhouette ends. :func:`refine_to_foreground` looks at a central column band of
the box, marks the rows whose band is at least ``min_row_fill`` foreground, and
takes the run of such rows through the box centre (gaps of at most ``max_gap``
rows bridged) as the person's vertical extent, searched from ``search_up`` box
heights above the box to ``search_down`` below it. The refined box keeps its
columns. It is rejected (the detection's box is kept) when the centre row is not
foreground or the new height differs from the old by more than the ratio bounds —
then the silhouette is merged with something (a bag in front, another person) and
says nothing about this person's extent.

Boxes are ``(x, y, w, h)`` full-frame px; masks ``(H, W)`` uint8, non-zero = foreground.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import Fraction, NonNegFloat, NonNegInt, PosFloat, config_dataclass
from pipeline.video.boxes import Box

__all__ = ["RefineConfig", "refine_to_foreground"]


@config_dataclass
class RefineConfig:
    """Parameters of :func:`refine_to_foreground` (``enabled=False`` keeps the boxes).

    Attributes:
        band: central fraction of the box width whose rows are examined.
        min_row_fill: a row is silhouette when this fraction of its band is foreground.
        max_gap: silhouette rows may be interrupted by at most this many rows.
        search_up, search_down: search range above / below the box, × box height.
        min_ratio, max_ratio: accepted refined height / original height.
    """

    enabled: bool = True
    band: Fraction = 0.5
    min_row_fill: Fraction = 0.2
    max_gap: NonNegInt = 3
    search_up: NonNegFloat = 0.2
    search_down: NonNegFloat = 0.3
    min_ratio: PosFloat = 0.75
    max_ratio: PosFloat = 1.35

    def __post_init__(self) -> None:
        if not 0.0 < self.band <= 1.0:
            raise ValueError("band must be in (0, 1]")
        if not 0.0 < self.min_ratio <= 1.0 <= self.max_ratio:
            raise ValueError("need 0 < min_ratio <= 1 <= max_ratio")


def refine_to_foreground(box: Box, fg: NDArray[np.uint8], cfg: RefineConfig) -> Box:
    """The box with its top and bottom moved to the silhouette's (see module docstring)."""
    if not cfg.enabled:
        return box
    x, y, w, h = (float(v) for v in box)
    img_h, img_w = fg.shape[:2]
    if w < 2 or h < 4:
        return box
    c0 = round(x + w * (1.0 - cfg.band) / 2.0)
    c1 = round(x + w * (1.0 + cfg.band) / 2.0)
    c0, c1 = max(c0, 0), min(c1, img_w)
    r0 = max(int(np.floor(y - cfg.search_up * h)), 0)
    r1 = min(int(np.ceil(y + h + cfg.search_down * h)), img_h)
    if c1 - c0 < 1 or r1 - r0 < 4:
        return box
    fill = (fg[r0:r1, c0:c1] > 0).mean(axis=1)  # (rows,)
    on = fill >= cfg.min_row_fill
    centre = round(y + h / 2.0) - r0
    if not 0 <= centre < on.size or not on[centre]:
        return box
    top = _run_end(on, centre, -1, cfg.max_gap)
    bottom = _run_end(on, centre, +1, cfg.max_gap)
    new_h = float(bottom - top + 1)
    if not cfg.min_ratio * h <= new_h <= cfg.max_ratio * h:
        return box
    return (x, float(r0 + top), w, new_h)


def _run_end(on: NDArray[np.bool_], start: int, step: int, max_gap: int) -> int:
    """Last index of the run of True through ``start`` in direction ``step`` (±1), bridging
    gaps of at most ``max_gap`` False entries."""
    last = start
    i = start + step
    gap = 0
    while 0 <= i < on.size:
        if on[i]:
            last = i
            gap = 0
        else:
            gap += 1
            if gap > max_gap:
                break
        i += step
    return last
