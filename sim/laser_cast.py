"""Ray casters for the simulated lasers: pybullet ``rayTestBatch`` and an exact numpy one.

Both implement one narrow interface::

    caster.prepare(state)                         # once per scan tick, after posing
    dist, label = caster.cast(origin, dirs, range_max)

``origin`` (3,) world position of the laser, ``dirs`` (B, 3) unit beam directions
(world frame), ``range_max`` m. Returns ``dist`` (B,) float64 — distance to the
first surface, ``inf`` when nothing is hit within ``range_max`` — and ``label``
(B,) int32 — the object id of the hit (0 background, person/luggage id), −1 for
no hit.

* :class:`PybulletCaster` casts against every collision shape of the
  :class:`~sim.world.World`'s ray world (walls, props, furniture, kinematic body parts,
  copies of the free luggage) with ``rayTestBatch`` (≤ 16,383 rays per call,
  ``numThreads``), after :meth:`~sim.world.World.prepare_rays` (bag copies moved,
  ``performCollisionDetection()`` so moved bodies are seen); the physics world is never
  touched.
* :class:`AnalyticCaster` intersects the same geometry exactly in numpy: boxes
  (slabs), capsules (cylinder + two spheres), spheres and ellipsoids (the
  mannequin's true quadrics; pybullet holds them as convex hulls of 112 surface
  samples, up to ~1 cm inside the true surface). Static geometry is cast once per
  laser and cached, dynamic shapes are culled to those that reach a laser's scan
  height, and only the beams whose bearing window covers a shape are tested. It
  needs no pybullet bodies for people, so the simulation skips moving them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sim.environment import static_boxes
from sim.mannequin import PartShape

#: rays per rayTestBatch call (pybullet's limit is 16,383)
MAX_BATCH = 16_383


class Caster(Protocol):
    def prepare(self, state: object) -> None: ...

    def cast(
        self, origin: np.ndarray, dirs: np.ndarray, range_max: float
    ) -> tuple[np.ndarray, np.ndarray]: ...


class PybulletCaster:
    """Rays against the pybullet ray world (:meth:`sim.world.World.prepare_rays`;
    ``world.body_label`` maps uid → object id)."""

    def __init__(self, world: object, num_threads: int = 2):
        self.world = world
        self.num_threads = num_threads

    def prepare(self, state: object) -> None:
        self.world.prepare_rays()  # type: ignore[attr-defined]

    def cast(
        self, origin: np.ndarray, dirs: np.ndarray, range_max: float
    ) -> tuple[np.ndarray, np.ndarray]:
        from sim.world import pb

        w = self.world
        n = len(dirs)
        frm = np.broadcast_to(np.asarray(origin, float), (n, 3))
        to = frm + dirs * range_max
        dist = np.full(n, np.inf)
        label = np.full(n, -1, np.int32)
        labels = w.body_label  # type: ignore[attr-defined]
        for a in range(0, n, MAX_BATCH):
            b = min(n, a + MAX_BATCH)
            res = pb.rayTestBatch(
                frm[a:b].tolist(),
                to[a:b].tolist(),
                numThreads=self.num_threads,
                physicsClientId=w.ray_client,  # type: ignore[attr-defined]
            )
            for i, r in enumerate(res):
                uid = r[0]
                if uid >= 0:
                    dist[a + i] = r[2] * range_max
                    label[a + i] = labels.get(uid, 0)
        return dist, label


# ------------------------------------------------------------------------ exact intersection


def _first_positive(t0: np.ndarray, t1: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """Entry distance of a ray into a convex body given its two roots (inf if none)."""
    t = np.where(t0 >= 0, t0, np.where(t1 >= 0, 0.0, np.inf))
    return np.where(ok, t, np.inf)


def ray_boxes(
    o: np.ndarray, d: np.ndarray, c: np.ndarray, R: np.ndarray, h: np.ndarray
) -> np.ndarray:
    """Ray/oriented-box distances (B, S): rays o (3,) + t d (B, 3); boxes centre c (S, 3),
    rotation R (S, 3, 3) box→world, half extents h (S, 3)."""
    ol = np.einsum("sji,sj->si", R, o[None, :] - c)  # (S, 3) origin in box frames
    dl = np.einsum("bj,sji->bsi", d, R)  # (B, S, 3)
    dl = np.where(np.abs(dl) < 1e-12, 1e-12, dl)
    inv = 1.0 / dl
    ta = (-h - ol)[None] * inv
    tb = (h - ol)[None] * inv
    tmin = np.minimum(ta, tb).max(axis=2)
    tmax = np.maximum(ta, tb).min(axis=2)
    return _first_positive(tmin, tmax, tmax >= np.maximum(tmin, 0.0))


def ray_ellipsoids(
    o: np.ndarray, d: np.ndarray, c: np.ndarray, R: np.ndarray, a: np.ndarray
) -> np.ndarray:
    """Ray/ellipsoid distances (B, S): centre c (S, 3), rotation R (S, 3, 3), radii a (S, 3)."""
    ol = np.einsum("sji,sj->si", R, o[None, :] - c) / a  # (S, 3), unit-sphere frame
    dl = np.einsum("bj,sji->bsi", d, R) / a[None]  # (B, S, 3)
    A = (dl * dl).sum(axis=2)
    Bh = (dl * ol[None]).sum(axis=2)
    C = (ol * ol).sum(axis=1)[None] - 1.0
    disc = Bh * Bh - A * C
    sq = np.sqrt(np.maximum(disc, 0.0))
    return _first_positive((-Bh - sq) / A, (-Bh + sq) / A, disc >= 0)


def ray_spheres(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Ray/sphere distances (B, S) for unit directions d (B, 3), centres c (S, 3), radii r (S,)."""
    oc = o[None, :] - c  # (S, 3)
    b = d @ oc.T  # (B, S)
    cc = (oc * oc).sum(axis=1) - r * r
    disc = b * b - cc[None]
    sq = np.sqrt(np.maximum(disc, 0.0))
    return _first_positive(-b - sq, -b + sq, disc >= 0)


