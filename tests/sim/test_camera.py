"""Pinhole camera model: closed-form projections and the renderer's agreement with them."""

from __future__ import annotations

import numpy as np
import pytest

from sim.camera import PinholeCamera, look_at_rotation


def _down_camera(h: float = 10.0, f: float = 100.0) -> PinholeCamera:
    """A camera at height h looking straight down: image right = world +x."""
    R = look_at_rotation(np.array([0.0, 0.0, h]), np.array([0.0, 0.0, 0.0]))
    K = np.array([[f, 0, 50.0], [0, f, 40.0], [0, 0, 1]])
    return PinholeCamera("down", 100, 80, 25.0, K, np.zeros(5), R, -R @ np.array([0, 0, h]))


def test_look_at_axes():
    R = look_at_rotation(np.array([0.0, -10.0, 0.0]), np.array([0.0, 0.0, 0.0]))
    np.testing.assert_allclose(R[2], [0, 1, 0])  # optical axis along +y
    np.testing.assert_allclose(R[0], [1, 0, 0])  # image right = world +x
    np.testing.assert_allclose(R[1], [0, 0, -1])  # image down = world -z


def test_projection_closed_form():
    cam = _down_camera(h=10.0, f=100.0)
    uv, front = cam.project(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]))
    assert front.all()
    # 1 m at 10 m depth with f = 100 px -> 10 px; world +y is image up (v decreases)
    np.testing.assert_allclose(uv, [[50, 40], [60, 40], [50, 20]], atol=1e-9)


def test_ground_round_trip_with_distortion():
    cam = _down_camera()
    cam = PinholeCamera(
        cam.name,
        cam.width,
        cam.height,
        cam.fps,
        cam.K,
        np.array([-0.2, 0.05, 0.001, -0.001, 0.0]),
        cam.R,
        cam.t,
    )
    rng = np.random.default_rng(0)
    X = np.concatenate([rng.uniform(-3, 3, (50, 2)), np.zeros((50, 1))], axis=1)
    uv, _ = cam.project(X)
    back = cam.pixel_to_ground(uv)
    np.testing.assert_allclose(back, X[:, :2], atol=1e-6)


def test_calibration_dict_round_trip():
    cam = _down_camera()
    again = PinholeCamera.from_dict(cam.to_dict())
    np.testing.assert_allclose(again.K, cam.K)
    np.testing.assert_allclose(again.center, [0, 0, 10.0])


@pytest.mark.render
def test_rendered_object_lands_on_projected_pixel(base_spec):
    """A bag set down at a known point is drawn where the camera model projects it."""
    from scenarios.spec import spec_from_dict
    from sim.render import CameraRenderer
    from sim.simulate import Simulation

    base_spec["sensors"]["cameras"][0].update({"width": 320, "height": 256, "fx": 300, "fy": 300})
    spec = spec_from_dict(base_spec)
    sim = Simulation(spec, seed=0, duration=14.0)
    cam = PinholeCamera.from_spec(spec.sensors.cameras[0])
    r = CameraRenderer(cam, sim, noise_sigma=0.0)
    last = None
    for st in sim.ticks():
        last = st
    assert last is not None and not last.persons and last.luggage  # the owner has left
    fr = r.render(last, 0)
    r.close()
    ys, xs = np.nonzero(fr.mask == 101)
    assert len(xs) > 50
    lug = last.luggage[0]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    size = np.array(sim.luggage_type[101].size) / 2
    pts = (corners * size) @ lug.pose[:3, :3].T + lug.pose[:3, 3]
    uv, _ = cam.project(pts)
    # the mask's pixel extent equals the projected box extent within a pixel
    assert xs.min() == pytest.approx(uv[:, 0].min(), abs=1.0)
    assert xs.max() + 1 == pytest.approx(uv[:, 0].max(), abs=1.0)
    assert ys.min() == pytest.approx(uv[:, 1].min(), abs=1.0)
    assert ys.max() + 1 == pytest.approx(uv[:, 1].max(), abs=1.0)
