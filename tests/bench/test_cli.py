"""The vigil CLI: listing, generating, and one clear error line for bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=300)


def test_scenarios_lists_registered():
    r = run("scenarios")
    assert r.returncode == 0
    for n in range(1, 8):
        assert f"pets-s{n}" in r.stdout


def test_generate_truth_only(tmp_path):
    r = run("generate", "pets-s3", "--out", str(tmp_path / "s3"), "--no-render")
    assert r.returncode == 0, r.stderr
    assert "dataset written to" in r.stdout
    assert (tmp_path / "s3" / "manifest.json").is_file()
    r = run("verify", str(tmp_path / "s3"))
    assert r.returncode == 0 and "all files match" in " ".join(r.stdout.split())


def test_bad_spec_one_line_no_traceback_nothing_written(tmp_path, base_spec):
    base_spec["actors"][0]["timeline"][1]["walk"]["speed"] = -1
    spec = tmp_path / "bad.yaml"
    spec.write_text(yaml.safe_dump(base_spec))
    out = tmp_path / "never"
    r = run("generate", str(spec), "--out", str(out), "--no-render")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert str(spec) in lines[0] and "actors[0].timeline[1].walk.speed" in lines[0]
    assert not out.exists()
    assert sorted(p.name for p in Path(tmp_path).iterdir()) == ["bad.yaml"]


def test_unknown_scenario(tmp_path):
    r = run("generate", "pets-s99", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "unknown scenario" in r.stderr
