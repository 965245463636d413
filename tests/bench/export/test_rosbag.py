"""rosbag2 export: the rosbags reader opens it; ranges bit for bit; tf_static; truth markers."""

from __future__ import annotations

import json
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from bench.export import export_dataset
from bench.export.rosbag import TRUTH_TOPIC, scan_topic
from sim.laser import read_scans


@pytest.fixture(scope="module")
def bag(laser_clip, tmp_path_factory):
    out = tmp_path_factory.mktemp("bag") / "bag"
    doc = export_dataset(laser_clip, "rosbag2", out)
    return out / doc["bag"], doc


def _read(path):
    from rosbags.highlevel import AnyReader

    msgs: dict[str, list] = {}
    with AnyReader([path]) as r:
        for c, t, raw in r.messages():
            msgs.setdefault(c.topic, []).append((t, r.deserialize(raw, c.msgtype)))
        types = {c.topic: c.msgtype for c in r.connections}
    return msgs, types


def test_round_trip_every_range_bit_for_bit(laser_clip, bag):
    path, doc = bag
    msgs, types = _read(path)
    for name in ("waist", "legs"):
        sc = read_scans(laser_clip, name)
        got = msgs[scan_topic(name)]
        assert types[scan_topic(name)] == "sensor_msgs/msg/LaserScan"
        assert len(got) == len(sc["t"]) == doc["topics"][scan_topic(name)]["messages"]
        ranges = np.stack([m.ranges for _, m in got])
        assert ranges.dtype == np.float32
        np.testing.assert_array_equal(ranges.view(np.uint32), sc["ranges"].view(np.uint32))
        if name == "waist":  # REP 117 values survive: +inf, -inf, NaN
            assert np.isposinf(ranges).any() and np.isneginf(ranges).any()
            assert np.isnan(ranges).any()
        stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in got])
        np.testing.assert_array_equal(stamps, np.round(sc["t"] * 1e9).astype(np.int64))
        np.testing.assert_array_equal([t for t, _ in got], stamps)
        meta = json.loads((laser_clip / name / "meta.json").read_text())
        m = got[0][1]
        assert m.header.frame_id == name and m.range_max == pytest.approx(meta["range_max"])
        assert m.angle_min == pytest.approx(meta["angle_min"], abs=1e-7)
        assert m.angle_increment == pytest.approx(meta["angle_increment"], abs=1e-9)
        assert m.scan_time == pytest.approx(0.1) and m.time_increment == 0.0


def test_tf_static_holds_every_laser_pose(laser_clip, bag):
    msgs, types = _read(bag[0])
    assert types["/tf_static"] == "tf2_msgs/msg/TFMessage"
    ((_, tf),) = msgs["/tf_static"]
    by_child = {t.child_frame_id: t for t in tf.transforms}
    assert set(by_child) == {"waist", "legs"}
    for name, t in by_child.items():
        pose = json.loads((laser_clip / name / "meta.json").read_text())["pose"]
        assert t.header.frame_id == "map"
        tr, q = t.transform.translation, t.transform.rotation
        assert (tr.x, tr.y, tr.z) == (pose["x"], pose["y"], pose["z"])
        assert 2 * math.atan2(q.z, q.w) == pytest.approx(pose["yaw"], abs=1e-12)
    meta = yaml.safe_load((bag[0] / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "sqlite3" and meta["version"] == 8
    qos = next(
        t["topic_metadata"]["offered_qos_profiles"]
        for t in meta["topics_with_message_count"]
        if t["topic_metadata"]["name"] == "/tf_static"
    )
    assert yaml.safe_load(qos)[0]["durability"] == 1  # transient local (latched)


def test_truth_markers_are_the_trajectories_at_scan_times(laser_clip, bag):
    msgs, _ = _read(bag[0])
    truth = msgs[TRUTH_TOPIC]
    tr = pq.read_table(laser_clip / "truth" / "trajectories.parquet").to_pandas()
    tr["ns"] = np.round(tr.t * 1e9).astype(np.int64)
    scans = np.round(read_scans(laser_clip, "waist")["t"] * 1e9).astype(np.int64)
    assert [t for t, _ in truth] == sorted(set(scans.tolist()))
    n_people = 0
    for t, arr in truth:
        assert arr.markers[0].action == 3  # DELETEALL first
        people = {m.id: m for m in arr.markers[1:] if m.ns == "person"}
        rows = tr[(tr.ns == t) & (tr.type == "person")]
        assert set(people) == set(rows.id)
        for r in rows.itertuples():
            p = people[r.id].pose.position
            assert (p.x, p.y) == (r.x, r.y) and people[r.id].header.frame_id == "map"
        n_people += len(people)
    assert n_people > 0
