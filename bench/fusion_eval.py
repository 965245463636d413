"""Does multi-view fusion fix the one-camera occlusion losses? One PETS cell, four cameras.

The held-out cells (:mod:`bench.heldout`) hold cam3 alone; rendering the other three
cameras of the same scenario and seed (``vigil generate pets-sN --seed S --camera cam1
--camera cam2 --camera cam4``) gives their frames with the same truth (a camera's bytes
do not depend on which cameras are rendered with it). This script

1. ``merge``: makes one four-camera dataset from the two (files hard-linked: cam3 and its
   box truth from the first, everything else from the second; the manifest lists cam3
   first, as a four-camera generation does);
2. ``track CAM``: tracks one camera (stages 1–5 of :func:`pipeline.video.run.run_video`,
   default configuration) and keeps the result in ``OUT/tracks/CAM.pkl`` (run the four in
   parallel processes);
3. ``combine``: writes two runs from the same tracks, ``OUT/cam3`` (the paper's one
   camera) and ``OUT/fused`` (:mod:`pipeline.video.fusion` over the four), scores both
   (:func:`bench.score.score_run`) and prints / writes ``OUT/summary.json``: persons
   involved, events and their frame errors, ground MOTA / IDF1.

    python -m bench.fusion_eval merge CAM3_DATASET OTHERS_DATASET OUT
    python -m bench.fusion_eval track OUT CAM [DATASET]
    python -m bench.fusion_eval combine OUT
    python -m bench.fusion_eval report RESULTS OUT_A/summary.json …   # RESULTS.md / .json
    python -m bench.fusion_eval oracle TRUTH_DATASET OUT   # occlusion oracle, no pixels

``combine`` also measures, in scenarios of :data:`MIDDLE_WALKER` (pets-s7), how much of
the walker a group hides each run finds (:func:`walker_coverage`).
"""

from __future__ import annotations

import dataclasses
import json
import os
import pickle
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.events.tracks import GroundTracks

__all__ = [
    "combine",
    "coverage",
    "fp_sources",
    "merge",
    "oracle",
    "oracle_tracks",
    "report",
    "track",
    "visible_fraction",
    "walker_coverage",
]


def _link_tree(src: Path, dst: Path) -> None:
    """Hard-link every file under ``src`` into ``dst`` (same tree)."""
    for root, _, files in os.walk(src):
        r = Path(root)
        (dst / r.relative_to(src)).mkdir(parents=True, exist_ok=True)
        for f in files:
            target = dst / r.relative_to(src) / f
            if not target.exists():
                os.link(r / f, target)


def merge(cam3_ds: Path, others_ds: Path, out: Path) -> Path:
    """The four-camera dataset ``OUT/dataset`` (step 1 of the module docstring)."""
    ds = out / "dataset"
    if (ds / "manifest.json").is_file():
        return ds
    a = json.loads((cam3_ds / "manifest.json").read_text())
    b = json.loads((others_ds / "manifest.json").read_text())
    if (a["scenario"], a["seed"]) != (b["scenario"], b["seed"]):
        cells = f"{a['scenario']}/{a['seed']}, {b['scenario']}/{b['seed']}"
        raise SystemExit(f"different cells: {cells}")
    ds.mkdir(parents=True, exist_ok=True)
    for sub in sorted(p.name for p in others_ds.iterdir() if p.is_dir()):
        _link_tree(others_ds / sub, ds / sub)
    _link_tree(cam3_ds / "cam3", ds / "cam3")
    os.link(cam3_ds / "truth" / "boxes_cam3.parquet", ds / "truth" / "boxes_cam3.parquet")
    os.link(others_ds / "spec.json", ds / "spec.json")
    cam3 = [s for s in a["sensors"] if s.get("name") == "cam3"]
    b["sensors"] = cam3 + [s for s in b["sensors"] if s.get("name") != "cam3"]
    (ds / "manifest.json").write_text(json.dumps(b, indent=1))
    return ds


