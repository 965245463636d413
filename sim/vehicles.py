"""Geometry of the non-person movers: bicycles (with their riders), trolleys, pushchairs.

Each mover is a list of convex :class:`~sim.mannequin.PartShape` parts (the shapes the
renderer meshes and both laser casters intersect, exactly as a mannequin's) and a
function giving every part's part→world pose (P, 4, 4) at a ground position and heading.

Vehicle frame: origin on the ground at the vehicle's centre, x forward (the heading),
y left, z up; metres. A capsule's joint is its first end, its axis runs along the
part frame's −z (as in :mod:`sim.mannequin`).

Cross-sections at a waist-height laser (0.8–1.0 m):

* bicycle: the rider's hips and thighs over the saddle (about 0.35 m across) and, 0.6 m
  ahead, the stem and handlebar (2–4 cm tubes); wheels (0.68 m) and frame stay below;
* trolley: the basket (0.84 × 0.54 m, 0.50–0.94 m high) in front of its pusher;
* pushchair: seat and hood (about 0.6 × 0.45 m) and the thin handle frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.mannequin import Appearance, PartShape

#: metres travelled per crank revolution (a city-bike gear)
DEVELOPMENT_M = 4.5
#: crank length, m
CRANK_M = 0.17
WHEEL_R = 0.34
METAL = (168, 170, 175)


def _frame_z(z: np.ndarray) -> np.ndarray:
    """A rotation (3, 3) whose third column is the unit vector ``z``."""
    z = z / np.linalg.norm(z)
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(ref, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _at(c: tuple[float, float, float], R: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = c
    if R is not None:
        T[:3, :3] = R
    return T


def _seg(a: np.ndarray | tuple, b: np.ndarray | tuple) -> np.ndarray:
    """Pose (4, 4) of a capsule from ``a`` to ``b`` (vehicle frame)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return _at(tuple(a), _frame_z(a - b))  # type: ignore[arg-type]


def _pitch(deg: float) -> np.ndarray:
    t = math.radians(deg)
    return np.array([[math.cos(t), 0, math.sin(t)], [0, 1, 0], [-math.sin(t), 0, math.cos(t)]])


def _ground(x: float, y: float, heading: float) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, 0], [0, 0, 0, 1.0]])


@dataclass(frozen=True)
class Vehicle:
    """A mover's parts and their rest poses in the vehicle frame.

    Attributes:
        kind: truth class (``bicycle``, ``trolley``, ``pushchair``).
        parts: the convex parts (order fixed: poses follow it).
        local: (P, 4, 4) part→vehicle poses at rest.
        leg_sizes: a bicycle rider's (thigh, shin) lengths, m (its last four parts are
            the legs, posed per crank angle).
    """

    kind: str
    parts: list[PartShape]
    local: np.ndarray
    leg_sizes: tuple[float, float] = (0.0, 0.0)

    def poses(self, x: float, y: float, heading: float, distance: float = 0.0) -> np.ndarray:
        """Part→world poses (P, 4, 4) with the vehicle centre at ``(x, y)`` (world m),
        facing ``heading`` (rad); ``distance`` (m travelled) turns a cyclist's cranks."""
        local = self.local
        if self.kind == "bicycle":
            local = local.copy()
            phi = 2 * math.pi * distance / DEVELOPMENT_M
            thigh, shin = self.leg_sizes
            for side, (i_thigh, i_shin) in enumerate(((-4, -3), (-2, -1))):
                y_leg = 0.11 if side == 0 else -0.11
                ang = phi + side * math.pi
                hip = np.array([-0.25, y_leg, 0.95])
                pedal = np.array(
                    [-0.05 + CRANK_M * math.cos(ang), y_leg, 0.30 + CRANK_M * math.sin(ang)]
                )
                knee = _knee(hip, pedal, thigh, shin)
                local[i_thigh] = _seg(hip, knee)
                local[i_shin] = _seg(knee, pedal)
        return np.einsum("ij,pjk->pik", _ground(x, y, heading), local)


