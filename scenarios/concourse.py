"""Concourse passengers: the ``concourse`` population generator (PETS 2006 density).

PETS 2006 is a busy station: 18–45 people per sequence pass, wait, sit and walk in
groups around the left luggage. This generator expands a
:class:`~scenarios.models.Concourse` block, deterministically from the seed and the
spec, into ordinary actors (``enter``/``walk``/``wait``/``stand``/``sit``/
``walk_with``/``leave`` steps, ``jitter: false``), one *party* at a time, each of one
kind (see the model): ``cross``, ``luggage_area``, ``between``, ``wait``, ``loiter``,
``sit``.

It keeps the script's events intact:

* it compiles the scripted actors exactly as the simulation of the same seed does
  (:func:`scripted_tracks`), so it knows where every bag is set down and where every
  scripted person is at every moment;
* every generated path keeps ``bag_clearance_m`` (default 1.5 m) from every set-down
  point — more than the 1-m second-party attendance radius of the PETS rules
  (:mod:`contracts.pets_rules`), so no generated person attends a bag, picks it up or
  stands on it; groups keep another 0.8 m for the companions beside the leader;
* stationary people (waiting, loitering, sitting) keep ``scripted_clearance_m`` from
  every scripted actor present while they stand, and 0.8 m from each other; walking
  ones give way to everyone through the social force, which steers only generated
  people (``crowd.steer: generated``), so the scripted paths stay exactly as scripted.

"Between a camera and a bag" (:func:`hides`) is closed-form: the sight line from the
camera centre to the bag's centre passes through the person, a vertical cylinder of
radius ``PERSON_RADIUS_M`` from the floor to ``PERSON_HEIGHT_M``. A camera at height
``z_c`` and horizontal distance ``L`` from a bag whose centre is at ``z_b`` has its
sight line at head height ``h`` at ``L (h − z_b) / (z_c − z_b)`` m from the bag
(:func:`between_reach`): ``between`` crossers pass across the line nearer than that.

World frame, metres, seconds.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from contracts.camera import PinholeCamera
from contracts.event_rules import TOGETHER_M, in_view
from scenarios.behaviours import CompiledScenario, _inside_prop, compile_scenario
from scenarios.detour import _hits_box, _route
from scenarios.models import Concourse, ScenarioSpec


class PopulationHost(Protocol):
    """What a generator block needs of the population expander
    (:class:`scenarios.population._Gen`): the spec, the seed and session length (s), the
    population's random stream, new actor ids and a way to add an actor."""

    spec: ScenarioSpec
    seed: int
    duration: float
    rng: np.random.Generator

    def new_id(self) -> int: ...

    def add(self, aid: int, role: str, timeline: list[dict[str, Any]], **kw: Any) -> None: ...


#: spawn key of a concourse block's own stream when it has a fixed ``seed``
CONCOURSE_STREAM = 0x636F6E
#: the person a sight line must pass through to be hidden (m)
PERSON_HEIGHT_M = 1.6
PERSON_RADIUS_M = 0.25
#: height of a bag's centre above the floor (m; a suitcase is about 0.6 m tall)
BAG_CENTRE_Z_M = 0.3
#: farthest a luggage-area crosser passes from the bag (m; the PETS "involved" radius)
LUGGAGE_AREA_M = 3.0
#: clearance of walking paths from solid props (m)
PROP_CLEARANCE_M = 0.35
#: distance between two generated stationary people (m): farther than the 1.5 m at which
#: the scene rules take two people as together (a meeting), so strangers waiting or
#: sitting near each other raise no truth meeting
STAY_SPACING_M = TOGETHER_M + 0.1
#: a walker passes a stationary generated person at least this far (m)
PASS_M = 0.6
#: two walkers within 1.8 m of each other this long (s) walk side by side
ALONGSIDE_S = 2.0
#: extra distance a group's leader keeps for the companions beside it (m)
GROUP_SPAN_M = 0.8
#: companions' offsets (m, leader frame: x forward, y left)
COMPANION_OFFSETS = ((0.0, 0.55), (0.0, -0.55), (-0.7, 0.3))
#: entry and exit points lie this far inside the floor edge (m)
EDGE_IN_M = 0.5
#: cell of the in-view lookup grid (m)
VIEW_CELL_M = 0.2
#: sampling step of the scripted tracks (s)
SCRIPT_DT_S = 0.2
#: a seat's root point lies this far in front of a bench's long edge (m)
SEAT_OUT_M = 0.2


