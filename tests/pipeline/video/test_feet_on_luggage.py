"""A luggage box over the bottom of a person box hides the feet on any box, not only a
tall one (:func:`pipeline.video.hidden_feet.on_luggage_mask`,
:func:`~pipeline.video.hidden_feet.person_ground_points`, wired in
:func:`pipeline.video.run.ground_tracks_from_combined`)."""

from __future__ import annotations

import dataclasses

import numpy as np

from pipeline.video.combine import CombinedObject, CombinedTracks
from pipeline.video.ground_plane import GroundPlaneMapper
from pipeline.video.hidden_feet import (
    HiddenFeetConfig,
    feet_hidden,
    head_heights,
    on_luggage_mask,
)


def _person_box(m: GroundPlaneMapper, xy, height: float = 1.8, width_px: float = 30.0):
    """Box (x, y, w, h) px: bottom-centre at the image of ground point ``xy``, top-centre
    at the image of the point ``height`` above it."""
    foot = m.world_to_image([[xy[0], xy[1], 0.0]])[0]
    head = m.world_to_image([[xy[0], xy[1], height]])[0]
    return (foot[0] - width_px / 2, head[1], width_px, foot[1] - head[1])


def _bag_box(m: GroundPlaneMapper, xy, size=(0.4, 0.25, 0.6)):
    """Image box (x, y, w, h) px of an upright bag (axis-aligned box on the floor)."""
    (cx, cy), (sx, sy, sz) = xy, size
    corners = [
        (cx + ax * sx / 2, cy + ay * sy / 2, az * sz)
        for ax in (-1, 1)
        for ay in (-1, 1)
        for az in (0, 1)
    ]
    px = m.world_to_image(np.array(corners))
    (x0, y0), (x1, y1) = px.min(axis=0), px.max(axis=0)
    return (float(x0), float(y0), float(x1 - x0), float(y1 - y0))


def _union(a, b):
    x0, y0 = min(a[0], b[0]), min(a[1], b[1])
    x1, y1 = max(a[0] + a[2], b[0] + b[2]), max(a[1] + a[3], b[1] + b[3])
    return (x0, y0, x1 - x0, y1 - y0)


def test_a_bag_beside_the_central_column_counts_when_it_overlaps_enough() -> None:
    cfg = HiddenFeetConfig()
    person = (100.0, 100.0, 40.0, 100.0)  # central column x = 120
    bag = (122.0, 170.0, 20.0, 32.0)  # right of it, 18 of its 20 px inside the box
    assert not feet_hidden(person, [bag], cfg)
    assert feet_hidden(person, [bag], cfg, min_overlap=0.5)
    edge = (135.0, 170.0, 20.0, 32.0)  # 5 of 20 px inside
    assert not feet_hidden(person, [edge], cfg, min_overlap=0.5)
    frames = np.array([0, 1, 2])
    boxes = np.array([person] * 3)
    luggage = {0: [bag], 1: [edge]}
    assert on_luggage_mask(frames, boxes, luggage, cfg).tolist() == [True, False, False]
    off = HiddenFeetConfig(on_luggage=False)
    assert not on_luggage_mask(frames, boxes, luggage, off).any()


N = 54  # frames: the last union box is just short of the tall-box rule


def _walk_off(m: GroundPlaneMapper):
    """A person walking away from the camera (at (7, −7)) past a bag set down at frame
    40: from then on his box is the union of him and the bag in front of his feet.
    Returns (path (N, 2) m, combined tracks: person 1, bag 2)."""
    away = np.array([-1.0, 1.0]) / np.sqrt(2.0)
    path = np.array([(-0.5, -0.5) + (k - 40) * 0.05 * away for k in range(N)]) + 0.35 * away
    bag = _bag_box(m, (-0.5, -0.5))
    frames: dict[int, list[CombinedObject]] = {}
    for k, p in enumerate(path):
        box = _person_box(m, p)
        objs = [CombinedObject(1, "human", _union(box, bag) if k >= 40 else box)]
        if k >= 40:
            objs.append(CombinedObject(2, "luggage", bag))
        frames[k] = objs
    return path, CombinedTracks(frames=frames, sources={1: ("human", 1), 2: ("blob", 2)})