def _knee(hip: np.ndarray, foot: np.ndarray, thigh: float, shin: float) -> np.ndarray:
    """The knee of a two-link leg from ``hip`` to ``foot`` in the x–z plane, bent
    forward (+x); a foot out of reach straightens the leg towards it."""
    d_vec = foot - hip
    d = float(np.linalg.norm(d_vec))
    u = d_vec / d
    d = min(d, thigh + shin - 1e-3)
    a = (thigh**2 - shin**2 + d**2) / (2 * d)
    h = math.sqrt(max(thigh**2 - a**2, 0.0))
    n = np.array([-u[2], 0.0, u[0]])
    if n[0] < 0:
        n = -n
    return hip + a * u + h * n


def bicycle(rider: Appearance, frame_color: tuple[int, int, int]) -> Vehicle:
    """A bicycle (wheelbase 1.04 m, wheels 0.68 m) ridden by a person of ``rider``'s
    size and colours, leaning forward to the bars; the last four parts are the legs."""
    s = rider.height / 1.75
    b = rider.build
    leg_r, arm_r = 0.062 * s * b, 0.04 * s * b
    thigh, shin = 0.245 * rider.height, 0.235 * rider.height
    rear, front = np.array([-0.52, 0, WHEEL_R]), np.array([0.52, 0, WHEEL_R])
    bb = np.array([-0.05, 0, 0.30])
    st, ht, hb = np.array([-0.22, 0, 0.78]), np.array([0.40, 0, 0.80]), np.array([0.45, 0, 0.62])
    bar = np.array([0.36, 0, 1.0])
    tube = 0.018
    P: list[tuple[PartShape, np.ndarray]] = []

    def cap(name: str, a: np.ndarray, c: np.ndarray, r: float, color: tuple[int, int, int]) -> None:
        P.append((PartShape(name, "capsule", (r, float(np.linalg.norm(a - c))), color), _seg(a, c)))

    for name, c in (("rear_wheel", rear), ("front_wheel", front)):
        P.append(
            (PartShape(name, "ellipsoid", (WHEEL_R, 0.02, WHEEL_R), (40, 40, 42)), _at(tuple(c)))
        )
    cap("top_tube", st, ht, tube, frame_color)
    cap("down_tube", bb, hb, tube, frame_color)
    cap("seat_tube", bb, st, tube, frame_color)
    cap("chain_stay", bb, rear, 0.012, frame_color)
    cap("seat_stay", st, rear, 0.012, frame_color)
    cap("fork", hb, front, 0.014, frame_color)
    cap("head_tube", hb, ht, 0.02, frame_color)
    cap("stem", ht, bar, 0.016, METAL)
    cap("handlebar", np.array([0.36, 0.28, 1.0]), np.array([0.36, -0.28, 1.0]), 0.014, METAL)
    P.append((PartShape("saddle", "box", (0.12, 0.07, 0.03), (30, 30, 30)), _at((-0.25, 0, 0.88))))
    # the rider
    P.append(
        (
            PartShape(
                "pelvis", "ellipsoid", (0.12 * s * b, 0.17 * s * b, 0.10 * s), rider.trousers
            ),
            _at((-0.25, 0, 1.0)),
        )
    )
    P.append(
        (
            PartShape("torso", "ellipsoid", (0.13 * s * b, 0.2 * s * b, 0.2 * s), rider.shirt),
            _at((-0.13, 0, 1.28), _pitch(40)),
        )
    )
    P.append(
        (
            PartShape("head", "ellipsoid", (0.095 * s, 0.085 * s, 0.115 * s), rider.skin),
            _at((0.02, 0, 1.55)),
        )
    )
    for side in (1, -1):
        sh = np.array([-0.04, 0.19 * side * s * b, 1.42])
        cap(f"arm_{side}", sh, np.array([0.34, 0.24 * side, 1.0]), arm_r, rider.shirt)
    for side in (1, -1):  # placeholders, posed per distance in Vehicle.poses
        hip = np.array([-0.25, 0.11 * side, 0.95])
        knee = hip + np.array([0.3, 0, -0.3])
        cap(f"thigh_{side}", hip, knee, leg_r, rider.trousers)
        cap(f"shin_{side}", knee, bb, leg_r * 0.85, rider.trousers)
    parts = [p for p, _ in P]
    # the legs' capsule lengths are the rider's thigh and shin
    for i, length in ((-4, thigh), (-3, shin), (-2, thigh), (-1, shin)):
        p = parts[i]
        parts[i] = PartShape(p.name, "capsule", (p.dims[0], length), p.color)
    return Vehicle("bicycle", parts, np.stack([T for _, T in P]), (thigh, shin))


