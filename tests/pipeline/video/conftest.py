"""Shared synthetic-scene fixtures for the video pipeline tests."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pytest

from pipeline.video.background import BackgroundConfig, MedianBackground
from pipeline.video.blobs import Blob, BlobExtractor
from pipeline.video.synthetic import MovingRect, ShadowRegion, render_frame, textured_background

W, H = 160, 120


@pytest.fixture(scope="session")
def background_image() -> np.ndarray:
    return textured_background(W, H, seed=7)


@pytest.fixture(scope="session")
def trained_median(background_image: np.ndarray) -> MedianBackground:
    rng = np.random.default_rng(11)
    frames = [render_frame(background_image, [], f, rng=rng) for f in range(30)]
    # Full resolution so blob boxes are pixel-exact on these tiny frames (at the default
    # scale 0.5, box edges are quantised to 2 px; test_background covers that setting).
    return MedianBackground(BackgroundConfig(n_train=30, max_samples=30, scale=1.0)).fit(frames)


SceneBlobs = Callable[..., list[list[Blob]]]


@pytest.fixture
def scene_blobs(background_image: np.ndarray, trained_median: MedianBackground) -> SceneBlobs:
    """Render ``n`` frames of ``rects`` and return the blobs of every frame."""

    def run(
        rects: Sequence[MovingRect],
        n: int,
        shadows: Sequence[ShadowRegion] = (),
        seed: int = 0,
        min_area: int = 30,
    ) -> list[list[Blob]]:
        rng = np.random.default_rng(seed)
        extractor = BlobExtractor(min_area=min_area)
        out = []
        for f in range(n):
            frame = render_frame(background_image, rects, f, shadows, rng=rng)
            out.append(extractor(trained_median.apply(frame).mask, frame))
        return out

    return run


@pytest.fixture(scope="session")
def pets_mapper():
    """Ground-plane mapper of a camera 5.5 m up at (7, −7) looking at the origin (like
    PETS cam3), 800 px focal length, no distortion."""
    from pipeline.video.ground_plane import GroundPlaneMapper

    c = np.array([7.0, -7.0, 5.5])
    z = -c / np.linalg.norm(c)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    r = np.stack([x, np.cross(z, x), z])
    k = [[800, 0, 360], [0, 800, 288], [0, 0, 1]]
    return GroundPlaneMapper({"K": k, "R": r.tolist(), "t": (-r @ c).tolist()})
