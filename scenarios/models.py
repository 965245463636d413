"""Scenario specification models: the data model of a scripted scene (pydantic).

A scenario spec has four parts: the environment layout, the luggage items, the actors
(people) with their behaviour timelines, and the sensors. Every coordinate is in the
**world frame**: metres, right-handed, ``z`` up, the ground plane is ``z = 0``. Times are
seconds from the start of the scenario. Angles in degrees unless the field name says
otherwise.

This module is the leaf of :mod:`scenarios`: it imports nothing from the package, so
:mod:`scenarios.behaviours`, :mod:`scenarios.population`, :mod:`scenarios.validate` and
:mod:`scenarios.spec` (loading) all import it without a cycle. :mod:`scenarios.spec`
re-exports every name.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from contracts.errors import VigilError
from contracts.validation import from_validation

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
RGB = tuple[Annotated[int, Field(ge=0, le=255)], ...]

PositiveFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]
#: an actor or luggage id (also where one is referred to): an integer 1–65535; strict, so a
#: YAML ``true`` (a bool) or ``2.0`` is refused rather than read as 1 or 2
ObjectId = Annotated[int, Field(ge=1, le=65535, strict=True)]


class _Strict(BaseModel):
    # NaN and ±inf are never meaningful in a scene (an infinite duration or tick rate
    # would hang the simulator, a NaN coordinate passes every range check)
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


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

    kind: Literal[
        "pillar",
        "bench",
        "wall",
        "desk",
        "chair",
        "table",
        "box",
        "kiosk",
        "door",
        "cabinet",
        "pingpong_table",
        # scene dressing (see :mod:`sim.props`): glass drawn transparent, the rest as boxes
        "glass_panel",
        "balustrade",
        "sign",
        "bin",
        "ticket_machine",
    ]
    center: Vec2
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    yaw_deg: float = 0.0
    elevation: NonNegFloat = 0.0
    color: RGB = (170, 170, 175)
    solid: bool = True
    #: furniture on legs (desk, table, chair; a ``pingpong_table`` always is): ``size[2]`` is
    #: the height of the top surface, the top is a slab of ``top_m`` on four square legs of
    #: side ``leg_m`` (see :mod:`sim.furniture`). A waist-height laser passes over such a
    #: top and sees only what reaches its height (backrests, nets, people).
    legs: bool = False
    top_m: Annotated[float, Field(gt=0, le=0.2)] = 0.03
    leg_m: Annotated[float, Field(gt=0, le=0.3)] = 0.05
    #: chairs: height of the backrest above the seat, on the prop's local -x side
    #: (the sitter faces local +x).
    backrest_m: NonNegFloat = 0.0


class Environment(_Strict):
    name: str
    floor: Floor
    wall_height: PositiveFloat = 4.0
    wall_color: RGB = (205, 200, 190)
    props: list[Prop] = []


# ----------------------------------------------------------------------------- luggage


LuggageKind = Literal["rucksack", "backpack", "suitcase", "briefcase", "ski_gear_carrier"]


#: how a bag is carried (see :data:`sim.luggage.CARRY_STYLES`): ``hand`` hangs from the
#: right hand, ``shoulder`` hangs at the left hip from a shoulder strap, ``pull`` is rolled
#: behind on its wheels (tilted back, one corner on the floor); ``None`` keeps the kind's
#: own pose (on the back for rucksacks, beside the right leg for a suitcase)
CarryStyle = Literal["hand", "shoulder", "pull"]


class Luggage(_Strict):
    id: ObjectId
    kind: LuggageKind
    color: RGB | None = None
    carry: CarryStyle | None = None


# ----------------------------------------------------------------------------- behaviours


class After(_Strict):
    """A relative trigger: the step starts when something else has happened, plus ``delay``.

    Exactly one of two forms:

    * ``{actor: 2, step: 3}`` — when actor 2 has *finished* its timeline step 3 (0-based,
      the index ``k`` of ``actors[i].timeline[k]`` in error messages). ``actor`` may be
      the step's own actor only for an earlier step.
    * ``{luggage: 101, event: set_down}`` — when luggage 101 is set down (``pick_up``:
      picked up), by whoever does it; ``nth`` (default 1) picks the n-th such event in
      time order.

    ``delay`` (s, ≥ 0, default 0) is added to the trigger time and is not jittered (the
    trigger itself moves with the other actor's jittered timeline). The actor waits
    standing until then; if it is still busy with its previous step at that time, the
    step starts as soon as that one ends (unlike ``at``, a trigger in the past is not an
    error: the step runs "once both have happened"). A step has ``at`` or ``after``, not
    both. On an ``enter`` the trigger is the entry time (for a re-entry it must come
    after the exit).

    Dependencies are per step and time, not per actor: a bag swap (A and B set their
    bags down, then each picks up the other's) compiles because each pick-up only waits
    for the other's set-down; a real cycle (each waits for a later step of the other)
    is reported in one line naming the actors.
    """

    actor: ObjectId | None = None
    step: Annotated[int, Field(ge=0)] | None = None
    luggage: ObjectId | None = None
    event: Literal["set_down", "pick_up"] | None = None
    nth: Annotated[int, Field(ge=1)] = 1
    delay: NonNegFloat = 0.0

    @model_validator(mode="after")
    def _one_form(self) -> After:
        by_actor = self.actor is not None or self.step is not None
        by_bag = self.luggage is not None or self.event is not None
        if by_actor == by_bag:
            raise ValueError("give either 'actor' and 'step' or 'luggage' and 'event' (not both)")
        if by_actor and (self.actor is None or self.step is None):
            raise ValueError("'actor' and 'step' go together")
        if by_bag and (self.luggage is None or self.event is None):
            raise ValueError("'luggage' and 'event' go together")
        if by_actor and self.nth != 1:
            raise ValueError("'nth' counts luggage events; it needs 'luggage' and 'event'")
        return self


class _Step(_Strict):
    """Fields shared by all steps: ``at`` waits (standing) until that absolute time;
    ``after`` (an :class:`After`) waits instead until another actor has finished one of
    its steps, or a bag has been set down / picked up, plus a delay.

    Each step class is the one declaration of its behaviour: its fields, and in the
    class variables below what it refers to and which truth activities it writes.
    A new behaviour is a step class here, an entry in :data:`STEP_TYPES` and a
    ``do_<name>`` method in :mod:`scenarios.behaviours`.
    """

    #: step fields that name another actor, whose timeline is compiled first (the
    #: dependency-cycle check follows them)
    ACTOR_REFS: ClassVar[tuple[str, ...]] = ()
    #: step fields that name a luggage item whose carrier is compiled first
    CARRIER_REFS: ClassVar[tuple[str, ...]] = ()
    #: step fields that name a luggage item the step sets down or picks up (its actor
    #: then changes that bag's history, which pick-ups and ``after`` triggers read)
    LUGGAGE_WRITES: ClassVar[tuple[str, ...]] = ()
    #: truth activity labels the behaviour writes → motion class (:data:`MOTION_CLASSES`)
    ACTIVITIES: ClassVar[dict[str, str]] = {}

    at: NonNegFloat | None = None
    after: After | None = None

    @model_validator(mode="after")
    def _at_or_after(self) -> _Step:
        if self.at is not None and self.after is not None:
            raise ValueError("give 'at' or 'after', not both")
        return self


class Enter(_Step):
    """Appear at a point; ``at`` is the entry time. The first step of a timeline; it may
    come again after a ``leave`` (the same person coming back later, ``at`` after the
    exit): the person is absent in between."""

    point: Vec2
    heading_deg: float | None = None


class Walk(_Step):
    """Walk along waypoints at a constant speed (m/s)."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"walk": "moving"}

    to: list[Vec2] = Field(min_length=1)
    speed: PositiveFloat = 1.3


#: slowest running speed, m/s (a ``run`` step is at least this fast, jitter included)
RUN_MIN_SPEED = 2.5


class Run(_Step):
    """Run along waypoints at a constant ``speed`` (m/s, at least :data:`RUN_MIN_SPEED`;
    per-seed jitter never takes it below). The mannequin switches to a running gait
    (longer strides, bent arms, forward lean) above a walking pace."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"run": "moving"}

    to: list[Vec2] = Field(min_length=1)
    speed: Annotated[float, Field(ge=RUN_MIN_SPEED, le=8.0)] = 3.2


class Fall(_Step):
    """Fall down where the person stands: going down takes ``fall_s`` s (the body tips
    backwards about the feet and ends lying on its back on the floor, the pelvis above
    the person's ground point, the head towards the heading's opposite side), then the
    person lies for ``duration`` s or until ``until`` and gets up in ``get_up_s`` s.
    With neither ``duration`` nor ``until`` the person lies there for the rest of the
    scenario (the step must then be the last of the timeline).

    Truth: activities ``fall``, ``lie``, ``get_up``; the same words as the posture.
    """

    ACTIVITIES: ClassVar[dict[str, str]] = {
        "fall": "stationary",
        "lie": "stationary",
        "get_up": "stationary",
    }

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    fall_s: Annotated[float, Field(gt=0, le=5.0)] = 0.8
    get_up_s: Annotated[float, Field(gt=0, le=10.0)] = 2.0

    @model_validator(mode="after")
    def _one_end(self) -> Fall:
        if self.duration is not None and self.until is not None:
            raise ValueError("give 'duration' or 'until' (or neither: lie to the end), not both")
        return self


class Wander(_Step):
    """Loiter inside an area: walk between random points for ``duration`` s."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"wander": "moving"}

    area: tuple[float, float, float, float]  # x_min, y_min, x_max, y_max
    duration: PositiveFloat
    speed: PositiveFloat = 0.7
    pause_s: NonNegFloat = 1.5


class Stand(_Step):
    """Stand still for ``duration`` s, or until absolute time ``until``."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"stand": "stationary"}

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None


class Sit(_Step):
    """Sit at a point (on a chair) for ``duration`` s or until ``until``.

    ``fidget_m`` > 0 adds small seated shifts (uniform within that radius of the seat,
    one about every ``fidget_s`` s, each taking 0.6 s), as people shuffle on a chair.
    """

    ACTIVITIES: ClassVar[dict[str, str]] = {"sit": "stationary"}

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None
    seat_height: PositiveFloat = 0.45
    fidget_m: Annotated[float, Field(ge=0, le=0.3)] = 0.0
    fidget_s: PositiveFloat = 8.0


class Wait(_Step):
    """Wait standing (e.g. by a door, or for a partner) for ``duration`` s or ``until``."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"wait": "stationary"}

    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None


class Talk(_Step):
    """Stand and talk with ``partners`` (actor ids) for ``duration`` s or ``until``.

    Recorded as a ``conversation`` interaction with every partner.
    """

    ACTIVITIES: ClassVar[dict[str, str]] = {"talk": "stationary"}

    partners: list[ObjectId] = Field(min_length=1)
    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    face: Vec2 | None = None


class PlayPingpong(_Step):
    """Play table tennis at one end of a table: quick moves in every direction inside
    ``area`` (x_min, y_min, x_max, y_max), always facing ``face`` (the table centre).

    The player starts and ends at ``home`` (default: the area centre), so blocks can be
    chained; recorded as a ``pingpong`` interaction with ``partner``.
    """

    ACTIVITIES: ClassVar[dict[str, str]] = {"play": "play"}

    area: tuple[float, float, float, float]
    face: Vec2
    home: Vec2 | None = None
    partner: ObjectId | None = None
    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    step_m: tuple[PositiveFloat, PositiveFloat] = (0.15, 0.7)
    speed: tuple[PositiveFloat, PositiveFloat] = (0.8, 2.0)
    pause_s: NonNegFloat = 0.35


class Fetch(_Step):
    """Walk to ``to`` (a ball that got away) through the ``via`` waypoints, stoop
    ``pause_s`` s, and walk back the same way."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"fetch": "moving"}

    to: Vec2
    via: list[Vec2] = Field(default_factory=list)
    speed: PositiveFloat = 1.4
    pause_s: NonNegFloat = 1.5
    back: bool = True


class Follow(_Step):
    """Follow another actor ``distance`` m behind along the same path (a time-delayed copy
    of its motion) until it leaves or for ``duration`` s; a ``following`` interaction."""

    ACTOR_REFS: ClassVar[tuple[str, ...]] = ("actor",)
    ACTIVITIES: ClassVar[dict[str, str]] = {"follow": "moving"}

    actor: ObjectId
    distance: PositiveFloat = 2.0
    speed: PositiveFloat = 1.3
    duration: PositiveFloat | None = None


class SetDown(_Step):
    """Set a carried luggage item down at ``point`` (default: 0.45 m in front)."""

    LUGGAGE_WRITES: ClassVar[tuple[str, ...]] = ("luggage",)
    ACTIVITIES: ClassVar[dict[str, str]] = {"set_down": "stationary"}

    luggage: ObjectId
    point: Vec2 | None = None
    duration: PositiveFloat = 1.0


class PickUp(_Step):
    """Pick a luggage item up from the floor (the actor must be within 1 m of it).

    Anyone may pick a bag up, not only its owner (a theft): the luggage event and the
    bag's ``carried_by`` in the truth name the person who picked it up."""

    CARRIER_REFS: ClassVar[tuple[str, ...]] = ("luggage",)
    LUGGAGE_WRITES: ClassVar[tuple[str, ...]] = ("luggage",)
    ACTIVITIES: ClassVar[dict[str, str]] = {"pick_up": "stationary"}

    luggage: ObjectId
    duration: PositiveFloat = 1.0


class Meet(_Step):
    """Walk up to another actor and stop ``distance`` m from where they are."""

    ACTOR_REFS: ClassVar[tuple[str, ...]] = ("actor",)
    ACTIVITIES: ClassVar[dict[str, str]] = {"meet": "moving"}

    actor: ObjectId
    distance: PositiveFloat = 1.0
    speed: PositiveFloat = 1.2


class WalkWith(_Step):
    """Move as a group with another actor (the leader), at ``offset`` (m, in the leader's
    frame: x forward, y left).

    The group walk ends (at most one of):

    * ``duration``: after that many seconds;
    * ``until``: at that absolute time (s, jittered like ``at``);
    * ``until_at``: when the leader first comes within ``radius`` m of that point
      (x, y) — at its closest approach inside the radius;
    * none: when the leader's timeline ends (if the leader leaves, the companion leaves
      with it and this is the companion's last step).

    After an end the companion's own next steps follow from its place beside the leader:
    a **split** is a ``walk_with`` with an end followed by steps that take the companion
    another way (the ``walking_together`` interaction ends there).
    """

    ACTOR_REFS: ClassVar[tuple[str, ...]] = ("actor",)
    #: ``wait`` while the leader waits (a ``wait`` step), ``group`` elsewhere
    ACTIVITIES: ClassVar[dict[str, str]] = {"group": "moving", "wait": "stationary"}

    actor: ObjectId
    offset: Vec2 = (0.0, 0.7)
    duration: PositiveFloat | None = None
    until: NonNegFloat | None = None
    until_at: Vec2 | None = None
    radius: PositiveFloat = 0.5

    @model_validator(mode="after")
    def _one_end(self) -> WalkWith:
        ends = [k for k in ("duration", "until", "until_at") if getattr(self, k) is not None]
        if len(ends) > 1:
            raise ValueError(f"give at most one end, not {' and '.join(ends)}")
        return self


class Leave(_Step):
    """Walk to the exit through ``via`` waypoints and disappear."""

    ACTIVITIES: ClassVar[dict[str, str]] = {"leave": "moving"}

    via: list[Vec2] = Field(min_length=1)
    speed: PositiveFloat = 1.3


STEP_TYPES: dict[str, type[_Step]] = {
    "enter": Enter,
    "walk": Walk,
    "run": Run,
    "wander": Wander,
    "stand": Stand,
    "sit": Sit,
    "set_down": SetDown,
    "pick_up": PickUp,
    "meet": Meet,
    "walk_with": WalkWith,
    "leave": Leave,
    "wait": Wait,
    "talk": Talk,
    "play_pingpong": PlayPingpong,
    "fetch": Fetch,
    "follow": Follow,
    "fall": Fall,
}

#: the motion classes a truth activity belongs to (what displacement can tell apart)
MOTION_CLASSES = ("moving", "stationary", "play")
#: the label every step writes while it waits for its ``at`` time
WAIT_ACTIVITY = {"stand": "stationary"}


def activity_classes() -> dict[str, str]:
    """Every truth activity label a behaviour can write → its motion class, from the
    step classes' ``ACTIVITIES`` declarations (the scorer's label map).

    Raises:
        ValueError: a label declared with two classes, or a class not in
            :data:`MOTION_CLASSES` (a programming error in a declaration).
    """
    out = dict(WAIT_ACTIVITY)
    for name, cls in STEP_TYPES.items():
        for label, motion in cls.ACTIVITIES.items():
            if motion not in MOTION_CLASSES or out.get(label, motion) != motion:
                raise ValueError(f"step {name!r}: activity {label!r} → {motion!r} conflicts")
            out[label] = motion
    return out


class Appearance(_Strict):
    shirt: RGB | None = None
    trousers: RGB | None = None
    skin: RGB | None = None
    hair: RGB | None = None


#: classes of the non-person movers (:mod:`scenarios.movers`, :mod:`sim.vehicles`)
PushedKind = Literal["trolley", "pushchair"]


class Pushes(_Strict):
    """A trolley or pushchair an actor pushes: an object of its own (``id``, truth class
    ``kind``) kept ``ahead_m`` in front of the pusher, facing the pusher's heading."""

    kind: PushedKind
    id: ObjectId
    ahead_m: Annotated[float, Field(ge=0.3, le=1.5)] = 0.75


class Actor(_Strict):
    """A person with a behaviour timeline.

    ``timeline`` is a list of one-key mappings ``{behaviour_name: {params}}``;
    it is parsed into typed steps by :func:`parse_step`.

    ``type``: ``person``, or ``bicycle`` — a cyclist: rider and bicycle are one object of
    truth class ``bicycle`` (MOTChallenge's "person on vehicle"), moving as the timeline
    says (walk/run/leave speeds are the riding speed, typically 3–6 m/s).
    ``pushes``: the person pushes a trolley or pushchair (:class:`Pushes`).
    """

    id: ObjectId
    type: Literal["person", "bicycle"] = "person"
    #: (left out of the resolved spec when absent, so specs without movers dump as before)
    pushes: Pushes | None = Field(None, exclude_if=lambda v: v is None)
    role: str = "passerby"
    height: Annotated[float, Field(ge=1.2, le=2.2)] | None = None
    build: Annotated[float, Field(ge=0.7, le=1.4)] | None = None
    appearance: Appearance = Appearance()
    carries: list[ObjectId] = []
    timeline: list[dict[str, dict[str, Any]]] = Field(min_length=1)
    #: apply the spec's per-seed jitter to this actor (generated actors carry their own
    #: seeded randomness and set this to false)
    jitter: bool = True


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
    #: camera shake: each frame the image (and its exact truth: masks and boxes) is shifted
    #: by a whole-pixel offset of at most this many px per axis, a smooth seeded function of
    #: the frame index (see :mod:`sim.look`); 0 = a fixed camera; None = the scene's
    #: ``scene.camera_jitter_px``
    jitter_px: Annotated[float, Field(ge=0, le=20)] | None = None


class LightDrift(_Strict):
    """Exposure and white-balance drift: per-frame gains ``exposure(t) · wb_c(t)`` applied
    to the whole image, smooth seeded functions of time (sums of sines with periods
    around ``period_s``); see :mod:`sim.look`."""

    exposure: Annotated[float, Field(ge=0, le=0.5)] = 0.08  # ± relative gain
    white_balance: Annotated[float, Field(ge=0, le=0.3)] = 0.04  # ± relative gain per channel
    period_s: Annotated[float, Field(gt=0, le=3600)] = 40.0


class SunPatch(_Strict):
    """A rectangle of sunlight on the floor ``[x_min, y_min, x_max, y_max]`` (m, world
    frame), brightening the floor by up to ``strength`` (relative), modulated by passing
    clouds between ``1 - flicker`` and 1 of it over ``period_s``; edges soft."""

    area: tuple[float, float, float, float]
    strength: Annotated[float, Field(gt=0, le=1.5)] = 0.45
    flicker: Annotated[float, Field(ge=0, le=1)] = 0.6
    period_s: Annotated[float, Field(gt=0, le=3600)] = 25.0


class Lighting(_Strict):
    """A directional key light (the sun or ceiling array) plus ambient light."""

    direction: Vec3 = (-0.35, 0.45, -1.0)  # direction the light travels, world frame
    intensity: PositiveFloat = 3.2
    ambient: Annotated[float, Field(ge=0, le=1)] = 0.38
    shadow_strength: Annotated[float, Field(ge=0, le=1)] = 0.45
    shadow_blur_px: NonNegFloat = 5.0
    #: slow exposure and white-balance drift of the camera (None = constant)
    drift: LightDrift | None = None
    #: patches of sunlight on the floor whose brightness varies as clouds pass
    sun_patches: list[SunPatch] = []


class Laser(_Strict):
    """A 2D scanning laser rangefinder (SICK-LMS-like defaults), mounted level.

    ``position`` is the mount on the floor plan, ``height`` the scan plane above the
    floor, ``yaw_deg`` the bearing of the central beam (deg from world +x, CCW). Beams
    span ``yaw ± fov/2`` every ``resolution_deg`` (180°/0.5° → 361 beams). Ranges are
    reported as in ROS REP 117: +inf no return within ``range_max``, -inf closer than
    ``range_min``, NaN a dropout (invalid reading).
    """

    name: str = Field(pattern=r"^[A-Za-z0-9_-]+$")
    position: Vec2
    height: Annotated[float, Field(gt=0, le=3.0)] = 0.9
    yaw_deg: float = 0.0
    fov_deg: Annotated[float, Field(gt=0, le=360)] = 180.0
    resolution_deg: Annotated[float, Field(ge=0.05, le=10)] = 0.5
    range_min: NonNegFloat = 0.05
    range_max: Annotated[float, Field(gt=0, le=200)] = 30.0
    rate_hz: Annotated[float, Field(gt=0, le=100)] = 10.0
    noise_sigma_m: Annotated[float, Field(ge=0, le=1)] = 0.01
    dropout_prob: Annotated[float, Field(ge=0, lt=1)] = 0.002

    @property
    def n_beams(self) -> int:
        """Beams per scan: ``fov / resolution`` steps, plus the closing beam unless the
        scan is a full circle (360°, where it would repeat the first)."""
        steps = round(self.fov_deg / self.resolution_deg)
        return steps if abs(self.fov_deg - 360.0) < 1e-9 else steps + 1


class Sensors(_Strict):
    cameras: list[Camera] = []
    lasers: list[Laser] = []
    #: ray caster of the lasers: ``pybullet`` (rayTestBatch against the pybullet world) or
    #: ``analytic`` (exact vectorised ray/shape intersection in numpy, same geometry,
    #: faster; see :mod:`sim.laser_cast`)
    laser_caster: Literal["pybullet", "analytic"] = "pybullet"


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


# ----------------------------------------------------------------------------- population


class Route(_Strict):
    """A path through the scene (first point: where people appear, last: where they go)."""

    name: str
    path: list[Vec2] = Field(min_length=2)
    #: arrivals per minute of a Poisson process (``poisson_routes``) or a relative
    #: weight (``burst``); at most one a second (more would expand into an unbounded crowd)
    rate_per_min: Annotated[float, Field(ge=0, le=60)] = 1.0
    #: wait (min, max) s at the last point before going through it (e.g. by a door)
    wait_s: tuple[NonNegFloat, NonNegFloat] | None = None


class PoissonRoutes(_Strict):
    """People crossing the scene on routes, arriving as independent Poisson processes.

    Some arrivals are small groups (side by side), some a pair following each other, and
    some groups stop on the way for a conversation (``talk_prob``).
    """

    kind: Literal["poisson_routes"]
    routes: list[Route] = Field(min_length=1)
    t_start: NonNegFloat = 0.0
    t_end: PositiveFloat | None = None
    speed: tuple[PositiveFloat, NonNegFloat] = (1.3, 0.15)
    lateral_m: NonNegFloat = 0.25
    group_prob: Annotated[float, Field(ge=0, le=1)] = 0.1
    group_size: tuple[Annotated[int, Field(ge=2, le=6)], Annotated[int, Field(ge=2, le=6)]] = (
        2,
        3,
    )
    follow_prob: Annotated[float, Field(ge=0, le=1)] = 0.0
    follow_m: tuple[PositiveFloat, PositiveFloat] = (1.2, 2.5)
    talk_prob: Annotated[float, Field(ge=0, le=1)] = 0.0
    talk_s: tuple[PositiveFloat, PositiveFloat] = (30.0, 150.0)


class Burst(_Strict):
    """An anomalous burst: ``count`` people appear within [at, at + duration) on
    ``routes`` (chosen by weight) — e.g. a class letting out. Written to
    ``truth/anomalies.json``."""

    kind: Literal["burst"]
    label: str = "burst"
    at: NonNegFloat
    duration: PositiveFloat = 300.0
    count: Annotated[int, Field(ge=1, le=500)] = 30
    routes: list[Route] = Field(min_length=1)
    speed: tuple[PositiveFloat, NonNegFloat] = (1.25, 0.15)
    lateral_m: NonNegFloat = 0.4
    group_prob: Annotated[float, Field(ge=0, le=1)] = 0.3
    group_size: tuple[Annotated[int, Field(ge=2, le=6)], Annotated[int, Field(ge=2, le=6)]] = (
        2,
        3,
    )


class Seat(_Strict):
    """A chair: ``point`` where the sitter is, ``face`` what they look at (the desk)."""

    point: Vec2
    face: Vec2


class DeskWorkers(_Strict):
    """Lab regulars: each comes in through a door, walks along the ``aisle`` loop to a
    seat, sits (fidgeting), leaves after a while and comes back later."""

    kind: Literal["desk_workers"]
    count: Annotated[int, Field(ge=1, le=50)]
    seats: list[Seat] = Field(min_length=1)
    doors: list[Vec2] = Field(min_length=1)
    aisle: list[Vec2] = Field(min_length=3)
    t_start: NonNegFloat = 0.0
    first_arrival_s: PositiveFloat = 300.0
    stay_s: PositiveFloat = 1500.0
    away_s: PositiveFloat = 900.0
    min_stay_s: PositiveFloat = 120.0
    fidget_m: Annotated[float, Field(ge=0, le=0.3)] = 0.05
    speed: tuple[PositiveFloat, NonNegFloat] = (1.1, 0.1)


class Pingpong(_Strict):
    """Two players at the ends of a table, in games of ``rallies_per_game`` stretches of
    play (``rally_s`` s each). Between stretches of a game, with ``fetch_prob``, the ball
    went far: one player walks ``fetch_m`` m to it (``fetch_speed``), searches/stoops
    ``fetch_pause_s`` s and walks back while the other waits at the table; otherwise
    play resumes after the ``serve_s`` pause. After each game (if ``rest_spots`` are
    given, one per end) both walk to the rest spot beside their end, stand ``rest_s`` s
    (towel, drink), and — with ``swap_ends``, as the rules require — walk to the other
    end. ``play_step_m``, ``play_speed`` and ``play_pause_s`` are the rallies' footwork
    (see ``play_pingpong``). Walks go around the table (``clearance_m`` from its edges);
    ball spots keep ``seat_clearance_m`` from every seat of the population. Optionally a
    third person sits at ``spectator_seat`` for the whole session."""

    kind: Literal["pingpong"]
    table: Vec2
    areas: tuple[
        tuple[float, float, float, float], tuple[float, float, float, float]
    ]  # the two players' zones (x_min, y_min, x_max, y_max)
    doors: list[Vec2] = Field(min_length=1)
    aisle: list[Vec2] = Field(min_length=3)
    t_start: NonNegFloat = 20.0
    rally_s: tuple[PositiveFloat, PositiveFloat] = (40.0, 200.0)
    rallies_per_game: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]] = (2, 4)
    fetch_prob: Annotated[float, Field(ge=0, le=1)] = 0.6
    fetch_m: tuple[PositiveFloat, PositiveFloat] = (1.5, 3.5)
    fetch_speed: PositiveFloat = 1.4
    fetch_pause_s: tuple[NonNegFloat, NonNegFloat] = (1.5, 1.5)
    serve_s: NonNegFloat = 2.0
    rest_spots: tuple[Vec2, Vec2] | None = None
    rest_s: tuple[PositiveFloat, PositiveFloat] = (15.0, 40.0)
    swap_ends: bool = True
    play_step_m: tuple[PositiveFloat, PositiveFloat] = (0.15, 0.7)
    play_speed: tuple[PositiveFloat, PositiveFloat] = (0.8, 2.0)
    play_pause_s: NonNegFloat = 0.35
    walk_speed: PositiveFloat = 1.1
    clearance_m: NonNegFloat = 0.45
    seat_clearance_m: NonNegFloat = 1.0
    spectator_seat: Seat | None = None
    fidget_m: Annotated[float, Field(ge=0, le=0.3)] = 0.05


