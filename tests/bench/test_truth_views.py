"""Truth over the union of camera views (bench.truth_views) and the fused-run rule of
bench.score: closed-form cases on in-memory truth."""

from __future__ import annotations

import numpy as np

from bench.score import fused_views, ground_metrics
from bench.truth import TruthObjects
from bench.truth_views import union_of_views


def _view(rows: list[tuple[int, int, float, float, bool]]) -> TruthObjects:
    """rows (frame, id, x, y, ignore) of persons."""
    a = np.array([r[:2] for r in rows], dtype=np.int64).reshape(-1, 2)
    xy = np.array([r[2:4] for r in rows], dtype=float).reshape(-1, 2)
    return TruthObjects(
        frame=a[:, 0],
        id=a[:, 1],
        type=np.full(len(rows), "person"),
        box=np.zeros((len(rows), 4)),
        x=xy[:, 0],
        y=xy[:, 1],
        ignore=np.array([r[4] for r in rows], dtype=bool),
    )


# one frame: A seen by cam3 only, B by cam1 only, C hidden in cam3 (don't-care there) but
# visible in cam1, D don't-care in both views
CAM3 = _view([(0, 1, 0.0, 0.0, False), (0, 3, 4.0, 0.0, True), (0, 4, 6.0, 0.0, True)])
CAM1 = _view([(0, 2, 2.0, 0.0, False), (0, 3, 4.0, 0.0, False), (0, 4, 6.0, 0.0, True)])


def test_union_counts_an_object_seen_in_any_view() -> None:
    u = union_of_views([CAM3, CAM1])
    assert u.id.tolist() == [1, 2, 3, 4]
    assert u.ignore.tolist() == [False, False, False, True]
    assert u.x.tolist() == [0.0, 2.0, 4.0, 6.0]
    assert union_of_views([CAM3]) is CAM3


def test_fused_tracks_score_perfectly_on_the_union_not_on_one_view() -> None:
    # a fused run finds A, B, C (and D, which is don't-care: neither hit nor false)
    rows = (np.zeros(4, np.int64), np.arange(1, 5), np.array([[0, 0], [2, 0], [4, 0], [6, 0.0]]))
    on_union = ground_metrics(union_of_views([CAM3, CAM1]), rows, 1)
    assert (on_union["FP"], on_union["FN"], on_union["MOTA"]) == (0, 0, 1.0)
    # against cam3's view alone, B is a false positive and C, D don't-care: 1 TP of 1, 1 FP
    on_cam3 = ground_metrics(CAM3, rows, 1)
    assert (on_cam3["FP"], on_cam3["FN"]) == (1, 0)
    assert on_cam3["MOTA"] == 0.0


def test_fused_views_only_for_fused_runs() -> None:
    cams = [{"name": "cam3"}, {"name": "cam1"}]
    doc = {"cameras": cams, "ground_camera": "cam3", "tracked_cameras": ["cam1", "cam3"]}
    assert fused_views(doc) == ["cam3"]
    assert fused_views({**doc, "fusion": {"groups": 2}}) == ["cam3", "cam1"]
    assert fused_views({"cameras": [{"name": "cam3"}]}) == ["cam3"]
