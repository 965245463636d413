"""contracts: path templates, schemas, models, readers/writers and the directory checks."""

from __future__ import annotations

import copy
import io as stdio
import json
import shutil
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from contracts import io, paths, schemas
from contracts.check import Problem, check_dataset, check_run
from contracts.errors import VigilError
from contracts.models import Manifest, RunDoc, Scores, headline


def test_path_templates():
    assert paths.frame("cam3", 7) == "cam3/frames/000007.jpg"
    assert paths.mask("cam3", 123456) == "cam3/masks/123456.png"
    assert paths.calibration("cam3") == "cam3/calibration.json"
    assert paths.boxes("cam3") == "truth/boxes_cam3.parquet"
    assert paths.laser_chunk("laser1", 3) == "laser1/scans-0003.npz"
    assert paths.laser_meta("laser1") == "laser1/meta.json"
    assert paths.mot_tracks("cam3") == "cam3/tracks.txt"
    from pipeline.video.frames import frame_path

    assert frame_path(Path("ds/cam3"), 12) == Path("ds/cam3/frames/000012.jpg")


def test_schema_problems():
    fmt = schemas.TABLES["tracks_ground"]
    assert schemas.schema_problems(schemas.TRACKS_GROUND, fmt) == []
    assert schemas.schema_problems(schemas.TRACKS_GROUND_LASER, fmt) == []
    wrong = schemas.TRACKS_GROUND.remove(0).set(3, pa.field("x", pa.string()))
    assert schemas.schema_problems(wrong, fmt) == [
        ("frame", "missing column"),
        ("x", "type string, expected double"),
    ]
    bad_opt = schemas.TRACKS_GROUND.append(pa.field("observed", pa.int8()))
    assert schemas.schema_problems(bad_opt, fmt) == [("observed", "type int8, expected bool")]
    assert schemas.BOX_FIELDS[:3] == ("frame", "id", "type") and len(schemas.BOX_FIELDS) == 14


def test_laser_tracks_with_the_schema_keep_their_bytes():
    """The laser pipeline used to write tracks_ground.parquet without a schema: the
    declared one gives the same bytes."""
    cols = {
        "frame": pa.array([0, 1], pa.int64()),
        "t": pa.array([0.0, 0.1], pa.float64()),
        "id": pa.array([1, 1], pa.int64()),
        "type": pa.array(["human", "human"], pa.string()),
        "x": pa.array([1.0, 1.5], pa.float64()),
        "y": pa.array([2.0, 2.5], pa.float64()),
        "observed": pa.array([True, False], pa.bool_()),
    }
    a, b = stdio.BytesIO(), stdio.BytesIO()
    pq.write_table(pa.table(cols), a)
    pq.write_table(pa.table(cols, schema=schemas.TRACKS_GROUND_LASER), b)
    assert a.getvalue() == b.getvalue()


def test_read_json_problems(tmp_path):
    p = tmp_path / "x.json"
    with pytest.raises(VigilError, match="missing file"):
        io.read_json(p)
    p.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(VigilError, match="not UTF-8"):
        io.read_json(p)
    p.write_text('{"a": ')
    with pytest.raises(VigilError, match=r"invalid JSON .*line 1"):
        io.read_json(p)
    p.write_text("[1, 2]")
    with pytest.raises(VigilError, match="expected a JSON object"):
        io.read_json(p)
    p.write_text('{"a": 1}')
    assert io.read_json(p) == {"a": 1}


def test_read_table_truncated_and_wrong_type(tmp_path):
    p = tmp_path / "tracks_ground.parquet"
    t = pa.table({"frame": [0], "t": [0.0], "id": [1], "type": ["human"], "x": [1.0], "y": [2.0]})
    pq.write_table(t.cast(schemas.TRACKS_GROUND), p)
    assert io.read_table(p, "tracks_ground").num_rows == 1
    pq.write_table(t.set_column(4, "x", pa.array(["1.0"])), p)
    with pytest.raises(VigilError) as e:
        io.read_table(p, "tracks_ground")
    assert (e.value.field, e.value.problem) == ("x", "type string, expected double")
    pq.write_table(t.cast(schemas.TRACKS_GROUND), p)
    p.write_bytes(p.read_bytes()[:50])
    with pytest.raises(VigilError, match="corrupt parquet"):
        io.read_table(p, "tracks_ground")


def test_validate_partial_and_field_paths():
    doc = {"format_version": "vigil-dataset/1", "sensors": [{"name": "c", "type": "camera"}]}
    io.validate(doc, Manifest, "m.json", partial=True, needed=("name", "type"))
    with pytest.raises(VigilError) as e:
        io.validate(doc, Manifest, "m.json")
    assert e.value.file == "m.json" and "more problems" in e.value.problem
    doc["sensors"][0]["fps"] = float("nan")
    with pytest.raises(VigilError) as e:
        io.validate(doc, Manifest, "m.json", partial=True)
    assert e.value.field == "sensors[0].fps"  # no union tag ("camera") in the path
    doc["sensors"] = [{"type": "camera"}]
    with pytest.raises(VigilError) as e:
        io.validate(doc, Manifest, "m.json", partial=True, needed=("name",))
    assert e.value.field == "sensors[0].name"
    for bad in ("../x", "a/b", ".hidden"):
        doc["sensors"] = [{"name": bad, "type": "laser"}]
        with pytest.raises(VigilError, match="pattern"):
            io.validate(doc, Manifest, partial=True)
    doc["sensors"] = [{"name": "l", "type": "laser", "meta": "../../etc/passwd"}]
    with pytest.raises(VigilError, match="not a relative path"):
        io.validate(doc, Manifest, partial=True)