class Concourse(_Strict):
    """Passengers of a station concourse (PETS 2006 density), expanded by
    :mod:`scenarios.concourse`: ``people`` people over the spec's ``duration`` (people
    per sequence, besides the scripted actors), each one party of one of these kinds
    (relative weights):

    * ``cross``: from one floor edge to another;
    * ``luggage_area``: crossing through the luggage area (the points where the script
      sets luggage down), within 3 m of the bag but never nearer than
      ``bag_clearance_m``;
    * ``between``: crossing the sight line between a camera (``cameras``, default the
      spec's first camera: cam3 in the concourse) and a bag, close enough to the bag to
      hide it in that view;
    * ``wait``: walk to a spot, stand there ``wait_s`` s (looking at a board), leave;
    * ``loiter``: stand at a few nearby spots in turn for ``loiter_s`` s in total;
    * ``sit``: walk to a seat of a ``bench`` prop, sit ``sit_s`` s, leave.

    A fraction ``present_at_start`` of the parties is already in the scene at 0 s (the
    recording starts in a busy hall); the others arrive uniformly over the duration.
    Crossers and waiters walk in groups of ``group_size`` with ``group_prob``.
    Generated people keep ``bag_clearance_m`` from every set-down point and stationary
    ones keep ``scripted_clearance_m`` from every scripted actor while they stand or
    sit; walking ones avoid the others through the social force (``crowd``).
    """

    kind: Literal["concourse"]
    people: Annotated[int, Field(ge=0, le=500)] = 45
    #: draws from this fixed seed (None: the run's seed; the scripted actors the
    #: population avoids always follow the run's seed)
    seed: Annotated[int, Field(ge=0)] | None = None
    present_at_start: Annotated[float, Field(ge=0, le=1)] = 0.5
    cross: NonNegFloat = 1.5
    luggage_area: NonNegFloat = 2.0
    between: NonNegFloat = 2.0
    wait: NonNegFloat = 4.0
    loiter: NonNegFloat = 2.0
    sit: NonNegFloat = 1.0
    group_prob: Annotated[float, Field(ge=0, le=1)] = 0.25
    group_size: tuple[Annotated[int, Field(ge=2, le=4)], Annotated[int, Field(ge=2, le=4)]] = (
        2,
        3,
    )
    speed: tuple[PositiveFloat, NonNegFloat] = (1.25, 0.15)
    wait_s: tuple[PositiveFloat, PositiveFloat] = (20.0, 90.0)
    loiter_s: tuple[PositiveFloat, PositiveFloat] = (40.0, 150.0)
    sit_s: tuple[PositiveFloat, PositiveFloat] = (30.0, 150.0)
    #: the cameras whose views count: ``visible`` spots and ``between`` sight lines (None:
    #: the spec's first camera, cam3 in the concourse)
    cameras: list[str] | None = None
    bag_clearance_m: Annotated[float, Field(ge=0.5, le=5.0)] = 1.5
    scripted_clearance_m: NonNegFloat = 1.6


