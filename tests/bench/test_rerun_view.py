"""The rerun recording: it verifies (``rerun rrd verify``), its blueprint puts truth and
pipeline side by side, ended tracks are cleared, images/masks/boxes share their frames,
and the pieces (segments, colours, ties, event lines, laser colouring) on closed-form
cases."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.rerun_blueprint import eye_for_floor
from bench.rerun_events import event_text
from bench.rerun_laser import nearest_track
from bench.rerun_style import Ties, id_color, id_colors, pipeline_label
from bench.rerun_tracks import segments, send_boxes, send_ground_track
from bench.rerun_view import write_recording

RERUN = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")


def _verify(rrd: Path) -> None:
    r = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr


def _chunks(rrd: Path, blueprint: bool = False) -> dict[str, list[dict]]:
    """Entity path → its chunks as column dicts (recording store, or the blueprint's)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(rrd)
    store = reader.store(store=reader.blueprints()[0]) if blueprint else reader.store()
    out: dict[str, list[dict]] = {}
    for ch in store.stream():
        rb = ch.to_record_batch()
        out.setdefault(ch.entity_path, []).append(
            {n: rb.column(n).to_pylist() for n in rb.schema.names}
        )
    return out


def _frames_with(chunks: list[dict], component: str) -> list[int]:
    return sorted(f for c in chunks if component in c for f in c["frame"])


def _views(rrd: Path) -> list[tuple[str, str, str]]:
    """(class, name, origin) of every view of the recording's blueprint."""
    out = []
    for chunks in _chunks(rrd, blueprint=True).values():
        for c in chunks:
            if "ViewBlueprint:class_identifier" in c:
                out.append(
                    (
                        c["ViewBlueprint:class_identifier"][0][0],
                        c["ViewBlueprint:display_name"][0][0],
                        c["ViewBlueprint:space_origin"][0][0],
                    )
                )
    return sorted(out)


def _time_panel(rrd: Path) -> dict:
    c = _chunks(rrd, blueprint=True)["/time_panel"][0]
    return {k.split(":")[1]: v[0][0] for k, v in c.items() if k.startswith("TimePanelBlueprint:")}


# --- closed-form pieces -------------------------------------------------------------------


def test_segments_split_at_gaps_larger_than_the_step():
    assert segments(np.array([0, 2, 4, 10, 12]), 2) == [(0, 2), (3, 4)]
    assert segments(np.array([5]), 1) == [(0, 0)]
    assert segments(np.array([], int), 1) == []


def _save(tmp_path: Path, fill) -> Path:
    import rerun as rr

    rec = rr.RecordingStream("t", recording_id="t")
    fill(rec)
    path = tmp_path / "t.rrd"
    rec.save(str(path))
    return path


def test_send_boxes_clears_after_each_segment(tmp_path):
    frames = np.array([0, 2, 4, 10, 12])
    xyxy = np.tile([1.0, 2.0, 5.0, 8.0], (5, 1))
    out: list[int] = []
    path = _save(tmp_path, lambda rec: out.extend(
        send_boxes(rec, "b/1", frames, xyxy, 25.0, 2, "person 1", (1, 2, 3))))  # fmt: skip
    assert out == [6, 14]  # first grid frame after each segment's last
    ch = _chunks(path)["/b/1"]
    assert _frames_with(ch, "Clear:is_recursive") == [6, 14]
    assert _frames_with(ch, "Boxes2D:centers") == [0, 2, 4, 10, 12]
    assert _frames_with(ch, "Boxes2D:labels") == [0, 10]  # re-labelled after the clear
    _verify(path)


def test_ground_path_grows_with_time(tmp_path):
    n = 50
    pos = np.column_stack([np.arange(n) * 0.1, np.zeros(n), np.zeros(n)])

    def fill(rec):
        send_ground_track(rec, "g/1", np.arange(n), pos, 25.0, "person 1", (1, 2, 3), 0.2)

    ch = _chunks(_save(tmp_path, fill))
    strips = [(f, s) for c in ch["/g/1/path"] if "LineStrips3D:strips" in c
              for f, s in zip(c["frame"], c["LineStrips3D:strips"], strict=True)]  # fmt: skip
    lengths = [len(s[0]) for _, s in sorted(strips)]
    assert lengths == sorted(lengths) and lengths[0] <= 2 and lengths[-1] > 5
    assert sorted(strips)[0][0] == 0 and sorted(strips)[-1][0] == n - 1  # starts with the track
    assert _frames_with(ch["/g/1"], "Clear:is_recursive") == [n]


def test_colours_differ_per_id_and_between_truth_and_pipeline():
    truth = {id_color(i) for i in range(1, 30)}
    assert len(truth) == 29
    assert all(id_color(i) != id_color(i, "pipeline") for i in range(1, 30))
    np.testing.assert_array_equal(id_colors(np.array([0, -1]))[0], (150, 150, 150))


def test_ties_follow_the_scoring_match():
    truth = {
        "events": [{"type": "alarm", "frame": 100, "luggage_id": 101, "owner_id": 1}],
        "luggage": [{"id": 101, "xy": [0.5, 0.0], "owner_id": 1}],
    }
    pred = {
        "events": [{"type": "alarm", "frame": 103, "luggage_id": 8, "owner_id": 3}],
        "luggage": [{"id": 8, "xy": [0.7, 0.1]}, {"id": 9, "xy": [4.0, 4.0]}],
    }
    ties = Ties.from_reports(pred, truth)
    assert ties.luggage == {8: 101} and ties.owners == {3: 1}
    assert pipeline_label(8, "luggage", ties) == "trk 8 = bag 101"
    assert pipeline_label(9, "luggage", ties) == "bag trk 9"
    assert ties.color(8, "luggage") == id_color(101)
    assert ties.bag(9) == "trk 9 (no truth bag)"


def test_event_lines_are_generic_in_type_and_fields():
    ties = Ties(luggage={8: 101})
    line = event_text({"type": "theft", "frame": 7, "luggage_id": 8, "thief_id": 4}, "pipeline",
                      ties)  # fmt: skip
    assert line == "pipeline theft: luggage bag 101 (trk 8), thief 4"
    assert event_text({"type": "meeting", "frame": 1, "person_ids": [1, 2]}, "truth") == (
        "truth meeting: person [1, 2]"
    )
    swap = {"type": "bag_swap", "frame": 2, "luggage_ids": [8, 9]}
    assert event_text(swap, "pipeline", ties) == (
        "pipeline bag_swap: luggage [bag 101 (trk 8), trk 9 (no truth bag)]"
    )


def test_events_with_a_place_are_marked_in_3d_for_a_while(tmp_path):
    from bench.rerun_events import log_events

    evs = [{"type": "loitering", "frame": 100, "person_id": 3, "xy": [1.0, 2.0]},
           {"type": "meeting", "frame": 50, "person_ids": [1, 2]}]  # fmt: skip
    n: list[int] = []
    ch = _chunks(_save(tmp_path, lambda rec: n.append(log_events(rec, evs, "truth", 25.0))))
    assert n == [2]
    assert sum(len(c["frame"]) for c in ch["/events/truth"] if "TextLog:text" in c) == 2
    mark = ch["/world/events/truth/1"]  # the loitering (second in frame order), 3 s
    assert _frames_with(mark, "Points3D:positions") == [100]
    assert _frames_with(mark, "Clear:is_recursive") == [175]
    assert "/world/events/truth/0" not in ch  # the meeting has no place


def test_laser_returns_take_the_nearest_track_within_the_radius():
    ids = nearest_track(np.array([[0.0, 0.0], [1.1, 0.0], [5.0, 5.0]]),
                        np.array([[0.1, 0.0], [1.0, 0.0]]), np.array([7, 9]))  # fmt: skip
    assert ids.tolist() == [7, 9, 0]


def test_eye_frames_the_floor_from_the_south_above():
    eye = eye_for_floor({"x_min": -5, "x_max": 5, "y_min": 0, "y_max": 4})
    assert eye["look_target"] == [0.0, 2.0, 0.0]
    x, y, z = eye["position"]
    assert x == 0.0 and y < 0 and z > 4


# --- recordings of generated data ---------------------------------------------------------


@pytest.fixture(scope="module")
def tiny_run(tiny_clip, tmp_path_factory) -> Path:
    """A video run of the 12-s tiny clip (the person leaves the camera at ≈ 11.5 s)."""
    from pipeline.run import run_dataset

    run = tmp_path_factory.mktemp("run") / "run"
    run_dataset(tiny_clip, run)
    return run


@pytest.mark.render
def test_recording_of_a_dataset(tiny_clip, tmp_path):
    rrd = tmp_path / "ds.rrd"
    out = write_recording(tiny_clip, rrd, stride=5)
    assert out["frames_logged"] == 61  # frames 0, 5, ..., 300
    ch = _chunks(rrd)
    for e in (
        "/world/cam/image",
        "/world/cam/image/mask",
        "/world/cam",
        "/world/truth/1/pos",
        "/world/truth/1/path",
        "/world/truth/101/pos",
        "/world/cam/image/truth/1",
        "/world/cam/image/truth/101",
        "/world/env/floor",
        "/world/env/props",
        "/world/luggage/101/rings",
        "/plots/distances/bag_101/truth",
    ):
        assert e in ch, (e, sorted(ch))
    # images, masks and boxes on the same frames (every 5th)
    images = _frames_with(ch["/world/cam/image"], "EncodedImage:blob")
    assert images == list(range(0, 301, 5)) == out["image_frames"]["cam"]
    assert _frames_with(ch["/world/cam/image/mask"], "SegmentationImage:buffer") == images
    boxes = _frames_with(ch["/world/cam/image/truth/1"], "Boxes2D:centers")
    assert boxes and set(boxes) <= set(images) and set(np.diff(boxes)) == {5}
    # the person leaves the camera's view before the clip ends: a Clear after the last box
    clears = _frames_with(ch["/world/cam/image/truth/1"], "Clear:is_recursive")
    assert clears == [boxes[-1] + 5] and clears[0] <= 300
    assert _views(rrd) == [
        ("2D", "cam: truth boxes + mask", "world/cam/image"),
        ("3D", "truth world", "world"),
        ("TextLog", "events", "events"),
        ("TimeSeries", "owner distance, m", "plots/distances"),
    ]
    assert _time_panel(rrd)["fps"] == 25.0
    _verify(rrd)


@pytest.mark.render
def test_recording_of_a_video_run(tiny_run, tmp_path):
    """Truth and pipeline side by side: two 2-D views of the camera, two 3-D views."""
    rrd = tmp_path / "run.rrd"
    out = write_recording(tiny_run, rrd, stride=2)
    views = _views(rrd)
    spatial = [v for v in views if v[0] in ("2D", "3D")]
    assert spatial == [
        ("2D", "cam: pipeline boxes", "world/cam/image"),
        ("2D", "cam: truth boxes + mask", "world/cam/image"),
        ("3D", "pipeline world", "world"),
        ("3D", "truth world", "world"),
    ]
    bp = _chunks(rrd, blueprint=True)
    eyes = [c for e, cs in bp.items() if e.endswith("/EyeControls3D") for c in cs]
    assert len(eyes) == 2
    ch = _chunks(rrd)
    pipe = [e for e in ch if e.startswith("/world/cam/image/pipeline/")]
    assert pipe, sorted(ch)
    images = set(out["image_frames"]["cam"])
    for e in pipe:
        f = _frames_with(ch[e], "Boxes2D:centers")
        assert set(f) <= images, e  # pipeline boxes only on image frames
        cleared = _frames_with(ch[e], "Clear:is_recursive")
        assert cleared[-1] == f[-1] + 2 and not set(cleared) & set(f), e
    assert any(e.startswith("/world/pipeline/") for e in ch)
    _verify(rrd)


def test_recording_of_a_laser_run(tmp_path):
    from pipeline.run import run_dataset
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, _ = resolve("lab-pingpong")
    ds, _ = generate(spec, tmp_path / "lab", seed=1, duration=30.0, render=False)
    run_dataset(ds, tmp_path / "run")
    rrd = tmp_path / "lab.rrd"
    out = write_recording(tmp_path / "run", rrd)
    ch = _chunks(rrd)
    n_lasers = len(spec.sensors.lasers)
    assert out["scans_logged"] == n_lasers * 301  # 30 s at 10 Hz, scans 0..300
    for las in spec.sensors.lasers:
        for side in ("truth", "pipeline"):
            assert f"/world/lasers/{las.name}/{side}" in ch
    # the same returns, coloured differently where a pipeline track is
    las = spec.sensors.lasers[0].name
    t = [c for c in ch[f"/world/lasers/{las}/truth"] if "Points3D:colors" in c]
    p = [c for c in ch[f"/world/lasers/{las}/pipeline"] if "Points3D:colors" in c]
    assert sum(map(len, (c["frame"] for c in t))) == sum(map(len, (c["frame"] for c in p)))
    assert any(e.startswith("/world/pipeline/") for e in ch)
    assert any(e.startswith("/world/truth/") for e in ch)
    assert _time_panel(rrd)["fps"] == 20.0  # the simulation's tick rate, not 30
    assert [v for v in _views(rrd) if v[0] == "3D"] == [
        ("3D", "pipeline world", "world"),
        ("3D", "truth world", "world"),
    ]
    _verify(rrd)


def _id_pixels(png: Path, color: tuple[int, int, int]) -> int:
    """Pixels of ``color`` (±20 per channel) in the truth 2-D view: the top of the left
    column of the default blueprint."""
    from PIL import Image

    a = np.asarray(Image.open(png).convert("RGB")).astype(int)
    h, w, _ = a.shape
    view = a[int(0.06 * h) : int(0.5 * h), : int(0.36 * w)]
    return int((np.abs(view - np.asarray(color)).max(axis=2) < 20).sum())


@pytest.mark.render
@pytest.mark.skipif(not __import__("bench.rerun_shot").rerun_shot.has_vulkan(),
                    reason="no Vulkan driver for the headless viewer")  # fmt: skip
def test_the_real_viewer_shows_no_box_after_the_track_ended(tiny_run, tmp_path):
    """Screenshots of the headless rerun viewer: person 1's truth box (its colour in the
    truth camera view) is there at frame 270 and gone at frame 300, after it left."""
    from bench.rerun_shot import screenshots

    rrd = tmp_path / "tiny.rrd"
    out = write_recording(tiny_run, rrd, stride=10)
    (end,) = out["clears"]["world/cam/image/truth/1"]
    assert 270 < end <= 300
    before, after = screenshots(rrd, [270, 300], tmp_path, settle_s=2.0)
    assert _id_pixels(before, id_color(1)) > 200
    assert _id_pixels(after, id_color(1)) == 0
