import cv2
import numpy as np
import pytest

from pipeline.video.background import (
    BackgroundConfig,
    MedianBackground,
    Mog2Background,
    shadow_texture,
)
from pipeline.video.synthetic import MovingRect, ShadowRegion, render_frame

RECT = MovingRect((40, 30, 30, 50), colour=(40, 40, 220))
SHADOW = ShadowRegion((90, 70, 50, 30), ratio=0.6)
SOFT_SHADOW = ShadowRegion(SHADOW.box, SHADOW.ratio, blur=4.0)  # the renderer's soft edge


def _scene(
    background_image: np.ndarray, seed: int, hard: bool = False
) -> tuple[list[np.ndarray], np.ndarray]:
    """Training frames and a test frame with RECT and SHADOW's ellipse, soft-edged (as the
    renderer draws shadows) unless ``hard``."""
    rng = np.random.default_rng(seed)
    train = [render_frame(background_image, [], f, rng=rng) for f in range(30)]
    shadow = SHADOW if hard else SOFT_SHADOW
    return train, render_frame(background_image, [RECT], 0, [shadow], rng=rng)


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


def test_shadow_texture_closed_form() -> None:
    """Flat and linear ratio images have no texture; a 3×3-mean residual is exact."""
    yy, xx = np.mgrid[:9, :11].astype(np.float32)
    none = np.zeros((9, 11), bool)
    assert np.allclose(shadow_texture(np.full((9, 11), 0.6, np.float32), none, 5), 0.0)
    ramp = 0.5 + 0.04 * xx + 0.01 * yy  # a soft shadow edge: a ramp
    assert shadow_texture(ramp, none, 5)[3:-3, 3:-3].max() < 1e-5  # (the border replicates)
    # one bright pixel (+0.09) in a flat 0.6 field: residual 0.08 at it, -0.01 at its 8
    # neighbours, so over the 3×3 window around it the rms is sqrt((0.08² + 8·0.01²) / 9)
    spot = np.full((9, 11), 0.6, np.float32)
    spot[4, 5] += 0.09
    expect = np.sqrt((0.08**2 + 8 * 0.01**2) / 9)
    assert shadow_texture(spot, none, 3)[4, 5] == pytest.approx(expect, abs=1e-6)
    # solid foreground pixels are left out: wild values there change nothing
    solid = np.zeros((9, 11), bool)
    solid[:, :3] = True
    wild = spot.copy()
    wild[:, :3] = np.float32(7.0)
    assert np.allclose(shadow_texture(wild, solid, 3)[:, 4:], shadow_texture(spot, solid, 3)[:, 4:])


def _grey_floor(seed: int) -> np.ndarray:
    """(60, 80, 3) uint8 grey floor: a smooth random shading (grey 140–180) and a fixed
    per-pixel grain (σ 10 grey levels), the texture a cast shadow keeps."""
    rng = np.random.default_rng(seed)
    coarse = rng.uniform(140, 180, size=(8, 10)).astype(np.float32)
    g = cv2.resize(coarse, (80, 60), interpolation=cv2.INTER_CUBIC)
    g = g + rng.normal(0, 10, size=g.shape).astype(np.float32)
    return np.repeat(np.clip(g, 0, 255)[..., None], 3, axis=2).astype(np.uint8)


