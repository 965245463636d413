"""Movers in specs: cyclists (``type: bicycle``), pushed trolleys/pushchairs (``pushes``)
and the ``movers`` population; bad specs name file, field and problem."""

from __future__ import annotations

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.movers import object_classes
from scenarios.population import expand_population
from scenarios.registry import resolve
from scenarios.spec import load_spec, spec_from_dict, spec_to_dict

CYCLIST = {
    "id": 2,
    "type": "bicycle",
    "timeline": [
        {"enter": {"point": [-4.5, 2.0], "at": 0.5}},
        {"leave": {"via": [[4.5, 2.0]], "speed": 4.0}},
    ],
}
PUSHER = {
    "id": 3,
    "pushes": {"kind": "trolley", "id": 4},
    "timeline": [
        {"enter": {"point": [-4.5, -2.0], "at": 0.5}},
        {"leave": {"via": [[4.5, -2.0]], "speed": 1.0}},
    ],
}


def _with_movers(base: dict) -> dict:
    import copy

    base["actors"] += [copy.deepcopy(CYCLIST), copy.deepcopy(PUSHER)]
    return base


def test_movers_load_with_their_classes(base_spec, write_spec):
    spec = load_spec(write_spec(_with_movers(base_spec)))
    assert object_classes(spec) == {
        101: "luggage",
        1: "person",
        2: "bicycle",
        3: "person",
        4: "trolley",
    }


@pytest.mark.parametrize(
    ("mutate", "field", "problem"),
    [
        (
            lambda s: s["actors"][1]["timeline"].insert(1, {"sit": {"duration": 2.0}}),
            "actors[1].timeline[1]",
            "a cyclist cannot sit",
        ),
        (
            lambda s: s["actors"][1]["timeline"][1]["leave"].update({"speed": 20.0}),
            "actors[1].timeline[1].leave.speed",
            "riding speed 20.0 m/s outside",
        ),
        (
            lambda s: s["actors"][2]["pushes"].update({"id": 101}),
            "actors[2].pushes.id",
            "id 101 is already used by luggage[0]",
        ),
        (
            lambda s: s["actors"][2]["pushes"].update({"kind": "pram"}),
            "actors[2].pushes.kind",
            "'trolley' or 'pushchair'",
        ),
        (lambda s: s["actors"][1].update({"type": "car"}), "actors[1].type", "'person' or"),
        (
            lambda s: s["actors"][2]["timeline"].insert(1, {"fall": {"duration": 2.0}}),
            "actors[2].timeline[1]",
            "a person pushing a trolley cannot fall",
        ),
        (
            lambda s: s.update({"population": [{"kind": "movers", "bicycles": 2}]}),
            "population[0].routes",
            "no routes",
        ),
        (
            lambda s: s.update(
                {
                    "population": [
                        {"kind": "movers", "bicycles": 2, "bicycle_speed_range": [5.0, 3.0]}
                    ]
                }
            ),
            "population[0].bicycle_speed_range",
            "must be (low, high)",
        ),
    ],
)
def test_bad_mover_names_file_field_problem(base_spec, write_spec, mutate, field, problem):
    spec = _with_movers(base_spec)
    mutate(spec)
    path = write_spec(spec)
    with pytest.raises(VigilError) as info:
        load_spec(path)
    err = info.value
    assert err.field == field, err.message
    assert problem in err.problem, err.message
    assert err.message.startswith(f"{path}: {field}: ")


def test_spec_without_movers_dumps_as_before():
    """No ``pushes`` key for actors that push nothing: resolved specs (spec.json) of the
    registered scenes are unchanged."""
    spec, _ = resolve("pets-s1")
    assert all("pushes" not in a for a in spec_to_dict(spec)["actors"])


def _courtyard(extra: list[dict], duration: float):
    spec, _ = resolve("courtyard")
    d = spec_to_dict(spec)
    d["population"] = d["population"][:1] + extra
    d["duration"] = duration
    return spec_from_dict(d), duration


def test_movers_population_adds_cyclists_and_leaves_the_others_unchanged():
    plain, dur = _courtyard([], 300.0)
    bikes, _ = _courtyard([{"kind": "movers", "bicycles": 7, "trolleys": 2}], 300.0)
    a = expand_population(plain, 3, dur).actors
    b = expand_population(bikes, 3, dur).actors
    assert [x.model_dump() for x in b[: len(a)]] == [x.model_dump() for x in a]
    new = b[len(a) :]
    assert sorted(x.type for x in new) == ["bicycle"] * 7 + ["person"] * 2
    assert sum(x.pushes is not None for x in new) == 2
    used = {x.id for x in b} | {x.pushes.id for x in new if x.pushes is not None}
    assert len(used) == len(b) + 2  # every id distinct
    speeds = [x.timeline[-1]["leave"]["speed"] for x in new if x.type == "bicycle"]
    assert all(3.0 <= v <= 6.0 for v in speeds)
    again = expand_population(bikes, 3, dur).actors
    assert [x.model_dump() for x in again] == [x.model_dump() for x in b]
    other = expand_population(bikes, 4, dur).actors[-9:]
    assert [x.model_dump() for x in other] != [x.model_dump() for x in new]

    # a shorter session keeps the movers that arrive before its end, with the same draws
    # (their ids follow the walkers generated before them, fewer in a shorter session)
    def movers(actors):
        return [(x.type, x.timeline) for x in actors if x.role != "passerby"]

    short = movers(expand_population(bikes, 3, 120.0).actors)
    assert 0 < len(short) < len(new)
    assert short == movers(new)[: len(short)]


def test_courtyard_bikes_is_registered_with_cyclists():
    spec, _ = resolve("courtyard-bikes")
    actors = expand_population(spec, 1, 600.0).actors
    bikes = [a for a in actors if a.type == "bicycle"]
    assert len(bikes) == 20
    enter = np.array([a.timeline[0]["enter"]["at"] for a in bikes])
    assert enter.min() >= 0 and enter.max() < 600
