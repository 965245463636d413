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

__all__ = ["combine", "merge", "track"]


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


def _summary(scores: dict[str, Any], run: dict[str, Any]) -> dict[str, Any]:
    ev = scores.get("events") or {}
    ground = (scores.get("tracking") or {}).get("ground") or {}
    return {
        "persons_involved": scores.get("persons_involved"),
        "events": [(m["type"], m["error_frames"]) for m in ev.get("matched", [])],
        "missed": ev.get("missed"),
        "false": ev.get("false"),
        "luggage_xy_error_m": scores.get("luggage_xy_error_m"),
        "ground_MOTA": ground.get("MOTA"),
        "ground_IDF1": ground.get("IDF1"),
        "fusion": run.get("fusion"),
    }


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
    fused_cfg = dataclasses.replace(base, fusion=FusionConfig(enabled=True), cameras=order)
    doc: dict[str, Any] = {"scenario": manifest["scenario"], "seed": manifest["seed"],
                           "cameras": order, "tracking_s": {k: r.report.get("wall_s")
                                                            for k, r in runs.items()}}  # fmt: skip
    for name, cfg, cams in (("cam3", base, ["cam3"]), ("fused", fused_cfg, order)):
        rd = out / name
        rd.mkdir(parents=True, exist_ok=True)
        run = write_run(rd, ds, manifest, cfg, [runs[c] for c in cams], StageTimer(),
                        time.perf_counter())  # fmt: skip
        doc[name] = _summary(score_run(rd), run)
    (out / "summary.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
    return doc


def main(argv: list[str]) -> int:
    if argv[:1] == ["merge"] and len(argv) == 4:
        print(merge(Path(argv[1]), Path(argv[2]), Path(argv[3])))
    elif argv[:1] == ["track"] and len(argv) in (3, 4):
        print(track(Path(argv[1]), argv[2], Path(argv[3]) if len(argv) == 4 else None))
    elif argv[:1] == ["combine"] and len(argv) == 2:
        print(json.dumps(combine(Path(argv[1])), indent=1, default=str))
    else:
        print(__doc__.split("\n\n")[-1], file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