def track(out: Path, cam_name: str, dataset: Path | None = None) -> Path:
    """Stages 1–5 of one camera into ``OUT/tracks/CAM.pkl`` (step 2), from ``dataset``
    (default ``OUT/dataset``; cam3 can be tracked from its own dataset before the merge)."""
    from contracts import io as contracts_io
    from contracts import paths
    from pipeline.video.run import (
        CameraRun,
        StageTimer,
        VideoPipelineConfig,
        _load_calibration,
        _track_camera,
        camera_sensors,
        ground_mapper,
    )

    ds = dataset or out / "dataset"
    manifest = contracts_io.read_manifest(ds)
    cam = next(c for c in camera_sensors(manifest) if c["name"] == cam_name)
    cfg = VideoPipelineConfig()
    timer = StageTimer()
    t0 = time.perf_counter()
    calib = _load_calibration(ds, cam)
    mapper = ground_mapper(calib, ds / paths.calibration(cam_name))
    combined, report = _track_camera(ds, cam, cfg, timer, mapper)
    report["wall_s"] = time.perf_counter() - t0
    report["load_end"] = os.getloadavg()[0]
    dst = out / "tracks" / f"{cam_name}.pkl"
    dst.parent.mkdir(parents=True, exist_ok=True)
    with open(dst, "wb") as fh:
        pickle.dump((CameraRun(cam, calib, mapper, combined, report), timer.s), fh)
    return dst


_GROUND_KEYS = (
    "MOTA",
    "IDF1",
    "FP",
    "FN",
    "IDSW",
    "GT",
    "MT",
    "ML",
    "recall",
    "n_truth_ids",
    "views",
)


def _ground(block: dict[str, Any] | None) -> dict[str, Any] | None:
    return {k: block.get(k) for k in _GROUND_KEYS} if block else None


def _summary(scores: dict[str, Any], run: dict[str, Any]) -> dict[str, Any]:
    ev = scores.get("events") or {}
    tracking = scores.get("tracking") or {}
    ground = tracking.get("ground") or {}
    return {
        "persons_involved": scores.get("persons_involved"),
        "events": [(m["type"], m["error_frames"]) for m in ev.get("matched", [])],
        "missed": ev.get("missed"),
        "false": ev.get("false"),
        "luggage_xy_error_m": scores.get("luggage_xy_error_m"),
        "ground_MOTA": ground.get("MOTA"),
        "ground_IDF1": ground.get("IDF1"),
        # truth: the union of the run's fused views (bench.truth_views), or its camera's
        "ground": _ground(ground),
        "ground_reference_view": _ground(tracking.get("ground_reference")),
        "fusion": run.get("fusion"),
    }


def union_score(run_dir: Path, dataset: Path, cameras: list[str]) -> dict[str, Any] | None:
    """Ground metrics of a run's ``tracks_ground.parquet`` against the union of the views
    of ``cameras`` (:mod:`bench.truth_views`): the one-camera run scored on the truth a
    fused run is scored on (what the reference camera alone misses of it)."""
    from bench.score import _ground_block
    from bench.truth import DEFAULT_MIN_VISIBLE
    from contracts import paths
    from contracts.io import read_run, read_table

    doc = read_run(run_dir)
    n = int(next(c["frames"] for c in doc["cameras"] if c["name"] == doc["ground_camera"]))
    t = read_table(run_dir / paths.TRACKS_GROUND, "tracks_ground")
    col = {k: t.column(k).to_numpy(zero_copy_only=False) for k in ("frame", "id", "x", "y")}
    rows = (col["frame"], col["id"], np.stack([col["x"], col["y"]], axis=1))
    return _ground(_ground_block(dataset, cameras, rows, n, DEFAULT_MIN_VISIBLE))


#: scenario → truth id of the walker a group hides in cam3 (pets-s7: id 3, the middle of
#: the three abreast, ids 4 and 5 walk 0.75 m to either side of it)
MIDDLE_WALKER = {"pets-s7": 3}


def walker_coverage(
    run_dir: Path, dataset: Path, person_id: int, views: list[str], gate_m: float = 1.0
) -> dict[str, Any]:
    """:func:`coverage` of truth person ``person_id`` by a run's ground person tracks
    (``tracks_ground.parquet``), against the truth of the union of ``views``
    (:mod:`bench.truth_views`; one name: that camera's truth)."""
    from bench.truth import DEFAULT_MIN_VISIBLE
    from bench.truth_views import views_truth
    from contracts import paths
    from contracts.io import read_table

    t = read_table(run_dir / paths.TRACKS_GROUND, "tracks_ground")
    col = {k: t.column(k).to_numpy(zero_copy_only=False) for k in ("frame", "id", "type", "x", "y")}
    person = col["type"] != "luggage"  # "human" (the pipeline's person class)
    rows = (col["frame"][person].astype(np.int64), col["id"][person].astype(np.int64),
            np.stack([col["x"][person], col["y"][person]], axis=1).astype(float))  # fmt: skip
    return coverage(views_truth(dataset, views, DEFAULT_MIN_VISIBLE), rows, person_id, gate_m)


