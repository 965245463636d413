"""bench.heldout: aggregation of held-out cells (closed-form tiny cases)."""

from __future__ import annotations

import json
import math

import pytest

from bench.heldout import (
    _finite,
    aggregate,
    cell_record,
    done_check,
    parse_seeds,
    percentiles,
    pipeline_tag,
    render_markdown,
    scenario_label,
    scenario_name,
    scene_aggregate,
    summary,
    video_tag,
)


def test_percentiles_of_a_tiny_list():
    p = percentiles([0, 1, 2, 3, 4])
    assert p == {"n": 5, "median": 2.0, "p95": pytest.approx(3.8), "worst": 4.0}


def test_percentiles_empty_and_missed():
    assert percentiles([]) == {"n": 0, "median": None, "p95": None, "worst": None}
    p = percentiles([1, 2, math.inf])  # a missed event: unbounded
    assert p["median"] == 2.0 and math.isinf(p["p95"]) and math.isinf(p["worst"])


def test_parse_seeds():
    assert parse_seeds(["3-5", "9"]) == [3, 4, 5, 9]
    assert parse_seeds(["0,2", "2"]) == [0, 2]


def _scores(matched, missed=0, false=0, det=1, truth=1, lug=0.05, mota=0.9):
    return {
        "events": {"matched": matched, "missed": missed, "false": false},
        "persons_involved": {"detected": det, "truth": truth},
        "luggage_xy_error_m": lug,
        "tracking": {"ground": {"MOTA": mota, "IDF1": mota}},
    }


TRUTH = {"events": [{"type": "warning", "frame": 100}, {"type": "alarm", "frame": 200}],
         "luggage": [{"id": 1, "xy": [0, 0]}]}  # fmt: skip


def test_cell_record_marks_missed_events():
    s = _scores([{"type": "warning", "frame": 103, "gt_frame": 100, "error_frames": 3}], 1)
    rec = cell_record("S1", 3, "pixels", s, TRUTH)
    assert rec["errors"] == [
        {"type": "warning", "gt_frame": 100, "frame": 103, "error_frames": 3},
        {"type": "alarm", "gt_frame": 200, "frame": None, "error_frames": None},
    ]
    assert rec["missed"] == 1 and rec["persons_right"] and rec["has_luggage"]


def test_aggregate_two_cells():
    a = cell_record("S1", 3, "pixels", _scores([
        {"type": "warning", "frame": 98, "gt_frame": 100, "error_frames": -2},
        {"type": "alarm", "frame": 204, "gt_frame": 200, "error_frames": 4},
    ]), TRUTH)  # fmt: skip
    b = cell_record("S1", 4, "pixels", _scores([
        {"type": "warning", "frame": 100, "gt_frame": 100, "error_frames": 0},
        {"type": "alarm", "frame": 212, "gt_frame": 200, "error_frames": 12},
    ], false=1, det=2, lug=0.2), TRUTH)  # fmt: skip
    failed = {"scenario": "S1", "seed": 5, "mode": "pixels", "error": "boom"}
    agg = aggregate([a, b, failed])
    assert agg["cells"] == 2 and agg["failed"] == 1 and agg["seeds"] == [3, 4]
    e = agg["abs_error_frames"]  # |errors| 0, 2, 4, 12
    assert e["median"] == 3.0 and e["p95"] == pytest.approx(10.8) and e["worst"] == 12.0
    assert agg["false"] == 1 and agg["persons_right"] == 1
    assert (agg["luggage_ok"], agg["luggage_cells"]) == (1, 2)
    assert agg["luggage_max_m"] == 0.2 and agg["ground_mota_median"] == 0.9
    check = done_check(agg)
    assert check["median_abs_error_frames"] and not check["p95_abs_error_frames"]
    assert not check["false"] and not check["persons_right_fraction"]


def test_summary_is_strict_json_and_renders():
    s = _scores([{"type": "warning", "frame": 100, "gt_frame": 100, "error_frames": 0}], 1)
    doc = summary([cell_record("S2", 3, "pixels", s, TRUTH)], "pixels")
    assert math.isinf(doc["all"]["abs_error_frames"]["worst"])
    text = json.dumps(_finite(doc), allow_nan=False)
    assert '"worst": "inf"' in text
    md = render_markdown(doc, "cmd")
    assert "| S2 | 1 (3–3) | missed |" in md and "| 3 | +0/m |" in md


def test_scenario_names_and_labels():
    assert [scenario_name(x) for x in ("3", 3, "theft", "pets-seated")] == [
        "pets-s3", "pets-s3", "pets-theft", "pets-seated"
    ]  # fmt: skip
    assert scenario_label("pets-s7") == "S7" and scenario_label("pets-theft") == "pets-theft"


