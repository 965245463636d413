"""Movers in the simulation: geometry (sim/vehicles.py), their waist-height laser
cross-sections with both casters, and their truth (class, position ahead of the pusher)."""

from __future__ import annotations

import math

import numpy as np
import pyarrow.parquet as pq
import pytest

from scenarios.appearance import Appearance
from sim.vehicles import CRANK_M, bicycle, pushchair, trolley

RIDER = Appearance((200, 30, 30), (30, 30, 90), (220, 180, 150), (40, 30, 20), 1.75, 1.0)


def _capsule_ends(T: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    return T[:3, 3], T[:3, 3] - T[:3, 2] * length


@pytest.mark.parametrize("distance", [0.0, 0.7, 1.9, 3.3])
def test_rider_legs_keep_their_lengths_and_reach_the_pedals(distance):
    v = bicycle(RIDER, (20, 20, 20))
    P = v.poses(2.0, -1.0, math.pi / 2, distance)
    thigh, _ = v.leg_sizes
    for i_thigh, i_shin in ((-4, -3), (-2, -1)):
        hip, knee = _capsule_ends(P[i_thigh], v.parts[i_thigh].dims[1])
        knee2, foot = _capsule_ends(P[i_shin], v.parts[i_shin].dims[1])
        np.testing.assert_allclose(knee, knee2, atol=1e-9)
        assert np.linalg.norm(knee - hip) == pytest.approx(thigh)
        # the foot is on the crank circle (0.30 m up, CRANK_M around the bottom bracket)
        assert 0.30 - CRANK_M - 1e-9 <= foot[2] <= 0.30 + CRANK_M + 1e-9
    # heading +y: the bicycle's front wheel lies 0.52 m north of the centre
    front = P[[p.name for p in v.parts].index("front_wheel")][:3, 3]
    np.testing.assert_allclose(front, [2.0, -0.48, 0.34], atol=1e-9)


def _z_range(part, T) -> tuple[float, float]:
    if part.kind == "capsule":
        a, b = _capsule_ends(T, part.dims[1])
        return min(a[2], b[2]) - part.dims[0], max(a[2], b[2]) + part.dims[0]
    if part.kind == "sphere":
        return T[2, 3] - part.dims[0], T[2, 3] + part.dims[0]
    h = (
        np.abs(T[2, :3]) @ np.asarray(part.dims)
        if part.kind == "box"
        else np.sqrt((T[2, :3] ** 2) @ np.asarray(part.dims) ** 2)
    )
    c = T[2, 3] + (T[:3, :3] @ np.asarray(part.offset))[2]
    return c - h, c + h


def test_what_a_waist_height_plane_cuts():
    """At 0.9 m: a cyclist's hips, thighs, stem and saddle, not its wheels or top tube; a
    trolley's basket (not its handle above); a pushchair's seat, hood and frame."""
    for v, cut, below in (
        (bicycle(RIDER, (0, 0, 0)), {"pelvis", "stem", "thigh_1", "thigh_-1"},
         {"rear_wheel", "front_wheel", "top_tube", "down_tube"}),
        (trolley((200, 0, 0)), {"basket"}, {"tray", "castor", "handle", "handle_post"}),
        (pushchair((0, 0, 200)), {"hood", "rear_leg"}, {"wheel", "handle"}),
    ):  # fmt: skip
        P = v.poses(0.0, 0.0, 0.3, 0.0)
        hit = {p.name for p, T in zip(v.parts, P, strict=True) if _z_range(p, T)[0] <= 0.9 <=
               _z_range(p, T)[1]}  # fmt: skip
        assert cut <= hit, (v.kind, hit)
        assert not below & hit, (v.kind, below & hit)


SCENE = {
    "name": "movers-laser",
    "description": "a cyclist and a trolley stand in front of a waist-height laser",
    "duration": 1.0,
    "tick_hz": 10,
    "environment": {"name": "room", "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5}},
    "actors": [
        {"id": 1, "type": "bicycle", "timeline": [
            {"enter": {"point": [-1.5, 0.0], "at": 0.0, "heading_deg": 0}},
            {"stand": {"duration": 5.0}}]},
        {"id": 2, "pushes": {"kind": "trolley", "id": 3}, "timeline": [
            {"enter": {"point": [1.2, 0.0], "at": 0.0, "heading_deg": 0}},
            {"stand": {"duration": 5.0}}]},
    ],
    "sensors": {"lasers": [{"name": "laser1", "position": [0.0, -4.5], "yaw_deg": 90,
                            "noise_sigma_m": 0.0, "dropout_prob": 0.0}]},
}  # fmt: skip


@pytest.fixture(scope="module")
def laser_scene(tmp_path_factory):
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    out = {}
    for caster in ("analytic", "pybullet"):
        path, _ = generate(
            spec_from_dict(SCENE), tmp_path_factory.mktemp(caster) / "ds", render=False,
            laser_caster=caster,
        )  # fmt: skip
        out[caster] = path
    return out


def test_cyclist_cross_section_at_waist_height(laser_scene):
    from scenarios.spec import spec_from_dict
    from sim.laser import LaserModel, read_scans

    m = LaserModel.from_spec(spec_from_dict(SCENE).sensors.lasers[0])
    for caster, ds in laser_scene.items():
        s = read_scans(ds, "laser1")
        hit, rng = s["hit_id"][0], s["true_range"][0]
        xy = m.to_world(rng)
        bike = xy[hit == 1]
        # two parts cut the plane: the rider's hips/thighs around x = -1.75 (0.25 m behind
        # the centre) and the stem, a 2-4 cm tube, around x = -1.14
        hips, stem = bike[bike[:, 0] < -1.45], bike[bike[:, 0] >= -1.45]
        assert len(hips) >= 3 and len(stem) >= 1, caster
        assert hips[:, 0].min() > -2.0 and hips[:, 0].max() < -1.45, caster
        assert np.ptp(stem[:, 0]) < 0.06 and abs(stem[:, 0].mean() + 1.14) < 0.04, caster
        trolley_pts = xy[hit == 3]
        # the basket (0.84 m long, centred 0.75 m ahead of the pusher at x = 1.2)
        assert trolley_pts[:, 0].min() > 1.95 - 0.43 - 0.02 and len(trolley_pts) >= 10, caster
        assert trolley_pts[:, 0].max() < 1.95 + 0.43, caster
    a, b = (read_scans(laser_scene[c], "laser1")["hit_id"] for c in ("analytic", "pybullet"))
    assert (a == b).mean() > 0.99


def test_truth_classes_and_trolley_ahead_of_its_pusher(laser_scene):
    t = pq.read_table(laser_scene["analytic"] / "truth" / "trajectories.parquet").to_pandas()
    assert dict(zip(t.id, t.type, strict=True)) == {1: "bicycle", 2: "person", 3: "trolley"}
    p, q = t[t.id == 2].reset_index(), t[t.id == 3].reset_index()
    np.testing.assert_allclose(q.x - p.x, 0.75 * np.cos(p.heading), atol=1e-9)
    np.testing.assert_allclose(q.y - p.y, 0.75 * np.sin(p.heading), atol=1e-9)
    import json

    objs = json.loads((laser_scene["analytic"] / "truth" / "objects.json").read_text())["objects"]
    assert {o["id"]: o["type"] for o in objs} == {1: "bicycle", 2: "person", 3: "trolley"}
    assert [o["pushed_by"] for o in objs if o["id"] == 3] == [2]


def test_cyclists_leave_the_walkers_social_force_unchanged():
    """Walkers who meet head-on are steered by the social force; a cyclist riding
    through them changes none of their tracks (cyclists are outside the crowd model)."""
    import copy

    from scenarios.spec import spec_from_dict
    from sim.simulate import Simulation

    walkers = {
        **copy.deepcopy(SCENE),
        "duration": 8.0,
        "crowd": {"enabled": True},
        "sensors": {},
        "actors": [
            {"id": 1, "timeline": [{"enter": {"point": [-4.0, 0.0], "at": 0.0}},
                                   {"leave": {"via": [[4.0, 0.0]], "speed": 1.2}}]},
            {"id": 2, "timeline": [{"enter": {"point": [4.0, 0.1], "at": 0.0}},
                                   {"leave": {"via": [[-4.0, 0.1]], "speed": 1.2}}]},
        ],
    }  # fmt: skip
    with_bike = copy.deepcopy(walkers)
    with_bike["actors"].append(
        {
            "id": 3,
            "type": "bicycle",
            "timeline": [
                {"enter": {"point": [0.0, -4.5], "at": 2.5, "heading_deg": 90}},
                {"leave": {"via": [[0.0, 4.5]], "speed": 4.0}},
            ],
        }
    )
    a = Simulation(spec_from_dict(walkers), seed=0, pose_people=False)
    b = Simulation(spec_from_dict(with_bike), seed=0, pose_people=False)
    assert np.abs(a.plans[1].xy[:, 1]).max() > 0.05  # the two walkers did steer
    for pid in (1, 2):
        np.testing.assert_array_equal(a.plans[pid].xy, b.plans[pid].xy)
    assert b.plans[3].xy[:, 0].max() == pytest.approx(0.0)  # the cyclist rode straight
