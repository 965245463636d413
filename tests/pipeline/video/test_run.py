"""The video pipeline end to end on a tiny rendered clip: files, keys, sane values, gaps."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pyarrow.parquet as pq
import pytest

from contracts.errors import VigilError
from pipeline.config import override
from pipeline.video.mot_io import read_mot
from pipeline.video.run import VideoPipelineConfig, interpolate_trajectory, run_video
from pipeline.video.trajectory import Trajectory

#: the tiny 160×128 camera: full-resolution background, a small bridging kernel, small
#: blobs, a background learned before the bag is set down (frame 150), no HOG (people
#: are ~40 px tall here)
TINY = {
    "n_background": 100,
    "background": {"scale": 1.0},
    "bridge_size": [3, 5],
    "min_blob_area": 15,
    "detect_every": 0,
}


def tiny_config(**extra) -> VideoPipelineConfig:
    return override(VideoPipelineConfig(), {**TINY, **extra})


def test_interpolate_trajectory_fills_short_gaps():
    tr = Trajectory(1, {0: (0, 0, 10, 10), 4: (4, 8, 10, 10), 20: (0, 0, 1, 1)})
    out = interpolate_trajectory(tr, max_gap=5)
    assert out.frames == [0, 1, 2, 3, 4, 20]
    np.testing.assert_allclose(out.boxes[2], (2, 4, 10, 10))


def test_override_rejects_unknown_fields():
    with pytest.raises(VigilError, match=r"background\.nope"):
        override(VideoPipelineConfig(), {"background": {"nope": 1}})
    cfg = override(VideoPipelineConfig(), {"bridge_size": [1, 2]})
    assert cfg.bridge_size == (1, 2)


@pytest.mark.render
def test_run_video_writes_everything(tiny_clip, tmp_path):
    run = tmp_path / "run"
    doc = run_video(tiny_clip, run, tiny_config())
    for rel in (
        "cam/tracks.txt",
        "tracks_ground.parquet",
        "timing.json",
        "run.json",
        "events.json",
        "events_no_context.json",
        "posteriors.parquet",
    ):
        assert (run / rel).is_file(), rel
    assert doc["dataset"] == str(tiny_clip.resolve())
    assert doc["cameras"][0]["processed"] == 301 and doc["n_gaps"] == 0
    assert tuple(doc["config"]["bridge_size"]) == (3, 5)
    assert "numpy" in doc["versions"]

    ground = pq.read_table(run / "tracks_ground.parquet").to_pandas()
    assert list(ground.columns) == ["frame", "t", "id", "type", "x", "y"]
    assert set(ground.type) == {"human", "luggage"}
    bag = ground[ground.type == "luggage"]
    # the suitcase is set down at (0.5, 0) at frame 150
    assert abs(bag.frame.min() - 150) <= 10
    np.testing.assert_allclose(np.median(bag[["x", "y"]], axis=0), [0.5, 0.0], atol=0.25)
    assert len(read_mot(run / "cam" / "tracks.txt")) > 200

    events = json.loads((run / "events.json").read_text())
    assert events["events"] == []  # nobody leaves the bag for 30 s in 12 s
    assert len(events["drop_offs"]) == 1 and abs(events["drop_offs"][0]["frame"] - 150) <= 10
    assert events["persons_involved"] == 1
    no_ctx = json.loads((run / "events_no_context.json").read_text())
    assert no_ctx["contextual_rule"] is False and no_ctx["counts"]["tracked_luggage"] == 1
    post = pq.read_table(run / "posteriors.parquet").to_pandas()
    assert {"drop_off", "warning", "alarm"} <= set(post.model)
    assert post.posterior.between(0, 1).all()

    timing = json.loads((run / "timing.json").read_text())
    assert timing["frames"] == 301 and timing["frames_per_s"] > 0
    assert {"background", "blobs", "blob_tracker"} <= set(timing["stages_ms_per_frame"])


@pytest.mark.render
def test_gaps_are_skipped_and_reported(tiny_clip, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    (ds / "cam" / "frames" / "000120.jpg").unlink()
    (ds / "cam" / "frames" / "000121.jpg").write_bytes(b"not a jpeg")
    doc = run_video(ds, tmp_path / "run", tiny_config(max_frames=200))
    cam = doc["cameras"][0]
    assert cam["frames"] == 200 and cam["processed"] == 198
    assert [g["frame"] for g in cam["gaps"]] == [120, 121]
    assert cam["gaps"][0]["problem"] == "missing" and "corrupt" in cam["gaps"][1]["problem"]
    assert doc["n_gaps"] == 2


def test_not_a_dataset(tmp_path):
    with pytest.raises(VigilError, match=r"no manifest\.json"):
        run_video(tmp_path, tmp_path / "run")


@pytest.mark.render
def test_no_frames_is_one_clear_error(tiny_clip, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds, ignore=shutil.ignore_patterns("*.jpg", "masks"))
    with pytest.raises(VigilError, match=r"no frame could be read|none of the first"):
        run_video(ds, tmp_path / "run", tiny_config())
