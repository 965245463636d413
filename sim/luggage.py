"""Luggage types of PETS 2006: sizes, masses and how they are carried.

Luggage frame: origin at the centre of the bag, ``x`` depth, ``y`` width (the
longest horizontal side), ``z`` up; metres. When set down, the bag's ``y``
axis lies across the setter's facing direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LuggageType:
    """Size (full extents x, y, z in m), mass (kg), default colour and carry pose."""

    kind: str
    size: tuple[float, float, float]
    mass: float
    color: tuple[int, int, int]
    carry_offset: tuple[float, float, float]  # bag centre in the carrier's frame (x fwd, y left)
    carry_rpy: tuple[float, float, float]  # roll, pitch, yaw of the bag in the carrier's frame


LUGGAGE_TYPES: dict[str, LuggageType] = {
    "rucksack": LuggageType(
        "rucksack", (0.2, 0.32, 0.45), 5.0, (40, 70, 50), (-0.24, 0.0, 1.12), (0.0, 0.0, 0.0)
    ),
    "backpack": LuggageType(
        "backpack", (0.28, 0.38, 0.7), 12.0, (70, 40, 30), (-0.28, 0.0, 1.0), (0.0, 0.0, 0.0)
    ),
    "suitcase": LuggageType(
        "suitcase",
        (0.24, 0.45, 0.62),
        15.0,
        (25, 30, 45),
        (0.0, -0.36, 0.36),
        (0.0, 0.0, math.pi / 2),
    ),
    "briefcase": LuggageType(
        "briefcase",
        (0.1, 0.42, 0.32),
        3.0,
        (60, 35, 20),
        (0.02, -0.3, 0.55),
        (0.0, 0.0, math.pi / 2),
    ),
    "ski_gear_carrier": LuggageType(
        "ski_gear_carrier",
        (0.22, 1.8, 0.2),
        8.0,
        (20, 60, 130),
        (-0.1, -0.22, 1.45),
        (0.0, -0.35, math.pi / 2),
    ),
}


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation (3, 3) = Rz(yaw) @ Ry(pitch) @ Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


#: tilt (rad) of a bag rolled behind on its wheels (``pull``), back from upright
PULL_TILT = 0.6


def carry_placement(
    lt: LuggageType, style: str | None, height: float
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Bag centre (x fwd, y left, z up; m) and roll/pitch/yaw (rad) in the carrier's frame
    for carry ``style`` (the spec's ``Luggage.carry``; None = the kind's own pose):

    * ``hand``: upright, long side along the walk, its top 5 cm under the right hand
      (hand height ≈ 0.47 × body height);
    * ``shoulder``: hanging at the left hip from a shoulder strap (top at 0.6 × height);
    * ``pull``: rolled behind and to the right, its top tilted towards the carrier by
      :data:`PULL_TILT`, the lower rear edge on the floor (the handle is not drawn).
    """
    sx, _, sz = lt.size
    if style is None:
        ox, oy, oz = lt.carry_offset
        s = height / 1.75
        return (ox, oy, oz * s if oz > 0.6 else oz), lt.carry_rpy
    if style == "hand":
        top = 0.47 * height - 0.05
        return (0.0, -0.3 - sx / 2, top - sz / 2), (0.0, 0.0, 0.0)
    if style == "shoulder":
        top = 0.6 * height
        return (0.0, 0.24 + sx / 2, top - sz / 2), (0.0, 0.0, 0.0)
    # pull: pitched forward about y by PULL_TILT (the top, where the handle is, towards
    # the carrier), the lower rear edge on the floor, the top 0.3 m behind the body
    c, s_ = math.cos(PULL_TILT), math.sin(PULL_TILT)
    cx = -0.3 - s_ * sz / 2
    cz = s_ * sx / 2 + c * sz / 2
    return (cx, -0.25, cz), (0.0, PULL_TILT, 0.0)


def carried_pose(
    lt: LuggageType,
    x: float,
    y: float,
    heading: float,
    height: float,
    style: str | None = None,
) -> np.ndarray:
    """Bag→world pose (4, 4) of a bag carried by a person at (x, y) facing ``heading``
    (carry ``style``, see :func:`carry_placement`)."""
    (ox, oy, oz), rpy = carry_placement(lt, style, height)
    R_p = rpy_matrix(0.0, 0.0, heading)
    T = np.eye(4)
    T[:3, :3] = R_p @ rpy_matrix(*rpy)
    T[:3, 3] = np.array([x, y, 0.0]) + R_p @ np.array([ox, oy, oz])
    return T
