"""The behaviour library on tiny timelines with closed-form motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scenarios.behaviours import compile_scenario
from scenarios.spec import spec_from_dict


def _compile(spec_dict, seed: int = 0, jitter: bool = False):
    spec = spec_from_dict(spec_dict)
    return spec, compile_scenario(spec, np.random.default_rng(seed), jitter=jitter)


def test_walk_speed_and_timing(base_spec):
    _, c = _compile(base_spec)
    tr = c.tracks[1]
    # enter at t=1 at (-4, 0), walk 4 m at 1 m/s -> arrives at t=5
    assert tr.t_enter == 1.0
    np.testing.assert_allclose(
        tr.position(np.array([1.0, 3.0, 5.0])), [[-4, 0], [-2, 0], [0, 0]], atol=1e-6
    )
    # set down takes 1 s (5..6), stand 2 s (6..8), leave 4.5 m at 1 m/s -> exit at 12.5
    assert tr.t_exit == pytest.approx(12.5)
    ev = c.luggage_events[0]
    assert (ev.kind, ev.t, ev.xy) == ("set_down", pytest.approx(6.0), (0.5, 0.0))
    labels = [a[2] for a in tr.activities]
    assert labels == ["walk", "set_down", "stand", "leave"]


def test_heading_follows_motion_and_faces_luggage(base_spec):
    _, c = _compile(base_spec)
    tr = c.tracks[1]
    h = tr.heading(np.array([3.0, 5.5, 10.0]), 0.04)
    assert h[0] == pytest.approx(0.0, abs=1e-6)  # walking +x
    assert h[1] == pytest.approx(0.0, abs=1e-6)  # facing the bag at +x while setting down
    assert abs(h[2]) == pytest.approx(math.pi, abs=1e-6)  # leaving towards -x


def test_meet_stops_at_distance(base_spec):
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [0.0, 4.0], "at": 0.0}},
                {"meet": {"actor": 1, "distance": 1.5, "speed": 1.0, "at": 6.0}},
            ],
        }
    )
    _, c = _compile(base_spec)
    p2 = c.tracks[2].position(np.array([20.0]))[0]
    p1 = c.tracks[1].position(np.array([6.0]))[0]
    assert math.dist(p1, p2) == pytest.approx(1.5)


def test_walk_with_keeps_offset_and_leaves_together(base_spec):
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [-4.0, 0.7], "at": 1.0}},
                {"walk_with": {"actor": 1, "offset": [0.0, 0.7]}},
            ],
        }
    )
    _, c = _compile(base_spec)
    t = np.array([3.0, 4.0])
    d = c.tracks[2].position(t) - c.tracks[1].position(t)
    np.testing.assert_allclose(d, [[0.0, 0.7], [0.0, 0.7]], atol=1e-6)
    assert c.tracks[2].t_exit == c.tracks[1].t_exit


def test_wander_stays_in_area_and_is_seeded(base_spec):
    base_spec["actors"][0]["timeline"].insert(
        4, {"wander": {"area": [-2.0, -2.0, 1.0, 1.0], "duration": 30.0}}
    )
    base_spec["duration"] = 60
    _, a = _compile(base_spec, seed=3)
    _, b = _compile(base_spec, seed=3)
    _, c = _compile(base_spec, seed=4)
    ka, kb, kc = (np.asarray(x.tracks[1].key_xy) for x in (a, b, c))
    np.testing.assert_array_equal(ka, kb)
    assert ka.shape != kc.shape or not np.allclose(ka, kc)
    wander = [k for k, (t0, _t1, lab) in enumerate(a.tracks[1].activities) if lab == "wander"]
    assert wander
    assert (ka[:, 0] >= -4.5 - 1e-9).all() and (ka[:, 0] <= 1.0 + 1e-9).all()
    assert (ka[:, 1] >= -2.0 - 1e-9).all() and (ka[:, 1] <= 1.0 + 1e-9).all()


def test_pick_up_requires_bag_on_floor(base_spec):
    from contracts.errors import VigilError

    base_spec["actors"][0]["timeline"].insert(2, {"pick_up": {"luggage": 101}})
    with pytest.raises(VigilError, match="not on the floor"):
        _compile(base_spec)


def test_jitter_moves_waypoints_only_when_enabled(base_spec):
    _, a = _compile(base_spec, seed=1, jitter=False)
    _, b = _compile(base_spec, seed=1, jitter=True)
    assert a.tracks[1].key_xy[0] == (-4.0, 0.0)
    assert b.tracks[1].key_xy[0] != (-4.0, 0.0)
