"""A still (seated) person seen as stacked bag-sized pieces is a person, not luggage."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.plausibility import LuggageConfig, classify_luggage, expected_person_heights
from pipeline.video.still_person import stack_union
from pipeline.video.trajectory import Trajectory
from tests.pipeline.video.test_plausibility import _mapper


def _piece(m: GroundPlaneMapper, x: float, y: float, z0: float, z1: float, width_px: float):
    """Image box (x, y, w, h) px of the body part between heights z0 and z1 (m) standing on
    ground point (x, y), centred on it."""
    lo, hi = m.world_to_image(np.array([[x, y, z0], [x, y, z1]]))
    return (float(lo[0] - width_px / 2), float(hi[1]), float(width_px), float(lo[1] - hi[1]))


KW = {"x_gap": 0.1, "gap_ratio": 0.3, "piece_ratio": 0.6, "union_ratio": 0.6}


def test_legs_and_head_of_a_sitter_stack_but_a_bag_beside_him_does_not() -> None:
    m = _mapper()
    legs = np.array(_piece(m, 0.0, 2.0, 0.0, 0.5, 20.0))  # trousers darker than the seat
    head = np.array(_piece(m, 0.0, 2.0, 0.8, 1.3, 16.0))  # the shirt between is lost
    bag = np.array(_piece(m, 0.8, 2.0, 0.0, 0.5, 20.0))
    h = float(expected_person_heights(m, [legs], 1.75)[0])
    got = stack_union(legs, h, head, h, **KW)
    assert got is not None
    union, legs_lower = got
    assert legs_lower
    assert np.isclose(union[1], head[1]) and np.isclose(union[1] + union[3], legs[1] + legs[3])
    assert np.isclose(union[3] / h, 1.3 / 1.75, atol=0.02)
    # the same pair seen the other way round: the head is the upper piece
    assert stack_union(head, h, legs, h, **KW)[1] is False  # type: ignore[index]
    assert stack_union(bag, h, head, h, **KW) is None  # 0.8 m aside: too far in x
    # a whole standing person above a bag is no piece; a bag under a short piece is no person
    standing = np.array(_piece(m, 0.0, 2.0, 0.45, 1.75, 30.0))
    assert stack_union(legs, h, standing, h, **KW) is None
    low = np.array(_piece(m, 0.0, 2.0, 0.55, 0.8, 16.0))
    assert stack_union(legs, h, low, h, **KW) is None  # union 0.8 m < 0.6 · 1.75 m


@pytest.mark.parametrize("bag_x", [0.8, 0.38])
def test_a_seated_owner_is_one_person_and_his_bag_stays_luggage(bag_x: float) -> None:
    """At 0.38 m the bag could stack with the head too; the legs, under it, take it."""
    m = _mapper()
    legs = _piece(m, 0.0, 2.0, 0.0, 0.5, 20.0)
    head = _piece(m, 0.0, 2.0, 0.8, 1.3, 16.0)
    bag = _piece(m, bag_x, 2.0, 0.0, 0.5, 20.0)
    h = float(expected_person_heights(m, [bag], 1.75)[0])
    near = stack_union(np.array(bag), h, np.array(head), h, **KW) is not None
    assert near == (bag_x < 0.5)
    trajs = {
        1: Trajectory(1, {f: legs for f in range(100)}),
        2: Trajectory(2, {f: head for f in range(100)}),
        3: Trajectory(3, {f: bag for f in range(100)}),
    }
    out = classify_luggage(trajs, m, LuggageConfig())
    assert [t for t, tr in out.items() if tr.kind == "luggage"] == [3]
    assert 2 not in out  # the head is part of the legs' person box
    person = out[1]
    assert person.kind == "mobile" and person.frames == list(range(100))
    _, y, _, hh = person.boxes[50]
    assert np.isclose(y, head[1]) and np.isclose(y + hh, legs[1] + legs[3])
    off = classify_luggage(trajs, m, LuggageConfig(person_union_ratio=0.0))
    assert sorted(t for t, tr in off.items() if tr.kind == "luggage") == [1, 2, 3]


def test_a_sitters_upper_body_beside_his_bag_is_side_by_side_not_stacked() -> None:
    """The upper body reaching down to the seat and the bag beside it, a few pixels apart
    and level over half the bag's height, are no stack (held-out mirrored seated layout);
    the same upper body above the legs under it is."""
    m = _mapper()
    upper = np.array(_piece(m, 0.0, 2.0, 0.25, 1.3, 20.0))
    bag = np.array(_piece(m, 0.32, 2.0, 0.0, 0.5, 20.0))
    legs = np.array(_piece(m, 0.0, 2.0, 0.0, 0.3, 20.0))
    h = float(expected_person_heights(m, [bag], 1.75)[0])
    gap = bag[0] - (upper[0] + upper[2])
    assert 0 < gap <= 0.1 * h  # apart, but within the x gap a stack allows
    assert stack_union(bag, h, upper, h, **KW, side_overlap=1.0) is not None  # the old rule
    assert stack_union(bag, h, upper, h, **KW, side_overlap=0.25) is None
    assert stack_union(legs, h, upper, h, **KW, side_overlap=0.25) is not None
