"""The lab's population: ping-pong games (fetches, rests, change of ends) and desk workers
who are one person across visits; re-entry after ``leave``; routing around the table."""

from __future__ import annotations

import copy
import itertools
import json
import math

import numpy as np
import pytest

from contracts.errors import VigilError
from scenarios.behaviours import compile_scenario
from scenarios.detour import _hits_box, _route
from scenarios.population import _path_length, expand_population
from scenarios.registry import resolve
from scenarios.spec import spec_from_dict

BOX = (0.0, 0.0, 1.0, 0.5, 0.0)  # a 2 m × 1 m table at the origin


def test_segment_box_intersection_closed_form():
    assert _hits_box((-2, 0), (2, 0), BOX, 0.0)
    assert not _hits_box((-2, 0.6), (2, 0.6), BOX, 0.0)
    assert _hits_box((-2, 0.6), (2, 0.6), BOX, 0.2)  # inside the grown box
    assert not _hits_box((-2, 2), (2, 2), BOX, 0.5)
    assert not _hits_box((3, 0), (4, 0), BOX, 0.5)  # collinear, beyond the end
    rotated = (0.0, 0.0, 1.0, 0.5, math.pi / 2)  # now 1 m along x, 2 m along y
    assert not _hits_box((-2, 1.2), (2, 1.2), rotated, 0.0)
    assert _hits_box((-2, 0.8), (2, 0.8), rotated, 0.0)
    assert not _hits_box((0.8, -2), (0.8, 2), rotated, 0.0)
    assert _hits_box((0.3, -2), (0.3, 2), rotated, 0.0)


def test_route_goes_round_the_table_by_the_shorter_side():
    assert _route((-3, 2), (3, 2), BOX, 0.5) == [(-3, 2), (3, 2)]
    way = _route((-2, 0.2), (2, 0.2), BOX, 0.5)
    m = 0.5 + 0.02
    # via the two corners on the +y side (closer to y = 0.2), grown by the clearance
    assert way[1:-1] == [pytest.approx((-1 - m, 0.5 + m)), pytest.approx((1 + m, 0.5 + m))]
    expected = 2 * math.dist((-2, 0.2), (-1 - m, 0.5 + m)) + 2 * (1 + m)
    assert _path_length(way) == pytest.approx(expected)
    for a, b in itertools.pairwise(way):
        assert not _hits_box(a, b, BOX, 0.5)


@pytest.fixture(scope="module")
def lab():
    spec, _ = resolve("lab-pingpong")
    return spec, expand_population(spec, 1, 1800.0)


def test_pingpong_games_fetches_rests_and_change_of_ends(lab):
    spec, exp = lab
    g = spec.population[0]
    players = [a for a in exp.actors if a.role.startswith("pingpong_player")]
    assert len(players) == 2
    table = next(p for p in spec.environment.props if p.kind == "pingpong_table")
    box = (*table.center, table.size[0] / 2, table.size[1] / 2, 0.0)
    seats = [s.point for s in spec.population[1].seats] + [g.spectator_seat.point]
    for a in players:
        steps = [next(iter(s)) for s in a.timeline]
        areas = {tuple(s["play_pingpong"]["area"]) for s in a.timeline if "play_pingpong" in s}
        assert areas == {tuple(x) for x in g.areas}  # played at both ends
        rests = [s["stand"] for s in a.timeline if "stand" in s]
        assert rests and "fetch" in steps
        for s in (s["fetch"] for s in a.timeline if "fetch" in s):
            spot = tuple(s["to"])
            assert min(math.dist(spot, q) for q in seats) >= g.seat_clearance_m
            assert g.fetch_pause_s[0] <= s["pause_s"] <= g.fetch_pause_s[1]
    c = compile_scenario(spec.model_copy(update={"actors": exp.actors}), np.random.default_rng(0),
                         jitter=False)  # fmt: skip
    for a in players:
        tr = c.tracks[a.id]
        acts = tr.activities
        fetches = [(t0, t1) for t0, t1, lab in acts if lab == "fetch"]
        stands = [(t0, t1) for t0, t1, lab in acts if lab == "stand"]
        assert all(g.rest_s[0] - 1e-6 <= t1 - t0 <= g.rest_s[1] + 1e-6 for t0, t1 in stands)
        # a fetch walks the way there and back: at least 2 · 0.4 · fetch_m[0] / speed
        assert all(t1 - t0 >= 2 * 0.4 * g.fetch_m[0] / g.fetch_speed for t0, t1 in fetches)
        # walking never crosses the table
        ts = np.arange(tr.t_enter, 1800.0, 0.05)
        xy = tr.position(ts)
        inside = (np.abs(xy[:, 0] - box[0]) < box[2]) & (np.abs(xy[:, 1] - box[1]) < box[3])
        assert not inside.any()
    # while one fetches, the other waits: a wait of the partner spans every fetch
    p1, p2 = (c.tracks[a.id] for a in players)
    for one, other in ((p1, p2), (p2, p1)):
        for t0, t1, lab in one.activities:
            if lab == "fetch":
                assert any(
                    u0 <= t0 + 1e-6 and t1 <= u1 + 1e-6 and lb == "wait"
                    for u0, u1, lb in other.activities
                )


