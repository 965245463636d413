"""The opt-in ``fast`` render profile (sim/render_fast.py) against the default one, on a
160×128 camera, and the profile's plumbing (manifest, cache key, bad names)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from contracts.errors import VigilError
from sim.camera import PinholeCamera


def _small(base_spec: dict, shadows: bool = True):
    from scenarios.spec import spec_from_dict

    base_spec["sensors"]["cameras"][0].update({"width": 160, "height": 128, "fx": 150, "fy": 150})
    if not shadows:
        base_spec.setdefault("lighting", {})["shadow_strength"] = 0.0
    return spec_from_dict(base_spec)


def _states(sim, times: tuple[float, ...]):
    want = {round(t * sim.spec.tick_hz) for t in times}
    return [s for s in sim.ticks() if s.tick in want]


@pytest.fixture(scope="module")
def renderers():
    """(states at 2.0 s and 6.5 s, default renderer, fast renderer) of the small scene,
    without noise; one pair for the module (each renderer starts a GL context)."""
    import copy

    from sim.render import CameraRenderer
    from sim.render_fast import FastCameraRenderer
    from sim.simulate import Simulation
    from tests.conftest import BASE

    spec = _small(copy.deepcopy(BASE))
    sim = Simulation(spec, seed=0, duration=7.0)
    cam = PinholeCamera.from_spec(spec.sensors.cameras[0])
    states = _states(sim, (2.0, 6.5))
    rd = CameraRenderer(cam, sim, noise_sigma=0.0)
    rf = FastCameraRenderer(cam, sim, noise_sigma=0.0)
    try:
        yield states, rd, rf
    finally:
        rf.close()
        rd.close()


@pytest.mark.render
def test_fast_masks_agree_with_default_and_bag_takes_carrier_id(renderers):
    """Per object, the fast mask covers the default's pixels (IoU ≥ 0.9); a carried bag
    is in its carrier's id, a set-down one in its own; the images differ little."""
    states, rd, rf = renderers
    frames = [(s, rd.render(s, s.tick), rf.render(s, s.tick)) for s in states]
    carried_seen = down_seen = False
    for s, a, b in frames:
        ids = set(np.unique(a.mask)) - {0}
        assert ids and ids == set(np.unique(b.mask)) - {0}
        for i in ids:
            ma, mb = a.mask == i, b.mask == i
            assert (ma & mb).sum() / (ma | mb).sum() >= 0.9
        for lg in s.luggage:
            if lg.carried_by is not None:
                carried_seen = True
                assert lg.id not in ids
            else:
                down_seen = down_seen or lg.id in ids
        assert np.abs(a.rgb.astype(int) - b.rgb.astype(int)).mean() < 3.0
    assert carried_seen and down_seen


@pytest.mark.render
def test_fast_mask_is_where_the_image_shows_people(renderers):
    """Without shadows or noise, every pixel the fast frame changes from the static
    image is in its mask (truth from the same pass as the image)."""
    states, _, r = renderers
    s, strength = states[0], r.shadow_strength
    r.shadow_strength = 0.0  # the people's shadows off (the static image keeps its own)
    try:
        fr = r.render(s, s.tick)
    finally:
        r.shadow_strength = strength
    changed = (fr.rgb != r.bg_rgb).any(axis=2)
    assert changed.sum() > 30
    assert not (changed & (fr.mask == 0)).any()
    assert changed[fr.mask > 0].mean() > 0.9


def test_mask_boxes_equal_per_id_scan():
    from sim.camera_job import _mask_boxes

    rng = np.random.default_rng(5)
    mask = np.zeros((40, 50), np.uint16)
    for i in (3, 7, 300):
        y, x = rng.integers(0, 30), rng.integers(0, 40)
        mask[y : y + rng.integers(1, 10), x : x + rng.integers(1, 10)] = i
    boxes = _mask_boxes(mask)
    assert set(boxes) == set(np.unique(mask)) - {0}
    for i, box in boxes.items():
        ys, xs = np.nonzero(mask == i)
        assert box == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
    assert _mask_boxes(np.zeros((4, 4), np.uint16)) == {}


def test_cache_key_keeps_default_and_separates_fast():
    from bench.suite import dataset_key

    args = ({"name": "x"}, 1, 2.0, True, "v")
    assert dataset_key(*args) == dataset_key(*args, render_profile="default")
    assert dataset_key(*args) != dataset_key(*args, render_profile="fast")


def test_unknown_profile_is_refused(base_spec, tmp_path):
    from sim.generate import generate
    from sim.render_fast import make_renderer

    with pytest.raises(VigilError, match="render profile"):
        make_renderer("quick", None, None)
    with pytest.raises(VigilError, match="render profile") as e:
        generate(_small(base_spec), tmp_path / "ds", render_profile="quick")
    assert e.value.field == "render_profile"


@pytest.mark.render
def test_manifest_records_fast_profile(base_spec, tmp_path):
    from sim.generate import generate

    spec = _small(base_spec)
    path, _ = generate(spec, tmp_path / "ds", seed=0, duration=0.1, render_profile="fast")
    man = json.loads((path / "manifest.json").read_text())
    assert man["render_profile"] == "fast"
    assert all(s.get("render_profile") == "fast" for s in man["sensors"] if s["type"] == "camera")
