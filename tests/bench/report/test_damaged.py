"""A damaged cell costs its figures, not the report: one sentence naming the problem."""

from __future__ import annotations

import json

import pytest

from bench.report import write_report


@pytest.mark.parametrize(
    ("run_json", "problem"),
    [
        ("{", "run.json: invalid JSON"),  # truncated
        ('{"pipeline": "video", "dataset": "d", "cameras": "cam3"}', "run.json: cameras:"),
    ],
)
def test_damaged_run_json_becomes_a_sentence(tmp_path, run_json, problem):
    ds = tmp_path / "datasets" / "k"
    ds.mkdir(parents=True)
    (ds / "manifest.json").write_text("{}")
    run = tmp_path / "cells" / "c1" / "run"
    run.mkdir(parents=True)
    (run / "run.json").write_text(run_json)
    rec = {
        "cell": "c1",
        "scenario": "pets-s1",
        "seed": 0,
        "variant": "default",
        "pipeline": "default",
        "knobs": {},
        "scores": {"cell": {"dataset": str(ds)}},
    }
    res = {
        "suite": {"name": "t", "pipelines": []},
        "cells": [rec],
        "failures": [],
        "wall_s": 1.0,
        "workers": 1,
        "code_version": "x",
    }
    (tmp_path / "results.json").write_text(json.dumps(res))
    md, html = write_report(tmp_path)
    text = md.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("*c1: figures*"))
    assert "a file of the cell cannot be read" in line and problem in line  # validated read
    assert html.read_text().startswith("<!doctype html>")
