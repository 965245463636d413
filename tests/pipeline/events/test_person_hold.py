"""A still person's track held across a detection gap (``person_hold_m``, closed-form scenes).

A seated owner merges with his seat or his bag for the detector; the tracker loses him
and, when he moves again, picks him up on the same spot. He never left: a person
track's gap that ends within ``person_hold_m`` (0.5 m) of where the person stood still
(slower than ``person_still_m_s``, 0.3 m/s, over the last 0.5 s) before it is bridged.
A walking person's gap, or one that ends elsewhere, stays a gap. 25 fps; ``max_gap_s``
2 s = 50 frames; the temporal rule is 30 s = 750 frames.
"""

from __future__ import annotations

import numpy as np

from pipeline.events.left_luggage import LeftLuggageConfig, detect_left_luggage
from pipeline.events.tracks import still_before
from tests.pipeline.events.conftest import gap_track

FPS = 25.0
N = 750  # 30 s


def test_still_before_measures_the_speed_over_the_last_half_second() -> None:
    # 10 fps: the window is 5 samples; still for 5 samples, then 1 m/s along x
    frames = np.arange(10)
    x = np.where(frames <= 4, 0.0, 0.1 * (frames - 4))
    xy = np.stack([x, np.zeros_like(x)], axis=1)
    got = still_before(frames, xy, 10.0, 0.3)
    # sample 0 has no earlier sample; sample 5 moved 0.1 m in 0.5 s (0.2 m/s), 6 0.2 m
    assert got.tolist() == [False, True, True, True, True, True, False, False, False, False]


def test_a_still_person_found_again_on_his_spot_is_held(make_tracks) -> None:
    tracks = make_tracks({1: gap_track("human", (0.1, 0.0)), 2: gap_track("human", (0.8, 0.0)),
                          3: gap_track("human", (0.1, 0.0), walk_m_s=1.0)}, fps=FPS)  # fmt: skip
    grid = LeftLuggageConfig().grid(tracks)
    still, away, walker = grid.row(1), grid.row(2), grid.row(3)
    assert grid.present[still].all() and grid.held is not None
    assert np.flatnonzero(grid.held[still]).tolist() == list(range(100, 400))
    assert np.allclose(grid.xy[still, 250], [0.1 * 151 / 301, 0.0])  # linear, 99 → 400
    assert not grid.observed(still)[100:400].any() and grid.observed(still)[400:].all()
    # back 0.8 m away (> 0.5 m), or walking at 1 m/s before the gap: a gap
    assert not grid.present[away, 100:400].any() and not grid.held[away].any()
    assert not grid.present[walker, 100:400].any() and not grid.held[walker].any()
    off = LeftLuggageConfig(person_hold_m=0.0).grid(tracks)
    assert not off.present[still, 100:400].any() and off.held is None
    slow = LeftLuggageConfig(person_still_m_s=0.0).grid(tracks)  # nothing is slower than 0
    assert not slow.present[still, 100:400].any()


def _seated_owner_scene(make_tracks):
    """The owner (1) walks in along +x at 1 m/s, sets the bag (7) down at (0.8, 0) at
    frame 100 and sits at the origin; the detector loses him from frame 200 to 1999
    (72 s). From 2000 he is seen again 0.1 m from where he was lost, still, and from 2200
    he walks off along −x at 1 m/s: his distance to the bag is 0.7 + (f − 2200)/25 m,
    beyond 2 m from frame 2233, beyond 3 m from frame 2258."""
    fr = np.r_[0:200, 2000:2600]
    x = np.select([fr < 100, fr < 200, fr < 2200],
                  [(fr - 100) / FPS, 0.0, 0.1], 0.1 - (fr - 2200) / FPS)  # fmt: skip
    bag = np.arange(100, 3100)
    return make_tracks({
        1: ("human", fr, np.stack([x, np.zeros_like(x)], axis=1)),
        7: ("luggage", bag, np.tile([0.8, 0.0], (bag.size, 1))),
    }, fps=FPS)  # fmt: skip


def _events(result) -> list[tuple[str, int]]:
    return [(e["type"], e["frame"]) for e in result.events]


def test_a_seated_owner_lost_beside_his_bag_has_not_left_it(make_tracks) -> None:
    tracks = _seated_owner_scene(make_tracks)
    cfg = LeftLuggageConfig()
    result = detect_left_luggage(cfg.grid(tracks), cfg)
    assert [(d["owner_id"], d["frame"]) for d in result.drop_offs] == [(1, 100)]
    # the clocks start when he walks off, not when the detector lost him
    assert _events(result) == [("warning", 2233 + N), ("alarm", 2258 + N)]
    off = LeftLuggageConfig(person_hold_m=0.0)
    # without the hold he "left" at his last frame before the gap (199): a false alarm
    assert _events(detect_left_luggage(off.grid(tracks), off)) == [
        ("warning", 200 + N), ("alarm", 200 + N)]  # fmt: skip
