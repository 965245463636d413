"""Relative triggers (``after``), per-step dependencies (bag swap, theft) and the one-line
cycle report, on tiny timelines with closed-form times."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.behaviours import compile_scenario
from scenarios.spec import spec_from_dict


def _compile(spec_dict, seed: int = 0, jitter: bool = False):
    spec = spec_from_dict(spec_dict)
    return compile_scenario(spec, np.random.default_rng(seed), jitter=jitter)


def _scene(base_spec, actors, luggage=None):
    s = copy.deepcopy(base_spec)
    s["actors"] = actors
    if luggage is not None:
        s["luggage"] = luggage
    return s


def test_after_a_step_starts_at_its_end_plus_delay(base_spec):
    # actor 1: base timeline, set_down (step 2) ends at 6.0 s
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [0.0, 4.0], "at": 0.0}},
                {
                    "walk": {
                        "to": [[0.0, 2.0]],
                        "speed": 1.0,
                        "after": {"actor": 1, "step": 2, "delay": 1.5},
                    }
                },
            ],
        }
    )
    c = _compile(base_spec)
    tr = c.tracks[2]
    # waits standing from 0 to 7.5 s, then walks 2 m at 1 m/s
    np.testing.assert_allclose(
        tr.position(np.array([7.5, 8.5, 9.5])), [[0, 4], [0, 3], [0, 2]], atol=1e-9
    )
    assert tr.activities[0] == (0.0, pytest.approx(7.5), "stand")
    assert tr.activities[1][0] == pytest.approx(7.5)


def test_after_a_luggage_event_and_the_entry_trigger(base_spec):
    # the bag is set down at 6.0 s (end of actor 1's set_down); actor 2 enters 4 s later
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {
                    "enter": {
                        "point": [4.0, 0.0],
                        "after": {"luggage": 101, "event": "set_down", "delay": 4.0},
                    }
                },
                {"walk": {"to": [[1.0, 0.0]], "speed": 1.5}},
                {"pick_up": {"luggage": 101}},
                {"leave": {"via": [[4.5, 0.0]]}},
            ],
        }
    )
    c = _compile(base_spec)
    assert c.tracks[2].t_enter == pytest.approx(10.0)
    pick = [e for e in c.luggage_events if e.kind == "pick_up"]
    # walk 3 m at 1.5 m/s → 12.0 s, pick-up takes 1 s → the event at 13.0 s, by actor 2
    assert [(e.actor_id, e.luggage_id) for e in pick] == [(2, 101)]
    assert pick[0].t == pytest.approx(13.0)


def test_a_trigger_for_a_busy_actor_starts_the_step_when_it_is_free(base_spec):
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [0.0, 4.0], "at": 0.0}},
                {"stand": {"duration": 10.0}},
                {"walk": {"to": [[0.0, 2.0]], "speed": 1.0, "after": {"actor": 1, "step": 2}}},
            ],
        }
    )
    tr = _compile(base_spec).tracks[2]  # trigger at 6.0 s, busy until 10.0 s
    np.testing.assert_allclose(tr.position(np.array([10.0, 12.0])), [[0, 4], [0, 2]])


@pytest.mark.parametrize(
    "after, problem",
    [
        ({"actor": 1}, "'actor' and 'step' go together"),
        ({"actor": 1, "step": 1, "luggage": 101, "event": "set_down"}, "not both"),
        ({"luggage": 101, "event": "drop"}, "event"),
        ({"actor": 1, "step": 1, "nth": 2}, "'nth' counts luggage events"),
        ({"actor": 1, "step": 1, "delay": -1}, "delay"),
        ({"actor": 1, "step": 1, "when": 3}, "when"),
    ],
)
def test_malformed_triggers_are_rejected(base_spec, after, problem):
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [0.0, 4.0]}},
                {"stand": {"duration": 1.0, "after": after}},
            ],
        }
    )
    with pytest.raises(VigilError, match=problem) as e:
        spec_from_dict(base_spec)
    assert "actors[1].timeline[1].stand" in str(e.value)


def test_at_and_after_together_are_rejected(base_spec):
    base_spec["actors"][0]["timeline"][3] = {
        "stand": {"duration": 2.0, "at": 7.0, "after": {"actor": 1, "step": 2}}
    }
    with pytest.raises(VigilError, match="give 'at' or 'after', not both"):
        spec_from_dict(base_spec)


@pytest.mark.parametrize(
    "after, problem",
    [
        ({"actor": 9, "step": 0}, "refers to actor 9, which does not exist"),
        ({"actor": 1, "step": 7}, "actor 1 has no step 7"),
        ({"luggage": 555, "event": "set_down"}, "luggage 555 is not declared"),
        ({"luggage": 101, "event": "set_down", "nth": 2}, "set down 1 time"),
        ({"actor": 2, "step": 1}, "cannot wait for its own actor's step 1"),
    ],
)
def test_triggers_that_cannot_happen(base_spec, after, problem):
    base_spec["actors"].append(
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [0.0, 4.0]}},
                {"stand": {"duration": 1.0, "after": after}},
            ],
        }
    )
    with pytest.raises(VigilError, match=problem):
        _compile(base_spec)


def _swap(delay_b: float = 0.0):
    """A at (-1, 0) with bag 101, B at (1, 0) with bag 102: each sets its bag down between
    them, then each picks up the other's once it is down."""
    a = {
        "id": 1,
        "carries": [101],
        "timeline": [
            {"enter": {"point": [-1.0, 0.0]}},
            {"set_down": {"luggage": 101, "point": [-0.4, 0.0]}},  # 0 → 1 s
            {"walk": {"to": [[0.3, 0.3]], "speed": 1.0}},
            {"pick_up": {"luggage": 102, "after": {"luggage": 102, "event": "set_down"}}},
            {"leave": {"via": [[4.5, 0.3]]}},
        ],
    }
    b = {
        "id": 2,
        "carries": [102],
        "timeline": [
            {"enter": {"point": [1.0, 0.0]}},
            {"set_down": {"luggage": 102, "point": [0.4, 0.0], "at": delay_b}},
            {"walk": {"to": [[-0.3, -0.3]], "speed": 1.0}},
            {"pick_up": {"luggage": 101, "after": {"luggage": 101, "event": "set_down"}}},
            {"leave": {"via": [[-4.5, -0.3]]}},
        ],
    }
    return [a, b], [{"id": 101, "kind": "suitcase"}, {"id": 102, "kind": "backpack"}]


