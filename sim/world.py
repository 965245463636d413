"""The pybullet world (DIRECT mode): static environment, kinematic people, physical luggage.

People are kinematic: each body part is a massless pybullet body moved with
``resetBasePositionAndOrientation`` from the scripted motion. Luggage is
dynamic once set down and settles on the floor under gravity; while carried
it is parked out of the world (its pose then comes from the carrier).
People and luggage do not collide with each other (collision filter), so a
passer-by never kicks a bag; rays still hit both.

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
    """One pybullet client holding the environment, the people and the luggage.

    Args:
        env: environment layout from the spec.
        tick_hz: simulation tick rate (Hz); physics substeps at :data:`PHYSICS_HZ`.
        with_people: create collision bodies for people (needed by lasers, not by
            truth-only camera scenes).
    """

    def __init__(self, env: Environment, tick_hz: float, with_people: bool = True):
        self.env = env
        self.tick_hz = tick_hz
        self.with_people = with_people
        self.substeps = max(1, round(PHYSICS_HZ / tick_hz))
        #: pybullet body uid → object id (0 = background)
        self.body_label: dict[int, int] = {}
        self.person_bodies: dict[int, list[int]] = {}
        self.luggage_bodies: dict[int, int] = {}
        self.luggage_types: dict[int, LuggageType] = {}
        self._luggage_free: dict[int, bool] = {}
        self._client: int | None = None
        self._closed = False

    @property
    def client(self) -> int:
        """The pybullet client id. The physics world (floor and static props) is built on
        first use — a bag, a person body or a ray cast — so a truth-only scene without
        luggage never starts pybullet (the physics only ever steps while a bag is free,
        so when it starts changes nothing). None after :meth:`close`."""
        if self._client is None and not self._closed:
            self._connect()
        return self._client  # type: ignore[return-value]

    def _connect(self) -> None:
        self._client = c = pb.connect(pb.DIRECT)
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        pb.setTimeStep(1.0 / (self.tick_hz * self.substeps), physicsClientId=c)
        env = self.env
        f = env.floor
        half = ((f.x_max - f.x_min) / 2 + 1, (f.y_max - f.y_min) / 2 + 1, 0.05)
        floor = self._static_box(
            ((f.x_min + f.x_max) / 2, (f.y_min + f.y_max) / 2, -0.05), half, 0.0
        )
        pb.changeDynamics(floor, -1, lateralFriction=0.9, physicsClientId=c)
        for b in static_boxes(env):
            self._static_box(b.center, tuple(s / 2 for s in b.size), b.yaw)

    def _static_box(self, center: tuple[float, ...], half: tuple[float, ...], yaw: float) -> int:
        c = self.client
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        uid = pb.createMultiBody(
            0, col, -1, center, pb.getQuaternionFromEuler((0, 0, yaw)), physicsClientId=c
        )
        pb.setCollisionFilterGroupMask(uid, -1, _G_STATIC, _G_LUGGAGE | _G_RAY, physicsClientId=c)
        self.body_label[uid] = 0
        return uid

    # -- people ---------------------------------------------------------------------------

    def add_person(self, pid: int, parts: list[PartShape]) -> None:
        if not self.with_people or pid in self.person_bodies:
            return
        c = self.client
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
            # belt and braces: people never push bags (the group/mask filter alone let a
            # standing owner's limbs shove a freshly set-down bag)
            for lug in self.luggage_bodies.values():
                pb.setCollisionFilterPair(uid, lug, -1, -1, 0, physicsClientId=c)
            self.body_label[uid] = pid
            uids.append(uid)
        self.person_bodies[pid] = uids

    def remove_person(self, pid: int) -> None:
        """Delete person ``pid``'s bodies (it has left the scene); a no-op if it has none."""
        for uid in self.person_bodies.pop(pid, []):
            pb.removeBody(uid, physicsClientId=self.client)
            self.body_label.pop(uid, None)

    def set_person(self, pid: int, poses: np.ndarray | None) -> None:
        """Move person ``pid``'s parts to ``poses`` (P, 4, 4), or park them (``None``)."""
        uids = self.person_bodies.get(pid)
        if uids is None:
            return
        c = self.client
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
        c = self.client
        col = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[s / 2 for s in lt.size], physicsClientId=c
        )
        uid = pb.createMultiBody(lt.mass, col, -1, (lid * 3.0, 0, _PARK_Z), physicsClientId=c)
        for parts in self.person_bodies.values():
            for part in parts:
                pb.setCollisionFilterPair(uid, part, -1, -1, 0, physicsClientId=c)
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
        self.body_label[uid] = lid
        self.luggage_bodies[lid] = uid
        self.luggage_types[lid] = lt
        self._luggage_free[lid] = False
        self._park(lid)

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
        """Bag→world pose (4, 4) of a free bag."""
        pos, q = pb.getBasePositionAndOrientation(
            self.luggage_bodies[lid], physicsClientId=self.client
        )
        T = np.eye(4)
        T[:3, :3] = np.asarray(pb.getMatrixFromQuaternion(q)).reshape(3, 3)
        T[:3, 3] = pos
        return T

    def step(self) -> None:
        """Advance one tick (``substeps`` physics steps) if any bag is free."""
        if any(self._luggage_free.values()):
            for _ in range(self.substeps):
                pb.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        if self._client is not None and pb.isConnected(self._client):
            pb.disconnect(self._client)
        self._client = None
        self._closed = True
