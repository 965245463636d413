"""Generators of seeded activity: ``population:`` blocks that expand into actors.

A long session (up to 3.5 h) cannot be scripted by hand, so a spec may declare
generators that expand, deterministically from the seed and the session length,
into ordinary actors with ordinary timelines (compiled by
:mod:`scenarios.behaviours` like any hand-written actor):

* ``poisson_routes`` — people crossing on routes, each route an independent
  Poisson process; some arrivals are side-by-side groups (``walk_with``), some a
  pair following each other (``follow``), some groups stop to talk (``talk``),
  routes may end with a wait by a door (``wait``).
* ``burst`` — ``count`` people within a window (a class letting out): the
  anomalous window of the session, written to ``truth/anomalies.json``.
* ``desk_workers`` — lab regulars who come in through a door, walk the aisle
  loop to their seat, sit (fidgeting), leave, and come back later: one person (one
  actor id in the truth) for all the visits of a worker, absent in between (a laser
  tracker sees a new track per visit; re-identifying the person is its problem).
* ``concourse`` — station passengers at PETS 2006 density who cross, pass the
  luggage area and the cameras' sight lines to the bags, wait, loiter, sit on benches
  and walk in groups, keeping clear of the bags and the scripted actors
  (:mod:`scenarios.concourse`).
* ``pingpong`` — two players who play games at the ends of a table: stretches of
  play; between them one player now and then fetches a ball that flew metres away
  while the other waits; after a game both rest beside the table and change ends;
  an optional spectator sits at a desk next to one player for the whole session.

Generated actors carry ``jitter: false``: their randomness is the generator's
own (a stream spawned from the seed), so the per-seed jitter of hand-written
scripts does not apply twice. World frame, metres, seconds.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from contracts.errors import VigilError
from scenarios.appearance import random_appearance
from scenarios.behaviours import _inside_prop
from scenarios.detour import _route
from scenarios.models import (
    Actor,
    Appearance,
    Burst,
    Concourse,
    DeskWorkers,
    Movers,
    Pingpong,
    PoissonRoutes,
    Route,
    ScenarioSpec,
)
from scenarios.movers import expand_movers

#: spawn key of the population's random stream (distinct from the simulation's children)
POPULATION_STREAM = 0x706F70
#: side-by-side offsets (m, leader frame: x forward, y left) of group members
GROUP_OFFSETS = ((0.0, 0.6), (0.0, -0.6), (-0.8, 0.3), (-0.8, -0.3), (-0.8, 0.9))
#: margin (m) kept from the floor edges when jittering route points
EDGE_MARGIN_M = 0.12
#: least distance (m) between the centres of two people waiting by the same door at the
#: same time (a person is about 0.45 m wide) and the rings of spots tried beside a door
WAIT_SPACING_M = 0.55
WAIT_RINGS = 4
WAIT_ANGLES = 12


@dataclass
class Expansion:
    """Actors generated for one session plus the anomalous windows they contain."""

    actors: list[Actor] = field(default_factory=list)
    anomalies: list[dict[str, Any]] = field(default_factory=list)


def _path_length(points: list[tuple[float, float]]) -> float:
    return float(sum(math.dist(a, b) for a, b in itertools.pairwise(points)))


def _point_at(points: list[tuple[float, float]], frac: float) -> tuple[int, tuple[float, float]]:
    """Split a polyline at ``frac`` of its length: (index of the next vertex, point)."""
    target = frac * _path_length(points)
    acc = 0.0
    for i in range(1, len(points)):
        seg = math.dist(points[i - 1], points[i])
        if acc + seg >= target and seg > 0:
            f = (target - acc) / seg
            a, b = points[i - 1], points[i]
            return i, (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
        acc += seg
    return len(points) - 1, points[-1]


def _ring_path(
    aisle: list[tuple[float, float]], a: tuple[float, float], b: tuple[float, float]
) -> list[tuple[float, float]]:
    """Waypoints from ``a`` to ``b`` along the closed ``aisle`` loop (shorter way round)."""
    n = len(aisle)
    ia = min(range(n), key=lambda i: math.dist(aisle[i], a))
    ib = min(range(n), key=lambda i: math.dist(aisle[i], b))
    fwd = [aisle[(ia + k) % n] for k in range((ib - ia) % n + 1)]
    bwd = [aisle[(ia - k) % n] for k in range((ia - ib) % n + 1)]
    best = min((fwd, bwd), key=lambda p: _path_length([a, *p, b]))
    return [*best, b]


class _Gen:
    def __init__(
        self, spec: ScenarioSpec, rng: np.random.Generator, duration: float, seed: int = 0
    ):
        self.spec = spec
        self.rng = rng
        self.seed = seed
        self.duration = duration
        self.floor = spec.environment.floor
        used = [a.id for a in spec.actors] + [g.id for g in spec.luggage]
        used += [a.pushes.id for a in spec.actors if a.pushes is not None]
        self.next_id = max(used, default=0) + 1
        self.out = Expansion()
        #: spots (x m, y m, t0 s, t1 s) where people wait by a door, so a later waiter
        #: stands beside the earlier ones instead of in the same place
        self.wait_spots: list[tuple[float, float, float, float]] = []

    # -- helpers ----------------------------------------------------------------------------

    def new_id(self) -> int:
        i = self.next_id
        if i > 65535:
            raise VigilError(
                "the population generates more than 65535 objects; shorten the session "
                "or lower the rates",
                field="population",
            )
        self.next_id += 1
        return i

    def clip(self, p: tuple[float, float]) -> tuple[float, float]:
        f, m = self.floor, EDGE_MARGIN_M
        return (
            float(np.clip(p[0], f.x_min + m, f.x_max - m)),
            float(np.clip(p[1], f.y_min + m, f.y_max - m)),
        )

    def free(self, p: tuple[float, float], margin: float = 0.3) -> bool:
        return not any(
            q.solid and q.elevation == 0 and _inside_prop(p, q, margin)
            for q in self.spec.environment.props
        )

    def jitter_path(
        self, route: Route, sigma: float, rng: np.random.Generator | None = None
    ) -> list[tuple[float, float]]:
        """The route with every point moved by N(0, sigma²) (kept on the floor and clear
        of solid props; a point that cannot be moved stays where it is), drawn from
        ``rng`` (default: the population's stream)."""
        rng = self.rng if rng is None else rng
        pts = [(float(p[0]), float(p[1])) for p in route.path]
        if sigma <= 0:
            return pts
        out = []
        for p in pts:
            q = p
            for _ in range(10):
                dx, dy = rng.normal(0.0, sigma, 2)
                cand = self.clip((p[0] + dx, p[1] + dy))
                if self.free(cand):
                    q = cand
                    break
            out.append(q)
        return out

    def speed(self, ms: tuple[float, float]) -> float:
        return float(np.clip(self.rng.normal(ms[0], ms[1]), 0.6, 2.0))

    def add(self, aid: int, role: str, timeline: list[dict[str, Any]], **kw: Any) -> None:
        self.out.actors.append(
            Actor(id=aid, role=role, timeline=timeline, jitter=False, **kw)  # type: ignore[arg-type]
        )

    def appearance(self) -> dict[str, Any]:
        a = random_appearance(self.rng)
        return {
            "appearance": Appearance(shirt=a.shirt, trousers=a.trousers, skin=a.skin, hair=a.hair),
            "height": a.height,
            "build": a.build,
        }

    def side_offset(self, path: list[tuple[float, float]], k: int) -> tuple[float, float]:
        """Offset (m, leader frame) of the k-th group member. The first member goes on the
        side with more room for a pair; the whole formation is mirrored with it, so no two
        members share a place (a person is about 0.45 m wide; places are >= 0.6 m apart)."""
        ox, oy = GROUP_OFFSETS[k % len(GROUP_OFFSETS)]
        _, mid = _point_at(path, 0.5)
        i, _ = _point_at(path, 0.5)
        a, b = path[i - 1], path[i]
        h = math.atan2(b[1] - a[1], b[0] - a[0])
        left = (mid[0] - 0.6 * math.sin(h), mid[1] + 0.6 * math.cos(h))
        right = (mid[0] + 0.6 * math.sin(h), mid[1] - 0.6 * math.cos(h))
        f = self.floor

        def room(p: tuple[float, float]) -> float:
            return min(p[0] - f.x_min, f.x_max - p[0], p[1] - f.y_min, f.y_max - p[1])

        return (ox, -oy) if room(right) > room(left) else (ox, oy)

    # -- crossings --------------------------------------------------------------------------

    def party(
        self,
        t: float,
        route: Route,
        size: int,
        speed: tuple[float, float],
        lateral: float,
        role: str,
        talk_s: float | None = None,
        follow_m: float | None = None,
    ) -> list[int]:
        """One arrival on ``route`` at ``t``: a person, a group, or a following pair."""
        path = self.jitter_path(route, lateral)
        v = self.speed(speed)
        leader = self.new_id()
        ids = [leader]
        p0 = path[0]
        h0 = math.degrees(math.atan2(path[1][1] - p0[1], path[1][0] - p0[0]))
        members = [self.new_id() for _ in range(size - 1)]
        tl: list[dict[str, Any]] = [{"enter": {"point": list(p0), "at": t, "heading_deg": h0}}]
        t_talk0 = t_talk1 = None
        talk_q = p0
        if talk_s is not None and members:
            t_talk0, t_talk1, talk_q = self._talk_on_the_way(tl, t, path, v, members, talk_s)
        elif route.wait_s is not None:
            self._wait_at_door(tl, path, v, route.wait_s, t, len(members))
        else:
            tl.append({"leave": {"via": [list(p) for p in path[1:]], "speed": v}})
        look = self.appearance()
        self.add(leader, role, tl, **look)
        for k, mid in enumerate(members):
            ids.append(mid)
            if follow_m is not None:
                delay = follow_m / v
                mtl: list[dict[str, Any]] = [
                    {
                        "enter": {
                            "point": list(p0),
                            "at": t + max(0.0, delay - 1.0),
                            "heading_deg": h0,
                        }
                    },
                    {"follow": {"actor": leader, "distance": follow_m, "speed": v}},
                ]
            else:
                talk = None if t_talk0 is None or t_talk1 is None else (t_talk0, t_talk1, talk_q)
                mtl = self._member_timeline(t, path, h0, k, leader, mid, members, talk)
            self.add(mid, role, mtl, **self.appearance())
        return ids

    def _talk_on_the_way(
        self,
        tl: list[dict[str, Any]],
        t: float,
        path: list[tuple[float, float]],
        v: float,
        members: list[int],
        talk_s: float,
    ) -> tuple[float, float, tuple[float, float]]:
        """Append to the leader's timeline ``tl`` a walk to a random point of ``path``, a
        talk of ``talk_s`` s with ``members`` there, and the leave along the rest.

        Returns:
            ``(talk start s, talk end s, talk point m)``.
        """
        p0 = path[0]
        i, q = _point_at(path, float(self.rng.uniform(0.35, 0.65)))
        talk_q = q
        first = [*path[1:i], q]
        rest = path[i:]
        tl.append({"walk": {"to": [list(p) for p in first], "speed": v}})
        t_talk0 = t + _path_length([p0, *first]) / v
        t_talk1 = t_talk0 + talk_s
        a = path[i - 1]
        h = math.atan2(q[1] - a[1], q[0] - a[0])
        offs = [self.side_offset(path, k) for k in range(len(members))]
        pts = [
            (
                q[0] + ox * math.cos(h) - oy * math.sin(h),
                q[1] + ox * math.sin(h) + oy * math.cos(h),
            )
            for ox, oy in offs
        ]
        centre = (float(np.mean([p[0] for p in pts])), float(np.mean([p[1] for p in pts])))
        tl.append({"talk": {"partners": members, "duration": talk_s, "face": list(centre)}})
        tl.append({"leave": {"via": [list(p) for p in rest], "speed": v}})
        return t_talk0, t_talk1, talk_q

    def _wait_at_door(
        self,
        tl: list[dict[str, Any]],
        path: list[tuple[float, float]],
        v: float,
        wait_s: tuple[float, float],
        t: float,
        n_members: int = 0,
    ) -> None:
        """Append to ``tl`` (an arrival at ``t`` s) a walk along ``path`` (speed ``v``
        m/s) to 0.5 m in front of its last point (or the nearest spot beside it clear of
        those waiting there then, with room for ``n_members`` companions at their group
        places), a random wait (``wait_s`` range, s) facing it, and the leave."""
        if len(path) > 2:
            tl.append({"walk": {"to": [list(p) for p in path[1:-1]], "speed": v}})
        last = path[-1]
        before = path[-2]
        d = math.dist(before, last)
        stop = last
        if d > 0.5:  # wait 0.5 m in front of the door, facing it
            f = (d - 0.5) / d
            stop = (
                before[0] + f * (last[0] - before[0]),
                before[1] + f * (last[1] - before[1]),
            )
        w = max(float(self.rng.uniform(*sorted(wait_s))), 0.5)
        t_arrive = t + _path_length([*path[:-1], stop]) / v
        h = math.atan2(stop[1] - before[1], stop[0] - before[0])
        rel = [(0.0, 0.0)] + [
            (ox * math.cos(h) - oy * math.sin(h), ox * math.sin(h) + oy * math.cos(h))
            for ox, oy in (self.side_offset(path, k) for k in range(n_members))
        ]
        t_leave = t_arrive + w + math.dist(stop, last) / 0.8
        stop = self._free_wait_spot(stop, t_arrive, t_leave, rel)
        tl.append({"walk": {"to": [list(stop)], "speed": v}})
        tl.append({"wait": {"duration": w, "face": list(last)}})
        tl.append({"leave": {"via": [list(last)], "speed": 0.8}})

    def _free_wait_spot(
        self,
        stop: tuple[float, float],
        t0: float,
        t1: float,
        rel: list[tuple[float, float]],
    ) -> tuple[float, float]:
        """The spot nearest ``stop`` (m) whose party (people at ``rel``, m from the spot)
        keeps :data:`WAIT_SPACING_M` from everyone waiting during [t0, t1] s (rings of
        spots around it; the leader's spot on the floor and clear of props); the party's
        places are reserved for [t0, t1]. No randomness: the seed's stream is untouched."""
        busy = [(x, y) for x, y, a, b in self.wait_spots if a < t1 and b > t0]
        cands = [stop]
        for r in range(1, WAIT_RINGS + 1):
            for j in range(WAIT_ANGLES):
                ang = 2 * math.pi * j / WAIT_ANGLES
                rr = r * WAIT_SPACING_M
                cands.append((stop[0] + rr * math.cos(ang), stop[1] + rr * math.sin(ang)))
        f, m = self.floor, 0.25
        best = stop
        for c in cands:
            on = f.x_min + m <= c[0] <= f.x_max - m and f.y_min + m <= c[1] <= f.y_max - m
            if not (on and self.free(c, 0.3)):
                continue
            party = [(c[0] + dx, c[1] + dy) for dx, dy in rel]
            if all(math.dist(p, q) >= WAIT_SPACING_M for p in party for q in busy):
                best = c
                break
        for dx, dy in rel:
            self.wait_spots.append((best[0] + dx, best[1] + dy, t0, t1))
        return best

    def _member_timeline(
        self,
        t: float,
        path: list[tuple[float, float]],
        h0: float,
        k: int,
        leader: int,
        mid: int,
        members: list[int],
        talk: tuple[float, float, tuple[float, float]] | None,
    ) -> list[dict[str, Any]]:
        """Timeline of group member ``mid`` (the ``k``-th): enters beside the leader at
        ``t`` (heading ``h0`` deg) and walks with it; with ``talk`` = ``(start s, end s,
        point m)`` it joins the leader's talk on the way."""
        p0 = path[0]
        off = self.side_offset(path, k)
        h = math.radians(h0)
        pm = self.clip(
            (
                p0[0] + off[0] * math.cos(h) - off[1] * math.sin(h),
                p0[1] + off[0] * math.sin(h) + off[1] * math.cos(h),
            )
        )
        mtl: list[dict[str, Any]] = [{"enter": {"point": list(pm), "at": t, "heading_deg": h0}}]
        if talk is not None:
            t_talk0, t_talk1, talk_q = talk
            others = [leader, *[m for m in members if m != mid]]
            mtl += [
                {
                    "walk_with": {
                        "actor": leader,
                        "offset": list(off),
                        "duration": t_talk0 - t,
                    }
                },
                {"talk": {"partners": others, "until": t_talk1, "face": list(talk_q)}},
                {"walk_with": {"actor": leader, "offset": list(off)}},
            ]
        else:
            mtl.append({"walk_with": {"actor": leader, "offset": list(off)}})
        return mtl

    def poisson_routes(self, g: PoissonRoutes) -> None:
        t_end = min(g.t_end if g.t_end is not None else math.inf, self.duration)
        arrivals: list[tuple[float, int, Route]] = []
        for ri, route in enumerate(g.routes):
            if route.rate_per_min <= 0:
                continue
            mean = 60.0 / route.rate_per_min
            t = g.t_start + float(self.rng.exponential(mean))
            while t < t_end:
                arrivals.append((t, ri, route))
                t += float(self.rng.exponential(mean))
        arrivals.sort(key=lambda a: (a[0], a[1]))
        for t, _ri, route in arrivals:
            u = float(self.rng.uniform())
            if u < g.group_prob:
                size = int(self.rng.integers(g.group_size[0], max(g.group_size) + 1))
                talk = None
                if float(self.rng.uniform()) < g.talk_prob and route.wait_s is None:
                    talk = float(self.rng.uniform(*sorted(g.talk_s)))
                self.party(t, route, size, g.speed, g.lateral_m, "passerby", talk_s=talk)
            elif u < g.group_prob + g.follow_prob and route.wait_s is None:
                fm = float(self.rng.uniform(*sorted(g.follow_m)))
                self.party(t, route, 2, g.speed, g.lateral_m, "passerby", follow_m=fm)
            else:
                self.party(t, route, 1, g.speed, g.lateral_m, "passerby")

    def movers(self, g: Movers) -> None:
        """Cyclists and people pushing trolleys/pushchairs (:mod:`scenarios.movers`)."""
        expand_movers(self, g)

    def burst(self, g: Burst) -> None:
        if g.at >= self.duration:
            return
        weights = np.array([r.rate_per_min for r in g.routes], dtype=float)
        if weights.sum() <= 0:
            weights = np.ones(len(g.routes))
        weights /= weights.sum()
        sizes = []
        left = g.count
        while left > 0:
            n = 1
            if float(self.rng.uniform()) < g.group_prob:
                n = int(self.rng.integers(g.group_size[0], max(g.group_size) + 1))
            n = min(n, left)
            sizes.append(n)
            left -= n
        times = np.sort(self.rng.uniform(g.at, g.at + g.duration, len(sizes)))
        ids: list[int] = []
        for t, n in zip(times, sizes, strict=True):
            route = g.routes[int(self.rng.choice(len(g.routes), p=weights))]
            if t >= self.duration:
                continue
            ids += self.party(float(t), route, n, g.speed, g.lateral_m, "burst")
        self.out.anomalies.append(
            {
                "label": g.label,
                "t_start": float(g.at),
                "t_end": float(g.at + g.duration),
                "count": g.count,
                "generated": len(ids),
                "truncated": g.at + g.duration > self.duration,
                "ids": ids,
            }
        )

    # -- the lab ----------------------------------------------------------------------------

    def desk_workers(self, g: DeskWorkers) -> None:
        aisle = [(float(p[0]), float(p[1])) for p in g.aisle]
        for w in range(g.count):
            seat = g.seats[w % len(g.seats)]
            sp = (float(seat.point[0]), float(seat.point[1]))
            look = self.appearance()
            v = self.speed(g.speed)
            aid = self.new_id()  # one person for every visit
            tl: list[dict[str, Any]] = []
            t = g.t_start + float(self.rng.exponential(g.first_arrival_s))
            while t < self.duration:
                door_in = g.doors[int(self.rng.integers(len(g.doors)))]
                door_out = g.doors[int(self.rng.integers(len(g.doors)))]
                a = (float(door_in[0]), float(door_in[1]))
                b = (float(door_out[0]), float(door_out[1]))
                way_in = _ring_path(aisle, a, sp)
                t_sit = t + _path_length([a, *way_in]) / v
                stay = max(g.min_stay_s, float(self.rng.exponential(g.stay_s)))
                t_up = t_sit + stay
                way_out = _ring_path(aisle, sp, b)
                tl += [
                    {"enter": {"point": list(a), "at": t}},
                    {"walk": {"to": [list(p) for p in way_in], "speed": v}},
                    {
                        "sit": {
                            "until": t_up,
                            "face": list(seat.face),
                            "fidget_m": g.fidget_m,
                        }
                    },
                    {"leave": {"via": [list(p) for p in way_out], "speed": v}},
                ]
                t_exit = t_up + _path_length([sp, *way_out]) / v
                t = t_exit + max(30.0, float(self.rng.exponential(g.away_s)))
            if tl:
                self.add(aid, f"desk_worker_{w + 1}", tl, **look)

    def concourse(self, g: Concourse) -> None:
        """Station passengers (:mod:`scenarios.concourse`)."""
        from scenarios.concourse import ConcourseGen

        ConcourseGen(self, g).expand()

    def seat_points(self) -> list[tuple[float, float]]:
        """Every seat of the population's desk workers and spectators (world m)."""
        out = []
        for g in self.spec.population:
            if isinstance(g, DeskWorkers):
                out += [(float(s.point[0]), float(s.point[1])) for s in g.seats]
            if isinstance(g, Pingpong) and g.spectator_seat is not None:
                sp = g.spectator_seat.point
                out.append((float(sp[0]), float(sp[1])))
        return out

    def table_box(self, centre: tuple[float, float]) -> tuple[float, float, float, float, float]:
        """``(cx, cy, half_x, half_y, yaw rad)`` of the ``pingpong_table`` prop nearest
        ``centre`` (a zero box there if the environment has none)."""
        tables = [q for q in self.spec.environment.props if q.kind == "pingpong_table"]
        if not tables:
            return (centre[0], centre[1], 0.0, 0.0, 0.0)
        q = min(tables, key=lambda q: math.dist(q.center, centre))
        return (
            float(q.center[0]),
            float(q.center[1]),
            q.size[0] / 2,
            q.size[1] / 2,
            math.radians(q.yaw_deg),
        )

    def pingpong(self, g: Pingpong) -> None:
        aisle = [(float(p[0]), float(p[1])) for p in g.aisle]
        table = (float(g.table[0]), float(g.table[1]))
        box = self.table_box(table)
        homes = [((a[0] + a[2]) / 2, (a[1] + a[3]) / 2) for a in g.areas]
        players = [self.new_id(), self.new_id()]
        seats = self.seat_points()
        v = g.walk_speed
        tls: list[list[dict[str, Any]]] = []
        t_ready = []
        for k in range(2):
            door = g.doors[k % len(g.doors)]
            a = (float(door[0]), float(door[1]))
            way = _ring_path(aisle, a, homes[k])
            t0 = g.t_start + 4.0 * k
            tls.append(
                [
                    {"enter": {"point": list(a), "at": t0}},
                    {"walk": {"to": [list(p) for p in way], "speed": v}},
                ]
            )
            t_ready.append(t0 + _path_length([a, *way]) / v)
        t = max(t_ready) + g.serve_s
        for k in range(2):
            tls[k].append({"wait": {"until": t, "face": list(table)}})
        self._pingpong_games(g, tls, t, players, table, box, homes, seats)
        for k in range(2):
            self.add(players[k], f"pingpong_player_{k + 1}", tls[k], **self.appearance())
        if g.spectator_seat is not None:
            self._pingpong_spectator(g, aisle)

    def _pingpong_games(
        self,
        g: Pingpong,
        tls: list[list[dict[str, Any]]],
        t: float,
        players: list[int],
        table: tuple[float, float],
        box: tuple[float, float, float, float, float],
        homes: list[tuple[float, float]],
        seats: list[tuple[float, float]],
    ) -> None:
        """Append to the two players' timelines ``tls`` the rallies from ``t`` (s) to the
        end: games of random length, rests and end changes between games, ball fetches."""
        end = [0, 1]  # the end of the table each player is at
        lo, hi = sorted(g.rallies_per_game)
        left = int(self.rng.integers(lo, hi + 1))
        while t < self.duration:
            t_end = min(t + float(self.rng.uniform(*sorted(g.rally_s))), self.duration)
            for k in range(2):
                e = end[k]
                tls[k].append(
                    {
                        "play_pingpong": {
                            "area": list(g.areas[e]),
                            "face": list(table),
                            "home": list(homes[e]),
                            "partner": players[1 - k],
                            "until": t_end,
                            "step_m": list(g.play_step_m),
                            "speed": list(g.play_speed),
                            "pause_s": g.play_pause_s,
                        }
                    }
                )
            if t_end >= self.duration:
                break
            t = t_end
            left -= 1
            if left == 0 and g.rest_spots is not None:
                t, end = self._pingpong_rest(g, tls, t, end, table, box, homes)
                left = int(self.rng.integers(lo, hi + 1))
            elif left > 0 and float(self.rng.uniform()) < g.fetch_prob:
                t = self._pingpong_fetch(g, tls, t, end, box, homes, seats)
            elif left == 0:
                left = int(self.rng.integers(lo, hi + 1))
            t_next = t + g.serve_s
            for k in range(2):
                tls[k].append({"wait": {"until": t_next, "face": list(table)}})
            t = t_next

    def _pingpong_rest(
        self,
        g: Pingpong,
        tls: list[list[dict[str, Any]]],
        t: float,
        end: list[int],
        table: tuple[float, float],
        box: tuple[float, float, float, float, float],
        homes: list[tuple[float, float]],
    ) -> tuple[float, list[int]]:
        """End of a game at ``t`` (s): both players rest beside the table, then (usually)
        change ends. Returns ``(time back at the table s, new ends)``."""
        assert g.rest_spots is not None
        new_end = [1 - e for e in end] if g.swap_ends else list(end)
        outs, backs = [], []
        for k in range(2):
            spot = (float(g.rest_spots[end[k]][0]), float(g.rest_spots[end[k]][1]))
            outs.append(_route(homes[end[k]], spot, box, g.clearance_m))
            backs.append(_route(spot, homes[new_end[k]], box, g.clearance_m))
        v = g.walk_speed
        t_stand = t + max(_path_length(w) for w in outs) / v
        t_go = t_stand + float(self.rng.uniform(*sorted(g.rest_s)))
        for k in range(2):
            tls[k].append({"walk": {"to": [list(p) for p in outs[k][1:]], "speed": v}})
            tls[k].append({"stand": {"until": t_go, "face": list(table)}})
            tls[k].append({"walk": {"to": [list(p) for p in backs[k][1:]], "speed": v}})
        t = t_go + max(_path_length(w) for w in backs) / v
        return t, new_end

    def _pingpong_fetch(
        self,
        g: Pingpong,
        tls: list[list[dict[str, Any]]],
        t: float,
        end: list[int],
        box: tuple[float, float, float, float, float],
        homes: list[tuple[float, float]],
        seats: list[tuple[float, float]],
    ) -> float:
        """A random player fetches the ball at ``t`` (s) while the other waits; returns
        the time (s) the fetcher is back."""
        f = int(self.rng.integers(2))
        home = homes[end[f]]
        way = self.ball_way(home, g.fetch_m, box, g.clearance_m, seats,
                            g.seat_clearance_m)  # fmt: skip
        pause = float(self.rng.uniform(*sorted(g.fetch_pause_s)))
        back = t + 2 * _path_length(way) / g.fetch_speed + pause
        tls[f].append(
            {
                "fetch": {
                    "to": list(way[-1]),
                    "via": [list(q) for q in way[1:-1]],
                    "speed": g.fetch_speed,
                    "pause_s": pause,
                }
            }
        )
        tls[1 - f].append({"wait": {"until": back, "face": list(home)}})
        return back

    def _pingpong_spectator(self, g: Pingpong, aisle: list[tuple[float, float]]) -> None:
        """A spectator who enters 30 s after the start and sits on ``g.spectator_seat``."""
        seat = g.spectator_seat
        assert seat is not None
        v = g.walk_speed
        door = g.doors[-1]
        a = (float(door[0]), float(door[1]))
        sp = (float(seat.point[0]), float(seat.point[1]))
        way = _ring_path(aisle, a, sp)
        t0 = g.t_start + 30.0
        if t0 < self.duration:
            t_sit = t0 + _path_length([a, *way]) / v
            tl: list[dict[str, Any]] = [
                {"enter": {"point": list(a), "at": t0}},
                {"walk": {"to": [list(p) for p in way], "speed": v}},
            ]
            if t_sit + 1.0 < self.duration:
                tl.append(
                    {
                        "sit": {
                            "until": self.duration,
                            "face": list(seat.face),
                            "fidget_m": g.fidget_m,
                        }
                    }
                )
            self.add(self.new_id(), "spectator", tl, **self.appearance())

    def ball_way(
        self,
        home: tuple[float, float],
        dist: tuple[float, float],
        box: tuple[float, float, float, float, float],
        clearance: float,
        seats: list[tuple[float, float]],
        seat_clearance: float,
    ) -> list[tuple[float, float]]:
        """Where the ball went and the way there: ``[home, …, spot]``, the spot ``dist``
        m (walking, around the table ``box`` with ``clearance``) from ``home`` in any
        direction, on the floor, clear of solid props and ``seat_clearance`` m from every
        seat; the way keeps 0.25 m from solid props and ``0.6·seat_clearance`` from seats.
        Falls back to shorter distances, then to staying at ``home``."""
        lo, hi = sorted(dist)
        for shrink in (1.0, 0.8, 0.6, 0.4):
            for _ in range(200):
                a = float(self.rng.uniform(-math.pi, math.pi))
                d = shrink * float(self.rng.uniform(lo, hi))
                p = (home[0] + d * math.cos(a), home[1] + d * math.sin(a))
                if not (self.floor.contains(p, 0.4) and self.free(p, 0.35)):
                    continue
                if any(math.dist(p, s) < seat_clearance for s in seats):
                    continue
                way = _route(home, p, box, clearance)
                if _path_length(way) > hi * 1.25:
                    continue
                pts = [
                    (u[0] + f * (w[0] - u[0]), u[1] + f * (w[1] - u[1]))
                    for u, w in itertools.pairwise(way)
                    for f in np.linspace(0.0, 1.0, 8)
                ]
                if any(not self.free(q, 0.25) for q in pts) or any(
                    math.dist(q, s) < 0.6 * seat_clearance for q in pts for s in seats
                ):
                    continue
                return way
        return [home, home]


def expand_population(spec: ScenarioSpec, seed: int, duration: float) -> Expansion:
    """Expand every ``population`` generator of ``spec`` for a session of ``duration`` s.

    Deterministic in (spec, seed, duration). Ids continue after the largest id of the
    spec's own actors and luggage, in generator order.
    """
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(POPULATION_STREAM,)))
    gen = _Gen(spec, rng, float(duration), int(seed))
    for g in spec.population:
        getattr(gen, g.kind)(g)
    return gen.out


