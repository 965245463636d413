"""A damaged cell costs its figures, not the report: one sentence naming the problem."""

from __future__ import annotations

import json

from bench.report import write_report


def test_damaged_run_json_becomes_a_sentence(tmp_path):
    ds = tmp_path / "datasets" / "k"
    ds.mkdir(parents=True)
    (ds / "manifest.json").write_text("{}")
    run = tmp_path / "cells" / "c1" / "run"
    run.mkdir(parents=True)
    (run / "run.json").write_text("{")  # truncated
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
    assert "*c1: figures*: a file of the cell cannot be read" in text
    assert html.read_text().startswith("<!doctype html>")
