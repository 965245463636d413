"""``vigil export``: a dataset's truth in the field's formats.

========  ====================================================  =======================
format    what                                                  module
========  ====================================================  =======================
mot       MOTChallenge (MOT17) sequences per camera, TrackEval  :mod:`bench.export.mot`
coco      COCO instances JSON per camera with RLE masks         :mod:`bench.export.coco`
rosbag2   one ROS 2 bag: LaserScan per laser, /tf_static,       :mod:`bench.export.rosbag`
          true people as markers
ground    ground-plane truth CSV (t, frame, id, class, x, y)    :mod:`bench.export.ground`
========  ====================================================  =======================

:func:`export_dataset` checks everything it can before writing (format, dataset,
cameras, ``--out``), writes into a hidden sibling of ``--out`` and renames it into
place at the end (:func:`bench.export._common.staged`), so bad input writes nothing.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bench.export._common import (
    EXPORT_MARKER,
    check_out,
    lasers_of,
    select_cameras,
    staged,
    write_json,
)
from contracts import progress
from contracts.errors import VigilError

__all__ = ["BOX_CHOICES", "FORMATS", "export_dataset"]

FORMATS = ("mot", "coco", "rosbag2", "ground")
BOX_CHOICES = ("visible", "full")


def _check_args(fmt: str, boxes: str, cameras: Sequence[str] | None) -> None:
    if fmt not in FORMATS:
        raise VigilError(f"unknown format {fmt!r} (choose from {', '.join(FORMATS)})",
                         field="--format")  # fmt: skip
    if boxes not in BOX_CHOICES:
        raise VigilError(f"unknown box kind {boxes!r} (choose from {', '.join(BOX_CHOICES)})",
                         field="--boxes")  # fmt: skip
    if boxes != "visible" and fmt != "mot":
        raise VigilError(f"--boxes applies to mot, not {fmt}", field="--boxes")
    if cameras and fmt not in ("mot", "coco"):
        raise VigilError(f"--camera applies to mot and coco, not {fmt}", field="--camera")


def export_dataset(
    dataset: str | Path,
    fmt: str,
    out: str | Path,
    cameras: Sequence[str] | None = None,
    force: bool = False,
    boxes: str = "visible",
) -> dict[str, Any]:
    """Export ``dataset`` as ``fmt`` into the directory ``out``.

    Args:
        dataset: a complete vigil dataset directory.
        fmt: one of :data:`FORMATS`.
        out: export directory (created; see :func:`bench.export._common.check_out`).
        cameras: camera names for ``mot``/``coco`` (default: every camera).
        force: replace a previous export at ``out``.
        boxes: ``mot`` box columns, ``visible`` (what ``vigil score`` uses) or ``full``.

    Returns:
        The ``OUT/export.json`` document (format, dataset, what was written, wall_s).

    Raises:
        VigilError: bad format, camera or ``--out``; not a dataset; missing or damaged
            dataset files. Nothing is left at ``out`` then.
    """
    from contracts.io import read_manifest, sha256_file

    _check_args(fmt, boxes, cameras)
    root = Path(dataset)
    manifest = read_manifest(root)
    out = Path(out)
    cams = select_cameras(manifest, cameras, root) if fmt in ("mot", "coco") else []
    if fmt == "rosbag2" and not lasers_of(manifest):
        raise VigilError("rosbag2 needs laser scans; the dataset has no lasers",
                         file=root / "manifest.json")  # fmt: skip
    check_out(out, root, force)
    t0 = time.perf_counter()
    with (
        progress.group(f"export {fmt}"),  # the writers count frames / scans
        staged(out, recheck=lambda: check_out(out, root, force)) as tmp,
    ):
        body = _write(fmt, root, manifest, cams, tmp, boxes)
        doc = {
            "format": fmt,
            "dataset": str(root.absolute()),
            "dataset_manifest_sha256": sha256_file(root / "manifest.json"),
            "scenario": manifest.get("scenario"),
            "seed": manifest.get("seed"),
            **body,
            "wall_s": round(time.perf_counter() - t0, 3),
        }
        write_json(tmp / EXPORT_MARKER, doc)
    return doc


def _write(
    fmt: str,
    root: Path,
    manifest: dict[str, Any],
    cams: list[dict[str, Any]],
    tmp: Path,
    boxes: str,
) -> dict[str, Any]:
    if fmt == "mot":
        from bench.export.mot import export_mot

        return export_mot(root, manifest, cams, tmp, boxes=boxes)
    if fmt == "coco":
        from bench.export.coco import export_coco

        return export_coco(root, manifest, cams, tmp)
    if fmt == "rosbag2":
        from bench.export.rosbag import export_rosbag

        return export_rosbag(root, manifest, tmp)
    from bench.export.ground import export_ground

    return export_ground(root, manifest, tmp)
