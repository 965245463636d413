"""TrackEval's own MOT17 pipeline on ``vigil export --format mot`` plus a tracker file gives
the person-class MOTA, IDF1 and HOTA of ``vigil score``, to 1e-6, on a rendered PETS clip:
for a vigil run's ``tracks.txt`` and for a noisy tracker made from the truth (jitter,
identity swaps, false positives, boxes on hardly visible people and on bags)."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np
import pytest

from bench.score import ResultFiles, score_results, score_run

pytestmark = pytest.mark.render

SEQ = "pets-s1-seed0-cam3"


@pytest.fixture(scope="module")
def pets(tmp_path_factory) -> tuple[Path, Path, Path]:
    """The first 10 s of pets-s1 seed 0, rendered; its mot export; a video-pipeline run."""
    from bench.export import export_dataset
    from pipeline.video.run import VideoPipelineConfig, run_video
    from scenarios.registry import resolve
    from sim.generate import generate

    root = tmp_path_factory.mktemp("pets")
    spec, _ = resolve("pets-s1")
    ds, _ = generate(spec, root / "pets-s1", seed=0, duration=10.0, render=True, workers=1,
                     cameras=["cam3"])  # fmt: skip
    export_dataset(ds, "mot", root / "mot")
    run_video(ds, root / "run", VideoPipelineConfig(n_background=60))
    return ds, root / "mot", root / "run"


def trackeval_pedestrian(gt: Path, tracker_file: Path) -> dict[str, float]:
    """TrackEval's MotChallenge2DBox + HOTA / CLEAR / Identity on the unmodified export."""
    with contextlib.redirect_stdout(io.StringIO()):
        import trackeval

    trackers = tracker_file.parent.parent.parent
    name = tracker_file.parent.parent.name
    ev = trackeval.Evaluator({"USE_PARALLEL": False, "PRINT_RESULTS": False,
                              "PRINT_CONFIG": False, "OUTPUT_SUMMARY": False,
                              "OUTPUT_DETAILED": False, "PLOT_CURVES": False,
                              "TIME_PROGRESS": False, "BREAK_ON_ERROR": True})  # fmt: skip
    ds = trackeval.datasets.MotChallenge2DBox({
        "GT_FOLDER": str(gt), "TRACKERS_FOLDER": str(trackers), "TRACKERS_TO_EVAL": [name],
        "SKIP_SPLIT_FOL": True, "BENCHMARK": "VIGIL", "SPLIT_TO_EVAL": "all",
        "PRINT_CONFIG": False,
    })  # fmt: skip
    metrics = [trackeval.metrics.HOTA(), trackeval.metrics.CLEAR(), trackeval.metrics.Identity()]
    with contextlib.redirect_stdout(io.StringIO()):
        res, msg = ev.evaluate([ds], metrics)
    assert msg["MotChallenge2DBox"][name] == "Success", msg
    r = res["MotChallenge2DBox"][name]["COMBINED_SEQ"]["pedestrian"]
    return {"MOTA": float(r["CLEAR"]["MOTA"]), "IDF1": float(r["Identity"]["IDF1"]),
            "HOTA": float(np.mean(r["HOTA"]["HOTA"])), "FP": int(r["CLEAR"]["CLR_FP"]),
            "IDSW": int(r["CLEAR"]["IDSW"])}  # fmt: skip


def tracker_file(root: Path, name: str, text: str) -> Path:
    p = root / name / "data" / f"{SEQ}.txt"
    p.parent.mkdir(parents=True)
    p.write_text(text)
    return p


def noisy_tracker(gt: np.ndarray, seed: int = 3) -> str:
    """MOT rows from every gt row (valid, distractor and bag boxes): boxes jittered by
    σ = 2 px, ids of two objects swapped half-way, every 7th row dropped, a stray false
    positive every 10th frame."""
    rng = np.random.default_rng(seed)
    rows = gt[np.arange(len(gt)) % 7 != 3].copy()
    rows[:, 2:6] += rng.normal(0.0, 2.0, (len(rows), 4))
    rows[:, 4:6] = np.maximum(rows[:, 4:6], 1.0)
    ids = np.unique(rows[:, 1])
    if ids.size >= 2:
        late = rows[:, 0] > np.median(rows[:, 0])
        a, b = (rows[:, 1] == ids[0]) & late, (rows[:, 1] == ids[1]) & late
        rows[a, 1], rows[b, 1] = ids[1], ids[0]
    frames = np.unique(gt[:, 0])[::10]
    stray = np.column_stack([frames, np.full(frames.size, 9999), np.full(frames.size, 650.0),
                             np.full(frames.size, 500.0), np.full(frames.size, 30.0),
                             np.full(frames.size, 60.0)])  # fmt: skip
    out = np.r_[rows[:, :6], stray]
    fmt = "{:.0f},{:.0f},{:.3f},{:.3f},{:.3f},{:.3f},1,-1,-1,-1\n"
    return "".join(fmt.format(*r) for r in out.tolist())


def test_vigil_run_matches_trackeval_on_the_export(pets, tmp_path):
    _, mot, run = pets
    ours = score_run(run)["tracking"]["image"]
    assert ours["GT"] > 0 and ours["n_track_ids"] > 0
    f = tracker_file(tmp_path, "vigil", (run / "cam3" / "tracks.txt").read_text())
    theirs = trackeval_pedestrian(mot, f)
    for k in ("MOTA", "IDF1", "HOTA"):
        assert ours[k] == pytest.approx(theirs[k], abs=1e-6), k
    assert (ours["FP"], ours["IDSW"]) == (theirs["FP"], theirs["IDSW"])


def test_noisy_tracker_matches_trackeval_on_the_export(pets, tmp_path):
    ds, mot, _ = pets
    gt = np.loadtxt(mot / SEQ / "gt" / "gt.txt", delimiter=",", ndmin=2)
    assert {1, 8}.issubset(set(gt[:, 7].astype(int).tolist()))  # valid and distractor people
    f = tracker_file(tmp_path, "noisy", noisy_tracker(gt))
    theirs = trackeval_pedestrian(mot, f)
    ours = score_results(ds, ResultFiles({"cam3": f}))["tracking"]["image"]
    assert 0 < theirs["MOTA"] < 1 and theirs["IDSW"] > 0 and theirs["FP"] > 0
    for k in ("MOTA", "IDF1", "HOTA"):
        assert ours[k] == pytest.approx(theirs[k], abs=1e-6), k
    assert (ours["FP"], ours["IDSW"]) == (theirs["FP"], theirs["IDSW"])
