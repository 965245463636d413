"""The ``laser_height`` knob: moves every laser's scan plane, range-checked."""

from __future__ import annotations

import pytest

from bench.variants import LEG_LEVEL_HEIGHT_M, apply_knobs
from contracts.errors import VigilError
from scenarios.registry import resolve


def test_laser_height_moves_every_laser_and_nothing_else():
    spec, _ = resolve("corridor")
    legs = apply_knobs(spec, {"laser_height": LEG_LEVEL_HEIGHT_M})
    assert [las.height for las in legs.sensors.lasers] == [0.3, 0.3]
    assert [las.height for las in spec.sensors.lasers] == [0.9, 0.9]  # the input is unchanged
    strip = [las.model_dump(exclude={"height"}) for las in legs.sensors.lasers]
    assert strip == [las.model_dump(exclude={"height"}) for las in spec.sensors.lasers]
    assert resolve("corridor-legs")[0].sensors.lasers == legs.sensors.lasers


@pytest.mark.parametrize("scene", ["corridor", "lab-pingpong", "courtyard"])
def test_every_laser_scene_has_its_leg_level_preset(scene):
    # `<scene>-legs` is `<scene>` with the laser_height knob at leg level, nothing else
    spec, _ = resolve(scene)
    legs, _ = resolve(f"{scene}-legs")
    knob = apply_knobs(spec, {"laser_height": LEG_LEVEL_HEIGHT_M})
    assert legs.sensors == knob.sensors
    assert legs.model_dump(exclude={"name", "description", "sensors"}) == knob.model_dump(
        exclude={"name", "description", "sensors"}
    )


@pytest.mark.parametrize("bad", [0.0, -0.3, 3.5, float("nan"), "low", True])
def test_laser_height_out_of_range_is_one_error(bad):
    spec, _ = resolve("corridor")
    with pytest.raises(VigilError, match=r"knobs\.laser_height"):
        apply_knobs(spec, {"laser_height": bad})
