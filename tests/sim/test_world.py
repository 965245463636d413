"""The pybullet worlds: what sensors need (posed bodies, rays) never changes the physics."""

from __future__ import annotations

import copy

import numpy as np

from scenarios.registry import resolve
from scenarios.spec import spec_from_dict
from sim.environment import static_boxes
from sim.luggage import LUGGAGE_TYPES
from sim.mannequin import PartShape
from sim.sensors import SimNeeds
from sim.simulate import Simulation
from sim.world import World, pb


def _bag_poses(needs: SimNeeds, stop: int) -> np.ndarray:
    """Every free bag's pose (4, 4) at every tick up to ``stop`` of pets-seated seed 7."""
    spec, _ = resolve("pets-seated")
    sim = Simulation(spec, seed=7, duration=12.0, needs=needs)
    out = []
    for st in sim.ticks():
        out.extend(lg.pose for lg in st.luggage if lg.carried_by is None)
        if st.tick >= stop:
            break
    return np.array(out)


def test_posed_people_leave_the_bag_bit_for_bit():
    """pets-seated seed 7 sets the bag down at tick 274 against the bench while the
    owner's body parts overlap it: with people in the physics broadphase the bag's two
    contact manifolds (floor, bench) were solved in the other order and the bag moved by
    1e-7 m at once (5e-5 m four ticks later), so a rendered dataset's trajectories
    differed from a truth-only run's. Posed people with bodies (a renderer's or a laser's
    needs) must leave every bit of the bag's pose as it is without them."""
    truth = _bag_poses(SimNeeds(), 278)
    posed = _bag_poses(SimNeeds(pose=True, bodies=True), 278)
    assert len(truth) == 5  # ticks 274-278: the bag is on the floor
    assert truth.tobytes() == posed.tobytes()


def test_ray_world_sees_people_and_the_settled_bag(base_spec):
    """Rays go to the ray world: a person's part and the bag's copy at its physics pose
    are hit, the physics world holds only the floor, the props and the bag."""
    env = spec_from_dict(copy.deepcopy(base_spec)).environment
    w = World(env, 25.0, with_people=True)
    try:
        w.add_luggage(101, LUGGAGE_TYPES["suitcase"])  # 0.24 × 0.45 × 0.62 m
        w.add_person(1, [PartShape("torso", "box", (0.1, 0.1, 0.3), (0, 0, 0))])
        T = np.eye(4)
        T[:3, 3] = (2.0, 0.0, 1.0)
        w.set_person(1, T[None])
        w.release_luggage(101, -1.0, 0.5, 0.0)
        for _ in range(25):
            w.step()
        statics = len(static_boxes(env))  # walls and the pillar
        assert pb.getNumBodies(physicsClientId=w.client) == 1 + statics + 1  # + floor, bag
        ray = w.prepare_rays()
        assert ray != w.client
        hits = pb.rayTestBatch(
            [(-1.0, 0.5, 2.0), (2.0, 0.0, 2.0), (0.0, -3.0, 2.0)],
            [(-1.0, 0.5, -1.0), (2.0, 0.0, -1.0), (0.0, -3.0, -1.0)],
            physicsClientId=ray,
        )
        labels = [w.body_label.get(h[0], -1) for h in hits]
        assert labels == [101, 1, 0]  # the bag, the person, the floor
        z_top = [2.0 - 3.0 * h[2] for h in hits]
        np.testing.assert_allclose(z_top, [0.62, 1.3, 0.0], atol=2e-3)
        w.hold_luggage(101)  # picked up: its copy leaves the ray world too
        ray = w.prepare_rays()
        hit = pb.rayTest((-1.0, 0.5, 2.0), (-1.0, 0.5, -1.0), physicsClientId=ray)[0]
        assert w.body_label.get(hit[0], -1) == 0
    finally:
        w.close()
