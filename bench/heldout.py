"""Held-out seeds: left-luggage events per scenario over many seeds (issue 15, item 1).

Two modes, one cell per (scenario, seed):

* ``pixels``: the streaming path of :mod:`bench.stream` — simulate + render one camera
  → video pipeline (background from the first
  :data:`bench.stream.STREAM_BACKGROUND_FRAMES` frames) → events → score — except that
  the cell's JPEG frames are written once into ``WORK/pixels/pets-s<N>-seed<S>/dataset``
  (they do not depend on the pipeline; the streamed tracks equal the offline ones on
  the same JPEG frames) and the pipeline then runs on them (≈ 2,500–3,000 frames per
  PETS clip; rendering ≈ 26 ms and the pipeline ≈ 16 ms of CPU per frame). Each cell
  runs in its own subprocess (``python -m bench.heldout --cell pixels N SEED TAG``) so
  that a crash ends that cell only.
* ``oracle``: truth-only generation (no rendering, seconds per cell), then the event
  layer on the truth trajectories (:func:`bench.oracle.run_from_truth`) and the event
  scores. An exact event layer gives error 0 on every event, no missed, no false, the
  true persons involved and luggage error 0.

Every finished cell writes ``WORK/<mode>/<scenario>-seed<S>/result-<TAG>.json`` (a failed
cell too, with its one-line error), ``TAG`` being :func:`pipeline_tag` (a hash of the
``pipeline/`` code) unless ``--tag`` names one: a rerun after a crash continues where it
stopped, and a rerun after a pipeline change re-runs the pipeline but renders nothing
again. A pixel cell's run also records :func:`video_tag` (the hash of the video stage's
code, without the event layer): when only the event layer changed, the tracks of a run
with the same video tag are reused, the event layer runs again on them and only the
event blocks are scored again (``tracks_from`` in the record). Before a cached render
is used its truth is regenerated truth-only and compared (:func:`_refresh_truth`): the
trajectories must be byte-identical, newer truth files (e.g. ``events.json`` with the
scene event types) replace the cached ones.

Scenarios: ``--scenarios 1 … 7`` are pets-s1…s7, names (``theft``, ``seated``,
``loiter``, …) the PETS 2007 scenes; every cell is rendered from and run on camera
:data:`CAMERA` only. The left-luggage aggregates use the warnings and alarms; the scene
event types are scored per type (:func:`scene_aggregate`: theft within 1 s, loitering
within 2 s, false events, left-luggage alarms where the truth has none).

``--retry-failed`` reruns the failed cells, ``--render-only`` only renders,
``--rendered-only`` runs only cells already rendered, ``--report-only`` only tabulates.
The summary goes to ``OUT.json`` (every cell and the per-scenario aggregates) and
``OUT.md``.

Aggregates per scenario (:func:`aggregate`): the |frame error| of every truth event
(warning and alarm) over the seeds — a missed event counts as an unbounded error —
as median, 95th percentile (numpy's linear interpolation) and worst; missed and false
events; persons involved right (detected == truth) in n of N cells; luggage error
≤ 0.15 m in n of the cells whose truth has luggage; median ground MOTA.

Usage::

    .venv/bin/python -m bench.heldout --mode pixels --seeds 3-12 --workers 1 \\
        --work /tmp/vigil-heldout --out bench/results/heldout
    .venv/bin/python -m bench.heldout --mode oracle --seeds 0-49 \\
        --work /tmp/vigil-heldout --out bench/results/heldout_oracle
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import re
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "TARGETS",
    "aggregate",
    "cell_record",
    "done_check",
    "parse_seeds",
    "percentiles",
    "render_markdown",
]

#: the "Done when" numbers of issue 15 (held-out seeds from pixels)
TARGETS = {
    "median_abs_error_frames": 3,
    "p95_abs_error_frames": 10,
    "false": 0,
    "persons_right_fraction": 0.95,
    "luggage_ok_fraction": 0.95,
    "luggage_xy_m": 0.15,
}
MODES = ("pixels", "oracle")
LEFT_LUGGAGE = ("warning", "alarm")  # the events the left-luggage aggregates score
#: the camera every cell is rendered from and run on (PETS view 3; more cameras may be
#: defined in the scene, the held-out cells stay single-camera)
CAMERA = "cam3"
#: the frame tolerances of issue 15's scene targets (frames at 25 fps)
THEFT_WITHIN_FRAMES = 25  # 1 s
LOITER_WITHIN_FRAMES = 50  # 2 s
RENDER_ONLY = "render"  # the --cell tag that only renders


def parse_seeds(text: Sequence[str]) -> list[int]:
    """Seeds from ``["3-12"]``, ``["3", "5"]`` or ``["0-2", "7"]`` (ranges inclusive)."""
    out: list[int] = []
    for part in text:
        for item in str(part).split(","):
            if not item:
                continue
            if "-" in item[1:]:
                a, b = item.split("-", 1) if not item.startswith("-") else ("-" + item[1:], "")
                lo, hi = int(a), int(b)
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(item))
    return sorted(set(out))


def percentiles(values: Iterable[float]) -> dict[str, float | None]:
    """``{"n", "median", "p95", "worst"}`` of ``values`` (|frame errors|; ``inf`` allowed
    for a missed event); None entries when there are no values. p95 is numpy's default
    (linear interpolation between the closest ranks)."""
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        return {"n": 0, "median": None, "p95": None, "worst": None}
    with np.errstate(invalid="ignore"):
        med, p95 = np.percentile(v, [50, 95])
    if np.isinf(v).any():  # interpolating towards inf gives inf or nan: keep it inf
        s = np.sort(v)
        med = float(s[math.ceil(0.5 * (s.size - 1))]) if math.isnan(med) else med
        p95 = float(s[math.ceil(0.95 * (s.size - 1))]) if math.isnan(p95) else p95
    return {"n": int(v.size), "median": float(med), "p95": float(p95), "worst": float(v.max())}


def cell_record(
    scenario: str, seed: int, mode: str, scores: dict[str, Any], truth: dict[str, Any]
) -> dict[str, Any]:
    """One cell's result from its ``scores`` (``scores.json`` shape, at least the
    ``events`` / ``persons_involved`` / ``luggage_xy_error_m`` blocks) and the
    dataset's ``truth/events.json`` document ``truth``.

    ``errors``: one entry per truth event ``{type, gt_frame, frame, error_frames}`` in
    truth frame order (``frame``/``error_frames`` None when missed).
    """
    ev = scores.get("events") or {}
    matched = list(ev.get("matched") or [])
    errors = []
    pool = [dict(m) for m in matched]
    left = [e for e in truth.get("events", []) if e["type"] in LEFT_LUGGAGE]
    for t in sorted(left, key=lambda e: (int(e["frame"]), e["type"])):
        hit = next(
            (m for m in pool if m["type"] == t["type"] and int(m["gt_frame"]) == int(t["frame"])),
            None,
        )
        if hit is not None:
            pool.remove(hit)
        errors.append(
            {
                "type": t["type"],
                "gt_frame": int(t["frame"]),
                "frame": None if hit is None else int(hit["frame"]),
                "error_frames": None if hit is None else int(hit["error_frames"]),
            }
        )
    pi = scores.get("persons_involved") or {}
    ground = ((scores.get("tracking") or {}).get("ground")) or {}
    return {
        "scenario": scenario,
        "seed": int(seed),
        "mode": mode,
        "errors": errors,
        "missed": int(ev.get("missed", 0) or 0),
        "false": int(ev.get("false", 0) or 0),
        "persons_detected": pi.get("detected"),
        "persons_truth": pi.get("truth"),
        "persons_right": pi.get("detected") == pi.get("truth"),
        "has_luggage": bool(truth.get("luggage")),
        "luggage_xy_error_m": scores.get("luggage_xy_error_m"),
        "ground_mota": ground.get("MOTA"),
        "ground_idf1": ground.get("IDF1"),
        "scene": _scene_block(scores.get("event_types") or {}),
    }


def _scene_block(event_types: dict[str, Any]) -> dict[str, Any]:
    """Per scene event type of a ``scores.json`` ``event_types`` block: ``{truth,
    predicted, missed, false, errors}`` (``errors``: predicted − truth frame of each
    matched event, in truth frame order)."""
    out = {}
    for kind, b in sorted(event_types.items()):
        matched = sorted(b.get("matched") or [], key=lambda m: int(m["gt_frame"]))
        out[kind] = {
            "truth": int(b.get("truth", 0) or 0),
            "predicted": int(b.get("predicted", 0) or 0),
            "missed": int(b.get("missed", 0) or 0),
            "false": int(b.get("false", 0) or 0),
            "errors": [int(m["error_frames"]) for m in matched],
        }
    return out


def _abs_errors(cells: Iterable[dict[str, Any]]) -> list[float]:
    return [
        math.inf if e["error_frames"] is None else abs(float(e["error_frames"]))
        for c in cells
        for e in c.get("errors", [])
    ]


def aggregate(cells: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Aggregates of a list of cell records (one scenario, or all): see module docstring.
    Failed cells (``"error"`` key) are counted apart and otherwise ignored."""
    ok = [c for c in cells if "error" not in c]
    lug = [c for c in ok if c.get("has_luggage")]
    lug_ok = [
        c
        for c in lug
        if c["luggage_xy_error_m"] is not None
        and c["luggage_xy_error_m"] <= TARGETS["luggage_xy_m"]
    ]
    lug_err = [c["luggage_xy_error_m"] for c in lug if c["luggage_xy_error_m"] is not None]
    motas = [c["ground_mota"] for c in ok if c.get("ground_mota") is not None]
    return {
        "cells": len(ok),
        "failed": len(cells) - len(ok),
        "seeds": sorted(c["seed"] for c in ok),
        "abs_error_frames": percentiles(_abs_errors(ok)),
        "missed": sum(c["missed"] for c in ok),
        "false": sum(c["false"] for c in ok),
        "persons_right": sum(bool(c["persons_right"]) for c in ok),
        "luggage_cells": len(lug),
        "luggage_ok": len(lug_ok),
        "luggage_max_m": max(lug_err) if lug_err else None,
        "ground_mota_median": float(np.median(motas)) if motas else None,
        "ground_mota_min": min(motas) if motas else None,
    }


