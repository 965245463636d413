"""A luggage track held across an occlusion (``luggage_hold_m``, closed-form scenes).

A bag does not move while someone standing in front of it hides it from the camera:
a luggage track's gap that ends where it began is bridged (the bag is present, at its
interpolated position), while the same gap in a walking person's track, or a luggage
track that comes back elsewhere, stays a gap (a *still* person's is held too:
``test_person_hold.py``). 25 fps; ``max_gap_s`` 2 s = 50 frames.
"""

from __future__ import annotations

import numpy as np

from pipeline.events.left_luggage import LeftLuggageConfig, detect_left_luggage
from tests.pipeline.events.conftest import gap_track

FPS = 25.0
N = 750  # 30 s


def test_a_bag_unseen_where_it_stays_is_held_a_person_is_not(make_tracks) -> None:
    tracks = make_tracks({7: gap_track("luggage", (0.1, 0.0)),
                          8: gap_track("luggage", (2.0, 0.0)),
                          1: gap_track("human", (0.1, 0.0), walk_m_s=1.0)},
                         fps=FPS)  # fmt: skip
    grid = LeftLuggageConfig().grid(tracks)
    bag, moved, person = grid.row(7), grid.row(8), grid.row(1)
    assert grid.present[bag].all() and grid.held is not None
    assert np.flatnonzero(grid.held[bag]).tolist() == list(range(100, 400))
    assert np.allclose(grid.xy[bag, 250], [0.1 * 151 / 301, 0.0])  # linear, 99 → 400
    assert not grid.observed(bag)[100:400].any() and grid.observed(bag)[400:].all()
    assert not grid.present[moved, 100:400].any() and not grid.held[moved].any()
    assert not grid.present[person, 100:400].any() and not grid.held[person].any()
    off = LeftLuggageConfig(luggage_hold_m=0.0).grid(tracks)
    assert not off.present[bag, 100:400].any() and off.held is None


def _occluded_owner_scene(make_tracks):
    """The owner (1) sets the bag (7) down at frame 100 and stands 0.3 m from it; from
    frame 300 a companion (2) stands 0.9 m from the bag, between it and the camera, so
    the owner and the bag are not seen at all until 1500. At 1500 the
    companion is gone and the owner walks off along +x at 1 m/s from 0.3 m: beyond 2 m
    from f > 1500 + 42.5, beyond 3 m from f > 1500 + 67.5."""
    seen = np.r_[0:300, 1500:3000]
    lug = seen[seen >= 100]
    ox = np.where(seen < 1500, 0.3, 0.3 + (seen - 1500) / FPS)
    comp = np.arange(300, 1500)
    return make_tracks({
        1: ("human", seen, np.stack([ox, np.zeros_like(ox)], axis=1)),
        7: ("luggage", lug, np.zeros((lug.size, 2))),
        2: ("human", comp, np.tile([0.0, -0.9], (comp.size, 1))),
    }, fps=FPS)  # fmt: skip


def _events(result) -> list[tuple[str, int]]:
    return [(e["type"], e["frame"]) for e in result.events]


def test_a_bag_hidden_behind_a_companion_stays_attended(make_tracks) -> None:
    tracks = _occluded_owner_scene(make_tracks)
    cfg = LeftLuggageConfig()
    result = detect_left_luggage(cfg.grid(tracks), cfg)
    assert [d["frame"] for d in result.drop_offs] == [100]  # the held gaps are no appearance
    assert _events(result) == [("warning", 1543 + N), ("alarm", 1568 + N)]
    off = LeftLuggageConfig(luggage_hold_m=0.0, person_hold_m=0.0)
    # without the holds the unseen bag is unattended from the owner's last frame (299)
    assert _events(detect_left_luggage(off.grid(tracks), off))[0] == ("warning", 300 + N)
