"""The example SORT tracker (examples/sort_tracker): core on closed-form cases."""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def st():
    """The example package, imported from examples/ as a user would (not installed)."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        return {
            name: importlib.import_module(f"sort_tracker.{name}")
            for name in ("sort", "geometry", "detect")
        }
    finally:
        sys.path.remove(str(EXAMPLES))


def test_iou_closed_form(st):
    a = np.array([[0, 0, 10, 10]])
    b = np.array([[5, 0, 15, 10], [20, 20, 30, 30], [0, 0, 10, 10]])
    np.testing.assert_allclose(st["sort"].iou_matrix(a, b), [[50 / 150, 0.0, 1.0]])


def test_box_state_round_trip(st):
    box = np.array([10.0, 20.0, 40.0, 80.0])
    z = st["sort"].box_to_z(box)
    np.testing.assert_allclose(z.ravel(), [25.0, 50.0, 1800.0, 0.5])
    np.testing.assert_allclose(st["sort"].x_to_box(np.r_[z.ravel(), 0, 0, 0]), box)


def test_associate_gates_on_iou(st):
    dets = np.array([[0, 0, 10, 10], [100, 100, 110, 110]])
    preds = np.array([[1, 0, 11, 10], [300, 300, 310, 310]])
    matches, new, lost = st["sort"].associate(dets, preds, 0.3)
    assert matches == [(0, 0)] and new == [1] and lost == [1]


def _two_walkers(n: int) -> list[np.ndarray]:
    """Two 20×50 px boxes: one moving right 3 px/frame, one moving left 2 px/frame
    and down 1 px/frame, far apart (never overlapping)."""
    return [
        np.array(
            [
                [10 + 3 * k, 100, 30 + 3 * k, 150],
                [400 - 2 * k, 300 + k, 420 - 2 * k, 350 + k],
            ],
            dtype=float,
        )
        for k in range(n)
    ]


def test_two_linear_boxes_give_two_stable_tracks(st):
    tracker = st["sort"].Sort(max_age=3, min_hits=3, min_iou=0.3)
    frames = _two_walkers(40)
    out = [tracker.update(d) for d in frames]
    # both reported in every frame (the first min_hits frames are reported at once)
    assert all(len(o) == 2 for o in out)
    # the ids never change: id 1 is the first box, id 2 the second
    for dets, o in zip(frames, out, strict=True):
        by_id = dict(o)
        assert set(by_id) == {1, 2}
        np.testing.assert_allclose(by_id[1], dets[0], atol=0.5)
        np.testing.assert_allclose(by_id[2], dets[1], atol=0.5)
    # constant velocity is learned: the prediction one frame ahead is the true next box
    nxt = _two_walkers(41)[-1]
    preds = sorted((t.id, t.predict()) for t in tracker.tracks)
    np.testing.assert_allclose(preds[0][1], nxt[0], atol=0.5)
    np.testing.assert_allclose(preds[1][1], nxt[1], atol=0.5)


def test_track_survives_a_short_gap_and_keeps_its_id(st):
    tracker = st["sort"].Sort(max_age=3, min_hits=3, min_iou=0.3)
    frames = _two_walkers(30)
    for k, d in enumerate(frames):
        dets = d[1:] if 15 <= k < 17 else d  # the first box is missed for 2 frames
        out = dict(tracker.update(dets))
        if 15 <= k < 19:  # missed, then re-confirmed by min_hits consecutive hits
            assert set(out) == {2}
        elif k >= 19:
            assert set(out) == {1, 2}
    assert tracker.next_id == 3  # no new track was started: the id survived the gap


def test_new_track_waits_for_min_hits(st):
    tracker = st["sort"].Sort(max_age=1, min_hits=3, min_iou=0.3)
    for d in _two_walkers(5):
        tracker.update(d[:1])
    seen = [dict(tracker.update(d)) for d in _two_walkers(10)[5:]]
    # box 2 appears at frame 6 with a new id 2, reported from its third hit on
    assert [sorted(s) for s in seen] == [[1], [1], [1, 2], [1, 2], [1, 2]]


def _camera(st, tmp_path: Path):
    """A camera 5 m above the origin looking straight down (x right = world x,
    image y down = world −y)."""
    calib = {
        "name": "cam0",
        "K": [[500, 0, 320], [0, 500, 240], [0, 0, 1]],
        "dist": [0, 0, 0, 0, 0],
        "R": [[1, 0, 0], [0, -1, 0], [0, 0, -1]],
        "t": [0, 0, 5],
        "fps": 25,
    }
    p = tmp_path / "calibration.json"
    p.write_text(json.dumps(calib))
    return st["geometry"].Camera.load(p)


def test_ground_back_projection_closed_form(st, tmp_path):
    cam = _camera(st, tmp_path)
    np.testing.assert_allclose(cam.centre, [0, 0, 5])
    # pixel (320 + 100, 240 + 50): normalised (0.2, 0.1), ray hits z = 0 at (1, −0.5)
    np.testing.assert_allclose(cam.to_ground(np.array([[420.0, 290.0]])), [[1.0, -0.5]])
    xyz = np.array([[1.5, -2.0, 0.0], [-3.0, 0.25, 0.0]])
    np.testing.assert_allclose(cam.to_ground(cam.project(xyz)), xyz[:, :2], atol=1e-9)


def test_ground_rays_above_the_horizon_are_nan(st, tmp_path):
    cam = _camera(st, tmp_path)
    level = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # looking along world +y
    object.__setattr__(cam, "R", level)
    object.__setattr__(cam, "t", -level @ np.array([0.0, 0.0, 5.0]))
    xy = cam.to_ground(np.array([[320.0, 100.0], [320.0, 400.0]]))
    assert np.isnan(xy[0]).all() and np.isfinite(xy[1]).all()


def test_detector_finds_a_person_sized_blob(st, tmp_path):
    """Background frames, then a bright upright rectangle as tall as a 1.75 m person
    at its foot point (a person) and a flat one of the same width (luggage)."""
    cam = _camera(st, tmp_path)
    # looking straight down, an upright person's image height is the projection of
    # 1.75 m towards the camera: use a tilted camera so heights are well defined
    object.__setattr__(cam, "R", np.array([[1.0, 0, 0], [0, -0.6, -0.8], [0, 0.8, -0.6]]))
    object.__setattr__(cam, "t", -cam.R @ np.array([0.0, -6.0, 4.0]))
    det = st["detect"].Detector(cam, min_area=50)
    rng = np.random.default_rng(0)
    bg = np.full((480, 640, 3), 120, np.uint8)
    for _ in range(30):
        det.detect(np.clip(bg + rng.normal(0, 2, bg.shape), 0, 255).astype(np.uint8))
    foot = np.array([[320.0, 300.0]])
    h = round(float(cam.expected_height_px(foot, 1.75)[0]))
    frame = bg.copy()
    frame[300 - h : 300, 305:335] = 250  # person: 30 px wide, h px tall, feet at row 300
    frame[330:345, 100:130] = 250  # bag: 30 × 15 px
    found = det.detect(frame)
    assert len(found.person) == 1 and len(found.luggage) == 1
    np.testing.assert_allclose(found.person[0], [305, 300 - h, 335, 300], atol=1)
    np.testing.assert_allclose(found.luggage[0], [100, 330, 130, 345], atol=1)
