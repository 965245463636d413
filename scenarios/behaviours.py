"""The behaviour library: compile actor timelines into continuous motion.

Each behaviour of a timeline (enter, walk, wander, stand, sit, set_down,
pick_up, meet, walk_with, leave, wait, talk, play_pingpong, fetch, follow) is
turned into keyframes of a piecewise-linear
ground-plane path, posture intervals, activity intervals and luggage events.
:class:`ActorTrack` then samples that motion at any times.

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
from scenarios.budget import MAX_KEYFRAMES
from scenarios.models import (
    STEP_TYPES,
    WAIT_ACTIVITY,
    Actor,
    Enter,
    Fetch,
    Floor,
    Follow,
    Leave,
    Meet,
    PickUp,
    PlayPingpong,
    ScenarioSpec,
    SetDown,
    Sit,
    Stand,
    Talk,
    Wait,
    Walk,
    WalkWith,
    Wander,
    parse_step,
)

#: Maximum distance (m) between an actor and the spot where luggage is set down/picked up.
REACH_M = 1.0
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
        postures: (t0, t1, posture) with posture in {"stand", "sit"}.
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
        self._times: dict[float, float] = {}

    def xy(self, p: tuple[float, float]) -> tuple[float, float]:
        if not self.enabled or self.j.position_m == 0:
            return (float(p[0]), float(p[1]))
        d = self.rng.normal(0.0, self.j.position_m, 2)
        f = self.floor
        return (
            float(np.clip(p[0] + d[0], f.x_min + 0.3, f.x_max - 0.3)),
            float(np.clip(p[1] + d[1], f.y_min + 0.3, f.y_max - 0.3)),
        )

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


def _ref(params: object, key: str) -> int | None:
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


def _step_dependencies(actor: Actor, carrier_of: dict[int, int]) -> set[int]:
    """Actors whose timelines this actor's steps refer to (compiled first): the fields
    each step class declares in ``ACTOR_REFS`` (an actor id) and ``CARRIER_REFS`` (a
    luggage id: its carrier)."""
    deps: set[int] = set()
    for raw in actor.timeline:
        for name, params in raw.items():
            cls = STEP_TYPES.get(name)
            if cls is None:
                continue
            deps.update(d for key in cls.ACTOR_REFS if (d := _ref(params, key)) is not None)
            for key in cls.CARRIER_REFS:
                lid = _ref(params, key)
                if lid is not None and carrier_of.get(lid) is not None:
                    deps.add(carrier_of[lid])
    deps.discard(actor.id)
    return deps


def _order_actors(spec: ScenarioSpec, carrier_of: dict[int, int]) -> list[int]:
    ids = [a.id for a in spec.actors]
    deps = {a.id: _step_dependencies(a, carrier_of) for a in spec.actors}
    for i, a in enumerate(spec.actors):
        for d in deps[a.id]:
            if d not in deps:
                raise VigilError(f"refers to actor {d}, which does not exist", field=f"actors[{i}]")
    order: list[int] = []
    state: dict[int, int] = {}

    def visit(n: int, chain: tuple[int, ...]) -> None:
        if state.get(n) == 2:
            return
        if state.get(n) == 1:
            raise VigilError(
                "actors depend on each other in a cycle: " + " -> ".join(map(str, (*chain, n))),
                field="actors",
            )
        state[n] = 1
        for d in sorted(deps[n]):
            visit(d, (*chain, n))
        state[n] = 2
        order.append(n)

    for n in ids:
        visit(n, ())
    return order


@dataclass
class _KeyBudget:
    """Motion keyframes a compilation may still add (shared by every actor's builder)."""

    left: int = field(default_factory=lambda: MAX_KEYFRAMES)


class _Builder:
    def __init__(
        self,
        spec: ScenarioSpec,
        actor: Actor,
        index: int,
        done: dict[int, ActorTrack],
        luggage_state: dict[int, list[LuggageEvent]],
        carrier_of: dict[int, int],
        jit: _Jitterer,
        rng: np.random.Generator,
        budget: _KeyBudget | None = None,
    ):
        self.spec = spec
        self.budget = budget if budget is not None else _KeyBudget()
        self.actor = actor
        self.index = index
        self.done = done
        self.luggage_state = luggage_state
        self.carrier_of = carrier_of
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

    def run(self) -> ActorTrack:
        steps = []
        for k, raw in enumerate(self.actor.timeline):
            steps.append(parse_step(raw, f"actors[{self.index}].timeline[{k}]"))
        if not steps or steps[0][0] != "enter":
            raise VigilError(
                "the first step of a timeline must be 'enter'",
                field=f"actors[{self.index}].timeline[0]",
            )
        for k, (name, step) in enumerate(steps):
            self.field = f"actors[{self.index}].timeline[{k}].{name}"
            if name != "enter" and k == 0:
                raise self.fail("the first step must be 'enter'")
            gone = self.t >= self.track.t_exit - _EPS
            if name == "enter" and k != 0 and not gone:
                raise self.fail("'enter' may only be the first step or follow a 'leave'")
            if gone and name != "enter":
                raise self.fail("step comes after the actor has already left")
            self.labels = {**WAIT_ACTIVITY, **type(step).ACTIVITIES}
            getattr(self, f"do_{name}")(step)
        return self.track

    def do_enter(self, s: Enter) -> None:
        p = self.jit.xy(s.point)
        self.check_on_floor(p, ".point")
        t = self.jit.time(s.at) or 0.0
        if self.track.key_t:  # coming back after a leave
            if s.at is None or t <= self.track.t_exit + _EPS:
                raise self.fail(
                    f"a re-entry needs 'at' after the exit at {self.track.t_exit:.2f} s", ".at"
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
        v = self.jit.speed(s.speed)
        for i, p in enumerate(s.to):
            p = self.jit.xy(p)
            self.check_on_floor(p, f".to[{i}]")
            self.walk_to(p, v, "walk")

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
        history = [e for e in self.luggage_state.get(s.luggage, []) if e.t <= self.t + _EPS]
        if not history or history[-1].kind != "set_down":
            raise self.fail(
                f"luggage {s.luggage} is not on the floor at {self.t:.2f} s", ".luggage"
            )
        p = history[-1].xy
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
        other = self.done.get(actor_id)
        if other is None:
            raise self.fail(f"actor {actor_id} does not exist", ".actor")
        return other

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
        t_end = leader.t_exit if s.duration is None else self.t + s.duration
        if not math.isfinite(t_end):
            t_end = max(leader.key_t[-1], self.t) if s.duration is None else t_end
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
        self.activity(t0, self.t, "group")
        self.track.interactions.append((t0, self.t, "walking_together", s.actor))
        if s.duration is None and math.isfinite(leader.t_exit):
            self.track.t_exit = leader.t_exit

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
    """Compile every actor's timeline, in dependency order.

    Args:
        spec: a structurally valid spec.
        rng: the simulation's generator (wander points, jitter).
        jitter: apply the spec's per-seed jitter.

    Raises:
        VigilError: naming the step (``actors[i].timeline[k].behaviour...``) that cannot be
            carried out (luggage set down by a non-carrier, waypoint off the floor, ...).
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
    tracks: dict[int, ActorTrack] = {}
    luggage_state: dict[int, list[LuggageEvent]] = {}
    budget = _KeyBudget()
    for aid in _order_actors(spec, carrier_of):
        actor = spec.actors[index[aid]]
        tracks[aid] = _Builder(
            spec,
            actor,
            index[aid],
            tracks,
            luggage_state,
            carrier_of,
            jit if actor.jitter else no_jit,
            rng,
            budget,
        ).run()
    events = sorted(
        (e for t in tracks.values() for e in t.luggage_events), key=lambda e: (e.t, e.luggage_id)
    )
    return CompiledScenario(tracks=tracks, luggage_events=events, initial_carrier=carrier_of)
