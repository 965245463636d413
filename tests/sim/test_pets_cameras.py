"""The four PETS-like cameras: geometry, calibrations, synchronised frames, selection."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from contracts.camera import PinholeCamera
from contracts.errors import VigilError
from scenarios.registry import resolve

PETS = ["pets-s1", "pets-s2", "pets-s3", "pets-s4", "pets-s5", "pets-s6", "pets-s7",
        "pets-theft", "pets-swap", "pets-loiter", "pets-split", "pets-meet", "pets-seated",
        "pets-busy"]  # fmt: skip
#: the luggage area of the PETS scripts (m, world frame)
BAG = np.array([0.3, -0.5, 0.0])


def test_every_pets_scenario_has_four_cameras_cam3_first() -> None:
    """Every PETS spec extends the concourse and keeps its cameras (read from the YAML:
    resolving all of them takes seconds)."""
    import yaml

    specs = Path(__file__).parents[2] / "scenarios" / "specs"
    base = yaml.safe_load((specs / "_concourse.yaml").read_text())
    assert [c["name"] for c in base["sensors"]["cameras"]] == ["cam3", "cam1", "cam2", "cam4"]
    for name in PETS:
        doc = yaml.safe_load((specs / f"{name}.yaml").read_text())
        assert doc["extends"] == "_concourse.yaml" and "sensors" not in doc, name


def test_cam3_is_the_one_camera_concourse_camera() -> None:
    """cam3's parameters are those of the single-camera concourse (its bytes depend on
    them; the held-out renders are of this camera)."""
    spec, _ = resolve("pets-s1")
    c = spec.sensors.cameras[0].model_dump()
    assert c == {"name": "cam3", "width": 720, "height": 576, "fps": 25.0, "fx": 900.0,
                 "fy": 900.0, "cx": None, "cy": None, "dist": (0.0,) * 5,
                 "position": (7.0, -7.0, 5.5), "look_at": (-1.0, 1.5, 0.0),
                 "noise_sigma": 2.5, "jpeg_quality": 85, "jitter_px": None}  # fmt: skip


def test_heights_distances_and_bearings_differ_one_close() -> None:
    spec, _ = resolve("pets-s1")
    cams = {c.name: PinholeCamera.from_spec(c) for c in spec.sensors.cameras}
    height = {n: c.center[2] for n, c in cams.items()}
    dist = {n: float(np.linalg.norm(c.center[:2] - BAG[:2])) for n, c in cams.items()}
    bearing = {n: np.degrees(np.arctan2(*(c.center[:2] - BAG[:2])[::-1])) for n, c in cams.items()}
    assert len({round(h, 1) for h in height.values()}) == 4
    assert min(dist, key=dist.get) == "cam4" and dist["cam4"] < 0.6 * dist["cam3"]
    assert min(height, key=height.get) == "cam4"
    b = sorted(bearing.values())
    gaps = np.diff([*b, b[0] + 360])
    assert gaps.min() > 40  # four distinct directions around the bag


def test_a_world_point_projects_consistently_into_all_four_calibrations() -> None:
    """A point on the floor near the bag and one 1.7 m above it: each calibration (as
    written to calibration.json) projects both inside its image, maps the floor pixel
    back to the same floor point, and the head above the feet (smaller v)."""
    spec, _ = resolve("pets-s7")
    pts = np.array([[0.8, -0.2, 0.0], [0.8, -0.2, 1.7]])
    for c in spec.sensors.cameras:
        cam = PinholeCamera.from_dict(json.loads(json.dumps(PinholeCamera.from_spec(c).to_dict())))
        uv, ok = cam.project(pts)
        assert ok.all(), c.name
        assert (uv[:, 0] >= 0).all() and (uv[:, 0] < cam.width).all(), c.name
        assert (uv[:, 1] >= 0).all() and (uv[:, 1] < cam.height).all(), c.name
        assert uv[1, 1] < uv[0, 1], c.name
        back = cam.pixel_to_ground(uv[:1])
        assert np.allclose(back[0, :2], pts[0, :2], atol=1e-6), c.name


@pytest.fixture(scope="module")
def four_cam_clip(tmp_path_factory) -> Path:
    """The tiny test room (tests/conftest.py) seen by four 64×48 cameras from different
    sides and heights, 1.2 s (31 frames each): the owner walks in from 0 s."""
    import copy

    from scenarios.spec import spec_from_dict
    from sim.generate import generate
    from tests.conftest import BASE

    d = copy.deepcopy(BASE)
    d["duration"] = 1.2
    d["actors"][0]["timeline"][0]["enter"]["at"] = 0.0
    d["actors"][0]["timeline"][0]["enter"]["point"] = [-2.0, 0.0]
    one = {"width": 64, "height": 48, "fx": 60, "fy": 60, "look_at": [0.0, 0.0, 0.0]}
    d["sensors"]["cameras"] = [
        {"name": "cam3", "position": [4.0, -4.0, 3.5], **one},
        {"name": "cam1", "position": [-4.5, -3.0, 4.5], **one},
        {"name": "cam2", "position": [0.5, 4.5, 4.0], **one},
        {"name": "cam4", "position": [-1.0, -3.0, 1.8], **one},
    ]
    out, _ = generate(spec_from_dict(d), tmp_path_factory.mktemp("cams") / "ds", seed=0)
    return out


def test_four_frames_of_a_tick_share_the_timestamp(four_cam_clip: Path) -> None:
    """Same frame count and rate in every camera, and frame k of every camera shows the
    simulator state of frame k: the person's full box there contains the projection,
    through that camera's calibration file, of their truth position at frame k."""
    man = json.loads((four_cam_clip / "manifest.json").read_text())
    cams = [s for s in man["sensors"] if s["type"] == "camera"]
    assert [c["name"] for c in cams] == ["cam3", "cam1", "cam2", "cam4"]
    assert {c["frames"] for c in cams} == {31} and {c["fps"] for c in cams} == {25.0}
    traj = pq.read_table(four_cam_clip / "truth" / "trajectories.parquet").to_pydict()
    person = {f: (x, y, t) for f, i, x, y, t in zip(traj["frame"], traj["id"], traj["x"],
              traj["y"], traj["t"], strict=True) if i == 1}  # fmt: skip
    assert all(abs(t - f / 25.0) < 1e-9 for f, (_, _, t) in person.items())
    for c in cams:
        frames = sorted((four_cam_clip / c["name"] / "frames").iterdir())
        assert [f.name for f in frames] == [f"{k:06d}.jpg" for k in range(31)]
        cam = PinholeCamera.from_dict(json.loads((four_cam_clip / c["calibration"]).read_text()))
        b = pq.read_table(four_cam_clip / "truth" / f"boxes_{c['name']}.parquet").to_pydict()
        rows = [k for k, i in enumerate(b["id"]) if i == 1]
        assert len(rows) > 20, c["name"]
        inside = 0
        for k in rows:
            x, y, _ = person[b["frame"][k]]
            uv, ok = cam.project(np.array([[x, y, 0.9]]))
            assert ok[0], c["name"]
            if not (2 <= uv[0, 0] <= cam.width - 2 and 2 <= uv[0, 1] <= cam.height - 2):
                continue  # (full boxes are clipped to the image)
            inside += 1
            assert b["full_x0"][k] - 0.5 <= uv[0, 0] <= b["full_x1"][k] + 0.5, c["name"]
            assert b["full_y0"][k] - 0.5 <= uv[0, 1] <= b["full_y1"][k] + 0.5, c["name"]
        assert inside > 8, c["name"]


