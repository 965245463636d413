"""Scenario specification: the data model of a scripted scene, validated on load.

A scenario spec is a YAML file with four parts: the environment layout, the
luggage items, the actors (people) with their behaviour timelines, and the
sensors. Every coordinate is in the **world frame**: metres, right-handed,
``z`` up, the ground plane is ``z = 0``. Times are seconds from the start of
the scenario. Angles in degrees unless the field name says otherwise.

A spec may ``extends:`` another YAML file (path relative to itself); mappings
are deep-merged, lists and scalars of the child replace the parent's.

:func:`load_spec` validates the structure (pydantic, unknown fields rejected)
and then the semantics (waypoints on the floor, cameras that see the floor,
luggage set down only by its carrier, ...). Every failure raises one
:class:`~sim.errors.VigilError` naming the file, the field and the problem.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from sim.errors import VigilError

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
RGB = tuple[Annotated[int, Field(ge=0, le=255)], ...]

PositiveFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# ----------------------------------------------------------------------------- environment


class Floor(_Strict):
    """Axis-aligned rectangular floor, tiled in a two-tone pattern."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float
    tile_m: PositiveFloat = 0.6
    colors: tuple[RGB, RGB] = ((182, 176, 166), (150, 144, 136))

    @field_validator("x_max")
    @classmethod
    def _x_order(cls, v: float, info: Any) -> float:
        if "x_min" in info.data and v <= info.data["x_min"]:
            raise ValueError("must be greater than x_min")
        return v

    @field_validator("y_max")
    @classmethod
    def _y_order(cls, v: float, info: Any) -> float:
        if "y_min" in info.data and v <= info.data["y_min"]:
            raise ValueError("must be greater than y_min")
        return v

    def contains(self, xy: Vec2, margin: float = 0.0) -> bool:
        x, y = xy
        return (
            self.x_min + margin <= x <= self.x_max - margin
            and self.y_min + margin <= y <= self.y_max - margin
        )


class Prop(_Strict):
    """A static box-shaped body (pillar, bench, desk, wall segment, ...).

    ``center`` is the footprint centre on the floor, ``size`` the full extent
    (x, y, z) in the prop's own frame before the ``yaw_deg`` rotation about z;
    the prop stands on the floor (``z`` from 0 to ``size[2]``) unless
    ``elevation`` lifts it.
    """

    kind: Literal["pillar", "bench", "wall", "desk", "chair", "table", "box", "kiosk", "door"]
    center: Vec2
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    yaw_deg: float = 0.0
    elevation: NonNegFloat = 0.0
    color: RGB = (170, 170, 175)
    solid: bool = True


class Environment(_Strict):
    name: str
    floor: Floor
    wall_height: PositiveFloat = 4.0
    wall_color: RGB = (205, 200, 190)
    props: list[Prop] = []


# ----------------------------------------------------------------------------- luggage


LuggageKind = Literal["rucksack", "backpack", "suitcase", "briefcase", "ski_gear_carrier"]


class Luggage(_Strict):
    id: Annotated[int, Field(ge=1, le=65535)]
    kind: LuggageKind
    color: RGB | None = None


# ----------------------------------------------------------------------------- behaviours


class _Step(_Strict):
    """Fields shared by all steps: ``at`` waits (standing) until that absolute time."""

    at: NonNegFloat | None = None


class Enter(_Step):
    """Appear at a point (the first step of a timeline); ``at`` is the entry time."""

    point: Vec2
    heading_deg: float | None = None


class Walk(_Step):
    """Walk along waypoints at a constant speed (m/s)."""

    to: list[Vec2] = Field(min_length=1)
    speed: PositiveFloat = 1.3


class Wander(_Step):
    """Loiter inside an area: walk between random points for ``duration`` s."""

    area: tuple[float, float, float, float]  # x_min, y_min, x_max, y_max
    duration: PositiveFloat
    speed: PositiveFloat = 0.7
    pause_s: NonNegFloat = 1.5