def scripted_tracks(spec: ScenarioSpec, seed: int) -> CompiledScenario:
    """The spec's own actors compiled exactly as :class:`sim.simulate.Simulation` of
    ``seed`` compiles them: its motion stream is the first child of
    ``SeedSequence(seed)`` and jitter applies for every seed but the canonical one. The
    generated actors come after the scripted ones in compile order and draw nothing from
    that stream (no ``wander``, no fidgeting), so the scripted tracks are the same
    with the population added (``tests/scenarios/test_concourse.py``)."""
    motion = np.random.SeedSequence(int(seed)).spawn(1)[0]
    scripted = spec.model_copy(update={"population": []})
    return compile_scenario(scripted, np.random.default_rng(motion), seed != spec.canonical_seed)


def hides(
    camera_xyz: ArrayLike,
    target_xyz: ArrayLike,
    person_xy: ArrayLike,
    height: float = PERSON_HEIGHT_M,
    radius: float = PERSON_RADIUS_M,
) -> NDArray[np.bool_]:
    """(N,) bool: the segment from ``camera_xyz`` (3,) to ``target_xyz`` (3,) passes
    through the vertical cylinder of ``radius`` m from the floor to ``height`` m at each
    of the ``person_xy`` (N, 2) ground points (NaN: absent, False) — the person stands
    between the camera and the target and hides it."""
    c = np.asarray(camera_xyz, float)
    g = np.asarray(target_xyz, float)
    p = np.asarray(person_xy, float).reshape(-1, 2)
    d = g[:2] - c[:2]
    a = float(d @ d)
    out = np.zeros(len(p), bool)
    if a < 1e-12:
        return out
    w = p - c[:2]
    # |c + u d − p|² ≤ r²  ⇔  a u² − 2 b u + (|w|² − r²) ≤ 0
    b = w @ d
    disc = b * b - a * ((w * w).sum(axis=1) - radius * radius)
    ok = np.isfinite(disc) & (disc >= 0)
    root = np.sqrt(np.where(ok, disc, 0.0))
    u0 = np.clip((b - root) / a, 0.0, 1.0)
    u1 = np.clip((b + root) / a, 0.0, 1.0)
    ok &= u1 > u0
    z0 = c[2] + u0 * (g[2] - c[2])
    z1 = c[2] + u1 * (g[2] - c[2])
    out[ok] = (np.minimum(z0, z1)[ok] <= height) & (np.maximum(z0, z1)[ok] >= 0.0)
    return out


def between_reach(
    camera_xyz: ArrayLike, bag_xy: ArrayLike, height: float = PERSON_HEIGHT_M
) -> float:
    """Horizontal distance (m) from the bag within which a person of ``height`` standing
    on the camera–bag ground line hides the bag's centre (the sight line is below the
    head there): ``L (h − z_b) / (z_c − z_b)``; the whole line if the camera is lower."""
    c = np.asarray(camera_xyz, float)
    b = np.asarray(bag_xy, float)
    ell = float(math.hypot(c[0] - b[0], c[1] - b[1]))
    if c[2] <= height:
        return ell
    return ell * (height - BAG_CENTRE_Z_M) / (c[2] - BAG_CENTRE_Z_M)


