"""Varied look, scene dressing, light drift and camera jitter: closed-form checks and a few
tiny renders (160×128) of the conftest scene."""

from __future__ import annotations

import copy
import hashlib

import numpy as np
import pytest

from scenarios.spec import spec_from_dict
from sim.look import Drift, Jitter, Wave, shift_image, sun_level

#: sha256 of three frames (rgb + mask) of the conftest BASE scene, plain look, seed 0,
#: noise seed 3, ticks 60/100/140 — computed on main (2f7b926) before the varied look
PLAIN_HASH = "8bec9f7b8891d18a540d6b200c4292ad62fd03972a6cf3d3568dad15ceb1d469"


_CACHE: dict[str, dict[int, object]] = {}


def _render(data: dict, ticks: tuple[int, ...], seed: int = 0) -> dict[int, object]:
    """Frames ``ticks`` of spec ``data`` (noise seed 3), each with its jitter ``shift`` and
    its box-truth ``rows``; cached per (spec, ticks, seed): a renderer costs ≈ 0.4 s."""
    import json

    from contracts import schemas
    from sim.camera import PinholeCamera
    from sim.camera_job import box_truth
    from sim.render import CameraRenderer
    from sim.simulate import Simulation

    key = json.dumps([data, ticks, seed], sort_keys=True)
    if key in _CACHE:
        return _CACHE[key]
    spec = spec_from_dict(data)
    sim = Simulation(spec, seed=seed, duration=max(ticks) / 25 + 0.5)
    cs = spec.sensors.cameras[0]
    cam = PinholeCamera.from_spec(cs)
    r = CameraRenderer(cam, sim, noise_sigma=cs.noise_sigma, noise_seed=3)
    out = {}
    try:
        for s in sim.ticks():
            if s.tick in ticks:
                fr = out[s.tick] = r.render(s, s.tick, with_mask=True)
                fr.shift = r.image_shift(s.tick)  # type: ignore[attr-defined]
                fr.rows = {f: [] for f in schemas.BOX_FIELDS}  # type: ignore[attr-defined]
                box_truth(cam, r, s, s.tick, fr.mask, fr.rows)  # type: ignore[attr-defined]
    finally:
        r.close()
    _CACHE[key] = out
    return out


def _digest(frames: dict[int, object]) -> str:
    h = hashlib.sha256()
    for k in sorted(frames):
        h.update(frames[k].rgb.tobytes())  # type: ignore[attr-defined]
        h.update(frames[k].mask.tobytes())  # type: ignore[attr-defined]
    return h.hexdigest()


def test_wave_jitter_drift_sun_are_bounded_and_seeded():
    w = Wave(4, 1, 10.0)
    v = np.array([w(t) for t in np.linspace(0, 60, 301)])
    assert np.abs(v).max() <= 1.0 and v.std() > 0.1
    assert [Wave(4, 1, 10.0)(t) for t in (0.0, 7.3)] == [w(0.0), w(7.3)]
    j = Jitter(2.0, 9)
    offs = np.array([j.offset(k / 25) for k in range(250)])
    assert np.abs(offs).max() <= 2 and len({tuple(o) for o in offs}) > 3
    assert Jitter(0.0, 9).offset(1.0) == (0, 0)

    class D:
        exposure, white_balance, period_s = 0.1, 0.05, 20.0

    g = np.array([Drift(D, 1).gains(t) for t in np.linspace(0, 100, 201)])
    assert g.min() >= 0.9 * 0.95 - 1e-9 and g.max() <= 1.1 * 1.05 + 1e-9
    assert Drift(D, 1).lut(3.0).shape == (256, 1, 3)

    class P:
        strength, flicker, period_s = 0.5, 0.6, 25.0

    lv = [sun_level(P, 2, 0, t) for t in np.linspace(0, 100, 101)]
    assert min(lv) >= 0.5 * 0.4 - 1e-9 and max(lv) <= 0.5 + 1e-9


def test_shift_image_moves_pixels_exactly():
    img = np.arange(5 * 6, dtype=np.uint16).reshape(5, 6)
    s = shift_image(img, 2, -1, fill_edge=False)
    assert (s[:4, 2:] == img[1:, :4]).all() and (s[:, :2] == 0).all() and (s[4] == 0).all()
    e = shift_image(img, -1, 1, fill_edge=True)
    assert (e[1:, :5] == img[:4, 1:]).all() and (e[0] == e[1]).all() and (e[:, 5] == e[:, 4]).all()


