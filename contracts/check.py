"""Check every file of a dataset or a run directory against its model or schema.

:func:`check_dataset` and :func:`check_run` never raise on a damaged directory: they
return the list of :class:`Problem` (file, field, problem), empty when everything is
in order. Unlike the readers (which check what they use), the checks are complete:
every listed file, every required field, frame and chunk counts.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from contracts import paths
from contracts.errors import VigilError
from contracts.io import field_path, read_json, read_npz, read_table, verify_dataset
from contracts.models import (
    Activities,
    Anomalies,
    Calibration,
    EventsReport,
    Interactions,
    LaserMeta,
    Manifest,
    Objects,
    RunDoc,
    Scores,
    SpecFile,
    Timing,
    TruthEvents,
)

__all__ = ["Problem", "check_dataset", "check_run"]

_TRUTH_JSON: tuple[tuple[str, type[BaseModel]], ...] = (
    (paths.TRUTH_EVENTS, TruthEvents),
    (paths.OBJECTS, Objects),
    (paths.ACTIVITIES, Activities),
    (paths.INTERACTIONS, Interactions),
    (paths.ANOMALIES, Anomalies),
)
_SCAN_MEMBERS = ("t", "ranges", "true_range", "hit_id")


@dataclass(frozen=True)
class Problem:
    """One problem: ``file`` relative to the checked directory, the dotted ``field``
    (None for the whole file) and the ``problem`` in words."""

    file: str
    field: str | None
    problem: str

    def __str__(self) -> str:
        return ": ".join(p for p in (self.file, self.field, self.problem) if p)


def _from_error(exc: VigilError, root: Path) -> Problem:
    file = exc.file or ""
    with contextlib.suppress(ValueError):
        file = Path(file).relative_to(root).as_posix()
    return Problem(file, exc.field, exc.problem)


def _check_json(
    root: Path, rel: str, model: type[BaseModel], out: list[Problem]
) -> dict[str, Any] | None:
    """Read ``root/rel`` and append every model error to ``out``; the doc or None."""
    try:
        doc = read_json(root / rel)
    except VigilError as exc:
        out.append(_from_error(exc, root))
        return None
    try:
        model.model_validate(doc)
    except ValidationError as exc:
        for e in exc.errors(include_url=False, include_input=False):
            msg = " ".join(str(e.get("msg", "invalid")).split())[:200]
            out.append(Problem(rel, field_path(e.get("loc", ()), doc) or None, msg))
        return None
    return doc


def _check_table(root: Path, rel: str, fmt: str, out: list[Problem]) -> None:
    try:
        read_table(root / rel, fmt)
    except VigilError as exc:
        out.append(_from_error(exc, root))


def _check_camera(root: Path, cam: dict[str, Any], rendered: bool, out: list[Problem]) -> None:
    """Calibration, box truth, and every frame and mask of a rendered camera."""
    name = cam["name"]
    calib = _check_json(root, cam.get("calibration") or paths.calibration(name), Calibration, out)
    if calib is not None:
        for key in ("width", "height", "fps"):
            if calib.get(key) != cam.get(key):
                out.append(
                    Problem(paths.calibration(name), key, f"differs from the manifest's {key}")
                )
    if not rendered or cam.get("streamed"):
        return
    _check_table(root, paths.boxes(name), "boxes", out)
    n = int(cam.get("frames", 0))
    for rel in (paths.frames_dir(name), paths.masks_dir(name)):
        have = len(list((root / rel).glob("*"))) if (root / rel).is_dir() else 0
        if have != n:
            out.append(Problem(rel, None, f"{have} files, the manifest says {n} frames"))
    for i in range(n):
        for rel in (paths.frame(name, i), paths.mask(name, i)):
            if not (root / rel).is_file():
                out.append(Problem(rel, None, "missing"))


def _check_laser(root: Path, las: dict[str, Any], out: list[Problem]) -> None:
    """meta.json, and every scan chunk's arrays against it (shapes, counts)."""
    rel = las.get("meta") or paths.laser_meta(las["name"])
    meta = _check_json(root, rel, LaserMeta, out)
    if meta is None:
        return
    base = Path(rel).parent
    total = 0
    for k, c in enumerate(meta["chunks"]):
        crel = (base / c["file"]).as_posix()
        try:
            z = read_npz(root / crel, _SCAN_MEMBERS)
        except VigilError as exc:
            out.append(_from_error(exc, root))
            continue
        s = z["t"].shape[0]
        if s != c["n_scans"]:
            out.append(Problem(rel, f"chunks[{k}].n_scans", f"{crel} holds {s} scans"))
        for m in _SCAN_MEMBERS[1:]:
            if z[m].shape != (s, meta["n_beams"]):
                out.append(Problem(crel, m, f"shape {z[m].shape}, expected ({s}, n_beams)"))
        total += s
    if total != meta["scans"]:
        out.append(Problem(rel, "scans", f"{meta['scans']}, the chunks hold {total}"))
    if las.get("scans") != meta["scans"]:
        out.append(Problem(paths.MANIFEST, f"sensors[{las['name']}].scans", "differs from meta"))


