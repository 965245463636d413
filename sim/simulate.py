"""Run a scenario: scripted motion → pybullet world → per-tick scene state.

:class:`Simulation` owns every random generator (spawned from one explicit
seed), the compiled behaviour tracks and the pybullet :class:`~sim.world.World`.
Iterating :meth:`Simulation.ticks` yields a :class:`TickState` per tick — the
backend-agnostic scene model that renderers, lasers and the truth writer read.

Units: seconds, metres, radians; world frame z up.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from scenarios.behaviours import CompiledScenario, compile_scenario
from scenarios.spec import ScenarioSpec
from sim.luggage import LUGGAGE_TYPES, LuggageType, carried_pose
from sim.mannequin import (
    STRIDE_PER_HEIGHT,
    Appearance,
    PartShape,
    body_parts,
    pose_parts,
    random_appearance,
)
from sim.world import World


@dataclass
class PersonState:
    """One person at one tick (world frame)."""

    id: int
    x: float
    y: float
    heading: float
    speed: float
    phase: float
    posture: str
    activity: str
    poses: np.ndarray | None = None  # (P, 4, 4) part→world, when posed


@dataclass
class LuggageState:
    """One luggage item at one tick. ``carried_by`` is None once it is on the floor."""

    id: int
    pose: np.ndarray  # (4, 4) bag→world
    carried_by: int | None
    owner: int


@dataclass
class TickState:
    tick: int
    t: float
    persons: list[PersonState] = field(default_factory=list)
    luggage: list[LuggageState] = field(default_factory=list)


@dataclass
class _PersonPlan:
    """Vectorised motion of one person over all ticks."""

    present: np.ndarray  # (T,) bool
    xy: np.ndarray  # (T, 2)
    heading: np.ndarray  # (T,)
    speed: np.ndarray  # (T,)
    phase: np.ndarray  # (T,)


class Simulation:
    """A seeded simulation of one scenario.

    Args:
        spec: validated scenario spec.
        seed: the seed every generator of this simulation is spawned from.
        duration: override of the spec duration, s.
        pose_people: compute articulated part poses each tick (needed for rendering
            and lasers; truth-only camera runs skip it).
    """

    def __init__(
        self,
        spec: ScenarioSpec,
        seed: int = 0,
        duration: float | None = None,
        pose_people: bool = True,
    ):
        self.spec = spec
        self.seed = int(seed)
        self.duration = float(duration if duration is not None else spec.duration)
        ss = np.random.SeedSequence(self.seed)
        motion_ss, look_ss, sensor_ss = ss.spawn(3)
        self.rng_motion = np.random.default_rng(motion_ss)
        self.rng_appearance = np.random.default_rng(look_ss)
        #: generator for sensor noise (renderers and lasers spawn children from it)
        self.rng_sensors = np.random.default_rng(sensor_ss)
        self.jittered = self.seed != spec.canonical_seed
        self.compiled: CompiledScenario = compile_scenario(spec, self.rng_motion, self.jittered)
        self.dt = 1.0 / spec.tick_hz
        self.n_ticks = math.floor(self.duration * spec.tick_hz + 1e-9) + 1
        self.times = np.arange(self.n_ticks) * self.dt
        self.pose_people = pose_people

        self.appearance: dict[int, Appearance] = {}
        self.parts: dict[int, list[PartShape]] = {}
        for actor in spec.actors:
            a = random_appearance(self.rng_appearance, actor.appearance, actor.height, actor.build)
            self.appearance[actor.id] = a
            self.parts[actor.id] = body_parts(a)
        self.luggage_type: dict[int, LuggageType] = {}
        self.luggage_color: dict[int, tuple[int, int, int]] = {}
        for lug in spec.luggage:
            lt = LUGGAGE_TYPES[lug.kind]
            self.luggage_type[lug.id] = lt
            if lug.color is not None:
                self.luggage_color[lug.id] = tuple(int(c) for c in lug.color)  # type: ignore[assignment]
            else:
                j = self.rng_appearance.integers(-15, 16, 3)
                self.luggage_color[lug.id] = tuple(  # type: ignore[assignment]
                    int(np.clip(c + d, 0, 255)) for c, d in zip(lt.color, j, strict=True)
                )
        self.plans = {aid: self._plan(aid) for aid in self.compiled.tracks}
        self.world: World | None = None

    def _plan(self, aid: int) -> _PersonPlan:
        track = self.compiled.tracks[aid]
        t = self.times
        xy = track.position(t)
        present = track.present(t)
        heading = track.heading(t, self.dt)
        d = np.zeros(len(t))
        d[1:] = np.hypot(np.diff(xy[:, 0]), np.diff(xy[:, 1]))
        speed = d / self.dt
        speed[0] = speed[1] if len(speed) > 1 else 0.0
        stride = STRIDE_PER_HEIGHT * self.appearance[aid].height
        phase = 2 * np.pi * np.cumsum(d) / stride
        return _PersonPlan(present, xy, heading, speed, phase)

    # -- objects ----------------------------------------------------------------------------

    def object_table(self) -> list[dict[str, object]]:
        """Static description of every object: id, type, role, appearance, ownership."""
        owner = self.compiled.initial_carrier
        out: list[dict[str, object]] = []
        for actor in self.spec.actors:
            out.append(
                {
                    "id": actor.id,
                    "type": "person",
                    "role": actor.role,
                    "appearance": self.appearance[actor.id].to_dict(),
                    "carries": list(actor.carries),
                }
            )
        for lug in self.spec.luggage:
            lt = self.luggage_type[lug.id]
            out.append(
                {
                    "id": lug.id,
                    "type": "luggage",
                    "kind": lug.kind,
                    "size_m": list(lt.size),
                    "mass_kg": lt.mass,
                    "color": list(self.luggage_color[lug.id]),
                    "owner": owner.get(lug.id),
                }
            )
        return out

    # -- stepping ---------------------------------------------------------------------------

    def ticks(self) -> Iterator[TickState]:
        """Simulate every tick in order; yields the scene state after each tick's physics."""
        world = World(self.spec.environment, self.spec.tick_hz, with_people=self.pose_people)
        self.world = world
        try:
            for aid in self.compiled.tracks:
                world.add_person(aid, self.parts[aid])
            for lid, lt in self.luggage_type.items():
                world.add_luggage(lid, lt)
            carrier: dict[int, int | None] = dict(self.compiled.initial_carrier.items())
            on_floor: dict[int, bool] = {lid: False for lid in self.luggage_type}
            events = list(self.compiled.luggage_events)
            ev_i = 0
            owner = self.compiled.initial_carrier
            for k, t in enumerate(self.times):
                while ev_i < len(events) and events[ev_i].t <= t + 1e-9:
                    ev = events[ev_i]
                    ev_i += 1
                    if ev.kind == "set_down":
                        plan = self.plans[ev.actor_id]
                        j = min(k, len(plan.heading) - 1)
                        world.release_luggage(
                            ev.luggage_id, ev.xy[0], ev.xy[1], float(plan.heading[j])
                        )
                        carrier[ev.luggage_id] = None
                        on_floor[ev.luggage_id] = True
                    else:
                        world.hold_luggage(ev.luggage_id)
                        carrier[ev.luggage_id] = ev.actor_id
                        on_floor[ev.luggage_id] = False
                world.step()
                state = TickState(tick=k, t=float(t))
                for aid, plan in self.plans.items():
                    if not plan.present[k]:
                        if self.pose_people:
                            world.set_person(aid, None)
                        continue
                    track = self.compiled.tracks[aid]
                    posture = track.posture(float(t))
                    ps = PersonState(
                        aid,
                        float(plan.xy[k, 0]),
                        float(plan.xy[k, 1]),
                        float(plan.heading[k]),
                        float(plan.speed[k]),
                        float(plan.phase[k]),
                        posture,
                        track.activity(float(t)),
                    )
                    if self.pose_people:
                        ps.poses = pose_parts(
                            self.appearance[aid],
                            ps.x,
                            ps.y,
                            ps.heading,
                            ps.phase,
                            ps.speed,
                            posture,
                        )
                        world.set_person(aid, ps.poses)
                    state.persons.append(ps)
                present_ids = {p.id: p for p in state.persons}
                for lid, lt in self.luggage_type.items():
                    c = carrier[lid]
                    if on_floor[lid]:
                        state.luggage.append(
                            LuggageState(lid, world.luggage_pose(lid), None, owner.get(lid, 0))
                        )
                    elif c is not None and c in present_ids:
                        p = present_ids[c]
                        pose = carried_pose(lt, p.x, p.y, p.heading, self.appearance[c].height)
                        state.luggage.append(LuggageState(lid, pose, c, owner.get(lid, 0)))
                yield state
        finally:
            world.close()
            self.world = None
