"""Convex primitives shared by the renderer (trimesh meshes) and pybullet (collision shapes).

Every shape is defined in its own frame (metres). Meshes carry per-vertex colours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from sim.mannequin import PartShape


@dataclass(frozen=True)
class StaticBox:
    """A static axis-aligned-in-its-frame box in the world.

    ``center`` (3,) world position of the box centre, ``size`` full extents (3,),
    ``yaw`` rotation about z (rad), ``label`` what it is (floor, wall, pillar, ...).
    """

    label: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float
    color: tuple[int, int, int]
    occluder: bool  # drawn in the per-frame pass because it can hide people
    #: ``matte`` (opaque) or ``glass`` (drawn transparent, hides nothing; see sim.props)
    material: str = "matte"

    def transform(self) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        T[:3, 3] = self.center
        return T


def _colored(mesh: trimesh.Trimesh, color: tuple[int, int, int]) -> trimesh.Trimesh:
    mesh.visual.vertex_colors = np.tile(
        np.array([*color, 255], dtype=np.uint8), (len(mesh.vertices), 1)
    )
    return mesh


def part_mesh(part: PartShape, detail: int = 0) -> trimesh.Trimesh:
    """A trimesh of a body part in the part frame (joint at the origin); ``detail`` 1
    tessellates finer (icospheres of 642 rather than 162 vertices, capsules of 16 × 12
    rather than 10 × 10 segments) for smoother silhouettes."""
    sub = 3 if detail else 2
    if part.kind == "ellipsoid":
        m = trimesh.creation.icosphere(subdivisions=sub)
        m.apply_scale(part.dims)
    elif part.kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=sub, radius=part.dims[0])
    elif part.kind == "capsule":
        r, length = part.dims
        count = [16, 12] if detail else [10, 10]
        m = trimesh.creation.capsule(height=length, radius=r, count=count)
        m.apply_translation([0.0, 0.0, -length / 2])
    elif part.kind == "box":
        m = trimesh.creation.box(extents=2 * np.asarray(part.dims))
    else:  # pragma: no cover - PartShape kinds are fixed in mannequin.py
        raise ValueError(f"unknown part kind {part.kind!r}")
    m.apply_translation(part.offset)
    return _colored(m, part.color)


def box_mesh(size: tuple[float, float, float], color: tuple[int, int, int]) -> trimesh.Trimesh:
    return _colored(trimesh.creation.box(extents=size), color)


def tiled_floor_mesh(
    x_min: float,
    y_min: float,
    x_max: float,
    y_max: float,
    tile: float,
    colors: tuple[tuple[int, int, int], tuple[int, int, int]],
) -> trimesh.Trimesh:
    """A checkerboard floor at z = 0 made of per-tile quads with face colours."""
    xs = np.arange(x_min, x_max + 1e-9, tile)
    ys = np.arange(y_min, y_max + 1e-9, tile)
    if xs[-1] < x_max - 1e-9:
        xs = np.append(xs, x_max)
    if ys[-1] < y_max - 1e-9:
        ys = np.append(ys, y_max)
    verts, faces, cols = [], [], []
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            k = len(verts)
            verts += [
                (xs[i], ys[j], 0),
                (xs[i + 1], ys[j], 0),
                (xs[i + 1], ys[j + 1], 0),
                (xs[i], ys[j + 1], 0),
            ]
            faces += [(k, k + 1, k + 2), (k, k + 2, k + 3)]
            c = colors[(i + j) % 2]
            cols += [(*c, 255)] * 4
    m = trimesh.Trimesh(np.asarray(verts, float), np.asarray(faces), process=False)
    m.visual.vertex_colors = np.asarray(cols, dtype=np.uint8)
    return m