def _noisy(floor: np.ndarray, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """``n`` copies of ``floor`` with Gaussian pixel noise (σ 1.5 grey levels)."""
    noise = [rng.normal(0, 1.5, floor.shape) for _ in range(n)]
    return [np.clip(floor + e, 0, 255).astype(np.uint8) for e in noise]


@pytest.mark.parametrize("size", [5, 0])
def test_textured_floor_darkened_is_shadow_flat_pale_patch_is_foreground(size: int) -> None:
    """A grey textured floor: a soft-edged darkened patch keeps the floor's texture (shadow);
    a flat grey "shirt" above dark "trousers" passes the brightness/chromaticity test too
    (grey on grey), but hides the texture: foreground — only with the texture test on
    (``size`` 0 = off)."""
    floor = _grey_floor(3)
    rng = np.random.default_rng(4)
    train = _noisy(floor, rng, 10)
    cfg = BackgroundConfig(n_train=10, scale=1.0, shadow_texture_size=size)
    bg = MedianBackground(cfg).fit(train)
    box = np.zeros(floor.shape[:2], np.float32)
    box[15:45, 8:32] = 1.0
    factor = 1.0 - 0.4 * cv2.GaussianBlur(box, (0, 0), 2.0)
    frame = floor * factor[..., None]
    pale = np.zeros(floor.shape[:2], bool)
    pale[22:40, 48:72] = True  # 18 rows: within shadow_texture_below of the trousers
    frame[pale] = 0.7 * floor[pale].mean()
    frame[40:55, 48:72] = 20.0  # dark trousers below the shirt
    frame = np.clip(frame + rng.normal(0, 1.5, floor.shape), 0, 255).astype(np.uint8)
    fg = bg.apply(frame)
    mask = fg.mask > 0
    inner = np.zeros_like(pale)
    inner[18:42, 11:29] = True
    assert mask[inner].mean() < 0.02
    assert fg.shadow[inner].mean() > 0.95
    if size:
        assert mask[pale].mean() > 0.9
        assert fg.shadow[pale].mean() < 0.05
    else:
        assert fg.shadow[pale].mean() > 0.5  # the brightness test alone takes it for shadow


def test_hard_shadow_on_the_floor_stays_shadow(background_image: np.ndarray) -> None:
    """A hard-edged shadow (a step in the brightness ratio): its edge is rough, but with
    nothing solid below it in its columns it stays shadow (``shadow_texture_below``);
    without that condition a rim about 3 px deep becomes foreground."""
    train, frame = _scene(background_image, seed=6, hard=True)
    ell = _shadow_mask(frame.shape).astype(np.uint8)
    interior = cv2.erode(ell, np.ones((7, 7), np.uint8)) > 0  # 3 px in from the edge
    fit = MedianBackground(BackgroundConfig(n_train=30, max_samples=15, scale=1.0)).fit(train)
    assert (fit.apply(frame).mask > 0)[ell > 0].mean() < 0.02
    cfg = BackgroundConfig(n_train=30, max_samples=15, scale=1.0, shadow_texture_below=0)
    mask = MedianBackground(cfg).fit(train).apply(frame).mask > 0
    assert mask[interior].mean() < 0.02
    assert mask[ell > 0].mean() > 0.05  # the rim


def test_texture_window_must_be_odd() -> None:
    with pytest.raises(ValueError):
        BackgroundConfig(shadow_texture_size=4)


def test_texture_over_the_candidates_window_equals_the_whole_image() -> None:
    from pipeline.video.background import _reach_window

    rng = np.random.default_rng(8)
    alpha = rng.uniform(0.4, 1.0, (40, 50)).astype(np.float32)
    solid = rng.random((40, 50)) < 0.2
    for sel_box in ((slice(10, 14), slice(20, 31)), (slice(0, 3), slice(45, 50))):
        sel = np.zeros((40, 50), bool)
        sel[sel_box] = True
        win = _reach_window(sel, 5 // 2 + 1)
        part = shadow_texture(alpha[win], solid[win], 5)[sel[win]]
        np.testing.assert_allclose(part, shadow_texture(alpha, solid, 5)[sel], atol=1e-5)


def test_rough_rim_of_a_solid_object_over_the_floor_stays_shadow() -> None:
    """A dark square whose 1-px anti-aliased rim mixes it with the grey floor (55 % floor):
    the rim is grey, in the brightness band and rough (floor on one side). Its bottom and
    side pixels have only floor below them (``shadow_texture_below``), so they stay
    shadow and the object's mask does not grow there (as without the texture test);
    without that condition the whole rim becomes foreground."""
    floor = _grey_floor(5)
    rng = np.random.default_rng(6)
    train = _noisy(floor, rng, 10)
    frame = floor.astype(np.float32)
    frame[20:40, 30:50] = 15.0
    rim = np.zeros(floor.shape[:2], bool)
    rim[19:41, 29:51] = True
    rim[20:40, 30:50] = False
    frame[rim] = 0.55 * floor[rim] + 0.45 * 15.0  # grey, α ≈ 0.59: a shadow candidate
    frame = np.clip(frame + rng.normal(0, 1.5, floor.shape), 0, 255).astype(np.uint8)
    for below, rim_fg in ((20, False), (0, True)):
        cfg = BackgroundConfig(n_train=10, scale=1.0, shadow_texture_below=below, open_size=0)
        mask = MedianBackground(cfg).fit(train).apply(frame).mask > 0
        assert mask[20:40, 30:50].all()
        assert (mask[rim].mean() > 0.5) == rim_fg
        assert mask[40, 30:50].any() == rim_fg  # the bottom rim
