"""The behaviour library: compile actor timelines into continuous motion.

Each behaviour of a timeline (enter, walk, run, wander, stand, sit, set_down,
pick_up, meet, walk_with, leave, wait, talk, play_pingpong, fetch, follow, fall) is
turned into keyframes of a piecewise-linear
ground-plane path, posture intervals, activity intervals and luggage events.
:class:`ActorTrack` then samples that motion at any times.

Timelines are compiled step by step, interleaved across actors where a step waits for
another actor (``after`` triggers, meet / walk_with / follow, pick-ups of a bag others
handle): see :mod:`scenarios.schedule` and :func:`compile_scenario`.

All positions are world-frame ground-plane metres ``(x, y)``; headings are
radians, counter-clockwise from the world ``+x`` axis; times are seconds.
Compilation is deterministic given the ``np.random.Generator`` it is handed
(used by ``wander`` and by per-seed jitter).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from contracts.errors import VigilError
from scenarios import schedule
from scenarios.budget import MAX_KEYFRAMES
from scenarios.models import (
    RUN_MIN_SPEED,
    WAIT_ACTIVITY,
    Actor,
    After,
    Enter,
    Fall,
    Fetch,
    Floor,
    Follow,
    Leave,
    Meet,
    PickUp,
    PlayPingpong,
    Run,
    ScenarioSpec,
    SetDown,
    Sit,
    Stand,
    Talk,
    Wait,
    Walk,
    WalkWith,
    Wander,
    _Step,
    parse_step,
)

#: Maximum distance (m) between an actor and the spot where luggage is set down/picked up.
REACH_M = 1.0
#: How far (m) beyond REACH_M a jittered pick-up may find its bag: it steps up to it.
JITTER_REACH_STEP_M = 1.0
#: Clearance (m) of a jittered waypoint pushed out of a prop it landed in.
JITTER_PROP_CLEARANCE_M = 0.05
#: Distance (m) in front of the actor where luggage is set down when no point is given.
SET_DOWN_AHEAD_M = 0.45
_EPS = 1e-9
#: Speed (m/s) at which a group member catches up with its place beside the leader.
CATCH_UP_SPEED = 1.8
#: Farthest (m) a group member may start from its place beside the leader.
MAX_JOIN_M = 12.0


def _smooth_heading(h: np.ndarray, window: int = 7) -> np.ndarray:
    """Circular moving average of headings (rad), so group formations turn smoothly."""
    if len(h) < 2:
        return h
    c, s = np.cos(h), np.sin(h)
    k = np.ones(window) / window
    pad = window // 2
    cs = np.convolve(np.pad(c, pad, mode="edge"), k, mode="valid")
    ss = np.convolve(np.pad(s, pad, mode="edge"), k, mode="valid")
    return np.arctan2(ss, cs)


@dataclass(frozen=True)
class LuggageEvent:
    """A change of who holds a luggage item, at time ``t`` (s)."""

    t: float
    kind: str  # "set_down" | "pick_up"
    luggage_id: int
    actor_id: int
    xy: tuple[float, float]


@dataclass
class ActorTrack:
    """Compiled motion of one actor.

    Attributes:
        key_t: (K,) keyframe times, s, non-decreasing.
        key_xy: (K, 2) keyframe ground positions, m.
        t_enter, t_exit: presence interval [t_enter, t_exit), s (t_exit may be inf):
            from the first entry to the last exit.
        visits: for a person who leaves and comes back (an ``enter`` step after a
            ``leave``), every visit ``[t_in, t_out)`` in time order (the last one's end
            is ``t_exit``); empty for a single visit ``[t_enter, t_exit)``. The person
            is absent between visits (its keyframes there are meaningless).
        postures: (t0, t1, posture) with posture in {"stand", "sit", "fall", "lie",
            "get_up"} (time-ordered, not overlapping; "stand" outside them).
        activities: (t0, t1, label) covering the presence interval.
        faces: (t0, t1, heading) intervals where the actor faces a fixed heading.
        luggage_events: set-down / pick-up events made by this actor.
        interactions: (t0, t1, kind, other actor id) — ``walking_together``,
            ``following``, ``pingpong``, ``conversation``.
    """

    actor_id: int
    key_t: list[float] = field(default_factory=list)
    key_xy: list[tuple[float, float]] = field(default_factory=list)
    t_enter: float = 0.0
    t_exit: float = math.inf
    visits: list[tuple[float, float]] = field(default_factory=list)
    postures: list[tuple[float, float, str]] = field(default_factory=list)
    activities: list[tuple[float, float, str]] = field(default_factory=list)
    faces: list[tuple[float, float, float]] = field(default_factory=list)
    luggage_events: list[LuggageEvent] = field(default_factory=list)
    initial_heading: float = 0.0
    interactions: list[tuple[float, float, str, int]] = field(default_factory=list)

    # -- sampling ---------------------------------------------------------------------------

    def _arrays(self) -> tuple[np.ndarray, np.ndarray]:
        kt = np.asarray(self.key_t, dtype=float)
        kxy = np.asarray(self.key_xy, dtype=float).reshape(-1, 2)
        return kt, kxy

    def position(self, t: np.ndarray) -> np.ndarray:
        """Ground positions (N, 2), m, at times ``t`` (N,); clamped outside the keyframes."""
        kt, kxy = self._arrays()
        t = np.asarray(t, dtype=float)
        if len(kt) == 1:
            return np.repeat(kxy, len(t), axis=0)
        # np.interp needs strictly increasing xp for well-defined results at repeated
        # times; nudge repeated keyframe times by a tiny epsilon.
        kt = kt + np.arange(len(kt)) * 1e-9
        return np.stack([np.interp(t, kt, kxy[:, 0]), np.interp(t, kt, kxy[:, 1])], axis=1)

    def present(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if not self.visits:
            return (t >= self.t_enter - _EPS) & (t < self.t_exit - _EPS)
        out = np.zeros(np.shape(t), dtype=bool)
        for t_in, t_out in self.visits:
            out |= (t >= t_in - _EPS) & (t < t_out - _EPS)
        return out

    def presence(self) -> list[tuple[float, float]]:
        """The visits ``[(t_in, t_out), ...]`` (one for a person who never re-enters)."""
        return list(self.visits) if self.visits else [(self.t_enter, self.t_exit)]

    @staticmethod
    def _lookup(intervals: list[tuple[float, float, str]], t: float, cache: dict) -> str:
        # Intervals are appended in time order and do not overlap: bisect on the starts
        # (cached; rebuilt when the list grows) instead of a linear scan per tick.
        if cache.get("n") != len(intervals):
            cache["n"] = len(intervals)
            cache["t0"] = [iv[0] - _EPS for iv in intervals]
        i = bisect.bisect_right(cache["t0"], t) - 1
        while i >= 0:
            t0, t1, label = intervals[i]
            if t < t1 - _EPS:
                return label
            if i == 0 or intervals[i - 1][1] <= t0 + _EPS:
                break
            i -= 1
        return "stand"

    def posture(self, t: float) -> str:
        return self._lookup(self.postures, t, self.__dict__.setdefault("_pc", {}))

    def posture_progress(self, t: float) -> float:
        """How far (0 … 1) the posture interval holding ``t`` has run: the progress of a
        ``fall`` or ``get_up`` movement (1.0 outside any interval or in an endless one)."""
        for t0, t1, _ in self.postures:
            if t0 - _EPS <= t < t1 - _EPS:
                if not math.isfinite(t1) or t1 <= t0:
                    return 1.0
                return float(min(1.0, max(0.0, (t - t0) / (t1 - t0))))
        return 1.0

    def activity(self, t: float) -> str:
        return self._lookup(self.activities, t, self.__dict__.setdefault("_ac", {}))

    def heading(self, t: np.ndarray, dt: float) -> np.ndarray:
        """Headings (N,), rad, from the direction of motion; held while stationary."""
        t = np.asarray(t, dtype=float)
        ahead = self.position(t + dt / 2)
        behind = self.position(t - dt / 2)
        d = ahead - behind
        moving = np.hypot(d[:, 0], d[:, 1]) > 1e-4 * dt
        raw = np.arctan2(d[:, 1], d[:, 0])
        out = np.empty(len(t))
        last = self.initial_heading
        for i in range(len(t)):
            if moving[i]:
                last = raw[i]
            out[i] = last
        for t0, t1, h in self.faces:
            sel = (t >= t0 - _EPS) & (t < t1 - _EPS)
            out[sel] = h
        return out


@dataclass
class CompiledScenario:
    """Every actor's track plus the luggage events, ordered by time."""

    tracks: dict[int, ActorTrack]
    luggage_events: list[LuggageEvent]
    initial_carrier: dict[int, int]  # luggage id -> actor id


