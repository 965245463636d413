"""Light and camera that vary over time: exposure / white-balance drift, sunlight patches
whose brightness changes as clouds pass, and camera shake (jitter).

Every quantity is a smooth, seeded function of time (or the frame index) alone: a sum of
three sines whose periods and phases are drawn from a generator seeded by the caller's
seed — never global state — so frame ``k`` looks the same whichever process renders it
and in whatever order. Time in seconds; gains are multiplicative (1 = unchanged); image
offsets in whole pixels, ``(dx, dy)`` = columns right, rows down.

Truth stays exact: the jitter offset moves the image, its instance mask and its boxes
together (:meth:`sim.render.CameraRenderer.image_shift`); drift and sunlight change only
colours.
"""

from __future__ import annotations

import math

import numpy as np

#: salts of the generators (one per quantity) mixed with the caller's seed
_SALT_DRIFT, _SALT_SUN, _SALT_JITTER = 0xD1F7, 0x5A11, 0x717E


class Wave:
    """``w(t) = Σ a_i sin(2π t / T_i + φ_i) / Σ a_i`` in [-1, 1]: three sines with periods
    ``T_i`` uniform in [0.5, 1.5] × ``period_s``, phases uniform, weights uniform in
    [0.5, 1]; drawn from ``np.random.default_rng([seed, salt])``."""

    def __init__(self, seed: int, salt: int, period_s: float):
        rng = np.random.default_rng([int(seed), int(salt)])
        self.periods = period_s * rng.uniform(0.5, 1.5, 3)
        self.phases = rng.uniform(0, 2 * math.pi, 3)
        self.weights = rng.uniform(0.5, 1.0, 3)

    def __call__(self, t: float) -> float:
        s = np.sin(2 * math.pi * t / self.periods + self.phases)
        return float((self.weights * s).sum() / self.weights.sum())


class Drift:
    """Per-channel gains (3,) of exposure and white-balance drift (a spec ``LightDrift``):
    ``(1 + exposure · e(t)) · (1 + white_balance · b_c(t))``, with the blue gain moving
    against the red one (warmer / cooler light)."""

    def __init__(self, drift: object, seed: int):
        self.exposure = float(drift.exposure)  # type: ignore[attr-defined]
        self.wb = float(drift.white_balance)  # type: ignore[attr-defined]
        period = float(drift.period_s)  # type: ignore[attr-defined]
        self.e = Wave(seed, _SALT_DRIFT, period)
        self.b = Wave(seed, _SALT_DRIFT + 1, period * 1.7)
        self.g = Wave(seed, _SALT_DRIFT + 2, period * 2.3)

    def gains(self, t: float) -> np.ndarray:
        e = 1.0 + self.exposure * self.e(t)
        warm, green = self.wb * self.b(t), 0.3 * self.wb * self.g(t)
        return e * np.array([1.0 + warm, 1.0 + green, 1.0 - warm])

    def lut(self, t: float) -> np.ndarray:
        """(256, 1, 3) uint8 lookup table of :meth:`gains` for ``cv2.LUT``."""
        x = np.arange(256, dtype=np.float64)[:, None] * self.gains(t)[None, :]
        return np.clip(np.rint(x), 0, 255).astype(np.uint8)[:, None, :]


def sun_level(patch: object, seed: int, index: int, t: float) -> float:
    """Brightness of sunlight patch ``index`` at ``t``: its ``strength`` × a cloud factor
    between ``1 - flicker`` and 1 (a :class:`Wave`, mapped to [0, 1])."""
    w = Wave(seed, _SALT_SUN + index, float(patch.period_s))  # type: ignore[attr-defined]
    cloud = 1.0 - float(patch.flicker) * 0.5 * (1.0 - w(t))  # type: ignore[attr-defined]
    return float(patch.strength) * cloud  # type: ignore[attr-defined]


class Jitter:
    """Camera shake: whole-pixel offsets ``(dx, dy)`` with ``|dx|, |dy| ≤ amplitude_px``:
    a fast tremor (periods about 0.4 s) plus a slow sway (about 4 s)."""

    def __init__(self, amplitude_px: float, seed: int):
        self.amp = float(amplitude_px)
        self.fast = [Wave(seed, _SALT_JITTER + k, 0.4) for k in range(2)]
        self.slow = [Wave(seed, _SALT_JITTER + 2 + k, 4.0) for k in range(2)]

    def offset(self, t: float) -> tuple[int, int]:
        if self.amp <= 0:
            return 0, 0
        d = [0.6 * f(t) + 0.4 * s(t) for f, s in zip(self.fast, self.slow, strict=True)]
        return round(self.amp * d[0]), round(self.amp * d[1])


def shift_image(img: np.ndarray, dx: int, dy: int, fill_edge: bool) -> np.ndarray:
    """``img`` (H, W[, C]) moved ``dx`` columns right and ``dy`` rows down; uncovered
    pixels repeat the edge (``fill_edge``, for images) or are 0 (masks)."""
    if dx == 0 and dy == 0:
        return img
    H, W = img.shape[:2]
    out = np.zeros_like(img)
    ys, yd = (slice(0, H - dy), slice(dy, H)) if dy >= 0 else (slice(-dy, H), slice(0, H + dy))
    xs, xd = (slice(0, W - dx), slice(dx, W)) if dx >= 0 else (slice(-dx, W), slice(0, W + dx))
    out[yd, xd] = img[ys, xs]
    if fill_edge:
        if dy > 0:
            out[:dy] = out[dy]
        elif dy < 0:
            out[H + dy :] = out[H + dy - 1]
        if dx > 0:
            out[:, :dx] = out[:, dx : dx + 1]
        elif dx < 0:
            out[:, W + dx :] = out[:, W + dx - 1 : W + dx]
    return out