def scene_aggregate(cells: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Scene event types over a list of cell records (one scenario): per type the truth,
    predicted, matched, missed and false counts, the |frame errors| (median, worst) and
    the cells whose every truth event of the type matched within the issue's tolerance
    (theft 1 s, loitering 2 s: ``within``/``of``); plus the left-luggage warnings and
    alarms raised where the truth has none (``left_luggage_false``)."""
    ok = [c for c in cells if "error" not in c]
    tol = {"theft": THEFT_WITHIN_FRAMES, "loitering": LOITER_WITHIN_FRAMES}
    types: dict[str, Any] = {}
    for kind in sorted({k for c in ok for k in (c.get("scene") or {})}):
        blocks = [(c, c["scene"][kind]) for c in ok if kind in (c.get("scene") or {})]
        errs = [abs(e) for _, b in blocks for e in b["errors"]]
        entry = {
            "truth": sum(b["truth"] for _, b in blocks),
            "predicted": sum(b["predicted"] for _, b in blocks),
            "matched": len(errs),
            "missed": sum(b["missed"] for _, b in blocks),
            "false": sum(b["false"] for _, b in blocks),
            "median_abs_error_frames": float(np.median(errs)) if errs else None,
            "max_abs_error_frames": max(errs) if errs else None,
        }
        if kind in tol:
            with_truth = [(c, b) for c, b in blocks if b["truth"]]
            good = [
                c["seed"]
                for c, b in with_truth
                if not b["missed"] and all(abs(e) <= tol[kind] for e in b["errors"])
            ]
            entry.update(within_frames=tol[kind], within=len(good), of=len(with_truth),
                         within_seeds=sorted(good))  # fmt: skip
        types[kind] = entry
    return {
        "cells": len(ok),
        "seeds": sorted(c["seed"] for c in ok),
        "types": types,
        "left_luggage_false": sum(c["false"] for c in ok),
        "left_luggage_false_seeds": sorted(c["seed"] for c in ok if c["false"]),
    }


def done_check(agg: dict[str, Any]) -> dict[str, bool]:
    """Issue 15's targets against one aggregate (all scenarios together)."""
    e = agg["abs_error_frames"]
    n = max(agg["cells"], 1)
    return {
        "median_abs_error_frames": e["median"] is None
        or e["median"] <= TARGETS["median_abs_error_frames"],
        "p95_abs_error_frames": e["p95"] is None or e["p95"] <= TARGETS["p95_abs_error_frames"],
        "false": agg["false"] <= TARGETS["false"],
        "persons_right_fraction": agg["persons_right"] / n >= TARGETS["persons_right_fraction"],
        "luggage_ok_fraction": agg["luggage_cells"] == 0
        or agg["luggage_ok"] / agg["luggage_cells"] >= TARGETS["luggage_ok_fraction"],
    }


def _base(c: dict[str, Any]) -> str:
    """A cell's scenario label without its variant knobs."""
    return str(c["scenario"]).partition("@")[0]


def _scene(c: dict[str, Any], kind: str) -> dict[str, Any]:
    return (c.get("scene") or {}).get(kind) or {"truth": 0, "missed": 0, "false": 0,
                                                 "errors": []}  # fmt: skip


def _within(cells: Sequence[dict[str, Any]], kind: str, tol: int) -> tuple[int, int]:
    """(cells whose every ``kind`` truth event matched within ``tol`` frames, cells with
    ``kind`` truth)."""
    with_truth = [_scene(c, kind) for c in cells if _scene(c, kind)["truth"]]
    good = [b for b in with_truth if not b["missed"] and all(abs(e) <= tol for e in b["errors"])]
    return len(good), len(with_truth)


def _exact(c: dict[str, Any]) -> bool:
    """An oracle cell is exact: every left-luggage and scene event at its truth frame,
    nothing missed or false, the persons involved right, the luggage where it is."""
    lug = c.get("luggage_xy_error_m")
    return (
        all(e["error_frames"] == 0 for e in c["errors"])
        and not c["missed"]
        and not c["false"]
        and bool(c["persons_right"])
        and (lug is None or lug <= 1e-3)
        and all(not b["missed"] and not b["false"] and not any(b["errors"])
                for b in (c.get("scene") or {}).values())
    )  # fmt: skip


def done_when(cells: Sequence[dict[str, Any]], mode: str) -> list[dict[str, Any]]:
    """Every "Done when" line of issue 15 that these cells measure: ``{line, value,
    met}`` (``met`` None when no cell measures it). The S1–S7 lines use the S1–S7
    cells (variants included); theft, seated and loitering lines every cell with such
    truth (any scenario); the oracle line (oracle mode) every cell."""
    ok = [c for c in cells if "error" not in c]
    pets = [c for c in ok if re.fullmatch(r"S\d+", _base(c))]
    agg = aggregate(pets)
    e, n = agg["abs_error_frames"], max(agg["cells"], 1)
    lines: list[dict[str, Any]] = []

    def add(line: str, value: str, met: bool | None) -> None:
        lines.append({"line": line, "value": value, "met": met})

    if pets:
        add("S1–S7: median |frame error| ≤ 3", _fmt(e["median"]),
            e["median"] is not None and e["median"] <= TARGETS["median_abs_error_frames"])
        add("S1–S7: 95th percentile ≤ 10", _fmt(e["p95"], 1),
            e["p95"] is not None and e["p95"] <= TARGETS["p95_abs_error_frames"])
        add("S1–S7: worst |frame error| (reported)", _fmt(e["worst"]), None)
        add("S1–S7: missed events (reported)", str(agg["missed"]), None)
        add("S1–S7: 0 false alarms", str(agg["false"]), agg["false"] == 0)
        add("S1–S7: persons involved right in ≥ 95 %", f"{agg['persons_right']}/{agg['cells']}",
            agg["persons_right"] / n >= TARGETS["persons_right_fraction"])
        add("S1–S7: luggage error ≤ 0.15 m in ≥ 95 %",
            f"{agg['luggage_ok']}/{agg['luggage_cells']}",
            agg["luggage_cells"] == 0
            or agg["luggage_ok"] / agg["luggage_cells"] >= TARGETS["luggage_ok_fraction"])
    if mode == "oracle":
        exact = [c for c in ok if _exact(c)]
        seeds = sorted({c["seed"] for c in ok})
        add(f"oracle exact ({len(seeds)} seeds)", f"{len(exact)}/{len(ok)} cells",
            bool(ok) and len(exact) == len(ok) and len(cells) == len(ok))
    good, of = _within(ok, "theft", THEFT_WITHIN_FRAMES)
    thefts = [c for c in ok if _scene(c, "theft")["truth"]]
    if of:
        add("thefts within 1 s of the pick-up in ≥ 95 % of seeds", f"{good}/{of}",
            good / of >= 0.95)
        ll = sum(c["false"] for c in thefts)
        add("no left-luggage alarm when the bag is taken before 30 s",
            f"{ll} warnings/alarms in {len(thefts)} theft cells", ll == 0)
    good, of = _within(ok, "loitering", LOITER_WITHIN_FRAMES)
    if of:
        add("loitering within 2 s of the 60-s mark", f"{good}/{of}", good == of)
    seated = [c for c in ok if _base(c).startswith("pets-seated")]
    if seated:
        false = sum(c["false"] + _scene(c, "theft")["false"] for c in seated)
        add("no false alarm where the owner sits beside the bag",
            f"{false} false in {len(seated)} seated cells", false == 0)
    return lines


# ------------------------------------------------------------------ running cells


def scenario_name(text: str | int) -> str:
    """The registered scenario of a ``--scenarios`` entry: ``3`` → ``pets-s3``,
    ``theft`` → ``pets-theft``, a full name unchanged; a variant keeps its knobs
    (``theft@bag_shift_x=2`` → ``pets-theft@bag_shift_x=2``, :func:`resolve_variant`)."""
    t, at, knobs = str(text).partition("@")
    if t.isdigit():
        t = f"pets-s{t}"
    elif not t.startswith("pets-"):
        t = f"pets-{t}"
    return t + at + knobs


def resolve_variant(name: str) -> tuple[Any, Any]:
    """``(spec, source)`` of a scenario name with optional knobs after ``@``
    (:func:`bench.variants.resolve_variant`)."""
    from bench.variants import resolve_variant as resolve

    return resolve(name)


def scenario_label(name: str) -> str:
    """Table label: ``S3`` for ``pets-s3`` (``S3@knob=v`` for a variant), else the
    scenario name."""
    base, at, knobs = name.partition("@")
    tail = base.removeprefix("pets-s")
    return (f"S{tail}" if tail.isdigit() else base) + at + knobs


def _cell_dir(work: Path, mode: str, name: str | int, seed: int) -> Path:
    return work / mode / f"{scenario_name(name)}-seed{seed}"


def _cell_file(work: Path, mode: str, name: str | int, seed: int, tag: str) -> Path:
    return _cell_dir(work, mode, name, seed) / f"result-{tag}.json"


def _read_json(path: Path) -> dict[str, Any]:
    doc = json.loads(path.read_text())
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: not a JSON object")
    return doc


def _write_cell(path: Path, doc: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc, indent=1, sort_keys=True))
    os.replace(tmp, path)