def test_desk_workers_are_one_person_across_visits(lab):
    spec, exp = lab
    workers = [a for a in exp.actors if a.role.startswith("desk_worker")]
    assert len(workers) == spec.population[1].count
    assert len({a.role for a in workers}) == len(workers)
    c = compile_scenario(spec.model_copy(update={"actors": exp.actors}), np.random.default_rng(0),
                         jitter=False)  # fmt: skip
    multi = [c.tracks[a.id] for a in workers if len(c.tracks[a.id].presence()) > 1]
    assert multi, "somebody comes back within 30 minutes"
    for tr in multi:
        visits = tr.presence()
        for (a0, a1), (b0, _) in itertools.pairwise(visits):
            assert a1 + 30.0 - 1e-6 <= b0  # away at least 30 s
            gap = np.linspace(a1 + 1.0, b0 - 1.0, 5)
            assert not tr.present(gap).any()
            assert tr.present(np.array([a0 + 1.0, b0 + 1.0])).all()
        labels = [lab for _, _, lab in tr.activities]
        assert labels.count("sit") == len(visits)


def _room(actors, crowd=False):
    d = {
        "name": "reentry",
        "description": "a person leaves and comes back",
        "duration": 40.0,
        "tick_hz": 20,
        "environment": {
            "name": "room",
            "floor": {"x_min": -5, "y_min": -5, "x_max": 5, "y_max": 5},
        },
        "actors": actors,
    }
    if crowd:
        d["crowd"] = {"enabled": True}
    return d


COMER = {
    "id": 1,
    "timeline": [
        {"enter": {"point": [-4.5, 0], "at": 1.0}},
        {"walk": {"to": [[0, 0]]}},
        {"leave": {"via": [[4.5, 0]]}},
        {"enter": {"point": [4.5, 1], "at": 25.0}},
        {"leave": {"via": [[-4.5, 1]]}},
    ],
}


def test_reentry_truth_has_one_id_and_a_gap(tmp_path):
    import pyarrow.parquet as pq

    from sim.generate import generate

    other = {"id": 2, "timeline": [{"enter": {"point": [0, -3]}}, {"leave": {"via": [[0, 3]]}}]}
    spec = spec_from_dict(_room([copy.deepcopy(COMER), other], crowd=True))
    ds, _ = generate(spec, tmp_path / "d", duration=40, render=False, lasers=False)
    tr = pq.read_table(ds / "truth" / "trajectories.parquet").to_pandas()
    t = tr[tr["id"] == 1]["t"].to_numpy()
    gaps = np.diff(t)
    assert gaps.max() > 5.0 and (gaps > 1.0).sum() == 1  # one absence
    assert t.min() == pytest.approx(1.0) and 25.0 <= t[np.argmax(gaps) + 1] <= 25.05 + 1e-9
    x = tr[tr["id"] == 1]["x"].to_numpy()
    k = int(np.argmax(gaps))
    assert x[k] == pytest.approx(4.5, abs=0.05) and x[k + 1] == pytest.approx(4.5, abs=0.05)
    acts = json.loads((ds / "truth" / "activities.json").read_text())["activities"]
    assert [a["label"] for a in acts if a["id"] == 1] == ["walk", "leave", "leave"]


@pytest.mark.parametrize(
    ("step", "words"),
    [
        ({"enter": {"point": [4.5, 1]}}, "needs 'at'"),
        ({"enter": {"point": [4.5, 1], "at": 3.0}}, "needs 'at'"),
    ],
)
def test_reentry_errors(step, words):
    a = copy.deepcopy(COMER)
    a["timeline"][3] = step
    with pytest.raises(VigilError) as e:
        compile_scenario(spec_from_dict(_room([a])), np.random.default_rng(0), jitter=False)
    assert words in e.value.problem and e.value.field.endswith("timeline[3].enter.at")
    b = copy.deepcopy(COMER)
    b["timeline"].insert(2, {"enter": {"point": [0, 1], "at": 20.0}})  # has not left yet
    with pytest.raises(VigilError, match="follow a 'leave'"):
        compile_scenario(spec_from_dict(_room([b])), np.random.default_rng(0), jitter=False)
