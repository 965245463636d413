"""The CLI's progress and result options: plain progress lines on stderr without a
terminal, ``--quiet`` (nothing on stderr on success), ``--json`` (one JSON document on
stdout, before or after the command), and progress never on stdout."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

VIGIL = [sys.executable, "-c", "from bench.cli import main; main()"]
#: a plain progress line of the simulation (sim.generate, truth only)
TICKS = re.compile(r"^generate pets-s3: simulate \d+/\d+ ticks \(\d+ %\)")
DONE = re.compile(r"^generate pets-s3: simulate done: \d+ ticks in [\d.]+ s")


def vigil(*args: str, period: str = "0") -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "VIGIL_PROGRESS_PERIOD": period, "COLUMNS": "200"}
    env.pop("VIGIL_PROGRESS", None)
    return subprocess.run([*VIGIL, *args], capture_output=True, text=True, timeout=300, env=env)


def generate(tmp_path: Path, *extra: str, period: str = "0") -> subprocess.CompletedProcess[str]:
    out = tmp_path / "s3"
    return vigil("generate", "pets-s3", "--no-render", "--duration", "3", "--out", str(out),
                 *extra, period=period)  # fmt: skip


def test_plain_progress_lines_without_a_terminal(tmp_path):
    r = generate(tmp_path)
    assert r.returncode == 0, r.stderr
    err = r.stderr.splitlines()
    assert sum(bool(TICKS.match(ln)) for ln in err) >= 5, r.stderr  # every 10 % at period 0
    assert DONE.match(err[-1]), r.stderr
    assert all(TICKS.match(ln) or DONE.match(ln) for ln in err), r.stderr
    # stdout: the human result only, never a progress line
    assert "dataset written to" in r.stdout
    assert "ticks (" not in r.stdout and "done:" not in r.stdout


def test_default_period_keeps_a_short_command_silent(tmp_path):
    r = generate(tmp_path, period="5")
    assert r.returncode == 0 and r.stderr == "", r.stderr


def test_quiet_prints_nothing_on_stderr(tmp_path):
    r = vigil("--quiet", "generate", "pets-s3", "--no-render", "--duration", "3",
              "--out", str(tmp_path / "q"), "--workers", "64")  # fmt: skip
    assert r.returncode == 0 and r.stderr == "", r.stderr  # no progress, no workers note
    assert "dataset written to" in r.stdout


@pytest.mark.parametrize("where", ["before", "after"])
def test_json_generate(tmp_path, where):
    flag = ["--json"]
    out = tmp_path / "j"
    cmd = ["generate", "pets-s3", "--no-render", "--duration", "3", "--out", str(out)]
    r = vigil(*(flag + cmd if where == "before" else cmd + flag))
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)  # the whole of stdout is one document
    assert set(doc) == {
        "dataset", "scenario", "seed", "ticks", "frames", "seconds", "events", "reference_check"
    }  # fmt: skip
    assert doc["dataset"] == str(out) and doc["scenario"] == "pets-s3" and doc["seed"] == 0
    assert doc["ticks"] == 76 and doc["seconds"] > 0
    assert doc["frames"] == {"cam3": 0, "cam1": 0, "cam2": 0, "cam4": 0}  # the four cameras
    assert any(TICKS.match(ln) for ln in r.stderr.splitlines())  # progress stays on stderr
    # verify --json on the dataset just written
    v = vigil("verify", str(out), "--json", "--quiet")
    assert v.returncode == 0 and v.stderr == ""
    assert json.loads(v.stdout) == {"dataset": str(out), "ok": True, "problems": []}


def test_json_error_is_one_stderr_line_and_no_stdout(tmp_path):
    r = vigil("--json", "generate", "pets-s99", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and r.stdout == ""
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "unknown scenario" in lines[0]


def test_json_scenarios_and_check(tmp_path):
    r = vigil("scenarios", "--json")
    assert r.returncode == 0
    names = [s["name"] for s in json.loads(r.stdout)["scenarios"]]
    assert "pets-s1" in names and all(set(s) == {"name", "description"}
                                      for s in json.loads(r.stdout)["scenarios"])  # fmt: skip
    r = vigil("--json", "--quiet", "check", "pets-s3", "--seeds", "1", "--duration", "1")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    doc = json.loads(r.stdout)
    assert set(doc) == {"scenario", "seeds", "passed", "failed"}
    assert doc["passed"] == 1 and doc["failed"] == 0 and doc["seeds"][0]["seed"] == 0


def test_help_documents_the_global_options():
    r = vigil("--help")
    assert r.returncode == 0
    assert "--quiet" in r.stdout and "--json" in r.stdout and "VIGIL_PROGRESS_PERIOD" in r.stdout


def test_bench_json_and_worker_progress_relayed(tmp_path):
    """bench --workers 2: the cells' own progress (generate, run) comes from the worker
    processes through the relay, prefixed by the cell id; --json has the documented keys."""
    suite = tmp_path / "tiny.yaml"
    suite.write_text("name: tiny\nscenarios: [lab-pingpong]\nseeds: [0, 1]\nduration: 3\n"
                     "render: false\n")  # fmt: skip
    r = vigil("bench", str(suite), "--out", str(tmp_path / "b"), "--workers", "2", "--json",
              "--force-workers")  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert set(doc) == {"suite", "results", "report_md", "report_html", "cells", "done",
                        "failed", "failures", "seconds"}  # fmt: skip
    assert (doc["suite"], doc["cells"], doc["done"], doc["failed"]) == ("tiny", 2, 2, 0)
    err = r.stderr.splitlines()
    for seed in (0, 1):
        cell = f"lab-pingpong__s{seed}__default__default"
        assert f"{cell}: generate lab-pingpong: simulate done: 61 ticks" in r.stderr, r.stderr
        assert any(ln.startswith(f"{cell}: run laser: track scans done: ") for ln in err)
    assert err[-1].startswith("bench tiny done: 2 cells in ")


def test_global_flags_lifted_from_after_the_command():
    from bench.cli import _lift_global_flags

    args = ["generate", "x", "--json", "--out", "d", "--quiet", "--json"]
    assert _lift_global_flags(args) == ["--json", "--quiet", "generate", "x", "--out", "d"]
    assert _lift_global_flags(["run", "d", "--", "--json"]) == ["run", "d", "--", "--json"]
    assert _lift_global_flags(["--quiet", "check", "s"]) == ["--quiet", "check", "s"]
