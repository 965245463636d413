"""walk_with ends and splits, run and fall, on tiny timelines with closed-form motion."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.behaviours import compile_scenario
from scenarios.models import RUN_MIN_SPEED
from scenarios.spec import spec_from_dict


def _compile(spec_dict, seed: int = 0, jitter: bool = False):
    spec = spec_from_dict(spec_dict)
    return compile_scenario(spec, np.random.default_rng(seed), jitter=jitter)


def _pair(base_spec, end: dict, then: list | None = None):
    """Leader 1 walks +x from (-4, 0) at 1 m/s from t = 1 s (base timeline); companion 2
    starts beside it (0.7 m to its left) and walks with it until ``end``."""
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [-4.0, 0.7], "at": 1.0}},
                {"walk_with": {"actor": 1, **end}},
                *(then or []),
            ],
        }
    )
    return _compile(base_spec)


def test_walk_with_until_a_point_ends_beside_the_leader_there(base_spec):
    c = _pair(base_spec, {"until_at": [-1.0, 0.0], "radius": 0.3})
    tr = c.tracks[2]
    # the leader passes (-1, 0) at t = 4 s: the group walk ends there, the companion
    # stands at its place beside the leader and stays
    t_end = tr.interactions[0][1]
    assert t_end == pytest.approx(4.0, abs=0.05)
    np.testing.assert_allclose(tr.position(np.array([t_end, 15.0])), [[-1.0, 0.7]] * 2, atol=0.06)
    assert tr.t_exit == math.inf  # the leader leaves at 12.5 s, the companion does not


def test_walk_with_split_goes_separate_ways(base_spec):
    c = _pair(
        base_spec,
        {"duration": 2.0},
        [{"walk": {"to": [[-2.0, 4.0]], "speed": 1.0}}, {"leave": {"via": [[-2.0, 4.8]]}}],
    )
    l1, l2 = c.tracks[1], c.tracks[2]
    # together until 3 s (leader at (-2, 0), companion at (-2, 0.7)), then 3.3 m north
    np.testing.assert_allclose(l2.position(np.array([3.0])), [[-2.0, 0.7]], atol=1e-6)
    np.testing.assert_allclose(l2.position(np.array([6.3])), [[-2.0, 4.0]], atol=1e-6)
    assert [i[2:] for i in l2.interactions] == [("walking_together", 1)]
    assert l2.interactions[0][1] == pytest.approx(3.0)
    d = np.hypot(*(l1.position(np.array([5.0])) - l2.position(np.array([5.0])))[0])
    assert d > 2.0  # apart after the split
    assert l2.t_exit == pytest.approx(6.3 + 0.8 / 1.3)  # leave at the default 1.3 m/s


def test_walk_with_until_a_time_and_only_one_end(base_spec):
    c = _pair(copy.deepcopy(base_spec), {"until": 2.5})
    assert c.tracks[2].interactions[0][1] == pytest.approx(2.5)
    with pytest.raises(VigilError, match="give at most one end, not duration and until_at"):
        _pair(base_spec, {"duration": 1.0, "until_at": [0.0, 0.0]})


def test_walk_with_a_point_the_leader_never_reaches(base_spec):
    with pytest.raises(VigilError, match=r"actor 1 never comes within 0.5 m of \(0.00, 3.00\)"):
        _pair(base_spec, {"until_at": [0.0, 3.0]})


def test_run_speed_and_its_floor(base_spec):
    base_spec["actors"][0]["timeline"][1] = {"run": {"to": [[0.0, 0.0]], "speed": 3.0}}
    tr = _compile(base_spec).tracks[1]
    # 4 m at 3 m/s from t = 1 s
    np.testing.assert_allclose(
        tr.position(np.array([2.0, 1 + 4 / 3])), [[-1, 0], [0, 0]], atol=1e-6
    )
    assert tr.activities[0] == (1.0, pytest.approx(1 + 4 / 3), "run")
    # per-seed jitter never slows a run below RUN_MIN_SPEED
    base_spec["actors"][0]["timeline"][1] = {"run": {"to": [[0.0, 0.0]], "speed": RUN_MIN_SPEED}}
    base_spec["jitter"] = {"speed_frac": 0.3, "position_m": 0.0, "time_s": 0.0}
    for seed in range(5):
        tr = _compile(base_spec, seed=seed, jitter=True).tracks[1]
        assert 4.0 / (tr.activities[0][1] - tr.activities[0][0]) >= RUN_MIN_SPEED - 1e-9
    base_spec["actors"][0]["timeline"][1] = {"run": {"to": [[0.0, 0.0]], "speed": 2.0}}
    with pytest.raises(VigilError, match=r"greater than or equal to 2\.5"):
        _compile(base_spec)


def test_fall_lie_and_get_up_intervals(base_spec):
    base_spec["actors"][0]["timeline"][3] = {
        "fall": {"duration": 4.0, "fall_s": 1.0, "get_up_s": 2.0}
    }
    tr = _compile(base_spec).tracks[1]
    # set down ends at 6 s: falls 6–7, lies 7–11, gets up 11–13, then leaves
    assert tr.postures == [(6.0, 7.0, "fall"), (7.0, 11.0, "lie"), (11.0, 13.0, "get_up")]
    assert [tr.posture(t) for t in (5.9, 6.5, 9.0, 12.0, 13.5)] == [
        "stand",
        "fall",
        "lie",
        "get_up",
        "stand",
    ]
    assert tr.posture_progress(6.25) == pytest.approx(0.25)
    assert tr.posture_progress(12.5) == pytest.approx(0.75)
    np.testing.assert_allclose(tr.position(np.array([6.0, 12.0])), [[0, 0], [0, 0]])
    assert tr.t_exit == pytest.approx(17.5)


def test_fall_for_the_rest_of_the_scenario_is_the_last_step(base_spec):
    base_spec["actors"][0]["timeline"][3:] = [{"fall": {}}]
    tr = _compile(base_spec).tracks[1]
    assert tr.posture(19.0) == "lie" and tr.activity(19.0) == "lie"
    base_spec["actors"][0]["timeline"].append({"stand": {"duration": 1.0}})
    with pytest.raises(VigilError, match="must be the last step"):
        _compile(base_spec)