def test_write_run_refuses_a_bad_document(tmp_path):
    with pytest.raises(VigilError) as e:
        io.write_run(tmp_path, {"pipeline": "video", "dataset": "/d", "cameras": "cam"})
    assert e.value.field == "cameras" and not (tmp_path / paths.RUN).exists()
    doc = {"pipeline": "laser", "dataset": "/d", "lasers": [], "n_gaps": 0}
    assert io.write_run(tmp_path, doc) is doc
    assert (tmp_path / paths.RUN).read_text() == json.dumps(doc, indent=2)
    assert io.read_run(tmp_path) == doc
    RunDoc.model_validate(doc)


def test_scores_headline_in_both_layouts():
    camera = {"tracking": {"MOTA": 0.5, "IDF1": 0.7}, "MOTA": 0.5}
    laser_old = {"MOTA": 0.9, "IDF1": 0.8}
    assert headline(camera) == 0.5 and headline(camera, "IDF1") == 0.7
    assert headline(laser_old) == 0.9 and headline(laser_old, "MOTP") is None
    Scores.model_validate({**camera, "laser": {"anything": [1]}, "new_block": {}})
    Scores.model_validate({"tracking": {"MOTA": float("nan")}})  # undefined metric


@pytest.fixture(scope="module")
def small_dataset(tmp_path_factory):
    """A 6-s truth-only (no render) dataset of the tiny test scene (tests/conftest.py)."""
    import importlib.util

    from scenarios.spec import spec_from_dict
    from sim.generate import generate

    conf = Path(__file__).resolve().parents[1] / "conftest.py"
    spec_mod = importlib.util.spec_from_file_location("vigil_tests_conftest", conf)
    mod = importlib.util.module_from_spec(spec_mod)
    spec_mod.loader.exec_module(mod)
    spec = copy.deepcopy(mod.BASE)
    spec["duration"] = 6.0
    out, _ = generate(spec_from_dict(spec), tmp_path_factory.mktemp("ds") / "d", render=False)
    return out


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "d"
    shutil.copytree(src, dst)
    return dst


def test_check_dataset_intact_and_damaged(small_dataset, tmp_path):
    assert check_dataset(small_dataset) == []
    d = _copy(small_dataset, tmp_path)
    m = json.loads((d / paths.MANIFEST).read_text())
    m["sensors"][0]["fps"] = -25.0
    (d / paths.MANIFEST).write_text(json.dumps(m))
    problems = check_dataset(d)
    assert Problem(paths.MANIFEST, "sensors[0].fps", "Input should be greater than 0") in problems


def test_check_dataset_reports_files(small_dataset, tmp_path):
    d = _copy(small_dataset, tmp_path)
    (d / paths.OBJECTS).unlink()
    t = pq.read_table(d / paths.TRAJECTORIES)
    pq.write_table(t.drop_columns(["heading"]), d / paths.TRAJECTORIES)
    got = {(p.file, p.field, p.problem) for p in check_dataset(d)}
    assert (paths.OBJECTS, None, "missing") in got  # verify: listed but gone
    assert (paths.OBJECTS, None, "missing file") in got  # model check
    assert (paths.TRAJECTORIES, "heading", "missing column") in got
    assert (paths.TRAJECTORIES, None, "changed (sha256 mismatch)") in got


def test_check_run(small_dataset, tmp_path):
    run = tmp_path / "run"
    (run / "cam").mkdir(parents=True)
    doc = {
        "pipeline": "video",
        "dataset": str(small_dataset),
        "cameras": [{"name": "cam", "frames": 2, "processed": 2, "gaps": [], "n_gaps": 0}],
        "n_gaps": 0,
    }
    io.write_run(run, doc)
    io.write_run_json(run / paths.TIMING, {"total_s": 1.0, "frames": 2})
    io.write_run_json(run / paths.EVENTS, {"events": [], "luggage": [], "persons_involved": 0})
    t = pa.table(
        {"frame": [0, 1], "t": [0.0, 0.04], "id": [1, 1], "type": ["human"] * 2,
         "x": [0.0, 0.1], "y": [0.0, 0.0]},
        schema=schemas.TRACKS_GROUND,
    )  # fmt: skip
    pq.write_table(t, run / paths.TRACKS_GROUND)
    (run / paths.mot_tracks("cam")).write_text("1,1,10,20,30,60,1,-1,-1,-1\n")
    assert check_run(run) == []
    (run / paths.mot_tracks("cam")).write_text("0,1,10,20,30,60,1,-1,-1,-1\n")
    io.write_run_json(run / paths.EVENTS, {"events": [{"type": "alarm", "frame": 3}]})
    got = {(p.file, p.field) for p in check_run(run)}
    assert got == {("cam/tracks.txt", "line 1"), ("events.json", "events[0].luggage_id")}
