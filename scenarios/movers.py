"""Non-person movers: cyclists, and people pushing trolleys or pushchairs.

A mover is scripted as data on an actor (:class:`scenarios.models.Actor`):

* ``type: bicycle`` — a cyclist. Rider and bicycle are one object of truth class
  ``bicycle`` (MOTChallenge's "person on vehicle"); its timeline moves it like any actor
  (``walk``/``run``/``leave`` speeds are riding speeds, typically 3–6 m/s).
* ``pushes: {kind: trolley|pushchair, id: N}`` — a person (truth class ``person``)
  pushing a trolley or pushchair, a second object ``N`` of truth class ``kind``, kept
  ``ahead_m`` in front of the pusher and facing its heading.

The ``movers`` population generator (:class:`scenarios.models.Movers`) expands counts of
them into such actors along routes; :func:`check_movers` holds the semantic checks.
Geometry (meshes, laser cross-sections) is :mod:`sim.vehicles`.

Units: seconds, metres, m/s; world frame.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from contracts.errors import VigilError
from scenarios.appearance import random_appearance
from scenarios.models import Actor, Appearance, Movers, PoissonRoutes, Pushes, Route, ScenarioSpec


class MoversHost(Protocol):
    """What :func:`expand_movers` needs of the population expander
    (:class:`scenarios.population._Gen`; a protocol, so that this module does not import
    it): the spec, the run's seed and session length (s), new actor ids, the expansion
    it appends to, and its route jitter."""

    spec: ScenarioSpec
    seed: int
    duration: float
    out: Any  # scenarios.population.Expansion: ``.actors`` is a list of Actor

    def new_id(self) -> int: ...

    def jitter_path(
        self, route: Route, sigma: float, rng: np.random.Generator | None = None
    ) -> list[tuple[float, float]]: ...

#: truth classes of objects that are not persons or luggage
MOVER_CLASSES = ("trolley", "pushchair", "bicycle")
#: every truth class an object (trajectory row, box, mask id) can have
TRUTH_CLASSES = ("person", "luggage", *MOVER_CLASSES)
#: behaviours a cyclist may have (no sitting, carrying, talking or ball games on a bicycle)
BICYCLE_STEPS = frozenset({"enter", "walk", "run", "stand", "wait", "leave"})
#: behaviours a person pushing a trolley or pushchair may have
PUSHER_STEPS = frozenset({"enter", "walk", "wander", "stand", "wait", "talk", "leave", "follow"})
#: riding speeds (m/s) a cyclist's moving steps may ask for
BICYCLE_SPEED_RANGE = (1.0, 12.0)
#: spawn key of the generator's random stream (apart from the other generators')
MOVERS_STREAM = 0x4D4F56


def object_classes(spec: ScenarioSpec) -> dict[int, str]:
    """Truth class of every object id of ``spec``'s own actors, pushed objects and luggage."""
    out: dict[int, str] = {lug.id: "luggage" for lug in spec.luggage}
    for a in spec.actors:
        out[a.id] = a.type
        if a.pushes is not None:
            out[a.pushes.id] = a.pushes.kind
    return out


def check_movers(spec: ScenarioSpec) -> None:
    """Semantic checks of the spec's movers (raise :class:`VigilError` naming the field):
    pushed-object ids are unused, cyclists carry nothing and have only riding steps at
    riding speeds, pushers have only steps one can do while pushing."""
    used: dict[int, str] = {lug.id: f"luggage[{i}]" for i, lug in enumerate(spec.luggage)}
    for i, a in enumerate(spec.actors):
        used.setdefault(a.id, f"actors[{i}]")
    for i, a in enumerate(spec.actors):
        where = f"actors[{i}]"
        if a.pushes is not None:
            pid = a.pushes.id
            if pid in used:
                raise VigilError(
                    f"id {pid} is already used by {used[pid]}", field=f"{where}.pushes.id"
                )
            used[pid] = f"{where}.pushes"
            if a.type != "person":
                raise VigilError(
                    "a cyclist cannot push a trolley or pushchair", field=f"{where}.pushes"
                )
            if a.carries:
                raise VigilError(
                    "a person pushing a trolley or pushchair carries no luggage",
                    field=f"{where}.carries",
                )
        allowed = BICYCLE_STEPS if a.type == "bicycle" else PUSHER_STEPS
        if a.type == "bicycle" and a.carries:
            raise VigilError("a cyclist carries no luggage", field=f"{where}.carries")
        if a.type != "bicycle" and a.pushes is None:
            continue
        who = "a cyclist" if a.type == "bicycle" else f"a person pushing a {a.pushes.kind}"  # type: ignore[union-attr]
        for k, step in enumerate(a.timeline):
            for name, params in step.items():
                if name not in allowed:
                    raise VigilError(
                        f"{who} cannot {name} (allowed: {', '.join(sorted(allowed))})",
                        field=f"{where}.timeline[{k}]",
                    )
                v = params.get("speed") if isinstance(params, dict) else None
                lo, hi = BICYCLE_SPEED_RANGE
                if a.type == "bicycle" and isinstance(v, int | float) and not lo <= v <= hi:
                    raise VigilError(
                        f"riding speed {v} m/s outside {lo}–{hi} m/s",
                        field=f"{where}.timeline[{k}].{name}.speed",
                    )
    for j, g in enumerate(spec.population):
        if isinstance(g, Movers):
            lo, hi = g.bicycle_speed_range
            if lo > hi or lo < BICYCLE_SPEED_RANGE[0] or hi > BICYCLE_SPEED_RANGE[1]:
                raise VigilError(
                    f"must be (low, high) within {BICYCLE_SPEED_RANGE[0]}–"
                    f"{BICYCLE_SPEED_RANGE[1]} m/s",
                    field=f"population[{j}].bicycle_speed_range",
                )
            if g.bicycles + g.trolleys + g.pushchairs and not movers_routes(spec, g):
                raise VigilError(
                    "no routes: give 'routes' (the spec has no poisson_routes generator "
                    "to take them from)",
                    field=f"population[{j}].routes",
                )


