"""Report tables: the reference-column rule, Table 1's paper columns, timing rows."""

from __future__ import annotations

from bench.report.tables import reference_shown, table1, timing_rows


def _rec(cell: str, scenario: str = "pets-s1", matched=()) -> dict:
    return {
        "cell": cell,
        "scenario": scenario,
        "seed": 0,
        "variant": "default",
        "pipeline": "default",
        "knobs": {},
        "scores": {"events": {"matched": list(matched), "missed": 0, "false": 0}},
    }


def test_reference_shown_only_inside_the_clip():
    assert reference_shown(2834, 3001, True)
    assert not reference_shown(2834, 301, False)  # a 12-s smoke clip
    assert not reference_shown(300, 300, False)  # frames 0…299
    assert reference_shown(299, 300, False)
    assert not reference_shown(10, None, True)  # clip unknown: never
    # the paper reports no event (S3): only for the whole scenario
    assert reference_shown(None, 3001, True) and not reference_shown(None, 3001, False)


def test_table1_drops_paper_columns_for_a_short_clip():
    header, rows = table1([_rec("a")], clips={"a": (301, False)})
    assert "paper" not in header and "paper persons" not in header
    assert 2834 not in rows[0] and 2848 not in rows[0]


def test_table1_paper_columns_only_in_rows_whose_clip_holds_the_event():
    m = [{"type": "warning", "frame": 2830, "gt_frame": 2834}]
    recs = [_rec("full", matched=m), _rec("short")]
    header, rows = table1(recs, clips={"full": (3001, True), "short": (301, False)})
    col = header.index("paper")
    assert rows[0][col] == 2834 and rows[0][header.index("paper persons")] == 1
    assert rows[1][col] is None and rows[1][header.index("paper persons")] is None
    assert rows[0][header.index("warning")] == 2830


def test_timing_shows_the_recorded_generation_time_not_the_lookup():
    rec = _rec("a")
    rec["scores"]["cell"] = {"timing": {"generate_s": 41.5, "dataset_s": 0.01, "run_s": 3.0}}
    old = _rec("b")  # a record from before generation times were recorded: a lookup time
    old["scores"]["cell"] = {"timing": {"generate_s": 0.013, "run_s": 3.0}}
    rows = timing_rows([rec, old])
    assert rows[0][1] == 41.5 and rows[1][1] is None
