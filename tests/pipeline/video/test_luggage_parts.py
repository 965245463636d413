"""Luggage inside a merged blob track (its parts), rigidity, and flat luggage."""

from __future__ import annotations

import numpy as np

from pipeline.video.blob_parts import part_chains, union_without
from pipeline.video.plausibility import LuggageConfig, classify_luggage, expected_person_heights
from pipeline.video.trajectory import Trajectory
from tests.pipeline.video.test_plausibility import _mapper
from tests.pipeline.video.test_still_person import _piece


def _union(*boxes):
    return union_without([*boxes, (0.0, 0.0, 0.0, 0.0)], (0.0, 0.0, 0.0, 0.0))


def test_part_chains_follow_each_part_by_overlap() -> None:
    a, b = (0.0, 0.0, 10.0, 20.0), (30.0, 0.0, 10.0, 10.0)
    moved = (1.0, 0.0, 10.0, 20.0)  # IoU 0.82 with a
    parts = {0: [a, b], 1: [b, moved], 3: [moved], 9: [a]}
    chains = part_chains(parts, 0.5, 2)
    assert chains == [{0: a, 1: moved, 3: moved}, {0: b, 1: b}, {9: a}]  # 9: gap 6 > 2
    assert _union(a, b) == (0.0, 0.0, 40.0, 20.0)
    assert union_without([a, b], b) == a and union_without([a], a) is None


def test_a_bag_inside_its_seated_owners_blob_track_is_found_from_its_parts() -> None:
    """The owner's blob track holds his legs, his head and the bag beside him (one box,
    person-sized); its merge parts are the three; the bag is luggage, the track is the
    person without it."""
    m = _mapper()
    legs = _piece(m, 0.0, 2.0, 0.0, 0.5, 20.0)
    head = _piece(m, 0.0, 2.0, 0.8, 1.3, 16.0)
    torso = _piece(m, 0.02, 2.0, 0.55, 0.75, 8.0)  # an arm between them: no partner left
    bag = _piece(m, 0.8, 2.0, 0.0, 0.5, 20.0)
    whole = _union(legs, head, torso, bag)
    trajs = {1: Trajectory(1, {f: whole for f in range(100)})}
    parts = {1: {f: [legs, head, torso, bag] for f in range(100)}}
    plain = classify_luggage(trajs, m, LuggageConfig())
    assert not any(t.kind == "luggage" for t in plain.values())
    out = classify_luggage(trajs, m, LuggageConfig(), parts=parts)
    lug = [t for t in out.values() if t.kind == "luggage"]
    assert len(lug) == 1 and lug[0].frames == list(range(100))
    assert np.allclose(lug[0].boxes[50], bag)  # not the torso, nor the head
    assert out[1].kind == "mobile" and np.allclose(out[1].boxes[50], _union(legs, head, torso))
    off = classify_luggage(trajs, m, LuggageConfig(part_link_iou=0.0), parts=parts)
    assert not any(t.kind == "luggage" for t in off.values())
    # without the inside rule the torso piece, stacked with nobody, would be a bag too
    loose = classify_luggage(trajs, m, LuggageConfig(inside_fraction=0.0), parts=parts)
    assert sum(t.kind == "luggage" for t in loose.values()) == 2


def test_a_flickering_still_piece_is_no_luggage_but_a_rigid_one_is() -> None:
    m = _mapper()
    x, y, w, h = _piece(m, 0.0, 2.0, 0.0, 0.5, 20.0)
    rng = np.random.default_rng(3)
    jitter = rng.uniform(-2.0, 2.0, size=(100, 4))  # ±2 px per edge, at a size of ~30 px
    shaky = {f: (x + jitter[f, 0], y + jitter[f, 1], w + jitter[f, 2], h + jitter[f, 3])
             for f in range(100)}  # fmt: skip
    trajs = {1: Trajectory(1, shaky), 2: Trajectory(2, {f: (x + 200, y, w, h) for f in range(100)})}
    out = classify_luggage(trajs, m, LuggageConfig())
    assert [t for t, tr in out.items() if tr.kind == "luggage"] == [2]
    off = classify_luggage(trajs, m, LuggageConfig(max_flicker=0.0))
    assert sorted(t for t, tr in off.items() if tr.kind == "luggage") == [1, 2]


def _lying(m, xy: tuple[float, float], length: float, thick: float, width_px: float):
    """Image box of a ``length`` m object ``thick`` m high lying on the floor from ground
    point ``xy`` straight away from the camera at (7, −7) of ``pets_mapper``."""
    d = -np.array([7.0, -7.0]) / np.hypot(7.0, 7.0)
    far = np.asarray(xy) + length * d
    near, top = m.world_to_image(np.array([[*xy, 0.0], [*far, thick]]))
    return (float(near[0] - width_px / 2), float(top[1]), float(width_px), float(near[1] - top[1]))


def test_a_lying_ski_carrier_taller_than_a_bag_is_luggage_but_a_still_person_is_not(
    pets_mapper,
) -> None:
    m = pets_mapper
    ski = _lying(m, (1.0, -1.0), 1.8, 0.2, 12.0)
    h = float(expected_person_heights(m, [ski], 1.75)[0])
    assert ski[3] > 0.6 * h  # taller than bag-sized
    person = _piece(m, -1.0, 1.0, 0.0, 1.75, 30.0)  # standing still, rigid too
    walk = {f: _piece(m, -2.0 + 0.03 * f, -1.0, 0.0, 0.5, 20.0) for f in range(60)}
    trajs = {
        1: Trajectory(1, {f: ski for f in range(100)}),  # static from its first frame
        2: Trajectory(2, {f: person for f in range(100)}),
        3: Trajectory(3, {**walk, **{f: ski for f in range(60, 160)}}),  # moved first
    }
    out = classify_luggage(trajs, m, LuggageConfig())
    assert [t for t, tr in out.items() if tr.kind == "luggage"] == [1]
    off = classify_luggage(trajs, m, LuggageConfig(flat_max_length_m=0.0))
    assert not any(tr.kind == "luggage" for tr in off.values())
