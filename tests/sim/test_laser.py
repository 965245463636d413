"""Lasers: per-beam truth on hand-placed bodies, casters agree, REP-117 encoding, chunks."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from scenarios.spec import spec_from_dict
from sim.generate import generate
from sim.laser import LaserModel, encode_ranges, read_scans
from sim.simulate import Simulation

ROOM: dict = {
    "name": "laser-room",
    "description": "an empty room with one laser at the origin",
    "duration": 1.0,
    "tick_hz": 20,
    "environment": {"name": "room", "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5}},
    "sensors": {"lasers": [{"name": "las", "position": [0.0, 0.0], "height": 0.905, "yaw_deg": 0}]},
}


def _person(pid: int, at: list[float], face: list[float], posture: str = "stand") -> dict:
    step = {"duration": 5.0, "face": face}
    return {
        "id": pid,
        "height": 1.75,
        "build": 1.0,
        "timeline": [{"enter": {"point": at}}, {posture: step}],
    }


@pytest.mark.parametrize("caster", ["pybullet", "analytic"])
def test_person_at_known_range_and_bearing(tmp_path, caster):
    d = copy.deepcopy(ROOM)
    d["actors"] = [_person(7, [3.0, 0.0], [0.0, 0.0])]
    ds, summary = generate(spec_from_dict(d), tmp_path / "ds", render=False, laser_caster=caster)
    sc = read_scans(ds, "las")
    meta = json.loads((ds / "las" / "meta.json").read_text())
    assert meta["n_beams"] == 361 and sc["ranges"].shape == (11, 361)
    bearings = meta["angle_min"] + np.arange(361) * meta["angle_increment"]
    near = np.abs(bearings) < math.radians(0.6)
    half_depth = 0.12  # pelvis ellipsoid half-depth (height 1.75, build 1.0) at its centre
    assert (sc["hit_id"][:, near] == 7).all()
    np.testing.assert_allclose(sc["true_range"][:, near], 3.0 - half_depth, atol=0.012)
    r = sc["ranges"][:, near]
    ok = np.isfinite(r)
    assert np.abs(r[ok] - (3.0 - half_depth)).max() < 0.07  # 1 cm noise, ≤ 7 σ
    # beams that miss the body reach the walls (background, id 0)
    assert (sc["hit_id"][:, np.abs(bearings) > math.radians(15)] == 0).all()
    assert summary["laser_rays"] == 11 * 361


def test_seated_person_is_seen_at_waist_height(tmp_path):
    d = copy.deepcopy(ROOM)
    d["sensors"]["lasers"][0]["height"] = 0.85
    d["actors"] = [_person(5, [2.0, 0.0], [3.0, 0.0], "sit")]
    ds, _ = generate(spec_from_dict(d), tmp_path / "ds", render=False, laser_caster="analytic")
    sc = read_scans(ds, "las")
    front = sc["hit_id"][:, 180]
    assert (front == 5).all()
    # the seated torso (centre ≈ 0.79 m) is hit on its back, ~0.12 m before its centre
    assert 1.82 < float(sc["true_range"][0, 180]) < 1.92


def test_casters_agree_ray_for_ray(tmp_path):
    d = copy.deepcopy(ROOM)
    d["duration"] = 3.0
    d["environment"]["props"] = [
        {
            "kind": "chair",
            "center": [1.5, 1.5],
            "size": [0.45, 0.45, 0.45],
            "legs": True,
            "backrest_m": 0.45,
            "solid": False,
        },
        {"kind": "pillar", "center": [-2.0, 2.0], "size": [0.4, 0.4, 3.0]},
    ]
    d["sensors"]["lasers"] = [
        {"name": "a", "position": [-4.8, 0.0], "height": 0.85, "yaw_deg": 0},
        {"name": "b", "position": [4.8, 0.5], "height": 0.95, "yaw_deg": 180},
    ]
    d["actors"] = [
        {"id": 1, "timeline": [{"enter": {"point": [-3, -2]}}, {"walk": {"to": [[3, 2]]}}]},
        {"id": 2, "timeline": [{"enter": {"point": [2, -3]}}, {"walk": {"to": [[-2, 3]]}}]},
        _person(3, [1.5, 1.5], [3.0, 1.5], "sit"),
    ]
    spec = spec_from_dict(d)
    out = {}
    for c in ("pybullet", "analytic"):
        ds, _ = generate(spec, tmp_path / c, render=False, laser_caster=c)
        out[c] = {n: read_scans(ds, n) for n in ("a", "b")}
    for n in ("a", "b"):
        pa, an = out["pybullet"][n], out["analytic"][n]
        agree = (pa["hit_id"] == an["hit_id"]).mean()
        assert agree > 0.99, (n, agree)
        assert (an["hit_id"] > 0).sum() > 50
        both = (pa["hit_id"] == an["hit_id"]) & np.isfinite(pa["true_range"])
        diff = np.abs(pa["true_range"] - an["true_range"])[both]
        assert np.median(diff) < 0.003 and np.percentile(diff, 99) < 0.03
        # same noise stream: readings differ only by the geometry
        assert np.array_equal(np.isnan(pa["ranges"]), np.isnan(an["ranges"]))


def test_rep117_encoding():
    m = LaserModel("x", 0, 0, 0.9, 0, -math.pi / 2, math.radians(0.5), 6, 0.05, 30.0, 10, 0.0, 0.0)
    true = np.array([np.inf, 0.01, 5.0, 29.99, 30.5, 1.0])
    r = encode_ranges(true, m, np.random.default_rng(0))
    assert r.dtype == np.float32
    assert r[0] == np.inf and r[1] == -np.inf and r[2] == 5.0 and r[4] == np.inf
    m2 = LaserModel("x", 0, 0, 0.9, 0, 0, 0.01, 6, 0.05, 30.0, 10, 0.01, 0.5)
    r2 = encode_ranges(
        np.full(6000, 5.0),
        m2.__class__(**{**m2.__dict__, "n_beams": 6000}),
        np.random.default_rng(1),
    )
    assert 0.45 < np.isnan(r2).mean() < 0.55
    assert abs(np.nanstd(r2) - 0.01) < 0.001


def test_chunks_keep_memory_flat_and_read_back(tmp_path):
    from sim.dataset import DatasetWriter
    from sim.laser import LaserRig
    from sim.sensors import combine_needs

    d = copy.deepcopy(ROOM)
    d["duration"] = 2.0
    d["actors"] = [_person(7, [3.0, 0.0], [0.0, 0.0])]
    spec = spec_from_dict(d)
    rig = LaserRig(spec, 0, caster="analytic", chunk_scans=4)
    sim = Simulation(spec, needs=combine_needs([rig.needs()]))
    with DatasetWriter(tmp_path / "ds") as w:
        rig.start(sim, w)
        for st in sim.ticks():
            rig.on_tick(st)
        rig.finish(w)
        w.commit({})
    meta = json.loads((tmp_path / "ds" / "las" / "meta.json").read_text())
    assert [c["n_scans"] for c in meta["chunks"]] == [4, 4, 4, 4, 4, 1]
    sc = read_scans(tmp_path / "ds", "las")
    np.testing.assert_allclose(sc["t"], np.arange(21) * 0.1)


def test_laser_world_pose_and_points():
    from scenarios.spec import Laser

    m = LaserModel.from_spec(Laser(name="l", position=(1.0, 2.0), yaw_deg=90, fov_deg=360))
    assert m.n_beams == 720
    pts = m.to_world(np.full(720, 2.0))
    np.testing.assert_allclose(pts[360], [1.0, 4.0], atol=1e-9)  # bearing 0 = world +y
