"""Semantic checks of a scenario spec, beyond its structure.

Run by :func:`scenarios.spec.spec_from_dict` after pydantic validation (this module
imports :mod:`scenarios.models`, never :mod:`scenarios.spec`). Each
check raises :class:`~contracts.errors.VigilError` with the field path of the problem.
"""

from __future__ import annotations

import numpy as np

from contracts.camera import PinholeCamera
from contracts.errors import VigilError
from scenarios.behaviours import _inside_prop, compile_scenario
from scenarios.budget import check_session
from scenarios.models import ScenarioSpec
from scenarios.movers import check_movers
from scenarios.population import check_population, with_population

#: A camera must see at least this fraction of a grid laid over the floor.
MIN_FLOOR_IN_VIEW = 0.01


def check_semantics(spec: ScenarioSpec) -> None:
    """Raise :class:`VigilError` on the first semantic problem of ``spec``."""
    check_session(spec)  # ticks, crowd steps and actors of the spec's own session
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
    names: set[str] = set()
    floor = spec.environment.floor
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
    _check_props(spec)
    check_movers(spec)
    _check_lasers(spec, names)
    if spec.population:
        check_population(spec)
    # Dry-run the behaviour compiler: catches luggage set down by non-carriers,
    # waypoints off the floor, steps that start in the past, dangling actor refs.
    compile_scenario(spec, np.random.default_rng(spec.canonical_seed), jitter=False)
    # (after the dry run, which names a set_down by a non-carrier more precisely)
    carried = {lid for actor in spec.actors for lid in actor.carries}
    for i, lug in enumerate(spec.luggage):
        if lug.id not in carried:
            # a bag enters the scene only with its carrier (there is no 'placed at')
            raise VigilError(
                f"luggage {lug.id} is carried in by no actor (add it to an actor's 'carries')",
                field=f"luggage[{i}].id",
            )
    if spec.population:
        # ... and the population generators, over a short session.
        short, _ = with_population(spec, spec.canonical_seed, min(spec.duration, DRY_RUN_S))
        try:
            compile_scenario(short, np.random.default_rng(spec.canonical_seed), jitter=False)
        except VigilError as exc:
            raise VigilError(
                f"a generated actor cannot be compiled ({exc.field}: {exc.problem})",
                field="population",
            ) from None


#: session length (s) over which population generators are dry-run at load time
DRY_RUN_S = 900.0
#: prop kinds that may stand on legs
LEGGED_KINDS = {"desk", "table", "chair", "pingpong_table"}


def _check_props(spec: ScenarioSpec) -> None:
    for i, p in enumerate(spec.environment.props):
        where = f"environment.props[{i}]"
        if p.legs and p.kind not in LEGGED_KINDS:
            raise VigilError(
                f"a {p.kind} cannot stand on legs (only {', '.join(sorted(LEGGED_KINDS))})",
                field=f"{where}.legs",
            )
        legged = p.legs or p.kind == "pingpong_table"
        if legged and p.elevation != 0:
            raise VigilError(
                "furniture on legs stands on the floor: size[2] is the height of its top, "
                "leave elevation at 0",
                field=f"{where}.elevation",
            )
        if legged and p.top_m >= p.size[2]:
            raise VigilError(
                f"top_m ({p.top_m}) must be thinner than the top height size[2] ({p.size[2]})",
                field=f"{where}.top_m",
            )
        if legged and 2 * p.leg_m >= min(p.size[0], p.size[1]):
            raise VigilError("legs are wider than the top", field=f"{where}.leg_m")
        if p.backrest_m > 0 and p.kind != "chair":
            raise VigilError("only a chair has a backrest", field=f"{where}.backrest_m")


def _check_lasers(spec: ScenarioSpec, names: set[str]) -> None:
    floor = spec.environment.floor
    for i, las in enumerate(spec.sensors.lasers):
        where = f"sensors.lasers[{i}]"
        if las.name in names:
            raise VigilError(f"sensor name {las.name!r} is used twice", field=f"{where}.name")
        names.add(las.name)
        x, y = las.position
        if not floor.contains((x, y)):
            raise VigilError(
                f"laser {las.name!r} at ({x:.2f}, {y:.2f}) is off the floor "
                f"(x in [{floor.x_min}, {floor.x_max}], y in [{floor.y_min}, {floor.y_max}]); "
                "mount it on the floor, along an edge",
                field=f"{where}.position",
            )
        if not floor.contains((x, y), margin=0.02):
            raise VigilError(
                f"laser {las.name!r} sits on the wall surface; move it at least 2 cm inside "
                "the floor so its beams start in free space",
                field=f"{where}.position",
            )
        for k, prop in enumerate(spec.environment.props):
            if not prop.solid:
                continue
            z0, z1 = prop.elevation, prop.elevation + prop.size[2]
            legged = prop.legs or prop.kind == "pingpong_table"
            if legged:
                z0 = z1 - prop.top_m
            if z0 <= las.height <= z1 and _inside_prop((x, y), prop):
                raise VigilError(
                    f"laser {las.name!r} is inside environment.props[{k}] ({prop.kind}) at "
                    f"its height {las.height} m",
                    field=f"{where}.position",
                )
        steps = las.fov_deg / las.resolution_deg
        if abs(steps - round(steps)) > 1e-6:
            raise VigilError(
                f"fov_deg ({las.fov_deg}) must be a whole multiple of resolution_deg "
                f"({las.resolution_deg})",
                field=f"{where}.resolution_deg",
            )
        if las.range_min >= las.range_max:
            raise VigilError(
                f"range_min ({las.range_min}) must be less than range_max ({las.range_max})",
                field=f"{where}.range_min",
            )
        ratio = spec.tick_hz / las.rate_hz
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise VigilError(
                f"rate_hz ({las.rate_hz}) must divide the simulation rate tick_hz "
                f"({spec.tick_hz}) so that every scan falls on a tick",
                field=f"{where}.rate_hz",
            )