class Stand(_Step):
    """Stand still for ``duration`` s, or until absolute time ``until``."""

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None


class Sit(_Step):
    """Sit at a point (on a chair) for ``duration`` s or until ``until``; small fidgets."""

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None
    seat_height: PositiveFloat = 0.45


class SetDown(_Step):
    """Set a carried luggage item down at ``point`` (default: 0.45 m in front)."""

    luggage: int
    point: Vec2 | None = None
    duration: PositiveFloat = 1.0


class PickUp(_Step):
    """Pick a luggage item up from the floor (the actor must be within 1 m of it)."""

    luggage: int
    duration: PositiveFloat = 1.0


class Meet(_Step):
    """Walk up to another actor and stop ``distance`` m from where they are."""

    actor: int
    distance: PositiveFloat = 1.0
    speed: PositiveFloat = 1.2


class WalkWith(_Step):
    """Move as a group with another actor, at ``offset`` (m, in the leader's frame:
    x forward, y left), until the leader's timeline ends or for ``duration`` s."""

    actor: int
    offset: Vec2 = (0.0, 0.7)
    duration: PositiveFloat | None = None


class Leave(_Step):
    """Walk to the exit through ``via`` waypoints and disappear."""

    via: list[Vec2] = Field(min_length=1)
    speed: PositiveFloat = 1.3


STEP_TYPES: dict[str, type[_Step]] = {
    "enter": Enter,
    "walk": Walk,
    "wander": Wander,
    "stand": Stand,
    "sit": Sit,
    "set_down": SetDown,
    "pick_up": PickUp,
    "meet": Meet,
    "walk_with": WalkWith,
    "leave": Leave,
}


class Appearance(_Strict):
    shirt: RGB | None = None
    trousers: RGB | None = None
    skin: RGB | None = None
    hair: RGB | None = None


class Actor(_Strict):
    """A person with a behaviour timeline.

    ``timeline`` is a list of one-key mappings ``{behaviour_name: {params}}``;
    it is parsed into typed steps by :func:`parse_step`.
    """

    id: Annotated[int, Field(ge=1, le=65535)]
    type: Literal["person"] = "person"
    role: str = "passerby"
    height: Annotated[float, Field(ge=1.2, le=2.2)] | None = None
    build: Annotated[float, Field(ge=0.7, le=1.4)] | None = None
    appearance: Appearance = Appearance()
    carries: list[int] = []
    timeline: list[dict[str, dict[str, Any]]] = Field(min_length=1)


# ----------------------------------------------------------------------------- sensors


class Camera(_Strict):
    """A calibrated pinhole camera looking from ``position`` towards ``look_at``.

    Intrinsics in pixels; ``dist`` are OpenCV's (k1, k2, p1, p2, k3).
    """

    name: str = Field(pattern=r"^[A-Za-z0-9_-]+$")
    width: Annotated[int, Field(ge=16, le=4096)] = 720
    height: Annotated[int, Field(ge=16, le=4096)] = 576
    fps: PositiveFloat = 25.0
    fx: PositiveFloat
    fy: PositiveFloat
    cx: float | None = None
    cy: float | None = None
    dist: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    position: Vec3
    look_at: Vec3
    noise_sigma: NonNegFloat = 2.5
    jpeg_quality: Annotated[int, Field(ge=10, le=100)] = 85


class Lighting(_Strict):
    """A directional key light (the sun or ceiling array) plus ambient light."""

    direction: Vec3 = (-0.35, 0.45, -1.0)  # direction the light travels, world frame
    intensity: PositiveFloat = 3.2
    ambient: Annotated[float, Field(ge=0, le=1)] = 0.38
    shadow_strength: Annotated[float, Field(ge=0, le=1)] = 0.45
    shadow_blur_px: NonNegFloat = 5.0


