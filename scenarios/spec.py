"""Scenario specs: loading, merging and validating a spec file.

A scenario spec is a YAML file (the models are in :mod:`scenarios.models`, re-exported
here). A spec may ``extends:`` another YAML file (path relative to itself); mappings
are deep-merged, lists and scalars of the child replace the parent's. Files are read
with the limits of :mod:`contracts.safe_yaml` (size, aliases, nesting).

:func:`load_spec` validates the structure (pydantic, unknown fields rejected)
and then the semantics (waypoints on the floor, cameras that see the floor,
luggage set down only by its carrier, ...). Every failure raises one
:class:`~contracts.errors.VigilError` naming the file, the field and the problem.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import ValidationError

from contracts.errors import VigilError
from contracts.safe_yaml import read_yaml_file
from contracts.validation import from_validation
from scenarios.models import (
    MAX_DURATION_S,
    MAX_TICK_HZ,
    MOTION_CLASSES,
    RGB,
    RUN_MIN_SPEED,
    STEP_TYPES,
    WAIT_ACTIVITY,
    Actor,
    After,
    Appearance,
    AppearanceStyle,
    Burst,
    Camera,
    CarryStyle,
    Concourse,
    Crowd,
    DeskWorkers,
    Enter,
    Environment,
    Fall,
    Fetch,
    Floor,
    Follow,
    Generator,
    Jitter,
    Laser,
    Leave,
    LightDrift,
    Lighting,
    Luggage,
    LuggageKind,
    Meet,
    Movers,
    NonNegFloat,
    ObjectId,
    PickUp,
    Pingpong,
    PlayPingpong,
    PoissonRoutes,
    PositiveFloat,
    Prop,
    PushedKind,
    Pushes,
    Route,
    Run,
    ScenarioSpec,
    Scene,
    Seat,
    Sensors,
    SetDown,
    Sit,
    Stand,
    SunPatch,
    Talk,
    Targets,
    Vec2,
    Vec3,
    Wait,
    Walk,
    WalkWith,
    Wander,
    parse_step,
)
from scenarios.validate import check_semantics

__all__ = [
    "MAX_DURATION_S",
    "MAX_TICK_HZ",
    "MOTION_CLASSES",
    "RGB",
    "RUN_MIN_SPEED",
    "STEP_TYPES",
    "WAIT_ACTIVITY",
    "Actor",
    "After",
    "Appearance",
    "AppearanceStyle",
    "Burst",
    "Camera",
    "CarryStyle",
    "Concourse",
    "Crowd",
    "DeskWorkers",
    "Enter",
    "Environment",
    "Fall",
    "Fetch",
    "Floor",
    "Follow",
    "Generator",
    "Jitter",
    "Laser",
    "Leave",
    "LightDrift",
    "Lighting",
    "Luggage",
    "LuggageKind",
    "Meet",
    "Movers",
    "NonNegFloat",
    "ObjectId",
    "PickUp",
    "Pingpong",
    "PlayPingpong",
    "PoissonRoutes",
    "PositiveFloat",
    "Prop",
    "PushedKind",
    "Pushes",
    "Route",
    "Run",
    "ScenarioSpec",
    "Scene",
    "Seat",
    "Sensors",
    "SetDown",
    "Sit",
    "Stand",
    "SunPatch",
    "Talk",
    "Targets",
    "Vec2",
    "Vec3",
    "Wait",
    "Walk",
    "WalkWith",
    "Wander",
    "load_spec",
    "parse_step",
    "spec_from_dict",
    "spec_to_dict",
]


def _deep_merge(base: dict[str, Any], child: dict[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``child``: mappings merge recursively, anything else replaces."""
    out = dict(base)
    for key, value in child.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _read_yaml(path: Path, seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The raw mapping of the spec file ``path`` with its ``extends`` chain merged in.

    ``seen`` are the files further down the chain (a circular ``extends`` is an error).
    """
    if path in seen:
        raise VigilError("circular 'extends'", file=path, field="extends")
    data = read_yaml_file(path, what="spec file")
    if not isinstance(data, dict):
        raise VigilError("a scenario spec must be a YAML mapping", file=path)
    parent = data.pop("extends", None)
    if parent is not None:
        if not isinstance(parent, str) or not parent.strip():
            raise VigilError("must be a relative file path", file=path, field="extends")
        try:
            base_path = (path.parent / parent).resolve()
            found = base_path.is_file()
        except (OSError, ValueError):  # a NUL byte, a name too long, ...
            raise VigilError(
                f"not a usable file path: {parent[:60]!r}", file=path, field="extends"
            ) from None
        if not found:
            raise VigilError(
                f"base spec {parent[:200]!r} not found (looked for {base_path})",
                file=path,
                field="extends",
            )
        base = _read_yaml(base_path, (*seen, path))
        data = _deep_merge(base, data)
    return data


def spec_from_dict(data: dict[str, Any], file: str | Path = "<spec>") -> ScenarioSpec:
    """Validate a raw mapping into a :class:`ScenarioSpec` (structure and semantics)."""
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc).with_file(file) from None
    try:
        check_semantics(spec)
    except VigilError as exc:
        raise exc.with_file(file) from None
    return spec


def load_spec(path: str | Path) -> ScenarioSpec:
    """Load, merge (``extends``) and validate a scenario spec file."""
    path = Path(path).resolve()
    return spec_from_dict(_read_yaml(path), file=path)


def spec_to_dict(spec: ScenarioSpec) -> dict[str, Any]:
    """A JSON/YAML-serialisable mapping of the fully resolved spec."""
    return spec.model_dump(mode="json")
