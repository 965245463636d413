"""``vigil score DATASET --tracks … --ground … --events … --laser-tracks … --out``: results
made elsewhere score like vigil's own run, and every bad input is one line naming the
file, the line or field and the problem, exit status 2, nothing written."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from bench.result_files import MOT_LUGGAGE_CLASS
from bench.score import ResultFiles, result_files_in, score_results, score_run


@pytest.fixture(scope="module")
def truth_only(tmp_path_factory) -> Path:
    """The first 4 s of pets-s1, truth only (camera ``cam3``, 101 frames)."""
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("pets-s1")
    out, _ = generate(spec, tmp_path_factory.mktemp("ds") / "d", duration=4.0, render=False,
                      cameras=["cam3"])  # fmt: skip
    return out


def vigil(args: list[str], monkeypatch, capsys) -> tuple[int, str, str]:
    """Run ``vigil ARGS`` in this process: (exit status, stdout, stderr)."""
    from bench.cli import main

    monkeypatch.setattr(sys, "argv", ["vigil", *args])
    monkeypatch.setenv("COLUMNS", "300")
    try:
        main()
        rc = 0
    except SystemExit as exc:
        rc = int(exc.code or 0)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def ground_csv_from_truth(dataset: Path, path: Path, n: int | None = None) -> None:
    t = pq.read_table(dataset / "truth" / "trajectories.parquet").to_pandas()
    t = t[t["type"] == "person"].drop_duplicates(["frame", "id"])
    t = t.head(n) if n else t
    lines = ["frame,id,x,y,class"] + [
        f"{r.frame},{r.id},{r.x},{r.y},person" for r in t.itertuples(index=False)
    ]
    path.write_text("\n".join(lines) + "\n")


MOT_OK = "1,1,10,10,5,20,1,-1,-1,-1\n"

BAD_TRACKS = [
    ("1,2,3\n", "line 1: 3 columns (expected 6 to 10"),
    (MOT_OK + "2,1,10,10,5,20,1,-1\n", "line 2: 8 columns, but the first line has 10"),
    ("1,1,nan,10,5,20,1,-1,-1,-1\n", "line 1: bb_left is nan (must be finite)"),
    ("1,abc,10,10,5,20,1,-1,-1,-1\n", "line 1: id 'abc' is not an integer"),
    ("1,1.5,10,10,5,20,1,-1,-1,-1\n", "line 1: id '1.5' is not an integer"),
    (MOT_OK + "500,1,10,10,5,20,1,-1,-1,-1\n", "line 2: frame 500 outside the dataset (1…101"),
    ("0,1,10,10,5,20,1,-1,-1,-1\n", "line 1: frame 0 outside the dataset"),
    (MOT_OK + MOT_OK, "line 2: id 1 twice in frame 1"),
    ("1,1,10,10,-5,20,1,-1,-1,-1\n", "line 1: box -5×20 px: width and height must be > 0"),
    ("1,1,10,10,5,20,1,3,-1,-1\n", "line 1: class 3 (column 8) must be"),
    ("1,-4,10,10,5,20,1,-1,-1,-1\n", "line 1: id -4 must be ≥ 0"),
    ("1,1,10,10,5,20,1,-1,-1,-1,\n", "line 1: 11 columns"),
]


@pytest.mark.parametrize(("text", "needle"), BAD_TRACKS)
def test_bad_tracks_one_line(truth_only, tmp_path, monkeypatch, capsys, text, needle):
    f = tmp_path / "t.txt"
    f.write_text(text)
    out = tmp_path / "scores.json"
    rc, _, err = vigil(["score", str(truth_only), "--tracks", f"cam3={f}", "--out", str(out)],
                       monkeypatch, capsys)  # fmt: skip
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2 and len(lines) == 1, err
    assert f"{f}: {needle}" in lines[0], lines[0]
    assert not out.exists() and not list(tmp_path.glob(".scores*"))


BAD_OTHER = [
    ("tracks", "cam9", MOT_OK, "unknown camera 'cam9' (the dataset has: cam3)"),
    ("ground", None, "frame,id,x\n0,1,2\n", "line 1: header 'frame,id,x': missing ['y']"),
    ("ground", None, "frame,id,x,y\n0,1,nan,2\n", "line 2: x is nan (must be finite)"),
    ("ground", None, "frame,id,x,y\n101,1,1,2\n", "line 2: frame 101 outside the dataset (0…100"),
    ("ground", None, "frame,id,x,y\n3,x1,1,2\n", "line 2: id 'x1' is not an integer"),
    ("ground", None, "frame,id,x,y,class\n3,1,1,2,car\n", "line 2: class 'car' must be"),
    ("events", None, '{"events": [{"type": "alarm"}]}', "events[0].frame: missing"),
    ("events", None, '{"events": [{"type": "alarm", "frame": 9999}]}',
     "events[0].frame: 9999 outside the dataset (0…100)"),
    ("events", None, '{"events": [{"type": "boom", "frame": 1}]}', "events[0].type: type 'boom'"),
    ("events", None, '{"events": [{"type": "alarm", "frame": 1, "luggage_id": "a"}]}',
     "events[0].luggage_id: 'a' is not an integer"),
    ("events", None, '{"events": [], "luggage": [{"id": 1, "xy": [1]}]}', "luggage[0].xy: must"),
    ("events", None, '{"events": [', "line 1: not JSON"),
    ("laser-tracks", None, "t,id,x,y\n0,1,0,0\n", "the dataset has no laser scans"),
]  # fmt: skip


@pytest.mark.parametrize(("opt", "cam", "text", "needle"), BAD_OTHER)
def test_bad_result_files_one_line(truth_only, tmp_path, monkeypatch, capsys, opt, cam, text,
                                   needle):  # fmt: skip
    f = tmp_path / "input"
    f.write_text(text)
    out = tmp_path / "scores.json"
    arg = f"{cam}={f}" if cam else str(f)
    rc, _, err = vigil(["score", str(truth_only), f"--{opt}", arg, "--out", str(out)],
                       monkeypatch, capsys)  # fmt: skip
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2 and len(lines) == 1, err
    assert f"{f}: {needle}" in lines[0], lines[0]
    assert not out.exists()


def test_usage_errors_one_line(truth_only, tmp_path, monkeypatch, capsys):
    for args, needle in [
        (["--tracks", "nocam"], "--tracks: 'nocam': expected CAM=FILE"),
        (["--ground", str(tmp_path / "none.csv")], "none.csv: no such file (ground)"),
        ([], "no result files given"),
    ]:
        rc, _, err = vigil(["score", str(truth_only), *args], monkeypatch, capsys)
        assert rc == 2 and len(err.strip().splitlines()) == 1 and needle in err, err


def test_bad_out_one_line_before_scoring(truth_only, tmp_path, monkeypatch, capsys):
    """``--out`` is checked like every other output (contracts.outputs.check_output) before
    any scoring: a directory, a path under a file, a dangling link or a file that is not
    a scores document is refused with one line, status 2, and is left as it was; a
    previous scores.json is replaced."""
    f = tmp_path / "ground.csv"
    f.write_text("frame,id,x,y\n0,1,0,0\n")
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "config.json").write_text('{"detect_every": 2}')
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    for out, needle in [
        (tmp_path, "is a directory"),
        (tmp_path / "notes.txt" / "s.json", "is not a directory"),
        (tmp_path / "notes.txt" / "d" / "s.json", "is not a directory"),
        (tmp_path / "link", "dangling symbolic link"),
        (tmp_path / "notes.txt", "not a file vigil wrote"),
        (tmp_path / "config.json", "not a file vigil wrote"),
        (tmp_path / "x" / "..", "not a usable output path"),
    ]:
        rc, outp, err = vigil(["score", str(truth_only), "--ground", str(f), "--out", str(out)],
                              monkeypatch, capsys)  # fmt: skip
        assert rc == 2 and len(err.strip().splitlines()) == 1 and needle in err, (out, err)
        assert "ground" not in outp  # refused before the table
    assert (tmp_path / "notes.txt").read_text() == "mine"
    assert (tmp_path / "link").is_symlink() and not (tmp_path / "x").exists()
    assert (tmp_path / "config.json").read_text() == '{"detect_every": 2}'
    out = tmp_path / "scores.json"
    for _ in range(2):  # written, then replaced
        rc, _, err = vigil(["score", str(truth_only), "--ground", str(f), "--out", str(out)],
                           monkeypatch, capsys)  # fmt: skip
        assert rc == 0, err
    assert json.loads(out.read_text())["source"] == "external"


def test_events_without_luggage_id_are_bad_input(truth_only, tmp_path, monkeypatch, capsys):
    """Issue 11: an event must say which bag it is about; without ``luggage_id`` one line,
    status 2, nothing written. With it (the truth's own ids) the events score exactly."""
    truth = json.loads((truth_only / "truth" / "events.json").read_text())
    f = tmp_path / "events.json"
    out = tmp_path / "o" / "scores.json"
    f.write_text(json.dumps({"events": [{"type": "alarm", "frame": 3}]}))
    rc, _, err = vigil(["score", str(truth_only), "--events", str(f), "--out", str(out)],
                       monkeypatch, capsys)  # fmt: skip
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2 and len(lines) == 1 and f"{f}: events[0].luggage_id: missing" in lines[0]
    assert not out.exists()
    ev = {"events": [{k: e[k] for k in ("type", "frame", "luggage_id")} for e in truth["events"]]}
    ev["events"].append({"type": "alarm", "frame": 3, "luggage_id": 99999})
    f.write_text(json.dumps(ev))
    rc, _, err = vigil(["score", str(truth_only), "--events", str(f), "--out", str(out)],
                       monkeypatch, capsys)  # fmt: skip
    assert rc == 0, err
    s = json.loads(out.read_text())
    assert s["events"]["false"] == 1 and s["events"]["missed"] == 0
    assert len(s["events"]["matched"]) == len(truth["events"])
    assert "tracking" not in s and "laser" not in s  # blocks only for given inputs


def test_truth_as_ground_results_scores_one(truth_only, tmp_path):
    ground_csv_from_truth(truth_only, tmp_path / "ground.csv")
    rf = result_files_in(tmp_path)
    assert rf.ground == tmp_path / "ground.csv" and not rf.tracks and rf.events is None
    s = score_results(truth_only, rf)
    g = s["tracking"]["ground"]
    assert g["MOTA"] == pytest.approx(1.0) and g["IDF1"] == pytest.approx(1.0) and g["GT"] > 0
    assert s["MOTA"] == g["MOTA"] and "events" not in s
    # no boxes in a truth-only dataset: the image block says why it is skipped
    (tmp_path / "cam3").mkdir()
    (tmp_path / "cam3" / "tracks.txt").write_text(MOT_OK)
    s = score_results(truth_only, result_files_in(tmp_path))
    assert "skipped" in s["tracking"]["cameras"]["cam3"]


@pytest.mark.render
def test_external_results_score_like_the_run(tiny_clip, tmp_path):
    """A pipeline run's own files given as external results give the same blocks: the raw
    (class-agnostic) tracks.txt the same person numbers, its luggage rows labelled 12 the
    same luggage numbers."""
    from bench.export.mot import CLASS_LUGGAGE
    from pipeline.video.run import VideoPipelineConfig, run_video

    assert CLASS_LUGGAGE == MOT_LUGGAGE_CLASS
    run = tmp_path / "run"
    run_video(tiny_clip, run, VideoPipelineConfig(detect_every=0))
    s_run = score_run(run)
    res = tmp_path / "res"
    (res / "cam").mkdir(parents=True)
    shutil.copy(run / "cam" / "tracks.txt", res / "cam" / "tracks.txt")
    g = pq.read_table(run / "tracks_ground.parquet").to_pandas()
    g[["frame", "id", "x", "y"]].to_csv(res / "ground.csv", index=False)
    shutil.copy(run / "events.json", res / "events.json")
    s_ext = score_results(tiny_clip, result_files_in(res))
    person = {k: v for k, v in s_run["tracking"]["image"].items() if k != "luggage"}
    assert {k: v for k, v in s_ext["tracking"]["image"].items() if k != "luggage"} == person
    assert s_ext["tracking"]["ground"] == s_run["tracking"]["ground"]
    assert s_ext["events"] == s_run["events"]
    assert s_ext["source"] == "external" and s_ext["MOTA"] == s_run["MOTA"]
    assert np.isfinite(s_ext["tracking"]["image"]["HOTA"])
    lug = set(g["id"][g["type"] == "luggage"].tolist())
    assert lug
    rows = []
    for line in (run / "cam" / "tracks.txt").read_text().splitlines():
        p = line.split(",")
        if int(p[1]) in lug:
            rows.append(",".join([*p[:7], str(MOT_LUGGAGE_CLASS), *p[8:]]))
    (res / "cam" / "tracks.txt").write_text("\n".join(rows) + "\n")
    s_lug = score_results(tiny_clip, ResultFiles({"cam": res / "cam" / "tracks.txt"}))
    assert s_lug["tracking"]["image"]["luggage"] == s_run["tracking"]["image"]["luggage"]


def test_result_files_dataclass_paths():
    rf = ResultFiles({"cam": "a.txt"}, ground="g.csv")
    assert rf.tracks == {"cam": Path("a.txt")} and rf.ground == Path("g.csv")
    assert not rf.empty() and ResultFiles().empty()


@pytest.fixture(scope="module")
def lab_run(tmp_path_factory) -> tuple[Path, Path]:
    """20 s of lab-pingpong (three lasers) and a laser-pipeline run on it."""
    from pipeline.run import run_dataset
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("lab-pingpong")
    root = tmp_path_factory.mktemp("lab")
    ds, _ = generate(spec, root / "lab", seed=0, duration=20.0)
    run_dataset(ds, root / "run")
    return ds, root / "run"


def test_external_laser_tracks_score_like_the_run(lab_run, tmp_path, monkeypatch, capsys):
    ds, run = lab_run
    s_run = score_run(run)
    t = pq.read_table(run / "tracks_ground.parquet").to_pandas()
    f = tmp_path / "laser_tracks.csv"
    t[["t", "id", "x", "y"]].to_csv(f, index=False)
    s_ext = score_results(ds, ResultFiles(laser_tracks=f))
    assert s_ext["laser"]["tracking"] == s_run["laser"]["tracking"]
    assert s_ext["MOTA"] == s_run["MOTA"] and "tracking" not in s_ext
    # times off the scan instants by less than half a scan period snap to them
    t2 = t.assign(t=t["t"] + 0.03)
    t2[["t", "id", "x", "y"]].to_csv(f, index=False)
    assert (
        score_results(ds, ResultFiles(laser_tracks=f))["laser"]["tracking"]["MOTA"]
        == (s_run["laser"]["tracking"]["MOTA"])
    )
    f.write_text("t,id,x,y\n999,1,0,0\n")
    rc, _, err = vigil(["score", str(ds), "--laser-tracks", str(f)], monkeypatch, capsys)
    assert rc == 2 and f"{f}: line 2: t = 999 s outside the dataset's scans" in err, err