class Sensors(_Strict):
    cameras: list[Camera] = []


class Jitter(_Strict):
    """Per-seed variation applied to every seed except ``canonical_seed``."""

    position_m: NonNegFloat = 0.15
    time_s: NonNegFloat = 0.6
    speed_frac: NonNegFloat = 0.05


class Targets(_Strict):
    """Reference values the script is meant to reproduce (not used to compute truth)."""

    source: str = ""
    warning_frame: int | None = None
    alarm_frame: int | None = None
    luggage_xy: Vec2 | None = None
    persons: int | None = None
    luggage: int | None = None


class ScenarioSpec(_Strict):
    name: str
    description: str
    duration: PositiveFloat
    tick_hz: PositiveFloat = 25.0
    canonical_seed: int = 0
    environment: Environment
    lighting: Lighting = Lighting()
    luggage: list[Luggage] = []
    actors: list[Actor] = []
    sensors: Sensors = Sensors()
    jitter: Jitter = Jitter()
    targets: Targets | None = None


# ----------------------------------------------------------------------------- loading


def parse_step(raw: dict[str, Any], where: str) -> tuple[str, _Step]:
    """Parse one timeline entry ``{name: {params}}`` into a typed step.

    Raises:
        VigilError: for an unknown behaviour or invalid parameters (field = ``where``).
    """
    if not isinstance(raw, dict) or len(raw) != 1:
        raise VigilError(
            "a timeline step must be a mapping with exactly one behaviour", field=where
        )
    ((name, params),) = raw.items()
    cls = STEP_TYPES.get(name)
    if cls is None:
        known = ", ".join(sorted(STEP_TYPES))
        raise VigilError(f"unknown behaviour {name!r} (known: {known})", field=where)
    try:
        return name, cls.model_validate(params or {})
    except ValidationError as exc:
        raise _from_validation(exc, prefix=f"{where}.{name}") from None


def _loc_to_str(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _from_validation(exc: ValidationError, prefix: str = "") -> VigilError:
    err = exc.errors()[0]
    loc = _loc_to_str(tuple(p for p in err["loc"] if not str(p).startswith("function-")))
    field = ".".join(p for p in (prefix, loc) if p) if not loc.startswith("[") else prefix + loc
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        msg = "unknown field"
    elif err["type"] == "missing":
        msg = "required field is missing"
    if "input" in err and err["type"] not in ("missing", "extra_forbidden"):
        shown = repr(err["input"])
        if len(shown) < 60:
            msg += f" (got {shown})"
    extra = f" (+{len(exc.errors()) - 1} more problems)" if len(exc.errors()) > 1 else ""
    return VigilError(msg + extra, field=field or None)


def _deep_merge(base: dict[str, Any], child: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in child.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _read_yaml(path: Path, seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    if path in seen:
        raise VigilError("circular 'extends'", file=path, field="extends")
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise VigilError("file not found", file=path) from None
    except OSError as exc:
        raise VigilError(f"cannot read file: {exc.strerror}", file=path) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        problem = getattr(exc, "problem", None) or "not valid YAML"
        raise VigilError(f"invalid YAML: {problem}", file=path, field=where) from None
    if not isinstance(data, dict):
        raise VigilError("a scenario spec must be a YAML mapping", file=path)
    parent = data.pop("extends", None)
    if parent is not None:
        if not isinstance(parent, str):
            raise VigilError("must be a relative file path", file=path, field="extends")
        base = _read_yaml((path.parent / parent).resolve(), (*seen, path))
        data = _deep_merge(base, data)
    return data


def spec_from_dict(data: dict[str, Any], file: str | Path = "<spec>") -> ScenarioSpec:
    """Validate a raw mapping into a :class:`ScenarioSpec` (structure and semantics)."""
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise _from_validation(exc).with_file(file) from None
    from scenarios.validate import check_semantics  # local import: validate imports spec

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