def test_a_bag_swap_is_accepted_and_each_takes_the_others_bag(base_spec):
    actors, luggage = _swap(delay_b=3.0)
    c = _compile(_scene(base_spec, actors, luggage))
    ev = [(e.kind, e.luggage_id, e.actor_id) for e in c.luggage_events]
    assert ev == [
        ("set_down", 101, 1),
        ("set_down", 102, 2),
        ("pick_up", 102, 1),
        ("pick_up", 101, 2),
    ]
    t = {(e.kind, e.luggage_id): e.t for e in c.luggage_events}
    assert t["set_down", 101] == pytest.approx(1.0)
    assert t["set_down", 102] == pytest.approx(4.0)  # waits until 3 s, 1 s to set down
    # A reaches (0.3, 0.3) at 2.33 s and waits for 102 (down at 4.0): picked at 5.0;
    # B walks 1.33 m from 4.0 s and picks 101 (down since 1.0 s) up when free: 6.33 s
    assert t["pick_up", 102] == pytest.approx(5.0)
    assert t["pick_up", 101] == pytest.approx(4.0 + np.hypot(1.3, 0.3) + 1.0)


def test_a_bag_swap_without_triggers_is_accepted_too(base_spec):
    """Only the per-step history matters: the pick-ups come after both drops in time."""
    actors, luggage = _swap()
    for a in actors:
        a["timeline"][3]["pick_up"] = {"luggage": a["timeline"][3]["pick_up"]["luggage"], "at": 4.0}
    c = _compile(_scene(base_spec, actors, luggage))
    assert sorted(e.actor_id for e in c.luggage_events if e.kind == "pick_up") == [1, 2]


def test_a_real_cycle_is_one_line_naming_the_actors(base_spec):
    # each waits for a later step of the other
    actors = [
        {
            "id": 1,
            "timeline": [
                {"enter": {"point": [-1.0, 0.0]}},
                {"stand": {"duration": 1.0, "after": {"actor": 2, "step": 2}}},
                {"stand": {"duration": 1.0}},
            ],
        },
        {
            "id": 2,
            "timeline": [
                {"enter": {"point": [1.0, 0.0]}},
                {"stand": {"duration": 1.0, "after": {"actor": 1, "step": 2}}},
                {"stand": {"duration": 1.0}},
            ],
        },
    ]
    with pytest.raises(VigilError) as e:
        _compile(_scene(base_spec, actors, []))
    msg = str(e.value)
    assert len(msg.splitlines()) == 1
    assert "actors depend on each other in a cycle: 1 -> 2 -> 1" in msg
    assert "actors[0].timeline[1].stand waits for actor 2" in msg


def test_theft_pick_up_names_the_thief(base_spec):
    base_spec["actors"][0]["timeline"][3] = {"stand": {"duration": 10.0}}  # owner stays
    base_spec["actors"].append(
        {
            "id": 7,
            "role": "thief",
            "timeline": [
                {"enter": {"point": [4.0, 1.0], "at": 0.0}},
                {
                    "walk": {
                        "to": [[0.9, 0.2]],
                        "speed": 1.0,
                        "after": {"luggage": 101, "event": "set_down", "delay": 1.0},
                    }
                },
                {"pick_up": {"luggage": 101}},
                {"run": {"to": [[4.5, 4.5]]}},
            ],
        }
    )
    c = _compile(base_spec)
    pick = [e for e in c.luggage_events if e.kind == "pick_up"]
    assert [(e.luggage_id, e.actor_id) for e in pick] == [(101, 7)]
    assert c.initial_carrier[101] == 1  # the owner stays the first carrier
