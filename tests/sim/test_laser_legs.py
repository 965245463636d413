"""A leg-level laser (0.3 m, ``bench.variants.LEG_LEVEL_HEIGHT_M``) sees two legs per person."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bench.variants import LEG_LEVEL_HEIGHT_M, apply_knobs
from scenarios.spec import spec_from_dict
from sim.generate import generate
from sim.laser import read_scans

ROOM: dict = {
    "name": "leg-room",
    "description": "one laser, one person",
    "duration": 2.0,
    "tick_hz": 20,
    "environment": {"name": "room", "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5}},
    "sensors": {"lasers": [{"name": "las", "position": [-4.8, 0.0], "height": 0.9}]},
}


def _runs(hit: np.ndarray, pid: int) -> int:
    """Number of separate runs of consecutive beams that hit ``pid`` in one scan."""
    on = np.r_[False, hit == pid, False]
    return int((np.diff(on.astype(int)) == 1).sum())


def _scans(tmp_path, caster: str, height: float, actor: dict) -> dict[str, np.ndarray]:
    d = copy.deepcopy(ROOM)
    d["actors"] = [actor]
    spec = apply_knobs(spec_from_dict(d), {"laser_height": height})
    assert spec.sensors.lasers[0].height == height
    ds, _ = generate(spec, tmp_path / f"{caster}-{height}", render=False, laser_caster=caster)
    return read_scans(ds, "las")


@pytest.mark.parametrize("caster", ["analytic", "pybullet"])
def test_standing_person_two_legs_at_leg_level_one_body_at_waist(tmp_path, caster):
    # standing 2.3 m in front of the laser, facing it: shins 0.18 m apart, 0.11 m thick
    stand = {"id": 7, "height": 1.75, "build": 1.0, "timeline": [{"enter": {"point": [-2.5, 0.0]}},
             {"stand": {"duration": 5.0, "face": [-4.8, 0.0]}}]}  # fmt: skip
    legs = _scans(tmp_path, caster, LEG_LEVEL_HEIGHT_M, stand)
    assert all(_runs(h, 7) == 2 for h in legs["hit_id"])
    gap = np.flatnonzero(legs["hit_id"][0] == 7)
    between = legs["hit_id"][0][gap[0] : gap[-1] + 1]
    assert (between == 0).sum() >= 2  # beams pass between the legs to the wall
    np.testing.assert_allclose(legs["true_range"][0][gap].min(), 2.3 - 0.054, atol=0.01)
    centre = len(between) // 2 + gap[0]  # the beam at the person's centre line
    assert (legs["hit_id"][:, centre] == 0).all()  # passes between the legs
    waist = _scans(tmp_path, caster, 0.9, stand)
    assert (waist["hit_id"][:, centre] == 7).all()  # at waist height it hits the pelvis


def test_walker_crossing_the_beams_shows_two_legs_most_of_the_stride(tmp_path):
    walk = {"id": 8, "timeline": [{"enter": {"point": [-2.0, -3.0]}},
                                  {"walk": {"to": [[-2.0, 3.0]], "speed": 1.3}}]}  # fmt: skip
    sc = _scans(tmp_path, "analytic", LEG_LEVEL_HEIGHT_M, walk)
    runs = np.array([_runs(h, 8) for h in sc["hit_id"]])
    seen = runs > 0
    assert seen.sum() >= 5 and (runs[seen] <= 2).all()
    assert (runs[seen] == 2).mean() >= 0.5  # legs apart except around mid-stance
