"""Snapping detector boxes to the silhouette's vertical extent."""

from __future__ import annotations

import numpy as np

from pipeline.video.box_refine import RefineConfig, refine_to_foreground


def _person_mask(top: int, bottom: int, x0: int = 40, x1: int = 60) -> np.ndarray:
    fg = np.zeros((200, 120), np.uint8)
    fg[top : bottom + 1, x0:x1] = 255
    return fg


def test_box_snaps_to_the_silhouette_top_and_bottom() -> None:
    fg = _person_mask(50, 149)  # a 100 px silhouette, rows 50..149
    fg[100:102] = 0  # a 2-row belt that does not differ from the background
    box = (35.0, 62.0, 30.0, 80.0)  # detector box 12 px low at the top, 8 px short below
    assert refine_to_foreground(box, fg, RefineConfig()) == (35.0, 50.0, 30.0, 100.0)


def test_box_is_kept_when_the_silhouette_is_merged_or_absent() -> None:
    box = (35.0, 62.0, 30.0, 80.0)
    tall = _person_mask(20, 185)  # person + bag below: 166 px > 1.35 × 80
    assert refine_to_foreground(box, tall, RefineConfig()) == box
    empty = np.zeros((200, 120), np.uint8)
    assert refine_to_foreground(box, empty, RefineConfig()) == box
    gap = _person_mask(50, 149)
    gap[95:108] = 0  # centre row (102) is background
    assert refine_to_foreground(box, gap, RefineConfig()) == box
    assert refine_to_foreground(box, _person_mask(50, 149), RefineConfig(enabled=False)) == box


def test_sparse_rows_outside_the_band_do_not_extend_the_box() -> None:
    fg = _person_mask(50, 149)
    fg[150:170, 0:20] = 255  # another object beside, outside the central band
    fg[150:170, 49:50] = 255  # a 1-column sliver in the band: 1/15 < min_row_fill
    box = (35.0, 55.0, 30.0, 90.0)
    assert refine_to_foreground(box, fg, RefineConfig()) == (35.0, 50.0, 30.0, 100.0)


def _concourse_mapper():
    """Camera at (7, −7, 5.5) m looking at (−1, 1.5, 0) (the concourse's camera 3), f = 700
    px, no distortion."""
    from pipeline.video.ground_plane import GroundPlaneMapper

    c = np.array([7.0, -7.0, 5.5])
    z = np.array([-1.0, 1.5, 0.0]) - c
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    r = np.stack([x, np.cross(z, x), z])
    calib = {"width": 720, "height": 576, "K": [[700, 0, 360], [0, 700, 288], [0, 0, 1]],
             "dist": [0] * 5, "R": r.tolist(), "t": (-r @ c).tolist()}  # fmt: skip
    return GroundPlaneMapper(calib)


def test_a_bag_below_the_feet_does_not_become_the_ground_point() -> None:
    """An owner walking away from the camera, his bag just below his feet in the image:
    the closed (bridged) mask joins feet and bag; the refined box is implausibly tall
    for a person at its ground point, so the unbridged mask decides, and the ground
    point is the person's."""
    mapper = _concourse_mapper()
    feet_xy = np.array([0.0, 0.0])
    foot, head = mapper.world_to_image(np.array([[*feet_xy, 0.0], [*feet_xy, 1.75]]))
    top, bottom = round(head[1]), round(foot[1])  # the person's rows (102 px)
    cx = round(foot[0])
    raw = np.zeros((576, 720), np.uint8)
    raw[top : bottom + 1, cx - 12 : cx + 12] = 255
    raw[bottom + 9 : bottom + 41, cx - 15 : cx + 15] = 255  # the bag, 8 rows below the feet
    bridged = raw.copy()
    bridged[bottom + 1 : bottom + 9, cx - 12 : cx + 12] = 255  # the closing fills the gap
    h = bottom - top + 1
    det = (cx - 14.0, top + 2.0, 28.0, h + 6.0)  # a loose HOG box
    cfg = RefineConfig()
    tall = refine_to_foreground(det, bridged, cfg)  # no camera model: onto the bag
    assert tall == (det[0], float(top), det[2], float(h + 40))  # 1.29 × a 1.75 m person
    box = refine_to_foreground(det, bridged, cfg, mapper, raw)
    assert box == (det[0], float(top), det[2], float(h))
    xy = mapper.boxes_to_ground([box])[0]
    assert np.linalg.norm(xy - feet_xy) < 0.05  # on the feet (within a pixel row)
    assert np.linalg.norm(mapper.boxes_to_ground([tall])[0] - feet_xy) > 0.5
    # without the unbridged mask the detection is kept rather than the implausible box
    assert refine_to_foreground(det, bridged, cfg, mapper) == det
    # a plausible refinement is unchanged by the camera model
    assert refine_to_foreground(det, raw, cfg, mapper, raw) == box
