"""COCO export: pycocotools loads it and the RLEs decode to the dataset's masks exactly."""

from __future__ import annotations

import cv2
import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.export import export_dataset
from bench.export.coco import frame_annotations

pytestmark = [
    pytest.mark.render,
    # pycocotools 2.0 decode with NumPy 2 (its own __array__ call), harmless
    pytest.mark.filterwarnings("ignore:__array__ implementation:DeprecationWarning"),
]


def test_frame_annotations_closed_form():
    from pycocotools import mask as mask_utils

    m = np.zeros((4, 5), np.uint16)
    m[1:3, 1:4] = 7
    m[3, 4] = 300
    ids, areas, rles = frame_annotations(m)
    assert ids.tolist() == [7, 300] and areas.tolist() == [6, 1]
    np.testing.assert_array_equal(mask_utils.decode(rles[0]), (m == 7).astype(np.uint8))
    assert mask_utils.toBbox(rles).tolist() == [[1, 1, 3, 2], [4, 3, 1, 1]]
    assert frame_annotations(np.zeros((3, 3), np.uint16))[2] == []


@pytest.mark.parametrize("clip, cam", [("tiny_clip", "cam"), ("pets_clip", "cam3")])
def test_pycocotools_loads_and_masks_decode_exactly(clip, cam, request, tmp_path):
    from pycocotools import mask as mask_utils
    from pycocotools.coco import COCO

    ds = request.getfixturevalue(clip)
    out = tmp_path / "coco"
    doc = export_dataset(ds, "coco", out)
    coco = COCO(str(out / doc["cameras"][cam]["file"]))
    # every truth class is a category (movers' too), whether or not the clip has one
    names = [c["name"] for c in coco.loadCats(coco.getCatIds())]
    assert names == ["person", "luggage", "bicycle", "trolley", "pushchair"]
    boxes = pq.read_table(ds / "truth" / f"boxes_{cam}.parquet").to_pandas()
    vis = {(int(r.frame), int(r.id)): r for r in boxes.itertuples()}
    n_ann = 0
    for img in coco.loadImgs(coco.getImgIds()):
        assert (out / "images" / img["file_name"]).is_file()
        f = img["frame_id"]
        mask = cv2.imread(str(ds / cam / "masks" / f"{f:06d}.png"), cv2.IMREAD_UNCHANGED)
        rebuilt = np.zeros_like(mask)
        for a in coco.loadAnns(coco.getAnnIds(imgIds=img["id"])):
            bit = mask_utils.decode(a["segmentation"]).astype(bool)
            assert not (rebuilt[bit] != 0).any()  # instances do not overlap
            rebuilt[bit] = a["track_id"]
            assert a["area"] == bit.sum() and a["iscrowd"] == 0
            r = vis[(f, a["track_id"])]
            assert a["bbox"] == [r.vis_x0, r.vis_y0, r.vis_x1 - r.vis_x0, r.vis_y1 - r.vis_y0]
            assert a["visibility"] == pytest.approx(r.visible_fraction, abs=0)
            assert a["category_id"] == (1 if r.type == "person" else 2)
            n_ann += 1
        np.testing.assert_array_equal(rebuilt, mask)  # every pixel of every frame
    assert n_ann == int((boxes.visible_px > 0).sum()) > 0
    if clip == "tiny_clip":
        bag = coco.loadAnns(coco.getAnnIds(catIds=[2]))
        assert bag and {a["track_id"] for a in bag} == {101} and bag[0]["kind"] == "suitcase"