class Movers(_Strict):
    """Non-person movers (:mod:`scenarios.movers`): ``bicycles`` cyclists and people
    pushing ``trolleys`` / ``pushchairs``, arriving uniformly over the spec's duration
    (or a longer session; a shorter one keeps those that arrive before its end), each
    along one of ``routes`` (None: the routes of the spec's ``poisson_routes``
    generators). ``bicycle_speed`` / ``walk_speed``: (mean, sd) m/s, clipped to
    ``bicycle_speed_range``; ``seed``: draws from this fixed seed (None: the run's)."""

    kind: Literal["movers"]
    bicycles: Annotated[int, Field(ge=0, le=500)] = 0
    trolleys: Annotated[int, Field(ge=0, le=200)] = 0
    pushchairs: Annotated[int, Field(ge=0, le=200)] = 0
    routes: list[Route] | None = None
    bicycle_speed: tuple[PositiveFloat, NonNegFloat] = (4.5, 0.8)
    bicycle_speed_range: tuple[PositiveFloat, PositiveFloat] = (3.0, 6.0)
    walk_speed: tuple[PositiveFloat, NonNegFloat] = (1.1, 0.1)
    lateral_m: NonNegFloat = 0.3
    t_start: NonNegFloat = 0.0
    seed: Annotated[int, Field(ge=0)] | None = None