def trolley(color: tuple[int, int, int]) -> Vehicle:
    """A luggage trolley: wire basket 0.84 × 0.54 m at 0.50–0.94 m on a low tray with
    four castors, handle (``color``) at 1.0 m, 0.5 m behind the centre."""
    P: list[tuple[PartShape, np.ndarray]] = [
        (PartShape("basket", "box", (0.42, 0.27, 0.22), METAL), _at((0.0, 0, 0.72))),
        (PartShape("tray", "box", (0.38, 0.22, 0.015), METAL), _at((0.0, 0, 0.2))),
    ]
    for sx in (1, -1):
        for sy in (1, -1):
            a = np.array([0.38 * sx, 0.24 * sy, 0.5])
            P.append(
                (PartShape("upright", "capsule", (0.015, 0.38), METAL), _seg(a, a - [0, 0, 0.38]))
            )
            P.append(
                (
                    PartShape("castor", "sphere", (0.06,), (35, 35, 35)),
                    _at((0.35 * sx, 0.22 * sy, 0.06)),
                )
            )
    for sy in (1, -1):
        a, c = np.array([-0.5, 0.27 * sy, 1.0]), np.array([-0.42, 0.27 * sy, 0.94])
        post = PartShape("handle_post", "capsule", (0.015, float(np.linalg.norm(a - c))), METAL)
        P.append((post, _seg(a, c)))
    a, c = np.array([-0.5, 0.28, 1.0]), np.array([-0.5, -0.28, 1.0])
    P.append((PartShape("handle", "capsule", (0.02, 0.56), color), _seg(a, c)))
    return Vehicle("trolley", [p for p, _ in P], np.stack([T for _, T in P]))


def pushchair(color: tuple[int, int, int]) -> Vehicle:
    """A pushchair: seat (``color``) and hood about 0.6 × 0.45 m at 0.4–1.0 m, a frame of
    thin tubes, four small wheels, handle at 1.0 m, 0.45 m behind the centre."""
    dark = tuple(int(c * 0.6) for c in color)
    P: list[tuple[PartShape, np.ndarray]] = [
        (PartShape("seat", "ellipsoid", (0.28, 0.21, 0.2), color), _at((0.05, 0, 0.6))),
        (PartShape("hood", "ellipsoid", (0.18, 0.23, 0.19), dark), _at((-0.14, 0, 0.8))),  # type: ignore[arg-type]
    ]
    for sy in (1, -1):
        for name, a, c in (
            ("rear_leg", (-0.45, 0.21 * sy, 1.0), (-0.3, 0.22 * sy, 0.12)),
            ("front_leg", (-0.1, 0.2 * sy, 0.55), (0.3, 0.2 * sy, 0.09)),
        ):
            a_, c_ = np.array(a), np.array(c)
            P.append(
                (
                    PartShape(name, "capsule", (0.014, float(np.linalg.norm(a_ - c_))), METAL),
                    _seg(a_, c_),
                )
            )
        for x, r in ((-0.3, 0.12), (0.3, 0.09)):
            P.append(
                (
                    PartShape("wheel", "ellipsoid", (r, 0.02, r), (35, 35, 35)),
                    _at((x, 0.22 * sy, r)),
                )
            )
    a, c = np.array([-0.45, 0.23, 1.0]), np.array([-0.45, -0.23, 1.0])
    P.append((PartShape("handle", "capsule", (0.018, 0.46), (30, 30, 30)), _seg(a, c)))
    return Vehicle("pushchair", [p for p, _ in P], np.stack([T for _, T in P]))


def pushed(kind: str, rng: np.random.Generator) -> Vehicle:
    """A trolley or pushchair of a colour drawn from ``rng``."""
    palette = [(200, 40, 40), (40, 90, 170), (40, 140, 70), (230, 170, 30), (60, 60, 70)]
    color = palette[int(rng.integers(len(palette)))]
    return trolley(color) if kind == "trolley" else pushchair(color)


def frame_color(rng: np.random.Generator) -> tuple[int, int, int]:
    """A bicycle frame colour drawn from ``rng``."""
    palette = [(20, 20, 22), (180, 30, 30), (30, 60, 150), (220, 220, 215), (40, 120, 60)]
    return palette[int(rng.integers(len(palette)))]