def test_a_person_leaving_his_bag_keeps_his_ground_point(pets_mapper) -> None:
    from pipeline.video.run import VideoPipelineConfig, ground_tracks_from_combined

    m = pets_mapper
    path, tracks = _walk_off(m)
    boxes = np.array([tracks.frames[k][0].box for k in range(N)])
    ratio = head_heights(m, boxes) / 1.8
    hf = HiddenFeetConfig()
    assert ratio[40:].max() < hf.tall_ratio  # not the tall-box rule
    assert ratio[40:].min() > hf.luggage_ratio  # but taller than he is: it ends below him
    cfg = VideoPipelineConfig().hidden_feet

    def error(hf: HiddenFeetConfig) -> np.ndarray:
        g = ground_tracks_from_combined(tracks, m, 25.0, smoothing_frames=1, hidden_feet=hf)
        person = g.id == 1
        return np.hypot(g.x[person] - path[:, 0], g.y[person] - path[:, 1])

    err = error(cfg)
    # the box's top-centre is over the foot in the image, not the image of the head:
    # a few cm off
    assert err.max() < 0.06
    # the session-9 rule: the bottom-centre point stays at the bag's near edge, 0.5 to
    # 1.2 m short of him
    old = error(dataclasses.replace(cfg, on_luggage=False))
    assert old[:40].max() < 0.06
    assert old[40:].min() > 0.5


def test_a_bag_lying_flat_or_beside_him_hides_no_feet(pets_mapper) -> None:
    from pipeline.video.run import ground_tracks_from_combined

    m = pets_mapper
    path = [(-1.0 + 0.02 * k, 0.5) for k in range(50)]
    boxes = np.array([_person_box(m, p) for p in path])
    boxes[1::2, 1] += 8.0  # a box top that jitters: the head point is not the foot point
    boxes[1::2, 3] -= 8.0
    skis = _bag_box(m, (-0.5, 0.4), (1.8, 0.22, 0.2))  # lying flat beside his feet
    x, y, w, h = boxes[40]
    upright = (x, y + 0.6 * h, w, 0.4 * h + 20.0)  # upright, in front of his feet at frame 40
    foot = m.boxes_to_ground(boxes)

    def ground(bag, union: bool = False) -> np.ndarray:  # the bag is set down at frame 30
        frames = {k: [CombinedObject(1, "human", tuple(boxes[k]))] for k in range(len(path))}
        for k in range(30, len(path)):
            if union:  # the blob of him and the bag: his box ends at the bag's bottom
                frames[k] = [CombinedObject(1, "human", _union(boxes[k], bag))]
            frames[k].append(CombinedObject(2, "luggage", bag))
        tracks = CombinedTracks(frames=frames, sources={1: ("human", 1), 2: ("blob", 2)})
        g = ground_tracks_from_combined(tracks, m, 25.0, hidden_feet=HiddenFeetConfig())
        return np.stack([g.x[g.id == 1], g.y[g.id == 1]], axis=1)

    bags = {k: [skis] for k in range(30, len(path))}
    covered = on_luggage_mask(np.arange(len(path)), boxes, bags, HiddenFeetConfig())
    assert covered.tolist() == [k >= 30 for k in range(len(path))]  # its box is over his bottom
    np.testing.assert_allclose(ground(skis), foot, atol=1e-9)
    # an upright bag beside him, his box no taller than he is: his feet are seen
    np.testing.assert_allclose(ground(upright), foot, atol=1e-9)
    # his box spanning it down to its bottom: the feet are the bag's, the head is his
    assert np.abs(ground(upright, union=True) - foot).max() > 0.05
