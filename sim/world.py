"""The pybullet worlds (DIRECT mode): static environment, kinematic people, physical luggage.

Two pybullet clients, so that what a sensor needs never changes the physics:

* the **physics world** (:attr:`World.client`): the floor, the static props and the
  luggage, nothing else. Luggage is dynamic once set down and settles on the floor under
  gravity; while carried it is parked out of the world (its pose then comes from the
  carrier). Only this world is ever stepped.
* the **ray world** (:attr:`World.ray_client`, built on first use): the same floor and
  props, the people's kinematic body parts (each a massless pybullet body moved with
  ``resetBasePositionAndOrientation`` from the scripted motion) and a kinematic copy of
  every bag, moved to the physics world's pose before rays are cast
  (:meth:`World.prepare_rays`). It is never stepped.

Why apart: Bullet's contact solver is order-dependent. Body parts in the same broadphase
as a bag (even with collision filters that keep them from ever touching it) change the
order in which the bag's overlapping pairs are found; when a bag touches two static
bodies (the floor and a bench) the order of their contact manifolds changes and the
solver's result moves by ~1e-7 m. Posing people for a renderer or a laser, or running
``performCollisionDetection`` for rays, therefore changed the luggage trajectories of a
rendered run against a truth-only run of the same scenario and seed. With the worlds
apart the physics world holds the same bodies in the same order in every run.

People and luggage never collide (people are not in the physics world at all), so a
passer-by never kicks a bag; rays hit both.

Frames: world frame, metres, z up. Orientations are pybullet quaternions (x, y, z, w).
"""

from __future__ import annotations

import math

import numpy as np

from sim._quiet import quiet_stdout

with quiet_stdout():  # pybullet prints its build time on stdout at import
    import pybullet as pb

from scenarios.spec import Environment
from sim.environment import static_boxes
from sim.luggage import LuggageType
from sim.mannequin import PartShape

PHYSICS_HZ = 250.0
_PARK_Z = -50.0
# collision groups (bit masks)
_G_STATIC, _G_PERSON, _G_LUGGAGE = 1, 2, 4
# Rays (rayTest/rayTestBatch) carry Bullet's default filter group 1: a body is hit only
# if its mask has that bit, so every mask includes it (static-static pairs are never
# tested by Bullet, and people still collide with nothing: 2 & mask == 0 everywhere).
_G_RAY = 1


