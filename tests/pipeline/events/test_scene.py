"""The generic scene-event engine on hand-made ground tracks (closed-form cases), and its
agreement with the shared rules applied to the exact states."""

from __future__ import annotations

import numpy as np

from contracts import event_rules as rules
from pipeline.events.left_luggage import detect_left_luggage
from pipeline.events.scene import detect_scene_events
from pipeline.events.tracks import grid_tracks

from .conftest import build_tracks, piecewise

FPS = 25.0


def _grid(tracks: dict) -> object:
    return grid_tracks(build_tracks(tracks, FPS), smoothing_frames=1)


def _types(events: list[dict]) -> list[tuple[str, int]]:
    return [(e["type"], e["frame"]) for e in events]


def _still(frames: np.ndarray, x: float, y: float) -> np.ndarray:
    return np.stack([np.full(frames.size, x), np.full(frames.size, y)], axis=1)


def test_person_present_61_s_loiters_once_at_60_s() -> None:
    f = np.arange(0, 1525)  # 61 s
    g = _grid(
        {1: ("human", f, _still(f, 0.0, 0.0)), 2: ("human", f[:1500], _still(f[:1500], 5, 5))}
    )
    ev = detect_scene_events(g)
    assert _types(ev) == [("loitering", 1500)]
    assert ev[0]["person_id"] == 1 and ev[0]["start_frame"] == 0 and ev[0]["xy"] == [0.0, 0.0]


def _pick_up_scene(picker: int, owner_away: bool = True) -> dict:
    """Owner 1 sets bag 101 down at (0, 0) at frame 100 and walks off (or stays beside it);
    person ``picker`` walks to the bag and picks it up: the bag's track ends at frame 599."""
    f = np.arange(0, 900)
    ox = piecewise(f, [(100, 0.5), (250, 6.0)]) if owner_away else np.full(f.size, 0.5)
    owner = np.stack([ox, np.zeros(f.size)], axis=1)
    lug_f = np.arange(100, 600)
    tracks = {1: ("human", f, owner), 101: ("luggage", lug_f, _still(lug_f, 0.0, 0.0))}
    if picker != 1:
        pf = np.arange(300, 900)
        px = piecewise(pf, [(300, -8.0), (590, -0.4), (600, -0.4), (900, -9.0)])
        tracks[picker] = ("human", pf, np.stack([px, np.zeros(pf.size)], axis=1))
    else:  # the owner comes back and picks it up
        back = piecewise(f, [(100, 0.5), (250, 6.0), (450, 6.0), (590, 0.4), (900, 9.0)])
        tracks[1] = ("human", f, np.stack([back, np.zeros(f.size)], axis=1))
    return tracks


def test_pick_up_by_a_non_owner_is_a_theft_at_that_frame() -> None:
    g = _grid(_pick_up_scene(picker=2))
    ll = detect_left_luggage(g)
    owners = {d["luggage_id"]: d["owner_id"] for d in ll.drop_offs}
    assert owners == {101: 1}
    ev = [e for e in detect_scene_events(g, owners) if e["type"] == "theft"]
    # the first frame without the bag, the frame the truth's carried_by turns to the taker
    assert _types(ev) == [("theft", 600)]
    assert ev[0]["person_id"] == 2 and ev[0]["owner_id"] == 1 and ev[0]["luggage_id"] == 101
    assert ll.events == []  # taken 20 s after the drop: no left-luggage alarm


def test_owner_beside_the_bag_distracted_still_a_theft() -> None:
    g = _grid(_pick_up_scene(picker=2, owner_away=False))
    ev = detect_scene_events(g, {101: 1})
    assert _types([e for e in ev if e["type"] == "theft"]) == [("theft", 600)]


def test_owner_picking_up_is_no_theft() -> None:
    g = _grid(_pick_up_scene(picker=1))
    ev = detect_scene_events(g, {101: 1})
    assert [e for e in ev if e["type"] in ("theft", "bag_swap")] == []


def test_bag_swap_two_people_exchange_bags() -> None:
    f = np.arange(0, 1000)
    lf = np.arange(50, 600)
    l2 = np.arange(60, 640)
    tracks = {
        # 1 drops 101 at (0, 0) and walks to 102 at (3, 0); 2 does the opposite
        1: ("human", f, np.stack([piecewise(f, [(50, 0.3), (500, 0.3), (640, 3.3)]),
                                  np.zeros(f.size)], axis=1)),
        2: ("human", f, np.stack([piecewise(f, [(60, 3.3), (450, 3.3), (600, 0.3)]),
                                  np.full(f.size, 0.2)], axis=1)),
        101: ("luggage", lf, _still(lf, 0.0, 0.0)),
        102: ("luggage", l2, _still(l2, 3.0, 0.0)),
    }  # fmt: skip
    g = _grid(tracks)
    ev = detect_scene_events(g, {101: 1, 102: 2})
    got = [e for e in ev if e["type"] in ("theft", "bag_swap")]
    assert _types(got) == [("bag_swap", 640)]
    assert got[0]["luggage_ids"] == [101, 102] and got[0]["person_ids"] == [2, 1]


