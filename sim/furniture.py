"""Furniture on legs: desks, tables, chairs and a ping-pong table as sets of boxes.

A prop with ``legs: true`` (and every ``pingpong_table``) is not one solid block:
its top is a slab of ``top_m`` whose upper face is at ``size[2]``, standing on
four square legs of side ``leg_m`` inset at the corners. That matters for a
waist-height laser (0.8–1.0 m): it passes over a desk top at 0.75 m and a
ping-pong table at 0.76 m and sees the people at them, a chair's backrest if it
reaches the scan plane, the net posts — not a wall of furniture.

* chair: seat slab at ``size[2]`` (≈0.45 m) on legs, plus a backrest of height
  ``backrest_m`` along the prop's local −x edge (the sitter faces local +x).
* pingpong_table: ITTF table (2.74 × 1.525 × 0.76 m) with a net across the middle:
  two posts 15.25 cm beyond the sides, up to 15.25 cm above the top, and the net's
  top tape (1.5 cm). The mesh of a real net is mostly open and barely returns a
  laser beam, so only the posts and the tape are solid geometry.

Frames: prop frame = the footprint centre on the floor, rotated by ``yaw_deg``.
"""

from __future__ import annotations

import math

from scenarios.spec import Prop
from sim.geometry import StaticBox

NET_HEIGHT_M = 0.1525
NET_TAPE_M = 0.015
NET_POST_M = 0.03


def _box(
    p: Prop, local: tuple[float, float, float], size: tuple[float, float, float], label: str
) -> StaticBox:
    a = math.radians(p.yaw_deg)
    c, s = math.cos(a), math.sin(a)
    x = p.center[0] + c * local[0] - s * local[1]
    y = p.center[1] + s * local[0] + c * local[1]
    return StaticBox(label, (x, y, local[2]), size, a, p.color, True)


def is_legged(p: Prop) -> bool:
    return p.legs or p.kind == "pingpong_table"


def furniture_boxes(p: Prop) -> list[StaticBox]:
    """The boxes of a prop on legs (world frame); see the module docstring."""
    sx, sy, top = p.size
    t, lg = p.top_m, p.leg_m
    out = [_box(p, (0.0, 0.0, top - t / 2), (sx, sy, t), p.kind)]
    leg_h = top - t
    inset_x, inset_y = sx / 2 - lg / 2 - 0.02 * (sx > 0.5), sy / 2 - lg / 2 - 0.02 * (sy > 0.5)
    for ix in (-1, 1):
        for iy in (-1, 1):
            out.append(
                _box(p, (ix * inset_x, iy * inset_y, leg_h / 2), (lg, lg, leg_h), f"{p.kind}_leg")
            )
    if p.kind == "chair" and p.backrest_m > 0:
        out.append(
            _box(
                p,
                (-sx / 2 + 0.015, 0.0, top + p.backrest_m / 2),
                (0.03, sy, p.backrest_m),
                "chair_back",
            )
        )
    if p.kind == "pingpong_table":
        post_y = sy / 2 + NET_HEIGHT_M
        h = top + NET_HEIGHT_M
        for iy in (-1, 1):
            out.append(_box(p, (0.0, iy * post_y, h / 2), (NET_POST_M, NET_POST_M, h), "net_post"))
        out.append(
            _box(
                p,
                (0.0, 0.0, h - NET_TAPE_M / 2),
                (0.01, 2 * post_y, NET_TAPE_M),
                "net",
            )
        )
    return out