def coverage(
    truth: Any,
    rows: tuple[np.ndarray, np.ndarray, np.ndarray],
    person_id: int,
    gate_m: float = 1.0,
) -> dict[str, Any]:
    """How much of truth person ``person_id`` the person tracks ``rows`` = (frame (N,),
    id (N,), xy (N, 2) m) find.

    On every frame the truth persons that count (``truth``: a
    :class:`bench.truth.TruthObjects`, don't-care rows left out) and the tracks are
    matched one to one (Hungarian on ground distance, at most ``gate_m`` m), so the track
    of a neighbour in a group is not counted for the person between them.

    Returns:
        ``frames``: frames the person counts; ``matched``: frames a track is matched to
        it; ``share``: their ratio (None without frames); ``track_ids``: distinct track
        ids matched to it; ``first_frame`` / ``last_frame`` of its counted frames.
    """
    from scipy.optimize import linear_sum_assignment

    keep = ~truth.ignore & (truth.type == "person")
    tf, tid = truth.frame[keep], truth.id[keep]
    txy = np.stack([truth.x[keep], truth.y[keep]], axis=1)
    hf, hid, hxy = rows
    frames = np.unique(tf[tid == person_id])
    matched, ids = 0, set()
    for f in frames.tolist():
        ti, hi = np.flatnonzero(tf == f), np.flatnonzero(hf == f)
        if not hi.size:
            continue
        d = np.linalg.norm(txy[ti][:, None] - hxy[hi][None], axis=2)
        r, c = linear_sum_assignment(np.where(d <= gate_m, d, 1e6))
        hit = [k for k in range(r.size) if tid[ti[r[k]]] == person_id and d[r[k], c[k]] <= gate_m]
        if hit:
            matched += 1
            ids.add(int(hid[hi[c[hit[0]]]]))
    return {
        "frames": int(frames.size),
        "matched": matched,
        "share": matched / frames.size if frames.size else None,
        "track_ids": sorted(ids),
        "first_frame": int(frames[0]) if frames.size else None,
        "last_frame": int(frames[-1]) if frames.size else None,
    }


