"""Persons involved counted over person chains (closed-form cases), and the chain merge
by shared track (connected components) against a plain union-find."""

from __future__ import annotations

import numpy as np

from pipeline.events.identity import Segment, _merge_by_row, colocated, segments
from pipeline.events.left_luggage import LeftLuggageConfig, detect_left_luggage
from pipeline.events.tracks import grid_tracks

from .conftest import build_tracks

FPS = 25.0
#: one person per track id, duplicates counted (session 9)
OFF = LeftLuggageConfig(involved_chains=False, colocated_m=0.0)


def _still(frames: np.ndarray, x: float, y: float) -> np.ndarray:
    return np.stack([np.full(frames.size, x), np.full(frames.size, y)], axis=1)


def _walk(frames: np.ndarray, x0: float, vx: float, y: float) -> np.ndarray:
    return np.stack([x0 + vx * (frames - frames[0]) / FPS, np.full(frames.size, y)], axis=1)


def _persons(tracks: dict, cfg: LeftLuggageConfig | None = None) -> int:
    g = grid_tracks(build_tracks(tracks, FPS), smoothing_frames=1, max_gap_frames=50)
    return detect_left_luggage(g, cfg).persons_involved


def _owner_handed_over_and_back() -> dict:
    """Owner track 2 sets bag 9 down at (0, 0) at frame 100 standing at (0.5, 0) and ends
    at frame 300; track 1 continues him from frame 302 to 400 (the owner chain takes it
    over); after a 2.4-s gap track 1 is on him again, 1 m from the bag, frames 460–600,
    beside a re-acquired track 2 (pets-s2 seed 3: two tracks on the owner). The bag's
    track lasts to frame 900; the owner never leaves."""
    f2a, f2b, fl = np.arange(0, 301), np.arange(440, 901), np.arange(100, 901)
    f1a, f1b = np.arange(302, 401), np.arange(460, 601)
    return {
        2: ("human", np.concatenate([f2a, f2b]),
            np.concatenate([_still(f2a, 0.5, 0.0), _still(f2b, 1.0, 0.1)])),
        1: ("human", np.concatenate([f1a, f1b]),
            np.concatenate([_still(f1a, 0.5, 0.0), _still(f1b, 1.0, 0.0)])),
        9: ("luggage", fl, _still(fl, 0.0, 0.0)),
    }  # fmt: skip


def test_a_track_that_continued_the_owner_is_the_owner_on_its_later_frames() -> None:
    tracks = _owner_handed_over_and_back()
    assert _persons(tracks, OFF) == 2  # track 1's second segment counted as someone else
    assert _persons(tracks) == 1
    # per track id, but the second segment 0.1 m from track 2: a duplicate, not counted
    assert _persons(tracks, LeftLuggageConfig(involved_chains=False)) == 1
    # a real second person, 2 m from the bag for 2 s, still counts
    f3 = np.arange(500, 551)
    assert _persons({**tracks, 3: ("human", f3, _still(f3, -2.0, 0.0))}) == 2


def _passer_by(gap: int, second_y: float = 1.5, second_vx: float = 1.2) -> dict:
    """Owner 1 stays 0.5 m from bag 9 (frames 0–900, bag from 100). A walker 1.5 m from
    the bag (1.2 m/s along x) is tracked as 3 for frames 200–215 (16 frames, < 1 s) and
    as 4 from frame 216 + ``gap`` for 15 frames (at ``second_y``, ``second_vx``)."""
    f1, fl = np.arange(0, 901), np.arange(100, 901)
    f3, f4 = np.arange(200, 216), np.arange(216 + gap, 231 + gap)
    x4 = -2.0 + 1.2 * (f4[0] - 200) / FPS
    return {
        1: ("human", f1, _still(f1, 0.5, 0.0)),
        9: ("luggage", fl, _still(fl, 0.0, 0.0)),
        3: ("human", f3, _walk(f3, -2.0, 1.2, 1.5)),
        4: ("human", f4, _walk(f4, x4, second_vx, second_y)),
    }


def test_fragments_of_one_passer_by_count_once_over_their_total_time() -> None:
    # each fragment alone is near the bag < 1 s (involved_min_s): per track id nobody
    # else is involved; chained (1 frame apart, same place and velocity) he is, once
    tracks = _passer_by(gap=1)
    assert _persons(tracks, OFF) == 1
    assert _persons(tracks) == 2
    # the second fragment 1.5 m off the first one's path, or walking back: two people,
    # each under 1 s near the bag
    assert _persons(_passer_by(gap=1, second_y=-1.5)) == 1
    assert _persons(_passer_by(gap=1, second_vx=-1.2)) == 1


