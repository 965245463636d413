"""The truth's "in the scene" rule: filmed body points, props hide, glimpses dropped."""

from __future__ import annotations

import numpy as np

from contracts.camera import PinholeCamera, look_at_rotation
from contracts.event_rules import (
    body_points,
    drop_glimpses,
    filmed,
    hidden_by_boxes,
    posture_height,
)


def _camera() -> PinholeCamera:
    """At (0, −10, 3) looking at (0, 0, 1): a person at the origin fills the middle."""
    pos = np.array([0.0, -10.0, 3.0])
    R = look_at_rotation(pos, np.array([0.0, 0.0, 1.0]))
    K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
    return PinholeCamera("c", 640, 480, 25.0, K, np.zeros(5), R, -R @ pos)


def test_body_points_stand_on_the_floor_point_across_the_line_of_sight() -> None:
    pts = body_points([[0.0, 0.0]], 2.0, [0.0, -10.0, 3.0])[0]
    assert pts.shape == (21, 3)
    assert np.allclose(pts[:, 1], 0.0)  # across the line of sight = along x here
    assert np.allclose(sorted(set(np.round(pts[:, 0], 6))), [-0.15, 0.0, 0.15])
    assert np.isclose(pts[:, 2].min(), 0.1) and np.isclose(pts[:, 2].max(), 1.9)


def test_a_box_between_camera_and_point_hides_it_one_behind_or_beside_does_not() -> None:
    origin = np.array([0.0, -10.0, 1.0])
    pts = np.array([[0.0, 0.0, 1.0], [3.0, 0.0, 1.0], [0.0, -6.0, 1.0], [0.0, -5.0, 1.0]])
    box = np.array([[0.0, -5.0, 1.0, 1.0, 1.0, 2.0, 0.0]])  # 1 × 1 × 2 m at y = −5
    np.testing.assert_array_equal(hidden_by_boxes(origin, pts, box), [True, False, False, True])
    # rotated 45°: its corner reaches 0.707 m sideways, so a ray 0.6 m off is hidden
    rot = box.copy()
    rot[0, 6] = np.pi / 4
    side = np.array([[1.2, 0.0, 1.0]])  # passes x = 0.6 at y = −5
    assert not hidden_by_boxes(origin, side, box)[0] and hidden_by_boxes(origin, side, rot)[0]


def test_filmed_in_view_and_not_behind_a_prop() -> None:
    cam = _camera()
    pillar = np.array([[0.0, -5.0, 1.5, 1.0, 1.0, 3.0, 0.0]])
    xy = [[0.0, 0.0], [40.0, 0.0], [np.nan, np.nan]]
    np.testing.assert_array_equal(filmed(cam, xy, 1.8), [True, False, False])
    np.testing.assert_array_equal(filmed(cam, xy, 1.8, pillar), [False, False, False])
    low = np.array([[0.0, -5.0, 0.25, 1.0, 1.0, 0.5, 0.0]])  # a bench hides the legs only
    assert filmed(cam, [[0.0, 0.0]], 1.8, low)[0]


def test_glimpses_shorter_than_half_a_second_are_dropped() -> None:
    m = np.zeros(100, dtype=bool)
    m[10:12] = True  # 2 frames
    m[40:51] = True  # 11 frames
    m[60:72] = True  # 12 frames = frames_for(0.5 s) at 25 fps
    np.testing.assert_array_equal(np.flatnonzero(drop_glimpses(m, 25.0)), np.arange(60, 72))


def test_posture_height() -> None:
    assert posture_height(1.8, "stand") == 1.8 and np.isclose(posture_height(1.8, "sit"), 1.26)


def _brute(origin: np.ndarray, pts: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """The segment–box test by sampling each segment densely (no culling)."""
    t = np.linspace(0.0, 1.0, 2001)
    out = np.zeros(len(pts), dtype=bool)
    for b in boxes:
        c, s = np.cos(b[6]), np.sin(b[6])
        for k, p in enumerate(pts):
            seg = origin + t[:, None] * (p - origin) - b[:3]
            lx, ly = c * seg[:, 0] + s * seg[:, 1], -s * seg[:, 0] + c * seg[:, 1]
            inside = (np.abs(lx) < b[3] / 2) & (np.abs(ly) < b[4] / 2)
            inside &= np.abs(seg[:, 2]) < b[5] / 2
            out[k] |= bool(inside.any())
    return out


def test_bearing_culling_agrees_with_sampled_segments() -> None:
    rng = np.random.default_rng(7)
    origin = np.array([0.3, -0.2, 4.0])
    boxes = np.column_stack([rng.uniform(-4, 4, (6, 2)), rng.uniform(0.2, 1.5, 6),
                             rng.uniform(0.3, 1.5, (6, 2)), rng.uniform(0.4, 3.0, 6),
                             rng.uniform(-np.pi, np.pi, 6)])  # fmt: skip
    boxes[0, :2] = origin[:2]  # the camera above a box: no culling for that one
    pts = np.column_stack([rng.uniform(-6, 6, (60, 2)), rng.uniform(0.0, 2.0, 60)])
    got = hidden_by_boxes(origin, pts, boxes)
    want = _brute(origin, pts, boxes)
    assert got.any() and (~got).any()
    np.testing.assert_array_equal(got, want)
