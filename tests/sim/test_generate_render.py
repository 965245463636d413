"""End-to-end generation with rendering: frames, masks, boxes, manifest, determinism."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from scenarios.spec import spec_from_dict
from sim.dataset import verify_dataset
from sim.generate import generate

pytestmark = pytest.mark.render


@pytest.fixture
def small_spec(base_spec):
    base_spec["duration"] = 4.0
    return spec_from_dict(base_spec)


def test_generate_with_rendering(small_spec, tmp_path):
    out, _summary = generate(small_spec, tmp_path / "ds", seed=1, render=True)
    assert verify_dataset(out) == []
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["sensors"][0]["frames"] == 101  # 4 s at 25 fps, frames 0..100
    frames = sorted((out / "cam" / "frames").glob("*.jpg"))
    assert len(frames) == 101
    import cv2

    img = cv2.imread(str(frames[-1]))
    assert img.shape == (128, 160, 3)
    mask = cv2.imread(str(out / "cam" / "masks" / "000100.png"), cv2.IMREAD_UNCHANGED)
    assert mask.dtype == np.uint16 and set(np.unique(mask)) <= {0, 1}
    boxes = pq.read_table(out / "truth" / "boxes_cam.parquet").to_pandas()
    last = boxes[boxes.frame == 100]
    assert list(last.id) == [1]
    row = last.iloc[0]
    # the visible box lies inside the full-extent box (within a pixel) and matches the mask
    assert row.vis_x0 >= row.full_x0 - 1 and row.vis_x1 <= row.full_x1 + 1
    assert 0.5 < row.visible_fraction <= 1.0
    assert row.visible_px == int((mask == 1).sum())
    calib = json.loads((out / "cam" / "calibration.json").read_text())
    assert np.asarray(calib["K"]).shape == (3, 3)


def test_same_seed_identical_frames(small_spec, tmp_path):
    a, _ = generate(small_spec, tmp_path / "a", seed=2, render=True, duration=1.0)
    b, _ = generate(small_spec, tmp_path / "b", seed=2, render=True, duration=1.0)
    for sub in ("cam/frames/000020.jpg", "cam/masks/000020.png", "truth/trajectories.parquet"):
        assert (
            hashlib.sha256((a / sub).read_bytes()).digest()
            == hashlib.sha256((b / sub).read_bytes()).digest()
        ), sub


def test_frames_do_not_depend_on_worker_count(small_spec, tmp_path):
    a, _ = generate(small_spec, tmp_path / "a", seed=4, render=True, duration=1.0, workers=1)
    b, _ = generate(small_spec, tmp_path / "b", seed=4, render=True, duration=1.0, workers=2)
    ma = json.loads((a / "manifest.json").read_text())["files"]
    mb = json.loads((b / "manifest.json").read_text())["files"]
    differ = sorted(f for f in set(ma) | set(mb) if ma.get(f) != mb.get(f))
    assert not differ, differ
