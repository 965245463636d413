"""Ground points of combined tracks (:func:`pipeline.video.run.ground_tracks_from_combined`)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pipeline.video.combine import CombinedObject, CombinedTracks
from pipeline.video.ground_plane import GroundPlaneMapper


def _image_box(m: GroundPlaneMapper, centre, size) -> tuple[float, float, float, float]:
    """Image bounding box (x, y, w, h) px of an axis-aligned 3-D box on the floor."""
    (cx, cy), (sx, sy, sz) = centre, size
    corners = [
        (cx + ax * sx / 2, cy + ay * sy / 2, az * sz)
        for ax, ay, az in itertools.product((-1, 1), (-1, 1), (0, 1))
    ]
    px = m.world_to_image(np.array(corners))
    x0, y0 = px.min(axis=0)
    x1, y1 = px.max(axis=0)
    return (float(x0), float(y0), float(x1 - x0), float(y1 - y0))


@pytest.mark.parametrize("size", [(0.22, 1.8, 0.2), (1.8, 0.22, 0.2), (0.45, 0.62, 0.24)])
def test_flat_luggage_ground_point_is_its_centre(size, pets_mapper) -> None:
    from pipeline.video.run import ground_tracks_from_combined

    m = pets_mapper
    centre = (0.43, -0.41)
    box = _image_box(m, centre, size)
    assert box[2] >= box[3]  # lying flat: wider than tall in the image
    frames = {f: [CombinedObject(1, "luggage", box)] for f in range(10)}
    tracks = CombinedTracks(frames=frames, sources={1: ("blob", 1)})

    def error(height: float) -> float:
        g = ground_tracks_from_combined(tracks, m, 25.0, flat_luggage_height_m=height)
        return float(np.hypot(g.x[0] - centre[0], g.y[0] - centre[1]))

    # the box centre seen as a floor point lies beyond the bag (the ray of a point half
    # its height up); on the plane at half its height it is within 6 cm (a long box
    # seen obliquely: its image box's centre is not quite the image of its centre)
    assert error(size[2]) < 0.06
    assert error(0.0) > error(size[2]) + 0.06