def test_plain_look_is_unchanged(base_spec):
    assert _digest(_render(base_spec, (60, 100, 140))) == PLAIN_HASH


def _varied(base_spec: dict) -> dict:
    base_spec["appearance"] = {"style": "varied", "accessories": 1.0}
    base_spec["luggage"][0]["carry"] = "hand"
    return base_spec


def test_carried_bag_is_in_its_carrier_mask_and_its_own_once_set_down(base_spec):
    frames = _render(_varied(base_spec), (60, 200), seed=1)
    carried, down = frames[60].mask, frames[200].mask  # type: ignore[attr-defined]
    # the bag in hand and the person's own bag take the carrier's id
    assert set(np.unique(carried).tolist()) == {0, 1}
    assert 101 in set(np.unique(down).tolist())  # set down: the bag's own id
    rows = frames[60].rows  # type: ignore[attr-defined]
    assert rows["id"] == [1] and rows["type"] == ["person"]


def test_varied_look_is_seeded_and_textured(base_spec):
    a = _render(_varied(copy.deepcopy(base_spec)), (60, 200), seed=1)
    b = _render(_varied(copy.deepcopy(base_spec)), (60,), seed=1)
    c = _render(_varied(copy.deepcopy(base_spec)), (60,), seed=2)
    assert _digest({60: a[60]}) == _digest(b)  # same scenario and seed: same bytes
    assert _digest(b) != _digest(c)
    m = a[60].mask  # type: ignore[attr-defined]
    px = a[60].rgb[m == 1]  # type: ignore[attr-defined]
    assert len(np.unique(px // 16, axis=0)) > 8  # textured, not a few flat colours


def test_glass_hides_nothing_in_the_truth(base_spec):
    # tall enough that its top rail passes above the sight lines to the person
    pane = {"kind": "glass_panel", "center": [-2.0, -1.2], "size": [3.0, 0.06, 4.0]}
    glazed = copy.deepcopy(base_spec)
    glazed["environment"]["props"].append(pane)
    plain = _render(base_spec, (60, 100, 140))[60]
    seen = _render(glazed, (60,))[60]
    person = plain.mask == 1  # type: ignore[attr-defined]
    assert person.sum() > 50
    assert (seen.mask == plain.mask).all()  # type: ignore[attr-defined]
    # the person is behind the pane: tinted, not hidden
    diff = np.abs(seen.rgb.astype(int) - plain.rgb.astype(int)).sum(2)  # type: ignore[attr-defined]
    assert np.median(diff[person]) > 6


def test_jitter_moves_image_mask_and_boxes_together(base_spec):
    ticks = (60, 100, 140)
    fixed = _render(copy.deepcopy(base_spec), ticks)
    shaken = copy.deepcopy(base_spec)
    shaken["scene"] = {"camera_jitter_px": 3.0}
    moved = _render(shaken, ticks)
    assert any(moved[k].shift != (0, 0) for k in ticks)  # type: ignore[attr-defined]
    for k in ticks:
        dx, dy = moved[k].shift  # type: ignore[attr-defined]
        expected = shift_image(fixed[k].mask, dx, dy, fill_edge=False)  # type: ignore[attr-defined]
        assert (moved[k].mask == expected).all()  # type: ignore[attr-defined]
        # the projected full-extent box moves with the image: it still holds the mask
        rows, m = moved[k].rows, moved[k].mask  # type: ignore[attr-defined]
        ys, xs = np.nonzero(m == 1)
        i = rows["id"].index(1)
        assert rows["full_x0"][i] <= xs.min() + 1 and rows["full_x1"][i] >= xs.max()
        assert rows["full_y0"][i] <= ys.min() + 1 and rows["full_y1"][i] >= ys.max()
        assert (rows["vis_x0"][i], rows["vis_y0"][i]) == (xs.min(), ys.min())
        f0 = fixed[k].rows  # type: ignore[attr-defined]
        assert rows["full_x0"][i] == pytest.approx(max(0.0, f0["full_x0"][i] + dx), abs=1e-3)
