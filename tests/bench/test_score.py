"""Tracking metrics on tiny sequences with closed-form answers, distance matrices, and
scoring oracle / pipeline runs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bench.score import euclidean_distances, iou_distances, score_run, tracking_metrics


def frames_of(*per_frame: list[tuple[int, tuple[float, ...]]]) -> dict[int, tuple]:
    """Frame f → (ids, values) from a list per frame of (id, value) pairs."""
    out = {}
    for f, objs in enumerate(per_frame):
        if objs:
            out[f] = (np.array([o[0] for o in objs]), np.array([o[1] for o in objs], float))
    return out


def test_iou_distances_closed_form():
    truth = np.array([[0, 0, 10, 10], [100, 100, 10, 10]], float)
    hyp = np.array([[0, 0, 10, 10], [5, 0, 10, 10], [0, 0, 10, 20]], float)
    d = iou_distances(truth, hyp)
    assert d[0, 0] == pytest.approx(0.0)
    assert math.isnan(d[0, 1])  # IoU = 50 / 150 = 1/3 < 0.5
    assert d[0, 2] == pytest.approx(0.5)  # IoU = 100 / 200 = 0.5, exactly at the threshold
    assert np.isnan(d[1]).all()


def test_euclidean_distances_gate():
    d = euclidean_distances(np.array([[0.0, 0.0]]), np.array([[0.6, 0.8], [1.0, 0.5]]))
    assert d[0, 0] == pytest.approx(1.0)
    assert math.isnan(d[0, 1])


def test_mota_by_hand():
    # Truth: objects 1 and 2 over 4 frames (GT = 8). Hypotheses: a follows 1 throughout,
    # b follows 2 for two frames, then c takes 2 over (one switch), frame 3 misses 2 and
    # has a false positive far away.
    p = lambda x: (x, 0.0)  # noqa: E731
    truth = frames_of(
        [(1, p(0)), (2, p(5))],
        [(1, p(0)), (2, p(5))],
        [(1, p(0)), (2, p(5))],
        [(1, p(0)), (2, p(5))],
    )
    hyp = frames_of(
        [(10, p(0.1)), (20, p(5))],
        [(10, p(0.1)), (20, p(5))],
        [(10, p(0.1)), (30, p(5))],
        [(10, p(0.1)), (40, p(20))],
    )
    m = tracking_metrics(truth, hyp, range(4), euclidean_distances)
    fn, fp, idsw, gt = 1, 1, 1, 8
    assert (m["FN"], m["FP"], m["IDSW"], m["GT"]) == (fn, fp, idsw, gt)
    assert m["MOTA"] == pytest.approx(1 - (fn + fp + idsw) / gt)  # = 5/8
    # MOTP: mean distance of the 7 matches = 4 × 0.1 / 7
    assert m["MOTP"] == pytest.approx(0.4 / 7)
    # IDF1: best one-to-one id mapping 1↔10 (4), 2↔20 (2) → IDTP = 6, IDFP = 2, IDFN = 2
    assert m["IDF1"] == pytest.approx(2 * 6 / (2 * 6 + 2 + 2))
    assert m["n_truth_ids"] == 2 and m["n_track_ids"] == 4


def test_mota_can_be_negative():
    # One truth object for 2 frames, three false positives per frame: MOTA = 1 − 6/2 = −2.
    truth = frames_of([(1, (0.0, 0.0))], [(1, (0.0, 0.0))])
    far = [(k, (10.0 * k, 0.0)) for k in range(2, 5)]
    hyp = frames_of([(1, (0.0, 0.0)), *far], [(1, (0.0, 0.0)), *far])
    m = tracking_metrics(truth, hyp, range(2), euclidean_distances)
    assert m["MOTA"] == pytest.approx(-2.0)
    assert m["IDSW"] == 0 and m["FN"] == 0


def test_dont_care_objects_remove_matching_hypotheses():
    truth = frames_of([(1, (0.0, 0.0))])
    ignored = frames_of([(2, (5.0, 0.0))])
    hyp = frames_of([(10, (0.0, 0.0)), (11, (5.2, 0.0)), (12, (9.0, 0.0))])
    m = tracking_metrics(truth, hyp, range(1), euclidean_distances, ignored)
    assert (m["FP"], m["FN"]) == (1, 0)  # 11 is on the don't-care object; 12 is a real FP


def test_empty_truth_gives_null_mota():
    m = tracking_metrics({}, {}, range(3), euclidean_distances)
    assert m["MOTA"] is None and m["GT"] == 0


@pytest.mark.render
def test_oracle_run_scores_perfect(tiny_clip, tmp_path):
    from bench.oracle import run_from_truth

    run_from_truth(tiny_clip, tmp_path / "oracle")
    s = score_run(tmp_path / "oracle")
    for view in ("image", "ground"):
        assert s["tracking"][view]["MOTA"] == pytest.approx(1.0)
        assert s["tracking"][view]["IDF1"] == pytest.approx(1.0)
        assert s["tracking"][view]["FP"] == 0
    assert s["MOTA"] == pytest.approx(1.0) and s["IDF1"] == pytest.approx(1.0)
    assert s["luggage_xy_error_m"] < 1e-3  # truth rounds xy to 0.1 mm
    assert s["events"] == {"matched": [], "missed": 0, "false": 0, "max_abs_error_frames": None}
    assert s["persons_involved"] == {"detected": 1, "truth": 1}
    assert json.loads((tmp_path / "oracle" / "scores.json").read_text()) == s


@pytest.mark.render
def test_pipeline_run_scores_sane(tiny_clip, tmp_path):
    from pipeline.video.run import VideoPipelineConfig, run_video

    run_video(tiny_clip, tmp_path / "run", VideoPipelineConfig(detect_every=0))
    s = score_run(tmp_path / "run")
    for key in ("scenario", "events", "luggage_xy_error_m", "persons_involved", "tracking"):
        assert key in s
    assert s["scenario"] == "tiny"
    g = s["tracking"]["ground"]
    assert g["GT"] > 0 and g["MOTA"] is not None and -5 < g["MOTA"] <= 1
    assert 0 <= s["tracking"]["image"]["IDF1"] <= 1
    assert s["timing"]["frames"] == 301


def test_scorer_modules_import_without_a_cycle():
    """bench.score imports bench.score_laser and bench.metrics; neither imports it back."""
    import subprocess
    import sys

    code = (
        "import sys, bench.score_laser, bench.metrics, bench.result_files; "
        "assert 'bench.score' not in sys.modules, 'cycle'"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.render
def test_tracking_only_run_is_scored_with_the_blocks_it_has(tiny_clip, tmp_path):
    from bench.oracle import run_from_truth

    run = tmp_path / "oracle"
    run_from_truth(tiny_clip, run)
    (run / "events.json").unlink()
    (run / "events_no_context.json").unlink(missing_ok=True)
    s = score_run(run)
    assert "events" not in s and "persons_involved" not in s
    assert s["tracking"]["ground"]["MOTA"] == pytest.approx(1.0)
    (run / "tracks_ground.parquet").unlink()
    s = score_run(run)
    assert "ground" not in s["tracking"]
    assert s["MOTA"] == s["tracking"]["image"]["MOTA"] == pytest.approx(1.0)
    assert s["tracking"]["image"]["HOTA"] == pytest.approx(1.0)
