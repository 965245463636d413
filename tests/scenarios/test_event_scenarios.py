"""The six scenes of the PETS 2007 event types keep their meaning on every seed 0–19:
the compiled scripts (no simulation) still show the theft, the swap, the loitering, the
split, the meeting and the seated owner that their names promise."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from scenarios.behaviours import CompiledScenario, compile_scenario
from scenarios.registry import resolve

SEEDS = range(20)


@cache
def _compiled(name: str, seed: int) -> CompiledScenario:
    spec = resolve(name)[0]
    ss = np.random.SeedSequence(seed).spawn(3)[0]  # the simulation's motion generator
    return compile_scenario(spec, np.random.default_rng(ss), seed != spec.canonical_seed)


def _events(c: CompiledScenario, lid: int) -> list[tuple[str, int, float]]:
    return [(e.kind, e.actor_id, e.t) for e in c.luggage_events if e.luggage_id == lid]


@pytest.mark.parametrize("seed", SEEDS)
def test_theft_a_stranger_takes_the_bag_before_30_s_while_the_owner_is_away(seed):
    c = _compiled("pets-theft", seed)
    (k1, owner, t_down), (k2, thief, t_up) = _events(c, 101)
    assert (k1, k2, owner, thief) == ("set_down", "pick_up", 1, 3)
    assert 5.0 < t_up - t_down < 25.0
    xy = c.luggage_events[0].xy
    d_owner = math.dist(c.tracks[1].position(np.array([t_up]))[0], xy)
    assert d_owner > 2.0  # away (and talking: below)
    talk = [i for i in c.tracks[1].interactions if i[2] == "conversation"]
    assert talk and talk[0][0] <= t_up <= talk[0][1]
    run = [a for a in c.tracks[3].activities if a[2] == "run"]
    assert run and run[0][0] >= t_up - 1e-9


@pytest.mark.parametrize("seed", SEEDS)
def test_swap_each_takes_the_others_bag_after_both_drops(seed):
    c = _compiled("pets-swap", seed)
    e101, e102 = _events(c, 101), _events(c, 102)
    assert [(k, a) for k, a, _ in e101] == [("set_down", 1), ("pick_up", 2)]
    assert [(k, a) for k, a, _ in e102] == [("set_down", 2), ("pick_up", 1)]
    assert max(e101[0][2], e102[0][2]) < min(e101[1][2], e102[1][2])


@pytest.mark.parametrize("seed", SEEDS)
def test_loiter_one_person_stays_over_60_s_the_others_pass(seed):
    c = _compiled("pets-loiter", seed)
    stay = {aid: tr.t_exit - tr.t_enter for aid, tr in c.tracks.items()}
    assert stay[1] > 75.0
    assert all(s < 30.0 for aid, s in stay.items() if aid != 1)


@pytest.mark.parametrize("seed", SEEDS)
def test_split_the_group_walks_together_then_apart(seed):
    c = _compiled("pets-split", seed)
    ends = []
    for aid in (2, 3):
        (t0, t1, kind, other), *_ = c.tracks[aid].interactions
        assert (kind, other) == ("walking_together", 1) and t1 - t0 > 5.0
        ends.append(t1)
    t = np.array([max(ends) + 5.0])
    p = {aid: c.tracks[aid].position(t)[0] for aid in (1, 2, 3)}
    assert min(math.dist(p[a], p[b]) for a, b in ((1, 2), (1, 3), (2, 3))) > 2.0


@pytest.mark.parametrize("seed", SEEDS)
def test_meet_they_come_from_opposite_sides_and_talk(seed):
    c = _compiled("pets-meet", seed)
    x0 = {aid: c.tracks[aid].key_xy[0][0] for aid in (1, 2)}
    assert x0[1] < -10 and x0[2] > 10
    (t0, t1, kind, other), *_ = c.tracks[1].interactions
    assert (kind, other) == ("conversation", 2) and t1 - t0 > 20.0
    mid = np.array([(t0 + t1) / 2])
    assert math.dist(c.tracks[1].position(mid)[0], c.tracks[2].position(mid)[0]) < 1.6


@pytest.mark.parametrize("seed", SEEDS)
def test_seated_owner_stays_within_2_m_of_the_bag(seed):
    c = _compiled("pets-seated", seed)
    (_, _, t_down), (_, owner, t_up) = _events(c, 101)
    assert owner == 1 and t_up - t_down > 80.0
    xy = np.asarray(c.luggage_events[0].xy)
    t = np.arange(t_down, t_up, 0.2)
    assert np.hypot(*(c.tracks[1].position(t) - xy).T).max() < 2.0
    assert any(p == "sit" and t1 - t0 > 80.0 for t0, t1, p in c.tracks[1].postures)
