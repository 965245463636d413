"""The pipeline config of the right type for a dataset (``vigil run --config FILE``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from contracts.errors import VigilError
from pipeline.config import build_config
from pipeline.laser.run import LaserPipelineConfig
from pipeline.run import config_for_dataset, pipeline_kind
from pipeline.video.run import VideoPipelineConfig
from sim.dataset import FORMAT_VERSION


def _fake(tmp_path, name, sensor_type):
    d = tmp_path / name
    d.mkdir()
    sensors = [{"name": "s1", "type": sensor_type}]
    (d / "manifest.json").write_text(
        json.dumps({"format_version": FORMAT_VERSION, "sensors": sensors})
    )
    return d


def test_build_config_types_and_errors():
    assert build_config("laser") == LaserPipelineConfig()
    cfg = build_config("laser", {"poses": "estimated", "tracker": {}})
    assert isinstance(cfg, LaserPipelineConfig) and cfg.poses == "estimated"
    assert isinstance(build_config("video", {"detect_every": 0}), VideoPipelineConfig)
    with pytest.raises(VigilError) as e:
        build_config("laser", {"detect_every": 0}, "laser config")
    assert e.value.field == "laser config.detect_every"
    with pytest.raises(VigilError, match="not a laser pipeline config"):
        build_config("laser", VideoPipelineConfig())
    with pytest.raises(VigilError, match="unknown pipeline"):
        build_config("sonar")


def test_config_for_dataset_follows_the_sensors(tmp_path):
    laser = _fake(tmp_path, "laser", "laser")
    camera = _fake(tmp_path, "camera", "camera")
    assert pipeline_kind({"sensors": [{"type": "laser"}]}) == "laser"
    assert pipeline_kind({"sensors": [{"type": "laser"}, {"type": "camera"}]}) == "video"
    with pytest.raises(VigilError, match="no pipeline"):
        pipeline_kind({"sensors": []})
    cfg = config_for_dataset(laser, {"activity": False})
    assert isinstance(cfg, LaserPipelineConfig) and cfg.activity is False
    assert isinstance(config_for_dataset(camera, {"detect_every": 0}), VideoPipelineConfig)
    with pytest.raises(VigilError) as e:
        config_for_dataset(laser, {"detect_every": 0})  # a video field on a laser dataset
    assert e.value.field == "detect_every"


@pytest.fixture(scope="module")
def short_lab(tmp_path_factory):
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("lab-pingpong")
    out, _ = generate(spec, tmp_path_factory.mktemp("lab") / "lab", seed=0, duration=12.0)
    return out


def _vigil(*args):
    env = {**os.environ, "COLUMNS": "200"}
    cmd = [sys.executable, "-c", "from bench.cli import main; main()", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)


def test_cli_run_config_on_a_laser_dataset(short_lab, tmp_path):
    good = tmp_path / "laser.json"
    good.write_text(json.dumps({"poses": "estimated", "activity": False}))
    run = tmp_path / "run"
    r = _vigil("run", str(short_lab), "--out", str(run), "--config", str(good))
    assert r.returncode == 0, r.stderr
    assert "laser pipeline" in r.stdout
    doc = json.loads((run / "run.json").read_text())
    assert doc["config"]["poses"] == "estimated" and doc["config"]["activity"] is False
    assert not (run / "activity.json").exists()
    bad = tmp_path / "video.json"
    bad.write_text(json.dumps({"detect_every": 0}))
    r = _vigil("run", str(short_lab), "--out", str(tmp_path / "r2"), "--config", str(bad))
    assert r.returncode == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert f"--config {bad}: detect_every: unknown field of LaserPipelineConfig" in lines[0]
    assert not (tmp_path / "r2").exists()
    r = _vigil("run", str(short_lab), "--out", str(tmp_path / "r3"), "--from-truth")
    assert r.returncode == 2 and "camera datasets" in r.stderr


@pytest.mark.parametrize(
    ("doc", "expect"),
    [
        ({"activity_config": {"segmentation": {"method": "bogus"}}},
         "activity_config.segmentation.method: Input should be 'auto', 'offline' or 'sliding'"),
        ({"activity_config": {"segmentaton": {"method": "auto"}}},
         "activity_config.segmentaton: unknown field of ActivityConfig"),
        ({"activity_config": {"anomaly_model": "poisson"}},
         "activity_config.anomaly_model: unknown field of ActivityConfig; moved to anomaly.model"),
        ({"tracker": {"gate_m": float("nan")}}, "tracker.gate_m: Input should be a finite number"),
    ],
)  # fmt: skip
def test_cli_run_rejects_bad_laser_and_activity_configs(short_lab, tmp_path, doc, expect):
    bad = tmp_path / "overrides.json"
    bad.write_text(json.dumps(doc))
    r = _vigil("run", str(short_lab), "--out", str(tmp_path / "r"), "--config", str(bad))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert f"error: --config {bad}: {expect}" in lines[0]
    assert not (tmp_path / "r").exists()