def movers_routes(spec: ScenarioSpec, g: Movers) -> list[Route]:
    """The routes of ``g``, else those of the spec's ``poisson_routes`` generators."""
    if g.routes is not None:
        return list(g.routes)
    return [r for p in spec.population if isinstance(p, PoissonRoutes) for r in p.routes]


def expand_movers(gen: MoversHost, g: Movers) -> None:
    """Append the movers of ``g`` to ``gen.out.actors`` (ids from ``gen.new_id``).

    Arrivals are uniform over ``[t_start, horizon)`` per kind (horizon: the spec's
    duration, or the session's if longer; those after the session's end are dropped),
    each on a route drawn by
    ``rate_per_min`` weight (uniform when all are 0), its points moved sideways by
    N(0, ``lateral_m``²). A cyclist enters at the route's first point and leaves along
    the rest at its riding speed; a pusher walks it at ``walk_speed`` with its trolley or
    pushchair ahead. Draws come from the generator's own stream (seeded by ``g.seed`` or
    the run's seed), so adding movers never changes the other generators' people.
    """
    seed = gen.seed if g.seed is None else g.seed
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(MOVERS_STREAM,)))
    routes = movers_routes(gen.spec, g)
    if not routes:
        return
    w = np.array([max(r.rate_per_min, 0.0) for r in routes], float)
    w = w / w.sum() if w.sum() > 0 else np.full(len(routes), 1.0 / len(routes))
    # arrivals over the spec's duration (or the longer session): a session cut shorter
    # keeps exactly the movers that arrive before its end, with the same draws and ids
    horizon = max(float(gen.spec.duration), gen.duration)
    arrivals: list[tuple[float, int, str]] = []
    for order, (kind, n) in enumerate(
        (("bicycle", g.bicycles), ("trolley", g.trolleys), ("pushchair", g.pushchairs))
    ):
        if n <= 0 or horizon <= g.t_start:
            continue
        for t in np.sort(rng.uniform(g.t_start, horizon, n)):
            arrivals.append((float(t), order, kind))
    arrivals.sort()
    for t, _, kind in arrivals:
        if t >= gen.duration:
            break
        route = routes[int(rng.choice(len(routes), p=w))]
        path = gen.jitter_path(route, g.lateral_m, rng)
        if kind == "bicycle":
            lo, hi = g.bicycle_speed_range
            v = float(np.clip(rng.normal(*g.bicycle_speed), lo, hi))
        else:
            v = float(np.clip(rng.normal(*g.walk_speed), 0.5, 1.8))
        h0 = math.degrees(math.atan2(path[1][1] - path[0][1], path[1][0] - path[0][0]))
        tl: list[dict[str, Any]] = [
            {"enter": {"point": list(path[0]), "at": t, "heading_deg": h0}},
            {"leave": {"via": [list(p) for p in path[1:]], "speed": v}},
        ]
        a = random_appearance(rng)
        look = Appearance(shirt=a.shirt, trousers=a.trousers, skin=a.skin, hair=a.hair)
        aid = gen.new_id()
        kw: dict[str, Any] = {"type": "bicycle"} if kind == "bicycle" else {}
        if kind != "bicycle":
            kw["pushes"] = Pushes(kind=kind, id=gen.new_id())  # type: ignore[arg-type]
        gen.out.actors.append(
            Actor(
                id=aid,
                role="cyclist" if kind == "bicycle" else f"{kind}_pusher",
                height=a.height,
                build=a.build,
                appearance=look,
                timeline=tl,
                jitter=False,
                **kw,
            )
        )
