"""``vigil run`` and ``vigil score``: outputs, tables, --force, --from-truth, and one clear
error line for bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sim.dataset import FORMAT_VERSION

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]
TINY = {
    "n_background": 100,
    "background": {"scale": 1.0},
    "bridge_size": [3, 5],
    "min_blob_area": 15,
    "detect_every": 0,
}


def vigil(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=300, env=env)


def one_error_line(r: subprocess.CompletedProcess[str], needle: str) -> None:
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert needle in lines[0], lines[0]


@pytest.mark.render
def test_run_then_score(tiny_clip, tmp_path):
    cfg = tmp_path / "tiny.json"
    cfg.write_text(json.dumps(TINY))
    run = tmp_path / "run"
    r = vigil("run", str(tiny_clip), "--out", str(run), "--config", str(cfg))
    assert r.returncode == 0, r.stderr
    assert "run written to" in r.stdout and "video pipeline" in r.stdout
    r = vigil("score", str(run))
    assert r.returncode == 0, r.stderr
    assert "ground MOTA" in r.stdout and "persons involved" in r.stdout
    scores = json.loads((run / "scores.json").read_text())
    assert scores["scenario"] == "tiny" and scores["tracking"]["ground"]["GT"] > 0
    # a second run into the same directory needs --force
    one_error_line(vigil("run", str(tiny_clip), "--out", str(run)), "use --force")


@pytest.mark.render
def test_from_truth_scores_one(tiny_clip, tmp_path):
    run = tmp_path / "oracle"
    r = vigil("run", str(tiny_clip), "--out", str(run), "--from-truth")
    assert r.returncode == 0 and "oracle pipeline" in r.stdout, r.stderr
    r = vigil("score", str(run))
    assert r.returncode == 0, r.stderr
    assert "1.000 / 1.000" in r.stdout


def test_bad_inputs_one_line(tmp_path):
    one_error_line(vigil("run", str(tmp_path), "--out", str(tmp_path / "r")), "no manifest.json")
    one_error_line(vigil("score", str(tmp_path)), "run.json: missing file")
    laser = tmp_path / "laser"
    laser.mkdir()
    (laser / "manifest.json").write_text(
        json.dumps({"format_version": FORMAT_VERSION, "sensors": [{"name": "l1", "type": "laser"}]})
    )
    import importlib.util

    has_laser = importlib.util.find_spec("pipeline.laser.run") is not None
    # without a laser pipeline: that message; with one: still a single clear line
    needle = "" if has_laser else "no pipeline for laser datasets"
    one_error_line(vigil("run", str(laser), "--out", str(tmp_path / "r2")), needle)
    if not has_laser:
        assert not Path(tmp_path / "r2").exists()
