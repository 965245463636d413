"""Sensors as views: combined needs, the simulation reading them, the sensor registry."""

from __future__ import annotations

import copy

import pytest

from scenarios.spec import spec_from_dict
from sim.sensors import (
    SENSOR_FACTORIES,
    GenerateContext,
    SensorNeeds,
    SimNeeds,
    build_sensors,
    combine_needs,
)
from sim.simulate import Simulation

CAM = SensorNeeds(pose=True)
OFF = SensorNeeds()
LASER_PB = SensorNeeds(pose=True, pose_strides=(2,), bodies=True)
LASER_AN = SensorNeeds(pose=True, pose_strides=(2,), bodies=False)


@pytest.mark.parametrize(
    ("needs", "want"),
    [
        ([], SimNeeds(pose=False, pose_strides=None, bodies=False)),
        ([OFF], SimNeeds(pose=False, pose_strides=None, bodies=False)),
        ([CAM], SimNeeds(pose=True, pose_strides=None, bodies=False)),
        ([CAM, LASER_PB], SimNeeds(pose=True, pose_strides=None, bodies=True)),
        ([CAM, LASER_AN], SimNeeds(pose=True, pose_strides=None, bodies=False)),
        ([OFF, LASER_AN], SimNeeds(pose=True, pose_strides=(2,), bodies=False)),
        ([OFF, LASER_PB], SimNeeds(pose=True, pose_strides=(2,), bodies=True)),
        (
            [SensorNeeds(pose=True, pose_strides=(4, 2)), LASER_AN],
            SimNeeds(pose=True, pose_strides=(2, 4), bodies=False),
        ),
    ],
)
def test_combine_needs(needs, want):
    """The generator's posing and body rules (cameras: every tick, no bodies; lasers:
    scan ticks, bodies only for the pybullet caster; nobody posing: nothing)."""
    assert combine_needs(needs) == want


def test_pose_at_strides():
    n = SimNeeds(pose=True, pose_strides=(3, 5))
    assert [k for k in range(16) if n.pose_at(k)] == [0, 3, 5, 6, 9, 10, 12, 15]
    assert not SimNeeds(pose=False).pose_at(0)
    assert all(SimNeeds(pose=True).pose_at(k) for k in range(5))


def test_simulation_poses_only_where_needed(base_spec):
    d = copy.deepcopy(base_spec)
    d["duration"] = 2.0
    spec = spec_from_dict(d)
    sim = Simulation(spec, needs=SimNeeds(pose=True, pose_strides=(5,), bodies=False))
    posed = {st.tick: [p.poses is not None for p in st.persons] for st in sim.ticks()}
    assert any(posed.values())
    for k, flags in posed.items():
        assert all(f == (k % 5 == 0) for f in flags), k
    assert sim.needs.bodies is False


def test_build_sensors_follow_the_spec(base_spec):
    spec = spec_from_dict(base_spec)
    ctx = GenerateContext(seed=0, duration=1.0, render=False)
    sensors = build_sensors(spec, ctx)
    assert [type(s).__name__ for s in sensors] == ["CameraSensor"]
    assert sensors[0].needs() == OFF  # not rendered: cameras need nothing
    with_lasers = copy.deepcopy(base_spec)
    with_lasers["sensors"]["lasers"] = [{"name": "las", "position": [-4.9, 0.0], "rate_hz": 12.5}]
    spec2 = spec_from_dict(with_lasers)
    names = [type(s).__name__ for s in build_sensors(spec2, ctx)]
    assert names == ["CameraSensor", "LaserRig"]
    off = GenerateContext(seed=0, duration=1.0, render=False, lasers=False)
    assert [type(s).__name__ for s in build_sensors(spec2, off)] == ["CameraSensor"]
    assert list(SENSOR_FACTORIES) == ["cameras", "lasers"]