# ------------------------------------------------------------------------------------ jitter


class _Jitterer:
    def __init__(self, spec: ScenarioSpec, rng: np.random.Generator, enabled: bool):
        self.rng = rng
        self.floor = spec.environment.floor
        self.enabled = enabled
        self.j = spec.jitter
        self.props = [q for q in spec.environment.props if q.solid and q.elevation == 0]
        self._times: dict[float, float] = {}

    def xy(self, p: tuple[float, float]) -> tuple[float, float]:
        """A jittered point: on the floor (0.3 m from its edges) and, when the script's
        own point is outside every solid prop, outside them too (pushed out of a prop it
        landed in, see :func:`_push_out`; no extra random number is drawn, so a seed whose
        point was clear keeps exactly that point)."""
        if not self.enabled or self.j.position_m == 0:
            return (float(p[0]), float(p[1]))
        d = self.rng.normal(0.0, self.j.position_m, 2)
        f = self.floor
        q = (
            float(np.clip(p[0] + d[0], f.x_min + 0.3, f.x_max - 0.3)),
            float(np.clip(p[1] + d[1], f.y_min + 0.3, f.y_max - 0.3)),
        )
        for prop in self.props:
            if _inside_prop(q, prop) and not _inside_prop(p, prop):
                q = _push_out(q, prop, JITTER_PROP_CLEARANCE_M)
        return q

    @staticmethod
    def within_reach(
        p: tuple[float, float], actor: tuple[float, float], reach: float
    ) -> tuple[float, float]:
        """A jittered set-down point ``p`` clamped to ``reach`` (m) from the (jittered)
        actor position: the script's own constraint holds for every seed. Clamped, not
        resampled, so that no extra random number is drawn: a seed whose point was within
        reach gets exactly the point it had before; one that was not gets the nearest
        point within reach on the line to the actor (98 % of ``reach``, clear of the limit
        by more than rounding)."""
        d = math.dist(p, actor)
        if d <= reach:
            return p
        k = 0.98 * reach / d
        return (actor[0] + (p[0] - actor[0]) * k, actor[1] + (p[1] - actor[1]) * k)

    def time(self, t: float | None) -> float | None:
        """Jitter an absolute time; equal nominal times map to equal jittered times, so
        steps that the script synchronises across actors stay synchronised."""
        if t is None or not self.enabled or self.j.time_s == 0:
            return t
        if t not in self._times:
            self._times[t] = max(0.0, float(t + self.rng.normal(0.0, self.j.time_s)))
        return self._times[t]

    def duration(self, d: float | None) -> float | None:
        if d is None or not self.enabled or self.j.time_s == 0:
            return d
        return max(0.1, float(d + self.rng.normal(0.0, self.j.time_s)))

    def speed(self, v: float) -> float:
        if not self.enabled or self.j.speed_frac == 0:
            return v
        return float(v * np.clip(1.0 + self.rng.normal(0.0, self.j.speed_frac), 0.7, 1.3))


# ----------------------------------------------------------------------------- compilation


#: the dependency helpers under their former names (tests and tools use them)
_ref = schedule.ref_id
_step_dependencies = schedule.step_dependencies


@dataclass
class _KeyBudget:
    """Motion keyframes a compilation may still add (shared by every actor's builder)."""

    left: int = field(default_factory=lambda: MAX_KEYFRAMES)


