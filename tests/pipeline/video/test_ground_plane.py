import numpy as np
import pytest

from pipeline.video.ground_plane import GroundPlaneMapper, box_bottom_centres, smooth_track


def _look_down(h: float, f: float = 500.0, cx: float = 360.0, cy: float = 288.0) -> dict:
    # Camera at (0, 0, h) looking straight down: camera x = world x, camera y = −world y,
    # camera z = −world z.  t = −R·C.
    R = np.diag([1.0, -1.0, -1.0])
    C = np.array([0.0, 0.0, h])
    return {
        "width": 720,
        "height": 576,
        "fps": 25,
        "K": [[f, 0, cx], [0, f, cy], [0, 0, 1]],
        "dist": [0, 0, 0, 0, 0],
        "R": R.tolist(),
        "t": (-R @ C).tolist(),
    }


def _oblique(dist=(0.0, 0.0, 0.0, 0.0, 0.0)) -> dict:
    """Camera at (1, −8, 4) m looking at (0, 2, 0), tilted ≈ 22° down, with distortion."""
    C = np.array([1.0, -8.0, 4.0])
    target = np.array([0.0, 2.0, 0.0])
    z = target - C
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])
    return {
        "width": 720,
        "height": 576,
        "fps": 25,
        "K": [[800, 0, 355], [0, 790, 290], [0, 0, 1]],
        "dist": list(dist),
        "R": R.tolist(),
        "t": (-R @ C).tolist(),
    }


@pytest.mark.parametrize("h", [2.5, 7.0])
def test_downward_camera_closed_form(h: float) -> None:
    f = 500.0
    m = GroundPlaneMapper(_look_down(h, f))
    px = np.array([[360.0, 288.0], [460.0, 288.0], [360.0, 188.0], [310.0, 338.0]])
    xy = m.image_to_ground(px)
    # pixel offset (du, dv) → (x, y) = (du·h/f, −dv·h/f)
    du, dv = px[:, 0] - 360.0, px[:, 1] - 288.0
    np.testing.assert_allclose(xy, np.stack([du * h / f, -dv * h / f], 1), atol=1e-9)
    np.testing.assert_allclose(m.centre, [0, 0, h])


@pytest.mark.parametrize("dist", [(0, 0, 0, 0, 0), (-0.25, 0.08, 0.001, -0.0005, 0.0)])
def test_round_trip_world_pixel_world(dist) -> None:
    m = GroundPlaneMapper(_oblique(dist))
    rng = np.random.default_rng(42)
    xy = np.stack([rng.uniform(-4, 4, 200), rng.uniform(-2, 8, 200)], 1)
    px = m.world_to_image(xy)
    inside = (px[:, 0] > 0) & (px[:, 0] < 720) & (px[:, 1] > 0) & (px[:, 1] < 576)
    assert inside.sum() > 50
    back = m.image_to_ground(px[inside])
    np.testing.assert_allclose(back, xy[inside], atol=1e-6)


def test_pixel_world_pixel_and_horizon() -> None:
    m = GroundPlaneMapper(_oblique())
    px = np.array([[100.0, 500.0], [600.0, 400.0]])
    np.testing.assert_allclose(m.world_to_image(m.image_to_ground(px)), px, atol=1e-6)
    # Tilt atan(4/10) = 21.8°: the image top row (20.2° above the axis) still sees the floor
    # ~140 m away; a ray 26° above the axis (v = −100) points above the horizon.
    assert np.linalg.norm(m.image_to_ground([[360.0, 0.0]])) > 100
    assert np.isnan(m.image_to_ground([[360.0, -100.0]])).all()
    assert np.isnan(m.world_to_image([[1.0, -20.0]])).all()  # behind the camera


def test_boxes_map_their_bottom_centre() -> None:
    boxes = np.array([[350.0, 200.0, 20.0, 88.0]])
    np.testing.assert_allclose(box_bottom_centres(boxes), [[360.0, 288.0]])
    m = GroundPlaneMapper(_look_down(3.0))
    np.testing.assert_allclose(m.boxes_to_ground(boxes), [[0.0, 0.0]], atol=1e-12)


def test_rejects_non_rotation() -> None:
    cal = _look_down(3.0)
    cal["R"] = [[2, 0, 0], [0, 1, 0], [0, 0, 1]]
    with pytest.raises(ValueError):
        GroundPlaneMapper(cal)


def test_median_smoothing_removes_spikes_and_keeps_ramps() -> None:
    t = np.arange(30, dtype=float)
    track = np.stack([0.1 * t, np.zeros(30)], 1)
    spiky = track.copy()
    spiky[[7, 19], 1] = 5.0
    out = smooth_track(spiky, size=5)
    np.testing.assert_allclose(out, track, atol=1e-12)
    with pytest.raises(ValueError):
        smooth_track(track, size=4)


def test_away_offsets_shrink_for_people_moving_away_from_the_camera() -> None:
    from pipeline.video.ground_plane import away_offsets

    frames = np.arange(50)
    # stands at (10, 0) for 10 frames, walks away (+x) at 1 m/s for 20, stops, then walks
    # across (+y) for 10 frames; the camera is above the origin
    x = np.concatenate([np.full(10, 10.0), 10.0 + np.arange(1, 21) / 25.0, np.full(10, 10.8),
                        np.full(10, 10.8)])  # fmt: skip
    y = np.concatenate([np.zeros(40), np.arange(1, 11) / 25.0])
    xy = np.stack([x, y], axis=1)
    d = away_offsets(frames, xy, [0.0, 0.0, 5.0], base_m=0.2, facing_away_m=0.08, fps=25.0)
    size = np.linalg.norm(d, axis=1)
    away = xy / np.linalg.norm(xy, axis=1, keepdims=True)
    assert np.allclose(d, away * size[:, None])  # always away from the camera
    assert np.allclose(size[:3], 0.2)  # before any motion: across
    assert np.allclose(size[15:30], 0.12)  # walking straight away: 0.2 − 0.08
    assert np.allclose(size[33:37], 0.12)  # stopped: keeps facing away
    assert size[-1] == pytest.approx(0.2, abs=0.005)  # walking across (cos ≈ 0.04)
    plain = away_offsets(frames, xy, [0.0, 0.0, 5.0], base_m=0.2)
    assert np.allclose(np.linalg.norm(plain, axis=1), 0.2)


def test_pixels_map_onto_a_raised_plane() -> None:
    # A world point at height z projects to a pixel whose ray meets the plane z there.
    m = GroundPlaneMapper(_oblique())
    pts = np.array([[0.5, 3.0, 0.1], [-1.0, 6.0, 0.3]])
    px = m.world_to_image(pts)
    for p, q in zip(pts, px, strict=True):
        np.testing.assert_allclose(m.image_to_ground([q], z=p[2])[0], p[:2], atol=1e-6)
    # on the floor the same ray lands farther from the camera, by z · d / (h − z)
    far = m.image_to_ground(px[:1])[0]
    d = np.hypot(*(pts[0, :2] - m.centre[:2]))
    assert np.hypot(*(far - pts[0, :2])) == pytest.approx(0.1 * d / (4.0 - 0.1), rel=1e-6)
