"""Laser-scene specs: new fields' errors, behaviours, population, crowd, truth, determinism."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.behaviours import compile_scenario
from scenarios.registry import resolve
from scenarios.spec import spec_from_dict
from sim.dataset import read_manifest
from sim.generate import generate

ROOM: dict = {
    "name": "laser-room",
    "description": "a room with a laser",
    "duration": 30.0,
    "tick_hz": 20,
    "environment": {"name": "room", "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5}},
    "sensors": {"lasers": [{"name": "las", "position": [-4.9, 0.0]}]},
}


def _with(path: str, value: object) -> dict:
    d = copy.deepcopy(ROOM)
    node = d
    keys = path.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    node[int(last) if last.isdigit() else last] = value
    return d


@pytest.mark.parametrize(
    ("path", "value", "field", "words"),
    [
        ("sensors.lasers.0.position", [0.0, 9.0], "sensors.lasers[0].position", "off the floor"),
        ("sensors.lasers.0.position", [-5.0, 0.0], "sensors.lasers[0].position", "wall"),
        ("sensors.lasers.0.resolution_deg", 0.7, "sensors.lasers[0].resolution_deg", "multiple"),
        ("sensors.lasers.0.rate_hz", 15.0, "sensors.lasers[0].rate_hz", "divide"),
        ("sensors.lasers.0.range_min", 40.0, "sensors.lasers[0].range_min", "less than"),
        ("sensors.lasers.0.fov_deg", 400, "sensors.lasers[0].fov_deg", "less than or equal"),
        ("sensors.lasers.0.dropout_prob", 1.5, "sensors.lasers[0].dropout_prob", "less than"),
        ("sensors.lasers.0.colour", 1, "sensors.lasers[0].colour", "unknown field"),
        ("sensors.laser_caster", "embree", "sensors.laser_caster", "pybullet"),
    ],
)
def test_laser_spec_errors(path, value, field, words):
    with pytest.raises(VigilError) as e:
        spec_from_dict(_with(path, value))
    assert e.value.field == field, e.value.message
    assert words in e.value.problem


def test_laser_name_clash_and_inside_prop():
    d = copy.deepcopy(ROOM)
    d["sensors"]["lasers"].append({"name": "las", "position": [4.9, 0.0]})
    with pytest.raises(VigilError, match="used twice"):
        spec_from_dict(d)
    d = copy.deepcopy(ROOM)
    d["environment"]["props"] = [{"kind": "cabinet", "center": [-4.7, 0.0], "size": [0.6, 1, 2]}]
    with pytest.raises(VigilError, match=r"inside environment.props\[0\]"):
        spec_from_dict(d)


@pytest.mark.parametrize(
    ("prop", "field", "words"),
    [
        ({"kind": "pillar", "legs": True}, "legs", "cannot stand on legs"),
        ({"kind": "desk", "backrest_m": 0.4}, "backrest_m", "only a chair"),
        ({"kind": "desk", "legs": True, "elevation": 0.3}, "elevation", "stands on the floor"),
        ({"kind": "desk", "legs": True, "top_m": 0.2, "size": [1, 1, 0.15]}, "top_m", "thinner"),
    ],
)
def test_furniture_errors(prop, field, words):
    d = copy.deepcopy(ROOM)
    d["environment"]["props"] = [{"center": [0, 0], "size": [1.2, 0.7, 0.75], **prop}]
    with pytest.raises(VigilError) as e:
        spec_from_dict(d)
    assert e.value.field == f"environment.props[0].{field}"
    assert words in e.value.problem


def test_population_errors():
    d = copy.deepcopy(ROOM)
    d["population"] = [
        {"kind": "poisson_routes", "routes": [{"name": "r", "path": [[0, 0], [9, 0]]}]}
    ]
    with pytest.raises(VigilError) as e:
        spec_from_dict(d)
    assert e.value.field == "population[0].routes[0].path[1]"
    d["population"] = [{"kind": "crowds", "routes": []}]
    with pytest.raises(VigilError, match="population"):
        spec_from_dict(d)
    d["population"] = [
        {
            "kind": "desk_workers",
            "count": 3,
            "seats": [{"point": [0, 0], "face": [0, 1]}],
            "doors": [[-4.8, 0]],
            "aisle": [[-3, -3], [3, -3], [3, 3]],
        }
    ]
    with pytest.raises(VigilError, match="only 1 seats"):
        spec_from_dict(d)


def test_furniture_at_laser_height():
    """A 0.9 m laser passes over a desk top (0.75 m) but hits a chair backrest and the
    ping-pong net posts; a 0.5 m laser hits the desk legs."""
    from sim.furniture import furniture_boxes
    from sim.laser_cast import AnalyticCaster

    d = copy.deepcopy(ROOM)
    d["environment"]["props"] = [
        {"kind": "desk", "center": [0.0, 0.0], "size": [1.4, 0.7, 0.75], "legs": True},
        {
            "kind": "chair",
            "center": [0.0, 2.0],
            "size": [0.45, 0.45, 0.45],
            "legs": True,
            "backrest_m": 0.5,
            "solid": False,
        },
    ]
    spec = spec_from_dict(d)
    boxes = furniture_boxes(spec.environment.props[0])
    assert len(boxes) == 5 and abs(boxes[0].center[2] + boxes[0].size[2] / 2 - 0.75) < 1e-9

    from types import SimpleNamespace

    ac = AnalyticCaster(spec, SimpleNamespace(parts={}, luggage_type={}), [0.9])
    ac.prepare(type("S", (), {"persons": [], "luggage": []})())
    dx = np.array([[1.0, 0.0, 0.0]])
    # over the desk top: the beam reaches the far wall (5 m from x = -4)
    dist, _ = ac.cast(np.array([-4.0, 0.0, 0.9]), dx, 30.0)
    assert abs(dist[0] - 9.0) < 1e-9
    # a 0.5 m beam along the row of legs (inset 2 cm, 5 cm square) hits the first leg
    dist, _ = ac.cast(np.array([-4.0, 0.35 - 0.02 - 0.025, 0.5]), dx, 30.0)
    assert abs(dist[0] - (4.0 - 0.7 + 0.02)) < 1e-6
    dist, _ = ac.cast(np.array([-4.0, 2.0, 0.9]), dx, 30.0)  # chair backrest (local -x edge)
    assert abs(dist[0] - (4.0 - 0.225)) < 1e-6


def test_new_behaviours_compile():
    d = copy.deepcopy(ROOM)
    d["actors"] = [
        {
            "id": 1,
            "timeline": [
                {"enter": {"point": [-2.0, 0.0]}},
                {
                    "play_pingpong": {
                        "area": [-2.5, -0.5, -1.5, 0.5],
                        "face": [0, 0],
                        "partner": 2,
                        "duration": 20.0,
                    }
                },
                {"fetch": {"to": [-4.0, 2.0]}},
                {"wait": {"duration": 2.0}},
            ],
        },
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [2.0, 0.0]}},
                {"sit": {"duration": 30.0, "fidget_m": 0.05, "fidget_s": 2.0}},
            ],
        },
        {
            "id": 3,
            "timeline": [
                {"enter": {"point": [-4.0, -3.0]}},
                {"walk": {"to": [[4.0, -3.0]]}},
                {"talk": {"partners": [4], "duration": 5.0}},
            ],
        },
        {
            "id": 4,
            "timeline": [
                {"enter": {"point": [-4.5, -3.0], "at": 1.0}},
                {"follow": {"actor": 3, "distance": 1.5}},
            ],
        },
    ]
    spec = spec_from_dict(d)
    c = compile_scenario(spec, np.random.default_rng(0), jitter=False)
    t1, t2 = c.tracks[1], c.tracks[2]
    labels = [a[2] for a in t1.activities]
    assert labels[:3] == ["play", "fetch", "wait"]
    t0, tp = t1.activities[0][0], t1.activities[0][1]
    assert abs((tp - t0) - 20.0) < 1e-9
    xy = t1.position(np.linspace(t0, tp, 400))
    assert (xy[:, 0] >= -2.5 - 1e-9).all() and (xy[:, 0] <= -1.5 + 1e-9).all()
    assert np.ptp(xy[:, 0]) > 0.3 and np.ptp(xy[:, 1]) > 0.3  # moves in many directions
    assert np.allclose(t1.position(np.array([tp]))[0], [-2.0, 0.0])  # ends at home
    assert t1.interactions[0][2:] == ("pingpong", 2)
    # fidgets stay within 5 cm of the seat; the sitter is back on the seat at the end
    sxy = t2.position(np.linspace(0, 30, 600))
    assert np.hypot(sxy[:, 0] - 2, sxy[:, 1]).max() <= 0.05 + 1e-9
    assert np.hypot(sxy[:, 0] - 2, sxy[:, 1]).max() > 0.005
    assert t2.posture(10.0) == "sit"
    # the follower is 1.5 m behind on the same path
    f = c.tracks[4]
    p3, p4 = c.tracks[3].position(np.array([4.0])), f.position(np.array([4.0]))
    assert abs(np.hypot(*(p3 - p4)[0]) - 1.5) < 0.05
    assert f.interactions[0][2:] == ("following", 3)
    assert c.tracks[3].interactions[0][2:] == ("conversation", 4)


def test_social_force_keeps_people_apart():
    d = copy.deepcopy(ROOM)
    d["crowd"] = {"enabled": True}
    d["actors"] = [
        {"id": 1, "timeline": [{"enter": {"point": [-4, 0]}}, {"leave": {"via": [[4, 0]]}}]},
        {"id": 2, "timeline": [{"enter": {"point": [4, 0.05]}}, {"leave": {"via": [[-4, 0.05]]}}]},
    ]
    from sim.simulate import Simulation

    spec = spec_from_dict(d)
    plain = Simulation(spec.model_copy(update={"crowd": None}))
    sim = Simulation(spec)
    n = min(len(sim.plans[1].xy), len(sim.plans[2].xy))
    gap = [np.hypot(*(sim.plans[1].xy[k] - sim.plans[2].xy[k])) for k in range(n)]
    gap0 = [np.hypot(*(plain.plans[1].xy[k] - plain.plans[2].xy[k])) for k in range(n)]
    assert min(gap0) < 0.1 and min(gap) > 0.4
    for aid in (1, 2):  # entry and exit points are exactly the script's
        np.testing.assert_allclose(sim.plans[aid].xy[0], plain.plans[aid].xy[0])
        np.testing.assert_allclose(sim.plans[aid].xy[-1], plain.plans[aid].xy[-1], atol=1e-3)
    # and it is deterministic
    again = Simulation(spec)
    assert np.array_equal(again.plans[1].xy, sim.plans[1].xy)


def test_courtyard_burst_and_truth(tmp_path):
    spec, _ = resolve("courtyard")
    pop = list(spec.population)
    burst = pop[1].model_copy(update={"at": 10.0, "duration": 30.0, "count": 8})
    spec = spec.model_copy(update={"population": [pop[0], burst]})
    ds, _ = generate(spec, tmp_path / "c", duration=60, render=False, lasers=False)
    an = json.loads((ds / "truth" / "anomalies.json").read_text())["anomalies"]
    assert len(an) == 1 and an[0]["t_start"] == 10.0 and an[0]["t_end"] == 40.0
    assert an[0]["generated"] == 8 and len(an[0]["ids"]) == 8
    acts = json.loads((ds / "truth" / "activities.json").read_text())["activities"]
    starts: dict[int, float] = {}
    for a in acts:
        if a["id"] in an[0]["ids"]:
            starts[a["id"]] = min(starts.get(a["id"], math.inf), a["t_start"])
    assert all(10.0 <= t < 40.0 for t in starts.values())
    assert not (ds / "laser1").exists()


def test_lab_truth(tmp_path):
    spec, _ = resolve("lab-pingpong")
    ds, _ = generate(spec, tmp_path / "lab", duration=400, render=False, lasers=False)
    inter = json.loads((ds / "truth" / "interactions.json").read_text())["interactions"]
    pp = [i for i in inter if i["kind"] == "pingpong"]
    assert len(pp) == 1 and pp[0]["blocks"]
    acts = json.loads((ds / "truth" / "activities.json").read_text())["activities"]
    labels = {a["label"] for a in acts}
    assert {"play", "sit", "walk", "wait"} <= labels
    import pyarrow.parquet as pq

    tr = pq.read_table(ds / "truth" / "trajectories.parquet").to_pandas()
    assert tr.groupby("t").size().max() <= 7


@pytest.mark.parametrize("name", ["lab-pingpong", "corridor", "courtyard"])
def test_laser_scenarios_are_deterministic(tmp_path, name):
    spec, _ = resolve(name)
    a, _ = generate(spec, tmp_path / "a", seed=3, duration=25, render=False)
    b, _ = generate(spec, tmp_path / "b", seed=3, duration=25, render=False)
    ma, mb = read_manifest(a), read_manifest(b)
    assert ma["files"] == mb["files"]
    assert any(s["type"] == "laser" for s in ma["sensors"])
    c, _ = generate(spec, tmp_path / "c", seed=4, duration=25, render=False)
    assert read_manifest(c)["files"] != ma["files"]
    assert math.isclose(ma["duration_s"], 25.0)
