"""Scene dressing: glass panels, balustrades, hanging signs, bins and ticket machines.

Each dressing prop becomes a few world-frame boxes (:class:`~sim.geometry.StaticBox`) for
the renderer, the physics world and the laser caster alike. Glass panes carry
``material="glass"``: the renderer draws them transparent (tinted, with a faint
reflection) and they hide nothing in the truth (a person behind glass is visible in the
image and in the masks); the physics world still treats them as solid, so nobody walks
through them. Frames (props, boxes, metres, yaw) as in :mod:`sim.furniture`: the prop
frame is the footprint centre on the floor rotated by ``yaw_deg``; local ``x`` is the
thin side of a panel or sign, the facing side of a ticket machine.

Sign lettering is a row of light blocks on both faces, their widths drawn from a
generator seeded by the sign's position (never global state), so a sign looks the same
in every run.
"""

from __future__ import annotations

import math

import numpy as np

from scenarios.spec import Prop
from sim.geometry import StaticBox

#: prop kinds drawn by this module
DRESSING_KINDS = {"glass_panel", "balustrade", "sign", "bin", "ticket_machine"}
#: frame of panes (top and bottom rails), m
FRAME_M = 0.04
#: spacing of a balustrade's posts, m
POST_SPACING_M = 1.5
GLASS_TINT = (196, 222, 226)


def _box(
    p: Prop,
    local: tuple[float, float, float],
    size: tuple[float, float, float],
    label: str,
    color: tuple[int, int, int],
    material: str = "matte",
) -> StaticBox:
    a = math.radians(p.yaw_deg)
    c, s = math.cos(a), math.sin(a)
    x = p.center[0] + c * local[0] - s * local[1]
    y = p.center[1] + s * local[0] + c * local[1]
    return StaticBox(
        label, (x, y, p.elevation + local[2]), size, a, color, material != "glass", material
    )


def _shade(c: tuple[int, ...], f: float) -> tuple[int, int, int]:
    return tuple(int(min(255, max(0, round(v * f)))) for v in c[:3])  # type: ignore[return-value]


def dressing_boxes(p: Prop) -> list[StaticBox]:
    """The boxes of a dressing prop (world frame); see the module docstring."""
    sx, sy, sz = p.size
    col = tuple(int(v) for v in p.color)
    if p.kind == "glass_panel":
        return [
            _box(p, (0, 0, FRAME_M / 2), (sx + 0.02, sy, FRAME_M), "glass_frame", col),
            _box(p, (0, 0, sz / 2), (sx, sy * 0.5, sz - 2 * FRAME_M), "glass", GLASS_TINT, "glass"),
            _box(p, (0, 0, sz - FRAME_M / 2), (sx + 0.02, sy, FRAME_M), "glass_frame", col),
        ]
    if p.kind == "balustrade":
        rail = 0.05
        out = [
            _box(
                p,
                (0, 0, (sz - rail) / 2 + 0.05),
                (sx, sy * 0.4, sz - rail - 0.1),
                "glass",
                GLASS_TINT,
                "glass",
            ),
            _box(p, (0, 0, sz - rail / 2), (sx + 0.04, sy, rail), "handrail", col),
        ]
        n = max(2, math.ceil(sx / POST_SPACING_M) + 1)
        for k in range(n):
            x = -sx / 2 + sx * k / (n - 1)
            out.append(_box(p, (x, 0, (sz - rail) / 2), (0.05, 0.05, sz - rail), "post", col))
        return out
    if p.kind == "sign":
        out = [_box(p, (0, 0, sz / 2), (sx, sy, sz), "sign", col)]
        for dy in (-0.4 * sy, 0.4 * sy):  # hanging rods
            out.append(_box(p, (0, dy, sz + 0.3), (0.02, 0.02, 0.6), "sign_rod", (90, 90, 95)))
        rng = np.random.default_rng([round(abs(p.center[0]) * 100), round(abs(p.center[1]) * 100)])
        y, end, h = -0.42 * sy, 0.42 * sy, 0.4 * sz
        light = (235, 235, 225)
        while y < end:
            w = float(rng.uniform(0.04, 0.09)) * sz / 0.4
            if y + w > end:
                break
            for side in (-1, 1):  # both faces, 3 mm proud
                out.append(
                    _box(
                        p,
                        (side * (sx / 2 + 0.003), y + w / 2, sz / 2 - h / 2),
                        (0.006, w, h),
                        "sign_text",
                        light,
                    )
                )
            y += w + (float(rng.uniform(0.015, 0.03)) if rng.random() > 0.2 else 0.08) * sz / 0.4
        return out
    if p.kind == "bin":
        lid = 0.05
        return [
            _box(p, (0, 0, (sz - lid) / 2), (sx, sy, sz - lid), "bin", col),
            _box(p, (0, 0, sz - lid / 2), (sx + 0.04, sy + 0.04, lid), "bin_lid", _shade(col, 1.5)),
        ]
    if p.kind == "ticket_machine":
        return [
            _box(p, (0, 0, sz / 2), (sx, sy, sz), "ticket_machine", col),
            _box(
                p,
                (sx / 2 + 0.005, 0, 0.72 * sz),
                (0.01, 0.6 * sy, 0.2 * sz),
                "screen",
                (20, 30, 45),
            ),
            _box(
                p,
                (sx / 2 + 0.005, 0, 0.45 * sz),
                (0.01, 0.7 * sy, 0.12 * sz),
                "keypad",
                _shade(col, 1.4),
            ),
            _box(p, (0, 0, sz + 0.04), (sx, sy, 0.08), "header", (230, 180, 40)),
        ]
    raise ValueError(f"not a dressing prop: {p.kind!r}")  # pragma: no cover
