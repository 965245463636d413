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