def test_meeting_then_group_split() -> None:
    f = np.arange(0, 1500)
    # 1 stands at (0, 0); 2 walks up, stays 0.8 m away from frame 400 to 800, walks off
    x2 = piecewise(f, [(0, 8.0), (400, 0.8), (800, 0.8), (1000, 8.0)])
    g = _grid({1: ("human", f, _still(f, 0.0, 0.0)),
               2: ("human", f, np.stack([x2, np.zeros(f.size)], axis=1))})  # fmt: skip
    ev = [e for e in detect_scene_events(g) if e["type"] in ("meeting", "group_split")]
    tog = np.abs(x2) <= 1.5
    start = int(np.flatnonzero(tog)[0])
    stop = int(np.flatnonzero(tog)[-1]) + 1
    assert _types(ev) == [("meeting", start), ("group_split", stop)]
    assert ev[0]["person_ids"] == [1, 2]


def test_engine_equals_the_rule_on_exact_states() -> None:
    """Random pairs: the Bayesian states of the shipped models are the exact states, so
    the engine's events are the rule's on the exact masks (what the truth writer does)."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        f = np.arange(0, 2500)
        a0, a1 = sorted(rng.integers(0, 2500, 2))
        b0, b1 = sorted(rng.integers(0, 2500, 2))
        xa = np.cumsum(rng.normal(0, 0.05, f.size))
        xb = xa + 1.5 + 1.2 * np.sin(f / rng.uniform(80, 300))
        if a1 - a0 < 10 or b1 - b0 < 10:
            continue
        fa, fb = f[a0:a1], f[b0:b1]
        tracks = {1: ("human", fa, np.stack([xa[a0:a1], np.zeros(fa.size)], axis=1)),
                  2: ("human", fb, np.stack([xb[b0:b1], np.zeros(fb.size)], axis=1))}  # fmt: skip
        g = _grid(tracks)
        got = _types(detect_scene_events(g))
        pres = g.present
        want = []
        for k in range(2):
            m = rules.loitering_mask(pres[k], FPS)
            want += [("loitering", int(g.frames[fr])) for fr, _ in
                     rules.loitering_frames(m, pres[k], FPS)]  # fmt: skip
        both = pres[0] & pres[1]
        d = np.hypot(*(g.xy[0] - g.xy[1]).T)
        with np.errstate(invalid="ignore"):
            tog = both & (d <= rules.TOGETHER_M)
        want += [("meeting", int(g.frames[x])) for x in rules.meeting_frames(tog, both, FPS)]
        want += [("group_split", int(g.frames[x])) for x in rules.split_frames(tog, both, FPS)]
        assert sorted(got) == sorted(want)


def test_the_picker_is_who_stood_still_not_a_nearer_passer_by() -> None:
    """Owner 1 walks past its bag (0.4 m from it) just as person 2, standing 0.7 m from it,
    picks it up: the picker is 2 (the truth's carried_by), so it is a theft."""
    f = np.arange(0, 800)
    lug_f = np.arange(100, 600)
    owner_x = piecewise(f, [(100, 0.5), (200, 4.0), (550, 4.0), (650, -4.0)])
    tracks = {
        1: ("human", f, np.stack([owner_x, np.full(f.size, 0.4)], axis=1)),
        2: ("human", f[300:], _still(f[300:], 0.0, -0.7)),
        101: ("luggage", lug_f, _still(lug_f, 0.0, 0.0)),
    }
    g = _grid(tracks)
    ev = [e for e in detect_scene_events(g, {101: 1}) if e["type"] == "theft"]
    assert [(e["frame"], e["person_id"]) for e in ev] == [(600, 2)]


def test_bag_swap_when_the_owner_stands_closer_to_the_bag_taken() -> None:
    # bags 101 (owner 1) at (0, 0) and 102 (owner 2) at (1, 0); both people stand still
    # between them, 1 at (0.45, 0) and 2 at (0.7, 0): 101 is taken at frame 400 (by 2,
    # but 1 stands closer: a tie of the pick-up model), 102 at frame 420 (by 1)
    f, lf, l2 = np.arange(0, 800), np.arange(50, 400), np.arange(60, 420)
    tracks = {1: ("human", f, _still(f, 0.45, 0.0)), 2: ("human", f, _still(f, 0.7, 0.0)),
              101: ("luggage", lf, _still(lf, 0.0, 0.0)),
              102: ("luggage", l2, _still(l2, 1.0, 0.0))}  # fmt: skip
    g = _grid(tracks)
    ev = detect_scene_events(g, {101: 1, 102: 2})
    assert _types([e for e in ev if e["type"] in ("theft", "bag_swap")]) == [("bag_swap", 420)]
    # without the tie, a lone pick-up by the closer owner stays his own (no theft)
    alone = _grid({1: ("human", f, _still(f, 0.45, 0.0)), 2: ("human", f, _still(f, 0.7, 0.0)),
                   101: ("luggage", lf, _still(lf, 0.0, 0.0))})  # fmt: skip
    assert [e for e in detect_scene_events(alone, {101: 1}) if e["type"] == "theft"] == []