def test_scene_events_are_kept_apart_from_the_left_luggage_errors():
    truth = {"events": [*TRUTH["events"], {"type": "loitering", "frame": 150}],
             "luggage": TRUTH["luggage"]}  # fmt: skip
    s = _scores([{"type": "warning", "frame": 100, "gt_frame": 100, "error_frames": 0},
                 {"type": "alarm", "frame": 201, "gt_frame": 200, "error_frames": 1}])  # fmt: skip
    s["event_types"] = {
        "loitering": {"truth": 1, "predicted": 1, "missed": 0, "false": 0,
                      "matched": [{"frame": 190, "gt_frame": 150, "error_frames": 40}]},
        "theft": {"truth": 1, "predicted": 2, "missed": 0, "false": 1,
                  "matched": [{"frame": 330, "gt_frame": 300, "error_frames": 30}]},
    }  # fmt: skip
    rec = cell_record("pets-theft", 3, "pixels", s, truth)
    assert [e["type"] for e in rec["errors"]] == ["warning", "alarm"]  # loitering not missed
    assert rec["missed"] == 0
    agg = scene_aggregate([rec])
    theft, loiter = agg["types"]["theft"], agg["types"]["loitering"]
    assert (theft["within"], theft["of"], theft["false"]) == (0, 1, 1)  # 30 > 25 frames
    assert (loiter["within"], loiter["of"], loiter["max_abs_error_frames"]) == (1, 1, 40)
    md = render_markdown(summary([rec], "pixels"))
    assert "| pets-theft | theft | 1 | 1 | 0 | 1 | 30 | 30 | 0/1 |" in md


def test_video_tag_ignores_the_event_layer(tmp_path):
    for rel, text in (("pipeline/video/a.py", "x = 1"), ("pipeline/events/b.py", "y = 1")):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    v, p = video_tag(tmp_path), pipeline_tag(tmp_path)
    (tmp_path / "pipeline/events/b.py").write_text("y = 2")
    assert video_tag(tmp_path) == v and pipeline_tag(tmp_path) != p
    (tmp_path / "pipeline/video/a.py").write_text("x = 2")
    assert video_tag(tmp_path) != v


def test_refresh_truth_replaces_newer_truth_files_and_refuses_other_states(tmp_path):
    from bench.heldout import _camera_setup, _refresh_truth
    from sim.generate import generate

    spec, source, _, _ = _camera_setup("pets-theft")
    ds = tmp_path / "cell" / "dataset"
    generate(spec, ds, seed=3, duration=0.2, render=False, force=True, workers=1,
             lasers=False, spec_source=str(source))  # fmt: skip
    events = ds / "truth" / "events.json"
    good = events.read_bytes()
    events.write_text('{"events": []}')  # an older truth writer's file
    assert _refresh_truth("pets-theft", 3, ds) is True and events.read_bytes() == good
    manifest = json.loads((ds / "manifest.json").read_text())
    from contracts.io import sha256_file

    assert manifest["files"]["truth/events.json"] == sha256_file(events)
    (ds / "truth" / "trajectories.parquet").write_bytes(b"other states")
    with pytest.raises(ValueError, match="render it again"):
        _refresh_truth("pets-theft", 3, ds)


def test_done_when_lines_theft_loitering_seated_and_oracle():
    from bench.heldout import done_when

    def cell(scen, seed, scene, false=0, err=0):
        return {"scenario": scen, "seed": seed, "mode": "oracle", "false": false, "missed": 0,
                "errors": [{"type": "alarm", "gt_frame": 9, "frame": 9 + err,
                            "error_frames": err}],
                "persons_right": True, "persons_detected": 1, "persons_truth": 1,
                "has_luggage": True, "luggage_xy_error_m": 0.0, "ground_mota": None,
                "scene": scene}  # fmt: skip

    def blk(errors, truth=1, false=0):
        return {"truth": truth, "predicted": len(errors) + false, "missed": truth - len(errors),
                "false": false, "errors": errors}  # fmt: skip

    cells = [cell("S1", 0, {"loitering": blk([50])}), cell("S1", 1, {"loitering": blk([51])}),
             cell("pets-theft", 0, {"theft": blk([25])}),
             cell("pets-theft@bag_shift_x=2", 0, {"theft": blk([-26])}, false=1),
             cell("pets-seated", 0, {"theft": blk([], truth=0, false=1)}),
             cell("S2", 0, {})]  # fmt: skip
    got = {d["line"].split(" (")[0]: (d["value"], d["met"]) for d in done_when(cells, "oracle")}
    assert got["S1–S7: median |frame error| ≤ 3"] == ("0", True)
    assert got["thefts within 1 s of the pick-up in ≥ 95 % of seeds"] == ("1/2", False)
    assert got["no left-luggage alarm when the bag is taken before 30 s"][1] is False
    assert got["loitering within 2 s of the 60-s mark"] == ("1/2", False)
    assert got["no false alarm where the owner sits beside the bag"] == (
        "1 false in 1 seated cells", False)
    assert got["oracle exact"] == ("1/6 cells", False)