class _DiskQueue:
    """A :class:`~sim.camera_job.FrameSink` queue that writes each JPEG frame of camera
    ``name`` into ``frames_dir`` (the bytes a dataset would hold)."""

    def __init__(self, frames_dir: Path, name: str) -> None:
        from contracts import paths

        self.dir, self.name, self._paths = frames_dir, name, paths
        frames_dir.mkdir(parents=True, exist_ok=True)

    def put(self, item: tuple[int, int, bytes], timeout: float | None = None) -> None:
        _, fidx, payload = item
        (self.dir / self._paths.frame_name(fidx)).write_bytes(payload)


#: packages of ``pipeline/`` the video stage's tracks do not depend on (the event layer
#: runs on the tracks; the laser and activity pipelines are not imported by it)
NOT_VIDEO = ("pipeline/events/", "pipeline/laser/", "pipeline/activity/")
VIDEO_TAG_FILE = "video_tag.txt"  # in a run directory: the video tag of its tracks


def pipeline_tag(root: Path | None = None, exclude: Sequence[str] = ()) -> str:
    """12 hex digits of the SHA-256 of every ``pipeline/**/*.py`` file (path and bytes)
    whose path does not start with one of ``exclude``: a pixel cell's result is cached
    per pipeline version, its rendered frames once."""
    import hashlib

    root = root or Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for f in sorted((root / "pipeline").rglob("*.py")):
        rel = f.relative_to(root).as_posix()
        if rel.startswith(tuple(exclude)):
            continue
        h.update(rel.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def video_tag(root: Path | None = None) -> str:
    """The hash of the video stage's code (:func:`pipeline_tag` without
    :data:`NOT_VIDEO`): a run whose tracks were made by the same code needs only the
    event layer run again (:func:`_events_again`)."""
    return pipeline_tag(root, NOT_VIDEO)


def _camera_setup(name: str) -> tuple[Any, Any, Any, float]:
    """``(spec with camera :data:`CAMERA` only, spec source, PinholeCamera, duration s)``
    of scenario ``name``.

    Raises:
        ValueError: the scenario has no camera of that name.
    """
    from sim.camera import PinholeCamera

    spec, source = resolve_variant(name)
    cams = [c for c in spec.sensors.cameras if c.name == CAMERA]
    if not cams:
        raise ValueError(f"{name}: no camera named {CAMERA!r}")
    spec = spec.model_copy(update={"sensors": spec.sensors.model_copy(update={"cameras": cams})})
    return spec, source, PinholeCamera.from_spec(cams[0]), float(spec.duration)


def _refresh_truth(name: str, seed: int, ds: Path) -> bool:
    """Make a cached cell's truth that of the current simulator, or fail.

    Truth-only generation of the same spec, seed and duration (the manifest's
    ``duration_s``; seconds of CPU) into ``ds/../truth-check``;
    its ``trajectories.parquet`` must equal the cached one byte for byte (the frames
    were rendered from those states; otherwise the render is stale and the cell must be
    deleted and rendered again). Truth files that differ (e.g. ``events.json`` after
    new event types were added to the truth writer) replace the cached ones, and the
    manifest's digests follow. Returns whether anything was replaced.

    Raises:
        ValueError: the trajectories differ (stale render).
    """
    import shutil

    from contracts.io import sha256_file
    from sim.generate import generate

    spec, source, _, d = _camera_setup(name)
    manifest_path = ds / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    d = float(manifest.get("duration_s", d))
    check = ds.parent / "truth-check"
    generate(spec, check, seed=seed, duration=d, render=False, force=True, workers=1,
             lasers=False, spec_source=str(source))  # fmt: skip
    old, new = ds / "truth", check / "truth"
    if (old / "trajectories.parquet").read_bytes() != (new / "trajectories.parquet").read_bytes():
        raise ValueError(
            f"{ds}: rendered from other simulator states (truth/trajectories.parquet "
            "differs from a fresh truth-only run): delete the cell to render it again"
        )
    changed = False
    for f in sorted(new.iterdir()):
        if not (old / f.name).is_file() or (old / f.name).read_bytes() != f.read_bytes():
            shutil.copyfile(f, old / f.name)
            manifest["files"][f"truth/{f.name}"] = sha256_file(old / f.name)
            changed = True
    if changed:
        tmp = manifest_path.with_suffix(".tmp")
        tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        os.replace(tmp, manifest_path)
    shutil.rmtree(check)
    return changed


def _render_cell(name: str | int, seed: int, cell: Path) -> Path:
    """The cell's dataset with rendered frames (made once): the streaming path's producer
    (:mod:`bench.stream`: one camera, :data:`CAMERA`, no segmentation pass, projected box
    truth) with its frames written to disk instead of queued."""
    import shutil

    from contracts import paths
    from sim.camera_job import FrameSink
    from sim.generate import generate

    ds = cell / "dataset"
    if (cell / "rendered").is_file():
        return ds
    spec, source, cam, d = _camera_setup(scenario_name(name))
    staging = cell / "frames.partial"
    if staging.exists():
        shutil.rmtree(staging)
    sink = FrameSink(_DiskQueue(staging, cam.name), encoding="jpeg", masks=False)
    generate(spec, ds, seed=seed, duration=d, render=True, force=True, workers=1,
             lasers=False, frame_sink=sink, spec_source=str(source))  # fmt: skip
    os.replace(staging, ds / paths.frames_dir(cam.name))
    (cell / "rendered").write_text("ok\n")
    return ds


def _video_run(cell: Path, vtag: str) -> Path | None:
    """A run directory of this cell whose tracks were made by video code ``vtag``
    (its :data:`VIDEO_TAG_FILE`), or None."""
    for run in sorted(cell.glob("run-*")):
        marker = run / VIDEO_TAG_FILE
        if marker.is_file() and marker.read_text().strip() == vtag:
            return run
    return None


def _events_again(src: Path, run: Path, config: Any) -> None:
    """``run`` = a copy of run directory ``src`` with the event layer run again on its
    ``tracks_ground.parquet`` (what :func:`pipeline.video.run.run_video` does after the
    ground plane)."""
    import shutil

    from contracts import paths
    from pipeline.events.run import run_events
    from pipeline.events.tracks import read_ground_tracks

    if run.exists():
        shutil.rmtree(run)
    shutil.copytree(src, run)
    for name in (paths.EVENTS, paths.EVENTS_NO_CONTEXT, paths.POSTERIORS, "scores.json"):
        (run / name).unlink(missing_ok=True)
    run_events(read_ground_tracks(run / paths.TRACKS_GROUND), run, config.events)


def _rescore_events(run: Path, ds: Path, scores: dict[str, Any]) -> dict[str, Any]:
    """``scores`` (the ``scores.json`` of the run whose tracks ``run`` reuses) with the
    event blocks scored again as :func:`bench.score.score_video` does (``events``,
    ``luggage_xy_error_m``, ``persons_involved``, ``event_types``,
    ``events_no_context``); the tracking blocks are kept (same tracks, same truth
    trajectories and boxes: :func:`_refresh_truth`). Written to ``run/scores.json``."""
    from bench.metrics import eval_block
    from bench.score import _event_types
    from contracts.io import read_model
    from contracts.models import EventsReport, TruthEvents

    truth = read_model(ds / "truth" / "events.json", TruthEvents)
    pred = read_model(run / "events.json", EventsReport)
    out = dict(scores)
    out.update(eval_block("events", {"pred": pred, "truth": truth}))
    out["event_types"] = _event_types(pred, truth)
    nc = _read_json(run / "events_no_context.json")
    out["events_no_context"] = eval_block("events", {"pred": nc, "truth": truth})
    out["events_no_context"]["counts"] = nc.get("counts")
    out["tracking_from"] = "scores.json of the run whose tracks these are"
    _write_cell(run / "scores.json", out)
    return out


def _run_pixels(name: str, seed: int, cell: Path, tag: str) -> dict[str, Any]:
    """Render (once), refresh the truth (:func:`_refresh_truth`), run the video pipeline
    as the streaming path does (background from the first
    :data:`bench.stream.STREAM_BACKGROUND_FRAMES` frames; the streamed tracks equal the
    offline ones on the same JPEG frames) — or only the event layer on the tracks of a
    run made by the same video code (:func:`video_tag`) — then score."""
    from bench.score import score_run
    from bench.stream import STREAM_BACKGROUND_FRAMES, _stream_config
    from pipeline.video.run import run_video

    ds = _render_cell(name, seed, cell)
    refreshed = _refresh_truth(name, seed, ds)
    run = cell / f"run-{tag}"
    vtag = video_tag()
    cfg = _stream_config(None, STREAM_BACKGROUND_FRAMES)
    t0 = time.perf_counter()
    src = _video_run(cell, vtag)
    if src is not None and src != run and (src / "scores.json").is_file():
        _events_again(src, run, cfg)
        scores = _rescore_events(run, ds, _read_json(src / "scores.json"))
    else:
        run_video(ds, run, cfg)
        (run / VIDEO_TAG_FILE).write_text(vtag + "\n")
        scores = score_run(run)
    truth = _read_json(ds / "truth" / "events.json")
    rec = cell_record(scenario_label(name), seed, "pixels", scores, truth)
    rec.update(
        frames=(scores.get("timing") or {}).get("frames"),
        pipeline_s=round(time.perf_counter() - t0, 1),
        pipeline_tag=tag,
        video_tag=vtag,
        tracks_from=None if src is None or src == run else src.name,
        truth_refreshed=refreshed,
    )
    return rec


#: what truth-only generation depends on (paths under the repository root): a cached
#: oracle dataset is reused while the hash of these files is unchanged (:func:`truth_tag`)
TRUTH_SOURCES = ("sim", "scenarios", "contracts")
TRUTH_TAG_FILE = "truth_tag.txt"  # in an oracle cell's dataset: the truth tag it was made by


@functools.lru_cache(maxsize=4)
def truth_tag(root: Path | None = None) -> str:
    """12 hex digits of the SHA-256 of every ``*.py`` / ``*.yaml`` file (path and bytes)
    under :data:`TRUTH_SOURCES`: the code and specs a truth-only dataset is made by
    (computed once per process)."""
    import hashlib

    root = root or Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    files = [f for d in TRUTH_SOURCES for ext in ("*.py", "*.yaml") for f in (root / d).rglob(ext)]
    for f in sorted(files):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def _oracle_dataset(name: str, seed: int, cell: Path) -> Path:
    """The cell's truth-only dataset, generated unless the cached one was made by the
    current :func:`truth_tag` (the event layer alone changed: seconds saved per cell)."""
    from sim.generate import generate

    ds = cell / "dataset"
    tag = truth_tag()
    if "@" in name:  # a variant: the knobs' code too
        import hashlib

        knobs = (Path(__file__).resolve().parent / "variants.py").read_bytes()
        tag += "-" + hashlib.sha256(knobs).hexdigest()[:12]
    marker = ds / TRUTH_TAG_FILE
    if marker.is_file() and marker.read_text().strip() == tag:
        return ds
    spec, src = resolve_variant(name)
    generate(spec, ds, seed=seed, render=False, force=True, spec_source=str(src), lasers=False)
    marker.write_text(tag + "\n")
    return ds


def oracle_config() -> Any:
    """The pipeline config of the oracle cells: the defaults, but without the two
    guards against tracker noise, which exact tracks do not have: the ground tracks are
    not median-smoothed (``events.smoothing_frames = 1``; on exact positions the filter
    moves a path's corners by up to two frames: pets-split, two companions 1.5 m apart,
    the together threshold, turn away), and a person counts as involved after one frame
    within 3 m (``involved_min_s = 0``, the truth's rule; the 1-s minimum drops track
    fragments: pets-s7 seed 28, a passer-by 0.6 s within 3 m)."""
    from pipeline.events.left_luggage import LeftLuggageConfig
    from pipeline.video.run import VideoPipelineConfig

    return VideoPipelineConfig(events=LeftLuggageConfig(smoothing_frames=1, involved_min_s=0.0))


def oracle_tag() -> str:
    """:func:`pipeline_tag` plus 6 hex digits of :func:`oracle_config`'s event settings:
    the oracle cells' cache key."""
    import dataclasses
    import hashlib

    cfg = json.dumps(dataclasses.asdict(oracle_config().events), sort_keys=True)
    return pipeline_tag() + "-" + hashlib.sha256(cfg.encode()).hexdigest()[:6]


def _run_oracle(name: str, seed: int, cell: Path, tag: str) -> dict[str, Any]:
    """Truth-only dataset (:func:`_oracle_dataset`), the event layer on its truth
    trajectories, event scores (left luggage and the scene event types; ``tag`` is
    recorded by :func:`run_cell`)."""
    from bench.metrics import eval_block
    from bench.oracle import run_from_truth
    from bench.score import _event_types
    from contracts.io import read_model
    from contracts.models import EventsReport, TruthEvents

    t0 = time.perf_counter()
    ds, run = _oracle_dataset(name, seed, cell), cell / "run"
    run_from_truth(ds, run, force=True, config=oracle_config())
    truth_model = read_model(ds / "truth" / "events.json", TruthEvents)
    pred = read_model(run / "events.json", EventsReport)
    scores = eval_block("events", {"pred": pred, "truth": truth_model})
    scores["event_types"] = _event_types(pred, truth_model)
    truth = _read_json(ds / "truth" / "events.json")
    rec = cell_record(scenario_label(name), seed, "oracle", scores, truth)
    rec["truth_tag"] = (ds / TRUTH_TAG_FILE).read_text().strip()
    rec["wall_s"] = round(time.perf_counter() - t0, 1)
    return rec


def run_cell(mode: str, name: str, seed: int, work: Path, tag: str) -> dict[str, Any]:
    """Run one cell in this process and write its ``result-<tag>.json`` (a failure is
    recorded with its one-line error instead of raised)."""
    name = scenario_name(name)
    cell = _cell_dir(work, mode, name, seed)
    cell.mkdir(parents=True, exist_ok=True)
    try:
        runner = _run_pixels if mode == "pixels" else _run_oracle
        rec = runner(name, seed, cell, tag)
    except Exception as exc:  # a cell's failure is a result
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
        rec = {"scenario": scenario_label(name), "seed": int(seed), "mode": mode, "error": msg}
    rec["pipeline_tag"] = tag
    _write_cell(_cell_file(work, mode, name, seed, tag), rec)
    return rec


def _cached(work: Path, mode: str, n: str, seed: int, tag: str) -> dict[str, Any] | None:
    path = _cell_file(work, mode, n, seed, tag)
    if not path.is_file():
        return None
    try:
        return _read_json(path)
    except (ValueError, json.JSONDecodeError):
        return None


def _subprocess_cell(
    mode: str, n: str, seed: int, work: Path, tag: str, nice: int
) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "bench.heldout", "--cell", mode, str(n), str(seed), tag]
    cmd += ["--work", str(work)]
    log = _cell_dir(work, mode, n, seed) / "log.txt"
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("w") as fh:
        proc = subprocess.run(
            cmd, stdout=fh, stderr=subprocess.STDOUT, check=False,
            preexec_fn=(lambda: _nice_to(nice)) if nice else None,
        )  # fmt: skip
    rec = _cached(work, mode, n, seed, tag)
    if rec is None:
        tail = " ".join(log.read_text().splitlines()[-3:])[:500]
        rec = {"scenario": scenario_label(scenario_name(n)), "seed": seed, "mode": mode,
               "pipeline_tag": tag,
               "error": f"cell process exited {proc.returncode}: {tail}"}  # fmt: skip
        _write_cell(_cell_file(work, mode, n, seed, tag), rec)
    return rec


