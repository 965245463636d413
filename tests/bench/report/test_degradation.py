"""Degradation curves: series extraction from records, the default point, the minimum."""

from __future__ import annotations

import pytest

from bench.report.degradation import (
    MIN_KNOB_VALUES,
    Series,
    default_value,
    degradation_plot,
    degradation_series,
)
from bench.report.figures import Figure, Shortfall


def _rec(knobs: dict, mota: float, missed: int, pipeline: str = "default", err=None) -> dict:
    matched = (
        []
        if err is None
        else [{"type": "alarm", "frame": 10, "gt_frame": 10 - err, "error_frames": err}]
    )
    return {
        "cell": f"c{knobs}{pipeline}",
        "scenario": "pets-s7",
        "pipeline": pipeline,
        "knobs": knobs,
        "scores": {
            "tracking": {"ground": {"MOTA": mota}},
            "events": {"matched": matched, "missed": missed, "false": 0},
        },
    }


def test_series_include_the_default_variant_at_the_knob_default():
    recs = [
        _rec({}, 0.9, 0, err=2),
        _rec({"noise_sigma": 6}, 0.8, 0, err=4),
        _rec({"noise_sigma": 12}, 0.5, 1),
        _rec({"crowd": 8}, 0.7, 0),
    ]
    defaults = {"noise_sigma": 2.0, "crowd": 0.0}
    out = degradation_series(recs, lambda knob, rec: defaults[knob])
    assert set(out) == {"crowd", "noise_sigma"}
    by = {s.metric: s for s in out["noise_sigma"]}
    assert by["ground MOTA"].points == ((2.0, 0.9), (6.0, 0.8), (12.0, 0.5))
    assert by["ground MOTA"].default == (2.0, 0.9)
    assert by["missed events"].points == ((2.0, 0.0), (6.0, 0.0), (12.0, 1.0))
    assert by["alarm error (frames)"].points == ((2.0, 2.0), (6.0, 4.0))
    assert {s.metric: s.points for s in out["crowd"]}["ground MOTA"] == ((0.0, 0.9), (8.0, 0.7))


def test_unknown_default_leaves_the_default_out_and_two_knob_cells_are_skipped():
    recs = [
        _rec({}, 0.9, 0),
        _rec({"lighting": 0.6}, 0.6, 0),
        _rec({"lighting": 1.4, "crowd": 4}, 0.1, 3),
    ]
    out = degradation_series(recs, lambda knob, rec: None)
    assert set(out) == {"lighting"}
    (mota,) = [s for s in out["lighting"] if s.metric == "ground MOTA"]
    assert mota.points == ((0.6, 0.6),) and mota.default is None


def test_default_value_from_the_resolved_spec():
    spec = {
        "sensors": {
            "cameras": [{"noise_sigma": 2.5, "position": [1, 2, 4.2]}],
            "lasers": [{"noise_sigma_m": 0.01, "height": 0.9}] * 3,
        }
    }
    assert default_value("noise_sigma", spec) == 2.5
    assert default_value("camera_height", spec) == 4.2
    assert default_value("n_lasers", spec) == 3.0
    assert default_value("crowd", spec) == 0.0
    assert default_value("no_such_knob", spec) is None


def test_one_value_is_too_little_for_a_curve(tmp_path):
    one = Series("pets-s7", "default", "ground MOTA", ((6.0, 0.8),), None)
    p = degradation_plot("noise_sigma", [one], tmp_path)
    assert isinstance(p, Shortfall) and str(MIN_KNOB_VALUES) in p.reason
    two = Series("pets-s7", "default", "ground MOTA", ((2.0, 0.9), (6.0, 0.8)), (2.0, 0.9))
    f = degradation_plot("noise_sigma", [one, two], tmp_path)
    assert isinstance(f, Figure) and f.path.is_file()


def test_laser_cells_use_laser_metrics_not_the_empty_event_block():
    laser = {
        "source": "laser",
        "events": {"matched": [], "missed": 0, "false": 0},
        "tracking": {"ground": {"MOTA": -6.0}},
        "laser": {
            "tracking": {"MOTA": -6.0, "IDF1": 0.2},
            "segmentation": {"session": {"F1": 0.7}},
        },
    }
    recs = [
        {
            "cell": "a",
            "scenario": "lab",
            "pipeline": "p",
            "knobs": {"laser_noise": 0.08},
            "scores": laser,
        }
    ]
    (only,) = degradation_series(recs, lambda k, r: None).values()
    assert {s.metric for s in only} == {"laser MOTA", "laser IDF1", "segmentation F1"}


def test_y_limits_fit_the_data_with_no_fixed_floor():
    from bench.report.degradation import y_limits

    lo, hi = y_limits("image MOTA", [-2.0, 0.5, 0.9])
    assert lo == pytest.approx(-2.0 - 0.12 * 2.9) and hi == pytest.approx(0.9 + 0.12 * 2.9)
    assert y_limits("ground IDF1", [0.7, 0.7]) == pytest.approx((0.65, 0.75))
    assert y_limits("false events", [0.0, 3.0]) == (-0.5, 3.5)


def test_new_knob_defaults_come_from_the_spec():
    from scenarios.registry import resolve

    s4 = resolve("pets-s4")[0].model_dump(mode="json")
    seated = resolve("pets-seated")[0].model_dump(mode="json")
    assert default_value("meet_distance", s4) == 1.3
    assert default_value("shadow_strength", s4) == s4["lighting"]["shadow_strength"]
    assert default_value("seated_owner", seated) == pytest.approx(0.9124, abs=1e-4)
    assert default_value("seated_owner", s4) is None  # nobody sits in S4
    assert default_value("merge_offset", s4) is None  # no companion without the knob
