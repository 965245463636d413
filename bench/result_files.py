"""Readers and validators for result files made outside vigil (``vigil score DATASET …``).

A result directory (``result_files_in``) may hold any subset of::

    <camera>/tracks.txt   MOTChallenge results, no header, 1-based frames:
                          frame,id,bb_left,bb_top,bb_width,bb_height[,conf[,x,y,z]]
    ground.csv            header frame,id,x,y [,t] [,class]: ground-plane tracks, world metres,
                          frame = the dataset's 0-based frame index; class any truth
                          class (person, luggage, trolley, pushchair, bicycle; aliases
                          pedestrian, human, cyclist, bike, stroller, pram, cart)
    events.json           {"events": [{"type": "warning"|"alarm", "frame": int,
                          "luggage_id": int}], "luggage"?: [{"id": int, "xy": [x, y]}],
                          "persons_involved"?: int}   (frames 0-based, as truth/events.json);
                          scene types (loitering, theft, bag_swap, meeting, group_split):
                          {"type", "frame", "xy"?: [x, y]}, scored per type by frame and xy
    laser_tracks.csv      header t,id,x,y: laser tracks, world metres, t in seconds

MOT files: 6 to 10 comma-separated columns, the same number on every line (TrackEval itself
needs at least 7). ``conf`` defaults to 1. Column 8 is read as the class, as TrackEval reads
it: −1 or 1 = person (pedestrian), :data:`MOT_LUGGAGE_CLASS` = luggage; columns 9–10 are
ignored. Frames must lie in ``1 … n_frames`` of the camera, ids are integers, boxes finite
with positive width and height, ids ≥ 0, one row per (frame, id). A UTF-8 byte-order mark
is skipped.

Every reader raises :class:`~contracts.errors.VigilError` naming the file, the line or
field, and the problem (one line; the CLI exits with status 2 and writes nothing).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.metrics import BoxRows
from contracts.errors import VigilError
from contracts.event_rules import EVENT_FIELDS
from scenarios.movers import TRUTH_CLASSES

__all__ = [
    "MOT_LUGGAGE_CLASS",
    "MOT_PERSON_CLASS",
    "GroundTracks",
    "MotResults",
    "PointTracks",
    "read_events",
    "read_ground_csv",
    "read_laser_tracks",
    "read_mot_results",
]

MOT_PERSON_CLASS = 1
#: MOT17 class number of luggage, as ``vigil export --format mot`` writes it (12, a
#: distractor class for TrackEval's pedestrian evaluation)
MOT_LUGGAGE_CLASS = 12

_MAX_ID = 2**62


@dataclass(frozen=True)
class MotResults:
    """A MOT results file: all rows as :class:`~bench.metrics.BoxRows` (0-based frames) and
    the class of every row (``cls`` (N,): 1 person, :data:`MOT_LUGGAGE_CLASS` luggage)."""

    rows: BoxRows
    cls: np.ndarray
    conf: np.ndarray

    def of_class(self, cls: int) -> BoxRows:
        """The rows of one class."""
        return self.rows.select(self.cls == cls)


def _number(text: str, path: Path, where: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise VigilError(
            f"{what} {text.strip()!r} is not a number", file=path, field=where
        ) from None
    if not math.isfinite(v):
        raise VigilError(f"{what} is {text.strip()} (must be finite)", file=path, field=where)
    return v


def _integer(text: str, path: Path, where: str, what: str) -> int:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v) or v != int(v) or abs(v) > _MAX_ID:
        raise VigilError(f"{what} {text.strip()!r} is not an integer", file=path, field=where)
    return int(v)


def _mot_line(fields: list[str], path: Path, where: str, n_frames: int | None) -> tuple:
    frame = _integer(fields[0], path, where, "frame")
    if frame < 1 or (n_frames is not None and frame > n_frames):
        span = f"1…{n_frames}" if n_frames is not None else "≥ 1"
        raise VigilError(
            f"frame {frame} outside the dataset ({span}, 1-based)", file=path, field=where
        )
    tid = _integer(fields[1], path, where, "id")
    if tid < 0:
        raise VigilError(f"id {tid} must be ≥ 0", file=path, field=where)
    box = [
        _number(v, path, where, n)
        for v, n in zip(fields[2:6], ("bb_left", "bb_top", "bb_width", "bb_height"), strict=True)
    ]
    if box[2] <= 0 or box[3] <= 0:
        raise VigilError(
            f"box {box[2]:g}×{box[3]:g} px: width and height must be > 0", file=path, field=where
        )
    conf = _number(fields[6], path, where, "conf") if len(fields) > 6 else 1.0
    cls = _integer(fields[7], path, where, "class") if len(fields) > 7 else -1
    if cls not in (-1, MOT_PERSON_CLASS, MOT_LUGGAGE_CLASS):
        raise VigilError(
            f"class {cls} (column 8) must be -1 or 1 (person) or {MOT_LUGGAGE_CLASS} (luggage)",
            file=path,
            field=where,
        )
    for k in range(8, len(fields)):
        _number(fields[k], path, where, f"column {k + 1}")
    return frame - 1, tid, box, conf, MOT_PERSON_CLASS if cls == -1 else cls


def read_mot_results(path: str | Path, n_frames: int | None = None) -> MotResults:
    """Read and validate a MOTChallenge results file (module docstring); frames become
    0-based. ``n_frames``: the camera's frame count (frames must be ≤ it)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise VigilError(f"cannot read: {exc.__class__.__name__}", file=p) from None
    out: list[tuple] = []
    width = None
    seen: set[tuple[int, int]] = set()
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = [f.strip() for f in line.split(",")]
        where = f"line {lineno}"
        if not 6 <= len(fields) <= 10:
            raise VigilError(
                f"{len(fields)} columns (expected 6 to 10: frame,id,bb_left,"
                "bb_top,bb_width,bb_height[,conf,x,y,z])",
                file=p,
                field=where,
            )
        if width is None:
            width = len(fields)
        elif len(fields) != width:
            raise VigilError(
                f"{len(fields)} columns, but the first line has {width}", file=p, field=where
            )
        row = _mot_line(fields, p, where, n_frames)
        if (row[0], row[1]) in seen:
            raise VigilError(f"id {row[1]} twice in frame {row[0] + 1}", file=p, field=where)
        seen.add((row[0], row[1]))
        out.append(row)
    frame = np.array([r[0] for r in out], dtype=np.int64)
    ids = np.array([r[1] for r in out], dtype=np.int64)
    box = np.array([r[2] for r in out], dtype=float).reshape(-1, 4)
    conf = np.array([r[3] for r in out], dtype=float)
    cls = np.array([r[4] for r in out], dtype=np.int64)
    return MotResults(BoxRows(frame, ids, box), cls, conf)