def run_cells(
    mode: str,
    keys: Sequence[tuple[str, int]],
    work: Path,
    tag: str,
    workers: int = 1,
    retry_failed: bool = False,
    nice: int = 0,
    log: Any = sys.stderr,
) -> list[dict[str, Any]]:
    """The records of the (scenario name, seed) cells ``keys``, in that order (give
    them seed-major, so that an interrupted run has whole seeds); cached ones are read
    back, the others run."""
    todo: list[tuple[str, int]] = []
    done: dict[tuple[str, int], dict[str, Any]] = {}
    for n, seed in keys:
        rec = _cached(work, mode, n, seed, tag)
        if rec is not None and not (retry_failed and "error" in rec):
            done[(n, seed)] = rec
        else:
            todo.append((n, seed))

    def one(key: tuple[str, int]) -> dict[str, Any]:
        n, seed = key
        t0 = time.time()
        if mode == "oracle" and workers <= 1:  # cheap cells: no process start-up each
            rec = run_cell(mode, n, seed, work, tag)
        else:
            rec = _subprocess_cell(mode, n, seed, work, tag, nice)
        state = rec.get("error") or _one_line(rec)
        took = time.time() - t0
        print(f"[{mode}] {scenario_name(n)} seed {seed} ({took:.0f} s): {state}", file=log,
              flush=True)  # fmt: skip
        return rec

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        for key, rec in zip(todo, pool.map(one, todo), strict=True):
            done[key] = rec
    return [done[key] for key in keys]


