"""Pipeline configs are validated like specs: strict types, documented ranges, NaN/±inf
and unknown keys rejected, nested ActivityConfig; one error line (file, field path) and
exit status 2 before any work starts, from `vigil run --config` and `vigil bench`."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import ValidationError

from contracts.errors import VigilError
from pipeline.activity.config import ActivityConfig, SegmentationConfig, activity_config
from pipeline.config import CONFIG_CLASSES, build_config, check_config
from pipeline.config_docs import config_reference
from pipeline.config_model import config_to_dict, override
from pipeline.laser.run import LaserPipelineConfig
from pipeline.video.run import VideoPipelineConfig

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("changes", "field", "problem"),
    [
        ({"min_track_frames": "ten"}, "min_track_frames", "valid integer"),
        ({"min_track_frames": "10"}, "min_track_frames", "valid integer"),
        ({"min_track_frames": 10.0}, "min_track_frames", "valid integer"),
        ({"min_track_frames": True}, "min_track_frames", "valid integer"),
        ({"detect_every": math.nan}, "detect_every", "valid integer"),
        ({"detect_every": -1}, "detect_every", "greater than or equal to 0"),
        ({"events": {"prior": math.nan}}, "events.prior", "finite number"),
        ({"background": {"scale": math.inf}}, "background.scale", "finite number"),
        ({"background": {"scale": -math.inf}}, "background.scale", "finite number"),
        ({"events": {"prior": 1.5}}, "events.prior", "less than 1"),
        ({"events": {"priorr": 0.5}}, "events.priorr", "unknown field of LeftLuggageConfig"),
        ({"bridge_size": [1]}, "bridge_size[1]", "Field required"),
        ({"background": 3}, "background", "expected a mapping"),
        ({"ground_camera": 3}, "ground_camera", "valid string"),
    ],
)
def test_video_overrides_are_validated(changes, field, problem):
    with pytest.raises(VigilError) as e:
        build_config("video", changes)
    assert e.value.field == field and problem in e.value.problem, e.value.message


@pytest.mark.parametrize(
    ("changes", "field", "problem"),
    [
        ({"activity_config": {"segmentation": {"method": "bogus"}}},
         "activity_config.segmentation.method", "'auto', 'offline' or 'sliding'"),
        ({"activity_config": {"anomaly": {"modle": "poisson"}}},
         "activity_config.anomaly.modle", "unknown field of AnomalyConfig"),
        ({"activity_config": {"anomaly_model": "poisson"}},
         "activity_config.anomaly_model", "moved to anomaly.model"),
        ({"activity_config": {"confidence": 0.5}},
         "activity_config.confidence", "moved to segmentation.confidence"),
        ({"activity_config": {"prediction": {"history_lengths": []}}},
         "activity_config.prediction", "at least one length"),
        ({"tracker": {"n_particles": 0}}, "tracker.n_particles", "greater than or equal to 1"),
        ({"poses": "guessed"}, "poses", "'stored' or 'estimated'"),
    ],
)  # fmt: skip
def test_laser_and_activity_overrides_are_validated(changes, field, problem):
    with pytest.raises(VigilError) as e:
        build_config("laser", changes)
    assert e.value.field == field and problem in e.value.problem, e.value.message


def test_construction_validates_too():
    with pytest.raises(ValidationError):
        ActivityConfig(segmentation="bogus")
    with pytest.raises(ValidationError):
        SegmentationConfig(method="bogus")
    with pytest.raises(ValidationError):
        VideoPipelineConfig(detect_every=math.nan)
    with pytest.raises(ValidationError):
        VideoPipelineConfig(unknown=1)


@pytest.mark.parametrize("cls", [*CONFIG_CLASSES.values(), ActivityConfig])
def test_defaults_are_within_the_documented_ranges_and_round_trip(cls):
    """Every default passes its own validation (the whole tree, re-validated from its
    dict), and a default config is unchanged by it."""
    default = cls()
    again = override(default, json.loads(json.dumps(config_to_dict(default))))
    assert again == default
    assert config_to_dict(again) == config_to_dict(default)


def test_overrides_keep_the_nested_defaults_and_types():
    cfg = build_config("video", {"background": {"scale": 1}, "bridge_size": [3, 7]})
    assert cfg.background.scale == 1.0 and isinstance(cfg.background.scale, float)
    assert cfg.background.shadow_chroma_max == VideoPipelineConfig().background.shadow_chroma_max
    assert cfg.bridge_size == (3, 7)
    acfg = activity_config({"anomaly": {"model": "poisson"}, "clustering": {"indoor_clusters": 4}})
    assert acfg.anomaly.model == "poisson" and acfg.clustering.indoor_clusters == 4
    assert acfg.segmentation == SegmentationConfig()
    laser = build_config("laser", {"activity_config": {"prediction": {"sequences": "track"}}})
    assert isinstance(laser, LaserPipelineConfig)
    assert laser.activity_config.prediction.sequences == "track"
    assert dataclasses.replace(laser, activity=False).activity_config == laser.activity_config


def test_check_config_names_the_file():
    with pytest.raises(VigilError) as e:
        check_config("video", {"detect_every": math.nan}, file="--config x.json")
    assert e.value.message.startswith("--config x.json: detect_every: ")


def test_docs_configs_md_is_up_to_date():
    assert (ROOT / "docs" / "configs.md").read_text() == config_reference()


def _vigil(*args, cwd=None):
    env = {**os.environ, "COLUMNS": "300"}
    cmd = [sys.executable, "-c", "from bench.cli import main; main()", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env, cwd=cwd)


@pytest.fixture(scope="module")
def tiny_camera_dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfg") / "ds"
    r = _vigil("generate", "pets-s1", "--out", str(out), "--duration", "1", "--no-render")
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize(
    ("doc", "expect"),
    [
        ('{"min_track_frames": "ten"}', "min_track_frames: Input should be a valid integer"),
        ('{"detect_every": NaN}', "detect_every: Input should be a valid integer, got nan"),
        ('{"events": {"prior": Infinity}}', "events.prior: Input should be a finite number"),
        ('{"detectevery": 5}', "detectevery: unknown field of VideoPipelineConfig"),
    ],
)
def test_cli_run_rejects_a_bad_config_before_any_work(tiny_camera_dataset, tmp_path, doc, expect):
    cfg = tmp_path / "overrides.json"
    cfg.write_text(doc)
    run = tmp_path / "run"
    r = _vigil("run", str(tiny_camera_dataset), "--out", str(run), "--config", str(cfg))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert f"error: --config {cfg}: {expect}" in lines[0]
    assert not run.exists()


@pytest.mark.parametrize(
    ("config", "expect"),
    [
        ({"min_track_frames": "ten"}, "pipelines[0].config.min_track_frames: "),
        ({"detect_every": math.nan}, "pipelines[0].config.detect_every: "),
    ],
)
def test_cli_bench_checks_pipeline_configs_before_anything_runs(tmp_path, config, expect):
    suite = tmp_path / "bad.yaml"
    doc = {"name": "bad", "scenarios": ["pets-s1"], "seeds": [0], "duration": 1,
           "variants": [{"name": "default"}],
           "pipelines": [{"name": "p", "config": config}]}  # fmt: skip
    suite.write_text(json.dumps(doc).replace("NaN", ".nan"))  # YAML's NaN
    out = tmp_path / "bench"
    r = _vigil("bench", str(suite), "--out", str(out))
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert f"error: {suite}: {expect}" in lines[0]
    assert not out.exists()