def _person_rows(run_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from contracts import paths
    from contracts.io import read_table

    t = read_table(run_dir / paths.TRACKS_GROUND, "tracks_ground")
    c = {k: t.column(k).to_numpy(zero_copy_only=False) for k in ("frame", "id", "type", "x", "y")}
    m = c["type"] != "luggage"
    return c["frame"][m], c["id"][m], np.stack([c["x"][m], c["y"][m]], 1).astype(float)


def fp_sources(out: Path, gate_m: float = 1.0) -> dict[str, int]:
    """Where the fused run's person positions come from and which of them match: each
    fused row (``OUT/fused``) is ``ref`` when the cam3 run (``OUT/cam3``) has a track
    within 1 cm on that frame (the reference camera's position), else ``other`` (the
    other views' offset-corrected mean); it is ``matched`` when the per-frame Hungarian
    match to the union-of-views truth (≤ ``gate_m``) takes it, else unmatched at its
    distance to the nearest truth object (counting or don't-care): ``≤1 m`` (a
    duplicate, or a don't-care object), ``1-2 m``, ``>2 m``. Keys ``SOURCE/CLASS``."""
    from scipy.optimize import linear_sum_assignment

    from bench.truth_views import views_truth

    ds = out / "dataset"
    manifest = json.loads((ds / "manifest.json").read_text())
    views = [s["name"] for s in manifest["sensors"] if s.get("type", "camera") == "camera"]
    tr = views_truth(ds, views)
    keep = ~tr.ignore & (tr.type == "person")
    tf, txy = tr.frame[keep], np.stack([tr.x[keep], tr.y[keep]], 1)
    af, axy = tr.frame, np.stack([tr.x, tr.y], 1)
    ff, _, fxy = _person_rows(out / "fused")
    cf, _, cxy = _person_rows(out / "cam3")
    counts: dict[str, int] = {}
    for f in np.unique(ff).tolist():
        hi, ti, ci = np.flatnonzero(ff == f), np.flatnonzero(tf == f), np.flatnonzero(cf == f)
        ref = np.zeros(hi.size, bool)
        if ci.size:
            ref = np.linalg.norm(fxy[hi][:, None] - cxy[ci][None], axis=2).min(1) < 0.01
        hit = np.zeros(hi.size, bool)
        if ti.size:
            d = np.linalg.norm(fxy[hi][:, None] - txy[ti][None], axis=2)
            r, c = linear_sum_assignment(np.where(d <= gate_m, d, 1e6))
            hit[r[d[r, c] <= gate_m]] = True
        ai = np.flatnonzero(af == f)
        for k in range(hi.size):
            if hit[k]:
                cls = "matched"
            else:
                dn = np.linalg.norm(axy[ai] - fxy[hi[k]], axis=1).min() if ai.size else np.inf
                cls = "≤1 m" if dn <= 1 else "1-2 m" if dn <= 2 else ">2 m"
            key = f"{'ref' if ref[k] else 'other'}/{cls}"
            counts[key] = counts.get(key, 0) + 1
    return dict(sorted(counts.items()))


def combine(out: Path) -> dict[str, Any]:
    """Step 3: the cam3 and the fused run from the same tracks, scored."""
    from bench.score import score_run
    from contracts import io as contracts_io
    from pipeline.video.fusion import FusionConfig
    from pipeline.video.run import StageTimer, VideoPipelineConfig, write_run

    ds = out / "dataset"
    manifest = contracts_io.read_manifest(ds)
    runs = {}
    for pkl in sorted((out / "tracks").glob("*.pkl")):
        with open(pkl, "rb") as fh:
            runs[pkl.stem] = pickle.load(fh)[0]
    order = [s["name"] for s in manifest["sensors"] if s["name"] in runs]
    base = VideoPipelineConfig()
    fused_cfg = dataclasses.replace(base, fusion=FusionConfig(enabled=True), cameras=tuple(order))
    doc: dict[str, Any] = {"scenario": manifest["scenario"], "seed": manifest["seed"],
                           "cameras": order, "tracking_s": {k: r.report.get("wall_s")
                                                            for k, r in runs.items()}}  # fmt: skip
    for name, cfg, cams in (("cam3", base, ["cam3"]), ("fused", fused_cfg, order)):
        rd = out / name
        rd.mkdir(parents=True, exist_ok=True)
        run = write_run(rd, ds, manifest, cfg, [runs[c] for c in cams], StageTimer(),
                        time.perf_counter())  # fmt: skip
        doc[name] = _summary(score_run(rd), run)
    doc["cam3"]["ground_on_union_of_views"] = union_score(out / "cam3", ds, order)
    walker = MIDDLE_WALKER.get(str(manifest["scenario"]))
    if walker is not None:
        for name in ("cam3", "fused"):
            doc[name]["middle_walker"] = {
                "id": walker,
                "cam3_view": walker_coverage(out / name, ds, walker, ["cam3"]),
                "union_of_views": walker_coverage(out / name, ds, walker, order),
            }
    doc["fused"]["position_sources"] = fp_sources(out)
    (out / "summary.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
    return doc


def _f(x: Any, nd: int = 3) -> str:
    return "–" if x is None else f"{x:.{nd}f}" if isinstance(x, float) else str(x)


def _events_cell(run: dict[str, Any]) -> str:
    errs = ", ".join(f"{t} {e:+d}" for t, e in run["events"]) or "none"
    extra = [f"{run[k]} {k}" for k in ("missed", "false") if run.get(k)]
    return "; ".join([errs, *extra])


def _walker_cell(run: dict[str, Any], view: str) -> str:
    w = (run.get("middle_walker") or {}).get(view)
    if not w or not w["frames"]:
        return "–"
    return f"{w['matched']}/{w['frames']} ({w['share']:.0%}), {len(w['track_ids'])} ids"


def report(summaries: list[Path], out: Path, note: str = "") -> dict[str, Any]:
    """``OUT.json`` (the ``summary.json`` of every cell) and ``OUT.md`` (one row per cell and
    run: events, persons involved, luggage error, ground MOTA / IDF1 on the union of the
    views and on cam3's view, and how much of the middle walker each run finds)."""
    cells = [json.loads(p.read_text()) for p in summaries]
    out.with_suffix(".json").write_text(json.dumps({"note": note, "cells": cells}, indent=1) + "\n")
    head = ("| seed | run | events (frame error) | persons (truth) | luggage error m | "
            "ground MOTA / IDF1, union of views | ground MOTA / IDF1, cam3's view | "
            "middle walker matched, union | middle walker matched, cam3's view |")  # fmt: skip
    lines = [head, "|" + "---|" * 9]
    for c in cells:
        for name in ("cam3", "fused"):
            r = c[name]
            union = r["ground"] if name == "fused" else r.get("ground_on_union_of_views")
            own = r.get("ground_reference_view") if name == "fused" else r["ground"]
            pi = r["persons_involved"] or {}
            row = [str(c["seed"]), name, _events_cell(r),
                   f"{pi.get('detected')} ({pi.get('truth')})", _f(r["luggage_xy_error_m"], 2),
                   f"{_f((union or {}).get('MOTA'))} / {_f((union or {}).get('IDF1'))}",
                   f"{_f((own or {}).get('MOTA'))} / {_f((own or {}).get('IDF1'))}",
                   _walker_cell(r, "union_of_views"), _walker_cell(r, "cam3_view")]  # fmt: skip
            lines.append("| " + " | ".join(row) + " |")
    fus = ["", "| seed | tracks in (per camera) | groups | of several views | unseen by cam3 |",
           "|---|---|---|---|---|"]  # fmt: skip
    for c in cells:
        f = c["fused"].get("fusion") or {}
        tin = ", ".join(f"{k} {v}" for k, v in (f.get("tracks_in") or {}).items())
        fus.append(f"| {c['seed']} | {tin} | {f.get('groups')} | {f.get('multi_view')} | "
                   f"{f.get('unseen_by_reference')} |")  # fmt: skip
    keys = sorted({k for c in cells for k in (c["fused"].get("position_sources") or {})})
    src = ["", "Fused person rows by source and match (`fp_sources`; ref = cam3's position, "
           "other = the other views'; unmatched rows by distance to the nearest truth object):",
           "", "| seed | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]  # fmt: skip
    for c in cells:
        ps = c["fused"].get("position_sources") or {}
        src.append(f"| {c['seed']} | " + " | ".join(str(ps.get(k, 0)) for k in keys) + " |")
    fus += src
    scen = ", ".join(dict.fromkeys(str(c.get("scenario", "?")) for c in cells))
    first = str(cells[0].get("scenario", "SCENARIO")) if cells else "SCENARIO"
    md = [f"# Four-camera fusion on {scen} from pixels (`bench/fusion_eval.py`)", "",
          "Regenerate (per seed S; the cam3 dataset from `vigil generate SCENARIO --seed S "
          "--camera cam3` or a held-out cell of `bench.heldout --mode pixels`):", "",
          f"    vigil generate {first} --seed S --camera cam1 --camera cam2 --camera cam4 "
          "--workers 1 --out OTHERS",
          "    python -m bench.fusion_eval merge CAM3_DATASET OTHERS OUT",
          "    for c in cam3 cam1 cam2 cam4; do python -m bench.fusion_eval track OUT $c; done",
          "    python -m bench.fusion_eval combine OUT",
          f"    python -m bench.fusion_eval report {out} OUT_S/summary.json …",
          "", note, "", *lines, *fus, ""]  # fmt: skip
    out.with_suffix(".md").write_text("\n".join(md))
    return {"cells": cells}


def main(argv: list[str]) -> int:
    if argv[:1] == ["merge"] and len(argv) == 4:
        print(merge(Path(argv[1]), Path(argv[2]), Path(argv[3])))
    elif argv[:1] == ["track"] and len(argv) in (3, 4):
        print(track(Path(argv[1]), argv[2], Path(argv[3]) if len(argv) == 4 else None))
    elif argv[:1] == ["oracle"] and len(argv) == 3:
        print(json.dumps(oracle(Path(argv[1]), Path(argv[2])), default=str))
    elif argv[:1] == ["combine"] and len(argv) == 2:
        print(json.dumps(combine(Path(argv[1])), indent=1, default=str))
    elif argv[:1] == ["report"] and len(argv) >= 3:
        note = os.environ.get("FUSION_NOTE", "")
        report([Path(a) for a in argv[2:]], Path(argv[1]), note)
    else:
        print(__doc__.split("\n\n")[-1], file=sys.stderr)
        return 2
    return 0


# ----------------------------------------------------------------- occlusion oracle

#: person model of the occlusion oracle: a vertical cylinder (m) sampled at these heights
PERSON_RADIUS_M = 0.22
SAMPLE_HEIGHTS_M = (0.3, 0.6, 0.9, 1.2, 1.5)


def visible_fraction(cam: Any, xy: np.ndarray, present: np.ndarray) -> np.ndarray:
    """(P, F) fraction of each person's axis samples (:data:`SAMPLE_HEIGHTS_M`) that
    project into the image and whose sight line from the camera misses every other
    present person's cylinder (:data:`PERSON_RADIUS_M`, 2-D test on the floor plan,
    counted only if the occluder stands between camera and person). ``xy`` (P, F, 2) m,
    ``present`` (P, F) bool."""
    P, F = present.shape
    c = cam.center[:2]
    out = np.zeros((P, F))
    for k, h in enumerate(SAMPLE_HEIGHTS_M):
        pts = np.concatenate([xy, np.full((P, F, 1), h)], axis=2).reshape(-1, 3)
        uv, ok = cam.project(np.nan_to_num(pts))
        inside = ok & (uv[:, 0] >= 0) & (uv[:, 0] < cam.width) & (uv[:, 1] >= 0)
        inside &= uv[:, 1] < cam.height
        out += inside.reshape(P, F) / len(SAMPLE_HEIGHTS_M)
        del k
    d = xy - c  # (P, F, 2) camera → person
    dist = np.linalg.norm(d, axis=2)
    blocked = np.zeros((P, F), bool)
    for q in range(P):
        w = xy[q] - c  # (F, 2) camera → occluder
        along = np.einsum("pfi,fi->pf", d, w) / np.maximum(dist, 1e-9)  # occluder along ray
        perp = np.abs(d[..., 0] * w[None, :, 1] - d[..., 1] * w[None, :, 0]) / np.maximum(
            dist, 1e-9
        )
        hit = (perp < PERSON_RADIUS_M) & (along > 0) & (along < dist - 0.3)
        hit &= present[q][None, :] & present
        hit[q] = False
        blocked |= hit
    return np.where(blocked, 0.0, out) * present


def oracle_tracks(
    cam: Any,
    traj: dict[str, np.ndarray],
    fps: float,
    rng: np.random.Generator,
    min_visible: float = 0.5,
    lost_frames: int = 10,
    bias_m: float = 0.2,
    noise_m: float = 0.05,
) -> GroundTracks:
    """One camera's "perfect tracker" under occlusion: truth positions of people while
    visible (:func:`visible_fraction` ≥ ``min_visible``), a new track id after a gap of
    more than ``lost_frames`` (an occluded person is lost and re-acquired), moved
    ``bias_m`` towards the camera (box bottoms read nearer) plus ``noise_m`` Gaussian
    noise; set-down luggage is kept whole (its visibility is not what is tested)."""
    ids = np.unique(traj["id"][traj["type"] == "person"])
    frames = np.arange(int(traj["frame"].max()) + 1)
    xy = np.full((ids.size, frames.size, 2), np.nan)
    for i, pid in enumerate(ids):
        sel = (traj["id"] == pid) & (traj["type"] == "person")
        xy[i, traj["frame"][sel]] = np.stack([traj["x"][sel], traj["y"][sel]], 1)
    present = np.isfinite(xy[..., 0])
    vis = visible_fraction(cam, xy, present) >= min_visible
    cols: dict[str, list] = {k: [] for k in ("frame", "id", "type", "x", "y")}
    next_id = 1
    towards = cam.center[:2] - np.nan_to_num(xy)
    towards /= np.maximum(np.linalg.norm(towards, axis=2, keepdims=True), 1e-9)
    for i in range(ids.size):
        f = np.flatnonzero(vis[i])
        if not f.size:
            continue
        cuts = np.flatnonzero(np.diff(f) > lost_frames) + 1
        for seg in np.split(f, cuts):
            if seg.size < 10:
                continue
            p = xy[i, seg] + bias_m * towards[i, seg] + rng.normal(0, noise_m, (seg.size, 2))
            cols["frame"] += seg.tolist()
            cols["id"] += [next_id] * seg.size
            cols["kind"] += ["human"] * seg.size
            cols["x"] += p[:, 0].tolist()
            cols["y"] += p[:, 1].tolist()
            next_id += 1
    lug = (traj["type"] == "luggage") & (traj["carried_by"] < 0)
    for lid in np.unique(traj["id"][lug]):
        sel = lug & (traj["id"] == lid)
        f = traj["frame"][sel]
        cols["frame"] += f.tolist()
        cols["id"] += [next_id] * f.size
        cols["kind"] += ["luggage"] * f.size
        cols["x"] += traj["x"][sel].tolist()
        cols["y"] += traj["y"][sel].tolist()
        next_id += 1
    frame = np.asarray(cols["frame"], dtype=np.int64)
    return GroundTracks(frame, frame / fps, np.asarray(cols["id"], dtype=np.int64),
                        np.asarray(cols["kind"], dtype=str), np.asarray(cols["x"], float),
                        np.asarray(cols["y"], float), fps)  # fmt: skip


def oracle(dataset: Path, out: Path, seed: int = 0) -> dict[str, Any]:
    """The occlusion oracle on a truth-only dataset (``--no-render`` is enough: only the
    trajectories and calibrations are read): persons involved and events from cam3's
    oracle tracks alone and fused over the four cameras."""
    import pyarrow.parquet as pq

    from contracts import io as contracts_io
    from contracts.camera import PinholeCamera
    from pipeline.events.left_luggage import LeftLuggageConfig
    from pipeline.events.run import run_events
    from pipeline.video.fusion import FusionConfig, fuse_ground_tracks

    manifest = contracts_io.read_manifest(dataset)
    t = pq.read_table(dataset / "truth" / "trajectories.parquet").to_pydict()
    # one row per object per frame (the last tick of a frame), as the 25-Hz tracks
    traj = {k: np.asarray(v) for k, v in t.items()}
    traj["carried_by"] = np.where(pd_isna(traj["carried_by"]), -1, traj["carried_by"])
    _, last = np.unique(np.stack([traj["id"], traj["frame"]], 1)[::-1], axis=0, return_index=True)
    keep = np.sort(traj["frame"].size - 1 - last)
    traj = {k: v[keep] for k, v in traj.items()}
    cams = [s for s in manifest["sensors"] if s.get("type", "camera") == "camera"]
    rng = np.random.default_rng(seed)
    per = {}
    for c in cams:
        cam = PinholeCamera.from_dict(json.loads((dataset / c["calibration"]).read_text()))
        per[c["name"]] = oracle_tracks(cam, traj, float(c["fps"]), rng)
    truth = json.loads((dataset / "truth" / "events.json").read_text())
    doc: dict[str, Any] = {"scenario": manifest["scenario"], "seed": manifest["seed"],
                           "truth": {"persons_involved": truth["persons_involved"],
                                     "events": [(e["type"], e["frame"])
                                                for e in truth["events"]]}}  # fmt: skip
    fused, rep = fuse_ground_tracks(per, "cam3", FusionConfig(enabled=True))
    for name, g in (("cam3", per["cam3"]), ("fused", fused)):
        ev = run_events(g, out / name, LeftLuggageConfig())
        doc[name] = {"persons_involved": ev["persons_involved"],
                     "events": [(e["type"], e["frame"]) for e in ev["events"]],
                     "tracks": int(np.unique(g.id).size)}  # fmt: skip
    doc["fused"]["fusion"] = dataclasses.asdict(rep)
    return doc


def pd_isna(a: np.ndarray) -> np.ndarray:
    """Missing entries of an object/float column (None or NaN)."""
    return np.array([v is None or (isinstance(v, float) and v != v) for v in a])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
