"""Damaged input ends in one line naming the file and the field, exit status 2 (issue 13.8).

Each case copies a tiny rendered clip (and an oracle run of it), damages one file, runs
``vigil`` in a subprocess and checks stderr: one line, no traceback, naming the file and
(where the damage is in a field) the field.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from contracts import paths

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]
pytestmark = pytest.mark.render


def vigil(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "300"}
    return subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=300, env=env)


def one_line(r: subprocess.CompletedProcess[str], *needles: str) -> str:
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def clip_and_run(tiny_clip, tmp_path_factory):
    """(dataset, oracle run of it) — pristine copies; tests copy them again."""
    base = tmp_path_factory.mktemp("damaged")
    ds = base / "ds"
    shutil.copytree(tiny_clip, ds)
    run = base / "run"
    r = vigil("run", str(ds), "--out", str(run), "--from-truth")
    assert r.returncode == 0, r.stderr
    return ds, run


@pytest.fixture
def dataset(clip_and_run, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(clip_and_run[0], ds)
    return ds


@pytest.fixture
def run(clip_and_run, tmp_path):
    """A copy of the oracle run whose run.json names a copy of the dataset."""
    ds = tmp_path / "ds"
    shutil.copytree(clip_and_run[0], ds)
    out = tmp_path / "run"
    shutil.copytree(clip_and_run[1], out)
    doc = json.loads((out / paths.RUN).read_text())
    doc["dataset"] = str(ds)
    (out / paths.RUN).write_text(json.dumps(doc, indent=2))
    return out


def _edit_json(path: Path, edit) -> None:
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def test_verify_manifest_files_a_list(dataset):
    _edit_json(dataset / paths.MANIFEST, lambda d: d.update(files=sorted(d["files"])))
    one_line(vigil("verify", str(dataset)), "manifest.json", "files")


def test_run_manifest_sensors_a_string(dataset, tmp_path):
    _edit_json(dataset / paths.MANIFEST, lambda d: d.update(sensors="cam"))
    one_line(vigil("run", str(dataset), "--out", str(tmp_path / "r")), "manifest.json", "sensors")
    assert not (tmp_path / "r" / paths.RUN).exists()


def test_score_truncated_parquet(run):
    p = run / paths.TRACKS_GROUND
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    one_line(vigil("score", str(run)), "tracks_ground.parquet", "corrupt parquet")
    assert not (run / paths.SCORES).exists()


def test_score_wrong_schema_parquet(run):
    p = run / paths.TRACKS_GROUND
    t = pq.read_table(p)
    t = t.set_column(t.schema.get_field_index("x"), "x", pa.array([str(v) for v in t["x"]]))
    pq.write_table(t, p)
    one_line(vigil("score", str(run)), "tracks_ground.parquet", "x: type string")


def test_score_events_without_luggage_id(run):
    ev = {"events": [{"type": "warning", "frame": 10}], "luggage": [], "persons_involved": 1}
    (run / paths.EVENTS).write_text(json.dumps(ev))
    one_line(vigil("score", str(run)), "events.json", "events[0].luggage_id")


def test_score_run_json_cameras_a_string(run):
    _edit_json(run / paths.RUN, lambda d: d.update(cameras="cam"))
    one_line(vigil("score", str(run)), "run.json", "cameras")


def test_score_run_json_without_cameras(run):
    """Found by the CLI property harness: a KeyError of the ground camera's name."""
    _edit_json(run / paths.RUN, lambda d: d.pop("cameras"))
    one_line(vigil("score", str(run)), "run.json", "cameras")


def test_truth_corrupt_events_json(dataset):
    p = dataset / paths.TRUTH_EVENTS
    p.write_bytes(p.read_bytes()[:40])
    one_line(vigil("truth", str(dataset)), "truth/events.json", "invalid JSON")


def test_truth_events_json_wrong_field(dataset):
    _edit_json(dataset / paths.TRUTH_EVENTS, lambda d: d.update(persons_involved="two"))
    one_line(vigil("truth", str(dataset)), "truth/events.json", "persons_involved")


def test_view_corrupt_calibration(dataset, tmp_path):
    (dataset / paths.calibration("cam")).write_text('{"R": [[1, 0, 0], [0, 1')
    r = vigil("view", str(dataset), "--rrd", str(tmp_path / "x.rrd"))
    one_line(r, "cam/calibration.json", "invalid JSON")


def test_view_calibration_wrong_field(dataset, tmp_path):
    _edit_json(dataset / paths.calibration("cam"), lambda d: d.update(R=[[1, 0, 0]]))
    r = vigil("view", str(dataset), "--rrd", str(tmp_path / "x.rrd"))
    one_line(r, "cam/calibration.json", "R")


def test_view_corrupt_spec(dataset, tmp_path):
    (dataset / paths.SPEC).write_bytes(b"\xff\xfe{")
    r = vigil("view", str(dataset), "--rrd", str(tmp_path / "x.rrd"))
    one_line(r, "spec.json", "not UTF-8")


def test_view_spec_without_floor(dataset, tmp_path):
    _edit_json(dataset / paths.SPEC, lambda d: d["environment"].pop("floor"))
    r = vigil("view", str(dataset), "--rrd", str(tmp_path / "x.rrd"))
    one_line(r, "spec.json", "environment.floor")


def test_config_not_utf8(dataset, tmp_path):
    cfg = tmp_path / "cfg.json"
    cfg.write_bytes(b'{"detect_every": \xff}')
    r = vigil("run", str(dataset), "--out", str(tmp_path / "r"), "--config", str(cfg))
    one_line(r, "cfg.json", "not UTF-8")
    assert not (tmp_path / "r").exists()


def test_config_nested_block_a_number(dataset, tmp_path):
    cfg = tmp_path / "cfg.json"
    cfg.write_text('{"background": 5}')
    r = vigil("run", str(dataset), "--out", str(tmp_path / "r"), "--config", str(cfg))
    one_line(r, "cfg.json", "background")
    assert not (tmp_path / "r" / paths.RUN).exists()
