"""Difficulty knobs: transformations of a scenario spec for benchmark sweeps.

Each knob maps a validated :class:`~scenarios.spec.ScenarioSpec` and a value to a
new spec (validated again, so a knob can never produce an invalid scene).
Knobs that add things (crowd, clutter) draw from a generator seeded by the
scenario name, the knob and its value, so a variant is the same on every
machine and for every seed of the scenario (the crowd's passengers draw from
that seed but avoid the scripted actors of the seed being simulated, which
jitter per seed, so their paths can differ between seeds).

==================  =====================================================  ==========
knob                meaning                                                unit
==================  =====================================================  ==========
``crowd``           extra station passengers over the scenario's duration  people
                    (people per sequence besides the scripted ones: a
                    ``concourse`` population, see :func:`_crowd`; 45 is
                    PETS S7's count, ``pets-busy`` has 48)
``lighting``        scale of key-light intensity and ambient light         factor
``noise_sigma``     camera sensor noise                                    grey levels
``camera_height``   height of every camera (look-at point unchanged)       m
``clutter``         extra occluding pillars away from scripted paths       pillars
``laser_noise``     laser range noise                                      m
``n_lasers``        keep only the first N lasers                           lasers
``laser_height``    scan-plane height of every laser (0.3 = leg level,     m
                    :data:`LEG_LEVEL_HEIGHT_M`, what ROS leg trackers
                    expect; the specs' default 0.9 is waist level)
``shadow_strength`` ``lighting.shadow_strength``: how much a cast shadow   fraction
                    darkens the floor (0 none, 1 black; concourse 0.45)
``merge_offset``    a companion walks beside the scenario's owner from     m
                    its entry to its exit, this far to its right (centre
                    to centre): two people merged in one blob from the
                    start (left-luggage paper, Fig. 5)
``meet_distance``   the distance of every ``meet`` step (S4's second       m
                    person stops this far from the owner; S4: 1.3)
``seated_owner``    how far from a seated owner's seat the bag is set      m
                    down (``pets-seated``: 0.91; the owner stays within
                    2 m, so no truth event)
``bicycles``        bicycles on the scene's routes: a ``movers``           bicycles
                    population block (helper movers' interface, COORD.md;
                    needs the ``Movers`` model of ``scenarios.models``;
                    laser scenes take the routes of their Poisson
                    generators, e.g. ``courtyard``); they arrive over
                    the spec's duration, so a shorter session keeps
                    only those that arrive before its end
``companion_at_drop`` S4's second person (the actor with a ``meet``        m
                    step) is already at the bag when it is set down,
                    this far from it on the far side from the owner
                    (owner ≈ 0.5 m), for 6 s: failure mode e, the
                    second person taken for the owner
==================  =====================================================  ==========

The validity suite (``bench/suites/validity.yaml``) sweeps one knob per failure mode of
issue 14's table; README "Benchmark validity".
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from contracts.errors import VigilError
from scenarios.spec import ScenarioSpec, spec_from_dict

KnobFn = Callable[[dict[str, Any], Any, np.random.Generator], None]

#: leg-level scan height (m): a 0.3-m plane cuts both shins of a standing or walking
#: mannequin (``tests/sim/test_laser_legs.py``)
LEG_LEVEL_HEIGHT_M = 0.3


def _rng(spec: ScenarioSpec, knob: str, value: Any) -> np.random.Generator:
    h = hashlib.sha256(f"{spec.name}/{knob}/{value}".encode()).digest()
    return np.random.default_rng(int.from_bytes(h[:8], "little"))


def _floor(d: dict[str, Any]) -> dict[str, float]:
    return d["environment"]["floor"]


def _crowd(d: dict[str, Any], n: int, rng: np.random.Generator) -> None:
    """``n`` station passengers over the scenario's duration: a ``concourse`` population
    block (:mod:`scenarios.concourse`: people who cross, pass through the luggage area and
    between the cameras and the bags, wait, loiter, sit on benches and walk in groups,
    keeping clear of the bags and the scripted actors), its draws from a seed of this
    variant. Without a ``crowd`` block the scene gets one that steers only the generated
    people (``steer: generated``: the scripted actors and their events stay as
    scripted)."""
    if int(n) == 0:
        return
    d.setdefault("population", []).append(
        {"kind": "concourse", "people": int(n), "seed": int(rng.integers(2**31))}
    )
    if d.get("crowd") is None:
        d["crowd"] = {"steer": "generated"}


def _lighting(d: dict[str, Any], scale: float, _rng: np.random.Generator) -> None:
    light = d.setdefault("lighting", {})
    light["intensity"] = float(light.get("intensity", 3.2)) * float(scale)
    light["ambient"] = min(1.0, float(light.get("ambient", 0.38)) * float(scale))


def _noise(d: dict[str, Any], sigma: float, _rng: np.random.Generator) -> None:
    for cam in d.get("sensors", {}).get("cameras", []):
        cam["noise_sigma"] = float(sigma)


def _camera_height(d: dict[str, Any], z: float, _rng: np.random.Generator) -> None:
    for cam in d.get("sensors", {}).get("cameras", []):
        cam["position"] = [cam["position"][0], cam["position"][1], float(z)]


def _clutter(d: dict[str, Any], n: int, rng: np.random.Generator) -> None:
    """Pillars at least 1.2 m from every scripted path and 2 m from every camera."""
    from scenarios.behaviours import compile_scenario

    f = _floor(d)
    spec = spec_from_dict(d)
    compiled = compile_scenario(spec, np.random.default_rng(spec.canonical_seed), jitter=False)
    t = np.arange(0.0, spec.duration, 0.25)
    paths = [tr.position(t)[tr.present(t)] for tr in compiled.tracks.values()]
    pts = np.concatenate(paths) if paths else np.zeros((0, 2))
    cams = [(c["position"][0], c["position"][1]) for c in d.get("sensors", {}).get("cameras", [])]
    props = d["environment"].setdefault("props", [])
    placed = 0
    for _ in range(2000):
        if placed >= int(n):
            break
        p = (
            float(rng.uniform(f["x_min"] + 1, f["x_max"] - 1)),
            float(rng.uniform(f["y_min"] + 1, f["y_max"] - 1)),
        )
        if len(pts) and np.min(np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])) < 1.2:
            continue
        if any(math.dist(p, c) < 2.0 for c in cams):
            continue
        props.append(
            {"kind": "pillar", "center": list(p), "size": [0.6, 0.6, 3.5], "color": [190, 186, 178]}
        )
        placed += 1


def _laser_noise(d: dict[str, Any], sigma: float, _rng: np.random.Generator) -> None:
    for las in d.get("sensors", {}).get("lasers", []):
        las["noise_sigma_m"] = float(sigma)


def _n_lasers(d: dict[str, Any], n: int, _rng: np.random.Generator) -> None:
    lasers = d.get("sensors", {}).get("lasers", [])
    if int(n) < 1 or int(n) > len(lasers):
        raise VigilError(f"n_lasers must be between 1 and {len(lasers)} (got {n})")
    d["sensors"]["lasers"] = lasers[: int(n)]


def _laser_height(d: dict[str, Any], z: float, _rng: np.random.Generator) -> None:
    for las in d.get("sensors", {}).get("lasers", []):
        las["height"] = float(z)


def _shadow_strength(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
    d.setdefault("lighting", {})["shadow_strength"] = float(v)


def _owner(d: dict[str, Any]) -> dict[str, Any]:
    """The scenario's owner actor (role ``owner``, else the first actor)."""
    actors = d.get("actors") or []
    if not actors:
        raise VigilError("needs a scripted actor to walk beside")
    return next((a for a in actors if a.get("role") == "owner"), actors[0])


