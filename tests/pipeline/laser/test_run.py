"""End to end on a short generated lab session: run_laser → files → score_laser_run."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest


@pytest.fixture(scope="module")
def lab_clip(tmp_path_factory) -> Path:
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("lab-pingpong")
    out, _ = generate(spec, tmp_path_factory.mktemp("lab") / "lab", seed=0, duration=40.0)
    return out


def test_run_dispatch_and_score(lab_clip, tmp_path):
    from bench.score import score_run
    from pipeline.run import run_dataset

    run = tmp_path / "run"
    doc = run_dataset(lab_clip, run, config={"poses": "estimated"})
    assert doc["pipeline"] == "laser"
    assert Path(doc["dataset"]).is_absolute()
    for name in ("tracks_ground.parquet", "timing.json", "run.json", "registration.json",
                 "activity.json"):  # fmt: skip
        assert (run / name).is_file(), name
    table = pq.read_table(run / "tracks_ground.parquet")
    assert {"frame", "t", "id", "type", "x", "y"} <= set(table.column_names)
    assert set(table.column("type").to_pylist()) <= {"human"}
    reg = json.loads((run / "registration.json").read_text())
    assert reg["used_for_tracking"] == "estimated"
    # three lasers in the lab, 40 s: the people they share and the walls recover their
    # poses relative to laser1 (no pose prior), confidently
    assert reg["max_translation_error_m"] < 0.05
    assert reg["max_yaw_error_deg"] < 0.5
    assert reg["confident"] and reg["fallback"] is None and doc["poses"] == "estimated"
    assert any(p["source"] == "people+background" for p in reg["pairs"])
    text = (run / "registration.json").read_text()
    assert "Infinity" not in text and "NaN" not in text  # strict JSON
    act = json.loads((run / "activity.json").read_text())
    assert set(act) == {"tracks", "truth"}

    scores = score_run(run)
    assert json.loads((run / "scores.json").read_text())["laser"]["tracking"]["GT"] > 0
    laser = scores["laser"]
    assert laser["tracking"]["threshold_m"] == 0.5
    assert laser["tracking"]["MOTA"] > 0.6
    assert laser["tracking"]["IDF1"] > 0.6
    assert "session" in laser["segmentation"]
    assert laser["registration"]["used_for_tracking"] == "estimated"


def test_run_laser_refuses_a_camera_config(lab_clip, tmp_path):
    from contracts.errors import VigilError
    from pipeline.laser.run import run_laser

    with pytest.raises(VigilError):
        run_laser(lab_clip, tmp_path / "r", config=object())
    with pytest.raises(VigilError):
        run_laser(lab_clip, tmp_path / "r", config={"no_such_option": 1})
