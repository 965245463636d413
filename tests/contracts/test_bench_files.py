"""The files of a bench directory that vigil reads back (``results.json``,
``datasets/<key>.generation.json``): one path template, one model, one validating reader
(contracts.io) each."""

from __future__ import annotations

import json

import pytest

from bench.suite import recorded_generation_s
from contracts import paths
from contracts.errors import VigilError
from contracts.io import read_bench_results, read_generation_record, write_generation_record


def test_written_record_reads_back_beside_the_dataset(tmp_path):
    (tmp_path / "datasets").mkdir()
    rec = {"generate_s": 41.5, "stages_s": {"simulate_s": 1.25, "render_s": 38.0}}
    path = write_generation_record(tmp_path, "abc", rec)
    assert path == tmp_path / "datasets" / "abc.generation.json"
    assert path.parent / "abc" == tmp_path / paths.bench_dataset("abc")
    assert read_generation_record(tmp_path, "abc") == rec
    assert recorded_generation_s(tmp_path, "abc") == 41.5
    assert not list((tmp_path / "datasets").glob("*.partial"))


def test_no_record_is_none(tmp_path):
    assert read_generation_record(tmp_path, "abc") is None
    assert recorded_generation_s(tmp_path, "abc") is None


@pytest.mark.parametrize(
    ("text", "field", "problem"),
    [
        ('{"generate_s": -1.0}', "generate_s", "greater than or equal to 0"),
        ('{"stages_s": {}}', "generate_s", "Field required"),
        ('{"generate_s": 2.0, "stages_s": {"render_s": "slow"}}', "stages_s.render_s", "number"),
        ('{"generate_s": NaN}', "generate_s", "finite"),
        ("[1, 2]", None, "expected a JSON object"),
        ('{"generate_s": 2', None, "invalid JSON"),
    ],
)
def test_damaged_record_is_one_error_naming_file_and_field(tmp_path, text, field, problem):
    path = tmp_path / paths.generation_record("abc")
    path.parent.mkdir()
    path.write_text(text)
    with pytest.raises(VigilError) as exc:
        read_generation_record(tmp_path, "abc")
    msg = str(exc.value)
    assert "abc.generation.json" in msg and problem in msg and "\n" not in msg
    if field is not None:
        assert f": {field}:" in msg


def test_writer_refuses_an_invalid_record(tmp_path):
    (tmp_path / "datasets").mkdir()
    with pytest.raises(VigilError, match="generate_s"):
        write_generation_record(tmp_path, "abc", {"generate_s": float("inf")})
    assert not list((tmp_path / "datasets").iterdir())


def _results() -> dict:
    rec = {"cell": "c1", "scenario": "pets-s1", "seed": 0, "variant": "default",
           "knobs": {}, "pipeline": "default", "cached": False, "scores": {}}  # fmt: skip
    return {"suite": {"name": "t"}, "code_version": "abc", "cells": [rec],
            "failures": [{"cell": "c2", "error": "boom"}], "wall_s": 1.5, "workers": 2}  # fmt: skip


def test_bench_results_read_back_and_damage_is_one_line(tmp_path):
    path = tmp_path / paths.BENCH_RESULTS
    path.write_text(json.dumps(_results()))
    assert read_bench_results(tmp_path) == _results()
    for edit, field in (
        (lambda d: d["cells"][0].pop("scores"), "cells[0].scores"),
        (lambda d: d["failures"][0].update(extra=1), "failures[0].extra"),
        (lambda d: d["suite"].pop("name"), "suite.name"),
        (lambda d: d.update(wall_s=-1), "wall_s"),
    ):
        doc = _results()
        edit(doc)
        path.write_text(json.dumps(doc))
        with pytest.raises(VigilError) as exc:
            read_bench_results(tmp_path)
        assert str(exc.value).startswith(f"{path}: {field}:") and "\n" not in str(exc.value)