def ray_capsules(
    o: np.ndarray, d: np.ndarray, p0: np.ndarray, p1: np.ndarray, r: np.ndarray
) -> np.ndarray:
    """Ray/capsule distances (B, S): segment p0 → p1 (S, 3), radius r (S,); unit d (B, 3).

    A capsule is the union of a finite cylinder and two end spheres; the first hit is
    the nearest of the three (each convex, so each entry point is exact).
    """
    ba = p1 - p0  # (S, 3)
    L2 = np.maximum((ba * ba).sum(axis=1), 1e-18)  # (S,)
    u = ba / np.sqrt(L2)[:, None]
    oa = o[None, :] - p0  # (S, 3)
    du = d @ u.T  # (B, S)
    ou = (oa * u).sum(axis=1)  # (S,)
    # components perpendicular to the axis
    A = 1.0 - du * du
    Bh = (d @ oa.T) - du * ou[None]
    C = (oa * oa).sum(axis=1) - ou * ou - r * r
    disc = Bh * Bh - A * C[None]
    safeA = np.where(A > 1e-12, A, 1.0)
    sq = np.sqrt(np.maximum(disc, 0.0))
    t = (-Bh - sq) / safeA
    y = ou[None] + t * du
    L = np.sqrt(L2)[None]
    t_cyl = np.where((disc >= 0) & (A > 1e-12) & (t >= 0) & (y >= 0) & (y <= L), t, np.inf)
    return np.minimum(t_cyl, np.minimum(ray_spheres(o, d, p0, r), ray_spheres(o, d, p1, r)))


@dataclass
class _PartIndex:
    """Which parts of one mannequin are of which kind, with their dimensions."""

    ell: np.ndarray  # part indices of ellipsoids
    ell_a: np.ndarray  # (E, 3) radii
    cap: np.ndarray
    cap_r: np.ndarray  # (C,)
    cap_len: np.ndarray  # (C,)
    sph: np.ndarray
    sph_r: np.ndarray
    box: np.ndarray
    box_h: np.ndarray  # (X, 3) half extents
    box_off: np.ndarray  # (X, 3) centre offsets in the part frame

    @classmethod
    def of(cls, parts: list[PartShape]) -> _PartIndex:
        def idx(kind: str) -> np.ndarray:
            return np.array([i for i, p in enumerate(parts) if p.kind == kind], dtype=np.int64)

        e, c, s, b = idx("ellipsoid"), idx("capsule"), idx("sphere"), idx("box")
        return cls(
            e,
            np.array([parts[i].dims for i in e], float).reshape(-1, 3),
            c,
            np.array([parts[i].dims[0] for i in c], float),
            np.array([parts[i].dims[1] for i in c], float),
            s,
            np.array([parts[i].dims[0] for i in s], float),
            b,
            np.array([parts[i].dims for i in b], float).reshape(-1, 3),
            np.array([parts[i].offset for i in b], float).reshape(-1, 3),
        )


