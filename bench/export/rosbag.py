"""``vigil export DATASET --format rosbag2``: one ROS 2 bag per dataset (``rosbags``, no ROS).

Layout (``BAG`` = ``<scenario>-seed<seed>``)::

    OUT/BAG/metadata.yaml, OUT/BAG/BAG.db3     rosbag2, storage sqlite3, metadata version 8
    OUT/export.json

Topics (message time = header stamp = the dataset's ``t``, s since the session start):

=====================  ===================================  ==================================
topic                  type                                 content
=====================  ===================================  ==================================
``/<laser>/scan``      ``sensor_msgs/msg/LaserScan``        every scan of that laser;
                                                            ``frame_id`` = laser name; ranges
                                                            the dataset's float32 readings bit
                                                            for bit (REP 117: +inf no return,
                                                            −inf closer than range_min, NaN
                                                            dropout); intensities empty
``/tf_static``         ``tf2_msgs/msg/TFMessage``           one message at the first scan:
                                                            ``map`` → every laser (x, y,
                                                            height, yaw); QoS transient local
``/truth/people``      ``visualization_msgs/msg/            at every scan time: DELETEALL,
                       MarkerArray``                        then one CYLINDER per person (ns
                                                            ``person``, id = vigil id, centre
                                                            at half its height, facing its
                                                            heading) and one CUBE per bag on
                                                            the floor (ns ``luggage``); frame
                                                            ``map``
=====================  ===================================  ==================================

``map`` is vigil's world frame (metres, z up). Why sqlite3 and version 8: sqlite3 is the
storage ROS 2 Humble records and opens by default and Jazzy still ships and opens it
(Jazzy records MCAP by default); ``rosbags`` writes metadata versions 8 and 9 only, and
8 is Jazzy's. Message definitions are Humble's (identical to Jazzy's for these types).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from bench.export._common import lasers_of, read_objects, sequence_name
from contracts import paths, progress
from contracts.io import read_json, read_npz, read_trajectories

__all__ = ["FIXED_FRAME", "TRUTH_TOPIC", "export_rosbag", "scan_topic"]

FIXED_FRAME = "map"
TRUTH_TOPIC = "/truth/people"


def scan_topic(laser: str) -> str:
    """The LaserScan topic of laser ``laser``."""
    return f"/{laser}/scan"


def _stamp(ts: Any, ns: int) -> Any:
    return ts.types["builtin_interfaces/msg/Time"](
        sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
    )


def _header(ts: Any, ns: int, frame: str) -> Any:
    return ts.types["std_msgs/msg/Header"](stamp=_stamp(ts, ns), frame_id=frame)


def _yaw_quat(ts: Any, yaw: float) -> Any:
    return ts.types["geometry_msgs/msg/Quaternion"](
        x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
    )


def _qos(transient_local: bool) -> list[Any]:
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    zero = QosTime(0, 0)
    dur = QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE
    depth = 1 if transient_local else 10
    return [Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, dur, zero, zero,
                QosLiveliness.AUTOMATIC, zero, False)]  # fmt: skip


def _laser_meta(dataset: Path, entry: dict[str, Any]) -> dict[str, Any]:
    return read_json(dataset / entry.get("meta", paths.laser_meta(entry["name"])), dataset)


def _tf_static(ts: Any, metas: list[dict[str, Any]], ns: int) -> Any:
    T = ts.types
    tfs = []
    for m in metas:
        p = m["pose"]
        tr = T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=float(p["x"]), y=float(p["y"]),
                                                       z=float(p["z"])),
            rotation=_yaw_quat(ts, float(p["yaw"])),
        )  # fmt: skip
        head = _header(ts, ns, FIXED_FRAME)
        tfs.append(
            T["geometry_msgs/msg/TransformStamped"](
                header=head, child_frame_id=m["name"], transform=tr
            )
        )
    return T["tf2_msgs/msg/TFMessage"](transforms=tfs)


def _write_scans(writer: Any, ts: Any, dataset: Path, meta: dict[str, Any]) -> list[int]:
    """Write every scan of one laser; return their stamps (ns)."""
    T = ts.types
    conn = writer.add_connection(scan_topic(meta["name"]), "sensor_msgs/msg/LaserScan",
                                 typestore=ts, offered_qos_profiles=_qos(False))  # fmt: skip
    empty = np.zeros(0, np.float32)
    stamps: list[int] = []
    bar = progress.task(f"scans {meta['name']}", meta.get("scans"), "scan")
    for chunk in meta.get("chunks", []):
        z = read_npz(dataset / meta["name"] / chunk["file"], ("t", "ranges"), dataset)
        for t, ranges in zip(z["t"].tolist(), z["ranges"], strict=True):
            ns = round(t * 1e9)
            msg = T["sensor_msgs/msg/LaserScan"](
                header=_header(ts, ns, meta["name"]),
                angle_min=float(meta["angle_min"]), angle_max=float(meta["angle_max"]),
                angle_increment=float(meta["angle_increment"]),
                time_increment=float(meta["time_increment"]), scan_time=float(meta["scan_time"]),
                range_min=float(meta["range_min"]), range_max=float(meta["range_max"]),
                ranges=np.ascontiguousarray(ranges, dtype=np.float32), intensities=empty,
            )  # fmt: skip
            writer.write(conn, ns, ts.serialize_cdr(msg, msg.__msgtype__))
            stamps.append(ns)
            bar.advance(1)
    bar.close()
    return stamps


def _marker(ts: Any, ns: int, kind: str, oid: int, row: tuple, obj: dict[str, Any]) -> Any:
    """One truth marker: a person's cylinder (0.45 m wide, its height) or a bag's box."""
    T = ts.types
    x, y, heading = row
    if kind == "person":
        h = float(obj.get("appearance", {}).get("height", 1.75))
        scale, mtype, color = (0.45, 0.45, h), 3, (0.1, 0.6, 1.0)
    else:
        scale = tuple(float(s) for s in obj.get("size_m", (0.4, 0.3, 0.5)))
        mtype, color = 1, (1.0, 0.5, 0.0)
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=x, y=y, z=scale[2] / 2),
        orientation=_yaw_quat(ts, heading),
    )
    return T["visualization_msgs/msg/Marker"](
        header=_header(ts, ns, FIXED_FRAME), ns=kind, id=oid, type=mtype, action=0, pose=pose,
        scale=T["geometry_msgs/msg/Vector3"](x=scale[0], y=scale[1], z=scale[2]),
        color=T["std_msgs/msg/ColorRGBA"](r=color[0], g=color[1], b=color[2], a=0.8),
        lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
        points=[], colors=[], texture_resource="",
        texture=T["sensor_msgs/msg/CompressedImage"](header=_header(ts, 0, ""), format="",
                                                     data=np.zeros(0, np.uint8)),
        uv_coordinates=[], text="", mesh_resource="",
        mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
        mesh_use_embedded_materials=False,
    )  # fmt: skip


def _truth_rows(dataset: Path, stamps: np.ndarray) -> dict[str, np.ndarray]:
    """Trajectory rows (persons, free luggage) at the scan stamps (ns), sorted by (t, id)."""
    t = read_trajectories(dataset, ["t", "id", "type", "x", "y", "heading", "carried_by"])
    col = {n: t.column(n).to_numpy(zero_copy_only=False) for n in ("t", "id", "x", "y", "heading")}
    kind = t.column("type").to_numpy(zero_copy_only=False).astype(str)
    free = t.column("carried_by").is_null().to_numpy(zero_copy_only=False)
    ns = np.round(col["t"] * 1e9).astype(np.int64)
    keep = ((kind == "person") | ((kind == "luggage") & free)) & np.isin(ns, stamps)
    order = np.flatnonzero(keep)
    order = order[np.lexsort((col["id"][order], ns[order]))]
    return {"ns": ns[order], "kind": kind[order], **{k: v[order] for k, v in col.items()}}


def _write_truth(writer: Any, ts: Any, dataset: Path, stamps: list[int]) -> int:
    """Write one MarkerArray per scan stamp; return the number of object markers."""
    T = ts.types
    conn = writer.add_connection(TRUTH_TOPIC, "visualization_msgs/msg/MarkerArray",
                                 typestore=ts, offered_qos_profiles=_qos(False))  # fmt: skip
    uniq = np.unique(np.asarray(stamps, dtype=np.int64))
    rows, objects = _truth_rows(dataset, uniq), read_objects(dataset)
    cuts = [*np.searchsorted(rows["ns"], uniq, side="left").tolist(), len(rows["ns"])]
    n = 0
    for k, ns in enumerate(uniq.tolist()):
        clear = _marker(ts, ns, "person", 0, (0.0, 0.0, 0.0), {})
        clear.action, clear.ns = 3, ""  # DELETEALL: drop everyone of the previous scan
        markers = [clear]
        for i in range(cuts[k], cuts[k + 1]):
            row = (float(rows["x"][i]), float(rows["y"][i]), float(rows["heading"][i]))
            oid = int(rows["id"][i])
            markers.append(_marker(ts, ns, str(rows["kind"][i]), oid, row, objects.get(oid, {})))
        n += len(markers) - 1
        msg = T["visualization_msgs/msg/MarkerArray"](markers=markers)
        writer.write(conn, ns, ts.serialize_cdr(msg, msg.__msgtype__))
    return n


def export_rosbag(dataset: Path, manifest: dict[str, Any], tmp: Path) -> dict[str, Any]:
    """Write the bag into ``tmp`` (the staging directory); return the ``export.json`` body
    (bag directory, storage, topics with message counts)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    metas = [_laser_meta(dataset, e) for e in lasers_of(manifest)]
    name = sequence_name(manifest)
    writer = Writer(tmp / name, version=8, storage_plugin=StoragePlugin.SQLITE3)
    writer.set_custom_data("vigil.scenario", str(manifest.get("scenario")))
    writer.set_custom_data("vigil.seed", str(manifest.get("seed")))
    writer.open()
    try:
        stamps: list[int] = []
        topics: dict[str, Any] = {}
        for m in metas:
            s = _write_scans(writer, ts, dataset, m)
            topics[scan_topic(m["name"])] = {"type": "sensor_msgs/msg/LaserScan",
                                             "messages": len(s), "frame_id": m["name"]}  # fmt: skip
            stamps += s
        t0 = min(stamps) if stamps else 0
        conn = writer.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=ts,
                                     offered_qos_profiles=_qos(True))  # fmt: skip
        tf = _tf_static(ts, metas, t0)
        writer.write(conn, t0, ts.serialize_cdr(tf, tf.__msgtype__))
        topics["/tf_static"] = {"type": "tf2_msgs/msg/TFMessage", "messages": 1}
        n_markers = _write_truth(writer, ts, dataset, stamps)
        topics[TRUTH_TOPIC] = {
            "type": "visualization_msgs/msg/MarkerArray",
            "messages": len(set(stamps)),
            "object_markers": n_markers,
        }
    except BaseException:
        writer.abort()  # no index, no metadata: the staging directory goes anyway
        raise
    writer.close()
    return {"bag": name, "storage": "sqlite3", "metadata_version": 8,
            "fixed_frame": FIXED_FRAME, "topics": topics}  # fmt: skip
