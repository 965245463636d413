"""A rendered clip with a cyclist and a trolley: box truth, masks, COCO and MOT exports
carry their classes (160×128 camera, 0.5 s)."""

from __future__ import annotations

import copy
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.export import export_dataset

pytestmark = pytest.mark.render


@pytest.fixture(scope="module")
def movers_clip(tmp_path_factory):
    from scenarios.spec import spec_from_dict
    from sim.generate import generate
    from tests.conftest import BASE

    spec = copy.deepcopy(BASE)
    spec.update(duration=0.5, luggage=[])
    spec["actors"] = [
        {"id": 1, "type": "bicycle", "timeline": [
            {"enter": {"point": [-2.5, 0.5], "at": 0.0, "heading_deg": 0}},
            {"leave": {"via": [[4.5, 0.5]], "speed": 3.0}}]},
        {"id": 2, "pushes": {"kind": "trolley", "id": 3}, "timeline": [
            {"enter": {"point": [1.0, -1.5], "at": 0.0, "heading_deg": 180}},
            {"leave": {"via": [[-4.5, -1.5]], "speed": 1.0}}]},
    ]  # fmt: skip
    out, _ = generate(spec_from_dict(spec), tmp_path_factory.mktemp("movers") / "ds", seed=0)
    return out


def test_boxes_and_masks_carry_the_mover_classes(movers_clip):
    b = pq.read_table(movers_clip / "truth" / "boxes_cam.parquet").to_pandas()
    assert dict(zip(b.id, b.type, strict=True)) == {1: "bicycle", 2: "person", 3: "trolley"}
    import cv2

    m = cv2.imread(str(movers_clip / "cam" / "masks" / "000010.png"), cv2.IMREAD_UNCHANGED)
    assert {1, 2, 3} <= set(np.unique(m).tolist())


def test_coco_and_mot_exports_name_the_movers(movers_clip, tmp_path):
    from pycocotools.coco import COCO

    export_dataset(movers_clip, "coco", tmp_path / "coco")
    coco = COCO(str(tmp_path / "coco" / "annotations" / "instances_cam.json"))
    cats = {c["id"]: c["name"] for c in coco.loadCats(coco.getCatIds())}
    by_track = {a["track_id"]: cats[a["category_id"]] for a in coco.loadAnns(coco.getAnnIds())}
    assert by_track == {1: "bicycle", 2: "person", 3: "trolley"}

    export_dataset(movers_clip, "mot", tmp_path / "mot")
    seq = "tiny-seed0-cam"
    gt = np.loadtxt(tmp_path / "mot" / seq / "gt" / "gt.txt", delimiter=",", ndmin=2)
    assert {int(r[1]): int(r[7]) for r in gt} == {1: 2, 2: 1, 3: 8}
    doc = json.loads((tmp_path / "mot" / "export.json").read_text())
    assert doc["movers"] == {"1": "bicycle", "3": "trolley"}
