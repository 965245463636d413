import numpy as np
import pytest

from pipeline.video.blobs import BlobExtractor, HistogramSpec, hs_histogram
from pipeline.video.synthetic import MovingRect


def test_blobs_have_the_right_boxes(scene_blobs) -> None:
    rects = [
        MovingRect((10, 20, 20, 40), colour=(40, 40, 220)),
        MovingRect((100, 60, 30, 25), colour=(220, 60, 30)),
        MovingRect((70, 10, 4, 4), colour=(0, 220, 0)),  # 16 px: below min_area
    ]
    (blobs,) = scene_blobs(rects, 1, min_area=30)
    assert [b.box for b in blobs] == [(10, 20, 20, 40), (100, 60, 30, 25)]
    assert [b.area for b in blobs] == [800, 750]
    np.testing.assert_allclose(blobs[0].centroid, (19.5, 39.5))
    assert blobs[0].mask.shape == (40, 20) and blobs[0].mask.all()


def test_blob_histogram_peaks_at_object_colour(scene_blobs) -> None:
    red = MovingRect((10, 20, 20, 40), colour=(40, 40, 220))
    blue = MovingRect((100, 60, 30, 25), colour=(220, 60, 30))
    (blobs,) = scene_blobs([red, blue], 1)
    spec = HistogramSpec()
    for blob in blobs:
        assert blob.hist.shape == spec.shape
        assert blob.hist.sum() == pytest.approx(1.0, abs=1e-5)
    red_h = np.unravel_index(np.argmax(blobs[0].hist), spec.shape)[0]
    blue_h = np.unravel_index(np.argmax(blobs[1].hist), spec.shape)[0]
    assert red_h in (0, spec.h_bins - 1)  # hue ≈ 0 (red)
    assert 12 * spec.h_bins // 18 >= blue_h >= 9 * spec.h_bins // 18  # hue ≈ 105-115 (blue)


def test_histogram_of_empty_selection_is_zero() -> None:
    hsv = np.zeros((4, 4, 3), np.uint8)
    h = hs_histogram(hsv, np.zeros((4, 4), bool), HistogramSpec())
    assert h.sum() == 0


def test_extractor_validates_input() -> None:
    with pytest.raises(ValueError):
        BlobExtractor(connectivity=6)
    with pytest.raises(ValueError):
        BlobExtractor()(np.zeros((4, 4), np.uint8), np.zeros((5, 4, 3), np.uint8))