def render_cells(scenarios: Sequence[str], seeds: Sequence[int], work: Path, nice: int = 0) -> None:
    """Render the frames of every pixel cell not yet rendered (one subprocess each,
    seed-major)."""
    for seed in seeds:
        for n in scenarios:
            cell = _cell_dir(work, "pixels", n, seed)
            if (cell / "rendered").is_file():
                continue
            cell.mkdir(parents=True, exist_ok=True)
            t0 = time.time()
            cmd = [sys.executable, "-m", "bench.heldout", "--cell", "pixels", str(n)]
            cmd += [str(seed), RENDER_ONLY, "--work", str(work)]
            with (cell / "render_log.txt").open("w") as fh:
                rc = subprocess.run(
                    cmd, stdout=fh, stderr=subprocess.STDOUT, check=False,
                    preexec_fn=(lambda: _nice_to(nice)) if nice else None,
                ).returncode  # fmt: skip
            print(f"[render] {scenario_name(n)} seed {seed}: exit {rc} ({time.time() - t0:.0f} s)",
                  file=sys.stderr, flush=True)  # fmt: skip


def paths_tracks_ground() -> str:
    """``tracks_ground.parquet`` (:data:`contracts.paths.TRACKS_GROUND`)."""
    from contracts import paths

    return paths.TRACKS_GROUND