Generator = Annotated[
    PoissonRoutes | Burst | DeskWorkers | Pingpong | Concourse | Movers,
    Field(discriminator="kind"),
]


class Crowd(_Strict):
    """Social-force collision avoidance between walking people (see :mod:`sim.crowd`).

    ``steer``: ``all`` steers every walking person; ``generated`` only the people the
    ``population`` generators create: scripted actors keep their scripted paths exactly
    (their events do not move) and the generated ones give way to them.
    """

    enabled: bool = True
    steer: Literal["all", "generated"] = "all"
    rate_hz: PositiveFloat = 10.0
    radius_m: PositiveFloat = 0.25
    strength: NonNegFloat = 2.0
    range_m: PositiveFloat = 0.35


#: longest scenario (s): 11.6 days; a longer one is a typo that would never finish
MAX_DURATION_S = 1e6
#: fastest simulation rate (Hz)
MAX_TICK_HZ = 1000.0


class AppearanceStyle(_Strict):
    """``plain``: single-colour clothes, five skin tones (the look of earlier sessions,
    kept byte for byte). ``varied``: procedural clothing textures (stripes, checks,
    prints), a continuous range of skin tones, hair styles, body shapes and carried
    accessories, drawn per person from the scenario seed (see :mod:`scenarios.appearance`
    and :mod:`sim.texture`)."""

    style: Literal["plain", "varied"] = "plain"
    #: share of people in the varied style who carry a bag of their own (drawn as part
    #: of the person: it is no luggage object and has no truth of its own)
    accessories: Annotated[float, Field(ge=0, le=1)] = 0.5