def test_selected_camera_has_the_bytes_of_the_full_generation(four_cam_clip, tmp_path) -> None:
    from scenarios.spec import spec_from_dict

    spec = json.loads((four_cam_clip / "spec.json").read_text())
    from sim.generate import generate

    out, summary = generate(spec_from_dict(spec), tmp_path / "one", seed=0, cameras=["cam4"])
    assert summary["cameras"] == ["cam4"]
    for k in range(31):
        f = f"cam4/frames/{k:06d}.jpg"
        assert (out / f).read_bytes() == (four_cam_clip / f).read_bytes()
    assert not (out / "cam3").exists()


def test_unknown_camera_is_one_error(tmp_path) -> None:
    from sim.generate import generate

    spec, _ = resolve("pets-s1")
    with pytest.raises(VigilError, match="no camera named 'cam9'"):
        generate(spec, tmp_path / "x", cameras=["cam9"], render=False)


def test_mot_and_coco_export_one_sequence_per_camera(four_cam_clip, tmp_path) -> None:
    from bench.export import export_dataset

    doc = export_dataset(four_cam_clip, "mot", tmp_path / "mot")
    seqs = doc["sequences"]
    assert sorted(s["camera"] for s in seqs.values()) == ["cam1", "cam2", "cam3", "cam4"]
    for name in seqs:
        ini = (tmp_path / "mot" / name / "seqinfo.ini").read_text()
        assert "seqLength=31" in ini and "frameRate=25" in ini and "imWidth=64" in ini
    coco = export_dataset(four_cam_clip, "coco", tmp_path / "coco")
    assert sorted(coco["cameras"]) == ["cam1", "cam2", "cam3", "cam4"]
    assert all(v["images"] == 31 for v in coco["cameras"].values())


def test_video_pipeline_tracks_cam3_by_default_and_every_camera_when_fusing(
    four_cam_clip, tmp_path
) -> None:
    from pipeline.config import override
    from pipeline.video.run import VideoPipelineConfig, run_video

    tiny = {"n_background": 50, "bridge_size": [3, 5], "min_blob_area": 10, "detect_every": 0}
    doc = run_video(four_cam_clip, tmp_path / "one", override(VideoPipelineConfig(), tiny))
    assert doc["tracked_cameras"] == ["cam3"] and doc["ground_camera"] == "cam3"
    assert doc["fusion"] is None and not (tmp_path / "one" / "cam1").exists()
    fused = override(VideoPipelineConfig(), {**tiny, "fusion": {"enabled": True}})
    doc = run_video(four_cam_clip, tmp_path / "four", fused)
    assert doc["tracked_cameras"] == ["cam3", "cam1", "cam2", "cam4"]
    assert sorted(doc["fusion"]["tracks_in"]) == ["cam1", "cam2", "cam3", "cam4"]
    assert all((tmp_path / "four" / c / "tracks.txt").is_file() for c in doc["tracked_cameras"])
    assert (tmp_path / "four" / "tracks_ground.parquet").is_file()
    with pytest.raises(VigilError, match="not tracked"):
        run_video(four_cam_clip, tmp_path / "bad", override(fused, {"cameras": ["cam1"]}))
