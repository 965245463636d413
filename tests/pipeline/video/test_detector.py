import cv2
import numpy as np
import pytest

from pipeline.video.boxes import iou_matrix
from pipeline.video.detector import (
    HogPeopleDetector,
    MultiViewDetector,
    RegionDetector,
    merge_regions,
)


class AsymmetricTemplate:
    """Fake single-view detector: fires on a bright pixel only if its right neighbour is dark,
    i.e. it sees an 'L'-shaped pattern in one orientation only (like a profile detector)."""

    def __init__(self, size: tuple[int, int] = (10, 20)) -> None:
        self.size = size
        self.calls: list[tuple[int, int]] = []

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.calls.append(image.shape[:2])
        g = image[..., 1].astype(int)
        hit = (g[:, :-1] > 200) & (g[:, 1:] < 50)
        ys, xs = np.nonzero(hit)
        w, h = self.size
        boxes = np.array([[x + 0.5 - w / 2, y, w, h] for y, x in zip(ys, xs, strict=True)], float)
        return boxes.reshape(-1, 4), np.full(len(ys), 1.0)


def _marker_image(x: int, y: int, mirrored: bool) -> np.ndarray:
    img = np.full((60, 80, 3), 128, np.uint8)
    img[y, x] = (0, 255, 0)
    img[y, x + (-1 if mirrored else 1)] = (0, 0, 0)
    return img


@pytest.mark.parametrize("mirrored", [False, True])
def test_flipped_view_finds_the_mirrored_pattern_in_frame_coordinates(mirrored: bool) -> None:
    img = _marker_image(30, 10, mirrored)
    det = MultiViewDetector(AsymmetricTemplate(), use_flip=True)
    (d,) = det(img)
    assert d.view == ("flipped" if mirrored else "direct")
    # Box centred on the marker pixel centre (flipped boxes are mapped back: x' = W - x - w).
    assert d.box[0] + d.box[2] / 2 == pytest.approx(30.5)
    assert d.box[1] == 10


def test_single_view_misses_the_mirrored_pattern() -> None:
    img = _marker_image(30, 10, mirrored=True)
    assert MultiViewDetector(AsymmetricTemplate(), use_flip=False)(img) == []


def test_union_is_suppressed_by_nms() -> None:
    img = _marker_image(30, 10, mirrored=False)
    img[10, 29] = (0, 0, 0)  # now also visible in the mirrored view, same place
    dets = MultiViewDetector(AsymmetricTemplate(), use_flip=True)(img)
    assert len(dets) == 1


class GreenCentroid:
    """Fake detector: one fixed-size box centred on the centroid of pure-green pixels."""

    def __init__(self, size: tuple[int, int] = (10, 20)) -> None:
        self.size = size
        self.calls: list[tuple[int, int]] = []

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.calls.append(image.shape[:2])
        b, g, r = (image[..., k].astype(int) for k in range(3))
        ys, xs = np.nonzero((g > 200) & (r < 60) & (b < 60))
        if len(xs) == 0:
            return np.zeros((0, 4)), np.zeros(0)
        w, h = self.size
        cx, cy = xs.mean() + 0.5, ys.mean() + 0.5
        return np.array([[cx - w / 2, cy - h / 2, w, h]]), np.array([1.0])


def test_region_detector_upscales_crops_and_maps_back() -> None:
    frame = np.full((120, 160, 3), 128, np.uint8)
    frame[48:52, 98:102] = (0, 255, 0)  # centred at (100, 50)
    base = GreenCentroid(size=(10, 20))
    rd = RegionDetector(
        MultiViewDetector(base), target_height=100, margin=0.25, min_crop=(1, 1), max_scale=5
    )
    region = (90.0, 40.0, 20.0, 20.0)
    (d,) = rd(frame, [region])  # direct and flipped responses coincide → NMS keeps one
    # The crop (region + 25 % margin = 30 px) was scaled by target / region height = 100 / 20.
    assert base.calls[0] == (150, 150)
    # Fake boxes are 10×20 px in the crop → 2×4 px in the frame, centred on the marker.
    assert d.box[2:] == pytest.approx((2.0, 4.0))
    assert d.box[0] + d.box[2] / 2 == pytest.approx(100.0, abs=0.3)
    assert d.box[1] + d.box[3] / 2 == pytest.approx(50.0, abs=0.3)
    assert rd(frame, [(10.0, 10.0, 20.0, 20.0)]) == []  # nothing in that region


def test_region_detector_pads_small_crops() -> None:
    frame = np.full((120, 160, 3), 128, np.uint8)
    frame[48:52, 98:102] = (0, 255, 0)
    base = GreenCentroid()
    rd = RegionDetector(
        MultiViewDetector(base, use_flip=False), target_height=20, min_crop=(64, 128)
    )
    (d,) = rd(frame, [(90.0, 40.0, 20.0, 20.0)])
    assert base.calls[0] == (128, 64)  # padded to the HOG window size, scale 1
    assert d.box[0] + d.box[2] / 2 == pytest.approx(100.0, abs=0.3)


def test_merge_regions() -> None:
    merged = merge_regions([(0, 0, 10, 10), (5, 5, 10, 10), (50, 50, 5, 5)])
    assert sorted(merged) == [(0, 0, 15, 15), (50, 50, 5, 5)]


def _stick_figure(height: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    img = np.clip(190 + rng.normal(0, 4, (240, 200, 3)), 0, 255).astype(np.uint8)
    u, cx, top, col = height / 8.0, 100, 40, (40, 40, 40)
    cv2.circle(img, (cx, int(top + u * 0.6)), int(u * 0.55), col, -1)
    cv2.ellipse(img, (cx, int(top + u * 2.6)), (int(u), int(u * 1.6)), 0, 0, 360, col, -1)
    for s in (-1, 1):
        cv2.line(
            img,
            (int(cx + s * u * 0.4), int(top + 4 * u)),
            (int(cx + s * u * 0.7), top + height),
            col,
            max(1, int(u * 0.6)),
        )
        cv2.line(
            img,
            (int(cx + s * u * 0.9), int(top + 1.5 * u)),
            (int(cx + s * u * 1.2), int(top + 4.2 * u)),
            col,
            max(1, int(u * 0.4)),
        )
    return cv2.GaussianBlur(img, (3, 3), 0)


def test_hog_finds_a_small_figure_when_run_on_its_upscaled_region() -> None:
    img = _stick_figure(60)
    truth = (85.0, 40.0, 30.0, 60.0)
    dets = RegionDetector()(img, [truth])
    assert dets, "HOG should fire on the upscaled figure"
    best = max(dets, key=lambda d: iou_matrix([d.box], [truth])[0, 0])
    assert iou_matrix([best.box], [truth])[0, 0] > 0.5
    assert best.box[1] + best.box[3] == pytest.approx(100.0, abs=8)  # feet → ground plane


def test_hog_is_silent_on_texture_and_handles_tiny_images() -> None:
    rng = np.random.default_rng(3)
    flat = np.clip(128 + rng.normal(0, 3, (200, 120, 3)), 0, 255).astype(np.uint8)
    hog = HogPeopleDetector()
    boxes, scores = hog(flat)
    assert boxes.shape == (0, 4) and scores.shape == (0,)
    boxes, _ = hog(np.zeros((50, 30, 3), np.uint8))
    assert boxes.shape == (0, 4)
