"""Fall and run poses of the mannequin: a fallen person lies on the floor (and its truth
box is wider than tall), a runner's gait differs from a walker's."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from contracts import schemas
from sim.camera import PinholeCamera, look_at_rotation
from sim.camera_job import box_truth
from sim.geometry import part_mesh
from sim.mannequin import (
    RUN_GAIT_SPEED,
    Appearance,
    body_parts,
    fall_angle,
    pose_parts,
    stride_scale,
)
from sim.simulate import PersonState, TickState

A = Appearance(
    height=1.75,
    build=1.0,
    shirt=(200, 40, 40),
    trousers=(40, 40, 90),
    skin=(220, 180, 150),
    hair=(40, 30, 20),
)
VERTS = [np.asarray(part_mesh(p).convex_hull.vertices) for p in body_parts(A)]


def _world_verts(poses: np.ndarray) -> np.ndarray:
    return np.concatenate([v @ poses[k][:3, :3].T + poses[k][:3, 3] for k, v in enumerate(VERTS)])


def test_a_lying_person_rests_on_the_floor_with_the_pelvis_above_the_root():
    poses = pose_parts(A, 2.0, 1.0, 0.0, 0.0, 0.0, "lie")
    v = _world_verts(poses)
    assert v[:, 2].min() == pytest.approx(0.0, abs=0.01)  # touches the floor, not below
    for part in (1, 5, 7, 11):  # torso, thigh, shin, upper arm: each rests on the floor
        vp = VERTS[part] @ poses[part][:3, :3].T + poses[part][:3, 3]
        assert vp[:, 2].min() == pytest.approx(0.0, abs=0.02), part
    assert v[:, 2].max() < 0.45  # a body 1.75 m tall, lying: well below knee height
    assert v[:, 0].max() - v[:, 0].min() > 1.6  # stretched out along the heading
    np.testing.assert_allclose(poses[0][:2, 3], [2.0, 1.0], atol=1e-9)  # pelvis over root
    assert poses[3][0, 3] < 2.0 - 0.5  # the head lies behind (heading +x, on its back)


def test_fall_and_get_up_move_between_standing_and_lying():
    assert fall_angle("fall", 0.0) == 0.0 and fall_angle("fall", 1.0) == pytest.approx(math.pi / 2)
    assert fall_angle("get_up", 1.0) == pytest.approx(0.0)
    assert fall_angle("stand", 0.5) == 0.0
    heights = [
        _world_verts(pose_parts(A, 0, 0, 0, 0, 0, "fall", progress=p))[:, 2].max()
        for p in (0.0, 0.5, 1.0)
    ]
    assert heights[0] > 1.5  # upright at the start
    assert heights[0] > heights[1] > heights[2]
    np.testing.assert_allclose(
        pose_parts(A, 0, 0, 0, 0, 0, "fall", progress=0.0),
        pose_parts(A, 0, 0, 0, 0, 0, "stand"),
        atol=1e-12,
    )


def _box(posture: str, heading: float) -> tuple[float, float]:
    """Width and height (px) of the full-extent truth box of a person at the origin seen
    by a PETS-like elevated camera 9 m away looking along +y."""
    pos = np.array([0.0, -9.0, 5.0])
    R = look_at_rotation(pos, np.array([0.0, 0.0, 0.0]))
    K = np.array([[900.0, 0, 360], [0, 900.0, 288], [0, 0, 1]])
    cam = PinholeCamera("c", 720, 576, 25.0, K, np.zeros(5), R, -R @ pos)
    poses = pose_parts(A, 0.0, 0.0, heading, 0.0, 0.0, posture)
    state = TickState(0, 0.0, [PersonState(1, 0.0, 0.0, heading, 0.0, 0.0, posture, "", poses)])
    renderer = SimpleNamespace(
        part_vertices={1: VERTS}, luggage_vertices={}, bg_depth=np.full((576, 720), np.inf)
    )
    rows = {k: [] for k in schemas.BOX_FIELDS}
    box_truth(cam, renderer, state, 0, None, rows)
    return rows["full_x1"][0] - rows["full_x0"][0], rows["full_y1"][0] - rows["full_y0"][0]


def test_the_truth_box_of_a_fallen_person_is_wider_than_tall():
    w, h = _box("stand", 0.0)
    assert h > 2 * w  # standing: tall and narrow
    w, h = _box("lie", 0.0)  # lying across the view
    assert w > 2 * h


def test_running_gait_differs_from_walking_and_lengthens_the_stride():
    assert stride_scale(np.array([0.0, 1.3, RUN_GAIT_SPEED]))[2] == 1.0
    assert (stride_scale(np.array([0.0, 1.3, 2.0])) == 1.0).all()
    assert stride_scale(np.array([3.5]))[0] > 1.3
    walk = pose_parts(A, 0, 0, 0, math.pi / 2, 1.8, "stand")
    run = pose_parts(A, 0, 0, 0, math.pi / 2, 3.2, "stand", running=True)
    # the torso leans forward about the hips and the swing is wider
    assert run[1][0, 3] > walk[1][0, 3] + 0.05

    def reach(p):  # forward extent of the feet
        return abs(p[9][0, 3] - p[10][0, 3])

    assert reach(run) > reach(walk)
    # walking speeds, and fast moves that are no run, keep the walking gait
    np.testing.assert_array_equal(
        pose_parts(A, 0, 0, 0, 1.0, 2.0, "stand", running=True), pose_parts(A, 0, 0, 0, 1.0, 2.0)
    )
    fast_walk = pose_parts(A, 0, 0, 0, math.pi / 2, 3.2, "stand")
    assert abs(fast_walk[1][0, 3] - walk[1][0, 3]) < 1e-9  # no lean without running