def _nice_to(level: int) -> None:
    """Raise this process's niceness to ``level`` (absolute: a cell started from a
    process run under ``nice -n 10`` with ``--nice 10`` runs at 10, not 20)."""
    current = os.nice(0)
    if level > current:
        os.nice(level - current)


def _one_line(rec: dict[str, Any]) -> str:
    errs = ", ".join(
        f"{e['type']} " + ("missed" if e["error_frames"] is None else f"{e['error_frames']:+d}")
        for e in rec["errors"]
    )
    lug = rec["luggage_xy_error_m"]
    scene = ", ".join(
        f"{k} " + "/".join(f"{e:+d}" for e in b["errors"])
        + (f" {b['missed']}m" if b["missed"] else "") + (f" {b['false']}F" if b["false"] else "")
        for k, b in sorted((rec.get("scene") or {}).items())
        if b["truth"] or b["false"]
    )  # fmt: skip
    return (
        f"{errs or 'no truth events'}; false {rec['false']}; persons "
        f"{rec['persons_detected']}/{rec['persons_truth']}; luggage "
        f"{'—' if lug is None else f'{lug:.2f} m'}; MOTA {rec.get('ground_mota')}"
        + (f"; {scene}" if scene else "")
    )


# ------------------------------------------------------------------ report


