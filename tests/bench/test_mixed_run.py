"""A scene with a camera and two lasers: one ``vigil run`` runs both pipelines, one
``vigil score`` scores both (a 3-s concourse clip, camera at half PETS resolution)."""

from __future__ import annotations

import json

import pytest

from scenarios.registry import resolve
from scenarios.spec import spec_from_dict, spec_to_dict


@pytest.fixture(scope="module")
def mixed_run(tmp_path_factory):
    """Generate pets-s1's concourse with cam3 (360×288) and two waist-height lasers for
    3 s, then ``vigil run`` and ``vigil score`` it through the CLI."""
    from typer.testing import CliRunner

    from bench.cli import app
    from sim.generate import generate

    spec, _ = resolve("pets-s1")
    d = spec_to_dict(spec)
    d.update(name="mixed-concourse", duration=3.0)
    cam = d["sensors"]["cameras"][0]  # cam3 alone
    d["sensors"]["cameras"] = [cam]
    cam.update(width=360, height=288, fx=cam["fx"] / 2, fy=cam["fy"] / 2)
    d["sensors"]["laser_caster"] = "analytic"
    laser = {"height": 0.9, "rate_hz": 12.5}
    d["sensors"]["lasers"] = [
        {"name": "laser1", "position": [-11.5, -9.5], "yaw_deg": 45, **laser},
        {"name": "laser2", "position": [11.5, 9.5], "yaw_deg": -135, **laser},
    ]
    root = tmp_path_factory.mktemp("mixed")
    ds, _ = generate(spec_from_dict(d), root / "ds", seed=1)
    runner = CliRunner()
    r = runner.invoke(app, ["run", str(ds), "--out", str(root / "run")])
    assert r.exit_code == 0, r.output
    s = runner.invoke(app, ["score", str(root / "run")])
    assert s.exit_code == 0, s.output
    return ds, root / "run"


def test_one_run_runs_both_pipelines(mixed_run):
    ds, run = mixed_run
    manifest = json.loads((ds / "manifest.json").read_text())
    assert [s["type"] for s in manifest["sensors"]] == ["camera", "laser", "laser"]
    top = json.loads((run / "run.json").read_text())
    assert top["pipeline"] == "video" and top["sub_runs"] == {"laser": "laser"}
    assert (run / "cam3" / "tracks.txt").is_file()
    sub = json.loads((run / "laser" / "run.json").read_text())
    assert sub["pipeline"] == "laser"
    assert [la["name"] for la in sub["lasers"]] == ["laser1", "laser2"]
    assert (run / "laser" / "tracks_ground.parquet").is_file()


def test_one_score_scores_both(mixed_run):
    _, run = mixed_run
    scores = json.loads((run / "scores.json").read_text())
    laser_scores = json.loads((run / "laser" / "scores.json").read_text())
    assert scores["source"] == "video"
    assert "ground" in scores["tracking"] and "image" in scores["tracking"]
    assert scores["laser"] == laser_scores["laser"]
    assert "MOTA" in scores["laser"]["tracking"]
    assert scores["sub_runs"] == {"laser": "laser"}
