"""bench/legs_compare.py: the dataset pair is checked before any work; the table."""

from __future__ import annotations

import json

from bench.legs_compare import main, markdown


def _ds(root, name, scenario, seed=6, duration=1800.0):
    d = root / name
    d.mkdir()
    (d / "manifest.json").write_text(
        json.dumps({"scenario": scenario, "seed": seed, "duration_s": duration})
    )
    return d


def test_mismatched_pair_is_one_error_and_writes_nothing(tmp_path, capsys):
    w = _ds(tmp_path, "w", "corridor")
    out = tmp_path / "res" / "legs"
    for legs, word in (
        (_ds(tmp_path, "a", "corridor-legs", seed=7), "seed"),
        (_ds(tmp_path, "b", "courtyard-legs"), "scenario"),
        (_ds(tmp_path, "c", "corridor-legs", duration=600.0), "duration_s"),
        (tmp_path / "missing", "manifest"),
    ):
        args = ["--waist", str(w), "--legs", str(legs), "--out", str(out)]
        assert main([*args, "--runs", str(tmp_path / "runs")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and word in err[0]
    assert not out.parent.exists() and not (tmp_path / "runs").exists()


def test_markdown_table_has_one_row_per_cell():
    cell = {"tracker_model": "legs", "scan_height": "legs", "MOTA": 0.9, "IDF1": 0.8,
            "MOTP": 0.05, "FP": 1, "FN": 2, "IDSW": 3, "GT": 40, "n_track_ids": 5,
            "n_truth_ids": 4, "run_cpu_s": 1.25}  # fmt: skip
    doc = {"waist": {"dataset": "W", "scenario": "corridor", "sha256": "a" * 64},
           "legs": {"dataset": "L", "scenario": "corridor-legs", "sha256": "b" * 64},
           "seed": 6, "duration_s": 1800.0,
           "cells": [cell, {**cell, "tracker_model": "waist", "MOTA": None}]}  # fmt: skip
    md = markdown(doc)
    assert "| legs | 0.3 m (legs) | 0.900 | 0.800 | 0.050 | 1 | 2 | 3 | 40 | 5 | 4 | 1.2 |" in md
    assert "| waist | 0.3 m (legs) | — |" in md
    assert "Scene `corridor` / `corridor-legs`, seed 6, 1800 s" in md
