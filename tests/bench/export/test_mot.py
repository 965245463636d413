"""MOTChallenge export: layout, class mapping, and TrackEval reading it unmodified."""

from __future__ import annotations

import configparser
import json
import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.export import export_dataset
from bench.export.mot import CLASS_DISTRACTOR, CLASS_LUGGAGE, CLASS_PEDESTRIAN, SEQMAP

pytestmark = pytest.mark.render


def _gt(out: Path, seq: str) -> np.ndarray:
    return np.loadtxt(out / seq / "gt" / "gt.txt", delimiter=",", ndmin=2)


def _tracker(root: Path, name: str, seq: str, rows: np.ndarray) -> Path:
    """A MOTChallenge result file (frame, id, box, conf 1, -1, -1, -1) of ``rows``."""
    d = root / name / "data"
    d.mkdir(parents=True, exist_ok=True)
    lines = [
        f"{int(r[0])},{int(r[1])},{r[2]!r},{r[3]!r},{r[4]!r},{r[5]!r},1,-1,-1,-1"
        for r in rows.tolist()
    ]
    (d / f"{seq}.txt").write_text("\n".join(lines) + "\n")
    return root


@pytest.fixture(scope="module")
def pets_mot(pets_clip, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("mot") / "mot"
    export_dataset(pets_clip, "mot", out)
    return out


def test_layout_seqinfo_seqmap_and_links(pets_clip, pets_mot):
    seq = "pets-s1-seed0-cam3"
    assert (pets_mot / SEQMAP).read_text() == f"name\n{seq}\n"
    ini = configparser.ConfigParser()
    ini.read(pets_mot / seq / "seqinfo.ini")
    s = ini["Sequence"]
    assert dict(s) == {"name": seq, "imdir": "img1", "framerate": "25", "seqlength": "151",
                       "imwidth": "720", "imheight": "576", "imext": ".jpg"}  # fmt: skip
    imgs = sorted(os.listdir(pets_mot / seq / "img1"))
    assert imgs[0] == "000001.jpg" and imgs[-1] == "000151.jpg" and len(imgs) == 151
    a, b = pets_clip / "cam3" / "frames" / "000000.jpg", pets_mot / seq / "img1" / "000001.jpg"
    assert os.path.samefile(a, b)  # same file system here: hard links
    doc = json.loads((pets_mot / "export.json").read_text())
    assert doc["frames"]["mode"] == "hard links" and doc["frames"]["linked"] == 151


def test_gt_rows_are_the_box_truth_with_mot17_classes(pets_clip, pets_mot):
    gt = _gt(pets_mot, "pets-s1-seed0-cam3")
    b = pq.read_table(pets_clip / "truth" / "boxes_cam3.parquet").to_pandas()
    b = b[b.visible_fraction > 0].sort_values(["frame", "id"])
    assert len(gt) == len(b)
    np.testing.assert_array_equal(gt[:, 0], b.frame + 1)
    np.testing.assert_array_equal(gt[:, 1], b.id)
    np.testing.assert_array_equal(gt[:, 2:6], np.stack(
        [b.vis_x0, b.vis_y0, b.vis_x1 - b.vis_x0, b.vis_y1 - b.vis_y0], 1))  # fmt: skip
    np.testing.assert_array_equal(gt[:, 8].astype(np.float32), b.visible_fraction)
    low = b.visible_fraction.to_numpy() <= 0.2
    assert low.any() and (~low).any()
    np.testing.assert_array_equal(gt[:, 7], np.where(low, CLASS_DISTRACTOR, CLASS_PEDESTRIAN))
    np.testing.assert_array_equal(gt[:, 6], np.where(low, 0, 1))


def test_trackeval_reads_it_unmodified_and_gt_as_tracker_is_perfect(
    pets_mot, tmp_path, run_trackeval
):
    seq = "pets-s1-seed0-cam3"
    gt = _gt(pets_mot, seq)
    ped = gt[gt[:, 7] == CLASS_PEDESTRIAN]
    r = run_trackeval(pets_mot, _tracker(tmp_path / "t", "ped", seq, ped), "ped")
    assert r["CLEAR"]["MOTA"] == 1.0 and r["Identity"]["IDF1"] == 1.0
    assert np.mean(r["HOTA"]["HOTA"]) == pytest.approx(1.0, abs=1e-12)
    assert r["CLEAR"]["CLR_TP"] == len(ped)
    # boxes on the hardly visible people too: matched to distractors, removed, no FP
    r = run_trackeval(pets_mot, _tracker(tmp_path / "t", "all", seq, gt), "all")
    assert r["CLEAR"]["CLR_FP"] == 0 and r["CLEAR"]["MOTA"] == 1.0
    # a box where nobody is counts (the test can fail)
    stray = np.array([[ped[0, 0], 999, 600.0, 400.0, 40.0, 90.0]])
    r = run_trackeval(pets_mot, _tracker(tmp_path / "t", "fp", seq, np.r_[ped[:, :6], stray]), "fp")
    assert r["CLEAR"]["CLR_FP"] == 1 and r["CLEAR"]["MOTA"] == pytest.approx(1 - 1 / len(ped))


def test_luggage_is_its_own_distractor_class(tiny_clip, tmp_path, run_trackeval):
    out = tmp_path / "mot"
    doc = export_dataset(tiny_clip, "mot", out)
    (seq,) = doc["sequences"]
    gt = _gt(out, seq)
    bag = gt[gt[:, 1] == 101]
    assert len(bag) > 0 and (bag[:, 7] == CLASS_LUGGAGE).all() and (bag[:, 6] == 0).all()
    assert doc["sequences"][seq]["gt_rows"]["luggage (12)"] == len(bag)
    # a class-agnostic tracker that boxes the bag as well is not penalised for it
    ped = gt[gt[:, 7] == CLASS_PEDESTRIAN]
    r = run_trackeval(out, _tracker(tmp_path / "t", "bag", seq, np.r_[ped, bag]), "bag")
    assert r["CLEAR"]["CLR_FP"] == 0 and r["CLEAR"]["MOTA"] == 1.0


def test_full_boxes_option(tiny_clip, tmp_path):
    out = tmp_path / "mot"
    doc = export_dataset(tiny_clip, "mot", out, boxes="full")
    (seq,) = doc["sequences"]
    gt = _gt(out, seq)
    b = pq.read_table(tiny_clip / "truth" / "boxes_cam.parquet").to_pandas()
    b = b[b.visible_fraction > 0].sort_values(["frame", "id"])
    full = np.stack([b.full_x0, b.full_y0, b.full_x1 - b.full_x0, b.full_y1 - b.full_y0], 1)
    np.testing.assert_allclose(gt[:, 2:6], full.astype(np.float64), rtol=0, atol=1e-4)
    assert doc["boxes"] == "full"
