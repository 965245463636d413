"""Background modelling and foreground/shadow segmentation (paper §2.1).

The paper learns the background from the first 500 frames and then marks
foreground pixels in every frame. Two pluggable strategies are provided, both
with the same per-frame entry point ``update(frame) -> ForegroundMask``:

* :class:`MedianBackground` — per-pixel median of a subsample of the first
  ``n_train`` frames, a per-pixel noise scale from the same samples, a
  colour-distance foreground test, and a brightness/chromaticity shadow test
  (Horprasert-style: a shadow pixel is the background scaled by a ratio in
  ``[shadow_ratio_min, shadow_ratio_max]`` with small chromaticity distortion)
  and a texture-consistency test (:func:`shadow_texture`: a cast shadow scales the
  floor smoothly and so keeps its texture; a pale shirt adds its own shading and
  hides the floor's tile edges).
  The model is frozen after training (abandoned luggage must not be absorbed).
* :class:`Mog2Background` — OpenCV MOG2 trained on the first ``n_train``
  frames with its own shadow detector, learning frozen (or slow) afterwards.

Both work internally at ``scale`` × the input resolution (0.5 by default) for
speed and return masks at the input resolution.

Frames are ``(H, W, 3)`` uint8 BGR images (OpenCV convention).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from pipeline.config_model import (
    Fraction,
    NonNegFloat,
    NonNegInt,
    PosFloat,
    PosInt,
    config_dataclass,
)

__all__ = [
    "BackgroundConfig",
    "BackgroundModel",
    "ForegroundMask",
    "MedianBackground",
    "Mog2Background",
    "clean_mask",
    "shadow_texture",
]


@config_dataclass
class BackgroundConfig:
    """Parameters shared by the background strategies.

    Attributes:
        n_train: number of initial frames the model is learned from (paper: 500).
        max_samples: at most this many of those frames are kept (evenly
            subsampled) for the median; bounds memory and training time.
        scale: processing resolution relative to the input (0 < scale ≤ 1).
        min_threshold: minimum colour distance (Euclidean over B, G, R in grey
            levels) for a pixel to be foreground.
        noise_k: a pixel is foreground when its distance exceeds
            ``max(min_threshold, noise_k * sigma)``, ``sigma`` being the
            per-pixel noise scale learned from the training samples.
        shadow_ratio_min, shadow_ratio_max: brightness ratio ``alpha = <I, B> / |B|²``
            bounds of a cast shadow (shadows are darker: ratio below 1).
        shadow_chroma_max: maximum chromaticity distortion
            ``|I - alpha B| / |B|`` of a shadow pixel (dimensionless).
        shadow_texture_size: side (px at processing resolution, odd) of the window over
            which a shadow candidate's texture is compared with the background's
            (:func:`shadow_texture`); 0 = off (brightness and chromaticity only).
        shadow_texture_max: a shadow candidate whose texture measure (the rms, over the
            window, of the brightness ratio ``alpha`` minus its 3×3 mean: dimensionless,
            the same units as ``alpha``) exceeds this is foreground. Chosen on tuning
            seed 1 (pets-s1/s2/s7, 9 frames each): candidates outside the upper 80 % of
            the people's boxes (cast shadows on the floor, outlines) have a median
            0.012–0.023, candidates on the torsos (15–50 % of the box height) a median
            0.11–0.13 and 95–100 % of them above 0.03. A soft shadow edge (the
            renderer's: Gaussian σ ≈ 2 px at processing resolution) stays below it; a
            hard one (σ ≲ 1 px) does not, so a rim of about 3 px inside a sharp shadow
            becomes foreground.
        shadow_texture_below: a rough candidate is foreground only when the same column
            has solid foreground (not shadow) at or below it within this many rows (px at
            processing resolution; 0 = no such condition): a shirt has the trousers
            below it; the rough rim where an object meets the floor (a bag's
            anti-aliased bottom edge, the dark contact shadow at the feet) has only floor
            below. Without it the rims became foreground and moved the luggage ground
            points of tuning seed 1 by 0.05–0.08 m (pets-s3 0.084 → 0.168 m, pets-s4
            0.119 → 0.165 m from the truth) and the standing owner's box bottom of
            pets-s2 held-out seed 10 by 6 px. 20 rows ≈ the torso of a person near the
            camera. It never turns a pixel into foreground by itself (unlike a fill
            between foreground above and below, which split people).
        open_size, close_size: square kernel sizes (px at processing
            resolution) of the morphological opening (speckle removal) and
            closing (hole filling); 0 disables the step.
    """

    n_train: PosInt = 500
    max_samples: PosInt = 50
    scale: PosFloat = 0.5
    min_threshold: NonNegFloat = 30.0
    noise_k: NonNegFloat = 4.0
    shadow_ratio_min: Fraction = 0.4
    shadow_ratio_max: Fraction = 0.92
    shadow_chroma_max: Fraction = 0.08
    shadow_texture_size: NonNegInt = 5
    shadow_texture_max: NonNegFloat = 0.03
    shadow_texture_below: NonNegInt = 20
    open_size: NonNegInt = 3
    close_size: NonNegInt = 5

    def __post_init__(self) -> None:
        if self.n_train < 1:
            raise ValueError("n_train must be ≥ 1")
        if self.max_samples < 1:
            raise ValueError("max_samples must be ≥ 1")
        if not 0.0 < self.scale <= 1.0:
            raise ValueError("scale must be in (0, 1]")
        if not 0.0 < self.shadow_ratio_min < self.shadow_ratio_max <= 1.0:
            raise ValueError("need 0 < shadow_ratio_min < shadow_ratio_max ≤ 1")
        if self.shadow_texture_size and self.shadow_texture_size % 2 == 0:
            raise ValueError("shadow_texture_size must be odd (or 0 = off)")


@dataclass(frozen=True)
class ForegroundMask:
    """Per-frame output of a background model.

    Attributes:
        mask: (H, W) uint8, 255 = foreground (shadows removed, cleaned), 0 = background.
        shadow: (H, W) bool, pixels classified as cast shadow.
        ready: False while the model is still learning (``mask`` is then all 0).
    """

    mask: NDArray[np.uint8]
    shadow: NDArray[np.bool_]
    ready: bool


class BackgroundModel(Protocol):
    """Strategy interface: one call per frame, in order."""

    @property
    def ready(self) -> bool:
        """Whether training is complete."""
        ...

    def update(self, frame: NDArray[np.uint8]) -> ForegroundMask:
        """Consume one (H, W, 3) BGR frame and return its foreground mask."""
        ...


def clean_mask(mask: NDArray[np.uint8], open_size: int, close_size: int) -> NDArray[np.uint8]:
    """Morphological opening then closing of a 0/255 mask (square kernels, px)."""
    out = mask
    if open_size > 1:
        out = cv2.morphologyEx(out, cv2.MORPH_OPEN, np.ones((open_size, open_size), np.uint8))
    if close_size > 1:
        k = np.ones((close_size, close_size), np.uint8)
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, k)
    return out


def shadow_texture(
    alpha: NDArray[np.float32], solid: NDArray[np.bool_], size: int
) -> NDArray[np.float32]:
    """(H, W) float32: the texture of the brightness-ratio image that the background
    does not explain, per pixel — the rms over a ``size`` × ``size`` window of
    ``alpha`` minus its 3×3 mean (dimensionless, the units of ``alpha``).

    ``alpha`` (H, W) is the brightness ratio ``<I, B> / |B|²`` of the frame ``I`` to the
    background ``B``; ``solid`` (H, W) marks the foreground pixels that are certainly not
    shadow (they are left out of both means, normalised convolution, so a shadow beside
    a foot or a bag is judged by the floor around it, not by the object).

    A cast shadow multiplies the floor by a factor that varies slowly (its soft edge
    is a ramp, which a 3×3 mean reproduces): ``I = alpha B`` keeps the background's
    texture, and ``alpha`` has none of its own beyond the noise (texture consistency
    as in Jacques et al. 2005 and the "large-region texture" family of Sanin et al.
    2012, here on the ratio image so that a textureless floor tile counts too). A
    pale, unsaturated shirt that happens to pass the brightness/chromaticity test
    has its own shading and folds and hides the floor's tile edges, so its ratio image
    is rough. Cost: five box filters (:meth:`MedianBackground.apply` runs them only
    over the candidates' bounding box)."""
    w = (~solid).astype(np.float32)
    a = alpha.astype(np.float32, copy=False)
    eps = np.float32(1e-6)
    n3 = cv2.boxFilter(w, -1, (3, 3), normalize=False, borderType=cv2.BORDER_REPLICATE)
    m3 = cv2.boxFilter(a * w, -1, (3, 3), normalize=False, borderType=cv2.BORDER_REPLICATE)
    hf = a - m3 / np.maximum(n3, eps)
    k = (size, size)
    n = cv2.boxFilter(w, -1, k, normalize=False, borderType=cv2.BORDER_REPLICATE)
    e = cv2.boxFilter(hf * hf * w, -1, k, normalize=False, borderType=cv2.BORDER_REPLICATE)
    return np.sqrt(e / np.maximum(n, eps))


def _reach_window(sel: NDArray[np.bool_], margin: int) -> tuple[slice, slice]:
    """(rows, cols) slices of the bounding box of the True pixels of ``sel`` (H, W),
    widened by ``margin`` px and clipped to the image (``sel`` must have a True pixel).
    A window measure that reaches at most ``margin`` px gives the same values on the
    selected pixels inside it as on the whole image (at the image border both replicate
    the same pixels)."""
    rows = np.flatnonzero(sel.any(axis=1))
    cols = np.flatnonzero(sel.any(axis=0))
    h, w = sel.shape
    return (
        slice(max(int(rows[0]) - margin, 0), min(int(rows[-1]) + 1 + margin, h)),
        slice(max(int(cols[0]) - margin, 0), min(int(cols[-1]) + 1 + margin, w)),
    )


def _work_size(shape: tuple[int, ...], scale: float) -> tuple[int, int]:
    """(width, height) of the processing resolution for an (H, W, ...) frame."""
    h, w = shape[:2]
    return max(1, round(w * scale)), max(1, round(h * scale))


def _check_frame(frame: NDArray[np.uint8]) -> None:
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"expected (H, W, 3) uint8 BGR frame, got {frame.shape} {frame.dtype}")


class _TrainingSchedule:
    """Counts training frames and decides which ones are kept as samples."""

    def __init__(self, n_train: int, max_samples: int) -> None:
        self.n_train = n_train
        self.stride = max(1, n_train // max_samples)
        self.seen = 0

    def take(self) -> bool:
        """Register one training frame; True when it should be sampled."""
        keep = self.seen % self.stride == 0
        self.seen += 1
        return keep

    @property
    def done(self) -> bool:
        return self.seen >= self.n_train


class MedianBackground:
    """Per-pixel median background with a noise-adaptive threshold and shadow test.

    Usage, online (the first ``n_train`` calls learn and return empty masks)::

        bg = MedianBackground(BackgroundConfig(n_train=500))
        for frame in frames:
            fg = bg.update(frame)

    or offline: ``bg.fit(first_frames)`` then ``bg.apply(frame)`` for any frame.
    """

    def __init__(self, config: BackgroundConfig | None = None) -> None:
        self.config = config or BackgroundConfig()
        self._schedule = _TrainingSchedule(self.config.n_train, self.config.max_samples)
        self._samples: list[NDArray[np.uint8]] = []
        self._frame_shape: tuple[int, ...] | None = None
        # Learned model at processing resolution (h, w = work size):
        self.background: NDArray[np.float32] | None = None  # (h, w, 3) BGR grey levels
        self._bg_norm2: NDArray[np.float32] | None = None  # (h, w) |B|², grey levels²
        self._threshold2: NDArray[np.float32] | None = None  # (h, w) squared fg threshold

    @property
    def ready(self) -> bool:
        return self.background is not None

    def _downscale(self, frame: NDArray[np.uint8]) -> NDArray[np.uint8]:
        if self.config.scale == 1.0:
            return frame
        size = _work_size(frame.shape, self.config.scale)
        return cv2.resize(frame, size, interpolation=cv2.INTER_AREA)

    def _remember_shape(self, frame: NDArray[np.uint8]) -> None:
        _check_frame(frame)
        if self._frame_shape is None:
            self._frame_shape = frame.shape
        elif frame.shape != self._frame_shape:
            raise ValueError(f"frame shape {frame.shape} != first frame {self._frame_shape}")

    def fit(self, frames: Iterable[NDArray[np.uint8]]) -> MedianBackground:
        """Learn the model from an iterable of (H, W, 3) BGR frames (uses the first ``n_train``)."""
        for frame in frames:
            if self._schedule.done:
                break
            self._add_training_frame(frame)
        self._finish_training()
        return self

    def _add_training_frame(self, frame: NDArray[np.uint8]) -> None:
        self._remember_shape(frame)
        if self._schedule.take():
            self._samples.append(self._downscale(frame))

    def _finish_training(self) -> None:
        if not self._samples:
            raise ValueError("no training frames were given")
        stack = np.stack(self._samples).astype(np.float32)  # (S, h, w, 3)
        bg = np.median(stack, axis=0).astype(np.float32)
        dist = np.sqrt(((stack - bg[None]) ** 2).sum(axis=-1))  # (S, h, w)
        # Median absolute deviation of the colour distance → Gaussian-equivalent sigma.
        sigma = 1.4826 * np.median(dist, axis=0)
        thr = np.maximum(self.config.min_threshold, self.config.noise_k * sigma)
        self.background = bg
        self._bg_norm2 = (bg * bg).sum(axis=-1) + 1.0
        self._threshold2 = (thr * thr).astype(np.float32)
        self._samples = []

    def update(self, frame: NDArray[np.uint8]) -> ForegroundMask:
        """Per-frame entry point: learn during the first ``n_train`` frames, then segment."""
        if not self.ready:
            self._add_training_frame(frame)
            if self._schedule.done:
                self._finish_training()
            h, w = frame.shape[:2]
            return ForegroundMask(np.zeros((h, w), np.uint8), np.zeros((h, w), bool), ready=False)
        return self.apply(frame)

    def apply(self, frame: NDArray[np.uint8]) -> ForegroundMask:
        """Segment one (H, W, 3) BGR frame against the learned (frozen) background."""
        if self.background is None or self._bg_norm2 is None or self._threshold2 is None:
            raise RuntimeError("background model is not trained; call fit() or update()")
        self._remember_shape(frame)
        cfg = self.config
        img = self._downscale(frame).astype(np.float32)
        bg = self.background
        diff = img - bg
        dist2 = np.einsum("ijk,ijk->ij", diff, diff)
        fg = dist2 > self._threshold2
        # Shadow test on candidate pixels only: brightness ratio and chromaticity distortion.
        alpha = np.einsum("ijk,ijk->ij", img, bg) / self._bg_norm2
        resid = img - alpha[..., None] * bg
        chroma2 = np.einsum("ijk,ijk->ij", resid, resid) / self._bg_norm2
        shadow = (
            fg
            & (alpha >= cfg.shadow_ratio_min)
            & (alpha <= cfg.shadow_ratio_max)
            & (chroma2 <= cfg.shadow_chroma_max**2)
        )
        if cfg.shadow_texture_size > 0 and shadow.any():
            # only over the candidates' bounding box, widened by the measure's reach
            win = _reach_window(shadow, cfg.shadow_texture_size // 2 + 1)
            tex = shadow_texture(alpha[win], (fg & ~shadow)[win], cfg.shadow_texture_size)
            rough = shadow[win] & (tex > cfg.shadow_texture_max)
            if cfg.shadow_texture_below > 0:
                # solid foreground at or below, within shadow_texture_below rows
                col = np.ones((cfg.shadow_texture_below + 1, 1), np.uint8)
                solid = (fg[win] & ~shadow[win]).astype(np.uint8)
                rough &= cv2.dilate(solid, col, anchor=(0, 0)) > 0
            shadow[win] &= ~rough
        small = ((fg & ~shadow).astype(np.uint8)) * np.uint8(255)
        small = clean_mask(small, cfg.open_size, cfg.close_size)
        return _to_full_res(small, shadow, frame.shape)


def _to_full_res(
    small: NDArray[np.uint8], shadow: NDArray[np.bool_], shape: tuple[int, ...]
) -> ForegroundMask:
    h, w = shape[:2]
    if small.shape != (h, w):
        small = cv2.resize(small, (w, h), interpolation=cv2.INTER_NEAREST)
        shadow = cv2.resize(shadow.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST) > 0
    return ForegroundMask(small, shadow, ready=True)


class Mog2Background:
    """OpenCV MOG2 trained on the first ``n_train`` frames, then frozen or slow.

    MOG2's own shadow detector is used (it marks shadows as 127); its
    ``shadowThreshold`` is set to ``config.shadow_ratio_min`` (the darkest
    brightness ratio still accepted as shadow).

    Args:
        config: shared parameters (``noise_k`` sets MOG2's ``varThreshold`` as its square).
        learning_rate: MOG2 learning rate after training; 0 freezes the model.
    """

    def __init__(self, config: BackgroundConfig | None = None, learning_rate: float = 0.0) -> None:
        self.config = config or BackgroundConfig()
        self.learning_rate = float(learning_rate)
        self._mog = cv2.createBackgroundSubtractorMOG2(
            history=self.config.n_train,
            varThreshold=float(self.config.noise_k**2),
            detectShadows=True,
        )
        self._mog.setShadowThreshold(float(self.config.shadow_ratio_min))
        self._seen = 0

    @property
    def ready(self) -> bool:
        return self._seen >= self.config.n_train

    def update(self, frame: NDArray[np.uint8]) -> ForegroundMask:
        """Per-frame entry point (see :class:`BackgroundModel`)."""
        _check_frame(frame)
        cfg = self.config
        small_in = frame
        if cfg.scale != 1.0:
            small_in = cv2.resize(
                frame, _work_size(frame.shape, cfg.scale), interpolation=cv2.INTER_AREA
            )
        training = not self.ready
        rate = -1.0 if training else self.learning_rate
        raw = self._mog.apply(small_in, learningRate=rate)
        self._seen += 1
        if training:
            h, w = frame.shape[:2]
            return ForegroundMask(np.zeros((h, w), np.uint8), np.zeros((h, w), bool), False)
        shadow = raw == 127
        small = np.where(raw == 255, np.uint8(255), np.uint8(0))
        small = clean_mask(small, cfg.open_size, cfg.close_size)
        return _to_full_res(small, shadow, frame.shape)