def _union_find(chains: list[list[Segment]]) -> list[list[Segment]]:
    """The session-9 hand-rolled merge, kept as the reference."""
    parent = list(range(len(chains)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    owner: dict[int, int] = {}
    for i, chain in enumerate(chains):
        for seg in chain:
            j = owner.setdefault(seg.row, i)
            a, b = find(i), find(j)
            if a != b:
                parent[max(a, b)] = min(a, b)
    groups: dict[int, list[Segment]] = {}
    for i, chain in enumerate(chains):
        groups.setdefault(find(i), []).extend(chain)
    return [sorted(g, key=lambda s: (s.start, s.row)) for _, g in sorted(groups.items())]


def test_merge_by_row_equals_union_find() -> None:
    # chains 0 and 2 share row 5, 2 and 3 share row 7: {0, 2, 3}, {1}, {4}
    s = Segment
    chains = [[s(5, 0, 9)], [s(6, 0, 4)], [s(7, 20, 30), s(5, 12, 15)], [s(7, 40, 41)],
              [s(8, 3, 3)]]  # fmt: skip
    assert _merge_by_row(chains) == [
        [s(5, 0, 9), s(5, 12, 15), s(7, 20, 30), s(7, 40, 41)], [s(6, 0, 4)], [s(8, 3, 3)]]
    assert _merge_by_row([]) == []
    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(1, 12))
        chains = [[s(int(rng.integers(0, 10)), int(a), int(a) + int(rng.integers(0, 5)))
                   for a in rng.integers(0, 100, size=int(rng.integers(1, 4)))]
                  for _ in range(n)]  # fmt: skip
        assert _merge_by_row(chains) == _union_find(chains)


def _duplicate_on_owner(offset_m: float, frames: int = 33) -> dict:
    """Owner 1 stands 0.5 m from bag 9 (frames 0–900, bag from 100). Companion 2 stands
    2 m from the bag all along. A second track 3 is born on the owner at frame 100 for
    ``frames`` frames, ``offset_m`` from him (pets-s6 held-out seed 10: a tight box on
    the owner beside the box over the pair, 0.09 m apart)."""
    f1, fl, f3 = np.arange(0, 901), np.arange(100, 901), np.arange(100, 100 + frames)
    return {
        1: ("human", f1, _still(f1, 0.5, 0.0)),
        2: ("human", f1, _still(f1, -2.0, 0.0)),
        9: ("luggage", fl, _still(fl, 0.0, 0.0)),
        3: ("human", f3, _still(f3, 0.5 + offset_m, 0.0)),
    }


def test_a_second_track_on_the_owners_spot_is_the_owner() -> None:
    off = LeftLuggageConfig(colocated_m=0.0)
    assert _persons(_duplicate_on_owner(0.1), off) == 3  # track 3 counted as a third person
    assert _persons(_duplicate_on_owner(0.1)) == 2
    assert _persons(_duplicate_on_owner(0.4)) == 2  # at the limit (median ≤ 0.4 m)
    # a person 0.6 m from the owner is someone else; a 9-frame duplicate (< 0.4 s
    # together) is not linked, and counts only if it lasts involved_min_s (it does not)
    assert _persons(_duplicate_on_owner(0.6)) == 3
    assert _persons(_duplicate_on_owner(0.1, frames=9)) == 2
    assert _persons(_duplicate_on_owner(0.1, frames=30), off) == 3


def test_colocated_pairs_closed_form() -> None:
    # two tracks 0.3 m apart on frames 10–29 (20 frames = 0.8 s together), a third 1 m away
    f = np.arange(0, 40)
    g = grid_tracks(build_tracks({
        1: ("human", f, _still(f, 0.0, 0.0)),
        2: ("human", f[10:30], _still(f[10:30], 0.3, 0.0)),
        3: ("human", f, _still(f, 0.0, 1.0)),
    }, FPS), smoothing_frames=1, max_gap_frames=50)  # fmt: skip
    segs = segments(g, g.rows("human"))
    pairs = [(int(g.ids[a.row]), int(g.ids[b.row]), lo, hi)
             for a, b, lo, hi in colocated(g, segs, 0.4, 10)]  # fmt: skip
    assert pairs == [(1, 2, 10, 29)]
    assert colocated(g, segs, 0.29, 10) == []  # 0.3 m apart: too far
    assert colocated(g, segs, 0.4, 21) == []  # 20 frames together < 21


def test_a_box_over_two_people_does_not_make_them_one() -> None:
    # owner 1 at 0.5 m from bag 9 and companion 2 at 0.5 m beside him (0.8 m apart), a
    # box 3 over both (0.4 m from each) from frame 100 on: 3 is the shorter of both of its
    # co-located pairs, so it is not counted; owner and companion are two people
    f1, fl, f3 = np.arange(0, 901), np.arange(100, 901), np.arange(100, 700)
    tracks = {
        1: ("human", f1, _still(f1, 0.5, 0.0)),
        2: ("human", f1, _still(f1, 0.5, 0.8)),
        3: ("human", f3, _still(f3, 0.5, 0.4)),
        9: ("luggage", fl, _still(fl, 0.0, 0.0)),
    }
    assert _persons(tracks, LeftLuggageConfig(colocated_m=0.0)) == 3
    assert _persons(tracks) == 2
