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

With the camera model (``mapper``) a refined box is also rejected when it is taller
than ``max_person_ratio`` × the image height of a ``person_height_m`` person standing
at its own ground point: nobody is that tall (the simulated population is 1.55–1.95 m,
≤ 1.11 × 1.75 m), so the silhouette ran into something below the feet. The typical
case is an owner walking away from the camera from a bag set down in front of him: in
the image the bag lies just below his feet, the vertical closing that bridges the
pieces of one person (``VideoPipelineConfig.bridge_size``) joins the feet to the bag,
and the box bottom — the ground point — stayed on the bag (pets-s2 seed 1: a 123 px
detection refined to 166 px, 1.27 × the expected height; the owner read 0.5–1 m
behind himself for 2 s while leaving, the warning came 7 frames late). Then the
refinement is repeated on ``fallback_fg`` (the mask before the closing, where the
gap between feet and bag is still open) and, if that is implausible too, the
detection's own box is kept.

Boxes are ``(x, y, w, h)`` full-frame px; masks ``(H, W)`` uint8, non-zero = foreground.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import Fraction, NonNegFloat, NonNegInt, PosFloat, config_dataclass
from pipeline.video.boxes import Box
from pipeline.video.ground_plane import GroundPlaneMapper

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
        person_height_m, max_person_ratio: with a camera model, a refined box taller than
            ``max_person_ratio`` × the image height of a ``person_height_m`` person at its
            ground point is implausible (module docstring).
    """

    enabled: bool = True
    band: Fraction = 0.5
    min_row_fill: Fraction = 0.2
    max_gap: NonNegInt = 3
    search_up: NonNegFloat = 0.2
    search_down: NonNegFloat = 0.3
    min_ratio: PosFloat = 0.75
    max_ratio: PosFloat = 1.35
    person_height_m: PosFloat = 1.75
    max_person_ratio: PosFloat = 1.2

    def __post_init__(self) -> None:
        if not 0.0 < self.band <= 1.0:
            raise ValueError("band must be in (0, 1]")
        if not 0.0 < self.min_ratio <= 1.0 <= self.max_ratio:
            raise ValueError("need 0 < min_ratio <= 1 <= max_ratio")


def refine_to_foreground(
    box: Box,
    fg: NDArray[np.uint8],
    cfg: RefineConfig,
    mapper: GroundPlaneMapper | None = None,
    fallback_fg: NDArray[np.uint8] | None = None,
) -> Box:
    """The box with its top and bottom moved to the silhouette's in ``fg``; with a
    ``mapper``, an implausibly tall result is retried on ``fallback_fg`` and else the
    box is kept (see module docstring)."""
    if not cfg.enabled:
        return box
    out = _refine(box, fg, cfg)
    if mapper is None or out == box or _plausible(out, mapper, cfg):
        return out
    if fallback_fg is not None:
        out = _refine(box, fallback_fg, cfg)
        if out != box and _plausible(out, mapper, cfg):
            return out
    return box


def _plausible(box: Box, mapper: GroundPlaneMapper, cfg: RefineConfig) -> bool:
    """Whether ``box`` is at most ``max_person_ratio`` × the image height of a
    ``person_height_m`` person at its ground point (True when it is above the horizon)."""
    from pipeline.video.plausibility import expected_person_heights

    h_exp = float(expected_person_heights(mapper, np.asarray([box], float), cfg.person_height_m)[0])
    return not np.isfinite(h_exp) or box[3] <= cfg.max_person_ratio * h_exp


def _refine(box: Box, fg: NDArray[np.uint8], cfg: RefineConfig) -> Box:
    """The silhouette extent of ``box`` in ``fg`` (``box`` itself when rejected)."""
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
