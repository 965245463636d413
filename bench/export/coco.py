"""``vigil export DATASET --format coco``: COCO instances JSON per camera with exact RLE masks.

Layout::

    OUT/annotations/instances_<camera>.json   COCO instances (readable by pycocotools' COCO)
    OUT/images/<camera>/000000.jpg …          the frames (hard links when possible)
    OUT/export.json

Per file: ``images`` (``id`` = dataset frame + 1, ``file_name`` ``<camera>/NNNNNN.jpg``
relative to ``OUT/images``, ``width``, ``height``, ``frame_id`` = 0-based dataset frame,
``video_id`` 1), ``videos`` (one: the sequence), ``categories`` (1 ``person``,
2 ``luggage``, 3 ``bicycle`` (a cyclist: rider and bicycle), 4 ``trolley``,
5 ``pushchair``) and ``annotations``: one per object id present in the frame's 16-bit
instance mask (``masks/NNNNNN.png``, pixel = object id) with ``segmentation`` the
compressed RLE of exactly that id's pixels (``pycocotools.mask.encode``; decoding gives
the mask bit for bit), ``area`` its pixel count, ``bbox`` [x, y, w, h] px its bounding
box, ``bbox_full`` the full-extent (amodal) box from ``truth/boxes_<cam>.parquet``,
``track_id`` the object id, ``visibility`` the visible fraction, ``iscrowd`` 0, and for
luggage its ``kind`` (rucksack, suitcase, …). Carried luggage has no pixels of its own
(they carry the carrier's id), so only luggage on the floor is annotated.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from bench.export._common import FrameLinker, read_objects, sequence_name
from bench.export.boxes import BOX_COLUMNS
from contracts import paths, progress
from contracts.errors import VigilError
from contracts.io import read_table
from contracts.safe_open import read_dataset_bytes

__all__ = ["CATEGORIES", "export_coco", "frame_annotations"]

CATEGORIES = [
    {"id": 1, "name": "person", "supercategory": "person"},
    {"id": 2, "name": "luggage", "supercategory": "accessory"},
    {"id": 3, "name": "bicycle", "supercategory": "vehicle"},
    {"id": 4, "name": "trolley", "supercategory": "vehicle"},
    {"id": 5, "name": "pushchair", "supercategory": "vehicle"},
]
_CAT = {"person": 1, "luggage": 2, "bicycle": 3, "trolley": 4, "pushchair": 5}


def _read_mask(dataset: Path, path: Path) -> np.ndarray:
    """(H, W) uint16 instance mask of one frame (pixel = object id, 0 = background); only
    a regular file inside the dataset is read (:mod:`contracts.safe_open`)."""
    import cv2

    if not os.path.lexists(path):
        raise VigilError("missing mask file", file=path)
    data = read_dataset_bytes(path, dataset)
    m = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED) if data else None
    if m is None or m.ndim != 2:
        raise VigilError("unreadable or not a single-channel 16-bit mask", file=path)
    return m


def _encode(binary: np.ndarray) -> list[dict[str, Any]]:
    """COCO RLEs (``counts`` as str) of an (H, W, K) Fortran-ordered uint8 stack."""
    from pycocotools import mask as mask_utils

    rles = mask_utils.encode(binary)
    for r in rles:
        r["counts"] = r["counts"].decode("ascii")
    return rles


def frame_annotations(
    mask: np.ndarray, windows: dict[int, tuple[int, int, int, int]] | None = None
) -> tuple[np.ndarray, np.ndarray, list[dict[str, Any]]]:
    """Object ids (K,), pixel counts (K,) and COCO RLEs (``counts`` as str) of every
    non-zero id in an (H, W) uint16 instance mask, ids ascending.

    ``windows`` (id → visible box x0, y0, x1, y1 px, x1/y1 exclusive, from the box table)
    is a fast path: each id is compared within its window only. It is used only when the
    windows account for every non-zero pixel of the mask (otherwise, or without windows,
    the whole mask is scanned), so the RLEs are exact either way.
    """
    if windows:
        ids = np.array(sorted(windows), dtype=np.int64)
        binary = np.zeros((*mask.shape, len(ids)), np.uint8, order="F")
        areas = np.zeros(len(ids), np.int64)
        for k, oid in enumerate(ids.tolist()):
            x0, y0, x1, y1 = windows[oid]
            win = mask[y0:y1, x0:x1] == oid
            binary[y0:y1, x0:x1, k] = win
            areas[k] = np.count_nonzero(win)
        if (areas > 0).all() and areas.sum() == np.count_nonzero(mask):
            return ids, areas, _encode(binary)
    counts = np.bincount(mask.ravel())
    ids = np.flatnonzero(counts)
    ids = ids[ids > 0]
    if ids.size == 0:
        return ids, ids, []
    binary = (mask[:, :, None] == ids[None, None, :].astype(mask.dtype)).astype(np.uint8)
    return ids, counts[ids], _encode(np.asfortranarray(binary))


def _box_lookup(dataset: Path, cam: str) -> tuple[dict, dict[int, dict]]:
    """(frame, id) → (full-extent box [x, y, w, h] px, visible fraction), and frame →
    {id: visible box window (x0, y0, x1, y1)} of the objects with visible pixels."""
    path = dataset / paths.boxes(cam)
    if not path.is_file():
        raise VigilError("no box truth for this camera (a --no-render dataset has none); "
                         "image exports need a rendered dataset", file=path)  # fmt: skip
    c = read_table(path, "boxes", BOX_COLUMNS, dataset).to_pydict()
    out, windows = {}, {}
    for k, (f, i) in enumerate(zip(c["frame"], c["id"], strict=True)):
        x0, y0, x1, y1 = (c[n][k] for n in ("full_x0", "full_y0", "full_x1", "full_y1"))
        out[(f, i)] = ([x0, y0, x1 - x0, y1 - y0], c["visible_fraction"][k])
        if c["visible_px"][k] > 0:
            win = tuple(c[n][k] for n in ("vis_x0", "vis_y0", "vis_x1", "vis_y1"))
            windows.setdefault(f, {})[i] = win
    return out, windows


def _annotate(
    frame: int,
    mask: np.ndarray,
    objects: dict[int, dict[str, Any]],
    boxes: tuple[dict, dict[int, dict]],
    next_id: int,
) -> list[dict[str, Any]]:
    """COCO annotations of one frame (ids from ``next_id`` on); ``image_id`` = frame + 1."""
    from pycocotools import mask as mask_utils

    ids, areas, rles = frame_annotations(mask, boxes[1].get(frame))
    anns = []
    bbs = mask_utils.toBbox(rles) if rles else []
    for k, (oid, area, rle) in enumerate(zip(ids.tolist(), areas.tolist(), rles, strict=True)):
        obj = objects.get(oid, {})
        kind = obj.get("type", "person")
        full, vis = boxes[0].get((frame, oid), (None, None))
        ann = {
            "id": next_id + k,
            "image_id": frame + 1,
            "category_id": _CAT.get(kind, 1),
            "segmentation": rle,
            "area": float(area),
            "bbox": [float(v) for v in bbs[k]],
            "bbox_full": full,
            "iscrowd": 0,
            "track_id": int(oid),
            "visibility": vis,
        }
        if kind == "luggage":
            ann["kind"] = obj.get("kind")
        anns.append(ann)
    return anns


def _camera_doc(
    dataset: Path, manifest: dict[str, Any], cam: dict[str, Any], linker: FrameLinker, img: Path
) -> dict[str, Any]:
    """The COCO document of one camera; its frames are placed into ``img`` meanwhile."""
    name = cam["name"]
    objects, boxes = read_objects(dataset), _box_lookup(dataset, name)
    images, anns = [], []
    img.mkdir(parents=True)
    n = int(cam["frames"])
    for k in progress.iterate(range(n), f"masks {name}", n, "frame"):
        images.append({"id": k + 1, "file_name": f"{name}/{k:06d}.jpg", "width": int(cam["width"]),
                       "height": int(cam["height"]), "frame_id": k, "video_id": 1})  # fmt: skip
        mask = _read_mask(dataset, dataset / paths.mask(name, k))
        anns += _annotate(k, mask, objects, boxes, len(anns) + 1)
        linker.place(dataset / paths.frame(name, k), img / paths.frame_name(k))
    return {
        "info": {"description": f"vigil {manifest.get('scenario')} seed {manifest.get('seed')}, "
                                f"camera {name}", "version": "1.0"},
        "licenses": [],
        "videos": [{"id": 1, "name": sequence_name(manifest, name), "fps": cam.get("fps")}],
        "images": images,
        "annotations": anns,
        "categories": CATEGORIES,
    }  # fmt: skip


def export_coco(
    dataset: Path, manifest: dict[str, Any], cameras: list[dict[str, Any]], tmp: Path
) -> dict[str, Any]:
    """Write the COCO export of ``cameras`` into ``tmp`` (the staging directory).

    Returns:
        The ``export.json`` body: per camera its annotation file, images, annotations.
    """
    linker = FrameLinker(dataset)
    files: dict[str, Any] = {}
    (tmp / "annotations").mkdir()
    for cam in cameras:
        doc = _camera_doc(dataset, manifest, cam, linker, tmp / "images" / cam["name"])
        rel = f"annotations/instances_{cam['name']}.json"
        with (tmp / rel).open("w") as fh:
            json.dump(doc, fh, separators=(",", ":"))
        n_by = {c["name"]: 0 for c in CATEGORIES}
        for a in doc["annotations"]:
            n_by[CATEGORIES[a["category_id"] - 1]["name"]] += 1
        files[cam["name"]] = {"file": rel, "images": len(doc["images"]), "annotations": n_by}
    return {"cameras": files, "categories": CATEGORIES, "frames": linker.summary()}
