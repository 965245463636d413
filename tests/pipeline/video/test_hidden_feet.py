"""Head-based ground points where a bag or a nearer person hides the feet
(:mod:`pipeline.video.hidden_feet`)."""

from __future__ import annotations

import numpy as np

from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.hidden_feet import (
    HiddenFeetConfig,
    feet_hidden,
    head_ground_points,
    head_heights,
)


def _person_box(m: GroundPlaneMapper, xy, height: float, width_px: float = 30.0):
    """Box (x, y, w, h) px whose bottom-centre is the ground point ``xy`` and whose
    top-centre is the image of the point ``height`` above it."""
    foot = m.world_to_image([[xy[0], xy[1], 0.0]])[0]
    head = m.world_to_image([[xy[0], xy[1], height]])[0]
    return (foot[0] - width_px / 2, head[1], width_px, foot[1] - head[1])


def test_feet_hidden_by_a_bag_in_front_not_by_a_person_beside() -> None:
    cfg = HiddenFeetConfig()
    person = (100.0, 100.0, 40.0, 100.0)
    bag = (110.0, 170.0, 20.0, 32.0)  # its bottom 2 px below the person's
    assert feet_hidden(person, [bag], cfg)
    beside = (130.0, 98.0, 40.0, 104.0)  # a person beside: top as high
    assert not feet_hidden(person, [beside], cfg)
    aside = (150.0, 170.0, 20.0, 32.0)  # a bag not under the central column
    assert not feet_hidden(person, [aside], cfg)
    higher = (110.0, 150.0, 20.0, 20.0)  # ends 30 px above the feet
    assert not feet_hidden(person, [higher], cfg)
    below = (110.0, 205.0, 20.0, 30.0)  # a bag wholly below the feet: in front, not over
    assert not feet_hidden(person, [below], cfg)


def test_head_heights_recover_the_height_above_the_feet(pets_mapper) -> None:
    m = pets_mapper
    boxes = np.array([_person_box(m, (x, y), 1.7) for x, y in [(0, 0), (-2, 3), (1, 1)]])
    np.testing.assert_allclose(head_heights(m, boxes), 1.7, atol=0.02)


def test_a_hidden_foot_point_comes_from_the_head(pets_mapper) -> None:
    m = pets_mapper
    path = [(-2.0 + 0.05 * k, 1.0) for k in range(40)]
    boxes = np.array([_person_box(m, p, 1.8) for p in path])
    hidden = np.zeros(len(boxes), dtype=bool)
    hidden[30:] = True
    # in the hidden frames the box ends lower (at the bottom of the bag in front)
    boxes[30:, 3] += 25.0
    xy = head_ground_points(m, boxes, hidden, HiddenFeetConfig())
    # (the box top-centre is over the foot in the image, not the image of the head:
    # a few cm off away from the image centre)
    np.testing.assert_allclose(xy, np.array(path), atol=0.05)
    plain = m.boxes_to_ground(boxes)
    assert np.hypot(*(plain[35] - path[35])) > 0.3  # the bottom point slides to the bag
    # too few seen frames to measure the height: the bottom points stay
    few = head_ground_points(m, boxes, hidden, HiddenFeetConfig(min_seen_frames=31))
    np.testing.assert_allclose(few, plain)


def test_the_height_is_measured_near_the_hidden_frames(pets_mapper) -> None:
    # 1.95 m tall boxes early on (skis on the shoulder), 1.75 m later: the hidden
    # frames at the end take the later height
    m = pets_mapper
    path = [(-1.0 + 0.01 * k, 1.0 - 0.01 * k) for k in range(120)]
    boxes = np.array([_person_box(m, p, 1.95 if k < 60 else 1.75) for k, p in enumerate(path)])
    hidden = np.zeros(len(boxes), dtype=bool)
    hidden[110:] = True
    boxes[110:, 3] += 25.0
    xy = head_ground_points(m, boxes, hidden, HiddenFeetConfig())
    np.testing.assert_allclose(xy[110:], np.array(path[110:]), atol=0.05)


def test_disabled_keeps_the_bottom_points(pets_mapper) -> None:
    m = pets_mapper
    boxes = np.array([_person_box(m, (0.0, 0.0), 1.7)] * 30)
    hidden = np.ones(30, dtype=bool)
    hidden[:26] = False
    boxes[26:, 3] += 20
    out = head_ground_points(m, boxes, hidden, HiddenFeetConfig(enabled=False))
    np.testing.assert_allclose(out, m.boxes_to_ground(boxes))


def test_objects_in_front_count_only_when_switched_on() -> None:
    from pipeline.video.hidden_feet import hidden_mask

    person, bag = (100.0, 100.0, 40.0, 100.0), (110.0, 170.0, 20.0, 32.0)
    frames = np.array([0, 1])
    boxes = np.array([person, person])
    per_frame = {0: [(1, person), (2, bag)], 1: [(1, person)]}
    assert not hidden_mask(1, frames, boxes, per_frame, HiddenFeetConfig()).any()
    on = hidden_mask(1, frames, boxes, per_frame, HiddenFeetConfig(in_front=True))
    assert on.tolist() == [True, False]


def test_a_tall_box_keeps_the_end_that_continues_the_track(pets_mapper) -> None:
    # a walk with 1.8 m boxes; from frame 30 on the box is 60 px taller
    m = pets_mapper
    path = [(-2.0 + 0.05 * k, 1.0) for k in range(40)]
    base = np.array([_person_box(m, p, 1.8) for p in path])
    none = np.zeros(len(base), dtype=bool)
    below = base.copy()  # someone nearer: the extra height is their feet below
    below[30:, 3] += 60.0
    xy = head_ground_points(m, below, none, HiddenFeetConfig())
    np.testing.assert_allclose(xy, np.array(path), atol=0.05)
    above = base.copy()  # someone farther: the extra height is their head above
    above[30:, 1] -= 60.0
    above[30:, 3] += 60.0
    xy = head_ground_points(m, above, none, HiddenFeetConfig())
    np.testing.assert_allclose(xy, np.array(path), atol=0.05)
    # the head alone (tall_continuity off) puts that walk more than 1 m too far
    head = head_ground_points(m, above, none, HiddenFeetConfig(tall_continuity=False))
    assert np.hypot(*(head[35] - path[35])) > 1.0
    # a box whose bottom slides down over a bag in front: the bottom is the bag's, and
    # where that bag's box covers it the head is kept although the bottom point drifts
    # with no jump
    slide = base.copy()
    slide[:, 3] += np.clip(np.arange(len(slide)) - 20, 0, None) * 6.0
    covered = np.arange(len(slide)) >= 20
    xy = head_ground_points(m, slide, none, HiddenFeetConfig(), covered)
    np.testing.assert_allclose(xy[30:], np.array(path[30:]), atol=0.05)
    drift = head_ground_points(m, slide, none, HiddenFeetConfig())
    assert np.hypot(*(drift[39] - path[39])) > 0.5


def test_the_covered_mask_ignores_the_in_front_switch() -> None:
    from pipeline.video.hidden_feet import hidden_mask

    person, bag = (100.0, 100.0, 40.0, 100.0), (110.0, 170.0, 20.0, 32.0)
    frames, boxes = np.array([0, 1]), np.array([person, person])
    per_frame = {0: [(1, person), (2, bag)], 1: [(1, person)]}
    out = hidden_mask(1, frames, boxes, per_frame, HiddenFeetConfig(), always=True)
    assert out.tolist() == [True, False]
