"""Ghost pieces of a track (:func:`pipeline.events.tracks.ghost_pieces`,
:func:`~pipeline.events.tracks.bag_ghosts`) and their removal from the grid."""

from __future__ import annotations

import numpy as np

from pipeline.events.left_luggage import LeftLuggageConfig
from pipeline.events.tracks import GroundTracks, bag_ghosts, ghost_pieces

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


BAG = [(0, 400, 0.0, 0.0)]  # a luggage track at the origin for frames 0-400


def _leaving_owner() -> tuple[np.ndarray, np.ndarray]:
    # walks away from the bag at 1 m/s (0.04 m/frame) to x = 1.16 m at frame 29, 2 frames
    # missing, 11 frames back on the bag, 11 missing, then 3.7 m away walking on
    fr = [*range(30), *range(32, 43), *range(54, 80)]
    xy = ([(0.04 * k, 0.0) for k in range(30)] + [(0.05, 0.0)] * 11
          + [(3.7 + 0.04 * k, 0.0) for k in range(26)])  # fmt: skip
    return _track(fr, xy)


def test_a_piece_on_the_bag_after_an_impossible_jump_is_a_ghost() -> None:
    fr, xy = _leaving_owner()
    # the gap rule alone keeps it: 2 missing frames do not cut the track there
    assert not ghost_pieces(fr, xy, 12, 5, 50, 2.0, FPS).any()
    g = bag_ghosts(fr, xy, 12, 5, 50, 2.0, FPS, BAG, 0.5, 0.5)
    # 1.16 m back in 3 frames (0.12 s): beyond 2 m/s x 0.12 s + 0.5 m; then 3.65 m in 12
    assert g.tolist() == [False] * 30 + [True] * 11 + [False] * 26


def test_the_same_piece_off_the_bag_or_switched_off_is_kept() -> None:
    fr, xy = _leaving_owner()
    assert not bag_ghosts(fr, xy, 12, 5, 50, 2.0, FPS, [(0, 400, 3.0, 3.0)], 0.5, 0.5).any()
    assert not bag_ghosts(fr, xy, 12, 5, 50, 2.0, FPS, [(100, 400, 0.0, 0.0)], 0.5, 0.5).any()
    assert not bag_ghosts(fr, xy, 12, 5, 50, 2.0, FPS, BAG, 0.0, 0.5).any()
    assert not bag_ghosts(fr, xy, 0, 5, 50, 2.0, FPS, BAG, 0.5, 0.5).any()


def test_an_owner_standing_by_the_bag_with_a_noisy_ground_point_is_kept() -> None:
    # beside the bag, ground point jumping 0.4 m every few frames: within the slack
    fr = list(range(60))
    xy = [(0.3 + (0.4 if k % 7 == 3 else 0.0), 0.0) for k in range(60)]
    assert not bag_ghosts(*_track(fr, xy), 12, 5, 50, 2.0, FPS, BAG, 0.5, 0.5).any()


def test_the_grid_drops_the_bag_ghost_with_the_default_config() -> None:
    fr, xy = _leaving_owner()
    n_bag = 80
    frame = np.concatenate([fr, np.arange(n_bag)])
    tracks = GroundTracks(
        frame=frame,
        t=frame / FPS,
        id=np.concatenate([np.ones(fr.size, int), np.full(n_bag, 9)]),
        kind=np.array(["human"] * fr.size + ["luggage"] * n_bag),
        x=np.concatenate([xy[:, 0], np.zeros(n_bag)]),
        y=np.concatenate([xy[:, 1], np.zeros(n_bag)]),
        fps=FPS,
    )
    cfg = LeftLuggageConfig(smoothing_frames=1)
    grid = cfg.grid(tracks)
    row = int(np.flatnonzero(grid.ids == 1)[0])
    f = grid.frames
    # frames 32-42 on the bag are gone: the gap 30-53 is interpolated from 1.16 m to 3.7 m
    at = int(np.flatnonzero(f == 36)[0])
    assert grid.xy[row, at, 0] > 1.5
    off = LeftLuggageConfig(smoothing_frames=1, ghost_bag_m=0.0).grid(tracks)
    assert off.xy[row, at, 0] < 0.1
