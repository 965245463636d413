"""Walking around an obstacle on the floor: whether a straight segment enters a rotated
box grown by a clearance, and the shortest walk around it. Boxes are ``(cx, cy, half_x,
half_y, yaw)`` in the world frame (m, rad); points are world ``(x, y)`` m."""

from __future__ import annotations

import math


def _to_box(p: tuple[float, float], box: tuple[float, float, float, float, float]):
    cx, cy, _, _, yaw = box
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = p[0] - cx, p[1] - cy
    return (c * dx + s * dy, -s * dx + c * dy)


def _hits_box(
    a: tuple[float, float],
    b: tuple[float, float],
    box: tuple[float, float, float, float, float],
    clearance: float,
) -> bool:
    """Whether the segment ``a``–``b`` enters the (rotated) box ``(cx, cy, half_x, half_y,
    yaw)`` grown by ``clearance`` (Liang–Barsky clipping in the box frame)."""
    hx, hy = box[2] + clearance - 1e-6, box[3] + clearance - 1e-6
    if hx <= 0 or hy <= 0:
        return False
    p, q = _to_box(a, box), _to_box(b, box)
    d = (q[0] - p[0], q[1] - p[1])
    t0, t1 = 0.0, 1.0
    for pk, qk in ((-d[0], p[0] + hx), (d[0], hx - p[0]), (-d[1], p[1] + hy), (d[1], hy - p[1])):
        if abs(pk) < 1e-12:
            if qk < 0:
                return False
            continue
        r = qk / pk
        if pk < 0:
            t0 = max(t0, r)
        else:
            t1 = min(t1, r)
        if t0 > t1:
            return False
    return True


def _route(
    a: tuple[float, float],
    b: tuple[float, float],
    box: tuple[float, float, float, float, float],
    clearance: float,
) -> list[tuple[float, float]]:
    """Shortest walk ``[a, …, b]`` around the box (via its corners grown by
    ``clearance``; a visibility graph of four corners, so at most two are used)."""
    if not _hits_box(a, b, box, clearance):
        return [a, b]
    cx, cy, hx, hy, yaw = box
    c, s = math.cos(yaw), math.sin(yaw)
    m = clearance + 0.02
    corners = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        lx, ly = sx * (hx + m), sy * (hy + m)
        corners.append((cx + c * lx - s * ly, cy + s * lx + c * ly))
    nodes = [a, b, *corners]
    n = len(nodes)
    best = [math.inf] * n
    prev = [-1] * n
    best[0] = 0.0
    todo = set(range(n))
    while todo:
        u = min(todo, key=lambda i: best[i])
        todo.discard(u)
        if u == 1 or best[u] == math.inf:
            break
        for w in todo:
            if not _hits_box(nodes[u], nodes[w], box, clearance):
                d = best[u] + math.dist(nodes[u], nodes[w])
                if d < best[w]:
                    best[w], prev[w] = d, u
    if best[1] == math.inf:
        return [a, b]
    path, i = [], 1
    while i != -1:
        path.append(nodes[i])
        i = prev[i]
    return path[::-1]
