import numpy as np
import pytest

from pipeline.video.boxes import (
    clip_box,
    cxcywh_to_xywh,
    iou_matrix,
    nms,
    overlap_min_matrix,
    paired_iou,
    union_box,
    xywh_to_cxcywh,
)


def test_iou_closed_form() -> None:
    a = [(0, 0, 10, 10)]
    b = [(5, 0, 10, 10), (20, 20, 5, 5), (0, 0, 10, 10)]
    np.testing.assert_allclose(iou_matrix(a, b), [[50 / 150, 0.0, 1.0]])
    np.testing.assert_allclose(paired_iou([a[0], a[0]], b[::2]), [50 / 150, 1.0])


def test_overlap_min_is_one_for_contained_box() -> None:
    ov = overlap_min_matrix([(0, 0, 100, 100)], [(10, 10, 5, 5), (90, 90, 20, 20)])
    np.testing.assert_allclose(ov, [[1.0, 100 / 400]])


def test_empty_inputs_have_empty_matrices() -> None:
    assert iou_matrix([], [(0, 0, 1, 1)]).shape == (0, 1)
    assert overlap_min_matrix([(0, 0, 1, 1)], np.zeros((0, 4))).shape == (1, 0)


def test_union_and_clip() -> None:
    assert union_box([(0, 0, 2, 2), (5, 6, 1, 1)]) == (0, 0, 6, 7)
    assert clip_box((-5, -5, 10, 10), 4, 4) == (0, 0, 4, 4)
    with pytest.raises(ValueError):
        union_box([])


def test_centre_conversion_round_trip() -> None:
    b = np.array([[1.0, 2.0, 4.0, 6.0]])
    np.testing.assert_allclose(xywh_to_cxcywh(b), [[3.0, 5.0, 4.0, 6.0]])
    np.testing.assert_allclose(cxcywh_to_xywh(xywh_to_cxcywh(b)), b)


def test_nms_keeps_best_of_overlapping() -> None:
    boxes = [(0, 0, 10, 10), (1, 0, 10, 10), (50, 50, 10, 10)]
    keep = nms(boxes, [0.5, 0.9, 0.1], iou_threshold=0.4)
    assert list(keep) == [1, 2]
    with pytest.raises(ValueError):
        nms(boxes, [1.0])
