"""Loitering on person chains: a person tracked as two fragments loiters from the first."""

from __future__ import annotations

import numpy as np

from pipeline.events.identity import Handoff
from pipeline.events.scene import detect_scene_events, person_chains
from pipeline.events.tracks import grid_tracks

from .conftest import build_tracks

FPS = 25.0


def _walk(frames: np.ndarray, x0: float, vx: float) -> np.ndarray:
    return np.stack([x0 + vx * (frames - frames[0]) / FPS, np.zeros(frames.size)], axis=1)


def _fragments(gap: int, second_x0: float | None = None) -> object:
    """Track 1 walks at 0.2 m/s from x = −6 over frames 0–599, is lost for ``gap`` frames,
    track 2 goes on from where it would be (or ``second_x0``) to frame 1699."""
    a = np.arange(0, 600)
    b = np.arange(600 + gap, 1700)
    x0 = -6.0 + 0.2 * (b[0] / FPS) if second_x0 is None else second_x0
    tracks = {1: ("human", a, _walk(a, -6.0, 0.2)), 2: ("human", b, _walk(b, x0, 0.2))}
    return grid_tracks(build_tracks(tracks, FPS), smoothing_frames=1)


def test_two_fragments_of_one_walker_loiter_from_the_first() -> None:
    g = _fragments(gap=30)  # lost 1.2 s
    assert [len(c) for c in person_chains(g, Handoff(gap_s=2.0))] == [2]
    ev = [e for e in detect_scene_events(g, handoff=Handoff()) if e["type"] == "loitering"]
    assert [(e["frame"], e["person_id"], e["start_frame"]) for e in ev] == [(1500, 1, 0)]
    # on the track ids alone the second fragment is there 43.8 s: no loitering
    assert not [e for e in detect_scene_events(g) if e["type"] == "loitering"]


def test_a_fragment_elsewhere_or_after_a_long_gap_is_someone_else() -> None:
    for g in (_fragments(gap=30, second_x0=6.0), _fragments(gap=75)):  # 12 m off; 3 s
        ev = [e for e in detect_scene_events(g, handoff=Handoff()) if e["type"] == "loitering"]
        assert ev == []


def test_segments_of_one_track_are_one_chain() -> None:
    """A person stands at the origin for 62 s: track 1 has him over frames 0–299, track 2
    (a continuation) over 300–899, sliding 3 m off him over its last 20 frames, and track
    1 again over 880–1549, 0.8 s before track 2 ends (too early for a continuation). Track
    1's two segments are one person (the tracker says so): one chain, loitering at 60 s."""
    a, b, c = np.arange(0, 300), np.arange(300, 900), np.arange(880, 1550)
    slide = np.clip((b - 880) / 20.0, 0.0, 1.0) * 3.0
    two = np.stack([slide, np.zeros(b.size)], axis=1)
    tracks = {1: ("human", np.concatenate([a, c]), np.zeros((a.size + c.size, 2))),
              2: ("human", b, two)}  # fmt: skip
    g = grid_tracks(build_tracks(tracks, FPS), smoothing_frames=1, max_gap_frames=50)
    chains = person_chains(g, Handoff(gap_s=2.0, takeover_m=0.0))
    assert [[(int(g.ids[s.row]), s.start, s.stop) for s in ch] for ch in chains] == [
        [(1, 0, 299), (2, 300, 899), (1, 880, 1549)]
    ]
    ev = [e for e in detect_scene_events(g, handoff=Handoff()) if e["type"] == "loitering"]
    assert [(e["frame"], e["person_id"], e["start_frame"]) for e in ev] == [(1500, 1, 0)]