def _quat_from_matrix(R: np.ndarray) -> tuple[float, float, float, float]:
    """Rotation matrix (3, 3) → quaternion (x, y, z, w)."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = (
            0.25 * s,
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (
            (m[2, 1] - m[1, 2]) / s,
            0.25 * s,
            (m[0, 1] + m[1, 0]) / s,
            (m[0, 2] + m[2, 0]) / s,
        )
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (
            (m[0, 2] - m[2, 0]) / s,
            (m[0, 1] + m[1, 0]) / s,
            0.25 * s,
            (m[1, 2] + m[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (
            (m[1, 0] - m[0, 1]) / s,
            (m[0, 2] + m[2, 0]) / s,
            (m[1, 2] + m[2, 1]) / s,
            0.25 * s,
        )
    return (x, y, z, w)


class World:
    """The physics world and the ray world of one simulation (see the module doc).

    Args:
        env: environment layout from the spec.
        tick_hz: simulation tick rate (Hz); physics substeps at :data:`PHYSICS_HZ`.
        with_people: create collision bodies for people in the ray world (needed by the
            pybullet laser caster, not by cameras or truth).

    Attributes:
        body_label: ray-world body uid → object id (0 = background).
        person_bodies: person id → its parts' ray-world uids.
        luggage_bodies: bag id → its physics-world uid.
    """

    def __init__(self, env: Environment, tick_hz: float, with_people: bool = True):
        self.env = env
        self.tick_hz = tick_hz
        self.with_people = with_people
        self.substeps = max(1, round(PHYSICS_HZ / tick_hz))
        self.body_label: dict[int, int] = {}
        self.person_bodies: dict[int, list[int]] = {}
        self.luggage_bodies: dict[int, int] = {}
        self.luggage_types: dict[int, LuggageType] = {}
        self._luggage_free: dict[int, bool] = {}
        #: bag id → uid of its kinematic copy in the ray world
        self._ray_luggage: dict[int, int] = {}
        self._client: int | None = None
        self._ray: int | None = None
        self._closed = False

    @property
    def client(self) -> int:
        """The physics world's pybullet client id (floor, static props, luggage). Built
        on first use (a bag), so a truth-only scene without luggage never starts
        pybullet (the physics only ever steps while a bag is free, so when it starts
        changes nothing). None after :meth:`close`."""
        if self._client is None and not self._closed:
            self._client = c = pb.connect(pb.DIRECT)
            pb.setGravity(0, 0, -9.81, physicsClientId=c)
            pb.setTimeStep(1.0 / (self.tick_hz * self.substeps), physicsClientId=c)
            self._static_bodies(c, label=False)
        return self._client  # type: ignore[return-value]

    @property
    def ray_client(self) -> int:
        """The ray world's pybullet client id (floor, static props, people, copies of
        the bags); built on first use (a person body or a ray cast). Cast rays only
        after :meth:`prepare_rays`. None after :meth:`close`."""
        if self._ray is None and not self._closed:
            self._ray = c = pb.connect(pb.DIRECT)
            self._static_bodies(c, label=True)
            for lid in self.luggage_bodies:
                self._add_ray_luggage(lid)
        return self._ray  # type: ignore[return-value]

    def _static_bodies(self, c: int, label: bool) -> None:
        """The floor and the static props, in client ``c`` (labelled 0 in
        :attr:`body_label` when ``label``: the ray world)."""
        env = self.env
        f = env.floor
        half = ((f.x_max - f.x_min) / 2 + 1, (f.y_max - f.y_min) / 2 + 1, 0.05)
        floor = _static_box(c, ((f.x_min + f.x_max) / 2, (f.y_min + f.y_max) / 2, -0.05), half, 0.0)
        pb.changeDynamics(floor, -1, lateralFriction=0.9, physicsClientId=c)
        uids = [floor]
        for b in static_boxes(env):
            uids.append(_static_box(c, b.center, tuple(s / 2 for s in b.size), b.yaw))
        if label:
            self.body_label.update(dict.fromkeys(uids, 0))

    # -- people ---------------------------------------------------------------------------

    def add_person(self, pid: int, parts: list[PartShape]) -> None:
        """Give person ``pid`` kinematic bodies in the ray world (parked until
        :meth:`set_person`); a no-op without ``with_people`` or if it has them."""
        if not self.with_people or pid in self.person_bodies:
            return
        c = self.ray_client
        uids = []
        for part in parts:
            if part.kind == "capsule":
                r, length = part.dims
                col = pb.createCollisionShape(
                    pb.GEOM_CAPSULE,
                    radius=r,
                    height=length,
                    collisionFramePosition=(0, 0, -length / 2),
                    physicsClientId=c,
                )
            elif part.kind == "box":
                col = pb.createCollisionShape(
                    pb.GEOM_BOX,
                    halfExtents=part.dims,
                    collisionFramePosition=part.offset,
                    physicsClientId=c,
                )
            elif part.kind == "sphere":
                col = pb.createCollisionShape(
                    pb.GEOM_SPHERE, radius=part.dims[0], physicsClientId=c
                )
            else:  # ellipsoid: convex hull of a sampled ellipsoid surface
                u = np.linspace(0, 2 * np.pi, 14)
                v = np.linspace(0, np.pi, 8)
                uu, vv = np.meshgrid(u, v)
                pts = np.stack([np.cos(uu) * np.sin(vv), np.sin(uu) * np.sin(vv), np.cos(vv)], -1)
                pts = (pts.reshape(-1, 3) * np.asarray(part.dims)).tolist()
                col = pb.createCollisionShape(pb.GEOM_MESH, vertices=pts, physicsClientId=c)
            uid = pb.createMultiBody(0, col, -1, (0, 0, _PARK_Z), physicsClientId=c)
            pb.setCollisionFilterGroupMask(uid, -1, _G_PERSON, _G_RAY, physicsClientId=c)
            self.body_label[uid] = pid
            uids.append(uid)
        self.person_bodies[pid] = uids

    def remove_person(self, pid: int) -> None:
        """Delete person ``pid``'s bodies (it has left the scene); a no-op if it has none."""
        for uid in self.person_bodies.pop(pid, []):
            pb.removeBody(uid, physicsClientId=self.ray_client)
            self.body_label.pop(uid, None)

    def set_person(self, pid: int, poses: np.ndarray | None) -> None:
        """Move person ``pid``'s parts to ``poses`` (P, 4, 4), or park them (``None``)."""
        uids = self.person_bodies.get(pid)
        if uids is None:
            return
        c = self.ray_client
        for k, uid in enumerate(uids):
            if poses is None:
                pb.resetBasePositionAndOrientation(
                    uid, (0, 0, _PARK_Z - k), (0, 0, 0, 1), physicsClientId=c
                )
            else:
                T = poses[k]
                pb.resetBasePositionAndOrientation(
                    uid, T[:3, 3].tolist(), _quat_from_matrix(T[:3, :3]), physicsClientId=c
                )

    # -- luggage ---------------------------------------------------------------------------

    def add_luggage(self, lid: int, lt: LuggageType) -> None:
        """Add bag ``lid`` (parked: carried) to the physics world, and its kinematic copy
        to the ray world if that exists."""
        c = self.client
        col = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[s / 2 for s in lt.size], physicsClientId=c
        )
        uid = pb.createMultiBody(lt.mass, col, -1, (lid * 3.0, 0, _PARK_Z), physicsClientId=c)
        pb.changeDynamics(
            uid,
            -1,
            lateralFriction=0.8,
            restitution=0.0,
            linearDamping=0.2,
            angularDamping=0.4,
            physicsClientId=c,
        )
        pb.setCollisionFilterGroupMask(uid, -1, _G_LUGGAGE, _G_STATIC, physicsClientId=c)
        self.luggage_bodies[lid] = uid
        self.luggage_types[lid] = lt
        self._luggage_free[lid] = False
        self._park(lid)
        if self._ray is not None:
            self._add_ray_luggage(lid)

    def _add_ray_luggage(self, lid: int) -> None:
        """The kinematic copy of bag ``lid`` in the ray world (parked)."""
        c = self._ray
        lt = self.luggage_types[lid]
        col = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[s / 2 for s in lt.size], physicsClientId=c
        )
        uid = pb.createMultiBody(0, col, -1, (lid * 3.0, 0, _PARK_Z), physicsClientId=c)
        pb.setCollisionFilterGroupMask(uid, -1, _G_LUGGAGE, _G_STATIC, physicsClientId=c)
        self.body_label[uid] = lid
        self._ray_luggage[lid] = uid

    def _park(self, lid: int) -> None:
        uid = self.luggage_bodies[lid]
        pb.resetBasePositionAndOrientation(
            uid, (lid * 3.0, 0, _PARK_Z), (0, 0, 0, 1), physicsClientId=self.client
        )
        pb.resetBaseVelocity(uid, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)
        pb.changeDynamics(uid, -1, mass=0.0, physicsClientId=self.client)

    def release_luggage(self, lid: int, x: float, y: float, yaw: float) -> None:
        """Set a carried bag down: it appears just above the floor at (x, y) and settles."""
        uid = self.luggage_bodies[lid]
        lt = self.luggage_types[lid]
        pb.changeDynamics(uid, -1, mass=lt.mass, physicsClientId=self.client)
        pb.resetBasePositionAndOrientation(
            uid,
            (x, y, lt.size[2] / 2 + 0.004),
            pb.getQuaternionFromEuler((0, 0, yaw)),
            physicsClientId=self.client,
        )
        pb.resetBaseVelocity(uid, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)
        self._luggage_free[lid] = True

    def hold_luggage(self, lid: int) -> None:
        """A bag is picked up: take it out of the physics world."""
        self._luggage_free[lid] = False
        self._park(lid)

    def luggage_pose(self, lid: int) -> np.ndarray:
        """Bag→world pose (4, 4) of a free bag (physics world)."""
        pos, q = pb.getBasePositionAndOrientation(
            self.luggage_bodies[lid], physicsClientId=self.client
        )
        T = np.eye(4)
        T[:3, :3] = np.asarray(pb.getMatrixFromQuaternion(q)).reshape(3, 3)
        T[:3, 3] = pos
        return T

    def step(self) -> None:
        """Advance the physics world one tick (``substeps`` physics steps) if any bag is
        free."""
        if any(self._luggage_free.values()):
            for _ in range(self.substeps):
                pb.stepSimulation(physicsClientId=self.client)

    # -- rays ------------------------------------------------------------------------------

    def prepare_rays(self) -> int:
        """Bring the ray world up to date for casting: every bag's copy to the physics
        world's pose (free bags) or parked (carried), then collision detection so moved
        bodies are seen. Returns the ray world's client id (for ``rayTestBatch``)."""
        c = self.ray_client
        for lid, uid in self._ray_luggage.items():
            if self._luggage_free[lid]:
                pos, q = pb.getBasePositionAndOrientation(
                    self.luggage_bodies[lid], physicsClientId=self.client
                )
            else:
                pos, q = (lid * 3.0, 0, _PARK_Z), (0, 0, 0, 1)
            pb.resetBasePositionAndOrientation(uid, pos, q, physicsClientId=c)
        pb.performCollisionDetection(physicsClientId=c)
        return c

    def close(self) -> None:
        """Disconnect both worlds."""
        for cid in (self._client, self._ray):
            if cid is not None and pb.isConnected(cid):
                pb.disconnect(cid)
        self._client = self._ray = None
        self._closed = True


def _static_box(c: int, center: tuple[float, ...], half: tuple[float, ...], yaw: float) -> int:
    """A static box body (``half`` extents, m; ``yaw``, rad) in client ``c``; it collides
    with luggage and is hit by rays."""
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
    uid = pb.createMultiBody(
        0, col, -1, center, pb.getQuaternionFromEuler((0, 0, yaw)), physicsClientId=c
    )
    pb.setCollisionFilterGroupMask(uid, -1, _G_STATIC, _G_LUGGAGE | _G_RAY, physicsClientId=c)
    return uid