@dataclass(frozen=True)
class PointTracks:
    """Tracks in world metres, one row per object per time step (arrays (N,)).

    ``key`` is the frame (ground.csv) or the time in seconds (laser_tracks.csv); ``cls``
    is a truth class (:data:`scenarios.movers.TRUTH_CLASSES`: person, luggage, trolley,
    pushchair, bicycle) or "" when the file has no class column."""

    key: np.ndarray
    id: np.ndarray
    x: np.ndarray
    y: np.ndarray
    cls: np.ndarray


GroundTracks = PointTracks


def _read_csv(path: Path, required: tuple[str, ...], optional: tuple[str, ...]) -> tuple:
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise VigilError(f"cannot read: {exc.__class__.__name__}", file=path) from None
    lines = text.splitlines()
    if not lines:
        raise VigilError(f"empty file (expected a header {','.join(required)})", file=path)
    header = [h.strip() for h in next(csv.reader([lines[0]]))]
    missing = [c for c in required if c not in header]
    unknown = [c for c in header if c not in required + optional]
    if missing or unknown or len(set(header)) != len(header):
        want = ",".join(required) + "".join(f"[,{c}]" for c in optional)
        bad = (
            f"missing {missing}" if missing else f"unknown or repeated columns {unknown or header}"
        )
        raise VigilError(
            f"header {lines[0].strip()!r}: {bad} (expected {want})", file=path, field="line 1"
        )
    rows = []
    for lineno, fields in enumerate(csv.reader(lines[1:]), start=2):
        if not fields or all(not f.strip() for f in fields):
            continue
        if len(fields) != len(header):
            raise VigilError(
                f"{len(fields)} columns, the header has {len(header)}",
                file=path,
                field=f"line {lineno}",
            )
        rows.append((lineno, dict(zip(header, (f.strip() for f in fields), strict=True))))
    return header, rows