def _merge_offset(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
    """A companion (next free id, role ``companion``) that enters with the owner ``v`` m to
    its right and walks with it (``walk_with``, no end: it leaves when the owner leaves)."""
    owner = _owner(d)
    steps = owner.get("timeline") or []
    enter = dict((steps[0] if steps else {}).get("enter") or {})
    if not enter:
        raise VigilError("the owner's first step must be an enter")
    px, py = enter["point"]
    heading = enter.get("heading_deg")
    if heading is None:  # towards the first waypoint
        nxt = next((st["walk"]["to"][0] for st in steps[1:] if "walk" in st), [px + 1.0, py])
        heading = math.degrees(math.atan2(nxt[1] - py, nxt[0] - px))
    h = math.radians(float(heading))
    right = (math.sin(h), -math.cos(h))  # leader frame y is left: right = -y
    enter["point"] = [round(px + v * right[0], 6), round(py + v * right[1], 6)]
    enter["heading_deg"] = float(heading)
    ids = [a["id"] for a in d["actors"]] + [lg["id"] for lg in d.get("luggage") or []]
    d["actors"].append(
        {
            "id": max(ids) + 1,
            "role": "companion",
            "timeline": [
                {"enter": enter},
                {"walk_with": {"actor": owner["id"], "offset": [0.0, -float(v)]}},
            ],
        }
    )


def _meet_distance(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
    n = 0
    for a in d.get("actors") or []:
        for st in a.get("timeline") or []:
            if "meet" in st:
                st["meet"]["distance"] = float(v)
                n += 1
    if not n:
        raise VigilError("meet_distance needs a scenario with a meet step (e.g. pets-s4)")


#: how long (s) after the drop-off :func:`_companion_at_drop`'s companion stays at the bag
COMPANION_HOLD_S = 6.0


def drop_off_time(d: dict[str, Any]) -> tuple[float, dict[str, Any]]:
    """(time s, set_down body) of the first set-down of a spec dict, from its scripted
    tracks without per-seed jitter (:func:`scenarios.behaviours.compile_scenario`)."""
    from scenarios.behaviours import compile_scenario

    spec = spec_from_dict(d)
    compiled = compile_scenario(spec, np.random.default_rng(spec.canonical_seed), jitter=False)
    ev = next((e for e in compiled.luggage_events if e.kind == "set_down"), None)
    if ev is None:
        raise VigilError("companion_at_drop needs a scenario whose owner sets a bag down")
    for a in d.get("actors") or []:
        for st in a.get("timeline") or []:
            body = st.get("set_down")
            if body is not None and body.get("luggage") == ev.luggage_id:
                return float(ev.t), body
    raise VigilError("companion_at_drop: no set_down step for the first drop-off")


def _companion_at_drop(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
    """The actor with a ``meet`` step (S4's second person) enters at 0 s, walks to its
    first waypoint and on to a point ``v`` m from the bag's set-down point on the far side
    from the owner (so at the drop-off it stands ``v`` m from the bag, the owner about
    0.5 m), stays until :data:`COMPANION_HOLD_S` after the drop-off, walks back to its
    first waypoint and goes on as scripted (``meet`` the owner, …). Below the owner's
    distance it is the person closest to the bag at the drop-off: failure mode e, the
    second person taken for the owner (the paper's E3: the closest person is the owner).
    The truth is unchanged in kind: the owner leaves as scripted, and the companion is
    back at its meeting point, more than 1 m from the bag, long before."""
    who = next(
        (a for a in d.get("actors") or [] if any("meet" in st for st in a.get("timeline") or [])),
        None,
    )
    if who is None:
        raise VigilError("companion_at_drop needs a scenario with a meet step (e.g. pets-s4)")
    t_drop, body = drop_off_time(d)
    owner = next(a for a in d["actors"] if any(st.get("set_down") is body for st in a["timeline"]))
    walks = [st["walk"]["to"][-1] for st in owner["timeline"] if "walk" in st]
    bag = body.get("point")
    if bag is None or not walks:
        raise VigilError("companion_at_drop needs the set-down point and the owner's walk")
    ox, oy = walks[-1]
    r = math.dist((ox, oy), bag) or 1.0
    p = [round(bag[0] + v * (bag[0] - ox) / r, 6), round(bag[1] + v * (bag[1] - oy) / r, 6)]
    steps = who["timeline"]
    enter = dict(steps[0]["enter"])
    first = next(i for i, st in enumerate(steps) if "walk" in st)
    walk = steps[first]["walk"]
    way = walk["to"][0]
    speed = walk.get("speed", 1.1)
    enter["at"] = 0.0
    who["timeline"] = [
        {"enter": enter},
        {"walk": {"to": [way, p], "speed": speed}},
        {"stand": {"until": round(t_drop + COMPANION_HOLD_S, 3)}},
        {"walk": {"to": [way], "speed": speed}},
        *steps[first + 1 :],
    ]


def _seated(d: dict[str, Any]) -> tuple[dict[str, Any], list[float], list[float]]:
    """(the set_down step's body, seat point, bag point) of the first actor that sits after
    setting a bag down (the seat: the last walk target before the ``sit``)."""
    for a in d.get("actors") or []:
        steps = a.get("timeline") or []
        sit = next((i for i, st in enumerate(steps) if "sit" in st), None)
        drop = next((i for i, st in enumerate(steps) if "set_down" in st), None)
        if sit is None or drop is None or drop > sit:
            continue
        walks = [st["walk"]["to"][-1] for st in steps[drop:sit] if "walk" in st]
        point = steps[drop]["set_down"].get("point")
        if walks and point is not None:
            return steps[drop]["set_down"], list(walks[-1]), list(point)
    raise VigilError("seated_owner needs an owner who sets a bag down and sits (pets-seated)")


def seated_owner_distance(d: dict[str, Any]) -> float:
    """Seat-to-bag distance (m) of a spec dict with a seated owner (:func:`_seated`)."""
    _, seat, bag = _seated(d)
    return math.dist(seat, bag)


def _seated_owner(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
    """The bag set down ``v`` m from the seat, in the scripted direction from it."""
    body, seat, bag = _seated(d)
    r = math.dist(seat, bag) or 1.0
    ux, uy = (bag[0] - seat[0]) / r, (bag[1] - seat[1]) / r
    body["point"] = [round(seat[0] + v * ux, 6), round(seat[1] + v * uy, 6)]


def _bicycles(d: dict[str, Any], n: int, rng: np.random.Generator) -> None:
    """``n`` bicycles: a ``{kind: movers, bicycles: n}`` population block, its draws from a
    seed of this variant (the scene's other people are unchanged)."""
    if int(n) == 0:
        return
    d.setdefault("population", []).append(
        {"kind": "movers", "bicycles": int(n), "seed": int(rng.integers(2**31))}
    )


KNOBS: dict[str, KnobFn] = {
    "crowd": _crowd,
    "lighting": _lighting,
    "noise_sigma": _noise,
    "camera_height": _camera_height,
    "clutter": _clutter,
    "laser_noise": _laser_noise,
    "n_lasers": _n_lasers,
    "laser_height": _laser_height,
    "shadow_strength": _shadow_strength,
    "merge_offset": _merge_offset,
    "meet_distance": _meet_distance,
    "seated_owner": _seated_owner,
    "bicycles": _bicycles,
    "companion_at_drop": _companion_at_drop,
}


#: knob → (integer?, smallest, largest value): checked before a knob touches the spec
KNOB_RANGES: dict[str, tuple[bool, float, float]] = {
    "crowd": (True, 0, 200),
    "lighting": (False, 0.01, 10.0),
    "noise_sigma": (False, 0.0, 100.0),
    "camera_height": (False, 0.5, 50.0),
    "clutter": (True, 0, 100),
    "laser_noise": (False, 0.0, 1.0),
    "n_lasers": (True, 1, 64),
    "laser_height": (False, 0.05, 3.0),
    "shadow_strength": (False, 0.0, 1.0),
    "merge_offset": (False, 0.2, 3.0),
    "meet_distance": (False, 0.3, 5.0),
    "seated_owner": (False, 0.2, 3.0),
    "bicycles": (True, 0, 200),
    "companion_at_drop": (False, 0.1, 5.0),
}


def check_knob(name: str, value: Any) -> float | int:
    """``value`` of knob ``name`` as a number in its range.

    Raises:
        VigilError: an unknown knob, a value that is not a number (or not a whole number
            for a counting knob), or one outside the knob's range (field ``knobs.<name>``).
    """
    if name not in KNOBS:
        raise VigilError(
            f"unknown knob {name!r} (known: {', '.join(KNOBS)})", field=f"knobs.{name}"
        )
    integer, lo, hi = KNOB_RANGES[name]
    where = f"knobs.{name}"
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise VigilError(f"must be a finite number (got {value!r:.60})", field=where)
    if integer and value != int(value):
        raise VigilError(f"must be a whole number (got {value!r})", field=where)
    if not lo <= value <= hi:
        raise VigilError(f"must be between {lo:g} and {hi:g} (got {value!r})", field=where)
    return int(value) if integer else float(value)


def apply_knobs(spec: ScenarioSpec, knobs: dict[str, Any]) -> ScenarioSpec:
    """Return ``spec`` with every knob applied, validated again.

    Raises:
        VigilError: an unknown knob, a knob value of the wrong type or out of range
            (:func:`check_knob`), or a knob value that makes the spec invalid.
    """
    d = spec.model_dump(mode="json")
    for name, value in knobs.items():
        check_knob(name, value)
    for name, fn in KNOBS.items():  # fixed order: walkers exist before clutter avoids them
        if name in knobs:
            fn(d, knobs[name], _rng(spec, name, knobs[name]))
    try:
        return spec_from_dict(d, file=f"<{spec.name} with {knobs}>")
    except VigilError as exc:
        raise VigilError(f"knobs {knobs} make the scenario invalid: {exc.message}") from None


# ------------------------------------------------------------------ layout knobs (issue 15)
#
# ``bag_shift_x`` / ``bag_shift_y`` (m) move the event script — every scripted point of
# the actors whose role is not ``background`` (entries, waypoints, set-down points, faced
# points, wander areas, ``walk_with`` end points) and the benches those actors sit on —
# by a vector; ``layout_mirror`` (1 = on, 0 = off) mirrors it about the line y = y_bag
# through the first set-down point (headings and ``walk_with`` sides flip), so a
# companion walks on the other side and the actors come from the other half of the
# concourse. With a shift, points within :data:`EDGE_M` of the floor's edge (where
# people enter and leave) slide along that edge instead of leaving the floor; every
# moved point is kept :data:`FLOOR_MARGIN_M` inside it. The moved set-down points
# must stay inside the floor and in view of the scene's first camera (cam3 in the PETS
# scenes), else one line names the knob. Background passers-by and the rest of the
# scene stay as they are.

#: points this close (m) to the floor's edge are entries/exits: they slide along it
EDGE_M = 1.0
#: moved points keep this far (m) inside the floor
FLOOR_MARGIN_M = 0.3
#: a bench (or chair) whose centre lies this close (m) to where an event actor sits moves
#: with the script
SEAT_RADIUS_M = 1.2
#: the roles whose script the layout knobs leave where it is
STATIC_ROLES = ("background",)


def _event_actors(d: dict[str, Any]) -> list[dict[str, Any]]:
    return [a for a in d.get("actors") or [] if a.get("role") not in STATIC_ROLES]


def _bag_point(d: dict[str, Any]) -> list[float] | None:
    """The first set-down point of the event script (None: no bag is set down)."""
    pts = _set_down_points(d)
    return [float(pts[0][0]), float(pts[0][1])] if pts else None


def _seats(d: dict[str, Any]) -> list[list[float]]:
    """Where the event actors sit: the last walk target before each ``sit`` step."""
    out = []
    for a in _event_actors(d):
        last = None
        for st in a.get("timeline") or []:
            if "walk" in st:
                last = st["walk"]["to"][-1]
            if "sit" in st and last is not None:
                out.append(list(last))
    return out


def _map_script(d: dict[str, Any], point: Callable[[list[float]], list[float]],
                mirror: bool) -> None:  # fmt: skip
    """Apply ``point`` to every scripted point of the event actors (and to the benches
    they sit on); with ``mirror`` also flip headings, ``walk_with`` sides, area corners
    and bench yaws."""
    seats = _seats(d)
    props = d.get("environment", {}).get("props") or []
    for prop in props:
        if prop.get("kind") in ("bench", "chair") and any(
            math.dist(prop["center"][:2], s) <= SEAT_RADIUS_M for s in seats
        ):
            prop["center"] = point(list(prop["center"][:2])) + list(prop["center"][2:])
            if mirror:
                prop["yaw_deg"] = -float(prop.get("yaw_deg", 0.0))
    point = _off_props(point, props)
    for a in _event_actors(d):
        for st in a.get("timeline") or []:
            (kind, body), = st.items()
            if not isinstance(body, dict):
                continue
            for key in ("point", "face", "until_at", "home"):
                if body.get(key) is not None:
                    body[key] = point(list(body[key]))
            for key in ("to", "via"):
                v = body.get(key)
                if isinstance(v, list) and v and isinstance(v[0], list | tuple):
                    body[key] = [point(list(p)) for p in v]
                elif isinstance(v, list) and len(v) == 2:
                    body[key] = point(list(v))
            if body.get("area") is not None:
                x0, y0, x1, y1 = body["area"]
                (ax, ay), (bx, by) = point([x0, y0]), point([x1, y1])
                body["area"] = [min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)]
            if mirror:
                if body.get("heading_deg") is not None:
                    body["heading_deg"] = -float(body["heading_deg"])
                if kind == "walk_with" and body.get("offset") is not None:
                    body["offset"] = [body["offset"][0], -body["offset"][1]]


#: a moved point closer than this (m) to a prop's footprint is pushed out ...
PROP_INSIDE_M = 0.1
#: ... to this far (m) outside the footprint's nearest side
PROP_CLEAR_M = 0.4


def _off_props(point: Callable[[list[float]], list[float]],
               props: list[dict[str, Any]]) -> Callable[[list[float]], list[float]]:  # fmt: skip
    """``point`` followed by a push out of every prop footprint it lands in (within
    :data:`PROP_INSIDE_M`): to :data:`PROP_CLEAR_M` beyond the footprint's nearest side."""

    def moved(p: list[float]) -> list[float]:
        x, y = point(p)
        for prop in props:
            cx, cy = prop["center"][:2]
            sx, sy = prop["size"][0] / 2, prop["size"][1] / 2
            a = math.radians(float(prop.get("yaw_deg", 0.0)))
            c, s_ = math.cos(a), math.sin(a)
            lx, ly = (x - cx) * c + (y - cy) * s_, -(x - cx) * s_ + (y - cy) * c
            if abs(lx) >= sx + PROP_INSIDE_M or abs(ly) >= sy + PROP_INSIDE_M:
                continue
            if sx - abs(lx) < sy - abs(ly):  # nearest side: push along local x
                lx = math.copysign(sx + PROP_CLEAR_M, lx or 1.0)
            else:
                ly = math.copysign(sy + PROP_CLEAR_M, ly or 1.0)
            x, y = cx + lx * c - ly * s_, cy + lx * s_ + ly * c
        return [round(x, 6), round(y, 6)]

    return moved


def _edge_aware(d: dict[str, Any], move: Callable[[float, float], tuple[float, float]],
                slide: bool) -> Callable[[list[float]], list[float]]:  # fmt: skip
    """``move`` for interior points; with ``slide`` a point within :data:`EDGE_M` of an
    edge keeps its coordinate across that edge (it slides along it); every result is
    clamped :data:`FLOOR_MARGIN_M` inside the floor."""
    f = _floor(d)

    def point(p: list[float]) -> list[float]:
        x, y = float(p[0]), float(p[1])
        nx, ny = move(x, y)
        if slide and min(x - f["x_min"], f["x_max"] - x) <= EDGE_M:
            nx = x
        if slide and min(y - f["y_min"], f["y_max"] - y) <= EDGE_M:
            ny = y
        m = FLOOR_MARGIN_M
        nx = min(max(nx, f["x_min"] + m), f["x_max"] - m)
        ny = min(max(ny, f["y_min"] + m), f["y_max"] - m)
        return [round(nx, 6), round(ny, 6)]

    return point


def _check_drop_points(d: dict[str, Any], knob: str, value: Any) -> None:
    """Every set-down point of the moved script inside the floor (not clamped) and in
    view of the first camera."""
    from contracts.camera import PinholeCamera
    from contracts.event_rules import in_view
    from scenarios.models import Camera

    f = _floor(d)
    cams = d.get("sensors", {}).get("cameras") or []
    cam = PinholeCamera.from_spec(Camera.model_validate(cams[0])) if cams else None
    for a in _event_actors(d):
        for st in a.get("timeline") or []:
            p = (st.get("set_down") or {}).get("point")
            if p is None:
                continue
            inside = (f["x_min"] + EDGE_M < p[0] < f["x_max"] - EDGE_M
                      and f["y_min"] + EDGE_M < p[1] < f["y_max"] - EDGE_M)  # fmt: skip
            if not inside:
                raise VigilError(f"{value!r} moves actor {a['id']}'s bag to {p}, off the floor",
                                 field=f"knobs.{knob}")  # fmt: skip
            if cam is not None and not in_view(cam, [p])[0]:
                raise VigilError(f"{value!r} moves actor {a['id']}'s bag to {p}, out of view "
                                 f"of {cams[0]['name']}", field=f"knobs.{knob}")  # fmt: skip


def _bag_shift(axis: int) -> KnobFn:
    knob = ("bag_shift_x", "bag_shift_y")[axis]

    def shift(d: dict[str, Any], v: float, _rng: np.random.Generator) -> None:
        """Move the event script (block comment above) by ``v`` m along x (or y)."""
        if not float(v):
            return
        dv = (float(v), 0.0) if axis == 0 else (0.0, float(v))
        before = [list(p) for p in _set_down_points(d)]
        _map_script(d, _edge_aware(d, lambda x, y: (x + dv[0], y + dv[1]), True), False)
        for old, new in zip(before, _set_down_points(d), strict=True):
            want = [round(old[0] + dv[0], 6), round(old[1] + dv[1], 6)]
            if [round(new[0], 6), round(new[1], 6)] != want:
                raise VigilError(f"{v!r} moves a bag from {old} off the floor or onto a prop",
                                 field=f"knobs.{knob}")  # fmt: skip
        _check_drop_points(d, knob, v)

    return shift


def _set_down_points(d: dict[str, Any]) -> list[list[float]]:
    return [st["set_down"]["point"] for a in _event_actors(d) for st in a.get("timeline") or []
            if (st.get("set_down") or {}).get("point") is not None]  # fmt: skip


def _layout_mirror(d: dict[str, Any], v: int, _rng: np.random.Generator) -> None:
    """Mirror the event script about y = y of the first set-down point (the floor's
    middle without one; comment above); entries near an edge go to the opposite one."""
    if not int(v):
        return
    bag, f = _bag_point(d), _floor(d)
    yb = bag[1] if bag is not None else (f["y_min"] + f["y_max"]) / 2
    _map_script(d, _edge_aware(d, lambda x, y: (x, 2 * yb - y), False), True)
    _check_drop_points(d, "layout_mirror", v)


#: the layout knobs run first (clutter and crowds then avoid the moved script)
KNOBS = {"bag_shift_x": _bag_shift(0), "bag_shift_y": _bag_shift(1),
         "layout_mirror": _layout_mirror, **KNOBS}  # fmt: skip
KNOB_RANGES.update(bag_shift_x=(False, -10.0, 10.0), bag_shift_y=(False, -10.0, 10.0),
                   layout_mirror=(True, 0, 1))  # fmt: skip


def resolve_variant(name: str) -> tuple[Any, Any]:
    """``(spec, source)`` of a registered scenario (or spec path) with optional knobs
    after ``@``: ``pets-theft@bag_shift_x=2,layout_mirror=1`` (comma-separated
    ``knob=value``; :func:`apply_knobs`).

    Raises:
        VigilError: the scenario does not resolve, or a knob is malformed or invalid.
    """
    from scenarios.registry import resolve

    base, _, text = name.partition("@")
    spec, source = resolve(base)
    if not text:
        return spec, source
    return apply_knobs(spec, parse_knobs(text.split(","))), source


def parse_knobs(items: list[str]) -> dict[str, Any]:
    """``["bag_shift_x=2", "layout_mirror=1"]`` → ``{"bag_shift_x": 2, ...}`` (whole
    numbers as int, others float; the knobs are checked by :func:`apply_knobs`).

    Raises:
        VigilError: an item is not ``knob=value`` or its value not a number.
    """
    knobs: dict[str, Any] = {}
    for item in items:
        k, eq, v = item.partition("=")
        if not eq:
            raise VigilError(f"{item!r} is not knob=value", field="knobs")
        try:
            knobs[k] = int(v) if v.lstrip("-").isdigit() else float(v)
        except ValueError:
            raise VigilError(f"{v!r} is not a number", field=f"knobs.{k}") from None
    return knobs


def variant_yaml(name: str, knobs: dict[str, Any]) -> str:
    """The spec YAML of registered scenario ``name`` with ``knobs`` applied (every field
    written out): ``vigil generate FILE`` generates the variant."""
    import yaml

    from scenarios.registry import resolve

    spec, _ = resolve(name)
    doc = apply_knobs(spec, knobs).model_dump(mode="json", exclude_none=True)
    head = f"# {name} with knobs {knobs} (python -m bench.variants)\n"
    return head + yaml.safe_dump(doc, sort_keys=False, width=100)


def main(argv: list[str] | None = None) -> int:
    """``python -m bench.variants SCENARIO knob=value ... [--out FILE]``: write the variant's
    spec YAML (stdout by default); bad input is one line on stderr, exit 2."""
    import argparse
    import sys

    ap = argparse.ArgumentParser(description="write a scenario variant's spec YAML")
    ap.add_argument("scenario", help="registered name, e.g. pets-theft")
    ap.add_argument("knobs", nargs="*", help="knob=value, e.g. bag_shift_x=2 layout_mirror=1")
    ap.add_argument("--out", help="file to write (default stdout)")
    args = ap.parse_args(argv)
    try:
        text = variant_yaml(args.scenario, parse_knobs(args.knobs))
    except VigilError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.out:
        from pathlib import Path

        Path(args.out).write_text(text)
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
