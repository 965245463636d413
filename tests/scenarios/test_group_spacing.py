"""Laser scenes: group members and people waiting by a door keep a person's width apart;
a companion waits (not ``group``) while its leader waits."""

from __future__ import annotations

import itertools
import math

import numpy as np

from scenarios.behaviours import _companion_stretches, compile_scenario
from scenarios.population import WAIT_SPACING_M, _Gen, expand_population
from scenarios.registry import resolve
from scenarios.spec import spec_from_dict


def _gen(seed: int = 0) -> _Gen:
    spec, _ = resolve("corridor")
    return _Gen(spec, np.random.default_rng(seed), 600.0, seed)


def test_companion_labels_follow_the_leaders_wait():
    acts = [(0.0, 5.0, "walk"), (5.0, 9.0, "wait"), (9.0, 12.0, "leave")]
    assert _companion_stretches(1.0, 12.0, acts) == [
        (1.0, 5.0, "group"),
        (5.0, 9.0, "wait"),
        (9.0, 12.0, "group"),
    ]
    assert _companion_stretches(6.0, 8.0, acts) == [(6.0, 8.0, "wait")]
    assert _companion_stretches(0.0, 4.0, [(0.0, 4.0, "stand")]) == [(0.0, 4.0, "group")]


def test_group_places_are_distinct_on_either_side():
    g = _gen()
    # a path along the corridor's north edge: more room to the right, the formation mirrors
    north = [(-10.0, 0.5), (10.0, 0.5)]
    south = [(-10.0, -0.5), (10.0, -0.5)]
    for path in (north, south):
        offs = [g.side_offset(path, k) for k in range(5)]
        for a, b in itertools.combinations(offs, 2):
            assert math.dist(a, b) >= 0.6 - 1e-9
    assert g.side_offset(north, 0) == (0.0, -0.6)
    assert g.side_offset(south, 0) == (0.0, 0.6)


def test_waiters_by_one_door_stand_apart():
    g = _gen()
    stop = (-6.38, 0.29)
    spots = [g._free_wait_spot(stop, 10.0 + k, 60.0, [(0.0, 0.0)]) for k in range(4)]
    assert spots[0] == stop
    for a, b in itertools.combinations(spots, 2):
        assert math.dist(a, b) >= WAIT_SPACING_M - 1e-9
    # after they have gone, the door's own spot is free again
    assert g._free_wait_spot(stop, 61.0, 90.0, [(0.0, 0.0)]) == stop


def test_generated_corridor_waiters_do_not_overlap():
    spec, _ = resolve("corridor")
    d = spec.model_dump(mode="json")
    for r in d["population"][0]["routes"]:  # only the door routes, busy
        r["rate_per_min"] = 3.0 if r.get("wait_s") else 0.0
    spec = spec_from_dict({**d, "actors": []})
    exp = expand_population(spec, 3, 300.0)
    spec = spec.model_copy(update={"actors": exp.actors})
    c = compile_scenario(spec, np.random.default_rng(0), jitter=False)
    t = np.arange(0.0, 300.0, 0.5)
    waits = []
    for tr in c.tracks.values():
        here = tr.present(t)
        xy = np.where(here[:, None], tr.position(t), np.nan)
        lab = np.array([tr.activity(float(x)) if p else "" for x, p in zip(t, here, strict=True)])
        waits.append(np.where((lab == "wait")[:, None], xy, np.nan))
    w = np.stack(waits)
    n = 0
    for k in range(len(t)):
        q = w[~np.isnan(w[:, k, 0]), k]
        for a, b in itertools.combinations(q, 2):
            n += 1
            assert math.dist(a, b) >= WAIT_SPACING_M - 0.05
    assert n > 0  # some waited together
