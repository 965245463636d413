"""``vigil check``: every registered scenario generates deterministically and validly for
seeds 0–19 (truth-only, shortened to CHECK_DURATION_S), and the checker catches what it
claims to catch."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from bench.check import check_scenario, check_seed, dataset_problems
from scenarios.registry import registered, resolve

#: simulated seconds per check: the behaviour compiler checks the whole script anyway
CHECK_DURATION_S = 2.0


@pytest.mark.parametrize("scenario", sorted(registered()))
def test_every_registered_scenario_passes_for_seeds_0_to_19(scenario):
    results = check_scenario(scenario, range(20), CHECK_DURATION_S)
    failed = {r.seed: r.problems for r in results if not r.ok}
    assert not failed, failed


def test_seed_jitter_keeps_the_set_down_reach(tmp_path):
    """pets-s5 seed 11 and pets-s4 seed 10 once set the bag down 1.1 m from the owner."""
    for name, seed in (("pets-s5", 11), ("pets-s4", 10)):
        spec, src = resolve(name)
        assert check_seed(spec, str(src), seed, 2.0, tmp_path / name).ok


def test_damaged_files_are_reported(tmp_path):
    spec, src = resolve("pets-s1")
    assert check_seed(spec, str(src), 3, 1.0, tmp_path).ok
    ds = tmp_path / "seed3-1"
    assert dataset_problems(ds) == []
    (ds / "truth" / "events.json").write_text(json.dumps({"events": []}))
    (ds / "cam3" / "calibration.json").write_text(json.dumps({"K": [1, 2], "R": "x"}))
    problems = dataset_problems(ds)
    assert "truth/events.json: changed (sha256 mismatch)" in problems
    assert "truth/events.json: luggage: Field required" in problems
    assert "cam3/calibration.json: K[0]: Input should be a valid list" in problems
    assert "cam3/calibration.json: dist: Field required" in problems


def test_cli_check_table_and_status():
    env = {**os.environ, "COLUMNS": "200"}
    cmd = [sys.executable, "-c", "from bench.cli import main; main()", "check", "pets-s2",
           "--seeds", "2", "--duration", "1"]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr
    assert "pets-s2: 2/2 seeds pass" in r.stdout
    r = subprocess.run([*cmd[:3], "check", "no-such-scene"], capture_output=True, text=True,
                       timeout=300, env=env)  # fmt: skip
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
