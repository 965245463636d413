"""The rerun recording of a dataset: it verifies, and the expected entities are in it."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from bench.rerun_view import write_recording
from scenarios.spec import spec_from_dict
from sim.generate import generate

pytestmark = pytest.mark.render


def _entities(rrd: Path) -> set[str]:
    from rerun.chunk import RrdReader

    return set(RrdReader(rrd).store().schema().entity_paths())


def test_recording_of_a_dataset(base_spec, tmp_path):
    base_spec["duration"] = 14.0
    ds, _summary = generate(spec_from_dict(base_spec), tmp_path / "ds", seed=0, render=True)
    rrd = tmp_path / "ds.rrd"
    out = write_recording(ds, rrd, stride=5)
    assert out["frames_logged"] == 71  # frames 0, 5, ..., 350
    ents = _entities(rrd)
    for e in (
        "/world/cam/image",
        "/world/cam",
        "/world/truth/1",
        "/world/truth/101",
        "/world/cam/image/truth/1",
        "/world/cam/image/truth/101",
        "/world/env/floor",
        "/world/env/props",
        "/events",
    ):
        assert e in ents, (e, sorted(ents))
    # the owner leaves > 3 m away: the bag gets its rings and the owner-distance plot
    assert "/world/luggage/101/rings" in ents
    assert "/plots/owner_distance/101" in ents
    rerun = shutil.which("rerun") or str(Path(__import__("sys").executable).parent / "rerun")
    r = subprocess.run(
        [rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr


def test_recording_of_a_laser_run(tmp_path):
    from pipeline.run import run_dataset
    from scenarios.registry import resolve

    spec, _ = resolve("lab-pingpong")
    ds, _ = generate(spec, tmp_path / "lab", seed=1, duration=30.0, render=False)
    run_dataset(ds, tmp_path / "run")
    rrd = tmp_path / "lab.rrd"
    out = write_recording(tmp_path / "run", rrd)
    ents = _entities(rrd)
    n_lasers = len(spec.sensors.lasers)
    assert out["scans_logged"] == n_lasers * 301  # 30 s at 10 Hz, scans 0..300
    for las in spec.sensors.lasers:
        assert f"/world/lasers/{las.name}/scan" in ents
    assert any(e.startswith("/world/pipeline/") for e in ents)
    assert any(e.startswith("/world/truth/") for e in ents)


def test_recording_of_a_video_run(base_spec, tmp_path):
    """A video run directory (with posteriors.parquet) records its tracks and posteriors
    (its posteriors were once read without their format: a TypeError)."""
    from pipeline.run import run_dataset

    base_spec["duration"] = 14.0
    ds, _ = generate(spec_from_dict(base_spec), tmp_path / "ds", seed=0, render=True)
    run_dataset(ds, tmp_path / "run")
    assert (tmp_path / "run" / "posteriors.parquet").is_file()
    rrd = tmp_path / "run.rrd"
    out = write_recording(tmp_path / "run", rrd, stride=10)
    assert out["frames_logged"] > 0
    ents = _entities(rrd)
    assert any(e.startswith("/world/cam/image/pipeline") for e in ents), sorted(ents)
    assert any(e.startswith("/plots/") for e in ents), sorted(ents)