#: ground.csv class names → truth class (every class of
#: :data:`scenarios.movers.TRUTH_CLASSES`, plus common aliases)
_CLASSES = {
    **{c: c for c in TRUTH_CLASSES},
    "pedestrian": "person",
    "human": "person",
    "cyclist": "bicycle",
    "bike": "bicycle",
    "stroller": "pushchair",
    "pram": "pushchair",
    "cart": "trolley",
}


def _class_of(text: str, path: Path, where: str) -> str:
    c = _CLASSES.get(text.lower())
    if c is None:
        raise VigilError(
            f"class {text!r} must be one of {', '.join(TRUTH_CLASSES)}", file=path, field=where
        )
    return c


def read_ground_csv(path: str | Path, n_frames: int | None = None) -> PointTracks:
    """Read and validate ``ground.csv`` (header ``frame,id,x,y`` [+ ``t``, ``class``]; frame
    0-based, ``0 ≤ frame < n_frames``; x, y metres)."""
    p = Path(path)
    _, rows = _read_csv(p, ("frame", "id", "x", "y"), ("t", "class"))
    key, ids, xs, ys, cls = [], [], [], [], []
    seen: set[tuple[int, int]] = set()
    for lineno, r in rows:
        where = f"line {lineno}"
        f = _integer(r["frame"], p, where, "frame")
        if f < 0 or (n_frames is not None and f >= n_frames):
            span = f"0…{n_frames - 1}" if n_frames is not None else "≥ 0"
            raise VigilError(
                f"frame {f} outside the dataset ({span}, 0-based)", file=p, field=where
            )
        i = _integer(r["id"], p, where, "id")
        if (f, i) in seen:
            raise VigilError(f"id {i} twice in frame {f}", file=p, field=where)
        seen.add((f, i))
        if "t" in r:
            _number(r["t"], p, where, "t")
        key.append(f)
        ids.append(i)
        xs.append(_number(r["x"], p, where, "x"))
        ys.append(_number(r["y"], p, where, "y"))
        cls.append(_class_of(r["class"], p, where) if "class" in r else "")
    return PointTracks(
        np.asarray(key, np.int64),
        np.asarray(ids, np.int64),
        np.asarray(xs, float),
        np.asarray(ys, float),
        np.asarray(cls, str),
    )


def read_laser_tracks(path: str | Path, t_span: tuple[float, float] | None = None) -> PointTracks:
    """Read and validate ``laser_tracks.csv`` (header ``t,id,x,y``; t seconds within
    ``t_span`` = the dataset's first and last scan ± half a scan period)."""
    p = Path(path)
    _, rows = _read_csv(p, ("t", "id", "x", "y"), ())
    key, ids, xs, ys = [], [], [], []
    for lineno, r in rows:
        where = f"line {lineno}"
        t = _number(r["t"], p, where, "t")
        if t_span is not None and not t_span[0] <= t <= t_span[1]:
            raise VigilError(
                f"t = {t:g} s outside the dataset's scans ({t_span[0]:g}…{t_span[1]:g} s)",
                file=p,
                field=where,
            )
        key.append(t)
        ids.append(_integer(r["id"], p, where, "id"))
        xs.append(_number(r["x"], p, where, "x"))
        ys.append(_number(r["y"], p, where, "y"))
    return PointTracks(
        np.asarray(key, float),
        np.asarray(ids, np.int64),
        np.asarray(xs, float),
        np.asarray(ys, float),
        np.full(len(key), "person"),
    )


