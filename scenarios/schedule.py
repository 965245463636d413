"""Which actor timelines depend on which: the compile order and the cycle report.

The behaviour compiler (:mod:`scenarios.behaviours`) builds every actor's timeline step
by step. A step may need something from another actor:

* an actor reference (``meet``, ``walk_with``, ``follow``: the step classes'
  ``ACTOR_REFS``) needs that actor's motion up to some time;
* a pick-up (``CARRIER_REFS``) needs the bag's history up to the pick-up time, i.e. every
  actor that sets the bag down or picks it up (its *handlers*) compiled that far;
* an ``after`` trigger needs the other actor's step finished, or the bag's n-th event
  known.

Dependencies are therefore per step and time, not per actor: the compiler runs each
actor's builder until a step needs something not yet compiled, then goes on with the
next actor, round after round (:func:`compile order <order_actors>` first). Only when no
builder can go on is there a real cycle, reported by :func:`cycle_error` in one line.

This module decides nothing about motion; it reads raw (not yet validated) timelines,
so a malformed step is skipped here and reported by its own validation.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import pairwise

from contracts.errors import VigilError
from scenarios.models import STEP_TYPES, Actor, ScenarioSpec


def ref_id(params: object, key: str) -> int | None:
    """The integer id ``params[key]`` of a not yet validated step, or None if it is not one
    (the step's own validation then reports the bad value with its field path)."""
    if not isinstance(params, dict):
        return None
    v = params.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float | str):
        return None
    try:
        f = float(v)
        return int(f) if f.is_integer() else None
    except (ValueError, OverflowError):
        return None


def _steps(actor: Actor) -> list[tuple[str, object]]:
    out = []
    for raw in actor.timeline:
        if isinstance(raw, dict):
            out.extend(raw.items())
    return out


def luggage_handlers(spec: ScenarioSpec, carrier_of: Mapping[int, int]) -> dict[int, set[int]]:
    """Luggage id → actors whose timelines set it down or pick it up (the step classes'
    ``LUGGAGE_WRITES``), plus its first carrier."""
    out: dict[int, set[int]] = {lid: {aid} for lid, aid in carrier_of.items()}
    for actor in spec.actors:
        for name, params in _steps(actor):
            cls = STEP_TYPES.get(name)
            for key in cls.LUGGAGE_WRITES if cls is not None else ():
                lid = ref_id(params, key)
                if lid is not None:
                    out.setdefault(lid, set()).add(actor.id)
    return out


def after_refs(params: object) -> tuple[int | None, int | None]:
    """``(actor id, luggage id)`` named by a raw step's ``after`` trigger (None, None)."""
    after = params.get("after") if isinstance(params, dict) else None
    return ref_id(after, "actor"), ref_id(after, "luggage")


def step_dependencies(
    actor: Actor,
    carrier_of: Mapping[int, int],
    handlers: Mapping[int, set[int]] | None = None,
) -> set[int]:
    """Actors whose timelines this actor's steps refer to: the fields each step class
    declares in ``ACTOR_REFS`` (an actor id) and ``CARRIER_REFS`` (a luggage id: its
    handlers, or its carrier when ``handlers`` is not given), and ``after`` triggers.
    Used to order the compilation (referred actors first where there is no cycle)."""
    handlers = handlers if handlers is not None else {k: {v} for k, v in carrier_of.items()}
    deps: set[int] = set()
    for name, params in _steps(actor):
        cls = STEP_TYPES.get(name)
        if cls is None:
            continue
        deps.update(d for key in cls.ACTOR_REFS if (d := ref_id(params, key)) is not None)
        for key in cls.CARRIER_REFS:
            lid = ref_id(params, key)
            if lid is not None:
                deps.update(handlers.get(lid, ()))
        a_ref, l_ref = after_refs(params)
        if a_ref is not None:
            deps.add(a_ref)
        if l_ref is not None:
            deps.update(handlers.get(l_ref, ()))
    deps.discard(actor.id)
    return deps


def order_actors(
    spec: ScenarioSpec, carrier_of: Mapping[int, int], handlers: Mapping[int, set[int]]
) -> list[int]:
    """Actor ids in compile order: depth first, every actor after the actors it refers to
    (a back edge of a dependency cycle is skipped: the step-level scheduling decides
    whether the cycle is real).

    Raises:
        VigilError: an actor refers to an actor id that does not exist.
    """
    deps = {a.id: step_dependencies(a, carrier_of, handlers) for a in spec.actors}
    for i, a in enumerate(spec.actors):
        for d in sorted(deps[a.id]):
            if d not in deps:
                raise VigilError(f"refers to actor {d}, which does not exist", field=f"actors[{i}]")
    order: list[int] = []
    state: dict[int, int] = {}
    for root in (a.id for a in spec.actors):
        if root in state:
            continue
        # iterative depth-first search (a long chain of references must not hit the
        # recursion limit); children in id order, as the actor ids are compared
        state[root] = 1
        stack = [(root, iter(sorted(deps[root])))]
        while stack:
            n, children = stack[-1]
            for d in children:
                if d not in state:
                    state[d] = 1
                    stack.append((d, iter(sorted(deps[d]))))
                    break
            else:
                stack.pop()
                state[n] = 2
                order.append(n)
    return order


def cycle_error(waits: Mapping[int, tuple[str, set[int]]]) -> VigilError:
    """The one-line error for builders that can no longer go on.

    Args:
        waits: actor id → (field of the step it is stuck at, actors it waits for), for
            every unfinished actor (each waits for unfinished actors only, so a cycle
            exists).
    """
    start = min(waits)
    path = [start]
    seen = {start: 0}
    while True:
        nxt = min(d for d in waits[path[-1]][1] if d in waits)
        if nxt in seen:
            cyc = [*path[seen[nxt] :], nxt]
            break
        seen[nxt] = len(path)
        path.append(nxt)
    detail = "; ".join(f"{waits[a][0]} waits for actor {b}" for a, b in pairwise(cyc))
    return VigilError(
        "actors depend on each other in a cycle: " + " -> ".join(map(str, cyc)) + f" ({detail})",
        field="actors",
    )
