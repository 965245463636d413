"""The validity table (bench/validity.py) from bench records: knob values in order with
the default first, metrics per pipeline, the baseline beside vigil."""

from __future__ import annotations

import json

from bench.validity import collect, main, metric, table


def _rec(scenario, variant, knobs, pipeline, mota, fn, false=None):
    scores = {"tracking": {"image": {"MOTA": mota, "IDF1": 0.5, "FN": fn}, "ground": {}}}
    if false is not None:
        scores["events"] = {"matched": [], "missed": 0, "false": false}
    return {
        "cell": f"{scenario}__{variant}__{pipeline}",
        "scenario": scenario,
        "variant": variant,
        "knobs": knobs,
        "pipeline": pipeline,
        "scores": scores,
    }


RECS = [
    _rec("pets-s1", "default", {}, "vigil", 0.9, 10),
    _rec("pets-s1", "m8", {"merge_offset": 0.8}, "vigil", 0.7, 40),
    _rec("pets-s1", "m45", {"merge_offset": 0.45}, "vigil", 0.4, 90),
    _rec("pets-s1", "default", {}, "sort", 0.95, 5),
    _rec("pets-s1", "m45", {"merge_offset": 0.45}, "sort", 0.3, 120),
    _rec("pets-s7", "cam", {"camera_height": 20.0}, "vigil", 0.1, 0),  # another mode
]


def test_metric_reads_the_headline_blocks():
    s = {"tracking": {"image": {"MOTA": 0.5, "luggage": {"HOTA": 0.8}}, "ground": {"IDF1": 0.7}}}
    s["events"] = {"missed": 1, "false": 2, "matched": [{"type": "alarm", "error_frames": -4}]}
    assert metric(s, "image MOTA") == 0.5 and metric(s, "luggage HOTA") == 0.8
    assert metric(s, "ground IDF1") == 0.7 and metric(s, "false events") == 2.0
    assert metric(s, "alarm error (frames)") == -4.0 and metric(s, "warning error (frames)") is None


def test_laser_metrics_bicycles_and_false_interaction_pairs():
    s = {
        "source": "laser",
        "laser": {
            "tracking": {"IDF1": 0.9, "tracks_on_movers": {"bicycle": {"tracks": 5,
                         "matches": 40, "objects": 9, "objects_tracked": 3}}},
            "interactions": {"n_detected_pairs": 4, "precision": 0.25, "recall": 1.0,
                             "stationary_candidates": 7},
        },
    }  # fmt: skip
    assert metric(s, "tracks on bicycles") == 5 and metric(s, "bicycles tracked") == 3
    assert metric(s, "bicycles") == 9 and metric(s, "laser IDF1") == 0.9
    assert metric(s, "ranked pairs") == 4 and metric(s, "false pairs") == 3
    assert metric(s, "interaction precision") == 0.25 and metric(s, "stationary candidates") == 7
    del s["laser"]["tracking"]["tracks_on_movers"]
    assert metric(s, "tracks on bicycles") == 0 and metric(s, "bicycles") == 0


def test_collect_orders_default_first_then_by_value():
    (a,) = [m for m in collect(RECS) if m["mode"] == "a"]
    by = {r["pipeline"]: r for r in a["pipelines"]}
    pts = by["vigil"]["points"]
    assert [(p["default"], p["value"]) for p in pts] == [(True, None), (False, 0.45), (False, 0.8)]
    assert [p["metrics"]["image MOTA"] for p in pts] == [0.9, 0.4, 0.7]
    assert [p["metrics"]["image FN"] for p in by["sort"]["points"]] == [5.0, 120.0]


def test_table_row_names_knob_values_and_both_pipelines(tmp_path):
    modes = [m for m in collect(RECS) if m["mode"] == "a"]
    (row,) = table(modes, {"pets-s1": "sort"})[2:]
    assert "`merge_offset` none (default) → 0.45 → 0.8" in row
    assert "image MOTA 0.9 → 0.4 → 0.7" in row and "sort: image MOTA 0.95 → 0.3 → —" in row
    bench = tmp_path / "b"
    bench.mkdir()
    doc = {"suite": {"name": "validity", "seeds": [3]}, "cells": RECS, "wall_s": 1.0}
    (bench / "results.json").write_text(json.dumps({**doc, "workers": 2, "code_version": "x"}))
    assert main([str(bench), "--out", str(tmp_path / "out" / "validity")]) == 0
    out = json.loads((tmp_path / "out" / "validity.json").read_text())
    assert [m["mode"] for m in out["modes"]] == ["a", "b", "c", "c2", "d"]
    assert (tmp_path / "out" / "validity.md").read_text().count("\n| ") == 6


def test_records_of_a_bench_still_running_come_from_its_cells(tmp_path):
    from bench.suite import expand, load_suite
    from bench.validity import bench_records

    (tmp_path / "bench.json").write_text(
        json.dumps({"format": "vigil-bench/1", "suite": "validity"})
    )
    first = expand(load_suite("validity")[0])[0]
    (tmp_path / "cells" / first.cell_id).mkdir(parents=True)
    (tmp_path / "cells" / first.cell_id / "scores.json").write_text(json.dumps(RECS[0]["scores"]))
    doc = bench_records(tmp_path)
    (rec,) = doc["cells"]
    assert (rec["scenario"], rec["variant"], rec["pipeline"]) == ("pets-s1", "default", "vigil")
    assert doc["wall_s"] is None and doc["suite"]["name"] == "validity"
    # a results.json of another suite file run on the same directory: --suite reads cells
    (tmp_path / "results.json").write_text(json.dumps({"cells": []}))
    assert bench_records(tmp_path)["cells"] == []
    assert len(bench_records(tmp_path, "validity")["cells"]) == 1