class Scene(_Strict):
    """Named sets of extra props (``dressings``) and the one in use (``dressing``); the
    chosen set joins ``environment.props`` when the spec is loaded."""

    dressing: str | None = None
    dressings: dict[str, list[Prop]] = {}
    #: camera shake (px) of every camera that does not set its own ``jitter_px``
    camera_jitter_px: Annotated[float, Field(ge=0, le=20)] = 0.0


class ScenarioSpec(_Strict):
    name: str
    description: str
    duration: Annotated[float, Field(gt=0, le=MAX_DURATION_S)]
    tick_hz: Annotated[float, Field(gt=0, le=MAX_TICK_HZ)] = 25.0
    #: seeds seed numpy's generators, which take non-negative integers only
    canonical_seed: Annotated[int, Field(ge=0)] = 0
    environment: Environment
    lighting: Lighting = Lighting()
    luggage: list[Luggage] = []
    actors: list[Actor] = []
    sensors: Sensors = Sensors()
    jitter: Jitter = Jitter()
    targets: Targets | None = None
    #: generators of seeded activity that expand into actors for the session length
    #: (see :mod:`scenarios.population`)
    population: list[Generator] = []
    crowd: Crowd | None = None
    #: how people look (``plain``: the single-colour mannequins of earlier sessions)
    appearance: AppearanceStyle = AppearanceStyle()
    #: extra scene props, chosen by name (see :class:`Scene`)
    scene: Scene = Scene()

    @model_validator(mode="before")
    @classmethod
    def _dress(cls, data: Any) -> Any:
        """Move the props of the chosen ``scene.dressing`` into ``environment.props`` (once:
        the set is then dropped from ``scene.dressings``, so a saved spec reloads the same)."""
        if not isinstance(data, dict):
            return data
        scene = data.get("scene")
        if not isinstance(scene, dict) or not scene.get("dressing"):
            return data
        sets = scene.get("dressings") or {}
        name = scene["dressing"]
        if not isinstance(sets, dict) or name not in sets:
            if sets:
                raise ValueError(
                    f"scene.dressing {name!r} is not one of scene.dressings ({', '.join(sets)})"
                )
            return data  # already applied
        env = dict(data.get("environment") or {})
        env["props"] = [*(env.get("props") or []), *(sets[name] or [])]
        return {**data, "environment": env, "scene": {**scene, "dressings": {}}}


# ----------------------------------------------------------------------------- steps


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
        raise from_validation(exc, prefix=f"{where}.{name}") from None