class _Builder:
    """Compiles one actor's timeline step by step (:meth:`advance`), pausing at a step
    that needs another actor's motion or a bag's history not compiled yet.

    Args:
        builders: every actor's builder by actor id (shared; this one included).
        luggage_state: luggage id → its set-down / pick-up events so far (shared).
        handlers: luggage id → actors that set it down or pick it up
            (:func:`scenarios.schedule.luggage_handlers`).
    """

    def __init__(
        self,
        spec: ScenarioSpec,
        actor: Actor,
        index: int,
        builders: dict[int, _Builder],
        luggage_state: dict[int, list[LuggageEvent]],
        handlers: dict[int, set[int]],
        jit: _Jitterer,
        rng: np.random.Generator,
        budget: _KeyBudget | None = None,
    ):
        self.spec = spec
        self.budget = budget if budget is not None else _KeyBudget()
        self.actor = actor
        self.index = index
        self.builders = builders
        self.luggage_state = luggage_state
        self.handlers = handlers
        self.jit = jit
        self.rng = rng
        self.track = ActorTrack(actor_id=actor.id)
        self.t = 0.0
        self.xy = (0.0, 0.0)
        self.heading = 0.0
        self.carrying = set(actor.carries)
        self.floor: Floor = spec.environment.floor
        self.field = ""
        #: activity labels the running step may write (its ACTIVITIES + the wait label)
        self.labels: dict[str, str] = dict(WAIT_ACTIVITY)
        #: parsed timeline (parsed at the first :meth:`advance`), next step index, and
        #: the end time (s) of every finished step
        self.steps: list[tuple[str, _Step]] | None = None
        self.k = 0
        self.step_end: list[float] = []
        #: the running step's ``after`` trigger time (s), None without one
        self.trigger: float | None = None
        #: the earliest start (s) of the next step while it waits for other actors
        #: (None: unknown or not waiting); the actor stands still until then
        self.blocked_until: float | None = None

    # -- helpers --------------------------------------------------------------------------

    def fail(self, problem: str, sub: str = "") -> VigilError:
        return VigilError(problem, field=self.field + sub)

    def check_on_floor(self, p: tuple[float, float], sub: str) -> None:
        if not self.floor.contains(p):
            f = self.floor
            raise self.fail(
                f"waypoint ({p[0]:.2f}, {p[1]:.2f}) is off the floor "
                f"(x in [{f.x_min}, {f.x_max}], y in [{f.y_min}, {f.y_max}])",
                sub,
            )
        for k, prop in enumerate(self.spec.environment.props):
            if prop.solid and prop.elevation == 0 and _inside_prop(p, prop):
                raise self.fail(
                    f"waypoint ({p[0]:.2f}, {p[1]:.2f}) is inside environment.props[{k}] "
                    f"({prop.kind})",
                    sub,
                )

    def key(self, t: float, xy: tuple[float, float]) -> None:
        self.budget.left -= 1
        if self.budget.left < 0:  # a step that never ends (tiny moves, a huge duration)
            raise self.fail(
                f"the scenario needs more than {MAX_KEYFRAMES:,} motion keyframes (the limit); "
                "shorten this step or make its moves longer"
            )
        self.track.key_t.append(float(t))
        self.track.key_xy.append((float(xy[0]), float(xy[1])))
        self.t = float(t)
        self.xy = (float(xy[0]), float(xy[1]))

    def activity(self, t0: float, t1: float, label: str) -> None:
        """Record a truth activity; ``label`` must be declared by the running step class
        (``ACTIVITIES``) or be the wait label (a programming error otherwise)."""
        if label not in self.labels:
            raise RuntimeError(
                f"{self.field}: activity label {label!r} is not declared by the step "
                f"(declared: {sorted(self.labels)}); add it to the step class's ACTIVITIES"
            )
        if t1 > t0 + _EPS:
            self.track.activities.append((t0, t1, label))

    def wait_until(self, at: float | None) -> None:
        at = self.jit.time(at)
        if at is None:
            return
        if at < self.t - 1e-6:
            raise self.fail(
                f"step starts at {at:.2f} s but the actor is busy until {self.t:.2f} s", ".at"
            )
        if at > self.t:
            t0 = self.t
            self.key(at, self.xy)
            self.activity(t0, at, "stand")

    def walk_to(self, p: tuple[float, float], speed: float, label: str) -> None:
        d = math.dist(self.xy, p)
        if d < 1e-9:
            return
        self.heading = math.atan2(p[1] - self.xy[1], p[0] - self.xy[0])
        t0 = self.t
        self.key(self.t + d / speed, p)
        self.activity(t0, self.t, label)

    # -- behaviours -----------------------------------------------------------------------

    # -- scheduling -----------------------------------------------------------------------

    @property
    def finished(self) -> bool:
        return self.steps is not None and self.k >= len(self.steps)

    def compiled_to(self) -> float:
        """Time (s) up to which this actor's motion and luggage events are final: every
        later step starts at or after it (−inf before the entry, +inf when finished)."""
        if self.finished:
            return math.inf
        if not self.step_end:
            return -math.inf
        # a step waiting for others with a known start: standing still until then
        return self.t if self.blocked_until is None else max(self.t, self.blocked_until)

    def _parse(self) -> list[tuple[str, _Step]]:
        steps = []
        for k, raw in enumerate(self.actor.timeline):
            steps.append(parse_step(raw, f"actors[{self.index}].timeline[{k}]"))
        if not steps or steps[0][0] != "enter":
            raise VigilError(
                "the first step of a timeline must be 'enter'",
                field=f"actors[{self.index}].timeline[0]",
            )
        return steps

    def advance(self) -> set[int]:
        """Compile steps until the timeline ends or the next step needs other actors
        compiled further; returns the ids of those actors (empty when finished)."""
        if self.steps is None:
            self.steps = self._parse()
        while self.k < len(self.steps):
            k = self.k
            name, step = self.steps[k]
            self.field = f"actors[{self.index}].timeline[{k}].{name}"
            if name != "enter" and k == 0:
                raise self.fail("the first step must be 'enter'")
            gone = self.t >= self.track.t_exit - _EPS
            if name == "enter" and k != 0 and not gone:
                raise self.fail("'enter' may only be the first step or follow a 'leave'")
            if gone and name != "enter":
                raise self.fail("step comes after the actor has already left")
            self.blocked_until = None
            waits, self.trigger = self._blockers(name, step)
            if waits:
                return waits
            self.blocked_until = None
            self.labels = {**WAIT_ACTIVITY, **type(step).ACTIVITIES}
            if self.trigger is not None and name != "enter":
                self._wait_for_trigger(self.trigger)
            getattr(self, f"do_{name}")(step)
            self.step_end.append(self.t)
            self.k += 1
        return set()

    def run(self) -> ActorTrack:
        """Compile the whole timeline (an actor that needs nobody else)."""
        waits = self.advance()
        if waits:
            raise self.fail(f"waits for actors {sorted(waits)}, which are not compiled")
        return self.track

    def _wait_for_trigger(self, t: float) -> None:
        """Wait standing until trigger time ``t`` (s); an actor still busy then starts
        the step as soon as it is free."""
        if t > self.t:
            t0 = self.t
            self.key(t, self.xy)
            self.activity(t0, t, "stand")

    def _trigger(self, after: After) -> tuple[float | None, set[int]]:
        """``(time, set())`` of a resolved ``after`` trigger (its delay added), or
        ``(None, actors)`` while it depends on actors not compiled far enough."""
        if after.actor is not None:
            b = self.builders.get(after.actor)
            if b is None:
                raise self.fail(f"actor {after.actor} does not exist", ".after.actor")
            step = int(after.step)  # type: ignore[arg-type]
            n = len(b.actor.timeline)
            if step >= n:
                raise self.fail(
                    f"actor {after.actor} has no step {step} (its timeline has {n} steps, "
                    "numbered from 0)",
                    ".after.step",
                )
            if b is self and step >= self.k:
                raise self.fail(
                    f"step {self.k} cannot wait for its own actor's step {step}, which "
                    "comes later (or is this step)",
                    ".after.step",
                )
            if b.k > step:
                return b.step_end[step] + after.delay, set()
            return None, {after.actor}
        lid = int(after.luggage)  # type: ignore[arg-type]
        if lid not in {lug.id for lug in self.spec.luggage}:
            raise self.fail(f"luggage {lid} is not declared under 'luggage'", ".after.luggage")
        others = [h for h in sorted(self.handlers.get(lid, ())) if h != self.actor.id]
        evs = sorted(
            (e for e in self.luggage_state.get(lid, []) if e.kind == after.event),
            key=lambda e: e.t,
        )
        if len(evs) >= after.nth:
            # an event not compiled yet would come after its actor's compiled time, so
            # the n-th is final once every other handler is compiled past it (this
            # actor's own later events come after this step starts)
            t_ev = evs[after.nth - 1].t
            waits = {h for h in others if self.builders[h].compiled_to() < t_ev}
            return (None, waits) if waits else (t_ev + after.delay, set())
        waits = {h for h in others if not self.builders[h].finished}
        if not waits:
            word = "set down" if after.event == "set_down" else "picked up"
            raise self.fail(
                f"luggage {lid} is {word} {len(evs)} time(s), never a time number {after.nth}",
                ".after",
            )
        return None, waits

    def _leader_horizon(self, step: _Step, start: float) -> float | None:
        """Time (s) up to which an actor-referring step reads the other's motion (None:
        its whole timeline)."""
        if isinstance(step, Meet):
            return start
        if isinstance(step, WalkWith | Follow) and step.duration is not None:
            return start + step.duration + MAX_JOIN_M / CATCH_UP_SPEED + 2.0
        if isinstance(step, WalkWith) and step.until is not None:
            return max(start, self.jit.time(step.until) or 0.0) + 1.0
        return None

    def _blockers(self, name: str, step: _Step) -> tuple[set[int], float | None]:
        """Actors this step waits for (empty: it can run now) and its trigger time."""
        trig: float | None = None
        if step.after is not None:
            trig, waits = self._trigger(step.after)
            if waits:
                # the trigger comes no earlier than the waited-for actors' compiled time
                # (their later steps and bag events all end after it): stand until then
                lb = min(self.builders[w].compiled_to() for w in waits) + step.after.delay
                if name != "enter" and math.isfinite(lb):
                    self.blocked_until = max(self.t, lb)
                return waits, None
        cls = type(step)
        refs = [getattr(step, key) for key in cls.ACTOR_REFS]
        bags = [getattr(step, key) for key in cls.CARRIER_REFS]
        pending = [
            r
            for r in refs
            if r in self.builders and r != self.actor.id and not self.builders[r].finished
        ] + [
            h
            for lid in bags
            for h in sorted(self.handlers.get(lid, ()))
            if h != self.actor.id and not self.builders[h].finished
        ]
        if not pending:  # everything referred to is compiled (no jitter drawn here)
            return set(), trig
        if trig is not None:
            start = max(self.t, trig)
        else:  # jit.time is memoised: the step's own wait gets this same time
            at = self.jit.time(step.at)
            start = self.t if at is None else max(self.t, at)
        waits: set[int] = set()
        for r in refs:
            b = self.builders.get(r)
            if b is None or b is self or b.finished:
                continue
            need = self._leader_horizon(step, start)
            if need is None or b.compiled_to() < need:
                waits.add(r)
        for lid in bags:
            for h in self.handlers.get(lid, ()):
                b = self.builders[h]
                if b is not self and not b.finished and b.compiled_to() < start:
                    waits.add(h)
        if waits and name != "enter":  # an actor not yet entered has no position
            self.blocked_until = start
        return waits, trig

    def do_enter(self, s: Enter) -> None:
        p = self.jit.xy(s.point)
        self.check_on_floor(p, ".point")
        t = self.trigger if self.trigger is not None else (self.jit.time(s.at) or 0.0)
        if self.track.key_t:  # coming back after a leave
            if (s.at is None and self.trigger is None) or t <= self.track.t_exit + _EPS:
                raise self.fail(
                    f"a re-entry needs 'at' or 'after' after the exit at {self.track.t_exit:.2f} s",
                    ".at",
                )
            tr = self.track
            if not tr.visits:
                tr.visits.append((tr.t_enter, tr.t_exit))
            tr.visits.append((t, math.inf))
            tr.t_exit = math.inf
            if s.heading_deg is not None:
                self.heading = math.radians(s.heading_deg)
            self.key(t, p)
            return
        self.track.t_enter = t
        if s.heading_deg is not None:
            self.heading = math.radians(s.heading_deg)
        self.track.initial_heading = self.heading
        self.key(t, p)

    def do_walk(self, s: Walk) -> None:
        self.wait_until(s.at)
        self._along(s.to, self.jit.speed(s.speed), "walk")

    def do_run(self, s: Run) -> None:
        self.wait_until(s.at)
        self._along(s.to, max(RUN_MIN_SPEED, self.jit.speed(s.speed)), "run")

    def _along(self, to: list[tuple[float, float]], v: float, label: str) -> None:
        """Go through the jittered waypoints ``to`` (world m; field ``.to[i]``, each
        checked on the floor) at ``v`` m/s, activity ``label`` (``walk`` or ``run``)."""
        for i, p in enumerate(to):
            p = self.jit.xy(p)
            self.check_on_floor(p, f".to[{i}]")
            self.walk_to(p, v, label)

    def do_fall(self, s: Fall) -> None:
        self.wait_until(s.at)
        t0 = self.t
        self.key(t0 + s.fall_s, self.xy)
        self.track.postures.append((t0, self.t, "fall"))
        self.activity(t0, self.t, "fall")
        t1 = self.t
        if s.duration is None and s.until is None:
            assert self.steps is not None
            if self.k != len(self.steps) - 1:
                raise self.fail(
                    "a fall without 'duration' or 'until' lies to the end of the scenario "
                    "and must be the last step"
                )
            self.track.postures.append((t1, math.inf, "lie"))
            self.activity(t1, math.inf, "lie")
            return
        if s.until is not None:
            t2 = float(self.jit.time(s.until))  # type: ignore[arg-type]
            if t2 < t1 - 1e-6:
                raise self.fail(
                    f"'until' is {t2:.2f} s but the person is down only at {t1:.2f} s",
                    ".until",
                )
            t2 = max(t2, t1)
        else:
            t2 = t1 + float(self.jit.duration(s.duration))  # type: ignore[arg-type]
        self.key(t2, self.xy)
        self.track.postures.append((t1, t2, "lie"))
        self.activity(t1, t2, "lie")
        self.key(t2 + s.get_up_s, self.xy)
        self.track.postures.append((t2, self.t, "get_up"))
        self.activity(t2, self.t, "get_up")

    def do_wander(self, s: Wander) -> None:
        self.wait_until(s.at)
        x0, y0, x1, y1 = s.area
        if x1 <= x0 or y1 <= y0:
            raise self.fail("area must be (x_min, y_min, x_max, y_max) with max > min", ".area")
        for corner, sub in (((x0, y0), ".area"), ((x1, y1), ".area")):
            self.check_on_floor(corner, sub)
        duration = self.jit.duration(s.duration) or s.duration
        t_end = self.t + duration
        v = self.jit.speed(s.speed)
        for _ in range(10_000):
            if self.t >= t_end - _EPS:
                break
            for _attempt in range(50):
                p = (float(self.rng.uniform(x0, x1)), float(self.rng.uniform(y0, y1)))
                if not any(
                    prop.solid and _inside_prop(p, prop, 0.3)
                    for prop in self.spec.environment.props
                ):
                    break
            d = math.dist(self.xy, p)
            dt = d / v
            if self.t + dt > t_end:  # truncate the last leg
                frac = (t_end - self.t) / dt if dt > 0 else 0.0
                p = (
                    self.xy[0] + frac * (p[0] - self.xy[0]),
                    self.xy[1] + frac * (p[1] - self.xy[1]),
                )
            self.walk_to(p, v, "wander")
            pause = min(
                float(self.rng.exponential(s.pause_s)) if s.pause_s > 0 else 0.0,
                max(0.0, t_end - self.t),
            )
            if pause > 0:
                t0 = self.t
                self.key(self.t + pause, self.xy)
                self.activity(t0, self.t, "wander")

    def _hold(self, duration: float | None, until: float | None, label: str) -> tuple[float, float]:
        if (duration is None) == (until is None):
            raise self.fail("give exactly one of 'duration' or 'until'")
        t0 = self.t
        if until is not None:
            until = self.jit.time(until)
            assert until is not None
            if until < self.t - 1e-6:
                raise self.fail(
                    f"'until' is {until:.2f} s but the actor is busy until {self.t:.2f} s",
                    ".until",
                )
            t1 = max(until, self.t)
        else:
            t1 = self.t + (self.jit.duration(duration) or 0.0)
        self.key(t1, self.xy)
        self.activity(t0, t1, label)
        return t0, t1

    def _face(self, t0: float, t1: float, face: tuple[float, float] | None) -> None:
        if face is not None and math.dist(face, self.xy) > 1e-6:
            h = math.atan2(face[1] - self.xy[1], face[0] - self.xy[0])
            self.track.faces.append((t0, t1, h))
            self.heading = h

    def do_stand(self, s: Stand) -> None:
        self.wait_until(s.at)
        t0, t1 = self._hold(s.duration, s.until, "stand")
        self._face(t0, t1, s.face)

    def do_sit(self, s: Sit) -> None:
        self.wait_until(s.at)
        seat = self.xy
        t0, t1 = self._hold(s.duration, s.until, "sit")
        self.track.postures.append((t0, t1, "sit"))
        self._face(t0, t1, s.face)
        if s.fidget_m > 0 and t1 - t0 > 2.0:
            # Replace the single hold keyframe by small seated shifts about the seat.
            self.track.key_t.pop()
            self.track.key_xy.pop()
            t, move = t0, 0.6
            while True:
                t_next = t + float(self.rng.exponential(s.fidget_s)) + 0.5
                if t_next + move > t1 - 0.5:
                    break
                r = s.fidget_m * math.sqrt(float(self.rng.uniform()))
                a = float(self.rng.uniform(-math.pi, math.pi))
                p = (seat[0] + r * math.cos(a), seat[1] + r * math.sin(a))
                self.key(t_next, self.xy)
                self.key(t_next + move, p)
                t = t_next + move
            self.key(t1 - 0.25 if self.t < t1 - 0.25 else self.t, self.xy)
            self.key(t1, seat)

    def _hold_labelled(self, s: Wait | Talk, label: str) -> tuple[float, float]:
        self.wait_until(s.at)
        t0, t1 = self._hold(s.duration, s.until, label)
        self._face(t0, t1, s.face)
        return t0, t1

    def do_wait(self, s: Wait) -> None:
        self._hold_labelled(s, "wait")

    def do_talk(self, s: Talk) -> None:
        t0, t1 = self._hold_labelled(s, "talk")
        for other in s.partners:
            if other != self.actor.id:
                self.track.interactions.append((t0, t1, "conversation", other))

    def do_play_pingpong(self, s: PlayPingpong) -> None:
        self.wait_until(s.at)
        x0, y0, x1, y1 = s.area
        if x1 <= x0 or y1 <= y0:
            raise self.fail("area must be (x_min, y_min, x_max, y_max) with max > min", ".area")
        for corner in ((x0, y0), (x1, y1)):
            self.check_on_floor(corner, ".area")
        home = s.home if s.home is not None else ((x0 + x1) / 2, (y0 + y1) / 2)
        if not (x0 <= home[0] <= x1 and y0 <= home[1] <= y1):
            raise self.fail("home must lie inside the area", ".home")
        if (s.duration is None) == (s.until is None):
            raise self.fail("give exactly one of 'duration' or 'until'")
        t_start = self.t
        t_end = self.t + s.duration if s.duration is not None else float(s.until)  # type: ignore[arg-type]
        if t_end < self.t - 1e-6:
            raise self.fail(
                f"'until' is {t_end:.2f} s but the actor is busy until {self.t:.2f} s", ".until"
            )
        v_max = s.speed[1]
        self.walk_to(home, v_max, "play")
        while True:
            a = float(self.rng.uniform(-math.pi, math.pi))
            d = float(self.rng.uniform(*sorted(s.step_m)))
            p = (
                float(np.clip(self.xy[0] + d * math.cos(a), x0, x1)),
                float(np.clip(self.xy[1] + d * math.sin(a), y0, y1)),
            )
            v = float(self.rng.uniform(*sorted(s.speed)))
            pause = float(self.rng.exponential(s.pause_s)) if s.pause_s > 0 else 0.0
            back = math.dist(p, home) / v_max
            if self.t + math.dist(self.xy, p) / v + pause + back > t_end:
                break
            self.key(self.t + math.dist(self.xy, p) / v, p)
            if pause > 0:
                self.key(self.t + pause, p)
        if self.t + math.dist(self.xy, home) / v_max <= t_end:
            self.walk_to(home, v_max, "play")
        self.key(max(t_end, self.t), self.xy)
        self.track.activities = [a for a in self.track.activities if a[0] < t_start - _EPS]
        self.activity(t_start, self.t, "play")
        h = math.atan2(s.face[1] - home[1], s.face[0] - home[0])
        self.track.faces.append((t_start, self.t, h))
        self.heading = h
        if s.partner is not None:
            self.track.interactions.append((t_start, self.t, "pingpong", s.partner))

    def do_fetch(self, s: Fetch) -> None:
        self.wait_until(s.at)
        start = self.xy
        p = (float(s.to[0]), float(s.to[1]))
        self.check_on_floor(p, ".to")
        via = [(float(q[0]), float(q[1])) for q in s.via]
        for i, q in enumerate(via):
            self.check_on_floor(q, f".via[{i}]")
        t0 = self.t
        for q in [*via, p]:
            self.walk_to(q, s.speed, "fetch")
        if s.pause_s > 0:
            self.key(self.t + s.pause_s, self.xy)
        if s.back:
            for q in [*via[::-1], start]:
                self.walk_to(q, s.speed, "fetch")
        self.track.activities = [a for a in self.track.activities if a[0] < t0 - _EPS]
        self.activity(t0, self.t, "fetch")

    def do_follow(self, s: Follow) -> None:
        self.wait_until(s.at)
        leader = self._other(s.actor)
        delay = s.distance / s.speed
        t_end = leader.t_exit + delay if s.duration is None else self.t + s.duration
        if not math.isfinite(t_end):
            t_end = max(leader.key_t[-1] + delay, self.t) if s.duration is None else t_end
        if t_end <= self.t:
            raise self.fail(f"actor {s.actor} has already left at {self.t:.2f} s", ".actor")
        # Join the leader's path at the point it passed `delay` s ago.
        target = tuple(leader.position(np.array([self.t + 1.0 - delay]))[0])
        if math.dist(self.xy, target) > MAX_JOIN_M:
            raise self.fail(
                f"actor {self.actor.id} is {math.dist(self.xy, target):.1f} m behind actor "
                f"{s.actor}'s path; walk closer (within {MAX_JOIN_M:.0f} m) before follow",
                ".actor",
            )
        t0 = self.t
        kt = np.asarray(leader.key_t, dtype=float) + delay
        kxy = np.asarray(leader.key_xy, dtype=float).reshape(-1, 2)
        t_join = self.t + 1.0
        self.key(t_join, target)
        sel = (kt > t_join + 1e-6) & (kt < t_end - 1e-6)
        for ti, (x, y) in zip(kt[sel], kxy[sel], strict=True):
            self.key(float(ti), (float(x), float(y)))
        self.key(t_end, tuple(leader.position(np.array([t_end - delay]))[0]))
        self.activity(t0, self.t, "follow")
        self.track.interactions.append((t0, self.t, "following", s.actor))
        if s.duration is None and math.isfinite(leader.t_exit):
            self.track.t_exit = t_end

    def do_set_down(self, s: SetDown) -> None:
        self.wait_until(s.at)
        if s.luggage not in self.carrying:
            raise self.fail(
                f"actor {self.actor.id} sets down luggage {s.luggage} but is not carrying it",
                ".luggage",
            )
        if s.point is None:
            p = (
                self.xy[0] + SET_DOWN_AHEAD_M * math.cos(self.heading),
                self.xy[1] + SET_DOWN_AHEAD_M * math.sin(self.heading),
            )
        elif self.jit.enabled:
            p = self.jit.within_reach(self.jit.xy(s.point), self.xy, REACH_M)
        else:
            p = (float(s.point[0]), float(s.point[1]))
        self.check_on_floor(p, ".point")
        d = math.dist(p, self.xy)
        if d > REACH_M:
            raise self.fail(
                f"luggage is set down {d:.2f} m from the actor (at most {REACH_M} m)", ".point"
            )
        t0 = self.t
        self.key(self.t + s.duration, self.xy)
        self.activity(t0, self.t, "set_down")
        self._face(t0, self.t, p)
        ev = LuggageEvent(self.t, "set_down", s.luggage, self.actor.id, p)
        self.track.luggage_events.append(ev)
        self.luggage_state.setdefault(s.luggage, []).append(ev)
        self.carrying.discard(s.luggage)

    def do_pick_up(self, s: PickUp) -> None:
        self.wait_until(s.at)
        history = sorted(
            (e for e in self.luggage_state.get(s.luggage, []) if e.t <= self.t + _EPS),
            key=lambda e: e.t,
        )
        if not history or history[-1].kind != "set_down":
            raise self.fail(
                f"luggage {s.luggage} is not on the floor at {self.t:.2f} s", ".luggage"
            )
        p = history[-1].xy
        d = math.dist(p, self.xy)
        if REACH_M < d <= REACH_M + JITTER_REACH_STEP_M and self.jit.enabled:
            # per-seed jitter moved the bag or the approach apart: step up to the bag
            # first (the script's own positions were within reach; seeds that were
            # within reach are unchanged, and no random number is drawn)
            k = 0.9 * REACH_M / d
            self.walk_to(
                (p[0] + (self.xy[0] - p[0]) * k, p[1] + (self.xy[1] - p[1]) * k), 1.0, "pick_up"
            )
            d = math.dist(p, self.xy)
        if d > REACH_M:
            raise self.fail(
                f"luggage {s.luggage} is {d:.2f} m away when picked up (at most {REACH_M} m)",
                ".luggage",
            )
        t0 = self.t
        self.key(self.t + s.duration, self.xy)
        self.activity(t0, self.t, "pick_up")
        self._face(t0, self.t, p)
        ev = LuggageEvent(self.t, "pick_up", s.luggage, self.actor.id, p)
        self.track.luggage_events.append(ev)
        self.luggage_state.setdefault(s.luggage, []).append(ev)
        self.carrying.add(s.luggage)

    def _other(self, actor_id: int) -> ActorTrack:
        other = self.builders.get(actor_id)
        if other is None:
            raise self.fail(f"actor {actor_id} does not exist", ".actor")
        if other is self:
            raise self.fail(f"actor {actor_id} refers to itself", ".actor")
        return other.track

    def do_meet(self, s: Meet) -> None:
        self.wait_until(s.at)
        other = self._other(s.actor)
        target = tuple(other.position(np.array([self.t]))[0])
        d = math.dist(self.xy, target)
        if d > s.distance:
            f = (d - s.distance) / d
            p = (
                self.xy[0] + f * (target[0] - self.xy[0]),
                self.xy[1] + f * (target[1] - self.xy[1]),
            )
            self.check_on_floor(p, ".actor")
            self.walk_to(p, self.jit.speed(s.speed), "meet")
        self.heading = math.atan2(target[1] - self.xy[1], target[0] - self.xy[0])

    def do_walk_with(self, s: WalkWith) -> None:
        self.wait_until(s.at)
        leader = self._other(s.actor)
        with_leader = s.duration is None and s.until is None and s.until_at is None
        if s.duration is not None:
            t_end = self.t + s.duration
        elif s.until is not None:
            t_end = float(self.jit.time(s.until))  # type: ignore[arg-type]
            if t_end <= self.t:
                raise self.fail(
                    f"'until' is {t_end:.2f} s but the actor is busy until {self.t:.2f} s",
                    ".until",
                )
        elif s.until_at is not None:
            t_end = self._leader_reaches(leader, s.until_at, s.radius)
        else:
            t_end = leader.t_exit
            if not math.isfinite(t_end):
                t_end = max(leader.key_t[-1], self.t)
        if t_end <= self.t:
            raise self.fail(f"actor {s.actor} has already left at {self.t:.2f} s", ".actor")

        # Join the group: reach the place beside the leader at up to CATCH_UP_SPEED.
        def place(tq: np.ndarray) -> np.ndarray:
            lp = leader.position(tq)
            lh = _smooth_heading(leader.heading(tq, 0.2))
            ox, oy = s.offset
            return np.stack(
                [
                    lp[:, 0] + ox * np.cos(lh) - oy * np.sin(lh),
                    lp[:, 1] + ox * np.sin(lh) + oy * np.cos(lh),
                ],
                axis=1,
            )

        join = 1.0
        for _ in range(5):
            target = place(np.array([self.t + join]))[0]
            join = max(1.0, math.dist(self.xy, target) / CATCH_UP_SPEED)
        if math.dist(self.xy, target) > MAX_JOIN_M:
            raise self.fail(
                f"actor {self.actor.id} is {math.dist(self.xy, target):.1f} m from its place "
                f"beside actor {s.actor}; walk closer (within {MAX_JOIN_M:.0f} m) before walk_with",
                ".actor",
            )
        dt = 0.2
        ts = np.arange(self.t + join, t_end, dt)
        if len(ts) == 0 or ts[-1] < t_end - 1e-6:
            ts = np.append(ts, t_end)
        ts = ts[ts > self.t]
        pxy = place(ts)
        px, py = pxy[:, 0], pxy[:, 1]
        t0 = self.t
        for ti, x, y in zip(ts, px, py, strict=True):
            p = (
                float(np.clip(x, self.floor.x_min, self.floor.x_max)),
                float(np.clip(y, self.floor.y_min, self.floor.y_max)),
            )
            self.key(float(ti), p)
        for a, b, label in _companion_stretches(t0, self.t, leader.activities):
            self.activity(a, b, label)
        self.track.interactions.append((t0, self.t, "walking_together", s.actor))
        if len(pxy) > 1:  # face the way the group walked when it ends
            d = pxy[-1] - pxy[-2]
            if math.hypot(d[0], d[1]) > 1e-6:
                self.heading = math.atan2(d[1], d[0])
        if with_leader and math.isfinite(leader.t_exit):
            self.track.t_exit = leader.t_exit

    def _leader_reaches(
        self, leader: ActorTrack, point: tuple[float, float], radius: float
    ) -> float:
        """The time (s) after now at which ``leader`` is closest to ``point`` during its
        first pass within ``radius`` m of it (sampled every 0.04 s)."""
        t_last = leader.t_exit if math.isfinite(leader.t_exit) else leader.key_t[-1]
        ts = np.arange(self.t, max(t_last, self.t) + 0.04, 0.04)
        xy = leader.position(ts)
        d = np.hypot(xy[:, 0] - point[0], xy[:, 1] - point[1])
        inside = np.flatnonzero(d <= radius)
        if len(inside) == 0:
            raise self.fail(
                f"actor {leader.actor_id} never comes within {radius} m of "
                f"({point[0]:.2f}, {point[1]:.2f}) after {self.t:.2f} s",
                ".until_at",
            )
        i0 = int(inside[0])
        gaps = np.flatnonzero(d[i0:] > radius)
        i1 = i0 + (int(gaps[0]) if len(gaps) else len(d) - i0)
        return float(ts[i0 + int(np.argmin(d[i0:i1]))])

    def do_leave(self, s: Leave) -> None:
        self.wait_until(s.at)
        v = self.jit.speed(s.speed)
        for i, p in enumerate(s.via):
            p = self.jit.xy(p)
            self.check_on_floor(p, f".via[{i}]")
            self.walk_to(p, v, "leave")
        self.track.t_exit = self.t
        if self.track.visits:
            self.track.visits[-1] = (self.track.visits[-1][0], self.t)