def _seg_dist(a: tuple[float, float], b: tuple[float, float], p: tuple[float, float]) -> float:
    """Distance (m) from point ``p`` to the segment ``a``–``b``."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    ll = dx * dx + dy * dy
    u = 0.0 if ll == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / ll))
    return math.hypot(a[0] + u * dx - p[0], a[1] + u * dy - p[1])


def _xy(p: tuple[float, float]) -> list[float]:
    """A point as a timeline writes it: plain floats, millimetres."""
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


def _length(path: list[tuple[float, float]]) -> float:
    return float(sum(math.dist(a, b) for a, b in itertools.pairwise(path)))


def _cut(path: list[tuple[float, float]], s: float) -> list[tuple[float, float]]:
    """The rest of ``path`` after arc length ``s`` m (its first point where ``s`` is)."""
    acc = 0.0
    for i in range(1, len(path)):
        a, b = path[i - 1], path[i]
        seg = math.dist(a, b)
        if seg > 0 and acc + seg > s:
            f = (s - acc) / seg
            return [(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])), *path[i:]]
        acc += seg
    return [path[-1], path[-1]]


@dataclass(frozen=True)
class _Bag:
    xy: tuple[float, float]
    t_down: float
    t_up: float


class ConcourseGen:
    """Expands one :class:`Concourse` block into the population's actors (``gen``)."""

    def __init__(self, gen: PopulationHost, g: Concourse):
        self.gen = gen
        self.g = g
        self.spec = gen.spec
        self.floor = gen.spec.environment.floor
        if g.seed is None:
            self.rng = gen.rng
        else:
            ss = np.random.SeedSequence(int(g.seed), spawn_key=(CONCOURSE_STREAM,))
            self.rng = np.random.default_rng(ss)
        self.boxes = [
            (q.center[0], q.center[1], q.size[0] / 2, q.size[1] / 2, math.radians(q.yaw_deg))
            for q in self.spec.environment.props
            if q.solid and q.elevation == 0
        ]
        cams = self.spec.sensors.cameras
        # default: the spec's first camera (the concourse's cam3, the paper's), so that
        # adding cameras to a spec does not change its population
        names = g.cameras if g.cameras is not None else [c.name for c in cams[:1]]
        self.cams = [c for c in cams if c.name in names]
        self.models = [PinholeCamera.from_spec(c) for c in self.cams]
        compiled = scripted_tracks(self.spec, gen.seed)
        self.bags = self._bags(compiled)
        self.grid = np.arange(0.0, self.spec.duration + SCRIPT_DT_S, SCRIPT_DT_S)
        tracks = list(compiled.tracks.values())
        self.script_xy = np.full((len(tracks), len(self.grid), 2), np.nan)
        for i, tr in enumerate(tracks):
            here = tr.present(self.grid)
            self.script_xy[i, here] = tr.position(self.grid[here])
        f = self.floor
        #: margin (m) of random floor points from the walls (less on a narrow floor)
        self.inner = min(1.0, 0.25 * min(f.x_max - f.x_min, f.y_max - f.y_min))
        self.seats = self._seats()
        # which floor cells (VIEW_CELL_M) some camera sees, looked up instead of projecting
        nx = max(1, math.ceil((f.x_max - f.x_min) / VIEW_CELL_M))
        ny = max(1, math.ceil((f.y_max - f.y_min) / VIEW_CELL_M))
        gx, gy = np.meshgrid(
            f.x_min + (np.arange(nx) + 0.5) * VIEW_CELL_M,
            f.y_min + (np.arange(ny) + 0.5) * VIEW_CELL_M,
            indexing="ij",
        )
        cells = np.stack([gx.ravel(), gy.ravel()], 1)
        seen = np.zeros(len(cells), bool)
        for cam in self.models:
            seen |= in_view(cam, cells)
        self.view_grid = seen.reshape(nx, ny)
        #: planned stationary people: spot (m), from, to (s), party half-width (m)
        self.stays: list[tuple[tuple[float, float], float, float, float]] = []
        #: planned walks: grid indices (n,), positions (n, 2) m, party half-width (m)
        self.walks: list[tuple[np.ndarray, np.ndarray, float]] = []

    # -- the scene ----------------------------------------------------------------------

    @staticmethod
    def _bags(compiled: CompiledScenario) -> list[_Bag]:
        out = []
        for e in compiled.luggage_events:
            if e.kind != "set_down":
                continue
            ups = [
                u.t
                for u in compiled.luggage_events
                if u.kind == "pick_up" and u.luggage_id == e.luggage_id and u.t > e.t
            ]
            out.append(_Bag(e.xy, e.t, min(ups, default=math.inf)))
        return out

    def _seats(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """(seat point, approach point) of every place on every bench: one at each end of
        each side, 0.8 m from the middle (so two people sit :data:`STAY_SPACING_M` apart)."""
        out = []
        for q in self.spec.environment.props:
            if q.kind != "bench":
                continue
            a = math.radians(q.yaw_deg)
            ex, ey = math.cos(a), math.sin(a)  # along the bench
            nx, ny = -ey, ex  # across it
            for side in (1.0, -1.0):
                out_m = q.size[1] / 2 + SEAT_OUT_M
                for k in (-1, 1):
                    along = k * min(0.8, q.size[0] / 2 - 0.1)
                    p = (
                        q.center[0] + along * ex + side * out_m * nx,
                        q.center[1] + along * ey + side * out_m * ny,
                    )
                    ap = (p[0] + side * 0.6 * nx, p[1] + side * 0.6 * ny)
                    if self.on_floor(p) and self.on_floor(ap) and self.free(ap, 0.3):
                        out.append((p, ap))
        return out

    def on_floor(self, p: tuple[float, float], margin: float = EDGE_IN_M) -> bool:
        return self.floor.contains(p, margin)

    def free(self, p: tuple[float, float], margin: float) -> bool:
        return not any(
            q.solid and q.elevation == 0 and _inside_prop(p, q, margin)
            for q in self.spec.environment.props
        )

    def clear_of_bags(self, path: list[tuple[float, float]], margin: float) -> bool:
        return all(
            _seg_dist(a, b, bag.xy) >= margin
            for bag in self.bags
            for a, b in itertools.pairwise(path)
        )

    def clear_of_script(
        self,
        p: tuple[float, float],
        t0: float,
        t1: float,
        margin: float,
        spacing: float = STAY_SPACING_M,
    ) -> bool:
        """No scripted actor within ``margin`` m of ``p`` from ``t0 − 1`` to ``t1 + 1`` s,
        and no other generated stationary person within ``spacing`` m then."""
        for q, s0, s1, w in self.stays:
            if s0 < t1 + 1.0 and t0 - 1.0 < s1 and math.dist(p, q) < spacing + w:
                return False
        if not len(self.script_xy):
            return True
        k0, k1 = np.searchsorted(self.grid, [t0 - 1.0, t1 + 1.0])
        seg = self.script_xy[:, k0 : k1 + 1]
        d = np.hypot(seg[..., 0] - p[0], seg[..., 1] - p[1])
        return not bool((d < margin).any())

    def samples(
        self, path: list[tuple[float, float]], t: float, v: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Where a walker of ``path`` (from ``t`` s at ``v`` m/s) is at the grid times:
        grid indices (n,) and positions (n, 2) m."""
        seg = [math.dist(a, b) for a, b in itertools.pairwise(path)]
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        k0, k1 = np.searchsorted(self.grid, [max(t, 0.0), t + cum[-1] / v])
        ks = np.arange(k0, k1)
        s = (self.grid[ks] - t) * v
        pts = np.asarray(path, float)
        return ks, np.stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])], 1)

    def walk_ok(self, ks: np.ndarray, xy: np.ndarray, size: int) -> bool:
        """A planned walk (grid indices ``ks``, positions ``xy`` m) passes no stationary
        generated person nearer than :data:`PASS_M` (they would be pinned against each
        other by the social force) and walks beside no scripted or planned walker for
        :data:`ALONGSIDE_S` (the scene rules would call that a meeting; a stranger
        walking with the owner is no part of the script)."""
        if not len(ks):
            return True
        t = self.grid[ks]
        room = PASS_M + (GROUP_SPAN_M if size > 1 else 0.0)
        for q, s0, s1, w in self.stays:
            m = (t >= s0 - 1.0) & (t <= s1 + 1.0)
            if m.any() and np.hypot(*(xy[m] - q).T).min() < room + w:
                return False
        near = TOGETHER_M + 0.3
        steps = ALONGSIDE_S / SCRIPT_DT_S
        if len(self.script_xy):
            seg = self.script_xy[:, ks]
            d = np.hypot(seg[..., 0] - xy[:, 0], seg[..., 1] - xy[:, 1])
            if ((d < near).sum(axis=1) >= steps).any():
                return False
        own = GROUP_SPAN_M if size > 1 else 0.0
        for ks2, xy2, w in self.walks:
            both, i, j = np.intersect1d(ks, ks2, assume_unique=True, return_indices=True)
            if len(both) >= steps:
                d = np.hypot(*(xy[i] - xy2[j]).T)
                if (d < near + own + w).sum() >= steps:
                    return False
        return True

    def clear_of_walks(self, p: tuple[float, float], t0: float, t1: float, room: float) -> bool:
        """No planned walk passes within ``room`` m of ``p`` from ``t0 − 1`` to ``t1 + 1``."""
        for ks, xy, w in self.walks:
            t = self.grid[ks]
            m = (t >= t0 - 1.0) & (t <= t1 + 1.0)
            if m.any() and np.hypot(*(xy[m] - p).T).min() < room + w:
                return False
        return True

    def hits_prop(self, a: tuple[float, float], b: tuple[float, float]) -> int | None:
        """Index of the first solid prop (grown by :data:`PROP_CLEARANCE_M`) that the
        segment ``a``–``b`` enters, or None."""

        for i, box in enumerate(self.boxes):
            reach = math.hypot(box[2], box[3]) + PROP_CLEARANCE_M
            if _seg_dist(a, b, (box[0], box[1])) >= reach:  # clear of its circumcircle
                continue
            if _hits_box(a, b, box, PROP_CLEARANCE_M):
                return i
        return None

    def detour(self, pts: list[tuple[float, float]]) -> list[tuple[float, float]] | None:
        """``pts`` with detours around the solid props (clearance
        :data:`PROP_CLEARANCE_M`), or None when no clear way on the floor is found."""

        path = list(pts)
        for _ in range(6):
            new = [path[0]]
            changed = False
            for a, b in itertools.pairwise(path):
                i = self.hits_prop(a, b)
                if i is None:
                    new.append(b)
                else:
                    new += _route(a, b, self.boxes[i], PROP_CLEARANCE_M)[1:]
                    changed = True
            path = new
            if not changed:
                break
        for a, b in itertools.pairwise(path):
            if self.hits_prop(a, b) is not None:
                return None
        if not all(self.on_floor(p, 0.3) for p in path):
            return None
        return path

    def edge_point(self) -> tuple[float, float]:
        """A random entry or exit point :data:`EDGE_IN_M` inside a floor edge (sides by
        length, up to 1 m from the corners)."""
        f, m = self.floor, self.inner
        w, h = f.x_max - f.x_min, f.y_max - f.y_min
        side = int(self.rng.choice(4, p=np.array([w, w, h, h]) / (2 * w + 2 * h)))
        if side < 2:
            x = float(self.rng.uniform(f.x_min + m, f.x_max - m))
            return (x, f.y_min + EDGE_IN_M if side == 0 else f.y_max - EDGE_IN_M)
        y = float(self.rng.uniform(f.y_min + m, f.y_max - m))
        return (f.x_min + EDGE_IN_M if side == 2 else f.x_max - EDGE_IN_M, y)

    def far_edge_point(self, a: tuple[float, float]) -> tuple[float, float]:
        """An edge point at least half the floor's width from ``a``."""
        f = self.floor
        need = 0.5 * min(f.x_max - f.x_min, f.y_max - f.y_min)
        b = self.edge_point()
        for _ in range(20):
            if math.dist(a, b) >= need:
                break
            b = self.edge_point()
        return b

    def floor_point(self, visible: bool) -> tuple[float, float]:
        """A random floor point (in view of some camera if ``visible``, when one is:
        candidates are drawn 16 at a time, the first one whose :data:`VIEW_CELL_M` cell
        centre is in view is taken)."""
        f, m = self.floor, self.inner
        lo, hi = (f.x_min + m, f.y_min + m), (f.x_max - m, f.y_max - m)
        pts = self.rng.uniform(lo, hi, (16, 2))
        if visible and self.models:
            nx, ny = self.view_grid.shape
            for _ in range(4):
                ix = np.clip(((pts[:, 0] - f.x_min) / VIEW_CELL_M).astype(int), 0, nx - 1)
                iy = np.clip(((pts[:, 1] - f.y_min) / VIEW_CELL_M).astype(int), 0, ny - 1)
                seen = self.view_grid[ix, iy]
                if seen.any():
                    k = int(np.argmax(seen))
                    return (float(pts[k, 0]), float(pts[k, 1]))
                pts = self.rng.uniform(lo, hi, (16, 2))
        return (float(pts[0, 0]), float(pts[0, 1]))

    def edge_of_line(
        self, w: tuple[float, float], n: tuple[float, float]
    ) -> tuple[float, float] | None:
        """Where the line from ``w`` along ``n`` leaves the floor shrunk by
        :data:`EDGE_IN_M`."""
        f = self.floor
        lo = (f.x_min + EDGE_IN_M, f.y_min + EDGE_IN_M)
        hi = (f.x_max - EDGE_IN_M, f.y_max - EDGE_IN_M)
        best = math.inf
        for k in range(2):
            if abs(n[k]) < 1e-9:
                continue
            for bound in (lo[k], hi[k]):
                s = (bound - w[k]) / n[k]
                if s > 0:
                    best = min(best, s)
        if not math.isfinite(best):
            return None
        return (w[0] + best * n[0], w[1] + best * n[1])

    # -- parties ------------------------------------------------------------------------

    def speed(self) -> float:
        m, s = self.g.speed
        return float(np.clip(self.rng.normal(m, s), 0.7, 1.8))

    def expand(self) -> None:
        """Plan parties until ``people`` people are placed; keep those that enter before
        the simulated duration (every draw and every id is taken whatever the duration,
        so a shorter session has a subset of the same people, under the same ids)."""
        g = self.g
        kinds = ("cross", "luggage_area", "between", "wait", "loiter", "sit")
        w = np.array([getattr(g, k) for k in kinds], float)
        if g.people == 0 or w.sum() <= 0:
            return
        w = w / w.sum()
        made = 0
        count = np.zeros(len(kinds))
        while made < g.people:
            # kinds in their shares party by party (stratified: every seed gets about
            # the weights' mix), in a random order
            lag = w * (count.sum() + 1) - count + self.rng.uniform(0.0, 0.6, len(kinds))
            k = int(np.argmax(np.where(w > 0, lag, -np.inf)))
            count[k] += 1
            kind = kinds[k]
            size = 1
            grouped = kind in ("cross", "luggage_area", "between", "wait")
            if grouped and float(self.rng.uniform()) < g.group_prob:
                lo, hi = sorted(g.group_size)
                size = int(self.rng.integers(lo, hi + 1))
            size = min(size, g.people - made)
            at_start = float(self.rng.uniform()) < g.present_at_start
            t = 0.0 if at_start else float(self.rng.uniform(0.0, self.spec.duration))
            placed = getattr(self, f"party_{kind}")(t, size, at_start)
            if not placed:
                placed = self.party_cross(t, size, at_start)
            made += max(placed, 1)

    def _emit(
        self, timeline: list[dict[str, Any]], size: int, heading: float, start: tuple[float, float]
    ) -> int:
        """Add a leader with ``timeline`` and ``size − 1`` companions walking with it;
        returns the number of people added (0 when the party enters after the end)."""
        t_enter = float(timeline[0]["enter"]["at"])
        ids = [self.gen.new_id() for _ in range(size)]  # whether kept or not: the same
        c, s = math.cos(heading), math.sin(heading)
        companions: list[tuple[int, float, float, tuple[float, float]]] = []
        for k in range(size - 1):
            ox, oy = COMPANION_OFFSETS[k % len(COMPANION_OFFSETS)]
            p = (start[0] + ox * c - oy * s, start[1] + ox * s + oy * c)
            if self.on_floor(p, 0.2) and self.free(p, 0.1):
                companions.append((ids[k + 1], ox, oy, p))
        # a party that enters after the end counts as the people it would have had, so
        # that the planning (and every later id) is the same in every session length
        if t_enter >= self.gen.duration:
            return 1 + len(companions)
        leader = ids[0]
        self.gen.add(leader, "passenger", timeline)
        for mid, ox, oy, p in companions:
            tl = [
                {"enter": {"point": _xy(p), "at": t_enter, "heading_deg": math.degrees(heading)}},
                {"walk_with": {"actor": leader, "offset": [ox, oy]}},
            ]
            self.gen.add(mid, "passenger", tl)
        return 1 + len(companions)

    def _walk_through(self, path: list[tuple[float, float]], t: float, v: float, size: int) -> int:
        """A party walking ``path`` at ``v`` m/s, at its first point at ``t`` s (when
        ``t`` < 0 it enters at 0 s where it would be then)."""
        if t < 0:
            path = _cut(path, -t * v)
            t = 0.0
        if _length(path) < 0.5:
            return 0
        ks, xy = self.samples(path, t, v)
        if not self.walk_ok(ks, xy, size):
            return 0
        self.walks.append((ks, xy, GROUP_SPAN_M if size > 1 else 0.0))
        h = math.atan2(path[1][1] - path[0][1], path[1][0] - path[0][0])
        tl: list[dict[str, Any]] = [
            {"enter": {"point": _xy(path[0]), "at": round(t, 3), "heading_deg": math.degrees(h)}},
            {"leave": {"via": [_xy(p) for p in path[1:]], "speed": round(v, 3)}},
        ]
        return self._emit(tl, size, h, path[0])

    def _margin(self, size: int) -> float:
        return self.g.bag_clearance_m + (GROUP_SPAN_M if size > 1 else 0.0)

    def _crossing(
        self, via: list[tuple[float, float]], size: int
    ) -> list[tuple[float, float]] | None:
        pts = [self.edge_point()]
        pts += via
        pts.append(self.far_edge_point(pts[-1] if via else pts[0]))
        path = self.detour(pts)
        if path is None or not self.clear_of_bags(path, self._margin(size)):
            return None
        return path

    def _timed(
        self, path: list[tuple[float, float]], t: float, at_start: bool, v: float, size: int
    ) -> int:
        if at_start:
            t = -float(self.rng.uniform(0.1, 0.8)) * _length(path) / v
        return self._walk_through(path, t, v, size)

    def party_cross(self, t: float, size: int, at_start: bool) -> int:
        for _ in range(30):
            via = [self.floor_point(True)] if float(self.rng.uniform()) < 0.9 else []
            path = self._crossing(via, size)
            if path is not None:
                n = self._timed(path, t, at_start, self.speed(), size)
                if n:
                    return n
        return 0

    def _past_bag(
        self, path: list[tuple[float, float]], w: tuple[float, float], bag: _Bag, v: float
    ) -> float:
        """Start time (s) that brings a walker of ``path`` to ``w`` while ``bag`` is down."""
        t_up = min(bag.t_up, self.spec.duration)
        t_w = float(self.rng.uniform(bag.t_down, max(bag.t_down, t_up)))
        s = min(range(len(path)), key=lambda i: math.dist(path[i], w))
        return t_w - _length(path[: s + 1]) / v

    def party_luggage_area(self, t: float, size: int, at_start: bool) -> int:
        if not self.bags:
            return 0
        r0 = self._margin(size) + 0.2
        for _ in range(30):
            bag = self.bags[int(self.rng.integers(len(self.bags)))]
            r = float(self.rng.uniform(r0, max(r0, LUGGAGE_AREA_M)))
            a = float(self.rng.uniform(-math.pi, math.pi))
            w = (bag.xy[0] + r * math.cos(a), bag.xy[1] + r * math.sin(a))
            if not (self.on_floor(w) and self.free(w, 0.4)):
                continue
            path = self._crossing([w], size)
            if path is None:
                continue
            v = self.speed()
            if not at_start or float(self.rng.uniform()) < 0.5:
                t, at_start = self._past_bag(path, w, bag, v), False
            n = self._timed(path, t, at_start, v, size)
            if n:
                return n
        return 0

    def party_between(self, t: float, size: int, at_start: bool) -> int:
        """One person (a companion beside them would have to keep farther from the bag
        than the sight line allows) crossing a camera's sight line to a bag while it lies
        on the floor."""
        if not self.bags or not self.cams:
            return 0
        size = 1
        for _ in range(30):
            bag = self.bags[int(self.rng.integers(len(self.bags)))]
            cam = self.cams[int(self.rng.integers(len(self.cams)))]
            cxyz = np.asarray(cam.position, float)
            ell = math.hypot(cxyz[0] - bag.xy[0], cxyz[1] - bag.xy[1])
            if ell < 1e-6:
                return 0
            u = ((cxyz[0] - bag.xy[0]) / ell, (cxyz[1] - bag.xy[1]) / ell)
            lo = self._margin(size) + 0.1
            hi = min(between_reach(cxyz, bag.xy) - 0.1, LUGGAGE_AREA_M, ell - 0.5)
            d = float(self.rng.uniform(lo, max(lo, hi)))
            w = (bag.xy[0] + d * u[0], bag.xy[1] + d * u[1])
            sign = 1.0 if float(self.rng.uniform()) < 0.5 else -1.0
            n = (-u[1] * sign, u[0] * sign)
            a = self.edge_of_line(w, (-n[0], -n[1]))
            b = self.edge_of_line(w, n)
            if a is None or b is None or not (self.on_floor(w) and self.free(w, 0.4)):
                continue
            path = self.detour([a, w, b])
            if path is None or not self.clear_of_bags(path, self._margin(size)):
                continue
            v = self.speed()
            n = self._timed(path, self._past_bag(path, w, bag, v), False, v, size)
            if n:
                return n
        return 0

    def _spot(
        self, t0: float, t1: float, size: int, near: tuple[float, float] | None = None
    ) -> tuple[float, float] | None:
        """A standing spot, clear of props, bags, scripted actors and other stayers over
        ``[t0, t1]`` s (within 2.5 m of ``near`` if given)."""
        for _ in range(40):
            if near is None:
                p = self.floor_point(float(self.rng.uniform()) < 0.95)
            else:
                r = float(self.rng.uniform(0.8, 2.5))
                a = float(self.rng.uniform(-math.pi, math.pi))
                p = (near[0] + r * math.cos(a), near[1] + r * math.sin(a))
            room = 0.45 + (0.7 if size > 1 else 0.0)
            if not (self.on_floor(p, self.inner) and self.free(p, room)):
                continue
            if any(math.dist(p, b.xy) < self._margin(size) for b in self.bags):
                continue
            if self._spot_ok(p, t0, t1, size):
                return p
        return None

    def _spot_ok(self, p: tuple[float, float], t0: float, t1: float, size: int) -> bool:
        """The checks of :meth:`_spot` for ``p`` held from ``t0`` to ``t1`` s."""
        group = GROUP_SPAN_M if size > 1 else 0.0
        return self.clear_of_script(
            p, t0, t1, self.g.scripted_clearance_m + group, STAY_SPACING_M + group
        ) and self.clear_of_walks(p, t0, t1, PASS_M + group)

    def _hold_party(
        self, t: float, size: int, at_start: bool, spans: list[float], kind: str
    ) -> int:
        """A party that walks in, holds (``wait`` or ``stand``) at one spot per span of
        ``spans`` s in turn (later spots near the first), and walks out."""
        v = self.speed()
        a = self.edge_point()
        spots: list[tuple[float, float]] = []
        ways: list[list[tuple[float, float]]] = []
        t_now = t
        times: list[tuple[float, float]] = []
        for k, span in enumerate(spans):
            # the time to get there is not known before the spot: take a generous guess
            guess = 0.0 if (at_start and k == 0) else 12.0
            p = self._spot(t_now, t_now + guess + span, size, spots[0] if spots else None)
            if p is None:
                break
            prev = spots[-1] if spots else a
            way = [p] if (at_start and k == 0) else self.detour([prev, p])
            if way is None:
                break
            t_arrive = t_now + (0.0 if (at_start and k == 0) else _length(way) / v)
            if t_arrive > t_now + guess and not self._spot_ok(p, t_arrive, t_arrive + span, size):
                break  # arrives later than guessed: the spot is not free all that time
            spots.append(p)
            ways.append(way)
            times.append((t_arrive, t_arrive + span))
            t_now = t_arrive + span
        if not spots:
            return 0
        b = self.far_edge_point(spots[-1])
        out = self.detour([spots[-1], b])
        if out is None or not self.clear_of_bags(out, self._margin(size)):
            return 0
        if any(not self.clear_of_bags(w, self._margin(size)) for w in ways):
            return 0
        legs = [
            self.samples(way, times[k][0] - _length(way) / v, v)
            for k, way in enumerate(ways)
            if not (at_start and k == 0)
        ]
        legs.append(self.samples(out, times[-1][1], v))
        if not all(self.walk_ok(ks, xy, size) for ks, xy in legs):
            return 0
        width = GROUP_SPAN_M if size > 1 else 0.0
        self.walks += [(ks, xy, width) for ks, xy in legs]
        start = spots[0] if at_start else a
        h0 = (
            math.atan2(ways[0][-1][1] - start[1], ways[0][-1][0] - start[0])
            if not at_start
            else (float(self.rng.uniform(-math.pi, math.pi)))
        )
        tl: list[dict[str, Any]] = [
            {"enter": {"point": _xy(start), "at": round(t, 3), "heading_deg": math.degrees(h0)}}
        ]
        for k, (way, (t_a, t_b)) in enumerate(zip(ways, times, strict=True)):
            if not (at_start and k == 0):
                tl.append({"walk": {"to": [_xy(p) for p in way[1:]], "speed": round(v, 3)}})
            f = float(self.rng.uniform(-math.pi, math.pi))
            face = _xy((spots[k][0] + math.cos(f), spots[k][1] + math.sin(f)))
            tl.append({kind: {"until": round(t_b, 3), "face": face}})
            self.stays.append((spots[k], t_a, t_b, width))
        tl.append({"leave": {"via": [_xy(p) for p in out[1:]], "speed": round(v, 3)}})
        return self._emit(tl, size, h0, start)

    def _hold_tries(
        self, t: float, size: int, at_start: bool, spans: list[float], kind: str
    ) -> int:
        """:meth:`_hold_party`, tried again (other entry, other spots) up to four times."""
        for _ in range(4):
            n = self._hold_party(t, size, at_start, spans, kind)
            if n:
                return n
        return 0

    def party_wait(self, t: float, size: int, at_start: bool) -> int:
        span = float(self.rng.uniform(*sorted(self.g.wait_s)))
        if at_start:
            span *= float(self.rng.uniform(0.3, 1.0))
        return self._hold_tries(t, size, at_start, [span], "wait")

    def party_loiter(self, t: float, size: int, at_start: bool) -> int:
        total = float(self.rng.uniform(*sorted(self.g.loiter_s)))
        n = int(self.rng.integers(2, 5))
        cuts = np.sort(self.rng.uniform(0.0, 1.0, n - 1))
        spans = np.diff(np.concatenate([[0.0], cuts, [1.0]])) * total
        return self._hold_tries(t, 1, at_start, [max(2.0, float(s)) for s in spans], "stand")

    def party_sit(self, t: float, size: int, at_start: bool) -> int:
        if not self.seats:
            return 0
        v = self.speed()
        span = float(self.rng.uniform(*sorted(self.g.sit_s)))
        if at_start:
            span *= float(self.rng.uniform(0.3, 1.0))
        order = self.rng.permutation(len(self.seats))
        a = self.edge_point()
        for i in order.tolist():
            seat, ap = self.seats[i]
            way = None if at_start else self.detour([a, ap])
            if not at_start and way is None:
                continue
            t_sit = t if at_start else t + (_length(way or []) + math.dist(ap, seat)) / v
            t_up = t_sit + span
            if any(math.dist(seat, b.xy) < self._margin(1) for b in self.bags):
                continue
            if not self.clear_of_script(seat, t_sit, t_up, self.g.scripted_clearance_m, 1.55):
                continue
            b = self.far_edge_point(ap)
            out = self.detour([ap, b])
            if out is None or not self.clear_of_bags([seat, *out], self._margin(1)):
                continue
            if way is not None and not self.clear_of_bags([*way, seat], self._margin(1)):
                continue
            if not self.clear_of_walks(seat, t_sit, t_up, PASS_M):
                continue
            legs = [self.samples([seat, *out], t_up, v)]
            if way is not None:
                legs.append(self.samples([*way, seat], t, v))
            if not all(self.walk_ok(ks, xy, 1) for ks, xy in legs):
                continue
            self.walks += [(ks, xy, 0.0) for ks, xy in legs]
            face = _xy(ap)  # away from the bench
            start = seat if at_start else a
            h0 = math.atan2(ap[1] - seat[1], ap[0] - seat[0])
            enter = {"point": _xy(start), "at": round(t, 3), "heading_deg": math.degrees(h0)}
            tl: list[dict[str, Any]] = [{"enter": enter}]
            if way is not None:
                to = [*[_xy(p) for p in way[1:]], _xy(seat)]
                tl.append({"walk": {"to": to, "speed": round(v, 3)}})
            tl.append({"sit": {"until": round(t_up, 3), "face": face}})
            tl.append({"leave": {"via": [_xy(p) for p in out], "speed": round(v, 3)}})
            self.stays.append((seat, t_sit, t_up, 0.0))
            return self._emit(tl, 1, h0, start)
        return 0