def _finite(obj: Any) -> Any:
    """``obj`` with every infinite float replaced by the string ``"inf"`` (strict JSON)."""
    if isinstance(obj, float) and math.isinf(obj):
        return "inf"
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def _fmt(x: float | None, nd: int = 0) -> str:
    if x is None:
        return "—"
    if math.isinf(x):
        return "missed"
    return f"{x:.{nd}f}"


def summary(cells: Sequence[dict[str, Any]], mode: str) -> dict[str, Any]:
    """The ``OUT.json`` document: targets, per-scenario and overall aggregates, cells."""
    by: dict[str, list[dict[str, Any]]] = {}
    for c in cells:
        by.setdefault(c["scenario"], []).append(c)
    overall = aggregate(cells)
    return {
        "mode": mode,
        "targets": TARGETS,
        "scenarios": {s: aggregate(v) for s, v in sorted(by.items())},
        "scene": {s: scene_aggregate(v) for s, v in sorted(by.items())},
        "all": overall,
        "done": done_check(overall),
        "done_when": done_when(cells, mode),
        "cells": list(cells),
    }


def _cell_cell(c: dict[str, Any]) -> str:
    if "error" in c:
        return "failed"
    errs = "/".join(
        "m" if e["error_frames"] is None else f"{e['error_frames']:+d}" for e in c["errors"]
    )
    extra = []
    if c["false"]:
        extra.append(f"F{c['false']}")
    if not c["persons_right"]:
        extra.append(f"P{c['persons_detected']}≠{c['persons_truth']}")
    lug = c["luggage_xy_error_m"]
    if c["has_luggage"] and (lug is None or lug > TARGETS["luggage_xy_m"]):
        extra.append(f"L{_fmt(lug, 2)}")
    return " ".join([errs or "silent", *extra])


def _scene_cell(c: dict[str, Any]) -> str:
    """``; theft +0, loitering m`` — the scene events of a cell that are not exact."""
    parts = []
    for kind, b in sorted((c.get("scene") or {}).items()):
        if b["missed"] or b["false"] or any(b["errors"]):
            errs = "/".join(f"{e:+d}" for e in b["errors"])
            extra = (f" {b['missed']} missed" if b["missed"] else "") + (
                f" {b['false']} false" if b["false"] else "")
            parts.append(f"{kind} {errs}{extra}".rstrip())
    return "; " + ", ".join(parts) if parts else ""


def _scene_markdown(doc: dict[str, Any]) -> list[str]:
    """The scene event types table of a :func:`summary` document (empty without any)."""
    rows = []
    for name, sc in (doc.get("scene") or {}).items():
        for kind, e in sc["types"].items():
            if not (e["truth"] or e["predicted"]):
                continue
            within = f"{e['within']}/{e['of']}" if "within" in e else "—"
            rows.append(
                f"| {name} | {kind} | {e['truth']} | {e['matched']} | {e['missed']} | "
                f"{e['false']} | {_fmt(e['median_abs_error_frames'])} | "
                f"{_fmt(e['max_abs_error_frames'])} | {within} |"
            )
    if not rows:
        return []
    ll = ", ".join(f"{name} {sc['left_luggage_false']}" for name, sc in doc["scene"].items())
    return [
        "",
        "Scene event types (PETS 2007; matched within 10 s, theft/swap also within 1.5 m; "
        "within = cells whose every truth event of the type is within 25 frames (theft) "
        "/ 50 frames (loitering)):",
        "",
        "| scenario | type | truth | matched | missed | false | median | worst | within |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        f"Left-luggage warnings/alarms where the truth has none (false): {ll}.",
    ]


