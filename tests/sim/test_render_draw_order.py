"""The default renderer's pixels do not depend on the iteration order of pyrender's set of
mesh nodes.

pyrender draws ``scene.mesh_nodes`` (a set: its order follows the nodes' memory
addresses, so it changes from process to process) after a stable sort by distance, and
every person and bag of the per-frame scene ties there (all sit at the identity pose).
Where two meshes have the same depth at a sample the first drawn wins: two renders of
pets-s2 seed 4 in two processes gave 3 of 2451 frames that differed (people walking
close together). The held-out defect needs a chance depth tie and a chance set order,
so the same-seed tests (one person, one process) never saw it; here the tie is made
certain (coincident bags, coincident props of different colours) and the set is made to
iterate in both orders, deterministically.
"""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.render


def _spec(base_spec: dict):
    from scenarios.spec import spec_from_dict

    base_spec["duration"] = 2.0
    base_spec["luggage"] = [
        {"id": 101, "kind": "suitcase", "color": [200, 30, 30]},
        {"id": 102, "kind": "suitcase", "color": [30, 30, 200]},
    ]
    # two props in the same place, of different colours, in the middle of the view
    base_spec["environment"]["props"] = [
        {"kind": "box", "center": [-1.0, 0.0], "size": [0.6, 0.6, 0.8], "color": c}
        for c in ([220, 220, 40], [40, 200, 40])
    ]
    base_spec["actors"][0]["carries"] = [101, 102]
    return spec_from_dict(base_spec)


class _OrderedSet(set):
    """A set that iterates in the order given (pyrender's own sets iterate by hash)."""

    def __init__(self, items: list) -> None:
        super().__init__(items)
        self._order = list(items)

    def __iter__(self):
        return iter([n for n in self._order if n in self])


def _render(spec, reverse: bool, monkeypatch) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(static image, frame, mask) of two coincident bags, by a renderer whose scenes'
    ``mesh_nodes`` iterate in insertion order or in its reverse."""
    import pyrender

    from sim.camera import PinholeCamera
    from sim.render import CameraRenderer
    from sim.simulate import LuggageState, Simulation, TickState

    def mesh_nodes(scene):
        added = [n for n in scene._digraph.nodes if n in scene._mesh_nodes]
        return _OrderedSet(added[::-1] if reverse else added)

    with monkeypatch.context() as m:
        m.setattr(pyrender.Scene, "mesh_nodes", property(mesh_nodes))
        sim = Simulation(spec, seed=0, duration=2.0)
        cam = PinholeCamera.from_spec(spec.sensors.cameras[0])
        r = CameraRenderer(cam, sim, noise_sigma=0.0)
        try:
            pose = np.eye(4)
            pose[:3, 3] = (0.5, 0.0, 0.35)
            state = TickState(0, 0.0, [], [LuggageState(i, pose, None, 1) for i in (101, 102)])
            fr = r.render(state, 0, with_mask=True, warm=True)
            return r.bg_rgb.copy(), fr.rgb, fr.mask
        finally:
            r.close()


def test_frames_do_not_depend_on_the_mesh_node_set_order(base_spec, monkeypatch):
    spec = _spec(base_spec)
    bg_a, rgb_a, mask_a = _render(spec, False, monkeypatch)
    bg_b, rgb_b, mask_b = _render(spec, True, monkeypatch)
    # the scene makes the draw order visible: the coincident bag is seen, in one colour
    ids = set(np.unique(mask_a)) - {0}
    assert len(ids) == 1 and (mask_a > 0).sum() > 50
    assert np.array_equal(bg_a, bg_b), "static image depends on the set order"
    assert np.array_equal(rgb_a, rgb_b), "frame depends on the set order"
    assert np.array_equal(mask_a, mask_b), "mask depends on the set order"
    # ties go to the node added first (GL_LESS: the first fragment drawn stays)
    assert ids == {101}