def _event_int(v: Any, path: Path, field: str, lo: int = 0, hi: int | None = None) -> int:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v != int(v):
        raise VigilError(f"{v!r} is not an integer", file=path, field=field)
    if v < lo or (hi is not None and v >= hi):
        span = f"{lo}…{hi - 1}" if hi is not None else f"≥ {lo}"
        raise VigilError(f"{int(v)} outside the dataset ({span})", file=path, field=field)
    return int(v)


def _check_luggage(doc: dict[str, Any], p: Path) -> None:
    luggage = doc.get("luggage", [])
    if not isinstance(luggage, list):
        raise VigilError("must be a list", file=p, field="luggage")
    for k, item in enumerate(luggage):
        f = f"luggage[{k}]"
        if not isinstance(item, dict) or "id" not in item:
            raise VigilError("must be an object with id and xy", file=p, field=f)
        _event_int(item["id"], p, f"{f}.id", lo=-_MAX_ID)
        xy = item.get("xy")
        if xy is not None and (
            not isinstance(xy, list)
            or len(xy) != 2
            or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in xy
            )
        ):
            raise VigilError("must be [x, y], two finite numbers (m)", file=p, field=f"{f}.xy")


def read_events(path: str | Path, n_frames: int | None = None) -> dict[str, Any]:
    """Read and validate an events report (module docstring; every event names its ``luggage_id``);
    returns the document with integer frames and ids."""
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8-sig"))
    except (OSError, UnicodeDecodeError) as exc:
        raise VigilError(f"cannot read: {exc.__class__.__name__}", file=p) from None
    except json.JSONDecodeError as exc:
        raise VigilError(f"not JSON: {exc.msg}", file=p, field=f"line {exc.lineno}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("events"), list):
        raise VigilError("expected an object with an 'events' list", file=p, field="events")
    events = []
    for k, e in enumerate(doc["events"]):
        f = f"events[{k}]"
        if not isinstance(e, dict):
            raise VigilError("must be an object {type, frame, luggage_id}", file=p, field=f)
        if e.get("type") not in EVENT_FIELDS:
            raise VigilError(
                f"type {e.get('type')!r} must be one of {', '.join(EVENT_FIELDS)}",
                file=p,
                field=f"{f}.type",
            )
        if "frame" not in e:
            raise VigilError("missing", file=p, field=f"{f}.frame")
        ev = dict(e, frame=_event_int(e["frame"], p, f"{f}.frame", 0, n_frames))
        if e["type"] not in ("warning", "alarm"):  # scene types: matched by frame (and xy)
            xy = e.get("xy")
            if xy is not None and (
                not isinstance(xy, list)
                or len(xy) != 2
                or not all(isinstance(v, int | float) and math.isfinite(v) for v in xy)
            ):
                raise VigilError("must be [x, y] (finite numbers, m)", file=p, field=f"{f}.xy")
            events.append(ev)
            continue
        if "luggage_id" not in e:
            raise VigilError(
                "missing: the bag the event is about (an id of this file's 'luggage' list, "
                "matched to the truth by location, or the dataset's bag id)",
                file=p,
                field=f"{f}.luggage_id",
            )
        ev["luggage_id"] = _event_int(e["luggage_id"], p, f"{f}.luggage_id", lo=-_MAX_ID)
        events.append(ev)
    _check_luggage(doc, p)
    if "persons_involved" in doc:
        _event_int(doc["persons_involved"], p, "persons_involved")
    return dict(doc, events=events)
