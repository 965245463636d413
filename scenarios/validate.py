"""Semantic checks of a scenario spec, beyond its structure.

Run by :func:`scenarios.spec.spec_from_dict` after pydantic validation. Each
check raises :class:`~sim.errors.VigilError` with the field path of the problem.
"""

from __future__ import annotations

import numpy as np

from scenarios.spec import ScenarioSpec
from sim.errors import VigilError

#: A camera must see at least this fraction of a grid laid over the floor.
MIN_FLOOR_IN_VIEW = 0.01


def check_semantics(spec: ScenarioSpec) -> None:
    """Raise :class:`VigilError` on the first semantic problem of ``spec``."""
    ids: dict[int, str] = {}
    for i, lug in enumerate(spec.luggage):
        if lug.id in ids:
            raise VigilError(
                f"id {lug.id} is already used by {ids[lug.id]}", field=f"luggage[{i}].id"
            )
        ids[lug.id] = f"luggage[{i}]"
    for i, actor in enumerate(spec.actors):
        if actor.id in ids:
            raise VigilError(
                f"id {actor.id} is already used by {ids[actor.id]}", field=f"actors[{i}].id"
            )
        ids[actor.id] = f"actors[{i}]"
    luggage_ids = {lug.id for lug in spec.luggage}
    for i, actor in enumerate(spec.actors):
        for k, lid in enumerate(actor.carries):
            if lid not in luggage_ids:
                raise VigilError(
                    f"luggage {lid} is not declared under 'luggage'",
                    field=f"actors[{i}].carries[{k}]",
                )
    names = set()
    floor = spec.environment.floor
    from sim.camera import PinholeCamera

    for i, cam in enumerate(spec.sensors.cameras):
        where = f"sensors.cameras[{i}]"
        if cam.name in names:
            raise VigilError(f"camera name {cam.name!r} is used twice", field=f"{where}.name")
        names.add(cam.name)
        if not floor.contains((cam.position[0], cam.position[1])):
            raise VigilError(
                f"camera {cam.name!r} stands outside the walls of the floor "
                f"(x in [{floor.x_min}, {floor.x_max}], y in [{floor.y_min}, {floor.y_max}]) "
                "and would see only a wall",
                field=f"{where}.position",
            )
        try:
            model = PinholeCamera.from_spec(cam)
        except ValueError as exc:
            raise VigilError(str(exc), field=f"{where}.look_at") from None
        frac = model.sees_floor_fraction((floor.x_min, floor.x_max), (floor.y_min, floor.y_max))
        if frac < MIN_FLOOR_IN_VIEW:
            raise VigilError(
                f"camera {cam.name!r} looks at nothing: no part of the floor is in view "
                f"(check position and look_at)",
                field=f"{where}.look_at",
            )
    # Dry-run the behaviour compiler: catches luggage set down by non-carriers,
    # waypoints off the floor, steps that start in the past, dangling actor refs.
    from scenarios.behaviours import compile_scenario

    compile_scenario(spec, np.random.default_rng(spec.canonical_seed), jitter=False)
