"""Oracle runs: the truth fed as tracks (``vigil run DATASET --out RUNDIR --from-truth``).

An oracle run writes the same files as the video pipeline, but its tracks are the
tracking truth of :mod:`bench.truth` (persons visible > 0.2, luggage once set down,
true ids): ``<cam>/tracks.txt`` holds the visible truth boxes, ``tracks_ground.parquet``
the true ground positions. The event layer then runs on those ground tracks, which
gives the upper bound of the event layer for this camera (a perfect tracker), and
scoring an oracle run gives MOTA = IDF1 = 1 by construction — a check of the scorer.

This lives in ``bench`` because it reads ``truth/``, which the pipelines must not.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from bench.oracle_scene import in_view_tracks
from bench.truth import DEFAULT_MIN_VISIBLE, truth_objects
from contracts import paths
from contracts.errors import VigilError
from contracts.io import write_run
from pipeline.events.run import run_events
from pipeline.events.tracks import GroundTracks
from pipeline.run import prepare_run_dir
from pipeline.video.mot_io import MotRow, write_mot
from pipeline.video.run import VideoPipelineConfig, camera_sensors, write_ground_tracks

__all__ = ["run_from_truth"]


def run_from_truth(
    dataset_dir: str | Path,
    run_dir: str | Path,
    force: bool = False,
    config: VideoPipelineConfig | None = None,
    min_visible: float = DEFAULT_MIN_VISIBLE,
) -> dict[str, Any]:
    """Write an oracle run of ``dataset_dir`` into ``run_dir``; returns its ``run.json``.

    Only ``config.events`` is used (the event-model parameters).
    """
    from contracts.io import read_manifest
    from contracts.run_tie import manifest_sha256, tie_run

    cfg = config or VideoPipelineConfig()
    dataset = Path(dataset_dir).resolve()
    sha = manifest_sha256(dataset)
    manifest = read_manifest(dataset)
    cams = camera_sensors(manifest)
    if not cams:
        raise VigilError("oracle runs need a camera dataset", file=dataset / paths.MANIFEST)
    out = prepare_run_dir(run_dir, force)
    t0 = time.perf_counter()
    ground_name = cams[0]["name"]
    reports = []
    ground: GroundTracks | None = None
    for cam in cams:
        truth = truth_objects(dataset, cam["name"], min_visible)
        keep = ~truth.ignore & np.isin(truth.type, ("person", "luggage"))  # movers are no tracks
        if not np.isnan(truth.box).any():
            rows = [
                MotRow(int(f), int(i), tuple(float(v) for v in b), 1.0)  # type: ignore[arg-type]
                for f, i, b in zip(truth.frame[keep], truth.id[keep], truth.box[keep], strict=True)
            ]
            write_mot(out / paths.mot_tracks(cam["name"]), rows)
        if cam["name"] == ground_name:
            fps = float(cam.get("fps", 25.0))
            ground = GroundTracks(
                frame=truth.frame[keep],
                t=truth.frame[keep] / fps,
                id=truth.id[keep],
                kind=np.where(truth.type[keep] == "luggage", "luggage", "human"),
                x=truth.x[keep],
                y=truth.y[keep],
                fps=fps,
            )
        n = int(cam.get("frames", 0))
        reports.append({"name": cam["name"], "frames": n, "processed": n, "gaps": [], "n_gaps": 0})
    assert ground is not None
    write_ground_tracks(ground, out / paths.TRACKS_GROUND)
    scene = in_view_tracks(dataset, cams[0], ground)  # scene event types: persons in view
    events = run_events(ground, out, cfg.events, scene_tracks=scene)
    doc = {
        "pipeline": "oracle",
        "dataset": str(dataset),
        "scenario": manifest.get("scenario"),
        "seed": manifest.get("seed"),
        "config": {"events": dataclasses.asdict(cfg.events), "min_visible": min_visible},
        "cameras": reports,
        "ground_camera": ground_name,
        "n_gaps": 0,
        "events": {"n": len(events["events"]), "persons_involved": events["persons_involved"]},
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    (out / paths.TIMING).write_text(json.dumps({"total_s": time.perf_counter() - t0}))
    write_run(out, doc)
    return tie_run(out, dataset, sha)
