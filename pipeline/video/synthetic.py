"""Tiny synthetic video scenes for tests and timing: textured background, moving
coloured rectangles, and darker cast-shadow regions. Deterministic given a seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from pipeline.video.boxes import Box

__all__ = ["MovingRect", "ShadowRegion", "render_frame", "textured_background"]


@dataclass(frozen=True)
class MovingRect:
    """A filled rectangle moving at constant velocity.

    Attributes:
        box: (x, y, w, h) px at frame ``start``.
        velocity: (vx, vy) px/frame.
        colour: (B, G, R) uint8 values.
        start: first visible frame; ``end``: last visible frame (inclusive, None = forever).
        stripe: optional (y_offset, height) px of a horizontal band inside the
            rectangle painted with the background (splits its silhouette in two).
    """

    box: Box
    velocity: tuple[float, float] = (0.0, 0.0)
    colour: tuple[int, int, int] = (0, 0, 255)
    start: int = 0
    end: int | None = None
    stripe: tuple[int, int] | None = None

    def box_at(self, frame: int) -> Box | None:
        """Integer-rounded box at ``frame`` or None when not visible."""
        if frame < self.start or (self.end is not None and frame > self.end):
            return None
        dt = frame - self.start
        x, y, w, h = self.box
        return (
            float(round(x + self.velocity[0] * dt)),
            float(round(y + self.velocity[1] * dt)),
            float(w),
            float(h),
        )


@dataclass(frozen=True)
class ShadowRegion:
    """Background darkened by ``ratio`` inside an ellipse inscribed in ``box``
    (follows a rectangle when ``follow`` is its index: offset added to its box corner);
    ``blur`` > 0 softens its edge by a Gaussian of that σ (px), as the renderer's soft
    shadows (0 = a hard edge)."""

    box: Box
    ratio: float = 0.6
    follow: int | None = None
    blur: float = 0.0


def textured_background(width: int, height: int, seed: int) -> NDArray[np.uint8]:
    """Smooth random colour texture (H, W, 3) uint8 BGR, mid-grey levels with ±50 variation."""
    rng = np.random.default_rng(seed)
    coarse = rng.uniform(70, 170, size=(max(2, height // 8), max(2, width // 8), 3))
    img = cv2.resize(coarse.astype(np.float32), (width, height), interpolation=cv2.INTER_CUBIC)
    fine = rng.normal(0.0, 6.0, size=(height, width, 3)).astype(np.float32)
    return np.clip(img + fine, 0, 255).astype(np.uint8)


def render_frame(
    background: NDArray[np.uint8],
    rects: Sequence[MovingRect],
    frame: int,
    shadows: Sequence[ShadowRegion] = (),
    noise_std: float = 2.0,
    rng: np.random.Generator | None = None,
) -> NDArray[np.uint8]:
    """Render one frame: shadows darken the background, rectangles are drawn in order
    (later ones occlude earlier ones), then Gaussian pixel noise (σ = ``noise_std``) is added."""
    img = background.astype(np.float32)
    for sh in shadows:
        x, y, w, h = sh.box
        if sh.follow is not None:
            base = rects[sh.follow].box_at(frame)
            if base is None:
                continue
            x, y = x + base[0], y + base[1]
        ell = np.zeros(background.shape[:2], np.uint8)
        centre = (round(x + w / 2), round(y + h / 2))
        cv2.ellipse(ell, centre, (round(w / 2), round(h / 2)), 0, 0, 360, 1, -1)
        if sh.blur > 0:
            soft = cv2.GaussianBlur(ell.astype(np.float32), (0, 0), sh.blur)
            img *= (1.0 - (1.0 - sh.ratio) * soft)[..., None]
        else:
            img[ell > 0] *= sh.ratio
    for r in rects:
        b = r.box_at(frame)
        if b is None:
            continue
        x0, y0, w, h = (round(v) for v in b)
        x1, y1 = max(x0, 0), max(y0, 0)
        x2, y2 = max(x0 + w, 0), max(y0 + h, 0)
        img[y1:y2, x1:x2] = r.colour
        if r.stripe is not None:
            oy, sh_h = r.stripe
            s1, s2 = max(y0 + oy, 0), max(y0 + oy + sh_h, 0)
            img[s1:s2, x1:x2] = background[s1:s2, x1:x2]
    if noise_std > 0:
        gen = rng if rng is not None else np.random.default_rng(frame)
        img += gen.normal(0.0, noise_std, size=img.shape).astype(np.float32)
    return np.clip(img, 0, 255).astype(np.uint8)
