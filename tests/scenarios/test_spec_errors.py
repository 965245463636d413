"""Spec validation: every bad spec gives one error naming the file, the field and the problem."""

from __future__ import annotations

import pytest

from contracts.errors import VigilError
from scenarios.spec import load_spec


def test_valid_spec_loads(base_spec, write_spec):
    spec = load_spec(write_spec(base_spec))
    assert spec.name == "tiny"
    assert spec.actors[0].carries == [101]


@pytest.mark.parametrize(
    ("mutate", "field", "problem"),
    [
        (
            lambda s: s["actors"][0]["timeline"].insert(1, {"dance": {"speed": 1}}),
            "actors[0].timeline[1]",
            "unknown behaviour 'dance'",
        ),
        (lambda s: s["actors"][0].update({"hat": "red"}), "actors[0].hat", "unknown field"),
        (
            lambda s: s["actors"][0]["timeline"][1]["walk"].update({"to": [[0.0, 9.0]]}),
            "actors[0].timeline[1].walk.to[0]",
            "off the floor",
        ),
        (
            lambda s: s["actors"][0]["timeline"][3]["stand"].update({"duration": -2.0}),
            "actors[0].timeline[3].stand.duration",
            "greater than 0",
        ),
        (lambda s: s.update({"duration": -1}), "duration", "greater than 0"),
        (lambda s: s["actors"][0].update({"id": True}), "actors[0].id", "valid integer"),
        (
            lambda s: s["actors"][0].update({"carries": [101.0]}),
            "actors[0].carries[0]",
            "valid integer",
        ),
        (
            lambda s: s["actors"][0].update({"carries": []}),
            "actors[0].timeline[2].set_down.luggage",
            "is not carrying it",
        ),
        (
            lambda s: s["sensors"]["cameras"][0].update({"look_at": [0.0, -20.0, 4.0]}),
            "sensors.cameras[0].look_at",
            "looks at nothing",
        ),
        (
            lambda s: s["actors"][0]["timeline"][1]["walk"].update({"to": [[3.0, 3.0]]}),
            "actors[0].timeline[1].walk.to[0]",
            "inside environment.props[0]",
        ),
        (
            lambda s: s["actors"][0]["timeline"][2]["set_down"].update({"point": [2.5, 0.0]}),
            "actors[0].timeline[2].set_down.point",
            "2.50 m from the actor",
        ),
        (
            lambda s: s["actors"][0]["timeline"][4]["leave"].update({"at": 0.5}),
            "actors[0].timeline[4].leave.at",
            "busy until",
        ),
        (
            lambda s: s["actors"][0].update({"carries": [999]}),
            "actors[0].carries[0]",
            "not declared",
        ),
        (lambda s: s["actors"][0]["timeline"].pop(0), "actors[0].timeline[0]", "must be 'enter'"),
    ],
)
def test_bad_spec_names_file_field_problem(base_spec, write_spec, mutate, field, problem):
    mutate(base_spec)
    path = write_spec(base_spec)
    with pytest.raises(VigilError) as info:
        load_spec(path)
    err = info.value
    assert err.file == str(path)
    assert err.field == field, err.message
    assert problem in err.problem, err.message
    assert err.message.startswith(f"{path}: {field}: ")


def test_invalid_yaml_names_line(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("name: x\nactors: [\n  - id: 1\n")
    with pytest.raises(VigilError) as info:
        load_spec(p)
    assert info.value.file == str(p)
    assert "invalid YAML" in info.value.problem


def test_missing_file():
    with pytest.raises(VigilError, match="file not found"):
        load_spec("/nonexistent/spec.yaml")


def test_extends_merges_parent(base_spec, write_spec, tmp_path):
    write_spec(base_spec, "parent.yaml")
    child = {"extends": "parent.yaml", "name": "child", "duration": 7.0}
    spec = load_spec(write_spec(child, "child.yaml"))
    assert spec.name == "child"
    assert spec.duration == 7.0
    assert spec.environment.floor.x_max == 5  # inherited


def test_actor_cycle_is_reported(base_spec, write_spec):
    """Each walks with the other until the other's timeline ends: a real cycle (a meet
    only needs the other's position when it starts, so walk_with + meet is none)."""
    base_spec["actors"].append(
        {"id": 2, "timeline": [{"enter": {"point": [1, 1]}}, {"walk_with": {"actor": 3}}]}
    )
    base_spec["actors"].append(
        {"id": 3, "timeline": [{"enter": {"point": [1, 2]}}, {"walk_with": {"actor": 2}}]}
    )
    with pytest.raises(VigilError, match="actors depend on each other in a cycle: 2 -> 3 -> 2"):
        load_spec(write_spec(base_spec))