def _cat(xs: list[np.ndarray], shape: tuple[int, ...]) -> np.ndarray:
    return np.concatenate(xs) if xs else np.zeros((0, *shape))


class AnalyticCaster:
    """Exact numpy ray casting against the environment, people and free luggage.

    Args:
        spec: the scenario spec (environment geometry).
        sim: the :class:`~sim.simulate.Simulation` (body part shapes, luggage sizes).
        heights: scan-plane heights of the lasers (m): dynamic shapes that cannot reach
            any of them are skipped.
    """

    def __init__(self, spec: object, sim: object, heights: list[float]):
        env = spec.environment  # type: ignore[attr-defined]
        f = env.floor
        boxes = list(static_boxes(env))
        c = [((f.x_min + f.x_max) / 2, (f.y_min + f.y_max) / 2, -0.05)]
        h = [((f.x_max - f.x_min) / 2 + 1, (f.y_max - f.y_min) / 2 + 1, 0.05)]
        R = [np.eye(3)]
        for b in boxes:
            cz, sz = math.cos(b.yaw), math.sin(b.yaw)
            c.append(b.center)
            h.append(tuple(s / 2 for s in b.size))
            R.append(np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1.0]]))
        self.static_c = np.asarray(c, float)
        self.static_h = np.asarray(h, float)
        self.static_R = np.asarray(R, float)
        self.parts: dict[int, list[PartShape]] = sim.parts  # type: ignore[attr-defined]
        self.luggage_half = {
            lid: np.asarray(lt.size, float) / 2
            for lid, lt in sim.luggage_type.items()  # type: ignore[attr-defined]
        }
        self.z_lo = min(heights) if heights else 0.0
        self.z_hi = max(heights) if heights else 0.0
        self._static_cache: dict[tuple, np.ndarray] = {}
        self._part_index: dict[int, _PartIndex] = {}
        self.shapes: dict[str, tuple[np.ndarray, ...]] = {}
        self._centres = np.zeros((0, 3))
        self._radii = np.zeros(0)

    def _index(self, pid: int) -> _PartIndex:
        ix = self._part_index.get(pid)
        if ix is None:
            ix = self._part_index[pid] = _PartIndex.of(self.parts[pid])
        return ix

    def prepare(self, state: object) -> None:
        """Gather this tick's shapes (people's posed parts, free luggage) as arrays,
        keeping only those whose z-extent reaches a scan plane."""
        ell_T, ell_a, ell_id = [], [], []
        cap_T, cap_r, cap_len, cap_id = [], [], [], []
        sph_T, sph_r, sph_id = [], [], []
        box_T, box_h, box_off, box_id = [], [], [], []
        for p in state.persons:  # type: ignore[attr-defined]
            if p.poses is None:
                continue
            ix = self._index(p.id)
            P = p.poses
            if len(ix.ell):
                ell_T.append(P[ix.ell])
                ell_a.append(ix.ell_a)
                ell_id.append(np.full(len(ix.ell), p.id))
            if len(ix.cap):
                cap_T.append(P[ix.cap])
                cap_r.append(ix.cap_r)
                cap_len.append(ix.cap_len)
                cap_id.append(np.full(len(ix.cap), p.id))
            if len(ix.sph):
                sph_T.append(P[ix.sph])
                sph_r.append(ix.sph_r)
                sph_id.append(np.full(len(ix.sph), p.id))
            if len(ix.box):
                box_T.append(P[ix.box])
                box_h.append(ix.box_h)
                box_off.append(ix.box_off)
                box_id.append(np.full(len(ix.box), p.id))
        for lg in state.luggage:  # type: ignore[attr-defined]
            if lg.carried_by is not None:
                continue  # carried bags are parked out of the pybullet world too
            box_T.append(lg.pose[None])
            box_h.append(self.luggage_half[lg.id][None])
            box_off.append(np.zeros((1, 3)))
            box_id.append(np.array([lg.id]))
        lo, hi = self.z_lo, self.z_hi
        sh: dict[str, tuple[np.ndarray, ...]] = {}
        centres, radii = [], []
        T = _cat(ell_T, (4, 4))
        if len(T):
            a = np.concatenate(ell_a)
            c, R = T[:, :3, 3], T[:, :3, :3]
            ext = np.sqrt(((R[:, 2, :] * a) ** 2).sum(axis=1))
            k = (c[:, 2] - ext <= hi) & (c[:, 2] + ext >= lo)
            sh["ell"] = (c[k], R[k], a[k], np.concatenate(ell_id)[k])
            centres.append(c[k])
            radii.append(a[k].max(axis=1))
        T = _cat(cap_T, (4, 4))
        if len(T):
            r, ln = np.concatenate(cap_r), np.concatenate(cap_len)
            p0 = T[:, :3, 3]
            p1 = p0 - T[:, :3, 2] * ln[:, None]
            zmin, zmax = np.minimum(p0[:, 2], p1[:, 2]) - r, np.maximum(p0[:, 2], p1[:, 2]) + r
            k = (zmin <= hi) & (zmax >= lo)
            sh["cap"] = (p0[k], p1[k], r[k], np.concatenate(cap_id)[k])
            centres.append((p0[k] + p1[k]) / 2)
            radii.append(ln[k] / 2 + r[k])
        T = _cat(sph_T, (4, 4))
        if len(T):
            r = np.concatenate(sph_r)
            c = T[:, :3, 3]
            k = (c[:, 2] - r <= hi) & (c[:, 2] + r >= lo)
            sh["sph"] = (c[k], r[k], np.concatenate(sph_id)[k])
            centres.append(c[k])
            radii.append(r[k])
        T = _cat(box_T, (4, 4))
        if len(T):
            h, off = np.concatenate(box_h), np.concatenate(box_off)
            R = T[:, :3, :3]
            c = T[:, :3, 3] + np.einsum("sij,sj->si", R, off)
            ext = (np.abs(R[:, 2, :]) * h).sum(axis=1)
            k = (c[:, 2] - ext <= hi) & (c[:, 2] + ext >= lo)
            sh["box"] = (c[k], R[k], h[k], np.concatenate(box_id)[k])
            centres.append(c[k])
            radii.append(np.linalg.norm(h[k], axis=1))
        self.shapes = {n: v for n, v in sh.items() if len(v[0])}
        self._centres = _cat(centres, (3,)).reshape(-1, 3)
        self._radii = _cat(radii, ()).reshape(-1)

    def _static(self, origin: np.ndarray, dirs: np.ndarray, range_max: float) -> np.ndarray:
        key = (origin.tobytes(), dirs.tobytes(), range_max)
        hit = self._static_cache.get(key)
        if hit is None:
            t = ray_boxes(origin, dirs, self.static_c, self.static_R, self.static_h).min(axis=1)
            hit = np.where(t <= range_max, t, np.inf)
            self._static_cache[key] = hit
        return hit

    def cast(
        self, origin: np.ndarray, dirs: np.ndarray, range_max: float
    ) -> tuple[np.ndarray, np.ndarray]:
        origin = np.asarray(origin, float)
        dist = self._static(origin, dirs, range_max).copy()
        label = np.where(np.isfinite(dist), 0, -1).astype(np.int32)
        if len(self._centres) == 0:
            return dist, label
        # Beam culling: a beam can hit a shape only if it passes within the shape's
        # bounding sphere; test only those beams (a few per person).
        oc = self._centres - origin[None]
        along = dirs @ oc.T  # (B, S)
        perp2 = (oc * oc).sum(axis=1)[None] - along * along
        near = (perp2 <= (self._radii**2)[None]) & (along > -self._radii[None])
        beams = np.flatnonzero(near.any(axis=1))
        if len(beams) == 0:
            return dist, label
        d = dirs[beams]
        best = dist[beams]
        best_l = label[beams]
        for kind, v in self.shapes.items():
            if kind == "ell":
                t = ray_ellipsoids(origin, d, v[0], v[1], v[2])
            elif kind == "cap":
                t = ray_capsules(origin, d, v[0], v[1], v[2])
            elif kind == "sph":
                t = ray_spheres(origin, d, v[0], v[1])
            else:
                t = ray_boxes(origin, d, v[0], v[1], v[2])
            k = t.argmin(axis=1)
            tk = t[np.arange(len(t)), k]
            better = tk < best
            best = np.where(better, tk, best)
            best_l = np.where(better, v[-1][k].astype(np.int32), best_l)
        far = best > range_max
        dist[beams] = np.where(far, np.inf, best)
        label[beams] = np.where(far, -1, best_l)
        return dist, label
