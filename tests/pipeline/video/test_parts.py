"""Stacked torso/legs tracks of one person get one identity (pipeline.video.parts)."""

from __future__ import annotations

import numpy as np

from pipeline.video.combine import CombinedObject, CombinedTracks
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.parts import PartsConfig, merge_stacked_parts, stacked_frames
from pipeline.video.trajectory import Trajectory


def _span(m: GroundPlaneMapper, x: float, y: float, z0: float, z1: float, w: float):
    """Image box (x, y, w, h) px from height ``z0`` to ``z1`` (m) above ground point (x, y)."""
    lo, hi = m.world_to_image(np.array([[x, y, z0], [x, y, z1]]))
    return (float(lo[0] - w / 2), float(hi[1]), float(w), float(lo[1] - hi[1]))


def _tracks(*tracks: tuple[int, dict[int, tuple[float, float, float, float]]]) -> CombinedTracks:
    frames: dict[int, list[CombinedObject]] = {}
    for tid, boxes in tracks:
        for f, bx in boxes.items():
            frames.setdefault(f, []).append(CombinedObject(tid, "human", bx))
    return CombinedTracks(frames, {tid: ("human", tid) for tid, _ in tracks}, {})


def test_legs_and_torso_of_one_walker_become_one_track_with_the_whole_box(
    pets_mapper: GroundPlaneMapper,
) -> None:
    m = pets_mapper
    x = {f: -2.0 + 0.04 * f for f in range(60)}
    legs = {f: _span(m, x[f], 2.0, 0.0, 0.8, 30.0) for f in range(0, 60)}
    torso = {f: _span(m, x[f], 2.0, 0.9, 1.75, 34.0) for f in range(10, 50)}
    out, mapping = merge_stacked_parts(_tracks((1, legs), (2, torso)), m, PartsConfig())
    assert mapping == {2: 1}
    traj = out.trajectories()
    assert sorted(traj) == [1] and traj[1].frames == list(range(60))
    whole = _span(m, x[30], 2.0, 0.0, 1.75, 34.0)
    box = traj[1].boxes[30]  # the union: from the torso's top to the legs' bottom
    np.testing.assert_allclose([box[1], box[3]], [whole[1], whole[3]], atol=1e-6)
    assert box[0] == min(legs[30][0], torso[30][0]) and box[2] >= 34.0
    assert traj[1].boxes[5] == legs[5]  # the legs alone where the torso is not tracked
    _, off = merge_stacked_parts(_tracks((1, legs), (2, torso)), m, PartsConfig(enabled=False))
    assert off == {}


def test_two_people_one_behind_the_other_stay_two(pets_mapper: GroundPlaneMapper) -> None:
    m = pets_mapper
    near = {f: _span(m, 0.5, -0.5, 0.0, 1.75, 30.0) for f in range(40)}
    far = {f: _span(m, -0.5, 0.5, 0.0, 1.75, 24.0) for f in range(40)}  # 1.4 m behind on the ray
    _, mapping = merge_stacked_parts(_tracks((1, near), (2, far)), m, PartsConfig())
    assert mapping == {}  # their union is 1.3 persons tall
    # a lower box that is a whole person is no legs, even where the union would fit
    above = {f: _span(m, 0.5, -0.5, 1.5, 2.05, 24.0) for f in range(40)}
    _, mapping = merge_stacked_parts(_tracks((1, near), (2, above)), m, PartsConfig())
    assert mapping == {}
    loose = PartsConfig(max_part_ratio=1.1)
    _, mapping = merge_stacked_parts(_tracks((1, near), (2, above)), m, loose)
    assert mapping == {2: 1}


def test_parts_side_by_side_or_too_few_frames_are_not_joined(
    pets_mapper: GroundPlaneMapper,
) -> None:
    m = pets_mapper
    legs = {f: _span(m, 0.0, 2.0, 0.0, 0.8, 30.0) for f in range(40)}
    aside = {f: _span(m, 1.0, 2.0, 0.9, 1.75, 30.0) for f in range(40)}  # 1 m to the side
    common, ok, _ = stacked_frames(Trajectory(1, legs), Trajectory(2, aside), m, PartsConfig())
    assert common.size == 40 and not ok.any()
    torso = {f: _span(m, 0.0, 2.0, 0.9, 1.75, 30.0) for f in range(40)}
    brief = {f: torso[f] for f in range(15)}  # fewer common frames than min_frames (20)
    _, mapping = merge_stacked_parts(_tracks((1, legs), (2, brief)), m, PartsConfig())
    assert mapping == {}
    _, mapping = merge_stacked_parts(_tracks((1, legs), (2, torso)), m, PartsConfig())
    assert mapping == {2: 1}
