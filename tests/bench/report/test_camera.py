"""Camera-cell figures: event rows by type, keyframe choice, posterior curves' minimum."""

from __future__ import annotations

from bench.report.camera import (
    MAX_CURVES,
    MIN_POSTERIOR_FRAMES,
    event_spans,
    keyframe_events,
    posterior_curves,
    timeline_rows,
    zoom_window,
)


def _ev(t: str, f: int) -> dict:
    return {"type": t, "frame": f, "luggage_id": 1}


def test_timeline_rows_are_generic_by_type_and_ordered_by_first_frame():
    truth = [_ev("alarm", 90), _ev("warning", 60), _ev("loitering", 20)]
    pipe = [_ev("warning", 62), _ev("theft", 5), _ev("warning", 70)]
    rows = timeline_rows(truth, pipe)
    assert [r[0] for r in rows] == ["theft", "loitering", "warning", "alarm"]
    assert rows[2] == ("warning", [60], [62, 70])
    assert rows[0] == ("theft", [], [5])


def test_keyframes_prefer_truth_frames_and_are_capped():
    truth = [_ev("alarm", 90), _ev("warning", 60), _ev("warning", 80)]
    pipe = [_ev("warning", 61), _ev("bag_swap", 10)]
    assert keyframe_events(truth, pipe) == [
        ("bag_swap", 10, "pipeline"),
        ("warning", 60, "truth"),
        ("alarm", 90, "truth"),
    ]
    assert len(keyframe_events(truth, pipe, limit=1)) == 1


def _rows(model: str, n_frames: int, pairs: int = 1) -> dict:
    out = {k: [] for k in ("model", "luggage_id", "human_id", "frame", "posterior")}
    for h in range(pairs):
        for f in range(n_frames):
            out["model"].append(model)
            out["luggage_id"].append(7)
            out["human_id"].append(h)
            out["frame"].append(f)
            out["posterior"].append(min(1.0, f / 100 + h / 10))
    return out


def test_posterior_curves_need_enough_frames_and_keep_the_highest():
    few = posterior_curves(_rows("alarm", MIN_POSTERIOR_FRAMES - 1))
    assert few == {}
    many = posterior_curves(_rows("warning", MIN_POSTERIOR_FRAMES, pairs=MAX_CURVES + 2))
    curves = many["warning"]
    assert len(curves) == MAX_CURVES
    assert curves[0][0] == (7, MAX_CURVES + 1)  # the highest peak first
    assert list(curves[0][1]) == list(range(MIN_POSTERIOR_FRAMES))


def test_lasting_events_become_spans():
    evs = [
        {"type": "loitering", "frame": 500, "start_frame": 100, "person_id": 3},
        _ev("alarm", 90),
        {"type": "meeting", "frame": 50, "start_frame": 50},
    ]
    assert event_spans(evs) == [(100, 500, "loitering")]


def test_zoom_only_when_the_events_are_close_together():
    assert zoom_window([2825, 2848], 3001) == (2825 - 60, 2848 + 60)
    assert zoom_window([10, 2990], 3001) is None  # already spread over the clip
    assert zoom_window([5], 3001) == (0, 65)  # clamped at the clip's start
    assert zoom_window([], 3001) is None
