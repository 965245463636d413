"""bench.pets_tables: scenario arguments (numbered PETS sequences and pets-busy)."""

from __future__ import annotations

import argparse

import pytest

from bench.pets_tables import _label, _scenario_arg, collect, scenario_dir


def test_scenario_arguments_name_their_run_directories_and_reference() -> None:
    assert (scenario_dir(3), _label(3)) == ("pets-s3", ("S3", "S3"))
    assert (scenario_dir("busy"), _label("busy")) == ("pets-busy", ("busy (S7)", "S7"))
    assert _scenario_arg("7") == 7 and _scenario_arg("busy") == "busy"
    with pytest.raises(argparse.ArgumentTypeError):
        _scenario_arg("8")


def test_collect_skips_scenarios_without_runs(tmp_path) -> None:
    assert collect(tmp_path, [0], [1, "busy"])["seeds"] == {"0": {}}
