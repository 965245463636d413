"""Box metrics through the ``vigil score`` code path: the py-motmetrics reference sequences
TUD-Campus / TUD-Stadtmitte reproduce the published TrackEval values, and the MOTChallenge
don't-care rule agrees with TrackEval's own MOT17 reader on a toy case."""

from __future__ import annotations

import contextlib
import io
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from bench.metrics import (
    DISTRACTOR,
    METRICS,
    SCORING_BLOCKS,
    VALID,
    BoxRows,
    box_iou,
    box_sequence,
    iou_distances,
    tracking_metrics,
)
from bench.result_files import read_mot_results
from bench.score import score_boxes

#: MOTChallenge seqinfo.ini seqLength of the two sequences
TUD_FRAMES = {"TUD-Campus": 71, "TUD-Stadtmitte": 179}


def tud_dir(name: str) -> Path:
    return Path(str(resources.files("motmetrics") / "data" / name))


def gt_rows(path: Path) -> BoxRows:
    """A MOTChallenge gt.txt (MOT15 style: every row a valid person)."""
    a = np.loadtxt(path, delimiter=",", ndmin=2)
    return BoxRows(a[:, 0].astype(np.int64) - 1, a[:, 1].astype(np.int64), a[:, 2:6])


def test_tud_reference_reproduces_published_values():
    seqs = {}
    for name, n in TUD_FRAMES.items():
        hyp = read_mot_results(tud_dir(name) / "test.txt", n).rows
        seqs[name] = (gt_rows(tud_dir(name) / "gt.txt"), hyp, n)
    res = score_boxes(seqs)["combined"]
    published = {"MOTA": 0.555116, "IDF1": 0.624296, "HOTA": 0.399957, "DetA": 0.397683,
                 "AssA": 0.412450}  # fmt: skip
    for k, v in published.items():
        assert res[k] == pytest.approx(v, abs=5e-7), k
    assert (res["FP"], res["FN"], res["IDSW"]) == (58, 602, 14)


def test_trackeval_clear_and_identity_agree_with_motmetrics_on_tud():
    # two implementations of CLEAR-MOT / IDF1 give the same numbers per sequence
    for name, n in TUD_FRAMES.items():
        g = gt_rows(tud_dir(name) / "gt.txt")
        h = read_mot_results(tud_dir(name) / "test.txt", n).rows
        ours = score_boxes({name: (g, h, n)})["combined"]

        def frames(r: BoxRows) -> dict:
            return {int(f): (r.id[r.frame == f], r.box[r.frame == f]) for f in np.unique(r.frame)}

        mm = tracking_metrics(frames(g), frames(h), range(n), iou_distances)
        for k in ("MOTA", "IDF1", "FP", "FN", "IDSW"):
            assert ours[k] == pytest.approx(mm[k], abs=1e-12), (name, k)


def toy() -> tuple[BoxRows, BoxRows]:
    """Two frames: a valid person V (0, 0, 10, 20), a don't-care person D (3, 0, 10, 20) and
    one hypothesis H (1, 0, 10, 20): IoU(H, V) = 180/220 = 0.818, IoU(H, D) = 160/240 = 0.667."""
    truth = BoxRows(
        np.array([0, 0, 1, 1]),
        np.array([1, 2, 1, 2]),
        np.array([[0, 0, 10, 20], [3, 0, 10, 20]] * 2, float),
        np.array([VALID, DISTRACTOR] * 2),
    )
    hyp = BoxRows(np.array([0, 1]), np.array([7, 7]), np.array([[1, 0, 10, 20]] * 2, float))
    return truth, hyp


def run_trackeval(tmp: Path, seq: str, n: int, gt_lines: list[str], hyp_lines: list[str]) -> dict:
    """TrackEval's own MOT17 pipeline (MotChallenge2DBox + HOTA, CLEAR, Identity) on one
    sequence written as MOTChallenge files; the person-class combined fields."""
    with contextlib.redirect_stdout(io.StringIO()):
        import trackeval
    (tmp / "gt" / seq / "gt").mkdir(parents=True)
    (tmp / "gt" / seq / "gt" / "gt.txt").write_text("".join(gt_lines))
    (tmp / "gt" / seq / "seqinfo.ini").write_text(f"[Sequence]\nname={seq}\nseqLength={n}\n")
    (tmp / "tr" / "t" / "data").mkdir(parents=True)
    (tmp / "tr" / "t" / "data" / f"{seq}.txt").write_text("".join(hyp_lines))
    ev = trackeval.Evaluator({"PRINT_RESULTS": False, "PRINT_CONFIG": False,
                              "OUTPUT_SUMMARY": False, "OUTPUT_DETAILED": False,
                              "PLOT_CURVES": False, "PRINT_ONLY_COMBINED": True,
                              "TIME_PROGRESS": False, "DISPLAY_LESS_PROGRESS": True})  # fmt: skip
    ds = trackeval.datasets.MotChallenge2DBox({
        "GT_FOLDER": str(tmp / "gt"), "TRACKERS_FOLDER": str(tmp / "tr"),
        "SKIP_SPLIT_FOL": True, "SEQ_INFO": {seq: n}, "TRACKERS_TO_EVAL": ["t"],
        "PRINT_CONFIG": False,
    })  # fmt: skip
    cfg = {"THRESHOLD": 0.5, "PRINT_CONFIG": False}
    mets = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR(cfg), trackeval.metrics.Identity(cfg)]
    with contextlib.redirect_stdout(io.StringIO()):
        res, _ = ev.evaluate([ds], mets)
    r = res["MotChallenge2DBox"]["t"]["COMBINED_SEQ"]["pedestrian"]
    return {
        "MOTA": float(r["CLEAR"]["MOTA"]), "FN": int(r["CLEAR"]["CLR_FN"]),
        "FP": int(r["CLEAR"]["CLR_FP"]), "IDF1": float(r["Identity"]["IDF1"]),
        "HOTA": float(np.mean(r["HOTA"]["HOTA"])),
    }  # fmt: skip


