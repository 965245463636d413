import numpy as np
import pytest

from pipeline.video.background import BackgroundConfig, MedianBackground, Mog2Background
from pipeline.video.synthetic import MovingRect, ShadowRegion, render_frame

RECT = MovingRect((40, 30, 30, 50), colour=(40, 40, 220))
SHADOW = ShadowRegion((90, 70, 50, 30), ratio=0.6)


def _scene(background_image: np.ndarray, seed: int) -> tuple[list[np.ndarray], np.ndarray]:
    rng = np.random.default_rng(seed)
    train = [render_frame(background_image, [], f, rng=rng) for f in range(30)]
    test = render_frame(background_image, [RECT], 0, [SHADOW], rng=rng)
    return train, test


def _rect_mask(shape: tuple[int, ...]) -> np.ndarray:
    m = np.zeros(shape[:2], bool)
    m[30:80, 40:70] = True
    return m


def _shadow_mask(shape: tuple[int, ...]) -> np.ndarray:
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return ((xx - 115) / 25) ** 2 + ((yy - 85) / 15) ** 2 <= 1.0


@pytest.mark.parametrize("scale", [0.5, 1.0])
def test_median_background_recovers_rect_and_rejects_shadow(
    background_image: np.ndarray, scale: float
) -> None:
    train, frame = _scene(background_image, seed=1)
    bg = MedianBackground(BackgroundConfig(n_train=30, max_samples=15, scale=scale)).fit(train)
    fg = bg.apply(frame)
    mask = fg.mask > 0
    rect = _rect_mask(frame.shape)
    shadow = _shadow_mask(frame.shape)
    assert mask[rect].mean() > 0.95
    assert mask[~rect].mean() < 0.01
    assert mask[shadow].mean() < 0.02
    assert fg.shadow[shadow].mean() > 0.8  # the shadow was seen and explained
    assert not fg.shadow[rect].any()


def test_shadow_test_is_what_rejects_the_shadow(background_image: np.ndarray) -> None:
    train, frame = _scene(background_image, seed=2)
    cfg = BackgroundConfig(n_train=30, shadow_ratio_min=0.95, shadow_ratio_max=1.0)
    fg = MedianBackground(cfg).fit(train).apply(frame)
    # A ratio band that excludes 0.6 must leave the darkened region as foreground.
    assert (fg.mask > 0)[_shadow_mask(frame.shape)].mean() > 0.8


def test_online_update_trains_then_segments(background_image: np.ndarray) -> None:
    train, frame = _scene(background_image, seed=3)
    bg = MedianBackground(BackgroundConfig(n_train=10))
    outs = [bg.update(f) for f in train[:10]]
    assert not any(o.ready for o in outs)
    assert all(not o.mask.any() for o in outs)
    assert bg.ready
    fg = bg.update(frame)
    assert fg.ready
    assert (fg.mask > 0)[_rect_mask(frame.shape)].mean() > 0.95


def test_mog2_background_recovers_rect(background_image: np.ndarray) -> None:
    train, frame = _scene(background_image, seed=4)
    bg = Mog2Background(BackgroundConfig(n_train=30))
    for f in train:
        bg.update(f)
    fg = bg.update(frame)
    mask = fg.mask > 0
    rect = _rect_mask(frame.shape)
    assert mask[rect].mean() > 0.9
    assert mask[~rect].mean() < 0.02
    shadow = _shadow_mask(frame.shape)
    assert mask[shadow].mean() < 0.05
    assert fg.shadow[shadow].mean() > 0.8


def test_errors(background_image: np.ndarray) -> None:
    bg = MedianBackground(BackgroundConfig(n_train=2))
    with pytest.raises(RuntimeError):
        bg.apply(background_image)
    with pytest.raises(ValueError):
        bg.update(background_image[..., 0])
    bg.fit([background_image, background_image])
    with pytest.raises(ValueError):
        bg.apply(background_image[:50])
    with pytest.raises(ValueError):
        BackgroundConfig(scale=0.0)


def test_median_ignores_objects_moving_during_training(background_image: np.ndarray) -> None:
    rng = np.random.default_rng(5)
    walker = MovingRect((0, 30, 20, 50), (5, 0), (40, 40, 220))
    train = [render_frame(background_image, [walker], f, rng=rng) for f in range(30)]
    bg = MedianBackground(BackgroundConfig(n_train=30, max_samples=30)).fit(train)
    empty = render_frame(background_image, [], 0, rng=rng)
    assert (bg.apply(empty).mask > 0).mean() < 0.005
