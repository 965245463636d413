"""Streaming video pipeline: the same tracks as the offline run on the same frames."""

from __future__ import annotations

import copy
import dataclasses
import json
import shutil
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from pipeline.config import override
from pipeline.video.run import VideoPipelineConfig, run_video
from pipeline.video.stream import StreamingVideoRun

pytestmark = pytest.mark.render

#: the tiny 160×128 camera of tests/conftest.py (see tests/pipeline/video/test_run.py);
#: a 40-frame background warm-up, so most frames are tracked live, after the warm-up
TINY = {
    "n_background": 40,
    "background": {"scale": 1.0},
    "bridge_size": [3, 5],
    "min_blob_area": 15,
    "detect_every": 0,
}


def _same_run(a: Path, b: Path) -> None:
    assert (a / "cam" / "tracks.txt").read_text() == (b / "cam" / "tracks.txt").read_text()
    assert pq.read_table(a / "tracks_ground.parquet").equals(
        pq.read_table(b / "tracks_ground.parquet")
    )
    ea, eb = (json.loads((d / "events.json").read_text()) for d in (a, b))
    assert ea == eb


def test_pushed_jpeg_frames_give_the_offline_tracks(tiny_clip, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(tiny_clip, ds)
    (ds / "cam" / "frames" / "000070.jpg").unlink()  # a gap, both offline and streamed
    cfg = override(VideoPipelineConfig(), TINY)
    run_video(ds, tmp_path / "offline", cfg)
    manifest = json.loads((ds / "manifest.json").read_text())
    cam = manifest["sensors"][0]
    calib = json.loads((ds / "cam" / "calibration.json").read_text())
    stream = StreamingVideoRun(cam, calib, cam["frames"], cfg)
    assert stream.delay_frames == 40
    for f in range(cam["frames"]):
        path = ds / "cam" / "frames" / f"{f:06d}.jpg"
        if path.is_file():
            stream.push(f, path.read_bytes())
    doc = stream.finish(tmp_path / "stream", ds, manifest)
    assert doc["streamed"] and doc["tracking_started_at_frame"] == 39
    assert doc["cameras"][0]["gaps"] == [{"frame": 70, "problem": "missing"}]
    _same_run(tmp_path / "offline", tmp_path / "stream")
    with pytest.raises(ValueError, match="must increase"):
        stream.push(3, None)


def test_stream_end_to_end_matches_generate_then_run(base_spec, write_spec, tmp_path):
    """Producer and consumer processes: the streamed frames are the dataset's frames, so
    the tracks equal those of ``generate`` + ``run_video``; the truth is the same."""
    from bench.stream import stream_end_to_end
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    spec = copy.deepcopy(base_spec)
    spec["duration"] = 4.0
    cfg = override(VideoPipelineConfig(), TINY)
    res = stream_end_to_end(
        str(write_spec(spec)), tmp_path / "e2e", config=cfg, background_frames=None
    )
    assert res["frames"] == 101 and res["frames_per_s"] > 0
    assert res["scores"]["ground_MOTA"] is not None
    ds, _ = generate(spec_from_dict(spec), tmp_path / "ds", seed=0, render=True)
    run_video(ds, tmp_path / "offline", cfg)
    _same_run(tmp_path / "offline", tmp_path / "e2e" / "run")
    truth = tmp_path / "e2e" / "truth-dataset" / "truth"
    for name in ("trajectories.parquet", "events.json"):
        assert (truth / name).read_bytes() == (ds / "truth" / name).read_bytes()
    # projected box truth: same full-extent boxes as the mask-based truth
    a = pq.read_table(truth / "boxes_cam.parquet").to_pandas()
    b = pq.read_table(ds / "truth" / "boxes_cam.parquet").to_pandas()
    assert a[["frame", "id", "full_x0", "full_y1"]].equals(b[["frame", "id", "full_x0", "full_y1"]])
    manifest = json.loads((tmp_path / "e2e" / "truth-dataset" / "manifest.json").read_text())
    assert manifest["sensors"][0]["streamed"] and manifest["sensors"][0]["box_truth"] == "projected"


def test_two_camera_stream_matches_the_offline_two_camera_run(base_spec, write_spec, tmp_path):
    """Frames of two cameras interleaved on one queue reach their own camera's pipeline:
    the streamed tracks of both equal ``run_video`` tracking both cameras."""
    from bench.stream import stream_end_to_end
    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    spec = copy.deepcopy(base_spec)
    spec["duration"] = 4.0
    other = {**spec["sensors"]["cameras"][0], "name": "camb", "position": [4.5, 0.5, 3.0]}
    spec["sensors"]["cameras"].append(other)
    cfg = override(VideoPipelineConfig(), TINY)
    cfg = dataclasses.replace(cfg, cameras=("cam", "camb"))
    res = stream_end_to_end(
        str(write_spec(spec)), tmp_path / "e2e", config=cfg, background_frames=None,
        cameras=["cam", "camb"],
    )  # fmt: skip
    assert res["cameras"] == ["cam", "camb"] and res["frames"] == 2 * 101 and res["ticks"] == 101
    ds, _ = generate(spec_from_dict(spec), tmp_path / "ds", seed=0, render=True)
    run_video(ds, tmp_path / "offline", cfg)
    _same_run(tmp_path / "offline", tmp_path / "e2e" / "run")
    for cam in ("cam", "camb"):
        a, b = (d / cam / "tracks.txt" for d in (tmp_path / "offline", tmp_path / "e2e" / "run"))
        assert a.read_text() == b.read_text() and a.read_text()