def _companion_stretches(
    t0: float, t1: float, leader_acts: list[tuple[float, float, str]]
) -> list[tuple[float, float, str]]:
    """Truth labels of a companion walking with a leader over [t0, t1] s: ``wait``
    while the leader waits (a ``wait`` step: the group stands by a door), ``group``
    elsewhere. Leader activities are ``(t0 s, t1 s, label)``."""
    out: list[tuple[float, float, str]] = []
    t = t0
    for a, b, label in sorted(leader_acts):
        if label != "wait" or b <= t or a >= t1:
            continue
        a, b = max(a, t), min(b, t1)
        if a > t:
            out.append((t, a, "group"))
        out.append((a, b, "wait"))
        t = b
    if t1 > t:
        out.append((t, t1, "group"))
    return out


def _push_out(p: tuple[float, float], prop: object, clearance: float) -> tuple[float, float]:
    """``p`` (inside the prop's footprint) moved to the nearest point ``clearance`` m
    outside it, across the nearest edge (in the prop's own frame)."""
    cx, cy = prop.center  # type: ignore[attr-defined]
    sx, sy, _ = prop.size  # type: ignore[attr-defined]
    a = math.radians(prop.yaw_deg)  # type: ignore[attr-defined]
    dx, dy = p[0] - cx, p[1] - cy
    lx = dx * math.cos(a) + dy * math.sin(a)
    ly = -dx * math.sin(a) + dy * math.cos(a)
    if sx / 2 - abs(lx) < sy / 2 - abs(ly):
        lx = math.copysign(sx / 2 + clearance, lx)
    else:
        ly = math.copysign(sy / 2 + clearance, ly)
    return (cx + lx * math.cos(a) - ly * math.sin(a), cy + lx * math.sin(a) + ly * math.cos(a))


