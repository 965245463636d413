"""The owner chain across track fragments (closed-form cases) and its use by the theft
rule and the left-luggage owner distance."""

from __future__ import annotations

import numpy as np

from pipeline.events.identity import (
    Handoff,
    chain_distance,
    continuation,
    in_chain,
    owner_chain,
    segments,
)
from pipeline.events.left_luggage import LeftLuggageConfig, detect_left_luggage
from pipeline.events.scene import detect_scene_events
from pipeline.events.tracks import grid_tracks

from .conftest import build_tracks

FPS = 25.0


def _still(frames: np.ndarray, x: float, y: float) -> np.ndarray:
    return np.stack([np.full(frames.size, x), np.full(frames.size, y)], axis=1)


def _grid(tracks: dict) -> object:
    return grid_tracks(build_tracks(tracks, FPS), smoothing_frames=1, max_gap_frames=50)


def _fragmented_owner(start_xy: tuple[float, float], gap: int = 2) -> dict:
    """Owner 1 sets bag 9 down at (0, 0) at frame 100 and sits at (0.5, 0); its track
    ends at frame 300; track 2 starts ``gap`` frames later at ``start_xy``, walks to
    (0.4, 0) by frame 590 and picks the bag up (the bag's track ends at frame 599)."""
    f1, f2, fl = np.arange(0, 301), np.arange(300 + gap, 900), np.arange(100, 600)
    walk = np.stack([np.interp(f2, [f2[0], 590], [start_xy[0], 0.4]),
                     np.interp(f2, [f2[0], 590], [start_xy[1], 0.0])], axis=1)  # fmt: skip
    return {1: ("human", f1, _still(f1, 0.5, 0.0)), 2: ("human", f2, walk),
            9: ("luggage", fl, _still(fl, 0.0, 0.0))}  # fmt: skip


def test_segments_split_at_long_gaps() -> None:
    f = np.concatenate([np.arange(0, 10), np.arange(100, 120)])  # gap of 90 > 50 frames
    g = _grid({1: ("human", f, _still(f, 0, 0))})
    assert [(s.start, s.stop) for s in segments(g, [0])] == [(0, 9), (100, 119)]


def _continues(tracks: dict) -> bool:
    """Whether track 2's first segment continues track 1's (default :class:`Handoff`)."""
    g = _grid(tracks)
    own, other = segments(g, [g.row(1)]), segments(g, [g.row(2)])
    return continuation(g, own[0], other, Handoff()) == other[0]


def test_continuation_near_the_end_within_the_gap() -> None:
    assert _continues(_fragmented_owner((0.6, 0.0)))
    # 2 frames later the reach is 1.0 + 1.5 * 0.08 = 1.12 m: 1.1 m continues, 1.2 m not
    assert _continues(_fragmented_owner((1.6, 0.0)))
    assert not _continues(_fragmented_owner((1.7, 0.0)))
    # a start 1.5 s after the end (gap_s 1.0) is no continuation, however close
    assert not _continues(_fragmented_owner((0.5, 0.0), gap=38))


def test_continuation_where_a_sliding_box_left_the_person() -> None:
    """Track 1 stands at (0.5, 0) but its box slides 2 m away over its last 20 frames
    (281–300, 2.5 m/s, the person still there); track 2 starts at (0.5, 0) at frame 297:
    it continues track 1 from where the slide began (pets-s5 seed 8). A start 1.2 m from
    every point of track 1's last second is still no continuation."""
    f1, f2 = np.arange(0, 301), np.arange(297, 900)
    slide = np.clip((f1 - 280) / 20.0, 0.0, 1.0) * 2.0
    one = np.stack([0.5 + slide, np.zeros(f1.size)], axis=1)
    assert _continues({1: ("human", f1, one), 2: ("human", f2, _still(f2, 0.5, 0.0))})
    assert not _continues({1: ("human", f1, one), 2: ("human", f2, _still(f2, 0.5, 1.2))})


def _standing_fragments(after: str = "stands") -> dict:
    """Track 1 stands at x = 0.8 m until frame 292, then its box slides 0.4 m to x = 0.4
    by frame 300 and the track ends (the person still at 0.8). Track 2 starts at x = 0.4
    on frame 320 (0.8 s later) and its box slides back onto the person by frame 330, then
    ``"stands"`` there; or, ``"walks"``, it walks off at 1.3 m/s instead of sliding back."""
    f1, f2 = np.arange(0, 301), np.arange(320, 900)
    x1 = np.interp(f1, [292, 300], [0.8, 0.4])
    if after == "stands":
        x2 = np.interp(f2, [320, 330], [0.4, 0.8])
    else:
        x2 = 0.4 + 1.3 * (f2 - 320) / FPS
    y1, y2 = np.full(f1.size, -1.5), np.full(f2.size, -1.5)
    return {1: ("human", f1, np.stack([x1, y1], axis=1)),
            2: ("human", f2, np.stack([x2, y2], axis=1))}  # fmt: skip


def test_standing_fragments_continue_although_their_boxes_slide() -> None:
    """The slides make the 0.5-s velocities 0.4 m / 0.48 s ≈ 0.83 m/s in opposite
    directions (1.67 > 1.5 m/s apart), but over the last and first 2 s both move
    0.4 m / 2 s = 0.2 m/s < 0.3 m/s: one standing person (held-out
    pets-s6@layout_mirror=1 seed 6). Off (``still_s`` 0) the velocity test refuses it;
    a track that walks off from where the box slid to is no continuation."""
    assert _continues(_standing_fragments())
    g = _grid(_standing_fragments())
    own, other = segments(g, [g.row(1)]), segments(g, [g.row(2)])
    assert continuation(g, own[0], other, Handoff(still_s=0.0)) is None
    assert not _continues(_standing_fragments("walks"))


