"""Ghost pieces of a track (:func:`pipeline.events.tracks.ghost_pieces`) and their
removal from the grid."""

from __future__ import annotations

import numpy as np

from pipeline.events.left_luggage import LeftLuggageConfig
from pipeline.events.tracks import GroundTracks, ghost_pieces

FPS = 25.0


def _track(frames: list[int], xy: list[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(frames), np.asarray(xy, dtype=float)


def test_a_short_piece_far_apart_in_time_is_a_ghost() -> None:
    # walk 0..49 away from the bag, lost; 2 frames back at the bag 10 s later
    fr = [*list(range(50)), 300, 301]
    xy = [(0.04 * k, 0.0) for k in range(50)] + [(0.0, 0.0)] * 2
    g = ghost_pieces(*_track(fr, xy), 12, 5, 50, 2.0, FPS)
    assert g.tolist() == [False] * 50 + [True, True]
    # no ghosts when switched off, and a lone short track keeps its samples
    assert not ghost_pieces(*_track(fr, xy), 0, 5, 50, 2.0, FPS).any()
    assert not ghost_pieces(*_track([0, 1, 2], [(0, 0)] * 3), 12, 5, 50, 2.0, FPS).any()


def test_a_short_piece_out_of_reach_is_a_ghost_one_within_reach_is_not() -> None:
    fr = [*list(range(50)), 75, 76]
    walk = [(0.04 * k, 0.0) for k in range(50)]  # ends at x = 1.96 m
    # 25 frames (1.04 s) later, 1.96 m back at the bag: 1.9 m/s, within 2 m/s ...
    assert not ghost_pieces(*_track(fr, walk + [(0.0, 0.0)] * 2), 12, 5, 50, 2.0, FPS).any()
    # ... 2.6 m back: 2.5 m/s, out of reach
    far = walk + [(-0.64, 0.0)] * 2
    assert ghost_pieces(*_track(fr, far), 12, 5, 50, 2.0, FPS)[-2:].all()
    # a still person seen on and off: short pieces where the long ones are stay
    still = [*list(range(30)), 40, 41, 42, *list(range(60, 90))]
    g = ghost_pieces(*_track(still, [(1.0, 1.0)] * len(still)), 12, 5, 50, 2.0, FPS)
    assert not g.any()


def test_the_grid_drops_a_human_ghost_but_not_a_luggage_piece() -> None:
    fr = np.array([*list(range(50)), 300, 301])
    xs = np.array([0.04 * k for k in range(50)] + [0.0, 0.0])
    tracks = GroundTracks(
        frame=np.concatenate([fr, fr]), t=np.concatenate([fr, fr]) / FPS,
        id=np.repeat([1, 2], fr.size), kind=np.repeat(["human", "luggage"], fr.size),
        x=np.concatenate([xs, xs]), y=np.zeros(2 * fr.size), fps=FPS,
    )  # fmt: skip
    grid = LeftLuggageConfig().grid(tracks)
    assert grid.span(grid.row(1)) == (0, 49)
    assert grid.span(grid.row(2)) == (0, 301)
    off = LeftLuggageConfig(ghost_s=0.0).grid(tracks)
    assert off.span(off.row(1)) == (0, 301)