def render_markdown(doc: dict[str, Any], command: str = "") -> str:
    """Markdown tables of a :func:`summary` document."""
    mode = doc["mode"]
    lines = [
        f"# Held-out seeds, left-luggage events ({mode})",
        "",
        "Regenerate: `" + (command or "python -m bench.heldout") + "` (see `bench/heldout.py`).",
        "",
        *(
            [
                f"Pipeline code: `{doc['pipeline_tag']}` (`bench.heldout.pipeline_tag`).",
                "",
            ]
            if doc.get("pipeline_tag")
            else []
        ),
        "|frame error| per truth event (warning and alarm); a missed event counts as "
        "unbounded. p95 = numpy linear interpolation.",
        "",
        "| scenario | cells (seeds) | median | p95 | worst | missed | false | persons right | "
        "luggage ≤ 0.15 m | max luggage error m | ground MOTA median (min) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    rows = [*doc["scenarios"].items(), ("all", doc["all"])]
    for name, a in rows:
        e = a["abs_error_frames"]
        seeds = a["seeds"]
        span = f"{min(seeds)}–{max(seeds)}" if seeds else "—"
        failed = f", {a['failed']} failed" if a["failed"] else ""
        mota = (
            "—"
            if a["ground_mota_median"] is None
            else f"{a['ground_mota_median']:.3f} ({a['ground_mota_min']:.3f})"
        )
        lines.append(
            f"| {name} | {a['cells']} ({span}{failed}) | {_fmt(e['median'])} | "
            f"{_fmt(e['p95'], 1)} | {_fmt(e['worst'])} | {a['missed']} | {a['false']} | "
            f"{a['persons_right']}/{a['cells']} | {a['luggage_ok']}/{a['luggage_cells']} | "
            f"{_fmt(a['luggage_max_m'], 3)} | {mota} |"
        )
    lines += ["", "Done when (issue 15):", "", "| line | value | met |", "|---|---|---|"]
    lines += [f"| {d['line']} | {d['value']} | "
              f"{'—' if d['met'] is None else ('yes' if d['met'] else 'NO')} |"
              for d in doc.get("done_when") or done_when(doc["cells"], mode)]  # fmt: skip
    lines += [""]
    seeds = sorted({c["seed"] for c in doc["cells"]})
    scen = sorted({c["scenario"] for c in doc["cells"]})
    if len(seeds) <= 20:
        lines += [
            "Per cell: warning/alarm frame error (m = missed), F = false events, "
            "P = persons detected≠truth, L = luggage error m over 0.15.",
            "",
            "| seed | " + " | ".join(scen) + " |",
            "|---|" + "---|" * len(scen),
        ]
        index = {(c["scenario"], c["seed"]): c for c in doc["cells"]}
        for s in seeds:
            cells = [index.get((sc, s)) for sc in scen]
            lines.append(f"| {s} | " + " | ".join(_cell_cell(c) if c else "" for c in cells) + " |")
    else:
        bad = [c for c in doc["cells"] if "error" in c or not _exact(c)]
        lines += [f"Cells not exact: {len(bad)} of {len(doc['cells'])}", ""]
        lines += [f"* {c['scenario']} seed {c['seed']}: {c.get('error') or _cell_cell(c)}"
                  + _scene_cell(c) for c in bad]  # fmt: skip
    lines += _scene_markdown(doc)
    failed = [c for c in doc["cells"] if "error" in c]
    if failed:
        lines += ["", "Failed cells:", ""]
        lines += [f"* {c['scenario']} seed {c['seed']}: {c['error']}" for c in failed]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="left-luggage events over held-out seeds")
    ap.add_argument("--mode", choices=MODES, default="pixels")
    ap.add_argument("--scenarios", nargs="+", default=[str(i) for i in range(1, 8)],
                    help="1-7 (pets-s1..s7) or names: theft, seated, loiter, ...")  # fmt: skip
    ap.add_argument("--seeds", nargs="+", default=["3-12"], help="e.g. 3-12 or 0 3 5")
    ap.add_argument("--workers", type=int, default=1, help="cells at a time")
    ap.add_argument("--nice", type=int, default=10,
                    help="niceness of the cell processes (absolute)")  # fmt: skip
    ap.add_argument("--work", type=Path, default=Path("/tmp/vigil-heldout"),
                    help="cell cache (datasets, runs, cell.json)")  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("bench/results/heldout"),
                    help="writes OUT.json and OUT.md")  # fmt: skip
    ap.add_argument("--retry-failed", action="store_true")
    ap.add_argument("--render-only", action="store_true",
                    help="pixels: only render the cells' frames (they do not depend on "
                    "the pipeline), seed-major")  # fmt: skip
    ap.add_argument("--rendered-only", action="store_true",
                    help="pixels: only the cells whose frames are rendered")  # fmt: skip
    ap.add_argument("--report-only", action="store_true", help="tables from cached cells only")
    ap.add_argument("--tag", help="pipeline version of the cached results to use "
                    "(default: the hash of the current pipeline/ code)")  # fmt: skip
    ap.add_argument("--same-video-as", metavar="TAG",
                    help="pixels: declare the cached runs of pipeline TAG made by the current "
                    "video code (check one cell first: same tracks_ground.parquet bytes); "
                    "their tracks are then reused and only the event layer runs")  # fmt: skip
    ap.add_argument("--cell", nargs=4, metavar=("MODE", "N", "SEED", "TAG"),
                    help=argparse.SUPPRESS)  # fmt: skip
    args = ap.parse_args(argv)
    if args.cell:
        mode, n, seed, tag = args.cell
        if tag == RENDER_ONLY:
            _render_cell(n, int(seed), _cell_dir(args.work, "pixels", n, int(seed)))
            return
        rec = run_cell(mode, n, int(seed), args.work, tag)
        print(json.dumps(_finite(rec)))
        return
    seeds = parse_seeds(args.seeds)
    if args.render_only:
        render_cells([scenario_name(n) for n in args.scenarios], seeds, args.work, args.nice)
        return
    tag = args.tag or (oracle_tag() if args.mode == "oracle" else pipeline_tag())
    if args.nice and args.mode == "oracle" and args.workers <= 1:
        _nice_to(args.nice)
    scen_seeds = [(scenario_name(n), s) for s in seeds for n in args.scenarios]
    if args.same_video_as:
        vtag = video_tag()
        for n, s in scen_seeds:
            old = _cell_dir(args.work, "pixels", n, s) / f"run-{args.same_video_as}"
            if (old / paths_tracks_ground()).is_file():
                (old / VIDEO_TAG_FILE).write_text(vtag + "\n")
    if args.rendered_only:
        scen_seeds = [
            (n, s)
            for n, s in scen_seeds
            if (_cell_dir(args.work, "pixels", n, s) / "rendered").is_file()
        ]
    if args.report_only:
        cells = [
            c for n, s in scen_seeds if (c := _cached(args.work, args.mode, n, s, tag)) is not None
        ]
    else:
        cells = run_cells(
            args.mode, scen_seeds, args.work, tag, args.workers, args.retry_failed, args.nice
        )
    doc = summary(cells, args.mode)
    doc["pipeline_tag"] = tag
    seed_arg = " ".join(args.seeds)
    command = (
        f".venv/bin/python -m bench.heldout --mode {args.mode} --seeds {seed_arg} "
        f"--scenarios {' '.join(map(str, args.scenarios))} --workers {args.workers} "
        f"--out {args.out}"
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(
        json.dumps(_finite(doc), indent=1, sort_keys=True, allow_nan=False) + "\n"
    )
    md = render_markdown(doc, command)
    args.out.with_suffix(".md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