def _inside_prop(p: tuple[float, float], prop: object, margin: float = 0.0) -> bool:
    cx, cy = prop.center  # type: ignore[attr-defined]
    sx, sy, _ = prop.size  # type: ignore[attr-defined]
    a = math.radians(prop.yaw_deg)  # type: ignore[attr-defined]
    dx, dy = p[0] - cx, p[1] - cy
    lx = dx * math.cos(a) + dy * math.sin(a)
    ly = -dx * math.sin(a) + dy * math.cos(a)
    return abs(lx) < sx / 2 + margin and abs(ly) < sy / 2 + margin


def compile_scenario(
    spec: ScenarioSpec, rng: np.random.Generator, jitter: bool
) -> CompiledScenario:
    """Compile every actor's timeline, in dependency order, step by step.

    Actors are visited in :func:`scenarios.schedule.order_actors` order; each compiles
    until a step needs something of another actor not compiled yet, then the next actor
    goes on, round after round. A script whose actors depend on each other without a
    cycle finishes in the first round, in exactly the order (and with exactly the random
    draws) of a whole-actor topological compilation.

    Args:
        spec: a structurally valid spec.
        rng: the simulation's generator (wander points, jitter).
        jitter: apply the spec's per-seed jitter.

    Raises:
        VigilError: naming the step (``actors[i].timeline[k].behaviour...``) that cannot be
            carried out (luggage set down by a non-carrier, waypoint off the floor, ...),
            or (field ``actors``) the actors of a dependency cycle, in one line.
    """
    carrier_of: dict[int, int] = {}
    for i, a in enumerate(spec.actors):
        for lid in a.carries:
            if lid in carrier_of:
                raise VigilError(
                    f"luggage {lid} is already carried by actor {carrier_of[lid]}",
                    field=f"actors[{i}].carries",
                )
            carrier_of[lid] = a.id
    jit = _Jitterer(spec, rng, jitter)
    no_jit = _Jitterer(spec, rng, False)
    index = {a.id: i for i, a in enumerate(spec.actors)}
    handlers = schedule.luggage_handlers(spec, carrier_of)
    order = schedule.order_actors(spec, carrier_of, handlers)
    luggage_state: dict[int, list[LuggageEvent]] = {}
    budget = _KeyBudget()
    builders: dict[int, _Builder] = {}
    for aid in order:
        actor = spec.actors[index[aid]]
        builders[aid] = _Builder(
            spec,
            actor,
            index[aid],
            builders,
            luggage_state,
            handlers,
            jit if actor.jitter else no_jit,
            rng,
            budget,
        )
    # Rounds over the builders in dependency order: each compiles until a step needs
    # something not compiled yet (an acyclic script finishes in the first round, in the
    # order of the actor dependencies). A round without progress is a real cycle.
    tracks: dict[int, ActorTrack] = {}
    pending = list(order)
    while pending:
        waits: dict[int, tuple[str, set[int]]] = {}
        progressed = False
        for aid in pending:
            b = builders[aid]
            k_before = b.k
            w = b.advance()
            if b.finished:
                tracks[aid] = b.track
            else:
                waits[aid] = (b.field, w)
            progressed |= b.finished or b.k != k_before
        pending = [aid for aid in pending if not builders[aid].finished]
        if pending and not progressed:
            raise schedule.cycle_error(waits)
    events = sorted(
        (e for t in tracks.values() for e in t.luggage_events), key=lambda e: (e.t, e.luggage_id)
    )
    return CompiledScenario(tracks=tracks, luggage_events=events, initial_carrier=carrier_of)