def with_population(
    spec: ScenarioSpec, seed: int, duration: float
) -> tuple[ScenarioSpec, Expansion]:
    """``spec`` with the generated actors appended (a copy; the input is unchanged)."""
    if not spec.population:
        return spec, Expansion()
    exp = expand_population(spec, seed, duration)
    return spec.model_copy(update={"actors": [*spec.actors, *exp.actors]}), exp


def check_population(spec: ScenarioSpec) -> None:
    """Semantic checks of the ``population`` block (raise :class:`VigilError`)."""
    floor = spec.environment.floor

    def point(p: tuple[float, float], where: str, props: bool = True) -> None:
        if not floor.contains(p):
            raise VigilError(
                f"point ({p[0]:.2f}, {p[1]:.2f}) is off the floor (x in [{floor.x_min}, "
                f"{floor.x_max}], y in [{floor.y_min}, {floor.y_max}])",
                field=where,
            )
        if props:
            for k, prop in enumerate(spec.environment.props):
                if prop.solid and prop.elevation == 0 and _inside_prop(p, prop):
                    raise VigilError(
                        f"point ({p[0]:.2f}, {p[1]:.2f}) is inside environment.props[{k}] "
                        f"({prop.kind})",
                        field=where,
                    )

    for i, g in enumerate(spec.population):
        w = f"population[{i}]"
        if isinstance(g, PoissonRoutes | Burst):
            for j, r in enumerate(g.routes):
                for k, p in enumerate(r.path):
                    point(p, f"{w}.routes[{j}].path[{k}]")
        if isinstance(g, PoissonRoutes) and g.t_end is not None and g.t_end <= g.t_start:
            raise VigilError("must be greater than t_start", field=f"{w}.t_end")
        if isinstance(g, DeskWorkers | Pingpong):
            for k, p in enumerate(g.doors):
                point(p, f"{w}.doors[{k}]")
            for k, p in enumerate(g.aisle):
                point(p, f"{w}.aisle[{k}]")
        if isinstance(g, DeskWorkers):
            if g.count > len(g.seats):
                raise VigilError(
                    f"{g.count} workers but only {len(g.seats)} seats", field=f"{w}.count"
                )
            for k, s in enumerate(g.seats):
                point(s.point, f"{w}.seats[{k}].point")
        if isinstance(g, Concourse) and g.cameras is not None:
            names = {c.name for c in spec.sensors.cameras}
            for k, name in enumerate(g.cameras):
                if name not in names:
                    raise VigilError(
                        f"no camera named {name!r} (cameras: {', '.join(sorted(names)) or 'none'})",
                        field=f"{w}.cameras[{k}]",
                    )
        if isinstance(g, Pingpong):
            for k, a in enumerate(g.areas):
                if a[2] <= a[0] or a[3] <= a[1]:
                    raise VigilError(
                        "area must be (x_min, y_min, x_max, y_max) with max > min",
                        field=f"{w}.areas[{k}]",
                    )
                point((a[0], a[1]), f"{w}.areas[{k}]")
                point((a[2], a[3]), f"{w}.areas[{k}]")
            if g.spectator_seat is not None:
                point(g.spectator_seat.point, f"{w}.spectator_seat.point")
