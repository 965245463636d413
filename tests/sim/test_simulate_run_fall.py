"""The simulation animates `run` and `fall` steps: longer strides only while running, a
fallen person's posed body lies on the floor."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from scenarios.spec import spec_from_dict
from sim.mannequin import stride_scale
from sim.simulate import Simulation


def _scene(base_spec, timeline):
    s = copy.deepcopy(base_spec)
    s["luggage"] = []
    s["duration"] = 12.0
    s["actors"] = [{"id": 1, "timeline": timeline}]
    return spec_from_dict(s)


def test_strides_lengthen_only_while_running(base_spec):
    spec = _scene(
        base_spec,
        [
            {"enter": {"point": [-4.5, -2.0], "at": 0.0, "heading_deg": 0}},
            {"walk": {"to": [[-2.0, -2.0]], "speed": 1.25}},  # 0–2 s
            {"run": {"to": [[4.0, -2.0]], "speed": 3.0}},  # 2–4 s
        ],
    )
    sim = Simulation(spec, seed=0, pose_people=False)
    plan = sim.plans[1]
    t = sim.tick_times(plan.k0, plan.k1)
    rate = np.gradient(plan.phase) / np.maximum(np.gradient(plan.xy[:, 0]), 1e-9)  # rad/m
    walk, run = rate[(t > 0.5) & (t < 1.5)], rate[(t > 2.5) & (t < 3.5)]
    assert np.allclose(walk, walk[0]) and np.allclose(run, run[0])
    assert walk[0] / run[0] == pytest.approx(float(stride_scale(np.array([3.0]))[0]), rel=1e-6)


def test_a_fallen_person_is_posed_lying_on_the_floor(base_spec):
    spec = _scene(
        base_spec,
        [
            {"enter": {"point": [0.0, 0.0], "at": 0.0}},
            {"fall": {"at": 1.0, "fall_s": 1.0, "duration": 3.0}},  # down 1–2 s, lies 2–5 s
        ],
    )
    sim = Simulation(spec, seed=0, duration=7.0, pose_people=True)
    tops = {}
    for state in sim.ticks():
        (p,) = state.persons
        tops[round(state.t, 2)] = (p.posture, float(p.poses[:, 2, 3].max()))
    assert tops[0.52][0] == "stand" and tops[0.52][1] > 1.3
    assert tops[1.52][0] == "fall" and 0.3 < tops[1.52][1] < tops[0.52][1]
    assert tops[3.0][0] == "lie" and tops[3.0][1] < 0.3  # part centres all low
    assert tops[6.0][0] == "get_up" and tops[6.0][1] > tops[3.0][1]