def test_dont_care_rule_agrees_with_trackeval(tmp_path):
    truth, hyp = toy()
    ours = score_boxes({"toy": (truth, hyp, 2)})["combined"]
    # MOT17 gt: frame, id, x, y, w, h, consider, class (1 pedestrian, 8 distractor), visibility
    cls = {VALID: 1, DISTRACTOR: 8}
    gt = [
        f"{f + 1},{i},{b[0]:g},{b[1]:g},{b[2]:g},{b[3]:g},{int(r == VALID)},{cls[r]},1\n"
        for f, i, b, r in zip(truth.frame, truth.id, truth.box, truth.role, strict=True)
    ]
    hl = [f"{f + 1},{i},{b[0]:g},{b[1]:g},{b[2]:g},{b[3]:g},1,-1,-1,-1\n"
          for f, i, b in zip(hyp.frame, hyp.id, hyp.box, strict=True)]  # fmt: skip
    theirs = run_trackeval(tmp_path, "toy", 2, gt, hl)
    assert theirs["MOTA"] == 1.0 and theirs["FN"] == 0
    for k, v in theirs.items():
        assert ours[k] == pytest.approx(v, abs=1e-12), k
    # the rule vigil used before (match against don't-care objects first, alone) loses H
    t_frames = {f: (np.array([1]), truth.box[:1]) for f in (0, 1)}
    ignored = {f: (np.array([2]), truth.box[1:2]) for f in (0, 1)}
    h_frames = {f: (np.array([7]), hyp.box[:1]) for f in (0, 1)}
    old = tracking_metrics(t_frames, h_frames, range(2), iou_distances, ignored)
    assert (old["MOTA"], old["FN"]) == (0.0, 2)


def test_box_sequence_keeps_valid_only_and_relabels():
    truth, hyp = toy()
    d = box_sequence(truth, hyp, 3)
    assert d["num_timesteps"] == 3 and d["num_gt_dets"] == 2 and d["num_tracker_dets"] == 2
    assert d["num_gt_ids"] == 1 and d["num_tracker_ids"] == 1
    assert [g.tolist() for g in d["gt_ids"]] == [[0], [0], []]
    assert d["similarity_scores"][0] == pytest.approx(np.array([[180 / 220]]))
    # the hypothesis assigned to the distractor is removed when it is the better match
    far = BoxRows(np.array([0]), np.array([9]), np.array([[3, 0, 10, 20]], float))
    d = box_sequence(truth, far, 2)
    assert d["num_tracker_dets"] == 0


def test_box_sequence_rejects_duplicates_and_frames():
    truth, _ = toy()
    dup = BoxRows(np.array([0, 0]), np.array([7, 7]), np.zeros((2, 4)) + 5)
    with pytest.raises(ValueError, match="twice"):
        box_sequence(truth, dup, 2)
    with pytest.raises(ValueError, match="outside"):
        box_sequence(truth, BoxRows(np.array([5]), np.array([1]), np.ones((1, 4))), 2)


def test_box_iou_closed_form():
    iou = box_iou(
        np.array([[0, 0, 10, 10]], float), np.array([[5, 0, 10, 10], [0, 0, 0, 0]], float)
    )
    assert iou[0, 0] == pytest.approx(50 / 150) and iou[0, 1] == 0.0


def test_registry_blocks_name_known_metrics():
    for block, names in SCORING_BLOCKS.items():
        for n in names:
            m = METRICS[n]
            assert m.name == n and m.fields, block


def test_empty_class_gives_null_ratios_and_counts():
    empty = BoxRows(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 4)))
    res = score_boxes({"none": (empty, empty, 5)})["combined"]
    assert res["HOTA"] is None and res["MOTA"] is None and res["IDF1"] is None
    assert (res["FP"], res["FN"], res["GT"]) == (0, 0, 0)
    one = BoxRows(np.array([0]), np.array([1]), np.array([[0.0, 0.0, 10.0, 10.0]]))
    res = score_boxes({"fp": (empty, one, 5)})["combined"]
    assert res["FP"] == 1 and res["MOTA"] is None and res["HOTA"] == 0.0 and res["LocA"] is None