def test_chain_distance_is_the_nearest_chain_segment() -> None:
    g = _grid(_fragmented_owner((0.3, 0.0)))
    chain = owner_chain(g, g.row(1), 100, Handoff())
    assert [g.ids[s.row] for s in chain] == [1, 2]
    assert in_chain(chain, g.row(2), 400) and not in_chain(chain, g.row(1), 400)
    d = chain_distance(g, chain, g.row(9))
    assert d[200] == 0.5 and d[301] == np.inf and d[302] == 0.3 and d[650] == np.inf
    assert owner_chain(g, g.row(1), 100, None) == segments(g, [g.row(1)])


def test_fragmented_owner_picking_up_is_no_theft_a_stranger_is() -> None:
    g = _grid(_fragmented_owner((0.6, 0.0)))
    owners = {9: 1}
    cfg = LeftLuggageConfig()
    thefts = [e for e in detect_scene_events(g, owners, handoff=cfg.handoff())
              if e["type"] == "theft"]  # fmt: skip
    assert thefts == []
    # track ids only: the owner's fragment is "someone else"
    ids_only = [e for e in detect_scene_events(g, owners) if e["type"] == "theft"]
    assert [(e["frame"], e["person_id"]) for e in ids_only] == [(600, 2)]
    # a stranger who starts 3 m away is no continuation: a theft
    s = _grid(_fragmented_owner((3.0, 0.0)))
    thefts = [e for e in detect_scene_events(s, owners, handoff=cfg.handoff())
              if e["type"] == "theft"]  # fmt: skip
    assert [(e["frame"], e["person_id"]) for e in thefts] == [(600, 2)]


def test_seated_owner_fragment_keeps_the_bag_attended() -> None:
    # the owner sits 1.5 m from the bag (beyond second-party reach, within the warning
    # distance): its track ends at frame 300 and goes on as track 2 on the same seat
    # until the bag is taken at frame 1600
    f1, f2, fl = np.arange(0, 301), np.arange(302, 1700), np.arange(100, 1600)
    tracks = {1: ("human", f1, _still(f1, 1.5, 0.0)), 2: ("human", f2, _still(f2, 1.5, 0.0)),
              9: ("luggage", fl, _still(fl, 0.0, 0.0))}  # fmt: skip
    g = _grid(tracks)
    assert [d["owner_id"] for d in detect_left_luggage(g).drop_offs] == [1]
    assert detect_left_luggage(g).events == []
    # track 2 is the owner chain's continuation, so it is the owner: one person involved
    assert detect_left_luggage(g).persons_involved == 1
    # a stranger standing 2 m from the bag for 2 s is another person
    f3 = np.arange(500, 550)
    g3 = _grid({**tracks, 3: ("human", f3, _still(f3, -2.0, 0.0))})
    assert detect_left_luggage(g3).persons_involved == 2
    # track ids only: the owner is gone from frame 301, both clocks run out 30 s later
    off = detect_left_luggage(g, LeftLuggageConfig(handoff_m=0.0))
    assert [(e["type"], e["frame"]) for e in off.events] == [("warning", 1051), ("alarm", 1051)]


def test_owner_lost_while_sitting_down_is_continued_up_to_two_seconds() -> None:
    # the owner's track ends at frame 300 at (1.5, 0) as he sits down; his seated track
    # starts ``gap`` frames later 0.8 m on (reach 1.0 + 1.5 * gap s): 46 frames (1.84 s,
    # pets-seated seed 10) continue him, 51 frames (2.04 s) are over handoff_gap_s = 2 s
    for gap, attended in ((46, True), (51, False)):
        f1, f2, fl = np.arange(0, 301), np.arange(300 + gap, 1700), np.arange(100, 1600)
        tracks = {1: ("human", f1, _still(f1, 1.5, 0.0)), 2: ("human", f2, _still(f2, 1.5, 0.8)),
                  9: ("luggage", fl, _still(fl, 0.0, 0.0))}  # fmt: skip
        g = _grid(tracks)
        assert (detect_left_luggage(g).events == []) is attended, gap


def test_a_track_already_there_takes_over_a_still_owner() -> None:
    # owner 1 sits still at (0.5, 0) until frame 300; passer-by track 2 walks up from
    # x = -5 (frames 200-290), stops 0.4 m from the seat and stays: it took the owner over
    f1, f2, fl = np.arange(0, 301), np.arange(200, 900), np.arange(100, 600)
    walk = np.stack([np.interp(f2, [200, 290], [-5.0, 0.1]), np.zeros(f2.size)], axis=1)
    g = _grid({1: ("human", f1, _still(f1, 0.5, 0.0)), 2: ("human", f2, walk),
               9: ("luggage", fl, _still(fl, 0.0, 0.0))})  # fmt: skip
    chain = owner_chain(g, g.row(1), 100, Handoff())
    assert [(int(g.ids[s.row]), s.start, s.stop) for s in chain] == [(1, 0, 300), (2, 301, 899)]
    assert owner_chain(g, g.row(1), 100, Handoff(takeover_m=0.0)) == chain[:1]
    # a walker passing through at that moment is no takeover
    walk2 = np.stack([np.interp(f2, [200, 400], [-5.0, 5.8]), np.zeros(f2.size)], axis=1)
    g2 = _grid({1: ("human", f1, _still(f1, 0.5, 0.0)), 2: ("human", f2, walk2),
                9: ("luggage", fl, _still(fl, 0.0, 0.0))})  # fmt: skip
    assert len(owner_chain(g2, g2.row(1), 100, Handoff())) == 1
