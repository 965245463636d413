"""The pyarrow schemas of every parquet file of a dataset or a run directory.

The schemas carry no field metadata (adding some would change the files' bytes); the
meaning and unit of each column is in :data:`TABLES` (``docs/formats.md`` is written from
it). Readers check a table against its :class:`TableFormat` with :func:`check_table`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pyarrow as pa

TRAJECTORIES = pa.schema(
    [
        ("t", pa.float64()),
        ("frame", pa.int32()),
        ("id", pa.int32()),
        ("type", pa.string()),
        ("x", pa.float64()),
        ("y", pa.float64()),
        ("z", pa.float64()),
        ("heading", pa.float64()),
        ("speed", pa.float64()),
        ("posture", pa.string()),
        ("activity", pa.string()),
        ("carried_by", pa.int32()),
        ("owner", pa.int32()),
    ]
)

BOXES = pa.schema(
    [
        ("frame", pa.int32()),
        ("id", pa.int32()),
        ("type", pa.string()),
        ("full_x0", pa.float32()),
        ("full_y0", pa.float32()),
        ("full_x1", pa.float32()),
        ("full_y1", pa.float32()),
        ("vis_x0", pa.int32()),
        ("vis_y0", pa.int32()),
        ("vis_x1", pa.int32()),
        ("vis_y1", pa.int32()),
        ("visible_px", pa.int32()),
        ("silhouette_px", pa.int32()),
        ("visible_fraction", pa.float32()),
    ]
)
BOX_FIELDS: tuple[str, ...] = tuple(BOXES.names)

TRACKS_GROUND = pa.schema(
    [
        ("frame", pa.int64()),
        ("t", pa.float64()),
        ("id", pa.int64()),
        ("type", pa.string()),
        ("x", pa.float64()),
        ("y", pa.float64()),
    ]
)
POSTERIORS = pa.schema(
    [
        ("model", pa.string()),
        ("luggage_id", pa.int64()),
        ("human_id", pa.int64()),
        ("frame", pa.int64()),
        ("posterior", pa.float64()),
    ]
)
#: the optional column of ``tracks_ground.parquet`` that the laser pipeline writes
OBSERVED = pa.field("observed", pa.bool_())
#: the laser pipeline's tracker id of a row (``id`` is then the re-identified person)
TRACK = pa.field("track", pa.int64())
#: ``tracks_ground.parquet`` with the laser pipeline's ``observed`` column
TRACKS_GROUND_LASER = TRACKS_GROUND.append(OBSERVED)
#: ``tracks_ground.parquet`` as the laser pipeline writes it (``observed`` and ``track``)
TRACKS_GROUND_LASER_PERSONS = TRACKS_GROUND_LASER.append(TRACK)


@dataclass(frozen=True)
class TableFormat:
    """One parquet file format: its path template, schema, optional columns and docs.

    Args:
        name: short name (``trajectories``, ``boxes``, ``tracks_ground``).
        template: path template relative to the dataset or run directory.
        schema: required columns and types.
        optional: columns a file may hold in addition (with their types).
        columns: column → meaning and unit.
        summary: one paragraph on what one row is.
    """

    name: str
    template: str
    schema: pa.Schema
    optional: tuple[pa.Field, ...] = ()
    columns: dict[str, str] = field(default_factory=dict)
    summary: str = ""


TABLES: dict[str, TableFormat] = {
    "trajectories": TableFormat(
        "trajectories",
        "truth/trajectories.parquet",
        TRAJECTORIES,
        summary="One row per object (person or free-standing/carried luggage) per simulation "
        "tick, from the simulator's state; zstd-compressed, streamed in row groups.",
        columns={
            "t": "time, s from scenario start",
            "frame": "camera frame at the first camera's fps (round(t·fps)), else the tick",
            "id": "object id, as in truth/objects.json",
            "type": "truth class: `person`, `luggage`, or a mover's: `bicycle` (a cyclist, "
            "rider and bicycle one object), `trolley`, `pushchair` (pushed, ahead of the "
            "pusher); old datasets hold only `person` and `luggage`",
            "x": "world x, m",
            "y": "world y, m",
            "z": "world z, m (0 for persons: ground contact)",
            "heading": "yaw, rad, world frame",
            "speed": "ground speed, m/s (0 for luggage)",
            "posture": "person: walk/stand/sit/…; luggage: `carried` or `on_floor`",
            "activity": "activity label of the person's current step ('' for luggage)",
            "carried_by": "luggage: id of the carrier, null when on the floor; null for persons",
            "owner": "luggage: id of the first carrier; null for persons",
        },
    ),
    "boxes": TableFormat(
        "boxes",
        "truth/boxes_<cam>.parquet",
        BOXES,
        summary="Per rendered frame of camera <cam> and object in view: full-extent and visible "
        "boxes. Pixel coordinates, origin at the top-left corner, x right, y down.",
        columns={
            "frame": "0-based frame index",
            "id": "object id (carried luggage is part of its carrier)",
            "type": "truth class, as in truth/trajectories.parquet",
            "full_x0": "full-extent box (projection of the whole body, clipped), left, px",
            "full_y0": "full-extent box top, px",
            "full_x1": "full-extent box right, px",
            "full_y1": "full-extent box bottom, px",
            "vis_x0": "visible box (bounding box of the visible pixels) left, px",
            "vis_y0": "visible box top, px",
            "vis_x1": "visible box right, px",
            "vis_y1": "visible box bottom, px",
            "visible_px": "pixels of the object in the instance mask",
            "silhouette_px": "pixels of the unoccluded projection",
            "visible_fraction": "visible_px / silhouette_px, 0…1",
        },
    ),
    "tracks_ground": TableFormat(
        "tracks_ground",
        "tracks_ground.parquet",
        TRACKS_GROUND,
        optional=(OBSERVED, TRACK),
        summary="Ground-plane tracks of a run (video pipeline: the ground camera's tracks "
        "mapped to the floor; laser pipeline: one row per live track per step).",
        columns={
            "frame": "video: 0-based frame; laser: 0-based step",
            "t": "time, s",
            "id": "track id (laser: the person, re-identified across gaps and visits)",
            "type": "`human` or `luggage`",
            "x": "world x, m",
            "y": "world y, m",
            "observed": "(laser only, optional) the track had a measurement at this step",
            "track": "(laser only, optional) the tracker's own id (one per uninterrupted "
            "track; several tracks of one person share its `id`)",
        },
    ),
    "posteriors": TableFormat(
        "posteriors",
        "posteriors.parquet",
        POSTERIORS,
        summary="Posteriors of a video run's event layer (contextual rule on), long form, one "
        "row per (model, luggage_id, human_id, frame). Drop-off rows only for pairs whose "
        "posterior ever exceeds 0.5; warning/alarm rows only where the model was evaluated.",
        columns={
            "model": "`drop_off`, `warning` or `alarm`",
            "luggage_id": "pipeline luggage track id",
            "human_id": "pipeline person track id",
            "frame": "0-based frame",
            "posterior": "P(H | E), 0…1",
        },
    ),
}


def schema_problems(schema: pa.Schema, fmt: TableFormat) -> list[tuple[str, str]]:
    """Compare a file's schema with ``fmt``; returns ``(field, problem)`` pairs.

    Missing required columns and columns of another type are problems; an optional
    column must have its declared type; other extra columns are allowed.
    """
    problems = []
    have = {f.name: f.type for f in schema}
    optional = {f.name: f.type for f in fmt.optional}
    for f in fmt.schema:
        if f.name not in have:
            problems.append((f.name, "missing column"))
        elif have[f.name] != f.type:
            problems.append((f.name, f"type {have[f.name]}, expected {f.type}"))
    for name, typ in optional.items():
        if name in have and have[name] != typ:
            problems.append((name, f"type {have[name]}, expected {typ}"))
    return problems
