"""The exports' box truth is the scorer's truth, row for row."""

from __future__ import annotations

import numpy as np
import pytest

from bench.export.boxes import box_truth
from bench.truth import truth_objects

pytestmark = pytest.mark.render


@pytest.mark.parametrize("min_visible", [0.2, 0.5])
def test_same_rows_boxes_and_dont_care_as_truth_objects(tiny_clip, pets_clip, min_visible):
    for ds, cam in ((tiny_clip, "cam"), (pets_clip, "cam3")):
        a, b = box_truth(ds, cam, min_visible), truth_objects(ds, cam, min_visible)
        assert len(a) == len(b) > 0
        np.testing.assert_array_equal(a.frame, b.frame)
        np.testing.assert_array_equal(a.id, b.id)
        np.testing.assert_array_equal(a.type, b.type)
        np.testing.assert_array_equal(a.visible, b.box)
        np.testing.assert_array_equal(a.ignore, b.ignore)
    assert (box_truth(tiny_clip, "cam").type == "luggage").any()
