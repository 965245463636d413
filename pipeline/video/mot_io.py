"""MOTChallenge 2-D track files.

One comma-separated line per object per frame, no header::

    frame, id, bb_left, bb_top, bb_width, bb_height, conf, -1, -1, -1

``frame`` is 1-based in the file. In memory, :class:`MotRow.frame` uses the
pipeline's 0-based frame index; ``frame_offset`` (default 1) converts
between the two. Boxes are px.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import NamedTuple

from pipeline.video.boxes import Box

__all__ = ["MotRow", "read_mot", "rows_from_frames", "write_mot"]


class MotRow(NamedTuple):
    """One track box: frame (0-based in memory), id, box (x, y, w, h) px, confidence."""

    frame: int
    track_id: int
    box: Box
    conf: float = 1.0


def rows_from_frames(frames: Mapping[int, Sequence[object]]) -> list[MotRow]:
    """Rows from a frame → objects mapping whose objects have ``track_id`` and ``box``
    attributes (e.g. :class:`~pipeline.video.combine.CombinedObject`) and optional ``score``."""
    rows = []
    for f in sorted(frames):
        for obj in frames[f]:
            conf = float(getattr(obj, "score", 1.0))
            rows.append(MotRow(int(f), int(obj.track_id), tuple(obj.box), conf))  # type: ignore[attr-defined, arg-type]
    return rows


def write_mot(path: str | PathLike[str], rows: Iterable[MotRow], frame_offset: int = 1) -> None:
    """Write rows sorted by (frame, id); ``file frame = row.frame + frame_offset``."""
    ordered = sorted(rows, key=lambda r: (r.frame, r.track_id))
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with p.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        for r in ordered:
            x, y, bw, bh = r.box
            w.writerow(
                [
                    r.frame + frame_offset,
                    r.track_id,
                    f"{x:.3f}",
                    f"{y:.3f}",
                    f"{bw:.3f}",
                    f"{bh:.3f}",
                    f"{r.conf:.4f}",
                    -1,
                    -1,
                    -1,
                ]
            )


def read_mot(path: str | PathLike[str], frame_offset: int = 1) -> list[MotRow]:
    """Read a MOTChallenge file (≥ 6 columns; conf defaults to 1); ``row.frame = file frame −
    frame_offset``. Blank lines are skipped; malformed lines raise ``ValueError`` with the line."""
    rows = []
    with Path(path).open(newline="") as fh:
        for lineno, fields in enumerate(csv.reader(fh), start=1):
            if not fields or all(not f.strip() for f in fields):
                continue
            if len(fields) < 6:
                raise ValueError(f"{path}:{lineno}: expected ≥ 6 fields, got {len(fields)}")
            try:
                frame = int(float(fields[0])) - frame_offset
                tid = int(float(fields[1]))
                box = tuple(float(v) for v in fields[2:6])
                conf = float(fields[6]) if len(fields) > 6 else 1.0
            except ValueError as exc:
                raise ValueError(f"{path}:{lineno}: {exc}") from exc
            rows.append(MotRow(frame, tid, box, conf))  # type: ignore[arg-type]
    return rows