def check_dataset(dataset: str | Path) -> list[Problem]:
    """Every problem of a dataset directory (empty list: all files are in order).

    Checks the manifest against :class:`~contracts.models.Manifest`, every file's
    sha256, ``spec.json``, the truth files (JSON models, parquet schemas), each camera
    (calibration, box truth, frame and mask counts) and each laser (meta, chunks).
    """
    root = Path(dataset)
    out: list[Problem] = []
    manifest = _check_json(root, paths.MANIFEST, Manifest, out)
    if manifest is None:
        return out
    try:
        out.extend(_split(line) for line in verify_dataset(root))
    except VigilError as exc:
        out.append(_from_error(exc, root))
    _check_json(root, paths.SPEC, SpecFile, out)
    for rel, model in _TRUTH_JSON:
        _check_json(root, rel, model, out)
    _check_table(root, paths.TRAJECTORIES, "trajectories", out)
    for s in manifest["sensors"]:
        if s["type"] == "camera":
            _check_camera(root, s, bool(manifest["rendered"]), out)
        elif s["type"] == "laser":
            _check_laser(root, s, out)
    return out


def _split(verify_line: str) -> Problem:
    rel, _, problem = verify_line.partition(": ")
    return Problem(rel, None, problem)


def check_run(run_dir: str | Path) -> list[Problem]:
    """Every problem of a run directory (empty list: all files are in order).

    Checks ``run.json`` (:class:`~contracts.models.RunDoc`), that its dataset exists,
    ``timing.json``, ``tracks_ground.parquet``'s schema, the event reports and the MOT
    tracks of each camera (video and oracle runs), and ``scores.json`` when present.
    """
    root = Path(run_dir)
    out: list[Problem] = []
    doc = _check_json(root, paths.RUN, RunDoc, out)
    if doc is None:
        return out
    if not (Path(doc["dataset"]) / paths.MANIFEST).is_file():
        out.append(Problem(paths.RUN, "dataset", "no vigil dataset there"))
    _check_json(root, paths.TIMING, Timing, out)
    _check_table(root, paths.TRACKS_GROUND, "tracks_ground", out)
    if doc["pipeline"] in ("video", "oracle"):
        _check_json(root, paths.EVENTS, EventsReport, out)
        if (root / paths.EVENTS_NO_CONTEXT).is_file():
            _check_json(root, paths.EVENTS_NO_CONTEXT, EventsReport, out)
        for cam in doc.get("cameras") or []:
            _check_mot(root, paths.mot_tracks(cam["name"]), out)
    if (root / paths.SCORES).is_file():
        _check_json(root, paths.SCORES, Scores, out)
    return out


def _check_mot(root: Path, rel: str, out: list[Problem]) -> None:
    """A MOTChallenge file: 10 comma-separated numbers per line, frames ≥ 1."""
    p = root / rel
    if not p.is_file():
        out.append(Problem(rel, None, "missing file"))
        return
    try:
        lines = p.read_bytes().decode("utf-8").splitlines()
    except UnicodeDecodeError:
        out.append(Problem(rel, None, "not UTF-8 text"))
        return
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            vals = [float(v) for v in line.split(",")]
        except ValueError:
            vals = []
        if len(vals) != 10 or vals[0] < 1:
            out.append(Problem(rel, f"line {n}", "expected frame>=1,id,x,y,w,h,conf,x,y,z"))
            return


def main() -> None:
    """``python -m contracts.check DIR``: print the problems of a dataset or run."""
    import sys

    if len(sys.argv) != 2:
        print("usage: python -m contracts.check DIR  (a dataset or run)", file=sys.stderr)
        sys.exit(2)
    root = Path(sys.argv[1])
    problems = check_run(root) if (root / paths.RUN).is_file() else check_dataset(root)
    for p in problems:
        print(p)
    print(json.dumps({"problems": len(problems)}))
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
