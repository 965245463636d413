"""Static geometry of an environment: walls around the floor and the props of the spec."""

from __future__ import annotations

import math

from scenarios.spec import Environment
from sim.geometry import StaticBox

WALL_THICKNESS_M = 0.2
#: Prop kinds tall enough to hide a person from an elevated camera.
OCCLUDING_KINDS = {
    "pillar",
    "kiosk",
    "wall",
    "door",
    "bench",
    "desk",
    "table",
    "chair",
    "box",
    "cabinet",
    "pingpong_table",
}


def static_boxes(env: Environment) -> list[StaticBox]:
    """Walls on the four floor edges plus every prop, as world-frame boxes."""
    f = env.floor
    h, w = env.wall_height, WALL_THICKNESS_M
    cx, cy = (f.x_min + f.x_max) / 2, (f.y_min + f.y_max) / 2
    lx, ly = f.x_max - f.x_min + 2 * w, f.y_max - f.y_min + 2 * w
    col = env.wall_color
    boxes = [
        StaticBox("wall", (cx, f.y_max + w / 2, h / 2), (lx, w, h), 0.0, col, False),
        StaticBox("wall", (cx, f.y_min - w / 2, h / 2), (lx, w, h), 0.0, col, False),
        StaticBox("wall", (f.x_max + w / 2, cy, h / 2), (w, ly, h), 0.0, col, False),
        StaticBox("wall", (f.x_min - w / 2, cy, h / 2), (w, ly, h), 0.0, col, False),
    ]
    from sim.furniture import furniture_boxes, is_legged
    from sim.props import DRESSING_KINDS, dressing_boxes

    for p in env.props:
        if p.kind in DRESSING_KINDS:
            boxes.extend(dressing_boxes(p))
            continue
        if is_legged(p):
            boxes.extend(furniture_boxes(p))
            continue
        z = p.elevation + p.size[2] / 2
        boxes.append(
            StaticBox(
                p.kind,
                (p.center[0], p.center[1], z),
                p.size,
                math.radians(p.yaw_deg),
                p.color,
                p.kind in OCCLUDING_KINDS,
            )
        )
    return boxes
