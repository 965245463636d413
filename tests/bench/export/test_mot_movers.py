"""Movers in the MOT export: TrackEval (unmodified, MOT17 preprocessing) and ``vigil score``
agree that boxes on a cyclist, a trolley and a pushchair are neither matches nor false
positives (synthetic box truth, no rendering)."""

from __future__ import annotations

import numpy as np

from bench.export.boxes import BoxTruth
from bench.export.mot import MOVER_MOT_CLASS, SEQMAP, _format_gt, gt_rows, seqinfo_ini
from bench.metrics import IMAGE_IOU
from bench.movers import box_movers_block
from bench.score import class_truth, score_boxes
from bench.truth import TruthObjects

SEQ = "movers-seed0-cam"
N = 5
# per frame: a pedestrian 1, a cyclist 3, a trolley 11 and a pushchair 12, boxes apart
KINDS = {1: "person", 3: "bicycle", 11: "trolley", 12: "pushchair"}
BOX = {1: (10, 10, 20, 50), 3: (60, 10, 40, 45), 11: (120, 30, 30, 25), 12: (170, 30, 25, 25)}


def _truth() -> BoxTruth:
    rows = [(f, i) for f in range(N) for i in sorted(KINDS)]
    box = np.array([BOX[i] for _, i in rows], float)
    return BoxTruth(
        frame=np.array([f for f, _ in rows]),
        id=np.array([i for _, i in rows]),
        type=np.array([KINDS[i] for _, i in rows]),
        full=box,
        visible=box,
        visible_fraction=np.ones(len(rows)),
        ignore=np.zeros(len(rows), bool),
    )


def _write(root, truth: BoxTruth, hyp: np.ndarray):
    (root / "gt" / SEQ / "gt").mkdir(parents=True)
    (root / "gt" / SEQ / "gt" / "gt.txt").write_text(_format_gt(gt_rows(truth)))
    cam = {"fps": 25, "frames": N, "width": 200, "height": 100, "name": "cam"}
    (root / "gt" / SEQ / "seqinfo.ini").write_text(seqinfo_ini(SEQ, cam))
    (root / "gt" / SEQ).joinpath("img1").mkdir()
    (root / "gt" / SEQMAP).parent.mkdir(parents=True)
    (root / "gt" / SEQMAP).write_text(f"name\n{SEQ}\n")
    d = root / "trk" / "t" / "data"
    d.mkdir(parents=True)
    lines = [f"{int(r[0]) + 1},{int(r[1])},{r[2]},{r[3]},{r[4]},{r[5]},1,-1,-1,-1" for r in hyp]
    (d / f"{SEQ}.txt").write_text("\n".join(lines) + "\n")


def test_gt_classes_are_trackeval_distractors():
    rows = gt_rows(_truth())
    cls = {int(r[1]): int(r[7]) for r in rows}
    assert cls == {1: 1, 3: 2, 11: 8, 12: 8}
    assert {int(r[1]): int(r[6]) for r in rows} == {1: 1, 3: 0, 11: 0, 12: 0}
    assert MOVER_MOT_CLASS == {"bicycle": 2, "trolley": 8, "pushchair": 8}


def test_trackeval_and_vigil_agree_on_boxes_on_movers(tmp_path, run_trackeval):
    truth = _truth()
    # a class-agnostic tracker: the person in every frame (id 5), the cyclist (id 6) and
    # the trolley (id 7) in frames 1-4, one stray box (id 8) in frame 0
    hyp = [(f, 5, *BOX[1]) for f in range(N)]
    hyp += [(f, 6, *BOX[3]) for f in range(1, N)] + [(f, 7, *BOX[11]) for f in range(1, N)]
    hyp += [(0, 8, 100, 80, 10, 10)]
    h = np.array(hyp, float)
    _write(tmp_path, truth, h)
    te = run_trackeval(tmp_path / "gt", tmp_path / "trk", "t")
    assert te["CLEAR"]["CLR_FP"] == 1 and te["CLEAR"]["CLR_FN"] == 0
    assert te["CLEAR"]["MOTA"] == 1 - 1 / N

    objs = TruthObjects(truth.frame, truth.id, truth.type, truth.visible,
                        np.zeros(len(truth)), np.zeros(len(truth)), truth.ignore)  # fmt: skip
    from bench.metrics import BoxRows

    hr = BoxRows(h[:, 0].astype(int), h[:, 1].astype(int), h[:, 2:6])
    ours = score_boxes({SEQ: (class_truth(objs, "person"), hr, N)})["combined"]
    assert (ours["FP"], ours["FN"], ours["MOTA"]) == (1, 0, te["CLEAR"]["MOTA"])
    on = box_movers_block(truth.frame, truth.id, truth.visible, truth.type,
                          hr.frame, hr.id, hr.box, IMAGE_IOU)  # fmt: skip
    assert on == {
        "bicycle": {"tracks": 1, "matches": 4, "objects": 1, "objects_tracked": 1},
        "pushchair": {"tracks": 0, "matches": 0, "objects": 1, "objects_tracked": 0},
        "trolley": {"tracks": 1, "matches": 4, "objects": 1, "objects_tracked": 1},
    }


def test_mot17_bicycle_and_vehicle_classes_would_be_false_positives(tmp_path, run_trackeval):
    """Why the export does not use MOT17's classes 4 (bicycle) and 6 (non-motorised
    vehicle): TrackEval's MOT17 preprocessing counts boxes on them as false positives."""
    truth = _truth()
    hyp = np.array([(f, 6, *BOX[3]) for f in range(N)] + [(f, 7, *BOX[11]) for f in range(N)])
    _write(tmp_path, truth, hyp.astype(float))
    gt = tmp_path / "gt" / SEQ / "gt" / "gt.txt"
    rows = [line.split(",") for line in gt.read_text().splitlines()]
    for r in rows:
        r[7] = {"3": "4", "11": "6", "12": "6"}.get(r[1], r[7])
    gt.write_text("\n".join(",".join(r) for r in rows) + "\n")
    te = run_trackeval(tmp_path / "gt", tmp_path / "trk", "t")
    assert te["CLEAR"]["CLR_FP"] == 2 * N
